"""Campaign throughput and the cost of a trial outside its closed loop.

Prints ``name: value unit`` lines:

- per worker count (1 and 2, or those of ``--workers``) on the campaign: wall time (with ``--runs`` over
  2, the median, min and max), trials per minute, failed trials, and the CPU time (user + system) of the
  trial processes per trial; then the speed-up from 1 to 2 workers when both ran (the medians' ratio,
  and with several runs the lowest and highest ratio of one turn's runs). With several runs the worker
  counts take turns (1, 2, 1, 2, ...), so the machine's slow spells fall on each of them;
- per local planner: ``overhead_outside_loop``, a trial's wall time from handing its job to the
  executor to having its result, less its closed loop. The trial is the planner's first of the
  campaign cut to a single control cycle (``timeout`` of half a control period), less its global
  plans' and planner calls' recorded times; what is left is the process start (when cold), registry,
  world, component factories, simulator load, that one cycle's physics and sensing (a few ms),
  metrics and the job's round trip. ``cold`` is the first trial of a new executor; ``warm`` the
  median, min and max over the trials of one worker that ran the same trial before; ``retuned`` the
  median over trials of that worker that each change a numeric parameter, as a tuning run's candidates
  do (:data:`RETUNED`: TEB's ``weight_obstacle``; a planner not named there is skipped).

Usage: ``python benchmarks/campaign_speed.py [CAMPAIGN.yaml] [--repeat N] [--workers W]... [--runs R]
[--no-overhead] [--out DIR]`` (default: campaigns/quick.yaml, 10 warm trials per planner, 1 and 2 workers, one run
each, and the overhead). The worlds a campaign names (``worlds:``) are offered as ``lpbench run`` offers
them: ``python benchmarks/campaign_speed.py campaigns/barn.yaml --workers 2 --runs 2 --no-overhead`` times
BARN's campaign; ``--out`` keeps the last run's results for ``lpbench show`` and ``lpbench report``. The machine is noisy: repeat, and read the spread and the CPU times.
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import statistics
import tempfile
import time
from pathlib import Path

from lpbench_core.campaign import Campaign, PlannedTrial, campaign_world_folders, load_campaign
from lpbench_core.executor import LocalExecutor, run_campaign
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore
from lpbench_core.runner import TrialResult
from lpbench_core.worker import TrialJob, registry_for

LIMIT_S = 900.0
"""Wall-clock limit (s) per trial."""


def children_cpu_s() -> float:
    """CPU time (s, user + system) of this process's finished child processes."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_run(campaign: Campaign, registry: Registry, workers: int, out: Path | None = None
              ) -> tuple[float, float, int, int]:
    """Wall time (s), trial processes' CPU time (s), trials run and failed of ``campaign`` on ``workers``,
    stored into a temporary folder, or into the new folder ``out``."""
    with tempfile.TemporaryDirectory() as scratch, ResultsStore(out or scratch) as store:
        cpu = children_cpu_s()
        executor = LocalExecutor(workers)
        started = time.perf_counter()
        try:
            run = run_campaign(campaign, registry, store, executor, limit_s=LIMIT_S)
        finally:
            executor.close()  # reaps the trial processes, so their CPU time counts
        return time.perf_counter() - started, children_cpu_s() - cpu, run.ran, run.failed


RETUNED = {"teb": "weight_obstacle"}
"""Per local planner plugin, the numeric parameter the ``retuned`` overhead changes from trial to trial."""


def one_cycle(planned: PlannedTrial) -> PlannedTrial:
    """``planned`` cut to a single control cycle."""
    settings = planned.scenario.settings
    short = dataclasses.replace(settings, timeout=0.5 * settings.control_period)
    return dataclasses.replace(planned, scenario=dataclasses.replace(planned.scenario, settings=short))


def retuned(planned: PlannedTrial, registry: Registry, k: int) -> PlannedTrial:
    """``planned`` with its planner's :data:`RETUNED` parameter scaled by ``1 + (k + 1) / 100``."""
    scenario = planned.scenario
    planner = scenario.local_planner
    name = RETUNED[planner.plugin]
    defaults = registry.get("local_planner", planner.plugin).defaults
    value = float({**defaults, **planner.params}[name]) * (1.0 + (k + 1) / 100.0)
    changed = dataclasses.replace(planner, params={**planner.params, name: value})
    return dataclasses.replace(planned, scenario=dataclasses.replace(scenario, local_planner=changed))


