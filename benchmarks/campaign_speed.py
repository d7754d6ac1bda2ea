"""Campaign throughput and the cost of a trial outside its closed loop.

Prints ``name: value unit`` lines:

- per worker count (1 and 2) on the campaign: wall time, trials per minute, failed trials, and the CPU
  time (user + system) of the trial processes per trial; then the speed-up from 1 to 2 workers;
- per local planner: ``overhead_outside_loop``, a trial's wall time from handing its job to the
  executor to having its result, less its closed loop. The trial is the planner's first of the
  campaign cut to a single control cycle (``timeout`` of half a control period), less its global
  plans' and planner calls' recorded times; what is left is the process start (when cold), registry,
  world, component factories, simulator load, that one cycle's physics and sensing (a few ms),
  metrics and the job's round trip. ``cold`` is the first trial of a new executor; ``warm`` the
  median, min and max over the trials of one worker that ran the same trial before.

Usage: ``python benchmarks/campaign_speed.py [CAMPAIGN.yaml] [--repeat N]`` (default: campaigns/quick.yaml,
10 warm trials per planner). The machine is noisy: repeat, and read the spread and the CPU times.
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import statistics
import tempfile
import time
from pathlib import Path

from lpbench_core.campaign import Campaign, PlannedTrial, load_campaign
from lpbench_core.executor import LocalExecutor, run_campaign
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore
from lpbench_core.runner import TrialResult
from lpbench_core.worker import TrialJob

LIMIT_S = 900.0
"""Wall-clock limit (s) per trial."""


def children_cpu_s() -> float:
    """CPU time (s, user + system) of this process's finished child processes."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_run(campaign: Campaign, registry: Registry, workers: int) -> tuple[float, float, int, int]:
    """Wall time (s), trial processes' CPU time (s), trials run and failed of ``campaign`` on ``workers``."""
    with tempfile.TemporaryDirectory() as out, ResultsStore(out) as store:
        cpu = children_cpu_s()
        executor = LocalExecutor(workers)
        started = time.perf_counter()
        try:
            run = run_campaign(campaign, registry, store, executor, limit_s=LIMIT_S)
        finally:
            executor.close()  # reaps the trial processes, so their CPU time counts
        return time.perf_counter() - started, children_cpu_s() - cpu, run.ran, run.failed


def one_cycle(planned: PlannedTrial) -> PlannedTrial:
    """``planned`` cut to a single control cycle."""
    settings = planned.scenario.settings
    short = dataclasses.replace(settings, timeout=0.5 * settings.control_period)
    return dataclasses.replace(planned, scenario=dataclasses.replace(planned.scenario, settings=short))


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
    args = parser.parse_args()
    registry = Registry.load()
    campaign = load_campaign(args.campaign, registry)

    walls = {}
    for workers in (1, 2):
        wall, cpu, ran, failed = timed_run(campaign, registry, workers)
        walls[workers] = wall
        print(f"campaign.workers_{workers}.wall_time: {wall:.1f} s")
        print(f"campaign.workers_{workers}.trials_per_minute: {60.0 * ran / wall:.2f} trials/min")
        print(f"campaign.workers_{workers}.cpu_time_per_trial: {cpu / ran:.2f} s")
        print(f"campaign.workers_{workers}.failed: {failed} trials")
    print(f"campaign.speedup_1_to_2: {walls[1] / walls[2]:.2f} x")

    firsts = {t.scenario.local_planner.name: t for t in reversed(campaign.trials)}
    for planner, planned in sorted(firsts.items()):
        executor = LocalExecutor(1)
        try:
            cold = overhead_s(executor, one_cycle(planned))
            warm = [overhead_s(executor, one_cycle(planned)) for _ in range(args.repeat)]
        finally:
            executor.close()
        name = f"trial.{planner}.overhead_outside_loop"
        print(f"{name}.cold: {cold:.3f} s")
        print(f"{name}.warm_median: {statistics.median(warm):.3f} s")
        print(f"{name}.warm_min: {min(warm):.3f} s")
        print(f"{name}.warm_max: {max(warm):.3f} s")


if __name__ == "__main__":
    main()
