"""What one stored trial costs on disk, part by part: a DWB and a TEB trial in the office (static, seed 1)
stored in a fresh ``results.db``.

Prints ``name: value unit`` lines per planner: the bytes of the trace's ``samples`` (80 Hz ground truth),
``cycles`` (per control cycle: command, given pose and odometry, planner diagnostics), ``plans`` (global
plans), ``scans`` (both lasers at the trace rate, compressed) and ``local_plans`` (compressed), their
``total``, the counts behind them, and the time to write the trial and to read it back whole. Run:
``python benchmarks/trace_size.py [--trace-rate HZ]``.
"""

from __future__ import annotations

import argparse
import sqlite3
import tempfile
import time
from pathlib import Path

from lpbench_core import results
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario

WORLD, VARIANT, SEED = "office", "static", 1
PLANNERS = ("dwb", "teb")


def part_bytes(db: Path) -> dict[str, int]:
    """Bytes of trace data per part (every ``scan:<laser>`` part summed as ``scans``), and of the plans."""
    with sqlite3.connect(db) as conn:
        rows = conn.execute("SELECT part, SUM(LENGTH(data)) FROM trace_columns GROUP BY part").fetchall()
        plans = conn.execute("SELECT SUM(LENGTH(poses)) FROM plans").fetchone()[0] or 0
    sizes = {"samples": 0, "cycles": 0, "scans": 0, "local_plans": 0, "plans": int(plans)}
    for part, size in rows:
        sizes["scans" if part.startswith("scan:") else part] += int(size)
    return sizes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trace-rate", type=float, default=RunSettings().trace_rate, help="Hz [the default]")
    args = parser.parse_args()
    registry = Registry.load()
    for planner in PLANNERS:
        scenario = Scenario(world=WORLD, variant=VARIANT, task=None, seed=SEED,
                            local_planner=ComponentConfig(planner), global_planner=ComponentConfig("ompl"),
                            simulator=ComponentConfig("pybullet"), settings=RunSettings(trace_rate=args.trace_rate))
        result = run_trial(scenario, registry)
        with tempfile.TemporaryDirectory() as folder:
            started = time.perf_counter()
            with ResultsStore(folder) as store:
                store.add(TrialRecord("k", "bench", "cell", 0, scenario, result.trace, result.metrics))
            written = time.perf_counter() - started
            started = time.perf_counter()
            with results.open(folder) as stored:
                stored.trace(int(stored.trials.index[0]))
            read = time.perf_counter() - started
            sizes = part_bytes(Path(folder) / results.DB_NAME)
        trace = result.trace
        for part, size in sizes.items():
            print(f"{planner}.bytes_{part}: {size} B")
        print(f"{planner}.bytes_total: {sum(sizes.values())} B")
        print(f"{planner}.samples: {len(trace)} count")
        print(f"{planner}.cycles: {len(trace.cycles['t'])} count")
        print(f"{planner}.scans: {sum(len(s.t) for s in trace.scans)} count")
        print(f"{planner}.local_plan_poses: {len(trace.local_plans.poses)} count")
        print(f"{planner}.store_write: {written:.3f} s")
        print(f"{planner}.store_read: {read:.3f} s")


if __name__ == "__main__":
    main()