def overhead_s(executor: LocalExecutor, planned: PlannedTrial) -> float:
    """Wall time (s) of ``planned``'s job on ``executor`` outside the trial's loop."""
    started = time.perf_counter()
    ((_, result),) = list(executor.results([(planned, TrialJob(planned.scenario))], LIMIT_S))
    turnaround = time.perf_counter() - started
    assert isinstance(result, TrialResult), result
    trace = result.trace
    return turnaround - sum(p.planning_time_s for p in trace.plans) - float(trace.cycles["compute_s"].sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaign", nargs="?", type=Path, default=None)
    parser.add_argument("--repeat", type=int, default=10, help="warm trials per planner [10]")
    parser.add_argument("--workers", type=int, action="append", help="worker count to time (repeatable) [1, 2]")
    parser.add_argument("--runs", type=int, default=1, help="campaign runs per worker count [1]")
    parser.add_argument("--no-overhead", action="store_true", help="time the campaign only")
    parser.add_argument("--out", type=Path, help="keep the last run's results in this new folder")
    args = parser.parse_args()
    if args.out is not None and args.out.exists():
        parser.error(f"--out {args.out}: already exists")
    registry = registry_for((), campaign_world_folders(args.campaign))
    campaign = load_campaign(args.campaign, registry)

    counts = args.workers or [1, 2]
    runs: dict[int, list[tuple[float, float, int, int]]] = {workers: [] for workers in counts}
    for k in range(args.runs):  # the counts take turns, so a slow spell of the machine falls on each of them
        for workers in counts:
            last = workers == counts[-1] and k == args.runs - 1
            runs[workers].append(timed_run(campaign, registry, workers, args.out if last else None))
    walls = {}
    for workers, done in runs.items():
        wall = walls[workers] = statistics.median(r[0] for r in done)
        name = f"campaign.workers_{workers}"
        print(f"{name}.wall_time{'_median' if args.runs > 1 else ''}: {wall:.1f} s")
        if args.runs > 1:
            print(f"{name}.wall_time_min: {min(r[0] for r in done):.1f} s")
            print(f"{name}.wall_time_max: {max(r[0] for r in done):.1f} s")
        ran = sum(r[2] for r in done)
        print(f"{name}.trials_per_minute: {60.0 * ran / sum(r[0] for r in done):.2f} trials/min")
        print(f"{name}.cpu_time_per_trial: {sum(r[1] for r in done) / ran:.2f} s")
        print(f"{name}.failed: {max(r[3] for r in done)} trials")
    if {1, 2} <= walls.keys():
        print(f"campaign.speedup_1_to_2: {walls[1] / walls[2]:.2f} x")
        if args.runs > 1:
            turns = [one[0] / two[0] for one, two in zip(runs[1], runs[2])]
            print(f"campaign.speedup_1_to_2_per_turn_min: {min(turns):.2f} x")
            print(f"campaign.speedup_1_to_2_per_turn_max: {max(turns):.2f} x")
    if args.no_overhead:
        return

    firsts = {t.scenario.local_planner.name: t for t in reversed(campaign.trials)}
    for planner, planned in sorted(firsts.items()):
        executor = LocalExecutor(1)
        try:
            cold = overhead_s(executor, one_cycle(planned))
            warm = [overhead_s(executor, one_cycle(planned)) for _ in range(args.repeat)]
            tuned = [overhead_s(executor, one_cycle(retuned(planned, registry, k))) for k in range(args.repeat)
                     if planned.scenario.local_planner.plugin in RETUNED]
        finally:
            executor.close()
        name = f"trial.{planner}.overhead_outside_loop"
        print(f"{name}.cold: {cold:.3f} s")
        print(f"{name}.warm_median: {statistics.median(warm):.3f} s")
        print(f"{name}.warm_min: {min(warm):.3f} s")
        print(f"{name}.warm_max: {max(warm):.3f} s")
        if tuned:
            print(f"{name}.retuned_median: {statistics.median(tuned):.3f} s")


if __name__ == "__main__":
    main()
