"""``build_report``: read a results folder and write its self-contained ``report.html``."""

from __future__ import annotations

import dataclasses
import json
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
import plotly.graph_objects as go

from lpbench_core import results as results_store
from lpbench_core.grading import Graded, by_bin, graded
from lpbench_core.outcome import Outcome
from lpbench_core.registry import Registry
from lpbench_core.results import REPORT_NAME, Results
from lpbench_core.scenario import RunSettings
from lpbench_core.summary import HEADLINE, SIGNIFICANCE, Summary, summarise, summarise_wide
from lpbench_core.trace import Trace
from lpbench_core.whole_files import write_text_whole

from . import difficulty, figures, maps, people, render
from .provenance import provenance
from .series import MAX_PATH_POINTS, BoxStats, box_stats, ee_acceleration, thinned, turning_angle_points
from .style import planner_colours
from .tables import MetricColumn, PairRow, SummaryTable, metric_columns, pair_rows, summary_table, trial_table
from .trial_page import write_trial_pages

SECTIONS = ("difficulty", "outcomes", "ee_error", "trajectories", "turning", "distributions", "compute",
            "ee_acceleration", "people")
"""The page's figure sections, each a list of figures (empty when there is nothing to draw)."""

EXTRA_DISTRIBUTIONS = ("ee_acc_rms", "ee_jerk_rms", "path_deviation_mean", "clearance_min", "compute_time_p95_ms")
"""Metrics beyond Table I whose distributions the report shows when the results hold them."""


@dataclass
class CampaignTraces:
    """What the figures need from every stored trace, read in one pass over the trials."""

    paths: dict[str, dict[str, list[maps.DrawnTrial]]]
    """scenario -> planner -> every trial's thinned path"""
    compute: dict[tuple[str, str], BoxStats]
    """(row, planner) -> compute time per cycle (ms) over all trials of a row of Table I"""
    shown: dict[str, dict[str, Trace]]
    """scenario -> planner -> the trace of its representative trial"""
    shown_keys: dict[str, dict[str, str]]
    scenes: dict[str, maps.MapScene]


def _representatives(wide: pd.DataFrame) -> set[int]:
    """Per cell, the id of the trial drawn alone: the first successful one by trial index, else the first one."""
    order = wide.assign(failed=wide["outcome"] != Outcome.SUCCEEDED.value).sort_values(["failed", "trial_index"],
                                                                                          kind="stable")
    return {int(i) for i in order.groupby("cell", sort=False).head(1).index}


def read_traces(stored: Results, wide: pd.DataFrame, registry: Registry) -> CampaignTraces:
    """Load each trial's trace once and keep what the figures draw (``wide`` has a ``scenario`` label column
    and a ``row`` column, the row of Table I the trial is counted in)."""
    shown_ids = _representatives(wide)
    paths: dict[str, dict[str, list[maps.DrawnTrial]]] = defaultdict(lambda: defaultdict(list))
    compute_ms: dict[tuple[str, str], list[np.ndarray]] = defaultdict(list)
    shown: dict[str, dict[str, Trace]] = defaultdict(dict)
    shown_keys: dict[str, dict[str, str]] = defaultdict(dict)
    scenes: dict[str, maps.MapScene] = {}
    for index, row in wide.iterrows():
        trial_id = int(index)
        trace = stored.trace(trial_id, views=False)
        scenario, planner = row["scenario"], row["planner"]
        paths[scenario][planner].append(maps.DrawnTrial(row["key"], thinned(trace.xy, MAX_PATH_POINTS),
                                                         trace.succeeded))
        compute_ms[(row["row"], planner)].append(1e3 * trace.cycles.get("compute_s", np.empty(0)))
        if trial_id in shown_ids:
            shown[scenario][planner] = trace
            shown_keys[scenario][planner] = row["key"]
        if scenario not in scenes or (scenes[scenario].global_path is None and trace.global_path is not None):
            scenes[scenario] = maps.MapScene(
                instance=registry.scene(row["world"], row["variant"]), start=trace.start, goal=trace.goal,
                global_path=trace.global_path.xy if trace.global_path is not None else None, plan_key=row["key"])
    compute = {cell: stats for cell, arrays in compute_ms.items()
               if (stats := box_stats(np.concatenate(arrays))) is not None}
    return CampaignTraces(paths, compute, shown, shown_keys, scenes)


