"""The ``lpbench`` command line.

click parses the commands; every user mistake ends in one line on stderr and exit code 2.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import click
import numpy as np
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table
from rich.text import Text

from . import __version__, checks, results
from .campaign import MAX_TRIALS, campaign_world_folders, load_campaign
from .compare import Comparison, Gate, GateCheck, compare, gate_checks
from .components import KINDS, MetricValue
from .errors import DuplicateComponentError, UserError
from .executor import (DEFAULT_TRIAL_LIMIT_S, ClusterFault, DaskExecutor, Executor, LocalExecutor, pending_trials,
                       run_campaign)
from .grading import by_bin, graded
from .names import unknown_name_message
from .outcome import Outcome
from .params import parse_assignments, read_param_file
from .registry import Registry, kind_label
from .results import ResultsStore, StoreWriteError, TrialRecord
from .robot import load_robot
from .runner import component_configs, resolve, run_trial
from .scenario import ComponentConfig, RunSettings, Scenario
from .store_owner import SINGLE_TRIALS, Claim
from .printed_compare import print_comparison
from .printed_summary import chosen_metrics, make_console, metric_options, print_report_line, print_summary
from .summary import HEADLINE, SIGNIFICANCE, format_number, summarise_wide
from .worker import registry_for
from .world_measures import carried_difficulty
from .worlds import check_task_room

if TYPE_CHECKING:
    from .campaign import PlannedTrial
    from .tune import Candidate, TuneSummary

EXIT_USAGE = 2


def _registry(plugin_modules: tuple[str, ...] = (), world_folders: tuple[str, ...] = ()) -> Registry:
    registry = registry_for(plugin_modules, world_folders)
    for failure in registry.failures:
        click.echo(f"lpbench: warning: {failure}", err=True)
    return registry


def _campaign_registry(campaign: Path | None, plugin_modules: tuple[str, ...],
                       world_folders: tuple[str, ...] = ()) -> Registry:
    """The registry a campaign runs with: the installed plugins, the ``--plugin`` modules, the ``--worlds``
    folders and the folders the campaign file names (``worlds``)."""
    folders = dict.fromkeys([*(str(Path(f).resolve()) for f in world_folders), *campaign_world_folders(campaign)])
    return _registry(plugin_modules, tuple(folders))


worlds_option = click.option("--worlds", "world_folders", multiple=True, metavar="DIR",
                             help="Also offer the world files (*.yaml) of this folder, e.g. generated ones "
                                  "(repeatable).")
"""The ``--worlds DIR`` option of the commands that take worlds."""


def _echo_json(data: Any) -> None:
    click.echo(json.dumps(data, indent=2, allow_nan=False, default=_json_default))


def _json_default(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="lpbench")
def cli() -> None:
    """Benchmark local motion planners for mobile manipulators in simulation."""


@cli.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
@click.option("--plugin", "plugin_modules", multiple=True, metavar="MODULE",
              help="Also load this importable module as a plugin (repeatable).")
def plugins(as_json: bool, plugin_modules: tuple[str, ...]) -> None:
    """List every registered component by kind, with its distribution, version and whether its code
    imports (a component whose code cannot be imported is listed as broken, with the import error)."""
    registry = _registry(plugin_modules)
    data: dict[str, Any] = {
        kind: [
            {"name": e.component.name, "description": e.component.description, "plugin": e.plugin.name,
             "distribution": e.plugin.distribution, "version": e.plugin.version,
             "error": e.component.import_error()}
            for e in registry.entries(kind)
        ]
        for kind in KINDS
    }
    for entry in (e for kind in KINDS for e in data[kind]):
        entry["status"] = "broken" if entry["error"] else "ok"
    data["failures"] = [{"plugin": f.name, "distribution": f.distribution, "reason": f.reason} for f in registry.failures]
    if as_json:
        _echo_json(data)
        return
    table = Table("kind", "name", "distribution", "version", "status", "description")
    for kind in KINDS:
        for entry in data[kind]:
            status, text = ("ok", entry["description"]) if not entry["error"] else (
                "[bold red]broken[/]", f"cannot import its code: {escape(entry['error'])}")
            table.add_row(kind_label(kind), entry["name"], entry["distribution"], entry["version"], status, text)
    make_console().print(table)


@cli.group(invoke_without_command=True)
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
@worlds_option
@click.pass_context
def worlds(ctx: click.Context, as_json: bool, world_folders: tuple[str, ...]) -> None:
    """List the worlds with their variants and tasks (generated ones with their difficulty measures); the
    subcommands write worlds."""
    if ctx.invoked_subcommand is not None:
        return
    registry = _registry(world_folders=world_folders)
    data = []
    for name in registry.names("world"):
        world = registry.world(name)
        entry = {
            "name": world.name,
            "description": world.description,
            "bounds": list(world.bounds),
            "variants": {v.name: v.description for v in world.variants.values()},
            "tasks": [{"name": t.name, "start": [t.start.x, t.start.y, t.start.yaw],
                       "goal": [t.goal.x, t.goal.y, t.goal.yaw], "route_length": t.route_length}
                      for t in world.tasks],
        }
        difficulty = carried_difficulty(world)
        if difficulty:
            entry["difficulty"] = difficulty
        data.append(entry)
    if as_json:
        _echo_json(data)
        return
    table = Table("world", "variants", "tasks (route length)", "description")
    for w in data:
        tasks = ", ".join(f"{t['name']} ({t['route_length']} m)" for t in w["tasks"])
        table.add_row(w["name"], ", ".join(w["variants"]), tasks, w["description"])
    make_console().print(table)


@worlds.command(name="generate")
@click.argument("kind")
@click.option("--count", type=click.IntRange(min=1), required=True, help="How many worlds.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed: the same gives the same files.")
@click.option("--out", type=click.Path(path_type=Path), required=True, help="Folder to write them into.")
def worlds_generate(kind: str, count: int, seed: int, out: Path) -> None:
    """Write COUNT generated worlds of KIND (barn, office or warehouse) into --out, one task each with a
    route for the robot's footprint, with their difficulty measures and an index.json."""
    from .generate import generate, write_worlds

    for path in write_worlds(generate(kind, count, seed), out):
        click.echo(path)


