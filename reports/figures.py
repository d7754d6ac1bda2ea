"""Charts of the campaign's statistics: end-effector error per axis (the paper's Fig. 3), outcome counts,
metric distributions, planner compute time per cycle, and load acceleration over time.

Every function returns a plotly figure (or ``None`` when there is nothing to draw); names from the
campaign pass through :func:`~lpbench_reports.style.plot_text`.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from lpbench_core.outcome import Outcome
from lpbench_core.summary import Summary

from .series import BoxStats
from .style import FACET_COLUMNS, OUTCOME_COLOURS, base_layout, plot_text
from .tables import MetricColumn

EE_AXES = ("x", "y", "z")
BOX_POINTS_LIMIT = 2000
"""Above this many values in a distribution figure, only outliers are drawn as points."""


def facet_grid(titles: Sequence[str], **kwargs: object) -> tuple[go.Figure, list[tuple[int, int]]]:
    """A figure with one panel per title, :data:`FACET_COLUMNS` to a row, and each panel's (row, col)."""
    cols = min(len(titles), FACET_COLUMNS)
    rows = math.ceil(len(titles) / cols)
    figure = make_subplots(rows=rows, cols=cols, subplot_titles=[plot_text(t) for t in titles],
                           vertical_spacing=0.5 / rows if rows > 1 else 0.1, **kwargs)
    return figure, [(k // cols + 1, k % cols + 1) for k in range(len(titles))]


def ee_error_bars(summary: Summary, colours: Mapping[str, str]) -> go.Figure | None:
    """p_e per axis (m*s), one panel per scenario, a bar per planner with its 95 % CI of the mean."""
    names = [f"ee_error_{a}" for a in EE_AXES]
    if not set(names) <= set(summary.metrics):
        return None
    figure, places = facet_grid(summary.scenarios, shared_yaxes=False)
    for (row, col), scenario in zip(places, summary.scenarios):
        for planner in summary.planners:
            cells = [summary.cell(scenario, planner, n) for n in names]
            mean = np.array([c["mean"] if c is not None else np.nan for c in cells], dtype=float)
            low = np.array([c.ci_low if c is not None else np.nan for c in cells], dtype=float)
            high = np.array([c.ci_high if c is not None else np.nan for c in cells], dtype=float)
            counts = [f"{c.succeeded}/{c.trials}" if c is not None else "0/0" for c in cells]
            figure.add_trace(go.Bar(
                x=list(EE_AXES), y=mean, name=plot_text(planner), legendgroup=planner, showlegend=(row, col) == (1, 1),
                marker_color=colours[planner], customdata=counts,
                error_y=dict(type="data", array=np.nan_to_num(high - mean), arrayminus=np.nan_to_num(mean - low)),
                hovertemplate="p_e,%{x} = %{y:.4g} m·s<br>succeeded %{customdata}<extra>" + plot_text(planner)
                + "</extra>",
            ), row=row, col=col)
        figure.update_yaxes(title_text="p_e (m·s)", row=row, col=col)
    return base_layout(figure, title="End-effector error p_e per axis (mean and 95 % CI, successful trials)",
                       height=320 * len({r for r, _ in places}) + 80, barmode="group")


def outcome_bars(summary: Summary) -> go.Figure | None:
    """Stacked counts of each outcome per scenario x planner."""
    counts = summary.outcomes
    if counts.empty:
        return None
    x = [[plot_text(s) for s in counts["scenario"]], [plot_text(p) for p in counts["planner"]]]
    figure = go.Figure([
        go.Bar(x=x, y=counts[o.value], name=o.value, marker_color=OUTCOME_COLOURS[o.value],
               hovertemplate="%{x}: %{y} " + o.value + "<extra></extra>")
        for o in Outcome if counts[o.value].sum() > 0
    ])
    return base_layout(figure, title="Outcomes per scenario and planner", height=420, barmode="stack",
                       yaxis_title="trials")


def metric_distribution(wide: pd.DataFrame, column: MetricColumn, scenarios: Sequence[str],
                        planners: Sequence[str], colours: Mapping[str, str]) -> go.Figure | None:
    """Box of ``column``'s values over the successful trials, per scenario, a box per planner."""
    ok = wide[(wide["outcome"] == Outcome.SUCCEEDED.value) & np.isfinite(wide[column.name].astype(float))]
    if ok.empty:
        return None
    points = "all" if len(ok) <= BOX_POINTS_LIMIT else "outliers"
    figure = go.Figure()
    for planner in planners:
        mine = ok[ok["planner"] == planner]
        figure.add_trace(go.Box(
            x=[plot_text(s) for s in mine["scenario"]], y=mine[column.name].to_numpy(dtype=float),
            name=plot_text(planner), marker_color=colours[planner], boxpoints=points, jitter=0.3, pointpos=0,
            boxmean=True, text=[plot_text(k) for k in mine["key"]],
            hovertemplate="%{text}<br>%{y:.4g}<extra></extra>",
        ))
    name = f"{column.name} ({column.symbol})" if column.symbol else column.name
    title = plot_text(f"{name}: distribution over successful trials {column.direction}".strip())
    figure.update_xaxes(categoryorder="array", categoryarray=[plot_text(s) for s in scenarios])
    return base_layout(figure, title=title,
                       height=380, boxmode="group", yaxis_title=plot_text(column.axis_title))


def compute_time_boxes(stats: Mapping[tuple[str, str], BoxStats], scenarios: Sequence[str],
                       planners: Sequence[str], colours: Mapping[str, str],
                       control_period_ms: float | None) -> go.Figure | None:
    """Planner compute time per control cycle (ms) over all cycles of all trials of each cell."""
    if not stats:
        return None
    figure = go.Figure()
    for planner in planners:
        boxes = [(s, stats[(s, planner)]) for s in scenarios if (s, planner) in stats]
        if not boxes:
            continue
        figure.add_trace(go.Box(
            x=[plot_text(s) for s, _ in boxes], name=plot_text(planner), marker_color=colours[planner],
            q1=[b.q1 for _, b in boxes], median=[b.median for _, b in boxes], q3=[b.q3 for _, b in boxes],
            lowerfence=[b.lowerfence for _, b in boxes], upperfence=[b.upperfence for _, b in boxes],
            mean=[b.mean for _, b in boxes], boxpoints=False,
        ))
    if control_period_ms is not None:  # on a log axis, shapes take data values and annotations decades
        figure.add_hline(y=control_period_ms, line_dash="dash", line_color="#888")
        figure.add_annotation(x=1.0, xref="paper", xanchor="right", y=math.log10(control_period_ms), yanchor="bottom",
                              text=f"control period {control_period_ms:g} ms", showarrow=False)
    return base_layout(figure, title="Local planner compute time per control cycle (all cycles, whiskers 1.5 IQR)",
                       height=400, boxmode="group", yaxis=dict(title="compute time (ms)", type="log"))


def ee_acceleration_lines(scenario: str, series: Mapping[str, tuple[str, np.ndarray, np.ndarray]],
                          colours: Mapping[str, str]) -> go.Figure | None:
    """End-effector acceleration norm (m/s^2) over time of one trial per planner: ``series`` maps a
    planner to (trial key, times, accelerations)."""
    if not series:
        return None
    figure = go.Figure([
        go.Scatter(x=t, y=acc, mode="lines", name=f"{plot_text(planner)} ({plot_text(key)})",
                   line=dict(color=colours[planner], width=1.5))
        for planner, (key, t, acc) in series.items()
    ])
    return base_layout(figure, title=f"{plot_text(scenario)}: end-effector acceleration", height=340,
                       xaxis_title="time since goal received (s)", yaxis_title="|a_EE| (m/s²)")