def _control_period_ms(trials: pd.DataFrame) -> float | None:
    """The control period (ms) the trials ran at, when they all ran at the same one."""
    periods = {RunSettings.from_mapping(json.loads(s).get("settings") or {}).control_period for s in trials["scenario"]}
    return 1e3 * periods.pop() if len(periods) == 1 else None


@dataclass(frozen=True)
class Rows:
    """What Table I's rows are: the trials with the ``scenario`` of the row each is counted in (a world's
    difficulty bin in a campaign by difficulty, else its scenario), and the scenarios drawn on maps."""

    wide: pd.DataFrame
    drawn: list[str]
    grading: Graded | None = None


def _rows(wide: pd.DataFrame, pages: Mapping[str, str], planners: list[str]
          ) -> tuple[Rows, list[difficulty.Disagreement]]:
    """Table I's rows for ``wide`` and, in a campaign by difficulty, the worlds where the planners disagree."""
    grading = graded(wide) if len(wide) else None
    if grading is None:
        return Rows(wide, list(dict.fromkeys(wide["scenario"]))), []
    shown = difficulty.disagreements(wide, grading, planners, pages)
    others = list(dict.fromkeys(wide.loc[~wide["world"].isin(grading.bins.index), "scenario"]))
    return Rows(by_bin(wide, grading), others + difficulty.drawn_scenarios(wide, grading, shown), grading), shown


def _figures(stored: Results, wide: pd.DataFrame, rows: Rows, summary: Summary, columns: list[MetricColumn],
             registry: Registry, social: list[MetricColumn],
             crowded: list[str]) -> dict[str, list[render.Figure]]:
    """The page's figures by section; each section a list of :class:`~lpbench_reports.render.Figure`.
    ``social`` are the metric columns whose distributions the "Among people" section shows for the
    scenarios with people, ``crowded``."""
    colours = planner_colours(summary.planners)
    traces = read_traces(stored, wide.assign(row=rows.wide["scenario"]), registry)
    out: dict[str, list[render.Figure]] = {section: [] for section in SECTIONS}

    def add(section: str, fig: go.Figure | None) -> None:
        if fig is not None:
            out[section].append(render.figure(f"fig-{section}-{len(out[section])}", fig))

    if rows.grading is not None:
        for scored in (False, True):
            add("difficulty", difficulty.by_measure(wide, rows.grading, summary.planners, colours, scored))
    add("outcomes", figures.outcome_bars(summary))
    add("ee_error", figures.ee_error_bars(summary, colours))
    for scenario in rows.drawn:
        scene = traces.scenes[scenario]
        planners = [p for p in summary.planners if p in traces.paths[scenario]]
        shown = {p: traces.shown[scenario][p] for p in planners if p in traces.shown[scenario]}
        timed = {p: tracks for p, trace in shown.items()
                 if (tracks := people.timed_tracks(traces.shown_keys[scenario][p], trace)) is not None}
        add("trajectories", maps.trajectory_map(scenario, scene, {p: traces.paths[scenario][p] for p in planners},
                                                colours, timed))
        angles = {p: (traces.shown_keys[scenario][p], *turning_angle_points(trace.xy))
                  for p, trace in traces.shown[scenario].items()}
        add("turning", maps.turning_angle_map(scenario, scene, angles))
        acc = {p: (traces.shown_keys[scenario][p], *ee_acceleration(trace))
               for p, trace in traces.shown[scenario].items()}
        add("ee_acceleration", figures.ee_acceleration_lines(scenario, acc, colours))
    add("compute", figures.compute_time_boxes(traces.compute, summary.scenarios, summary.planners, colours,
                                              _control_period_ms(stored.trials)))
    for column in columns:
        add("distributions", figures.metric_distribution(rows.wide, column, summary.scenarios, summary.planners,
                                                         colours))
    for scenario in crowded:
        shown = {p: traces.shown[scenario][p] for p in summary.planners if p in traces.shown[scenario]}
        nearest = {p: (traces.shown_keys[scenario][p], *series) for p, trace in shown.items()
                   if (series := people.nearest_distance(trace)) is not None}
        add("people", people.nearest_person_lines(scenario, nearest, colours))
    among = wide[wide["scenario"].isin(crowded)]
    for column in social:
        add("people", figures.metric_distribution(among, column, crowded, summary.planners, colours))
    return out


