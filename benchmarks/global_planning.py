"""Planning time and path length of the OMPL global planner on each shipped world's main task.

Prints ``name: value unit`` lines, e.g. ``office.RRTConnect.planning_time: 0.58 s``, for RRT-Connect,
RRT* (stopping ``refine_iterations`` after its first solution or at its time limit), PRM* (until its time
limit) and BIT*, all with the component's default parameters and seed 0 on the static known map.

Run: ``python benchmarks/global_planning.py``
"""

from __future__ import annotations

from lpbench_core.errors import PlanningFailed
from lpbench_core.maps import KnownMap
from lpbench_core.registry import Registry
from lpbench_core.robot import load_robot
from lpbench_ompl.plugin import DEFAULTS, make_ompl

WORLDS = ("playground", "office", "warehouse")
PLANNERS = ("RRTConnect", "RRTstar", "PRMstar", "BITstar")
SEED = 0


def main() -> None:
    registry = Registry.load()
    robot = load_robot()
    print(f"time_limit: {DEFAULTS['time_limit']:g} s")
    print(f"refine_iterations: {DEFAULTS['refine_iterations']} iterations")
    for name in WORLDS:
        world = registry.world(name)
        known = KnownMap.from_obstacles(world.instance("static").mapped_obstacles, world.bounds)
        task = world.task("main")
        print(f"{name}.reference_route_length: {task.route_length} m")
        for planner_name in PLANNERS:
            planner = make_ompl({**DEFAULTS, "planner": planner_name}, robot)
            key = f"{name}.{planner_name}"
            try:
                path = planner.plan(task.start, task.goal, known, SEED)
            except PlanningFailed as exc:
                print(f"# {key}: {exc.reason}")
                print(f"{key}.failed: 1 count")
                path = None
            d = planner.diagnostics()
            print(f"{key}.planning_time: {d['planning_time_s']:.3f} s")
            print(f"{key}.solve_time: {d['solve_time_s']:.3f} s")
            if path is not None:
                print(f"{key}.path_length: {path.length():.2f} m")


if __name__ == "__main__":
    main()
