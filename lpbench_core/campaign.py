"""Campaign files: scenarios x planner configurations (x a parameter grid) x trials, and their trials.

Format (``docs/campaigns.md``)::

    name: quick
    base_seed: 1
    trials: 2                      # per cell
    scenarios:                     # rows of the results table
      - {label: A, world: playground, variant: static, task: main}
    planners:                      # columns; a parameter file may be a nav2/teb YAML
      dwb: {plugin: dwb, params: {max_vel_x: 1.0}}
      teb: {plugin: teb, params_file: teb.yaml}
    grid:                          # optional sweeps: one configuration per combination
      dwb: {sim_time: [1.2, 1.7]}
    settings: {timeout: 240}       # RunSettings
    simulator: {plugin: pybullet, params: {}}
    global_planner: {plugin: ompl, params: {}}
    metrics: [path_smoothness, ee_error]   # default: every registered metric

Every trial's seed derives from (base seed, scenario label, trial index) only, so every planner meets the
same noise and the same obstacles in the same trial; the seed of a scenario's initial global path from
(base seed, scenario label) only, so every trial of the scenario sets out on the same path (unless the
run setting ``initial_path`` is ``trial``).
"""

from __future__ import annotations

import fnmatch
import hashlib
import itertools
import json
import math
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path as FsPath
from typing import Any, Mapping

from .errors import UserError
from .files import read_yaml
from .names import unknown_name_message
from .params import read_param_file
from .registry import Registry
from .robot import load_robot
from .scenario import SETTINGS, ComponentConfig, RunSettings, Scenario
from .schema import Anything, Either, Fields, Key, ListOf, MapOf, Number, Text, table
from .world_measures import carried_difficulty
from .worlds import check_task_room

LABEL = Text(forbidden="|#")
"""Scenario and planner labels: ``|`` and ``#`` separate them in the store's keys (``A|dwb#3``)."""

COMPONENT = Either((
    Text(),
    Fields({
        "plugin": Key(Text(), "the component's name", required=True),
        "params": Key(MapOf(Text(), Anything("a parameter value")), "its parameters (checked by the component)"),
        "params_file": Key(Text(), "a parameter file, relative to the campaign file (nav2 / teb YAML)"),
    }, what="a mapping with 'plugin'"),
))

RANGE = ListOf(Number(), min_length=2, max_length=2)

SCENARIO = Fields({
    "label": Key(LABEL, "the row's name [world/variant]"),
    "world": Key(Text(), "a registered world, or a pattern (barn_*) that makes a row per matching world",
                 required=True),
    "variant": Key(Text(), "a variant of the world [static]"),
    "task": Key(Text(), "a task of the world [its first]"),
    "difficulty": Key(MapOf(Text(), RANGE, what="a mapping of difficulty measures to [min, max]"),
                      "keep the matching worlds whose measures lie in these ranges (generated worlds)"),
}, what="a mapping with 'world'")

CAMPAIGN = Fields({
    "name": Key(Text(), "stored with the results [the file's name]"),
    "description": Key(Text(), "free text"),
    "base_seed": Key(Number(integer=True, minimum=0), "every seed derives from it [0]"),
    "trials": Key(Number(integer=True, minimum=1), "trials per scenario and planner configuration [1]"),
    "scenarios": Key(ListOf(SCENARIO, min_length=1), "the rows", required=True),
    "planners": Key(MapOf(LABEL, COMPONENT, min_length=1, what="a mapping of labels to local planners"),
                    "the columns: label -> plugin name or {plugin, params, params_file}", required=True),
    "grid": Key(MapOf(LABEL, MapOf(Text(), Anything("a value or a list of values")),
                      what="a mapping of planner labels to {parameter: values}"),
                "sweeps: one configuration per combination of the listed values"),
    "settings": Key(SETTINGS, "run settings (below)"),
    "simulator": Key(COMPONENT, "[pybullet]"),
    "global_planner": Key(COMPONENT, "[ompl]"),
    "metrics": Key(ListOf(Text()), "metric names [every registered one]"),
    "robot": Key(Text(), "a robot file [the bundled MiR100 + UR10 + RG6]"),
    "payload_mass": Key(Number(minimum=0.0), "kg held by the gripper [the robot file's]"),
    "worlds": Key(ListOf(Text()), "folders of world files to offer, relative to the campaign file (--worlds)"),
}, what="a campaign mapping")
"""Every key of a campaign file, with its type, range and meaning (``docs/campaigns.md`` shows it)."""

def schema_table() -> str:
    """The Markdown table of every campaign key, run settings with their defaults (``docs/campaigns.md``)."""
    def shown(value: Any) -> str:
        return json.dumps(list(value) if isinstance(value, tuple) else round(value, 4) if isinstance(value, float)
                          else value)

    return table(CAMPAIGN, {f"settings.{k}": shown(v) for k, v in asdict(RunSettings()).items()})