@worlds.command(name="import-barn")
@click.argument("grids", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), required=True, help="Folder to write the worlds into.")
def worlds_import_barn(grids: tuple[Path, ...], out: Path) -> None:
    """Turn BARN's published 30 x 30 occupancy grids (.npy files) into worlds of this format in --out."""
    from .generate import import_barn, write_worlds

    for path in write_worlds(import_barn(list(grids)), out):
        click.echo(path)


def trial_summary(record: TrialRecord) -> dict[str, Any]:
    """The ``lpbench trial --json`` document."""
    trace = record.trace
    compute_ms = trace.cycles.get("compute_s", np.empty(0)) * 1e3
    sim_time = trace.sim_time_s

    def pct(q: float) -> float | None:
        return _finite(float(np.percentile(compute_ms, q))) if len(compute_ms) else None

    return {
        "outcome": trace.outcome.outcome.value,
        "message": trace.outcome.message,
        "metrics": {k: _finite(v) for k, v in sorted(record.metrics.items())},
        "sim_time_s": sim_time,
        "wall_time_s": trace.wall_time_s,
        "real_time_factor": _finite(sim_time / trace.wall_time_s) if trace.wall_time_s > 0 else None,
        "planner_cycle_ms": {"p50": pct(50), "p95": pct(95), "max": pct(100)},
        "seed": record.scenario.seed,
        "replans": [{"t": plan.t - trace.t_goal_received, "reason": plan.reason, "planning_time_s": plan.planning_time_s}
                    for plan in trace.plans[1:]],
        "recoveries": [{**r, "t": r["t"] - trace.t_goal_received, "t_end": r["t_end"] - trace.t_goal_received}
                       for r in trace.meta.get("recoveries", [])],
        "failed_replans": [{**r, "t": r["t"] - trace.t_goal_received} for r in trace.meta.get("failed_replans", [])],
        "params": trace.meta.get("params", {}),
        "components": trace.meta.get("components", {}),
        "versions": dict(record.versions),
        "metric_errors": trace.meta.get("metric_errors", []),
    }


@cli.command()
@click.option("--world", required=True, help="World name (see `lpbench worlds`).")
@click.option("--variant", default="static", show_default=True, help="Variant of the world.")
@click.option("--task", default=None, help="Task of the world (default: its first).")
@click.option("--planner", default="dwb", show_default=True, help="Local planner plugin.")
@click.option("--global-planner", default="ompl", show_default=True, help="Global planner plugin.")
@click.option("--simulator", default="pybullet", show_default=True, help="Simulator plugin.")
@click.option("--seed", default=0, show_default=True, type=int, help="Seed of every noise source.")
@click.option("--plan-seed", default=0, show_default=True, type=int,
              help="Seed of the initial global path (a campaign derives it from the scenario).")
