"""What a local planner sees each control cycle: time, localisation, odometry, laser scans, arm joints.

Planners get nothing else; ground truth goes to the recorder only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import FloatArray, Pose2D, Twist
from .people import PeopleState, TrackedPeople


@dataclass(frozen=True)
class LaserScan:
    """One planar scan, as a ROS ``sensor_msgs/LaserScan``: ranges (m) at angles (rad) in the scanner's
    frame, which sits at ``mount`` in ``base_link``. Returns outside [range_min, range_max] are ``inf``."""

    mount: Pose2D
    angle_min: float
    angle_increment: float
    ranges: FloatArray
    range_min: float
    range_max: float

    @property
    def angles(self) -> FloatArray:
        return self.angle_min + self.angle_increment * np.arange(len(self.ranges))

    def points(self) -> FloatArray:
        """The valid returns as (N, 2) points in ``base_link`` (m)."""
        r = self.ranges
        valid = np.isfinite(r) & (r >= self.range_min) & (r <= self.range_max)
        a = self.angles[valid]
        local = np.column_stack([r[valid] * np.cos(a), r[valid] * np.sin(a)])
        return self.mount.transform_points(local)


@dataclass(frozen=True)
class Observation:
    """The robot's view at sim time ``t`` (s).

    ``pose`` is the localised base pose in ``map`` (as AMCL would give it: truth plus seeded noise);
    ``velocity`` is the wheel-odometry twist in ``base_link``; ``odom_pose`` the integrated odometry in
    ``odom`` (it drifts); ``arm_joints`` the measured arm angles (rad); ``people`` the people a tracker
    reports, those the lasers see (run setting ``track_people``; ``None`` when off or in a world without
    people).
    """

    t: float
    pose: Pose2D
    velocity: Twist
    odom_pose: Pose2D
    scans: tuple[LaserScan, ...]
    arm_joints: FloatArray
    people: TrackedPeople | None = None

    def scan_points(self) -> FloatArray:
        """Valid returns of all scanners as (N, 2) points in ``base_link``."""
        parts = [s.points() for s in self.scans]
        return np.vstack(parts) if parts else np.empty((0, 2))

    def scan_points_in_map(self) -> FloatArray:
        """Valid returns of all scanners as (N, 2) points in ``map`` (via the localised pose)."""
        return self.pose.transform_points(self.scan_points())

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.t, self.pose.x, self.pose.y, self.pose.yaw))


@dataclass(frozen=True)
class GroundTruth:
    """What the recorder samples from the simulator (never shown to planners).

    Base pose in ``map``; base twist in ``base_link``; end-effector positions in ``map`` (m): ``ee_actual``
    from the physics link state, ``ee_expected`` from the base's true pose composed with the arm's forward
    kinematics at the commanded joints; ``clearance`` is the distance (m) from the footprint to the nearest
    obstacle (0 in contact; NaN when the simulator measures it after the trial, see
    :class:`~lpbench_core.interfaces.Simulator`); ``contact`` names what the robot touches (anything but the
    floor and people), or ""; ``people`` is every person's state, ``None`` in a world without people.
    """

    t: float
    pose: Pose2D
    twist: Twist
    ee_actual: FloatArray
    ee_expected: FloatArray
    clearance: float
    contact: str = ""
    people: PeopleState | None = None