MAX_TRIALS = 100_000
"""The most trials a campaign may expand to unless the user allows more (``lpbench run --max-trials``)."""


def default_campaign_path() -> FsPath:
    """The built-in campaign ``lpbench run`` uses when given none."""
    return FsPath(str(resources.files("lpbench_campaigns") / "quick.yaml"))


def derive_seed(base_seed: int, scenario_label: str, trial_index: int | str) -> int:
    """A 31-bit seed from (base seed, scenario, trial index), stable across machines and versions."""
    digest = hashlib.sha256(f"{base_seed}/{scenario_label}/{trial_index}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def derive_plan_seed(base_seed: int, scenario_label: str) -> int:
    """The seed of a scenario's initial global path: from (base seed, scenario) only, so every trial and
    every planner of the scenario sets out on the same path."""
    return derive_seed(base_seed, scenario_label, "initial path")


@dataclass(frozen=True)
class PlannedTrial:
    """One trial of a campaign: its store key, cell (scenario x planner configuration) and scenario."""

    key: str
    cell: str
    scenario_label: str
    trial_index: int
    scenario: Scenario


@dataclass(frozen=True)
class Campaign:
    name: str
    spec: Mapping[str, Any]
    trials: tuple[PlannedTrial, ...]
    source: FsPath | None = None

    @property
    def scenario_labels(self) -> list[str]:
        return list(dict.fromkeys(t.scenario_label for t in self.trials))

    @property
    def planner_labels(self) -> list[str]:
        return list(dict.fromkeys(t.scenario.local_planner.name for t in self.trials))


def _component(entry: str | Mapping[str, Any], base: FsPath) -> tuple[str, dict[str, Any], FsPath | None]:
    """(plugin, params, parameter file) of an entry :data:`COMPONENT` has checked."""
    if isinstance(entry, str):
        return entry, {}, None
    params_file = base / entry["params_file"] if "params_file" in entry else None
    return entry["plugin"], dict(entry.get("params") or {}), params_file


def _sweep(label: str, params: dict[str, Any], grid: Mapping[str, Any] | None) -> list[tuple[str, dict[str, Any]]]:
    if not grid:
        return [(label, params)]
    names = sorted(grid)
    values = [grid[n] if isinstance(grid[n], list) else [grid[n]] for n in names]
    out = []
    for combo in itertools.product(*values):
        suffix = ",".join(f"{n}={v}" for n, v in zip(names, combo))
        out.append((f"{label}[{suffix}]", {**params, **dict(zip(names, combo))}))
    return out


def parse_campaign(raw: Any, registry: Registry, source: FsPath | None = None,
                   max_trials: int = MAX_TRIALS) -> Campaign:
    """Expand a campaign mapping into its trials. Everything is checked first, against :data:`CAMPAIGN`
    and the registry: names, each component's parameters by its own rules, every task's room for the
    robot, and the number of trials (at most ``max_trials``)."""
    where = str(source) if source else "campaign"
    base = source.parent if source else FsPath.cwd()
    spec = CAMPAIGN.check(raw, f"{where}:")
    trials_per_cell = spec.get("trials", 1)
    base_seed = spec.get("base_seed", 0)
    settings = RunSettings.from_mapping(spec.get("settings", {}), f"{where}: settings")
    sim_plugin, sim_params, _ = _component(spec.get("simulator", "pybullet"), base)
    gp_plugin, gp_params, _ = _component(spec.get("global_planner", "ompl"), base)
    registry.get("simulator", sim_plugin).parameters(sim_params, f"{where}: simulator {sim_plugin!r}")
    registry.get("global_planner", gp_plugin).parameters(gp_params, f"{where}: global planner {gp_plugin!r}")
    metrics = spec.get("metrics")
    for name in metrics or ():
        registry.metric(name)
    grid = spec.get("grid", {})
    for label in grid:
        if label not in spec["planners"]:
            raise UserError(f"{where}: grid: " + unknown_name_message("planner label", label, spec["planners"]))
    sweeps = [(label, *_component(entry, base)) for label, entry in spec["planners"].items()]
    rows = [row for k, entry in enumerate(spec["scenarios"])
            for row in _rows(entry, registry, f"{where}: scenarios[{k}]")]
    count = len(rows) * trials_per_cell * sum(
        math.prod(len(v) if isinstance(v, (list, tuple)) else 1 for v in grid.get(label, {}).values())
        for label, *_ in sweeps)
    if count > max_trials:
        raise UserError(f"{where}: expands to {count} trials, more than the {max_trials} allowed "
                        "(lpbench run --max-trials N allows more)")
    configs: list[ComponentConfig] = []
    for label, plugin, params, params_file in sweeps:
        component = registry.get("local_planner", plugin)
        if params_file is not None:
            params = {**read_param_file(params_file, component.defaults), **params}
        for swept_label, swept in _sweep(label, params, grid.get(label)):
            component.parameters(swept, f"{where}: planner {swept_label!r}")
            configs.append(ComponentConfig(plugin, swept, swept_label))
    robot = load_robot(spec.get("robot"), spec.get("payload_mass"))
    trials: list[PlannedTrial] = []
    seen: set[str] = set()
    for k, (label, entry) in enumerate(rows):
        world, variant = entry["world"], entry.get("variant", "static")
        if label in seen:
            raise UserError(f"{where}: scenario label {label!r} is used twice")
        seen.add(label)
        check_task_room(registry.world(world), variant, entry.get("task"), robot.footprint, f"{where}: row {label!r}")
        for config in configs:
            for index in range(trials_per_cell):
                cell = f"{label}|{config.name}"
                scenario = Scenario(
                    world=world, variant=variant, task=entry.get("task"), local_planner=config,
                    global_planner=ComponentConfig(gp_plugin, gp_params), simulator=ComponentConfig(sim_plugin, sim_params),
                    seed=derive_seed(base_seed, label, index), plan_seed=derive_plan_seed(base_seed, label),
                    settings=settings, robot=spec.get("robot"), payload_mass=spec.get("payload_mass"),
                    metrics=tuple(metrics) if metrics is not None else None,
                )
                trials.append(PlannedTrial(f"{cell}#{index}", cell, label, index, scenario))
    return Campaign(str(spec.get("name", source.stem if source else "campaign")), dict(raw), tuple(trials), source)


def _rows(entry: Mapping[str, Any], registry: Registry, where: str) -> list[tuple[str, Mapping[str, Any]]]:
    """The rows (label, scenario entry naming one world) of a scenario entry: itself, or one per registered
    world its pattern matches, in name order, kept when every ``difficulty`` measure lies in its range."""
    pattern, variant = entry["world"], entry.get("variant", "static")
    if not any(c in pattern for c in "*?["):
        if "difficulty" in entry:
            raise UserError(f"{where}: difficulty selects among the worlds of a pattern (barn_*), not one world")
        return [(entry.get("label", f"{pattern}/{variant}"), entry)]
    names = [n for n in sorted(registry.names("world")) if fnmatch.fnmatchcase(n, pattern)]
    if not names:
        known = ", ".join(sorted(registry.names("world")))
        raise UserError(f"{where}: no world matches {pattern!r}; choose from: {known}")
    ranges = entry.get("difficulty", {})
    kept = [n for n in names if _within(registry, n, ranges, where)]
    if not kept:
        raise UserError(f"{where}: none of the {len(names)} worlds matching {pattern!r} lies in the difficulty "
                        f"ranges {ranges}")
    prefix = f"{entry['label']}:" if "label" in entry else ""
    return [(f"{prefix}{n}/{variant}", {**entry, "world": n}) for n in kept]


def _within(registry: Registry, name: str, ranges: Mapping[str, list[float]], where: str) -> bool:
    """Whether world ``name``'s difficulty measures lie in ``ranges`` ({measure: [min, max]})."""
    if not ranges:
        return True
    measures = carried_difficulty(registry.world(name))
    for measure, (low, high) in ranges.items():
        if measure not in measures:
            raise UserError(f"{where}: difficulty: "
                            + unknown_name_message(f"measure of world {name!r}", measure, sorted(measures)))
        if not low <= measures[measure] <= high:
            return False
    return True


def campaign_world_folders(path: FsPath | str | None) -> tuple[str, ...]:
    """The folders of world files a campaign file names (``worlds``), resolved against its folder."""
    if path is None:
        return ()
    path = FsPath(path)
    spec = read_yaml(path)
    folders = spec.get("worlds", []) if isinstance(spec, Mapping) else []
    if not isinstance(folders, list) or not all(isinstance(f, str) for f in folders):
        raise UserError(f"{path}: worlds: must be a list of folders")
    return tuple(str((path.parent / f).resolve()) for f in folders)


def load_campaign(path: FsPath | str | None, registry: Registry, planners: tuple[str, ...] = (),
                  max_trials: int = MAX_TRIALS) -> Campaign:
    """The campaign in ``path`` (default: the built-in one), with the local-planner plugins ``planners``
    added as configurations of their own, with their defaults."""
    path = FsPath(path) if path else default_campaign_path()
    spec = read_yaml(path)
    if planners:
        listed = spec.get("planners")
        spec["planners"] = {**(listed if isinstance(listed, Mapping) else {}), **{name: name for name in planners}}
    return parse_campaign(spec, registry, path, max_trials)