@click.option("--set", "assignments", multiple=True, metavar="KEY=VALUE",
              help="A local-planner parameter (repeatable); 'sim.KEY', 'global.KEY' and 'run.KEY' set the "
                   "simulator's, global planner's and runner's.")
@click.option("--params", "params_file", type=click.Path(path_type=Path), default=None,
              help="Local-planner parameter file (nav2 / teb YAML accepted).")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="Store the trial in DIR/results.db and write its page into DIR/trials.")
@click.option("--plugin", "plugin_modules", multiple=True, metavar="MODULE",
              help="Also load this importable module as a plugin (repeatable).")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@click.option("--traceback", "-v", "show_traceback", is_flag=True,
              help="When a component's code raised, print the full traceback on stderr.")
@worlds_option
def trial(world: str, variant: str, task: str | None, planner: str, global_planner: str, simulator: str, seed: int,
          plan_seed: int, assignments: tuple[str, ...], params_file: Path | None, out: Path | None,
          plugin_modules: tuple[str, ...], as_json: bool, show_traceback: bool, world_folders: tuple[str, ...]) -> None:
    """Run one trial in this process.

    Exits 0 when the trial ran (whatever its outcome), 1 when a component's code raised (outcome
    ``error``: the message names the component and where it raised), 2 on a mistake in the input."""
    registry = _registry(plugin_modules, world_folders)
    values = parse_assignments(assignments)
    groups: dict[str, dict[str, Any]] = {"": {}, "sim": {}, "global": {}, "run": {}}
    for key, value in values.items():
        prefix, _, rest = key.partition(".")
        if prefix in groups and prefix and rest:
            groups[prefix][rest] = value
        else:
            groups[""][key] = value
    local_params = groups[""]
    if params_file is not None:
        local_params = {**read_param_file(params_file, registry.get("local_planner", planner).defaults), **local_params}
    scenario = Scenario(
        world=world, variant=variant, task=task, seed=seed, plan_seed=plan_seed,
        local_planner=ComponentConfig(planner, local_params),
        global_planner=ComponentConfig(global_planner, groups["global"]),
        simulator=ComponentConfig(simulator, groups["sim"]),
        settings=RunSettings.from_mapping(groups["run"]),
    )
    for kind, config in component_configs(scenario).items():  # a mistake in them stops before --out is made
        resolve(registry, kind, config)
    robot = load_robot()
    check_task_room(registry.world(world), variant, task, robot.footprint, "lpbench trial")
    cell = f"{world}/{variant}|{planner}"
    key = f"{cell}#seed={seed}"
    with (ResultsStore(out) if out is not None else contextlib.nullcontext()) as store:  # locked until stored
        if store is not None:
            store.admit(SINGLE_TRIALS)
            if key in store.keys():
                raise UserError(f"{store.path} already holds this trial ({key}); choose another --out or --seed")
        result = run_trial(scenario, registry, robot)
        record = TrialRecord(key, "trial", cell, 0, scenario, result.trace, result.metrics, result.versions)
        if store is not None:
            store.set_owner(SINGLE_TRIALS.owner)
            store.add(record)
    for fault in registry.trial_finished(record):
        click.echo(f"lpbench: warning: {fault}", err=True)
    summary = trial_summary(record)
    if as_json:
        _echo_json(summary)
    else:
        click.echo(f"{summary['outcome']}: {summary['message']}")
        table = Table("metric", "value")
        for name, value in summary["metrics"].items():
            table.add_row(name, "—" if value is None else f"{value:.4g}")
        make_console().print(table)
    if out is not None:
        page = _build_trial_page(out, key, registry)
        if not as_json:
            print_report_line(make_console(), page, "trial page")
    for note in summary["metric_errors"]:
        click.echo(f"lpbench: warning: {note}", err=True)
    if record.outcome.outcome is Outcome.ERROR:
        if show_traceback and "traceback" in record.trace.meta:
            click.echo(str(record.trace.meta["traceback"]), err=True, nl=False)
        sys.exit(1)


