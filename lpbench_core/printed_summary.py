"""The summary ``lpbench run`` and ``lpbench show`` print: Table I, outcome counts, paired tests, the report.

Everything fits the console it is printed in, from 80 columns: Table I has a section per metric value,
headed by its name and unit, with a row per scenario and the planners side by side, so its width grows
with the number of planners only. Output to a file or a pipe is :data:`FILE_WIDTH` columns wide unless
``COLUMNS`` says otherwise.
"""

from __future__ import annotations

import os
import shlex
import sys
from pathlib import Path
from typing import Callable, Iterable, Mapping, TypeVar

import click
from rich import box
from rich.console import Console, RenderableType
from rich.table import Table
from rich.text import Text

from .components import MetricValue
from .errors import UserError
from .names import unknown_name_message
from .outcome import Outcome
from .statistics import fewest_pairs
from .summary import HEADLINE, SIGNIFICANCE, Summary, format_mean, format_number

FILE_WIDTH = 100
"""Columns of what is printed to a file, a pipe or a CI log (when ``COLUMNS`` does not say)."""

ARROWS = {"lower": "↓", "higher": "↑", "none": ""}
BEST_STYLE = "bold green"

Command = TypeVar("Command", bound=Callable[..., object])


def make_console(stderr: bool = False) -> Console:
    """A console as wide as the terminal (or ``COLUMNS``); :data:`FILE_WIDTH` wide when not a terminal."""
    stream = sys.stderr if stderr else sys.stdout
    sized = stream.isatty() or os.environ.get("COLUMNS", "").isdigit()  # rich reads COLUMNS itself
    return Console(stderr=stderr, width=None if sized else FILE_WIDTH)


def metric_options(command: Command) -> Command:
    """The ``--metric NAME`` (repeatable) and ``--all`` options of a command that prints a summary."""
    command = click.option("--all", "every_metric", is_flag=True, help="Show every stored metric value.")(command)
    return click.option("--metric", "metrics", multiple=True, metavar="NAME",
                        help="A metric value to show (repeatable) [the paper's Table I columns].")(command)


def chosen_metrics(requested: tuple[str, ...], every: bool, stored: Iterable[str],
                   values: Mapping[str, MetricValue]) -> tuple[str, ...]:
    """The metric values a summary shows: the ``requested`` ones (each of them ``stored``); with ``every``,
    all ``stored`` ones, Table I's first, then in the order their plugins declare them; else Table I's."""
    names = set(stored)
    if requested and every:
        raise click.UsageError("--metric and --all exclude each other")
    for name in requested:
        if name not in names:
            raise UserError(unknown_name_message("metric value", name, names))
    if every:
        return tuple(n for n in dict.fromkeys([*HEADLINE, *values, *sorted(names)]) if n in names)
    return requested or HEADLINE


def metric_label(name: str, value: MetricValue | None) -> str:
    """``time_taken (s) ↓``: the name, its unit and which way is better."""
    if value is None:
        return name
    unit = f" ({value.unit})" if value.unit else ""
    return f"{name}{unit} {ARROWS.get(value.better, '')}".rstrip()


def _table(title: str, caption: str | None = None) -> Table:
    return Table(title=title, caption=caption, box=box.SIMPLE, show_edge=False, title_justify="left",
                 caption_justify="left")


def _label_column(table: Table, header: str) -> None:
    table.add_column(header, overflow="fold")


def table_one(summary: Summary, values: Mapping[str, MetricValue]) -> Table:
    """The paper's Table I turned on its side: a section per metric value, headed by its name and unit,
    with a row per scenario and a column per planner, after a section of successes out of trials. Means
    are over successful trials; the better mean of a row is bold and ticked, and starred when it differs
    from every other planner's in the paired tests (as the HTML report marks it)."""
    table = _table("Table I: mean ±95 % CI half-width over the successful trials",
                   f"✓ better mean (↓ lower, ↑ higher is better), * and p < {SIGNIFICANCE} against every other "
                   "planner (paired Wilcoxon signed-rank)")
    _label_column(table, "metric (unit), scenario")
    for planner in summary.planners:
        table.add_column(Text(planner), no_wrap=True)
    counts = summary.outcomes.set_index(["scenario", "planner"])
    _add_section(table, "successes", {
        scenario: [Text(f"{counts.at[(scenario, p), Outcome.SUCCEEDED.value]}/{counts.at[(scenario, p), 'trials']}"
                        if (scenario, p) in counts.index else "") for p in summary.planners]
        for scenario in summary.scenarios
    })
    for metric in summary.metrics:
        value = values.get(metric)
        better = value.better if value else "none"
        bests = {scenario: summary.best(scenario, metric, better) for scenario in summary.scenarios}
        _add_section(table, metric_label(metric, value), {
            scenario: [_mean_cell(summary, scenario, planner, metric, planner == best) for planner in summary.planners]
            for scenario, best in bests.items()
        })
    return table


