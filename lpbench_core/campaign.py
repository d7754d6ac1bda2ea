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

import hashlib
import itertools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path as FsPath
from typing import Any, Mapping

from .errors import UserError
from .files import read_yaml
from .params import read_param_file
from .registry import Registry
from .scenario import ComponentConfig, RunSettings, Scenario

CAMPAIGN_KEYS = frozenset(
    {"name", "description", "base_seed", "trials", "scenarios", "planners", "grid", "settings", "simulator",
     "global_planner", "metrics", "robot", "payload_mass"}
)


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


def _component(entry: Any, where: str, base: FsPath) -> tuple[str, dict[str, Any], FsPath | None]:
    if isinstance(entry, str):
        return entry, {}, None
    if not isinstance(entry, Mapping) or "plugin" not in entry:
        raise UserError(f"{where}: expected a plugin name or a mapping with 'plugin'")
    unknown = set(entry) - {"plugin", "params", "params_file"}
    if unknown:
        raise UserError(f"{where}: unknown keys {', '.join(sorted(unknown))} (use plugin, params, params_file)")
    params_file = base / entry["params_file"] if "params_file" in entry else None
    return str(entry["plugin"]), dict(entry.get("params") or {}), params_file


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


def parse_campaign(spec: Mapping[str, Any], registry: Registry, source: FsPath | None = None) -> Campaign:
    """Expand a campaign mapping into its trials; names and parameters are checked against the registry."""
    where = str(source) if source else "campaign"
    base = source.parent if source else FsPath.cwd()
    unknown = set(spec) - CAMPAIGN_KEYS
    if unknown:
        raise UserError(f"{where}: unknown keys {', '.join(sorted(unknown))}")
    try:
        trials_per_cell = int(spec.get("trials", 1))
        base_seed = int(spec.get("base_seed", 0))
    except (TypeError, ValueError):
        raise UserError(f"{where}: trials and base_seed must be whole numbers") from None
    if trials_per_cell < 1:
        raise UserError(f"{where}: trials must be at least 1")
    settings = RunSettings.from_mapping(spec.get("settings") or {})
    sim_plugin, sim_params, _ = _component(spec.get("simulator", "pybullet"), f"{where}: simulator", base)
    gp_plugin, gp_params, _ = _component(spec.get("global_planner", "ompl"), f"{where}: global_planner", base)
    registry.get("simulator", sim_plugin).parameters(sim_params, f"{where}: simulator {sim_plugin!r}")
    registry.get("global_planner", gp_plugin).parameters(gp_params, f"{where}: global planner {gp_plugin!r}")
    metrics = tuple(spec["metrics"]) if spec.get("metrics") is not None else None
    for name in metrics or ():
        registry.metric(name)
    planners = spec.get("planners")
    scenarios = spec.get("scenarios")
    if not isinstance(planners, Mapping) or not planners:
        raise UserError(f"{where}: 'planners' must map labels to planner configurations")
    if not isinstance(scenarios, list) or not scenarios:
        raise UserError(f"{where}: 'scenarios' must be a non-empty list")
    grid = spec.get("grid") or {}
    configs: list[ComponentConfig] = []
    for label, entry in planners.items():
        plugin, params, params_file = _component(entry, f"{where}: planner {label!r}", base)
        component = registry.get("local_planner", plugin)
        if params_file is not None:
            params = {**read_param_file(params_file, component.defaults), **params}
        for swept_label, swept in _sweep(str(label), params, grid.get(label)):
            component.parameters(swept, f"{where}: planner {swept_label!r}")
            configs.append(ComponentConfig(plugin, swept, swept_label))
    trials: list[PlannedTrial] = []
    seen: set[str] = set()
    for entry in scenarios:
        try:
            world, variant = entry["world"], entry.get("variant", "static")
        except (TypeError, KeyError):
            raise UserError(f"{where}: each scenario needs at least 'world'") from None
        label = str(entry.get("label", f"{world}/{variant}"))
        if label in seen:
            raise UserError(f"{where}: scenario label {label!r} is used twice")
        seen.add(label)
        w = registry.world(world)
        w.instance(variant)
        w.task(entry.get("task"))
        for config in configs:
            for index in range(trials_per_cell):
                cell = f"{label}|{config.name}"
                scenario = Scenario(
                    world=world, variant=variant, task=entry.get("task"), local_planner=config,
                    global_planner=ComponentConfig(gp_plugin, gp_params), simulator=ComponentConfig(sim_plugin, sim_params),
                    seed=derive_seed(base_seed, label, index), plan_seed=derive_plan_seed(base_seed, label),
                    settings=settings, robot=spec.get("robot"),
                    payload_mass=spec.get("payload_mass"), metrics=metrics,
                )
                trials.append(PlannedTrial(f"{cell}#{index}", cell, label, index, scenario))
    return Campaign(str(spec.get("name", source.stem if source else "campaign")), dict(spec), tuple(trials), source)


def load_campaign(path: FsPath | str | None, registry: Registry, planners: tuple[str, ...] = ()) -> Campaign:
    """The campaign in ``path`` (default: the built-in one), with the local-planner plugins ``planners``
    added as configurations of their own, with their defaults."""
    path = FsPath(path) if path else default_campaign_path()
    spec = read_yaml(path)
    if planners:
        spec["planners"] = {**(spec.get("planners") or {}), **{name: {"plugin": name} for name in planners}}
    return parse_campaign(spec, registry, path)
