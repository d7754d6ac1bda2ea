"""Registers the ``ompl`` global planner. OMPL and fcl are imported only when a planner is made."""

from __future__ import annotations

from typing import Any, Mapping

from lpbench_core.components import GlobalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.interfaces import GlobalPlanner
from lpbench_core.robot import RobotModel

DEFAULTS: Mapping[str, Any] = {
    "planner": "RRTConnect",  # any OMPL geometric planner: RRTConnect, RRTstar, PRMstar, BITstar, ...
    "time_limit": 5.0,  # s, wall-clock cap on the search
    "refine_iterations": 2000,  # iterations an optimising planner improves its first solution (0: until time_limit)
    "objective": "path_length",  # or "path_length_clearance"
    "clearance_weight": 0.25,  # m; with path_length_clearance a metre at clearance c costs 1 + w / c
    "simplify": True,  # shorten the solution: skip vertices, then cut corners (diff drive); OMPL's simplifier (holonomic)
    "smoothing_margin": 0.5,  # m the footprint is grown by where simplification cuts a corner inside segments
    "waypoint_spacing": 0.05,  # m between output waypoints
    "safety_margin": 0.25,  # m the footprint is grown by: keeps routes a braking distance off obstacles
    "state_space": "se2",  # or "reeds_shepp", "dubins"
    "motion_model": "diff_drive",  # se2 only: turn on the spot, drive straight, turn; or "holonomic" (OMPL's)
    "allow_reversing": True,  # diff_drive: where no forward path leaves the start, back out of it
    "turning_radius": 0.5,  # m, for the reeds_shepp and dubins spaces
    "collision_check_resolution": 0.05,  # m of state-space distance between checked states; keep < safety_margin
    "verbose": False,  # print OMPL's log
}


def make_ompl(params: Mapping[str, Any], robot: RobotModel) -> GlobalPlanner:
    """An OMPL planner for ``robot``'s footprint."""
    from .planner import OmplPlanner, Settings

    return OmplPlanner(Settings.from_params(params), robot.footprint)


@hookimpl
def lpbench_global_planners() -> list[GlobalPlannerComponent]:
    return [
        GlobalPlannerComponent(
            name="ompl",
            factory=make_ompl,
            description="OMPL sampling-based planners (RRT-Connect, RRT*, PRM*, BIT*, ...) on SE(2) with fcl collision checks",
            defaults=DEFAULTS,
            module="lpbench_ompl.planner",
        )
    ]
