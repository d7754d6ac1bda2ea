"""In-test components for the core's own tests: a kinematic simulator and simple planners.

These exist only to exercise the runner, registry and store; the real components are tested with the
real engines in their own test folders.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import time

import numpy as np

from lpbench_core import scenes
from lpbench_core.components import (
    GlobalPlannerComponent,
    LocalPlannerComponent,
    MetricComponent,
    MetricValue,
    SimulatorComponent,
    WorldComponent,
)
from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import Path, Pose2D, Twist
from lpbench_core.hookspecs import hookimpl
from lpbench_core.maps import KnownMap
from lpbench_core.observation import GroundTruth, Observation
from lpbench_core.plugins import PluginInfo
from lpbench_core.worlds import parse_world


class KinematicSim:
    """A unicycle that does exactly what it is told; contact when its centre enters an obstacle. Its
    localisation is ``localisation_offset`` (m) ahead of the truth in x, plus a little noise."""

    def __init__(self, params: dict) -> None:
        self.dt = 1.0 / params["physics_rate"]
        self.offset = params["localisation_offset"]
        self.time = 0.0

    def load(self, world, robot, start, seed):
        self.instance, self.robot, self.pose, self.cmd = world, robot, start, Twist()
        self.rng = np.random.default_rng(seed)
        self.time = 0.0

    def known_map(self):
        return KnownMap.from_obstacles(self.instance.mapped_obstacles, self.instance.world.bounds, 0.1)

    def observe(self):
        noisy = Pose2D(self.pose.x + self.offset + self.rng.normal(0, 1e-3), self.pose.y, self.pose.yaw)
        scans = scenes.scan_of_points(scenes.outline_points(self.instance.world, self.instance.variant.name), self.pose, self.robot)
        return Observation(self.time, noisy, self.cmd, noisy, scans, np.zeros(6))

    def apply(self, cmd):
        self.cmd = cmd

    def step(self, duration):
        for _ in range(round(duration / self.dt)):
            self.pose = self.pose.compose(Pose2D(self.cmd.vx * self.dt, 0.0, self.cmd.wz * self.dt))
            self.time += self.dt

    def ground_truth(self):
        hit = [o.id for o in self.instance.obstacles if o.contains(np.array([[self.pose.x, self.pose.y]]))[0]]
        ee = np.array([self.pose.x, self.pose.y, 1.0])
        return GroundTruth(self.time, self.pose, self.cmd, ee, ee, 1.0, hit[0] if hit else "")

    def close(self):
        pass


class StraightLine:
    """A straight path; ``fail`` makes it fail always, ``fail_replans_near`` fails replans that start
    less than that far (m) from the first start, as a planner boxed in by what it sensed would."""

    def __init__(self, params, robot):
        self.fail, self.fail_near = params["fail"], params["fail_replans_near"]
        self.first = None

    def plan(self, start, goal, known_map, seed):
        self.first = self.first or start
        if self.fail:
            raise PlanningFailed("no path (asked to fail)")
        if start is not self.first and start.distance_to(self.first) < self.fail_near:
            raise PlanningFailed("boxed in")
        return Path.from_xy(np.array([[start.x, start.y], [goal.x, goal.y]])).resampled(0.1)


class GoToGoal:
    """Drives at the goal; its ``mode`` parameter makes it misbehave in chosen ways (``exit`` and
    ``sigkill`` end the process that runs the trial)."""

    def __init__(self, params, robot):
        self.mode, self.speed, self.calls = params["mode"], params["speed"], 0
        self.plans = 0

    def set_plan(self, path, goal, known_map):
        self.goal, self.plans = goal, self.plans + 1

    def compute(self, obs):
        self.calls += 1
        self.pose = obs.pose
        if self.mode == "raise":
            raise RuntimeError("boom")
        if self.mode == "nan":
            return Twist(float("nan"), 0.0)
        if self.mode == "busy":  # 0.3 s of CPU time, however long that takes on a shared machine
            cpu_started = time.process_time()
            while time.process_time() - cpu_started < 0.3:
                pass
        if self.mode == "hang":
            time.sleep(3600)
        if self.mode == "exit":
            print("fake planner: exiting the process", file=sys.stderr, flush=True)
            os._exit(3)
        if self.mode == "sigkill":
            os.kill(os.getpid(), signal.SIGKILL)
        if self.mode == "fail_once" and self.plans < 2:
            raise PlanningFailed("blocked")
        if self.mode == "fail":
            raise PlanningFailed("blocked")
        if self.mode == "stand":
            return Twist()
        if self.mode == "stall" and self.plans < 2:
            return Twist()
        heading = math.atan2(self.goal.y - obs.pose.y, self.goal.x - obs.pose.x)
        err = math.remainder(heading - obs.pose.yaw, math.tau)
        return Twist(self.speed if abs(err) < 0.5 else 0.0, max(-1.5, min(1.5, 2.0 * err)))

    def local_plan(self):
        """Five poses on the straight line to the goal from the last observed pose (``mode`` ``no_plan``:
        none; ``bad_plan``: a shape no plan has)."""
        if self.mode == "no_plan" or not hasattr(self, "pose"):
            return None
        if self.mode == "bad_plan":
            return np.zeros((4, 2))
        ahead = np.linspace(0.0, 1.0, 5)[:, None]
        start, goal = np.array([self.pose.x, self.pose.y]), np.array([self.goal.x, self.goal.y])
        return np.column_stack([start + ahead * (goal - start), np.full(5, self.pose.yaw)])

    def diagnostics(self):
        values = {"calls": float(self.calls), "blas_threads": float(os.environ.get("OPENBLAS_NUM_THREADS", "nan")),
                  "omp_threads": float(os.environ.get("OMP_NUM_THREADS", "nan"))}
        if self.mode == "pid":  # drives as "ok" does, and tells which process ran the trial
            values["pid"] = float(os.getpid())
        return values


class TravelledX:
    def __init__(self, params):
        pass

    def compute(self, trace):
        return {"travelled_x": float(trace.samples["x"][-1] - trace.samples["x"][0]) if len(trace) else math.nan}


LINE = parse_world({
    "name": "line",
    "bounds": [-2, -3, 12, 3],
    "obstacles": [{"id": "post", "center": [5.0, 2.5], "size": [0.2, 0.2, 1.0]}],
    "tasks": [{"name": "main", "start": [0, 0, 0], "goal": [6, 0, 0]},
              {"name": "far", "start": [0, 0, 0], "goal": [10, 0, 0]}],
    "variants": {"wall": {"add": [{"id": "wall", "center": [3.0, 0.0], "size": [0.2, 6.0, 1.0]}]},
                 # unmapped, and under the footprint at the start: the scan clears it as the robot itself
                 "underfoot": {"add": [{"id": "stone", "center": [-0.2, 0.0], "size": [0.04, 0.04, 0.1]}]}},
})


@hookimpl
def lpbench_simulators():
    return [SimulatorComponent("kinematic", KinematicSim, "unicycle", {"physics_rate": 400.0, "localisation_offset": 0.0})]


@hookimpl
def lpbench_global_planners():
    return [GlobalPlannerComponent("straight", StraightLine, "a straight line",
                                   {"fail": False, "fail_replans_near": 0.0})]


@hookimpl
def lpbench_local_planners():
    return [LocalPlannerComponent("gotogoal", GoToGoal, "drive at the goal", {"mode": "ok", "speed": 1.0})]


@hookimpl
def lpbench_metrics():
    return [MetricComponent("travelled_x", TravelledX, "x displacement", values=(MetricValue("travelled_x", "m", "none"),))]


@hookimpl
def lpbench_worlds():
    return [WorldComponent("line", lambda: LINE, "a line")]


FAKE = (sys.modules[__name__], PluginInfo("fakes", "lpbench-test-fakes", "0"))