def executor_options(command: Callable[..., None]) -> Callable[..., None]:
    """``--workers``, ``--scheduler``, ``--dask-local`` and ``--trial-limit``: where trials run, and for how
    long at most (``lpbench run``, ``lpbench tune``)."""
    for option in reversed((
        click.option("--workers", type=click.IntRange(min=1), default=None, help="Local worker processes [all cores]."),
        click.option("--scheduler", default=None, metavar="ADDRESS", help="Run on a Dask cluster (tcp://host:8786)."),
        click.option("--dask-local", type=click.IntRange(min=1), default=None, metavar="N",
                     help="Start a Dask LocalCluster of N workers and run on it."),
        click.option("--trial-limit", type=click.FloatRange(min=1.0), default=DEFAULT_TRIAL_LIMIT_S, show_default=True,
                     help="Wall-clock seconds a trial may take before it is killed and recorded as an error."),
    )):
        command = option(command)
    return command


def _executor(workers: int | None, scheduler: str | None, dask_local: int | None) -> Callable[[], Executor]:
    """What starts the executor that :func:`executor_options` chose; the options are checked now."""
    if scheduler and dask_local:
        raise click.UsageError("--scheduler and --dask-local exclude each other")
    if scheduler or dask_local:
        return functools.partial(DaskExecutor, scheduler, dask_local)
    return functools.partial(LocalExecutor, workers)


@cli.command()
@click.argument("campaign", required=False, type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), default=Path("lpbench-out"), show_default=True,
              help="Output folder (results.db, report.html).")
@click.option("--resume", is_flag=True, help="Run only the trials missing from --out.")
@click.option("--extend", is_flag=True,
              help="Add this campaign's new planners, scenarios and trials to the campaign of the same name in "
                   "--out, whose stored trials it must plan unchanged; runs only what is missing, as --resume.")
@executor_options
@click.option("--plugin", "plugin_modules", multiple=True, metavar="MODULE",
              help="Also load this importable module as a plugin (repeatable).")
@click.option("--planner", "planners", multiple=True, metavar="NAME",
              help="Also benchmark this local-planner plugin, with its defaults (repeatable).")
@click.option("--no-report", is_flag=True, help="Do not write DIR/report.html.")
@click.option("--max-trials", type=click.IntRange(min=1), default=MAX_TRIALS, show_default=True,
              help="Refuse a campaign that expands to more trials than this.")
@worlds_option
@metric_options
def run(campaign: Path | None, out: Path, resume: bool, extend: bool, workers: int | None, scheduler: str | None,
        dask_local: int | None, trial_limit: float, plugin_modules: tuple[str, ...], planners: tuple[str, ...],
        no_report: bool, max_trials: int, world_folders: tuple[str, ...], metrics: tuple[str, ...],
        every_metric: bool) -> None:
    """Run a campaign (default: the built-in quick campaign), print its summary, write its report."""
    start_executor = _executor(workers, scheduler, dask_local)
    registry = _campaign_registry(campaign, plugin_modules, world_folders)
    spec = load_campaign(campaign, registry, planners, max_trials)
    values = registry.metric_values()
    chosen_metrics(metrics, every_metric, values, values)  # an unknown --metric fails before any trial runs
    console = make_console(stderr=True)
    claim = Claim.of_campaign(spec, registry)
    resume = resume or extend
    with ResultsStore(out) as store:
        store.admit(claim, extend=extend)
        todo = len(pending_trials(spec, store, resume))
        store.set_owner(claim.owner)
        executor = start_executor()
        failed = 0
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("failed {task.fields[failed]}"),
                   TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
        try:
            with Progress(*columns, console=console, transient=False) as bar:
                task = bar.add_task(spec.name, total=todo, failed=0)

                def progress(planned: Any, record: TrialRecord) -> None:
                    nonlocal failed
                    failed += not record.trace.succeeded
                    if not record.trace.succeeded:
                        bar.console.print(f"{planned.key}: {record.outcome.outcome.value}: {record.outcome.message}")
                    bar.update(task, advance=1, failed=failed)

                done = run_campaign(spec, registry, store, executor, resume=resume, limit_s=trial_limit,
                                    plugin_modules=plugin_modules, progress=progress)
        finally:
            executor.close()
    for fault in done.hook_faults:
        click.echo(f"lpbench: warning: {fault}", err=True)
    console.print(f"{done.ran} trials run ({done.failed} did not succeed), {done.skipped} already stored, "
                  f"{len(spec.trials)} in the campaign; results in {out / results.DB_NAME}")
    _print_summary(out, registry, metrics, every_metric)
    if not no_report:
        print_report_line(make_console(), _build_report(out, registry))


