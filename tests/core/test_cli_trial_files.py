"""The commands that write one trial's files: ``lpbench trial --out`` (the trial and its page),
``lpbench report --trial`` and ``lpbench export``, run as a user runs them, on a real pybullet trial."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from lpbench_core import results
from lpbench_core.results import TRIALS_DIR, trial_file_name

KEY = "warehouse/static|dwb#seed=2"


def lpbench(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "lpbench_core", *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def stored(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess[str]]:
    """A 3 s trial (it times out) stored in a fresh folder."""
    folder = tmp_path_factory.mktemp("one")
    done = lpbench("trial", "--world", "warehouse", "--planner", "dwb", "--seed", "2", "--set", "run.timeout=3",
                   "--out", folder)
    assert done.returncode == 0, done.stderr
    return folder, done


def test_trial_out_stores_the_trial_and_writes_its_page(stored):
    folder, done = stored
    page = folder / TRIALS_DIR / trial_file_name(KEY, ".html")
    assert page.is_file() and page.stat().st_size > 10_000
    assert f"trial page: {page}" in done.stdout
    with results.open(folder) as store:
        assert list(store.trials["key"]) == [KEY]


def test_report_trial_writes_the_page_where_asked(stored, tmp_path):
    folder, _ = stored
    target = tmp_path / "page.html"
    done = lpbench("report", folder, "--trial", KEY, "--out", target)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(target) and "<html" in target.read_text()[:500].lower()


def test_report_of_an_unknown_trial_is_one_line_and_exit_2(stored):
    folder, _ = stored
    done = lpbench("report", folder, "--trial", "warehouse/static|dwb#seed=3")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "did you mean" in done.stderr and KEY in done.stderr


def test_export_writes_one_mcap_file_per_trial(stored, tmp_path):
    folder, _ = stored
    target = tmp_path / "one.mcap"
    done = lpbench("export", folder, "--trial", KEY, "--out", target)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(target)
    assert target.read_bytes()[:8] == b"\x89MCAP0\r\n"  # the MCAP magic
    every = lpbench("export", folder, "--out", tmp_path / "all")
    assert every.returncode == 0, every.stderr
    assert [p.name for p in (tmp_path / "all").iterdir()] == [trial_file_name(KEY, ".mcap")]


@pytest.mark.parametrize(("args", "words"), [
    (("--format", "rosbag"), "unknown export format 'rosbag'; choose one of: mcap"),
    (("--trial", "nope"), "unknown trial 'nope'"),
])
def test_export_of_what_is_not_there_is_one_line_and_exit_2(stored, tmp_path, args, words):
    folder, _ = stored
    done = lpbench("export", folder, *args, "--out", tmp_path / "x.mcap")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and words in done.stderr
    assert not (tmp_path / "x.mcap").exists()


def test_file_names_are_safe_and_keep_keys_apart():
    names = {trial_file_name(key, ".html") for key in ("A|dwb#3", "A/dwb#3", "A dwb 3", "A′|dwb#3")}
    assert len(names) == 4
    for name in names:
        assert name.startswith("trial-A") and name.endswith(".html")
        assert all(c.isascii() and (c.isalnum() or c in "._-") for c in name)
