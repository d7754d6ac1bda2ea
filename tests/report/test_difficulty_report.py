"""A campaign over generated worlds, reported by difficulty (a real BARN campaign of six worlds, in Chromium):
Table I's rows are difficulty bins, "Over difficulty" draws each planner's success rate and BARN score
against each measure and lists the worlds where the planners disagree, and only those worlds get maps."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from lpbench_core import results
from lpbench_core.generate import read_index
from lpbench_core.outcome import Outcome
from lpbench_core.world_measures import NAMES, combined_difficulty
from lpbench_reports.trial_page import trial_page_name

from . import browser
from .campaigns import BARN_WORLDS, CAMPAIGNS

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def page(barn: Path, chromium: str, tmp_path_factory: pytest.TempPathFactory) -> dict:
    return browser.load(chromium, barn / "report.html", tmp_path_factory.mktemp("browser")).probe


@pytest.fixture(scope="module")
def trials(barn: Path) -> pd.DataFrame:
    with results.open(barn) as stored:
        return stored.metrics_wide()


def by_ease() -> list[str]:
    """The six worlds, easiest first, by the combined difficulty of the measures the shipped index lists."""
    index = {row["name"]: row["difficulty"] for row in read_index(CAMPAIGNS / "barn_worlds")}
    combined = dict(zip(BARN_WORLDS, combined_difficulty([index[w] for w in BARN_WORLDS])))
    return sorted(BARN_WORLDS, key=lambda w: (combined[w], w))


def test_the_page_loads_and_has_the_difficulty_section(page):
    assert page["errors"] == []
    assert "difficulty" in page["sections"] and "Over difficulty" in page["nav"]


def test_table_i_has_a_row_per_difficulty_bin_of_two_worlds(page):
    assert page["scenarios"] == ["difficulty 1 of 3", "difficulty 2 of 3", "difficulty 3 of 3"]
    easiest_first = by_ease()
    assert [row[0] for row in page["bins"]] == page["scenarios"]
    for k, (label, held, which) in enumerate(page["bins"]):
        assert which == ", ".join(sorted(easiest_first[2 * k:2 * k + 2])) and held in page["summaryText"]
    assert page["bins"][0][1].startswith("2 worlds (easiest)") and page["bins"][2][1].startswith("2 worlds (hardest)")


def test_success_rate_and_score_per_bin_are_the_stored_outcomes(page, trials):
    success, score = page["figures"]["fig-difficulty-0"], page["figures"]["fig-difficulty-1"]
    assert "fig-difficulty-2" not in page["figures"] and success["svg"] and score["svg"]
    panels = 1 + len(NAMES)  # the combined difficulty, then each measure: a trace per planner in each
    assert len(success["traces"]) == len(score["traces"]) == 2 * panels
    easiest_first = by_ease()
    for k, planner in enumerate(["dwb", "teb"]):  # the first panel: the combined difficulty, Table I's bins
        rate, mean = success["traces"][k], score["traces"][k]
        assert rate["name"] == mean["name"] == planner and rate["points"] == 3
        for b in range(3):
            mine = trials[trials["world"].isin(easiest_first[2 * b:2 * b + 2]) & (trials["planner"] == planner)]
            assert rate["y"][b] == pytest.approx(100.0 * (mine["outcome"] == Outcome.SUCCEEDED.value).mean())
            assert mean["y"][b] == pytest.approx(mine["barn_score"].mean())
    # a measure for which smaller is harder: its widest worlds make the easiest bin
    index = {row["name"]: row["difficulty"] for row in read_index(CAMPAIGNS / "barn_worlds")}
    widest_first = sorted(BARN_WORLDS, key=lambda w: -index[w]["characteristic_dimension"])
    panel = 1 + NAMES.index("characteristic_dimension")
    for k, planner in enumerate(["dwb", "teb"]):
        rate = success["traces"][2 * panel + k]
        for b in range(3):
            mine = trials[trials["world"].isin(widest_first[2 * b:2 * b + 2]) & (trials["planner"] == planner)]
            assert rate["y"][b] == pytest.approx(100.0 * (mine["outcome"] == Outcome.SUCCEEDED.value).mean())


def test_the_worlds_where_the_planners_disagree_are_listed_and_drawn(page, trials):
    ok = trials.assign(ok=trials["outcome"] == Outcome.SUCCEEDED.value)
    rates = ok.pivot_table(index="world", columns="planner", values="ok", aggfunc="mean")
    scores = ok.pivot_table(index="world", columns="planner", values="barn_score", aggfunc="mean")
    disagree = sorted(w for w in rates.index
                      if rates.loc[w, "dwb"] != rates.loc[w, "teb"] or scores.loc[w, "dwb"] != scores.loc[w, "teb"])
    listed = [row[0] for row in page["disagreements"]]
    assert sorted(listed) == disagree and len(listed) >= 2  # the campaign's worlds include such worlds
    spreads = [abs(rates.loc[w, "dwb"] - rates.loc[w, "teb"]) for w in listed]
    assert spreads == sorted(spreads, reverse=True)  # the largest difference in success first
    keys = dict(zip(zip(trials["world"], trials["planner"]), trials["key"]))  # one trial per world and planner
    assert page["disagreementLinks"] == [f"trials/{trial_page_name(keys[(w, p)])}" for w in listed for p in ("dwb", "teb")]
    hardest = by_ease()[1::2]  # of each bin of two
    maps = [f["text"] for k, f in page["figures"].items() if k.startswith("fig-trajectories-")]
    drawn = list(dict.fromkeys(listed + hardest))  # the other worlds are drawn on their trials' own pages
    assert len(maps) == len(drawn) and all(world in text for world, text in zip(drawn, maps))


def test_each_trial_keeps_its_worlds_measures(trials):
    index = {row["name"]: row["difficulty"] for row in read_index(CAMPAIGNS / "barn_worlds")}
    assert {w: json.loads(m)["difficulty"] for w, m in zip(trials["world"], trials["meta"])} == \
        {w: index[w] for w in BARN_WORLDS}


def test_lpbench_show_prints_the_bins_and_what_each_holds(barn):
    proc = subprocess.run([sys.executable, "-m", "lpbench_core", "show", str(barn)], capture_output=True, text=True,
                          env=os.environ | {"COLUMNS": "100"}, check=True)
    easiest_first = by_ease()
    assert "rows: generated worlds in equal-count bins of combined difficulty" in proc.stdout
    for k in range(3):
        assert f"  difficulty {k + 1} of 3 " in proc.stdout
        assert all(world in proc.stdout for world in easiest_first[2 * k:2 * k + 2])
    assert "barn_0000/static" not in proc.stdout  # no row per world
    listed = json.loads(subprocess.run([sys.executable, "-m", "lpbench_core", "show", str(barn), "--json"],
                                       capture_output=True, text=True, check=True).stdout)
    assert len(listed["scenarios"]) == len(BARN_WORLDS)  # the JSON keeps every world on its own
