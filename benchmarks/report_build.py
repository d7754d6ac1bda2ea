"""Time to build the HTML report of a results folder.

Run ``python benchmarks/report_build.py [RESULTS_FOLDER] [--trials N]``. Without a folder it first runs
the report tests' campaign (in-test kinematic components, 2 scenarios x 2 planners x N trials) into a
temporary folder. Prints ``name: value unit`` lines; the time is wall time of ``build_report`` alone, which
writes the report and every trial's page (``trials/`` beside it).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root, for the test campaign

from lpbench_core import results  # noqa: E402
from lpbench_core.registry import Registry  # noqa: E402
from lpbench_core.results import TRIALS_DIR  # noqa: E402
from lpbench_reports import build_report  # noqa: E402
from tests.report.campaigns import fake_campaign  # noqa: E402

DEFAULT_TRIALS = 50


def measure(folder: Path, registry: Registry, out: Path) -> None:
    with results.open(folder) as stored:
        trials = len(stored.trials)
    start = time.perf_counter()
    report = build_report(folder, registry, out=out)
    elapsed = time.perf_counter() - start
    print(f"trials: {trials}")
    print(f"report_build_time: {elapsed:.2f} s")
    print(f"report_size: {report.stat().st_size / 1e6:.2f} MB")
    pages = list((report.parent / TRIALS_DIR).iterdir())
    print(f"trial_pages: {len(pages)} count")
    print(f"trial_pages_size: {sum(p.stat().st_size for p in pages) / 1e6:.2f} MB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", type=Path, help="results folder (default: a fresh test campaign)")
    parser.add_argument("--trials", type=int, default=DEFAULT_TRIALS, help="trials per cell of the test campaign")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.folder:
            measure(args.folder, Registry.load(), Path(tmp) / "report.html")
            return
        folder = Path(tmp) / "results"
        registry = fake_campaign(folder, trials=args.trials)
        measure(folder, registry, Path(tmp) / "report.html")


if __name__ == "__main__":
    main()