def _add_section(table: Table, heading: str, rows: Mapping[str, list[Text]]) -> None:
    table.add_row(Text(heading, style="bold"))
    for scenario, cells in rows.items():
        table.add_row(Text(f"  {scenario}"), *cells)
    table.add_section()


def _mean_cell(summary: Summary, scenario: str, planner: str, metric: str, best: bool) -> Text:
    row = summary.cell(scenario, planner, metric)
    if row is None:
        return Text("")
    if not best:
        return Text(format_mean(row))
    star = "*" if summary.differs_from_all(scenario, metric, planner) else ""
    return Text(f"{format_mean(row)} ✓{star}", style=BEST_STYLE)


def outcome_counts(summary: Summary) -> RenderableType:
    """Trials per outcome for each scenario and planner, outcomes that never happened left out; one line
    when every trial succeeded."""
    counts = summary.outcomes
    if (counts[Outcome.SUCCEEDED.value] == counts["trials"]).all():
        return Text(f"outcomes: all {counts['trials'].sum()} trials succeeded")
    shown = [o.value for o in Outcome if o is Outcome.SUCCEEDED or counts[o.value].any()]
    table = _table("outcomes")
    _label_column(table, "scenario")
    _label_column(table, "planner")
    for column in ("trials", *shown):
        table.add_column(column.replace("_", " "), justify="right")
    for row in counts.itertuples(index=False):
        table.add_row(Text(row.scenario), Text(row.planner), *[str(getattr(row, c)) for c in ("trials", *shown)])
    return table


def paired_differences(summary: Summary, values: Mapping[str, MetricValue]) -> RenderableType | None:
    """The paired differences with p < :data:`SIGNIFICANCE`; one line when there are none, saying so, or
    that there are too few pairs for the test ever to reach it; ``None`` with a single planner."""
    pairs = summary.pairs
    if pairs.empty:
        return None
    needed = fewest_pairs(SIGNIFICANCE)
    if pairs.n_pairs.max() < needed:
        return Text(f"paired tests: the Wilcoxon signed-rank test needs {needed} or more seed-matched pairs of "
                    f"successful trials to reach p < {SIGNIFICANCE}, and there are at most {pairs.n_pairs.max()} "
                    f"here: run {needed} or more trials per scenario and planner")
    significant = pairs[pairs.p_value < SIGNIFICANCE]
    if significant.empty:
        return Text(f"paired tests: no difference between planners has p < {SIGNIFICANCE} "
                    f"({len(pairs)} Wilcoxon signed-rank tests on seed-matched successful trials)")
    table = _table(f"paired differences with p < {SIGNIFICANCE} (Wilcoxon signed-rank)",
                   "median of a − b; r: rank-biserial correlation, > 0 when a's values are larger")
    for header in ("scenario", "metric (unit)", "a − b"):
        _label_column(table, header)
    for header in ("pairs", "median", "p", "r"):
        table.add_column(header, justify="right", no_wrap=True)
    for row in significant.itertuples(index=False):
        table.add_row(Text(row.scenario), Text(metric_label(row.metric, values.get(row.metric))),
                      Text(f"{row.a} − {row.b}"), str(row.n_pairs), format_number(row.median_difference),
                      f"{row.p_value:.2g}", f"{row.effect:+.2f}")
    return table


def row_legend(rows: Mapping[str, str]) -> Table:
    """What each row of Table I holds, where rows are not scenarios (a campaign by difficulty bin)."""
    table = _table("rows: generated worlds in equal-count bins of combined difficulty")
    _label_column(table, "row")
    _label_column(table, "worlds")
    for row, where in rows.items():
        table.add_row(Text(row), Text(where))
    return table


def print_summary(console: Console, summary: Summary, values: Mapping[str, MetricValue],
                  rows: Mapping[str, str] | None = None) -> None:
    """Print Table I, the outcome counts and the paired tests of ``summary`` (``values`` describe the
    metric values: unit and better direction); first, when ``rows`` says what some rows hold, that."""
    legend = row_legend(rows) if rows else None
    for part in (legend, table_one(summary, values), outcome_counts(summary), paired_differences(summary, values)):
        if part is not None:
            console.print()
            console.print(part)


def print_report_line(console: Console, path: Path, what: str = "report") -> None:
    """``report: out/report.html (open it in a browser: xdg-open out/report.html)``, in one line however
    long the path, for it to be copied whole; ``what`` names the page."""
    opener = {"darwin": "open", "win32": "start"}.get(sys.platform, "xdg-open")
    console.print(Text(f"{what}: {path} (open it in a browser: {opener} {shlex.quote(str(path))})"), soft_wrap=True)
