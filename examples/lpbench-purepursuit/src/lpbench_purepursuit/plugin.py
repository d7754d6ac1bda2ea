"""Registers the ``purepursuit`` local planner with lpbench (entry point ``purepursuit`` of group ``lpbench``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.robot import RobotModel

from .params import DEFAULTS, PurePursuitParams


def make_purepursuit(params: Mapping[str, Any], robot: RobotModel) -> Any:
    """A :class:`~lpbench_purepursuit.planner.RegulatedPurePursuit` for ``robot`` with RPP-named ``params``."""
    from .planner import RegulatedPurePursuit

    return RegulatedPurePursuit(PurePursuitParams.from_params(params), robot)


@hookimpl
def lpbench_local_planners() -> list[LocalPlannerComponent]:
    return [
        LocalPlannerComponent(
            name="purepursuit",
            factory=make_purepursuit,
            description="Regulated pure pursuit (nav2 RPP): curvature, proximity and approach speed "
                        "regulation, footprint collision sweep along the arc",
            defaults=DEFAULTS,
        )
    ]