def _build_report(folder: Path, registry: Registry, out: Path | None = None) -> Path:
    """The report builder, imported when needed: plotly and jinja2 take a while to import."""
    from lpbench_reports import build_report

    return build_report(folder, registry, out)


def _build_trial_page(folder: Path, key: str, registry: Registry, out: Path | None = None) -> Path:
    """The trial page builder, imported when needed (jinja2)."""
    from lpbench_reports import build_trial_page

    return build_trial_page(folder, key, registry, out)


@cli.command()
@click.argument("folder", type=click.Path(path_type=Path))
@click.option("--trial", "key", default=None, metavar="KEY", help="Only the page of this stored trial.")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="Where to write it [FOLDER/report.html; a trial's page: FOLDER/trials/trial-KEY-HASH.html].")
def report(folder: Path, key: str | None, out: Path | None) -> None:
    """Build the HTML report of the trials stored in FOLDER, and each trial's page (FOLDER/trials)."""
    results.open(folder).close()  # a folder without results is a user error, before any work
    registry = _registry()
    click.echo(_build_trial_page(folder, key, registry, out) if key is not None else _build_report(folder, registry, out))


@cli.command()
@click.argument("folder", type=click.Path(path_type=Path))
@click.option("--trial", "key", default=None, metavar="KEY", help="The stored trial to export [every one].")
@click.option("--format", "fmt", default="mcap", show_default=True, help="mcap: ROS 2 messages for Foxglove.")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="The file (with --trial) or folder to write [FOLDER/trials].")
def export(folder: Path, key: str | None, fmt: str, out: Path | None) -> None:
    """Write stored trials in another format: MCAP (/tf, /odom, /scan/..., /plan, /local_plan, /cmd_vel,
    end-effector points, obstacle markers, in sim time) opens in Foxglove Studio or with ros2 bag play."""
    from .export import export as export_trials

    for path in export_trials(folder, fmt, _registry(), key, out):
        click.echo(path)


def _print_summary(folder: Path, registry: Registry, metrics: tuple[str, ...], every_metric: bool,
                   as_json: bool = False) -> None:
    values = registry.metric_values()
    with results.open(folder) as stored:
        wide = stored.metrics_wide()
        chosen = chosen_metrics(metrics, every_metric, stored.metrics["name"], values)
    grading = None if as_json or wide.empty else graded(wide)  # JSON keeps every scenario on its own
    summary = summarise_wide(wide if grading is None else by_bin(wide, grading), chosen)
    if as_json:
        _echo_json(summary.to_json_dict())
    elif summary.empty:
        click.echo("no trials stored")
    else:
        print_summary(make_console(), summary, values, grading.where(listing=True) if grading is not None else None)


@cli.command()
@click.argument("folder", type=click.Path(path_type=Path))
@metric_options
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def show(folder: Path, metrics: tuple[str, ...], every_metric: bool, as_json: bool) -> None:
    """Summarise FOLDER's trials in the paper's Table I layout, with outcome counts and paired tests."""
    _print_summary(folder, _registry(), metrics, every_metric, as_json)
    report = folder / results.REPORT_NAME
    if report.exists() and not as_json:
        print_report_line(make_console(), report)


def _compared_metrics(requested: tuple[str, ...], gates: list[Gate], stored: set[str],
                      values: dict[str, MetricValue]) -> list[str]:
    """The metric values ``lpbench compare`` compares: the ``requested`` ones (else Table I's), then every
    gated one, each stored on both sides."""
    for gate in gates:
        if gate.metric not in stored:
            raise UserError("--fail-on: " + unknown_name_message("metric value", gate.metric, stored))
    chosen = chosen_metrics(requested, False, stored, values)
    return [m for m in dict.fromkeys([*chosen, *(g.metric for g in gates)]) if m in stored]


def _store_side(path: Path, stored: results.Results, wide: Any) -> dict[str, Any]:
    return {"path": str(path), "campaign": (stored.info().get("campaign") or {}).get("name"), "trials": len(wide)}


