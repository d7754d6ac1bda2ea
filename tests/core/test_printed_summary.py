"""The summary ``lpbench run`` and ``lpbench show`` print, rendered from stored campaigns: it fits 80 and
100 columns, shows every value in full, marks the better ones, and says what the paired tests can tell."""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import shutil
import subprocess
import sys
from io import StringIO
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner
from rich.console import Console
from scipy import stats

from lpbench_core import results
from lpbench_core.cli import cli
from lpbench_core.printed_summary import print_summary
from lpbench_core.registry import Registry
from lpbench_core.statistics import cell_stats, fewest_pairs
from lpbench_core.summary import HEADLINE, SIGNIFICANCE, format_number, summarise

from tests.report.campaigns import fake_campaign

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def six(tmp_path_factory) -> tuple[Path, Registry]:
    """Six trials a cell: the fast planner is the better one in the open, nothing succeeds behind the wall."""
    folder = tmp_path_factory.mktemp("six")
    return folder, fake_campaign(folder, trials=6)


@pytest.fixture(scope="module")
def two(tmp_path_factory) -> tuple[Path, Registry]:
    folder = tmp_path_factory.mktemp("two")
    return folder, fake_campaign(folder, trials=2)


@pytest.fixture(scope="module")
def alike(tmp_path_factory) -> tuple[Path, Registry]:
    """Two planners configured alike: the same trials, so no difference at all between them."""
    folder = tmp_path_factory.mktemp("alike")
    return folder, fake_campaign(folder, trials=6, speeds=(1.0, 1.0))


def rendered(folder: Path, registry: Registry, width: int) -> str:
    """The summary of Table I's columns as printed into a console ``width`` columns wide."""
    console = Console(width=width, record=True, file=StringIO())
    with results.open(folder) as stored:
        print_summary(console, summarise(stored, HEADLINE), registry.metric_values())
    return console.export_text()


