"""The mobile manipulator as planners and metrics see it: footprint, limits, arm kinematics, lasers.

Loaded from a ``robot.yaml`` (see ``robot_description/robot.yaml``). Frames: ``base_link`` has its origin
at the centre of the base on the floor, x forward, z up. Arm poses are 4x4 homogeneous transforms in
``base_link``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path as FsPath
from typing import Any, Mapping

import numpy as np

from .errors import UserError
from .files import read_yaml
from .geometry import FloatArray, Footprint, Pose2D


@dataclass(frozen=True)
class VelocityLimits:
    """Drive limits of the base: m/s, rad/s, m/s², rad/s² (names as in nav2/teb parameter files)."""

    max_vel_x: float = 1.0
    min_vel_x: float = -0.3
    max_vel_theta: float = 1.5
    acc_lim_x: float = 2.0
    acc_lim_theta: float = 2.5
    decel_lim_x: float = -2.0


def transform(xyz: tuple[float, float, float], rpy: tuple[float, float, float]) -> FloatArray:
    """4x4 homogeneous transform from a translation (m) and roll-pitch-yaw (rad, fixed axes X-Y-Z)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    out = np.eye(4)
    out[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    out[:3, 3] = xyz
    return out


@dataclass(frozen=True)
class ArmKinematics:
    """A serial arm in standard Denavit-Hartenberg form mounted on the base.

    ``mount`` is the arm's base frame in ``base_link``; ``tool`` is the end-effector (TCP) frame in the
    last DH frame (the flange). Lengths in metres, angles in radians.
    """

    joints: tuple[str, ...]
    d: tuple[float, ...]
    a: tuple[float, ...]
    alpha: tuple[float, ...]
    mount: FloatArray = field(default_factory=lambda: np.eye(4))
    tool: FloatArray = field(default_factory=lambda: np.eye(4))
    velocity_limits: tuple[float, ...] = ()
    torque_limits: tuple[float, ...] = ()

    def forward(self, q: FloatArray) -> FloatArray:
        """Pose (4x4) of the end-effector in ``base_link`` for joint angles ``q`` (rad)."""
        pose = self.mount.copy()
        for theta, d, a, alpha in zip(np.asarray(q, dtype=float), self.d, self.a, self.alpha):
            ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
            pose = pose @ np.array(
                [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
            )
        return pose @ self.tool


@dataclass(frozen=True)
class LaserMount:
    """A planar laser scanner on the base: mount pose in ``base_link``, field of view and noise."""

    name: str
    mount: Pose2D
    height: float
    fov: float
    resolution: float
    range_min: float
    range_max: float
    noise_std: float


@dataclass(frozen=True)
class RobotModel:
    """Everything about the robot that is not the physics model itself."""

    name: str
    urdf: FsPath
    footprint: Footprint
    limits: VelocityLimits
    arm: ArmKinematics
    transport_pose: tuple[float, ...]
    ee_link: str
    wheel_radius: float
    wheel_separation: float
    payload_mass: float
    lasers: tuple[LaserMount, ...]
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def ee_in_map(self, base: Pose2D, q: FloatArray, base_z: float = 0.0) -> FloatArray:
        """End-effector position (m) in ``map`` for a base pose and arm joints (rad)."""
        world = transform((base.x, base.y, base_z), (0.0, 0.0, base.yaw))
        return (world @ self.arm.forward(q))[:3, 3]


def _pose(entry: Mapping[str, Any] | None) -> FloatArray:
    entry = entry or {}
    return transform(tuple(entry.get("xyz", (0, 0, 0))), tuple(entry.get("rpy", (0, 0, 0))))


def default_robot_path() -> FsPath:
    """The bundled MiR100 + UR10 + RG6 description."""
    return FsPath(str(resources.files("lpbench_robot_description") / "robot.yaml"))


def load_robot(path: FsPath | str | None = None, payload_mass: float | None = None) -> RobotModel:
    """Read a ``robot.yaml``; ``payload_mass`` (kg) overrides the file's payload."""
    path = FsPath(path) if path else default_robot_path()
    data = read_yaml(path)
    try:
        arm = data["arm"]
        dh = arm["dh"]
        kin = ArmKinematics(
            joints=tuple(arm["joints"]),
            d=tuple(dh["d"]),
            a=tuple(dh["a"]),
            alpha=tuple(dh["alpha"]),
            mount=_pose(arm.get("mount")),
            tool=_pose(arm.get("tool")),
            velocity_limits=tuple(arm.get("velocity_limits", ())),
            torque_limits=tuple(arm.get("torque_limits", ())),
        )
        lasers = tuple(
            LaserMount(
                name=s["name"],
                mount=Pose2D(*s["mount"]),
                height=float(s.get("height", 0.2)),
                fov=float(s["fov"]),
                resolution=float(s["resolution"]),
                range_min=float(s["range_min"]),
                range_max=float(s["range_max"]),
                noise_std=float(s.get("noise_std", 0.0)),
            )
            for s in data.get("lasers", ())
        )
        drive = data["drive"]
        return RobotModel(
            name=data["name"],
            urdf=path.parent / data["urdf"],
            footprint=Footprint(np.array(data["footprint"], dtype=float)),
            limits=VelocityLimits(**data.get("limits", {})),
            arm=kin,
            transport_pose=tuple(arm["transport_pose"]),
            ee_link=data["ee_link"],
            wheel_radius=float(drive["wheel_radius"]),
            wheel_separation=float(drive["wheel_separation"]),
            payload_mass=float(data.get("payload", {}).get("mass", 0.0) if payload_mass is None else payload_mass),
            lasers=lasers,
            raw=data,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise UserError(f"{path}: not a valid robot description ({type(exc).__name__}: {exc})") from exc