def _report_gate(checks: list[GateCheck]) -> None:
    """Tell on stderr what the gate found, warning of checks that cannot fail; exit 1 when one failed."""
    for metric in dict.fromkeys(c.metric for c in checks if c.better not in ("lower", "higher")):
        click.echo(f"lpbench: warning: --fail-on {metric}: it has no better-direction, so it never counts as worse",
                   err=True)
    for c in checks:
        if c.better in ("lower", "higher") and not c.reachable:
            click.echo(f"lpbench: warning: --fail-on {c.metric}: {c.scenario} · {c.planner} has {c.n_pairs} pairs "
                       f"where both succeeded, fewer than the {c.pairs_needed} it needs for p < {SIGNIFICANCE} (Holm "
                       f"over {c.family} gated): it cannot fail", err=True)
    worse = [c for c in checks if c.worse]
    for check in worse:
        click.echo(f"lpbench: gate failed: {check.describe()}", err=True)
    if worse:
        sys.exit(1)
    click.echo(f"lpbench: gate passed: no --fail-on metric value got significantly worse ({len(checks)} check"
               f"{'' if len(checks) == 1 else 's'})", err=True)


def _build_compare_page(out: Path, comparison: Comparison, values: dict[str, MetricValue],
                        sides: tuple[dict[str, Any], dict[str, Any]], checks: list[GateCheck] | None) -> Path:
    """The comparison page builder, imported when needed (jinja2)."""
    from lpbench_reports.compare_page import write_compare_page

    return write_compare_page(out, comparison, values, sides, checks)


@cli.command(name="compare")
@click.argument("a", type=click.Path(path_type=Path))
@click.argument("b", type=click.Path(path_type=Path))
@click.option("--metric", "metrics", multiple=True, metavar="NAME",
              help="A metric value to compare (repeatable) [the paper's Table I columns]; --fail-on ones are added.")
@click.option("--all", "every_row", is_flag=True, help="Print every metric value, not only those that differ.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of tables.")
@click.option("--html", type=click.Path(path_type=Path), default=None, metavar="FILE",
              help="Also write the comparison as a self-contained HTML page.")
@click.option("--fail-on", "fail_on", multiple=True, metavar="METRIC[:SCENARIO]",
              help="Exit 1 when METRIC got significantly worse (in SCENARIO, or in any) (repeatable).")
def compare_command(a: Path, b: Path, metrics: tuple[str, ...], every_row: bool, as_json: bool, html: Path | None,
                    fail_on: tuple[str, ...]) -> None:
    """Compare the trials stored in B with those in A (say, after and before a planner change).

    Trials pair by scenario, planner label and seed. Per scenario x planner x metric value: B − A over
    the pairs where both succeeded, its 95 % bootstrap CI, the Wilcoxon signed-rank p with Holm's
    correction over the metric values, the rank-biserial effect, and the success counts; trials on one
    side only are listed. Exits 1 when a --fail-on metric value got significantly worse by its
    better-direction, 0 otherwise, 2 on a mistake in the input."""
    registry = _registry()
    values = registry.metric_values()
    gates = [Gate.parse(text) for text in fail_on]
    with results.open(a) as stored_a, results.open(b) as stored_b:
        wide_a, wide_b = stored_a.metrics_wide(), stored_b.metrics_wide()
        sides = _store_side(a, stored_a, wide_a), _store_side(b, stored_b, wide_b)
        stored = set(stored_a.metrics["name"]) & set(stored_b.metrics["name"])
    compared = _compared_metrics(metrics, gates, stored, values)
    comparison = compare(wide_a, wide_b, compared, {m: v.better for m, v in values.items()}, (str(a), str(b)))
    checks = gate_checks(comparison, gates)
    if as_json:
        _echo_json({"a": sides[0], "b": sides[1], **comparison.to_json_dict(),
                    "gate": [c.to_json_dict() for c in checks] if gates else None})
    else:
        print_comparison(make_console(), comparison, values, sides, every_row)
    if html is not None:
        page = _build_compare_page(html, comparison, values, sides, checks if gates else None)
        if not as_json:
            print_report_line(make_console(), page, "comparison")
    if gates:
        _report_gate(checks)


