"""The hooks a plugin may implement. Every hook here is documented in ``docs/plugins.md``.

Registration hooks return an iterable of descriptors (:mod:`lpbench_core.components`); lpbench calls each
once per plugin manager. Implement them with ``@lpbench_core.hookimpl``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

import pluggy

if TYPE_CHECKING:
    from .components import (
        GlobalPlannerComponent,
        LocalPlannerComponent,
        MetricComponent,
        SimulatorComponent,
        WorldComponent,
    )
    from .results import TrialRecord

PROJECT = "lpbench"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def lpbench_simulators() -> Iterable[SimulatorComponent]:
    """Simulators this plugin provides."""


@hookspec
def lpbench_global_planners() -> Iterable[GlobalPlannerComponent]:
    """Global planners this plugin provides."""


@hookspec
def lpbench_local_planners() -> Iterable[LocalPlannerComponent]:
    """Local planners this plugin provides."""


@hookspec
def lpbench_metrics() -> Iterable[MetricComponent]:
    """Metrics this plugin provides."""


@hookspec
def lpbench_worlds() -> Iterable[WorldComponent]:
    """Worlds this plugin provides (a world pack)."""


@hookspec
def lpbench_trial_finished(record: TrialRecord) -> None:
    """Called after each trial is stored, with its record (scenario, outcome, metrics, trace)."""
