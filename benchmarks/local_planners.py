"""Compute time per cycle of the bundled local planners on a recorded office scene, on one core.

The scene is recorded once: the robot drives the office's main task in pybullet (TEB driving, seed 0)
and every cycle's observation is kept. Each planner, built with its defaults, is then fed the same
observations in order, and each ``compute()`` is timed with ``perf_counter``. Prints ``name: value unit``
lines: p50, p95 and max per planner (DWB also with nav2's BaseObstacle critic in place of lpbench's
ObstacleFootprint, TEB also with homotopy-class planning), with the scene's scan-point count and TEB's
band size (and bands per cycle with classes); MPPI (batch_size x time_steps,
2000 x 56 by default) with the cycles in which it found no command.
Usage: ``python benchmarks/local_planners.py [CYCLES]`` (default 600, i.e. 30 s of driving at 20 Hz).
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from lpbench_core.errors import PlanningFailed
from lpbench_core.observation import Observation
from lpbench_core.params import merge_params
from lpbench_core.registry import Registry
from lpbench_core.robot import load_robot

CONTROL_PERIOD = 0.05


def record(registry: Registry, cycles: int) -> tuple[list[Observation], object, object]:
    """Observations of ``cycles`` control cycles along the office's main task, and the plan and map."""
    robot = load_robot()
    world = registry.world("office")
    task = world.task("main")
    sim = registry.get("simulator", "pybullet").factory(dict(registry.get("simulator", "pybullet").defaults))
    sim.load(world.instance("static"), robot, task.start, 0)
    known = sim.known_map()
    planner_c = registry.get("global_planner", "ompl")
    path = planner_c.factory(dict(planner_c.defaults), robot).plan(sim.observe().pose, task.goal, known, 0)
    driver_c = registry.get("local_planner", "teb")
    driver = driver_c.factory(dict(driver_c.defaults), robot)
    driver.set_plan(path, task.goal, known)
    observations = []
    for _ in range(cycles):
        obs = sim.observe()
        observations.append(obs)
        try:
            sim.apply(driver.compute(obs))
        except PlanningFailed:
            break
        sim.step(CONTROL_PERIOD)
    sim.close()
    return observations, path, known


NAV2_CRITICS = ["RotateToGoal", "Oscillation", "BaseObstacle", "GoalAlign", "PathAlign", "PathDist", "GoalDist"]
"""nav2's tutorial critics: BaseObstacle where lpbench's DWB defaults to ObstacleFootprint."""


def replay(registry: Registry, name: str, observations: list[Observation], path, known, goal,
           overrides: dict[str, object] | None = None) -> tuple[np.ndarray, list[dict[str, float]]]:
    """Compute times (s) of planner ``name`` (defaults plus ``overrides``) fed the recorded observations,
    and its diagnostics."""
    component = registry.get("local_planner", name)
    planner = component.factory(merge_params(component.defaults, overrides or {}, name), load_robot())
    planner.set_plan(path, goal, known)
    times, diagnostics = [], []
    for obs in observations:
        started = time.perf_counter()
        try:
            planner.compute(obs)
        except PlanningFailed:
            pass
        times.append(time.perf_counter() - started)
        diagnostics.append(dict(planner.diagnostics()))
    return np.array(times), diagnostics


def main() -> None:
    cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 600
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    registry = Registry.load()
    observations, path, known = record(registry, cycles)
    goal = registry.world("office").task("main").goal
    points = [len(o.scan_points()) for o in observations]
    print(f"scene.cycles: {len(observations)} cycles")
    print(f"scene.scan_points_p50: {int(np.median(points))} points")
    for label, name, overrides in (("dwb", "dwb", {}), ("dwb_nav2_critics", "dwb", {"critics": NAV2_CRITICS}),
                                   ("teb", "teb", {}), ("teb_classes", "teb", {"enable_homotopy_class_planning": True}),
                                   ("mppi", "mppi", {})):
        times, diagnostics = replay(registry, name, observations, path, known, goal, overrides)
        ms = times * 1e3
        print(f"{label}.compute_p50: {np.percentile(ms, 50):.2f} ms")
        print(f"{label}.compute_p95: {np.percentile(ms, 95):.2f} ms")
        print(f"{label}.compute_max: {ms.max():.2f} ms")
        if label == "dwb":
            print(f"dwb.samples: {int(np.median([d.get('samples', 0) for d in diagnostics]))} trajectories")
        elif label == "mppi":
            print(f"mppi.batch: {registry.get('local_planner', 'mppi').defaults['batch_size']} x "
                  f"{registry.get('local_planner', 'mppi').defaults['time_steps']} samples x steps")
            print(f"mppi.failed_cycles: {sum(d.get('failed', 0.0) for d in diagnostics):.0f} cycles")
        elif label.startswith("teb"):
            keys = [("band_size", "poses"), ("obstacles", "points")]
            if label == "teb_classes":
                keys.append(("bands", "bands"))
            for key, unit in keys:
                values = [d[key] for d in diagnostics if key in d]
                print(f"{label}.{key}_p50: {np.median(values):.0f} {unit}")
                print(f"{label}.{key}_max: {np.max(values):.0f} {unit}")


if __name__ == "__main__":
    main()