class TuneBar:
    """The progress of ``lpbench tune``: candidates finished of N, the best score so far and the running
    candidate's trials on one bar, and a line per candidate as it finishes."""

    def __init__(self, bar: Progress, total: int, done: int, best: Candidate | None, objective: MetricValue) -> None:
        self.bar, self.objective = bar, objective
        self.task = bar.add_task("candidates", total=total, completed=done, best=self.best_text(best), running="")
        self.label, self.pending, self.stored = "", 0, 0

    @staticmethod
    def best_text(best: Candidate | None) -> str:
        return f"{format_number(best.value)} ({best.label})" if best is not None and best.value is not None else "—"

    def started(self, label: str, pending: int) -> None:
        self.label, self.pending, self.stored = label, pending, 0
        self.bar.update(self.task, running=f"{label}: 0/{pending} trials")

    def trial_stored(self, planned: PlannedTrial, record: TrialRecord) -> None:
        self.stored += 1
        self.bar.update(self.task, running=f"{self.label}: {self.stored}/{self.pending} trials")

    def finished(self, candidate: Candidate, best: Candidate | None) -> None:
        self.bar.console.print(Text(candidate.describe(self.objective)))
        self.bar.update(self.task, advance=1, best=self.best_text(best), running="")


def _print_tune(summary: TuneSummary, registry: Registry, ran: int) -> None:
    """Print what the tune found and write its files: best_params.yaml, the best candidate against the base
    (printed, and best_vs_base.html) and tune.html; exit 1 when no candidate could be scored."""
    from lpbench_reports.tune_page import write_tune_page

    from .tune import BEST_PARAMS, COMPARISON, REPORT, STUDY_DB, paired_trials, write_best_params

    console, setup, best, base = make_console(), summary.setup, summary.best, summary.base
    console.print(Text(f"{len(summary.candidates)} candidates ({ran} run now); trials in "
                       f"{summary.folder / results.DB_NAME}, the study in {summary.folder / STUDY_DB}"))
    comparison = None
    if best is not None:
        console.print(Text(f"best: {best.describe(setup.objective)}"))
        path = write_best_params(summary, registry)
        console.print(Text(f"best parameters: {path} (lpbench trial --planner {setup.plugin} --params {path} ...)"),
                      soft_wrap=True)
    if best is not None and base is not None and best.number != base.number:
        values = registry.metric_values()
        a, b = paired_trials(summary, (base.number, best.number))
        metrics = [m for m in dict.fromkeys([setup.objective.name, *HEADLINE]) if m in a.columns and m in b.columns]
        found = compare(a, b, metrics, {m: v.better for m, v in values.items()}, ("the base", "the best"))
        sides = ({"path": f"{base.label} (the base)", "campaign": setup.name, "trials": base.trials},
                 {"path": f"{best.label} (the best)", "campaign": setup.name, "trials": best.trials})
        print_comparison(console, found, values, sides)
        comparison = _build_compare_page(summary.folder / COMPARISON, found, values, sides, None).name
    elif best is not None and base is not None:
        console.print("no candidate scored better than the base")
    print_report_line(console, write_tune_page(summary.folder / REPORT, summary, comparison), "tune report")
    if best is None:
        click.echo(f"lpbench: error: no candidate could be scored: no trial of any candidate succeeded with a finite "
                   f"{setup.objective.name}; no {summary.folder / BEST_PARAMS} written", err=True)
        sys.exit(1)


@cli.command(name="tune")
@click.argument("campaign", type=click.Path(path_type=Path))
@click.option("--planner", required=True, metavar="NAME",
              help="The campaign's planner label to tune, or a local-planner plugin (from its defaults).")
@click.option("--space", "space_file", required=True, type=click.Path(path_type=Path), metavar="FILE",
              help="The parameters to search: name -> {low, high[, log, step]} or {choices: [...]} (YAML).")
@click.option("--objective", required=True, metavar="METRIC",
              help="The metric value whose mean over the trials to minimise (better: lower) or maximise (higher).")
@click.option("--n-trials", "n_trials", required=True, type=click.IntRange(min=1), metavar="N",
              help="Candidates in all, the base (candidate 0) and those already in --out included.")
@click.option("--seed", default=0, show_default=True, type=int, help="Seed of the TPE sampler.")
@click.option("--out", type=click.Path(path_type=Path), default=Path("lpbench-tune"), show_default=True,
              help="Output folder (results.db, study.db, best_params.yaml, tune.html); the same command resumes it.")