def significant(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits in fixed notation, scientific below 10^-4."""
    if value == 0:
        return "0"
    exponent = math.floor(math.log10(abs(value)))
    return f"{value:.{digits - 1}e}" if exponent < -4 else f"{value:.{max(0, digits - 1 - exponent)}f}"


def expected_cell(values: np.ndarray) -> str:
    """The mean to 3 significant digits and the half-width of its 95 % interval to 2, or a dash."""
    if len(values) == 0:
        return "—"
    s = cell_stats(values)
    mean = significant(float(np.mean(values)), 3)
    return mean if len(values) < 2 else f"{mean} ±{significant((s.ci_high - s.ci_low) / 2, 2)}"


def sections(text: str) -> dict[str, dict[str, str]]:
    """Table I's sections: the first word of each heading -> the first word of each scenario row -> the row."""
    lines = text.split("\n✓ better mean")[0].splitlines()
    rule = next(i for i, line in enumerate(lines) if line.startswith("─"))
    out: dict[str, dict[str, str]] = {}
    for line in lines[rule + 1:]:
        if line.startswith("   ") and line.strip():
            out[heading][line.split()[0]] = line
        elif line.strip():
            heading = line.split()[0]
            out[heading] = {}
    return out


def block(text: str, title: str) -> list[str]:
    """The lines of the table titled ``title``, up to the blank line after it."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == title) + 1
    return list(itertools.takewhile(str.strip, lines[start:]))


def stored_trials(folder: Path) -> tuple[pd.DataFrame, list[str]]:
    with results.open(folder) as stored:
        wide = stored.metrics_wide()
        names = sorted(stored.metrics["name"].unique())
    return wide.assign(scenario=wide["cell"].str.split("|").str[0]), names


@pytest.mark.parametrize("width", [80, 100])
def test_every_headline_value_appears_in_full_and_fits(six, width):
    folder, registry = six
    text = rendered(folder, registry, width)
    assert "…" not in text
    assert max(len(line) for line in text.splitlines()) <= width
    wide, _names = stored_trials(folder)
    table = sections(text)
    planners = list(dict.fromkeys(wide["planner"]))
    for scenario, group in wide.groupby("scenario"):
        by_planner = {p: group[group["planner"] == p] for p in planners}
        row = table["successes"][scenario]
        assert row.split()[1:] == [f"{(g['outcome'] == 'succeeded').sum()}/{len(g)}" for g in by_planner.values()]
        for metric in HEADLINE:
            row = table[metric][scenario]
            position = 0
            for trials in by_planner.values():  # in the planners' order, left to right
                cell = expected_cell(trials.loc[trials["outcome"] == "succeeded", metric].dropna().to_numpy())
                position = row.index(cell, position) + len(cell)


def test_the_better_mean_is_ticked_and_starred_when_the_paired_test_agrees(six):
    folder, registry = six
    table = sections(rendered(folder, registry, 100))
    wide, _names = stored_trials(folder)
    values = registry.metric_values()
    open_field = wide[(wide["scenario"] == "A") & (wide["outcome"] == "succeeded")].sort_values("trial_index")
    fast, slow = (open_field[open_field["planner"] == p] for p in ("fast", "slow"))
    marks = 0
    for metric in HEADLINE:
        means = {"fast": fast[metric].mean(), "slow": slow[metric].mean()}
        row = table[metric]["A"]
        if values[metric].better == "none" or math.isclose(means["fast"], means["slow"], rel_tol=1e-12):
            assert "✓" not in row, metric
            continue
        best = min(means, key=means.get) if values[metric].better == "lower" else max(means, key=means.get)
        a, b = fast[metric].to_numpy(), slow[metric].to_numpy()
        differences = (a - b)[~np.isclose(a, b, rtol=1e-9, atol=1e-12)]  # differences within rounding are ties
        p = stats.wilcoxon(differences).pvalue if len(differences) else math.nan
        mark = "✓*" if p < SIGNIFICANCE else "✓"
        ticked = [cell for cell in re.split(r"\s{3,}", row.strip())[1:] if "✓" in cell]
        assert ticked == [f"{expected_cell((fast if best == 'fast' else slow)[metric].to_numpy())} {mark}"], metric
        marks += 1
    assert "✓*" in table["time_taken"]["A"] and marks >= 2  # fast takes half slow's time in all six trials
    assert "✓" not in "".join(table[m]["A'"] for m in HEADLINE)  # no successes behind the wall


def test_outcome_counts_leave_out_what_never_happened(six):
    folder, registry = six
    outcomes = block(rendered(folder, registry, 80), "outcomes")
    assert outcomes[0].split() == ["scenario", "planner", "trials", "succeeded", "collision"]
    assert outcomes[2].split() == ["A", "fast", "6", "6", "0"]  # nothing stopped the planners in the open
    assert outcomes[-1].split() == ["A'", "slow", "6", "0", "6"]  # every trial behind the wall ran into it


def test_significant_differences_are_listed(six):
    folder, registry = six
    listed = block(rendered(folder, registry, 80), f"paired differences with p < {SIGNIFICANCE} (Wilcoxon signed-rank)")
    wide, _names = stored_trials(folder)
    taken = wide[wide["scenario"] == "A"].pivot(index="trial_index", columns="planner", values="time_taken")
    differences = (taken["fast"] - taken["slow"]).to_numpy()
    p = stats.wilcoxon(differences).pvalue
    row = next(line for line in listed if "time_taken" in line).split()
    assert row[:2] == ["A", "time_taken"] and "fast − slow" in " ".join(row)
    assert row[-4:] == ["6", significant(float(np.median(differences)), 3), f"{p:.2g}", "-1.00"]


def test_no_significant_difference_is_one_line(alike):
    text = rendered(*alike, 80)
    assert "paired differences" not in text
    assert "paired tests: no difference between planners has p < 0.05" in " ".join(text.split())


@pytest.mark.parametrize(("value", "digits", "text"), [
    (25.912, 3, "25.9"), (0.016812, 3, "0.0168"), (1234.6, 3, "1235"), (9.996, 3, "10.0"), (-0.5, 3, "-0.500"),
    (0.00018, 2, "0.00018"), (3.4812e-8, 3, "3.48e-08"), (2.5e6, 3, "2.50e+06"), (0.0, 3, "0"), (math.nan, 3, "—"),
])
def test_numbers_have_significant_digits_and_keep_their_integer_digits(value, digits, text):
    assert format_number(value, digits) == text


def smallest_p(n: int) -> float:
    """scipy's Wilcoxon p-value of n differences all of one sign, the smallest there is with n pairs."""
    return stats.wilcoxon(np.arange(1.0, n + 1)).pvalue


@pytest.mark.parametrize("level", [0.05, 0.01, 0.1])
def test_fewest_pairs_is_where_the_test_can_first_reach_the_level(level):
    needed = next(n for n in itertools.count(1) if smallest_p(n) < level)
    assert fewest_pairs(level) == needed
    assert smallest_p(needed - 1) >= level


def test_too_few_trials_say_how_many_the_test_needs(two):
    text = " ".join(rendered(*two, 80).split())  # the line, unwrapped
    needed = next(n for n in itertools.count(1) if smallest_p(n) < SIGNIFICANCE)
    assert "paired differences" not in text
    assert (f"the Wilcoxon signed-rank test needs {needed} or more seed-matched pairs of successful trials to "
            f"reach p < 0.05, and there are at most 2 here: run {needed} or more trials") in text


def lpbench(*args: str, columns: str | None = None) -> subprocess.CompletedProcess[str]:
    """The command in a process of its own, its output into a pipe."""
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"} | ({"COLUMNS": columns} if columns else {})
    return subprocess.run([sys.executable, "-m", "lpbench_core", *args], capture_output=True, text=True, env=env)


@pytest.mark.parametrize(("columns", "width"), [(None, 100), ("80", 80)])
def test_output_to_a_pipe_has_a_fixed_width_or_the_one_columns_says(two, columns, width):
    proc = lpbench("show", str(two[0]), "--all", columns=columns)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert "…" not in proc.stdout
    assert width - 20 < max(len(line) for line in lines) <= width  # the paired-tests line wraps at the width


def show(*args: str) -> str:
    result = CliRunner().invoke(cli, ["show", *args], env={"COLUMNS": None}, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.output


def test_show_metric_and_all_choose_the_sections(six):
    folder, _registry = six
    chosen = sections(show(str(folder), "--metric", "time_taken", "--metric", "distance_travelled"))
    assert list(chosen) == ["successes", "time_taken", "distance_travelled"]
    _wide, stored = stored_trials(folder)
    every = sections(show(str(folder), "--all"))
    assert sorted(every) == sorted(["successes", *stored])
    assert list(every)[1:len(HEADLINE) + 1] == list(HEADLINE)  # Table I's columns first
    assert sorted(json.loads(show(str(folder), "--all", "--json"))["metrics"]) == stored


def test_show_json_is_the_summary_document(six):
    folder, _registry = six
    with results.open(folder) as stored:
        expected = summarise(stored, HEADLINE).to_json_dict()
    document = json.loads(show(str(folder), "--json"))
    assert document["metrics"] == list(HEADLINE) and document["planners"] == ["fast", "slow"]
    assert document == json.loads(json.dumps(expected, default=lambda value: value.item()))


def test_show_names_an_unknown_metric_in_one_line(six):
    folder, _registry = six
    proc = lpbench("show", str(folder), "--metric", "time_taken", "--metric", "tim_taken")
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1
    assert "unknown metric value 'tim_taken'; did you mean 'time_taken'?" in proc.stderr


def test_show_says_where_the_report_is(six, tmp_path):
    folder = shutil.copytree(six[0], tmp_path / "copy")
    assert "report:" not in show(str(folder))
    (folder / "report.html").write_text("<html></html>")
    last = show(str(folder)).splitlines()[-1]
    assert last.startswith(f"report: {folder / 'report.html'} (open it in a browser: ")
    assert last.endswith(f" {folder / 'report.html'})")


def test_run_ends_with_the_report_and_how_to_open_it(tmp_path):
    spec = {"name": "fake", "trials": 2, "scenarios": [{"label": "A", "world": "line"}],
            "planners": {"go": {"plugin": "gotogoal"}, "slow": {"plugin": "gotogoal", "params": {"speed": 0.5}}},
            "simulator": "kinematic", "global_planner": "straight", "metrics": ["travelled_x"]}
    (tmp_path / "fake.yaml").write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    env = os.environ | {"PYTHONPATH": str(ROOT), "LPBENCH_DISABLE_PLUGIN_AUTOLOAD": "1"}
    env.pop("COLUMNS", None)
    proc = subprocess.run([sys.executable, "-m", "lpbench_core", "run", str(tmp_path / "fake.yaml"), "--out", str(out),
                           "--workers", "1", "--plugin", "tests.core.fakes", "--metric", "travelled_x"],
                          capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert max(len(line) for line in lines[:-1]) <= 100  # the report's line is one line, however long its path
    assert list(sections(proc.stdout)) == ["successes", "travelled_x"]
    assert lines[-1].startswith(f"report: {out / 'report.html'} (open it in a browser: ")
    assert (out / "report.html").exists()


def test_run_refuses_an_unknown_metric_before_running(tmp_path):
    proc = lpbench("run", "--out", str(tmp_path / "out"), "--metric", "tim_taken")
    assert proc.returncode == 2 and "unknown metric value 'tim_taken'; did you mean 'time_taken'?" in proc.stderr
    assert not (tmp_path / "out").exists()
