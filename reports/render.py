"""Turning the report's content into one self-contained HTML page: templates, inlined assets, figure JSON.

The page needs no network: plotly.js, the stylesheet and the script are inlined once, and each figure is
a JSON document in a ``<script type="application/json">`` element that ``report.js`` hands to
``Plotly.newPlot``. Templates autoescape, so a name from a campaign or world file shows as text.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from typing import Any

import jinja2
import plotly.graph_objects as go
import plotly.io as pio
from markupsafe import Markup
from plotly.offline import get_plotlyjs

PACKAGE = "lpbench_reports"
TEMPLATE = "report.html.j2"
STATIC = ("report.css", "report.js")

_SCRIPT_ESCAPES = {ord("<"): "\\u003c", ord(">"): "\\u003e", ord("&"): "\\u0026",
                   0x2028: "\\u2028", 0x2029: "\\u2029"}
"""JSON escapes that keep a JSON text from closing or confusing the ``<script>`` element holding it."""


def script_json(text: str) -> Markup:
    """A JSON text made safe to place inside a ``<script>`` element (still the same JSON value)."""
    return Markup(text.translate(_SCRIPT_ESCAPES))


@dataclass(frozen=True)
class Figure:
    """A figure placed in the page: the id of the element it is drawn in, and its plotly JSON."""

    id: str
    json: Markup


def figure(element_id: str, plot: go.Figure) -> Figure:
    return Figure(element_id, script_json(pio.to_json(plot, validate=False)))


def environment() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.PackageLoader(PACKAGE, "templates"), autoescape=True,
                              undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)


def _static(name: str) -> Markup:
    text = (resources.files(PACKAGE) / "static" / name).read_text(encoding="utf-8")
    return Markup(text)


def render(context: dict[str, Any]) -> str:
    """The page for ``context`` (the template's variables besides the inlined assets)."""
    assets = {name.replace(".", "_"): _static(name) for name in STATIC}
    return environment().get_template(TEMPLATE).render(plotly_js=Markup(get_plotlyjs()), **assets, **context)