@executor_options
@click.option("--plugin", "plugin_modules", multiple=True, metavar="MODULE",
              help="Also load this importable module as a plugin (repeatable).")
def tune_command(campaign: Path, planner: str, space_file: Path, objective: str, n_trials: int, seed: int, out: Path,
                 workers: int | None, scheduler: str | None, dask_local: int | None, trial_limit: float,
                 plugin_modules: tuple[str, ...]) -> None:
    """Search a local planner's parameters with Optuna (TPE) for the best mean of METRIC over CAMPAIGN's
    scenarios and trials: each candidate runs as a campaign, a failed trial scoring a penalty (see "Tuning
    a planner" in docs/campaigns.md). Writes best_params.yaml (nav2 layout, for --params) and tune.html.
    Exits 0 when done, 1 when no candidate could be scored, 2 on a mistake in the input."""
    from .tune import Tuning, prepare

    start_executor = _executor(workers, scheduler, dask_local)
    registry = _campaign_registry(campaign, plugin_modules)
    setup = prepare(campaign, registry, planner, space_file, objective, seed, n_trials)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn(f"best {escape(setup.objective.name)} {{task.fields[best]}}"),
               TextColumn("{task.fields[running]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Tuning(setup, registry, out) as tuning:
        executor = start_executor()
        try:
            with Progress(*columns, console=make_console(stderr=True)) as bar:
                progress = TuneBar(bar, n_trials, min(tuning.finished, n_trials), tuning.best(), setup.objective)
                ran = tuning.run(n_trials, executor, limit_s=trial_limit, plugin_modules=plugin_modules,
                                 progress=progress)
        except KeyboardInterrupt:
            click.echo(f"lpbench: tune: {tuning.finished} of {n_trials} candidates finished; the same command "
                       "resumes it", err=True)
            raise
        finally:
            executor.close()
        summary = tuning.summary()
    _print_tune(summary, registry, ran)


@cli.command()
@click.argument("name")
@click.option("--plugin", "plugin_modules", multiple=True, metavar="MODULE",
              help="Also load this importable module as a plugin (repeatable).")
def check(name: str, plugin_modules: tuple[str, ...]) -> None:
    """Run the conformance checks on the component NAME (of every kind it is registered under)."""
    registry = _registry(plugin_modules)
    kinds = checks.kinds_of(registry, name)
    if not kinds:
        registry.get("local_planner", name)  # raises the "did you mean" error
    failed = False
    for kind in kinds:
        problems = checks.check(registry, kind, name)
        label = f"{kind_label(kind)} {name!r}"
        if problems:
            failed = True
            click.echo(f"{label}: {len(problems)} problem(s)")
            for problem in problems:
                click.echo(f"  - {problem}")
        else:
            click.echo(f"{label}: conforms")
    if failed:
        sys.exit(1)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it ends a command as Ctrl-C does: a run's executor stops
    its workers and the store is closed, keeping every trial stored so far."""


def _terminate(signum: int, frame: object) -> None:
    signal.signal(signal.SIGTERM, lambda *_: None)  # a repeated SIGTERM must not cut the clean-up short
    raise Terminated()


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI, turning user mistakes into one line on stderr and exit code 2, a store
    that refused a write or a Dask cluster that stopped running the trials into one line and exit code 1,
    and SIGINT and SIGTERM into 130 and 143."""
    signal.signal(signal.SIGTERM, _terminate)
    try:
        cli.main(args=argv, prog_name="lpbench", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except (click.exceptions.Abort, KeyboardInterrupt) as exc:  # click turns KeyboardInterrupt into Abort
        terminated = isinstance(exc, Terminated) or isinstance(exc.__cause__, Terminated)
        click.echo(f"lpbench: {'terminated' if terminated else 'interrupted'}; stored trials are kept "
                   "(lpbench run --resume runs the rest)", err=True)
        sys.exit(143 if terminated else 130)
    except click.ClickException as exc:
        click.echo(f"lpbench: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code if exc.exit_code != 1 else EXIT_USAGE)
    except (UserError, DuplicateComponentError) as exc:
        click.echo(f"lpbench: error: {exc}", err=True)
        sys.exit(EXIT_USAGE)
    except (StoreWriteError, ClusterFault) as exc:
        click.echo(f"lpbench: error: {exc}; the trials stored before it are kept", err=True)
        sys.exit(1)
