"""Registers the ``teb`` local planner. CasADi is imported only when a planner is built.

Tracked people: with ``include_dynamic_obstacles`` (true by default; teb's own dynamic_reconfigure default
is false) TEB treats the people a run tracks (``Observation.people``, run setting ``track_people``) as
teb_local_planner's dynamic obstacles — each predicted at constant velocity to the band's time at every
band pose and kept ``min_obstacle_dist`` (``weight_dynamic_obstacle``) and, softly,
``dynamic_obstacle_inflation_dist`` (``weight_dynamic_obstacle_inflation``) away from the footprint
model there — and drops their scan returns (within their radius plus ``dynamic_obstacle_clearing_margin``)
from the static obstacle points. At most ``max_dynamic_obstacles`` people are used, those predicted to
come nearest the band. A run without tracked people plans exactly as without this feature. See
:mod:`lpbench_teb.planner` and :mod:`lpbench_teb.problem`.
"""

from __future__ import annotations

from typing import Any, Mapping

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.robot import RobotModel
from lpbench_core.scenario import RunSettings

from .config import DEFAULTS, FIXED, IGNORED


def make_teb(params: Mapping[str, Any], robot: RobotModel, settings: RunSettings | None = None,
             seed: int = 0) -> Any:
    """A :class:`~lpbench_teb.planner.TebPlanner` for ``robot`` with teb-named ``params``, called every
    control period of the trial's run ``settings`` (the defaults' when ``None``), its homotopy-class
    roadmap sampled from the trial's ``seed``. With ``settings`` saying people are not tracked, the
    problems for tracked people are not built up front (they would be when first needed)."""
    from .config import TebConfig
    from .planner import TebPlanner

    tracks_people = settings is None or settings.track_people
    period = (settings or RunSettings()).control_period
    return TebPlanner(TebConfig.from_params(params), robot, period, prebuild_dynamic=tracks_people, seed=seed)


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
            ignored=IGNORED,
            fixed=FIXED,
            module="lpbench_teb.planner",
            check=check_teb,
        )
    ]
