"""A campaign on the local pool and on a real Dask cluster on this machine, in wall time and stored values.

The cluster is a ``dask scheduler`` and two ``dask worker`` processes of one single-threaded worker each
(``tests/core/test_dask_cluster.py``'s :class:`LocalhostCluster`), started before the clock starts and
reached with ``--scheduler``'s executor; the pool is ``--workers 2``'s. Each run starts with no trial
process (the cluster's workers are restarted before each, and then import lpbench's task module, which
the pool's parent process holds already), and is timed from handing the executor the campaign's trials
to having stored the last one.

Prints ``name: value unit`` lines: the campaign's trials; per run, the wall time, the trials that did
not succeed and the workers' utilisation (the trials' own wall times summed, over the workers times the
run's wall time: below 1 by what the workers spent idle or between trials, which tells a slower scheduler
from slower trials); the ratio of the cluster's wall time to the pool's (of the medians with ``--repeat``); and
whether the two stored the same trials with the same values (the wall-clock ones aside).

Usage: ``python benchmarks/dask_cluster.py [CAMPAIGN.yaml] [--repeat N]`` (default: DWB on the warehouse's
short task, static and with unmapped obstacles, 8 trials each). The machine is noisy: repeat, and note
its load.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root, for the test's cluster

from lpbench_core.campaign import Campaign, load_campaign, parse_campaign  # noqa: E402
from lpbench_core.executor import DaskExecutor, Executor, LocalExecutor, run_campaign  # noqa: E402
from lpbench_core.registry import Registry  # noqa: E402
from lpbench_core.results import ResultsStore  # noqa: E402
from tests.core.test_dask_cluster import REAL_CAMPAIGN, LocalhostCluster, stored_trials  # noqa: E402

WORKERS = 2
LIMIT_S = 900.0
"""Wall-clock limit (s) per trial."""

DEFAULT_CAMPAIGN = {**REAL_CAMPAIGN, "name": "dask-cluster-benchmark", "trials": 8}


def timed_run(campaign: Campaign, registry: Registry, executor: Executor, out: Path) -> tuple[float, int, float]:
    """Wall time (s), failed trials and the summed wall time (s) of the trials themselves, of ``campaign``
    on ``executor``, stored in ``out``; closes ``executor``."""
    trial_walls: list[float] = []
    with ResultsStore(out) as store:
        started = time.perf_counter()
        try:
            run = run_campaign(campaign, registry, store, executor, limit_s=LIMIT_S,
                               progress=lambda _, record: trial_walls.append(record.trace.wall_time_s))
        finally:
            executor.close()
        return time.perf_counter() - started, run.failed, sum(trial_walls)


def fresh_dask_executor(address: str) -> DaskExecutor:
    """An executor on the cluster at ``address``, its workers restarted (no trial process of an earlier run)
    and holding the module of lpbench's task, as a cluster's workers do after their first campaign, and as
    the local pool's parent process does from the start (importing it takes a worker about a second)."""
    executor = DaskExecutor(address)
    executor.client.restart()
    executor.client.run(exec, "import lpbench_core.executor")
    return executor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaign", nargs="?", type=Path, default=None)
    parser.add_argument("--repeat", type=int, default=1, help="runs of each, alternating [1]")
    args = parser.parse_args()
    registry = Registry.load()
    campaign = load_campaign(args.campaign, registry) if args.campaign else parse_campaign(DEFAULT_CAMPAIGN, registry)
    print(f"campaign.trials: {len(campaign.trials)} trials")

    walls: dict[str, list[float]] = {"local": [], "dask": []}
    identical = True
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        with LocalhostCluster(folder, workers=WORKERS) as cluster:
            for k in range(args.repeat):
                for name in ("local", "dask"):
                    executor = LocalExecutor(WORKERS) if name == "local" else fresh_dask_executor(cluster.address)
                    wall, failed, trials_wall = timed_run(campaign, registry, executor, folder / f"{name}-{k}")
                    walls[name].append(wall)
                    print(f"{name}_{WORKERS}_workers.run_{k}.wall_time: {wall:.1f} s")
                    print(f"{name}_{WORKERS}_workers.run_{k}.failed: {failed} trials")
                    print(f"{name}_{WORKERS}_workers.run_{k}.utilisation: {trials_wall / (WORKERS * wall):.3f}")
                stored = [stored_trials(folder / f"{name}-{k}/results.db") for name in ("local", "dask")]
                identical &= stored[0] == stored[1]
    local, dask = statistics.median(walls["local"]), statistics.median(walls["dask"])
    print(f"local_{WORKERS}_workers.wall_time_median: {local:.1f} s")
    print(f"dask_{WORKERS}_workers.wall_time_median: {dask:.1f} s")
    print(f"dask_over_local: {dask / local:.3f} x")
    print(f"stored_identical: {'yes' if identical else 'no'}")


if __name__ == "__main__":
    main()
