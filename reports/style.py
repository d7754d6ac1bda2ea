"""Colours, layout and text handling shared by every figure of the report."""

from __future__ import annotations

import html
from typing import Iterable

import plotly.express as px
import plotly.graph_objects as go

from lpbench_core.outcome import Outcome

PLANNER_COLOURS = px.colors.qualitative.Safe
"""Colour-blind-safe qualitative palette, one colour per planner configuration in campaign order."""

OUTCOME_COLOURS = {
    Outcome.SUCCEEDED.value: "#2e7d32",
    Outcome.COLLISION.value: "#c62828",
    Outcome.TIMEOUT.value: "#ef6c00",
    Outcome.STUCK.value: "#6a1b9a",
    Outcome.PLANNER_FAILED.value: "#795548",
    Outcome.ERROR.value: "#616161",
}

MAPPED_FILL = "rgba(90, 90, 90, 0.55)"
UNMAPPED_COLOUR = "#d81b60"
GLOBAL_PATH_COLOUR = "#212121"
ANGLE_COLOURSCALE = "Turbo"

TEMPLATE = "plotly_white"
FACET_COLUMNS = 3
"""Subplots per row where a figure has one panel per scenario or planner."""


def plot_text(name: object) -> str:
    """``name`` as plotly text: plotly reads a subset of HTML in labels, so markup is entity-escaped and
    shows literally instead of being interpreted."""
    return html.escape(str(name), quote=False)


def planner_colours(planners: Iterable[str]) -> dict[str, str]:
    return {p: PLANNER_COLOURS[k % len(PLANNER_COLOURS)] for k, p in enumerate(planners)}


def base_layout(figure: go.Figure, *, title: str, height: int, **layout: object) -> go.Figure:
    """Apply the report's common layout to ``figure`` and return it."""
    figure.update_layout(template=TEMPLATE, title=title, height=height, margin=dict(l=60, r=20, t=70, b=50),
                         **layout)
    return figure
