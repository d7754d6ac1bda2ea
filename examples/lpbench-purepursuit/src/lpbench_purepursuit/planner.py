"""The regulated pure-pursuit local planner (after Macenski et al., "Regulated Pure Pursuit for Robot Path
Tracking", 2023, the nav2 controller of that name).

Each cycle, in ``base_link`` unless noted:

1. match the localised pose to the global path (``map``) and pick the carrot, the path point one
   lookahead away (the lookahead grows with the odometry speed);
2. if the carrot lies more than ``rotate_to_heading_min_angle`` to the side, turn in place towards it;
   within ``xy_goal_tolerance`` of the goal, turn in place to the goal heading instead;
3. otherwise drive the arc through the carrot, curvature ``2 y / (x² + y²)``, at the cruise speed
   regulated down on tight arcs, near sensed obstacles and on the approach to the goal;
4. sweep the padded footprint along that arc (or rotation) against the laser returns: the speed is
   limited so that the free part of the arc lasts ``max_allowed_time_to_collision_up_to_carrot``; when
   it is too short to move at all the robot stops, and after ``failure_tolerance`` seconds of standing
   blocked the planner raises :class:`~lpbench_core.errors.PlanningFailed` so the runner can replan.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from enum import IntEnum

import numpy as np

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Path, Pose2D, Twist, wrap_angle
from lpbench_core.maps import KnownMap
from lpbench_core.observation import Observation
from lpbench_core.robot import RobotModel

from .params import PurePursuitParams
from .sweep import FootprintSweep, arc_poses, rotation_poses
from .tracking import PathTracker


class Mode(IntEnum):
    """What the planner did in a cycle (the ``planner.mode`` column of the trace)."""

    TRACK = 0
    ROTATE_TO_PATH = 1
    ROTATE_TO_GOAL = 2
    ARRIVED = 3
    BLOCKED = 4


class RegulatedPurePursuit:
    """A :class:`~lpbench_core.interfaces.LocalPlanner` for a differential-drive base."""

    def __init__(self, params: PurePursuitParams, robot: RobotModel) -> None:
        self.params = params
        self.limits = robot.limits
        self.sweep = FootprintSweep(robot.footprint, params.footprint_padding)
        self.tracker: PathTracker | None = None
        self.goal = Pose2D(0.0, 0.0)
        self.arrived = False
        self.blocked_since: float | None = None
        self._diagnostics: dict[str, float] = {}

    def set_plan(self, path: Path, goal: Pose2D, known_map: KnownMap) -> None:
        if len(path) == 0:
            raise PlanningFailed("the global path is empty")
        self.tracker = PathTracker(path, self.params.max_robot_pose_search_dist)
        self.goal = goal
        self.arrived = False
        self.blocked_since = None

    def diagnostics(self) -> Mapping[str, float]:
        """``mode`` (:class:`Mode`), ``lookahead_dist`` (m), ``curvature`` (1/m), ``clearance`` (m, footprint to
        nearest return), ``free_arc`` (m, checked arc left free) and ``blocked_s`` (s) of the last cycle."""
        return dict(self._diagnostics)

    def compute(self, obs: Observation) -> Twist:
        if self.tracker is None:
            raise PlanningFailed("no global path to follow")
        p = self.params
        position = np.array([obs.pose.x, obs.pose.y])
        points = obs.scan_points()
        self.tracker.locate(position)
        self._diagnostics = {"lookahead_dist": 0.0, "curvature": 0.0, "clearance": self.sweep.clearance(points),
                             "free_arc": math.nan}
        if obs.pose.distance_to(self.goal) <= p.xy_goal_tolerance:
            self.arrived = p.use_rotate_to_heading
            if not self.arrived:
                return self._command(obs, Twist(), Mode.ARRIVED)
        if self.arrived:
            error = float(wrap_angle(self.goal.yaw - obs.pose.yaw))
            if abs(error) <= p.yaw_goal_tolerance:
                return self._command(obs, Twist(), Mode.ARRIVED)
            return self._rotate(obs, error, points, Mode.ROTATE_TO_GOAL)
        lookahead = self._lookahead(obs.velocity.vx)
        carrot = self._carrot(self.tracker, obs.pose, lookahead)
        self._diagnostics["lookahead_dist"] = lookahead
        bearing = math.atan2(carrot[1], carrot[0])
        if p.use_rotate_to_heading and abs(bearing) > p.rotate_to_heading_min_angle:
            return self._rotate(obs, bearing, points, Mode.ROTATE_TO_PATH)
        if p.use_fixed_curvature_lookahead:
            carrot = self._carrot(self.tracker, obs.pose, p.curvature_lookahead_dist)
        curvature = 2.0 * carrot[1] / max(float(carrot @ carrot), 1e-9)
        self._diagnostics["curvature"] = curvature
        remaining = self.tracker.remaining(position)
        speed = self._regulated_speed(curvature, self._diagnostics["clearance"], remaining)
        if p.use_collision_detection:
            horizon = min(p.desired_linear_vel * p.max_allowed_time_to_collision_up_to_carrot, remaining)
            free = self._free_arc(curvature, horizon, points)
            self._diagnostics["free_arc"] = free
            if free < horizon:
                if free < p.min_approach_linear_velocity * p.max_allowed_time_to_collision_up_to_carrot:
                    return self._blocked(obs, f"an obstacle {free:.2f} m ahead on the arc to the path")
                speed = min(speed, free / p.max_allowed_time_to_collision_up_to_carrot)
        return self._command(obs, self._arc(speed, curvature), Mode.TRACK)

    def _carrot(self, tracker: PathTracker, pose: Pose2D, distance: float) -> FloatArray:
        """The carrot ``distance`` ahead on the path, in ``base_link``."""
        carrot = tracker.carrot(np.array([pose.x, pose.y]), distance, self.params.use_interpolation)
        return pose.inverse().transform_points(carrot[None])[0]

    def _lookahead(self, speed: float) -> float:
        p = self.params
        if not p.use_velocity_scaled_lookahead_dist:
            return p.lookahead_dist
        return min(max(abs(speed) * p.lookahead_time, p.min_lookahead_dist), p.max_lookahead_dist)

    def _regulated_speed(self, curvature: float, clearance: float, remaining: float) -> float:
        """Cruise speed (m/s) slowed for tight arcs and nearby obstacles (not below the regulation floor),
        then for the approach to the goal."""
        p = self.params
        curvature_vel = cost_vel = p.desired_linear_vel
        radius = 1.0 / abs(curvature) if curvature else math.inf
        if p.use_regulated_linear_velocity_scaling and radius < p.regulated_linear_scaling_min_radius:
            curvature_vel *= radius / p.regulated_linear_scaling_min_radius
        if p.use_cost_regulated_linear_velocity_scaling and clearance < p.cost_scaling_dist:
            cost_vel *= p.cost_scaling_gain * clearance / p.cost_scaling_dist
        speed = min(max(min(curvature_vel, cost_vel), p.regulated_linear_scaling_min_speed), p.desired_linear_vel)
        if remaining < p.approach_velocity_scaling_dist:
            approach = p.desired_linear_vel * remaining / p.approach_velocity_scaling_dist
            speed = min(speed, max(approach, p.min_approach_linear_velocity))
        return speed

    def _arc(self, speed: float, curvature: float) -> Twist:
        """The command driving ``curvature`` at ``speed``, slowed along the same arc to the drive's limits."""
        speed = min(speed, self.limits.max_vel_x)
        turn = speed * curvature
        if abs(turn) > self.limits.max_vel_theta:
            speed *= self.limits.max_vel_theta / abs(turn)
            turn = math.copysign(self.limits.max_vel_theta, turn)
        return Twist(speed, turn)

    def _rotate(self, obs: Observation, error: float, points: FloatArray, mode: Mode) -> Twist:
        """Turn in place by ``error`` (rad): braking so as to stop on it, within the angular acceleration."""
        p = self.params
        if p.use_collision_detection:
            reach = p.rotate_to_heading_angular_vel * p.max_allowed_time_to_collision_up_to_carrot
            angle = math.copysign(min(abs(error), reach), error)
            if self.sweep.first_hit(rotation_poses(angle, self.sweep.reach), points) is not None:
                return self._blocked(obs, "an obstacle in the way of turning in place")
        rate = min(p.rotate_to_heading_angular_vel, math.sqrt(2.0 * p.max_angular_accel * abs(error)),
                   self.limits.max_vel_theta)
        step = p.max_angular_accel / p.controller_frequency
        turn = min(max(math.copysign(rate, error), obs.velocity.wz - step), obs.velocity.wz + step)
        return self._command(obs, Twist(0.0, turn), mode)

    def _free_arc(self, curvature: float, length: float, points: FloatArray) -> float:
        """Length (m) of the arc ahead, up to ``length``, along which the padded footprint stays clear."""
        poses = arc_poses(curvature, length)
        hit = self.sweep.first_hit(poses, points)
        return length if hit is None else length * hit / len(poses)

    def _blocked(self, obs: Observation, what: str) -> Twist:
        if self.blocked_since is None:
            self.blocked_since = obs.t
        waited = obs.t - self.blocked_since
        if waited >= self.params.failure_tolerance:
            self.blocked_since = None
            raise PlanningFailed(f"blocked for {waited:.1f} s by {what}")
        self._diagnostics["blocked_s"] = waited
        return self._command(obs, Twist(), Mode.BLOCKED, keep_blocked=True)

    def _command(self, obs: Observation, cmd: Twist, mode: Mode, keep_blocked: bool = False) -> Twist:
        if not keep_blocked:
            self.blocked_since = None
            self._diagnostics["blocked_s"] = 0.0
        self._diagnostics["mode"] = float(mode)
        return cmd
