"""Campaign throughput: the quick campaign with 1 and 2 local workers.

Prints ``name: value unit`` lines: wall time and trials per minute per worker count, and the speed-up.
Usage: ``python benchmarks/campaign_speed.py [CAMPAIGN.yaml]`` (default: campaigns/quick.yaml).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from lpbench_core.campaign import load_campaign
from lpbench_core.executor import LocalExecutor, run_campaign
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore


def timed_run(campaign_path: Path | None, workers: int) -> tuple[float, int, int]:
    registry = Registry.load()
    campaign = load_campaign(campaign_path, registry)
    with tempfile.TemporaryDirectory() as out, ResultsStore(out) as store:
        executor = LocalExecutor(workers)
        started = time.perf_counter()
        try:
            run = run_campaign(campaign, registry, store, executor)
        finally:
            executor.close()
        return time.perf_counter() - started, run.ran, run.failed


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else None
    walls = {}
    for workers in (1, 2):
        wall, ran, failed = timed_run(path, workers)
        walls[workers] = wall
        print(f"campaign.workers_{workers}.wall_time: {wall:.1f} s")
        print(f"campaign.workers_{workers}.trials_per_minute: {60.0 * ran / wall:.2f} trials/min")
        print(f"campaign.workers_{workers}.failed: {failed} trials")
    print(f"campaign.speedup_1_to_2: {walls[1] / walls[2]:.2f} x")


if __name__ == "__main__":
    main()
