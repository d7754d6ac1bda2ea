"""Registers the ``teb`` local planner. CasADi is imported only when a planner is built."""

from __future__ import annotations

from typing import Any, Mapping

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.robot import RobotModel

from .config import DEFAULTS


def make_teb(params: Mapping[str, Any], robot: RobotModel) -> Any:
    """A :class:`~lpbench_teb.planner.TebPlanner` for ``robot`` with teb-named ``params``."""
    from .config import TebConfig
    from .planner import TebPlanner

    return TebPlanner(TebConfig.from_params(params), robot)


def check_teb(params: Mapping[str, Any]) -> None:
    """teb's rules for its parameters (a :class:`UserError` naming the first broken one), without
    building the optimisation problems."""
    from .config import TebConfig

    TebConfig.from_params(params)


@hookimpl
def lpbench_local_planners() -> list[LocalPlannerComponent]:
    return [
        LocalPlannerComponent(
            name="teb",
            factory=make_teb,
            description="Timed elastic band (Rösmann et al.): time-optimal band optimised with IPOPT via CasADi",
            defaults=DEFAULTS,
            module="lpbench_teb.planner",
            check=check_teb,
        )
    ]
