"""Registers the ``ompl`` global planner. OMPL and fcl are imported only when a planner is made."""

from __future__ import annotations

from typing import Any, Mapping

from lpbench_core.components import GlobalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.interfaces import GlobalPlanner
from lpbench_core.robot import RobotModel

DEFAULTS: Mapping[str, Any] = {
    "route": "grid",  # diff drive: the cheapest route on the map's distance transform, OMPL only where the footprint cannot drive it; or "none": OMPL all the way
    "inflation_radius": 1.2,  # m from obstacles (to the robot's centre) within which the route's cost grows, as nav2's inflation layer
    "cost_scaling_factor": 3.0,  # 1/m, how fast that cost falls off with distance (nav2's)
    "cost_travel_multiplier": 4.0,  # a metre driven touching the margin costs 1 + this, falling off to 1 (Smac 2D's name; NavFn's 0.8 * 252 / 50)
    "planner": "RRTConnect",  # OMPL geometric planner where the route leaves it a stretch, or all the way: RRTConnect, RRTstar, PRMstar, BITstar, ...
    "search_iterations": 50000,  # iterations each OMPL search over the whole map may take: the same on any machine (0: time_limit alone)
    "time_limit": 30.0,  # s, wall-clock fuse on each OMPL search, for planners whose iterations are slow (what it stops depends on the machine)
    "refine_iterations": 2000,  # iterations an optimising planner improves its first solution (0: until a limit)
    "objective": "path_length",  # or "path_length_clearance"
    "clearance_weight": 0.25,  # m; with path_length_clearance a metre at clearance c costs 1 + w / c
    "simplify": True,  # shorten OMPL's solutions: skip vertices (diff drive; all the way, then also cut corners); OMPL's simplifier (holonomic)
    "smoothing_margin": 0.5,  # m the footprint is grown by where simplification cuts a corner inside segments (route: none)
    "waypoint_spacing": 0.05,  # m between output waypoints
    "safety_margin": 0.25,  # m the footprint is grown by: keeps routes a braking distance off obstacles
    "min_safety_margin": 0.05,  # m: where no route leaves room at safety_margin, the margin the plan is made with instead (a narrow passage is driven close, not refused)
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


def check_ompl(params: Mapping[str, Any]) -> None:
    """The planner's rules for its parameters (a :class:`UserError` naming the first broken one)."""
    from .planner import Settings

    Settings.from_params(params)


@hookimpl
def lpbench_global_planners() -> list[GlobalPlannerComponent]:
    return [
        GlobalPlannerComponent(
            name="ompl",
            factory=make_ompl,
            description="the cheapest route on the map's inflated distance transform, OMPL's planners (RRT-Connect, "
                        "RRT*, BIT*, ...) on SE(2) where the footprint cannot drive it; fcl collision checks",
            defaults=DEFAULTS,
            module="lpbench_ompl.planner",
            check=check_ompl,
        )
    ]
