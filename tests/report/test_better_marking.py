"""Which summary cell the report marks as the better one: the planner with the higher mean for a
higher-is-better metric, the lower mean for a lower-is-better one, none without a direction; in the
summary table and in the HTML page built from the stored campaign."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

import pytest

from lpbench_core import results
from lpbench_core.campaign import parse_campaign
from lpbench_core.components import MetricComponent, MetricValue
from lpbench_core.executor import InProcessExecutor, run_campaign
from lpbench_core.hookspecs import hookimpl
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore
from lpbench_core.summary import summarise
from lpbench_reports import build_report
from lpbench_reports.tables import metric_columns, summary_table

from tests.core.fakes import FAKE

SPEEDS = {"fast": 1.0, "slow": 0.5}
"""m/s each planner commands at every cycle (the fakes' go-to-goal planner on a straight line)."""
DIRECTIONS = {"pace_higher": "higher", "pace_lower": "lower", "pace_none": "none"}
"""One value, the mean commanded speed, under each direction: the sorted order the report shows them in."""
BEST = {"pace_higher": "fast", "pace_lower": "slow", "pace_none": None}


class Pace:
    """The mean commanded forward speed (m/s) of a trial, as three values that differ in direction only."""

    def __init__(self, params: dict) -> None:
        pass

    def compute(self, trace):
        pace = float(trace.cycles["cmd_vx"].mean())
        return dict.fromkeys(DIRECTIONS, pace)


class PacePlugin:
    @staticmethod
    @hookimpl
    def lpbench_metrics():
        return [MetricComponent("pace", Pace, "mean commanded speed",
                                values=tuple(MetricValue(name, "m/s", better) for name, better in DIRECTIONS.items()))]


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Registry]:
    """Two trials per planner along the fakes' ``line`` world, stored in a results file."""
    registry = Registry.load([FAKE, (PacePlugin, PluginInfo("pace", "lpbench-test-pace", "0"))], autoload=False)
    spec = {"name": "marking", "base_seed": 2, "trials": 2, "scenarios": [{"label": "A", "world": "line"}],
            "planners": {name: {"plugin": "gotogoal", "params": {"speed": v}} for name, v in SPEEDS.items()},
            "simulator": "kinematic", "global_planner": "straight", "metrics": ["pace"]}
    folder = tmp_path_factory.mktemp("marking")
    with ResultsStore(folder) as store:
        run_campaign(parse_campaign(spec, registry), registry, store, InProcessExecutor(registry))
    return folder, registry


def test_the_means_are_the_commanded_speeds(campaign):
    folder, registry = campaign
    with results.open(folder) as stored:
        summary = summarise(stored, tuple(DIRECTIONS))
    for planner, speed in SPEEDS.items():
        assert summary.cell("A", planner, "pace_higher")["mean"] == pytest.approx(speed)


def test_the_summary_table_marks_the_better_mean_by_direction(campaign):
    folder, registry = campaign
    with results.open(folder) as stored:
        summary = summarise(stored, tuple(DIRECTIONS))
    table = summary_table(summary, metric_columns(summary.metrics, registry.metric_values()), {})
    assert [m.better for m in table.metrics] == list(DIRECTIONS.values())
    (row,) = table.rows
    n = len(table.planners)  # cells metric-major, planner-minor
    marked = {m.name: [p for p, cell in zip(table.planners, row.cells[k * n:(k + 1) * n]) if cell.best]
              for k, m in enumerate(table.metrics)}
    assert marked == {name: [best] if best else [] for name, best in BEST.items()}


class SummaryCells(HTMLParser):
    """The class attribute of every ``td`` in the body of the page's summary table, in order."""

    def __init__(self) -> None:
        super().__init__()
        self.inside, self.classes = False, []

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        if tag == "table":
            self.inside = attributes.get("id") == "summary-table"
        elif tag == "td" and self.inside:
            self.classes.append((attributes.get("class") or "").split())

    def handle_endtag(self, tag):
        if tag == "table":
            self.inside = False


def test_the_page_marks_the_same_cells(campaign, tmp_path):
    folder, registry = campaign
    parser = SummaryCells()
    parser.feed(build_report(folder, registry, out=tmp_path / "report.html").read_text(encoding="utf-8"))
    # one row; metric-major, planner-minor columns, as the header lays them out
    columns = [(name, planner) for name in DIRECTIONS for planner in SPEEDS]
    assert len(parser.classes) == len(columns)
    marked = [column for column, classes in zip(columns, parser.classes) if "best" in classes]
    assert marked == [(name, best) for name, best in BEST.items() if best]