def build_report(folder: Path, registry: Registry | None = None, out: Path | None = None) -> Path:
    """Write the HTML report of the results in ``folder`` to ``out`` (default ``folder/report.html``), and
    each trial's page into the folder ``trials`` beside it.

    ``registry`` describes the metrics (units, which direction is better) and the worlds drawn under the
    trajectories; by default every installed plugin's.
    """
    folder = Path(folder)
    registry = registry or Registry.load()
    target = Path(out) if out is not None else folder / REPORT_NAME
    with results_store.open(folder) as stored:
        pages = write_trial_pages(stored, target.parent, registry)  # beside the report, linked from it
        page = render.render(_context(stored, registry, folder, pages))
    write_text_whole(target, page)
    return target


def _where(wide: pd.DataFrame) -> dict[str, str]:
    """Per scenario label, the world / variant (/ task) it runs."""
    out = {}
    for scenario, group in wide.groupby("scenario", sort=False):
        first = group.iloc[0]
        parts = [first["world"], first["variant"]] + ([first["task"]] if pd.notna(first["task"]) else [])
        out[scenario] = " / ".join(map(str, parts))
    return out


@dataclass(frozen=True)
class AmongPeople:
    """The "Among people" section: the social metrics' table (and its paired tests) over the scenarios
    with people."""

    summary: SummaryTable
    pairs: list[PairRow]


def _among_people(stored: Results, crowded: list[str], metrics: list[str], values: Mapping[str, Any],
                  where: dict[str, str]) -> AmongPeople | None:
    """The social metrics' summary over the scenarios ``crowded`` (``None`` without any, or without the metrics)."""
    if not crowded or not metrics:
        return None
    summary = summarise(stored, tuple(metrics))
    pairs = summary.pairs[summary.pairs["scenario"].isin(crowded)] if not summary.pairs.empty else summary.pairs
    summary = dataclasses.replace(summary, scenarios=[s for s in summary.scenarios if s in crowded], pairs=pairs)
    return AmongPeople(summary_table(summary, metric_columns(summary.metrics, values), where), pair_rows(summary))


def _context(stored: Results, registry: Registry, folder: Path, pages: dict[str, str]) -> dict[str, object]:
    """The template's variables for the stored results; ``pages`` links each trial key to its page."""
    wide = stored.metrics_wide()
    info = stored.info()
    wide["scenario"] = wide["cell"].str.split("|").str[0]
    stored_metrics = list(stored.metrics["name"].unique())
    table_metrics = [m for m in HEADLINE if m in stored_metrics] or sorted(stored_metrics)
    rows, disagreeing = _rows(wide, pages, list(dict.fromkeys(wide["planner"])))
    summary = summarise_wide(rows.wide, tuple(table_metrics))
    values = registry.metric_values()
    columns = metric_columns(summary.metrics, values)
    extra = metric_columns([m for m in EXTRA_DISTRIBUTIONS if m in stored_metrics and m not in table_metrics], values)
    crowded = people.people_scenarios(wide)
    social = [m for m in people.SOCIAL_METRICS if m in stored_metrics and m not in table_metrics] if crowded else []
    where = _where(wide) | (rows.grading.where() if rows.grading is not None else {})
    shown_social = metric_columns([m for m in people.PEOPLE_DISTRIBUTIONS if m in social], values)
    return {
        "title": (info.get("campaign") or {}).get("name") or folder.name,
        "folder": str(folder.resolve()),
        "trial_count": len(wide),
        "summary": summary_table(summary, columns, where),
        "grading": rows.grading,
        "disagreements": disagreeing,
        "pairs": pair_rows(summary),
        "significance": SIGNIFICANCE,
        "among_people": _among_people(stored, crowded, social, values, where),
        "crowded": crowded,
        "trials": trial_table(wide, table_metrics + social, pages),
        "provenance": provenance(stored.trials, info),
        "figures": (_figures(stored, wide, rows, summary, columns + extra, registry, shown_social, crowded)
                    if len(wide) else {section: [] for section in SECTIONS}),
    }
