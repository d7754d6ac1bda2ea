"""Parameters of the regulated pure-pursuit planner, named as nav2's Regulated Pure Pursuit controller.

Names follow nav2's ``RegulatedPurePursuitController`` so that its YAML section carries over; the defaults
are chosen for the MiR100 of the benchmark (1.0 m/s, 1.5 rad/s drive) instead of nav2's generic ones.
Four keys come from elsewhere in nav2 because the planner does the job those nodes do there:
``xy_goal_tolerance`` / ``yaw_goal_tolerance`` (the goal checker: when to stop translating and when
the final rotation is done), ``footprint_padding`` (the costmap's) and ``controller_frequency`` /
``failure_tolerance`` (the controller server's).

Units: m, s, rad, m/s, rad/s, rad/s².
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from lpbench_core.errors import UserError


@dataclass(frozen=True)
class PurePursuitParams:
    """Every parameter with its default; the plugin's ``defaults`` are exactly these fields."""

    desired_linear_vel: float = 0.8
    """Cruise speed (m/s) before any regulation."""
    lookahead_dist: float = 0.9
    """Distance (m) to the carrot when the lookahead is not velocity-scaled."""
    min_lookahead_dist: float = 0.5
    """Smallest velocity-scaled lookahead (m)."""
    max_lookahead_dist: float = 1.5
    """Largest velocity-scaled lookahead (m)."""
    lookahead_time: float = 1.5
    """Velocity-scaled lookahead = measured speed × this (s), clamped to [min, max]."""
    use_velocity_scaled_lookahead_dist: bool = True
    """Scale the lookahead with the odometry speed (adaptive pure pursuit)."""
    use_interpolation: bool = True
    """Put the carrot exactly one lookahead away, between path points, instead of on the first point beyond."""
    use_fixed_curvature_lookahead: bool = False
    """Take the curvature from a second carrot at ``curvature_lookahead_dist`` instead of the lookahead one."""
    curvature_lookahead_dist: float = 0.6
    """Distance (m) of the curvature carrot when ``use_fixed_curvature_lookahead`` is on."""
    allow_reversing: bool = False
    """Accepted so that nav2 files carry over; this planner drives forwards only, so it must stay false."""
    use_rotate_to_heading: bool = True
    """Turn in place towards the path when it lies far to the side or behind, and to the goal heading."""
    rotate_to_heading_angular_vel: float = 1.0
    """Yaw rate (rad/s) of in-place rotations."""
    rotate_to_heading_min_angle: float = 0.785
    """Bearing of the carrot (rad) above which the robot turns in place instead of driving an arc."""
    max_angular_accel: float = 2.5
    """Yaw acceleration (rad/s²) allowed while rotating in place; rotations also brake with it."""
    use_regulated_linear_velocity_scaling: bool = True
    """Slow down on tight arcs: speed × radius / ``regulated_linear_scaling_min_radius`` below that radius."""
    regulated_linear_scaling_min_radius: float = 0.9
    """Arc radius (m) below which the curvature regulation slows the robot."""
    regulated_linear_scaling_min_speed: float = 0.25
    """Floor (m/s) of the curvature and proximity regulations."""
    use_cost_regulated_linear_velocity_scaling: bool = True
    """Slow down near sensed obstacles: speed × gain × clearance / ``cost_scaling_dist`` below that clearance."""
    cost_scaling_dist: float = 0.6
    """Clearance (m) between the footprint and the nearest scan return below which the robot slows."""
    cost_scaling_gain: float = 1.0
    """Gain of the proximity regulation (at most 1)."""
    use_collision_detection: bool = True
    """Sweep the footprint along the commanded arc and slow, stop and fail for sensed obstacles on it."""
    max_allowed_time_to_collision_up_to_carrot: float = 1.5
    """Time (s) the command is projected ahead; the speed is limited so that the free arc lasts this long."""
    footprint_padding: float = 0.05
    """Margin (m) added around the footprint in the collision sweep."""
    failure_tolerance: float = 1.0
    """Time (s) the robot may stand blocked before the planner raises ``PlanningFailed`` (the runner replans)."""
    min_approach_linear_velocity: float = 0.05
    """Slowest speed (m/s) of the approach to the goal; a free arc shorter than this speed × the
    collision time counts as blocked."""
    approach_velocity_scaling_dist: float = 1.0
    """Remaining path length (m) below which the speed falls in proportion to it."""
    max_robot_pose_search_dist: float = 10.0
    """Path length (m) ahead of the last matched point searched for the robot's closest point."""
    xy_goal_tolerance: float = 0.15
    """Distance (m) to the goal at which translation ends and the final rotation starts."""
    yaw_goal_tolerance: float = 0.1
    """Heading error (rad) at which the final rotation ends."""
    controller_frequency: float = 20.0
    """Rate (Hz) the planner is called at; sets the time step of the angular acceleration limit."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                continue
            if not math.isfinite(value) or value < 0:
                raise UserError(f"purepursuit: {f.name} must be a finite number >= 0, got {value!r}")
        positive = ("desired_linear_vel", "lookahead_dist", "min_lookahead_dist", "lookahead_time",
                    "rotate_to_heading_angular_vel", "max_angular_accel", "regulated_linear_scaling_min_radius",
                    "cost_scaling_dist", "max_allowed_time_to_collision_up_to_carrot", "controller_frequency")
        for name in positive:
            if getattr(self, name) <= 0:
                raise UserError(f"purepursuit: {name} must be above 0, got {getattr(self, name)!r}")
        if self.min_lookahead_dist > self.max_lookahead_dist:
            raise UserError("purepursuit: min_lookahead_dist must not exceed max_lookahead_dist")
        if self.allow_reversing:
            raise UserError("purepursuit: allow_reversing is not supported (the planner drives forwards only)")
        if self.use_fixed_curvature_lookahead and self.curvature_lookahead_dist <= 0:
            raise UserError("purepursuit: curvature_lookahead_dist must be above 0")
        if self.cost_scaling_gain > 1.0:
            raise UserError(f"purepursuit: cost_scaling_gain must be at most 1, got {self.cost_scaling_gain}")

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> PurePursuitParams:
        """The typed view of the merged parameter dict the core hands to the factory."""
        return cls(**params)


DEFAULTS: dict[str, Any] = asdict(PurePursuitParams())
"""The flat defaults of the plugin's descriptor: the only keys a user may set."""
