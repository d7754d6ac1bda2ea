"""The robot as a pybullet multibody: spawning, wheel and arm actuation, and state in ``base_link`` terms.

pybullet reports a body's base by its inertial frame; this module converts to and from ``base_link``
(centre of the base on the floor, x forward, z up) so callers never see the inertial frame.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Pose2D, Twist
from lpbench_core.robot import RobotModel

from .engine import pb
from .scene import FLOOR_GROUP, MOVING_GROUP, ROBOT_GROUP, STATIC_GROUP

HIDDEN_RGBA = (0.0, 0.0, 0.0, 0.0)


def _rotation(quaternion: tuple[float, ...]) -> FloatArray:
    return np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)


def planar_pose(rotation: FloatArray, origin: FloatArray) -> Pose2D:
    """The floor-plane pose (x, y, yaw) of a frame with ``rotation`` (3x3) and ``origin`` (3,)."""
    return Pose2D(float(origin[0]), float(origin[1]), math.atan2(rotation[1, 0], rotation[0, 0]))


def _yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


class RobotBody:
    """The mobile manipulator loaded from ``robot.urdf`` into pybullet client ``client``.

    ``payload_mass`` (kg) replaces the mass of the payload link (robot.yaml ``pybullet.payload_link``, if
    any); 0 makes the payload massless, untouchable and invisible. The arm joints are held by position
    servos with gains ``position_gain``/``velocity_gain``, each limited to its torque (N·m) and speed
    (rad/s) limits from the robot model.
    """

    def __init__(
        self, client: int, robot: RobotModel, payload_mass: float, position_gain: float, velocity_gain: float
    ) -> None:
        self.client = client
        self.robot = robot
        self.position_gain = position_gain
        self.velocity_gain = velocity_gain
        if not robot.urdf.is_file():
            raise UserError(f"robot {robot.name!r}: URDF {robot.urdf} does not exist")
        self.body = pb.loadURDF(str(robot.urdf), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
        joints = {}
        links = {}
        for j in range(pb.getNumJoints(self.body, physicsClientId=client)):
            info = pb.getJointInfo(self.body, j, physicsClientId=client)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
        drive = robot.raw["drive"]
        self.wheels = [self._find(joints, drive[k], "joint") for k in ("left_wheel_joint", "right_wheel_joint")]
        self.wheel_torque = float(drive["wheel_torque_limit"])
        self._wheel_targets: tuple[float, float] | None = None
        self.arm = [self._find(joints, name, "joint") for name in robot.arm.joints]
        self.ee_link = self._find(links, robot.ee_link, "link")
        dynamics = pb.getDynamicsInfo(self.body, -1, physicsClientId=client)
        self._inertial_offset = np.array(dynamics[3])
        self._inertial_rotation = _rotation(dynamics[4])
        self._inertial_orientation = dynamics[4]
        mask = FLOOR_GROUP | STATIC_GROUP | MOVING_GROUP
        for link in [-1, *joints.values()]:
            pb.setCollisionFilterGroupMask(self.body, link, ROBOT_GROUP, mask, physicsClientId=client)
        payload = robot.raw.get("pybullet", {}).get("payload_link")
        self.payload_link = None if payload is None else self._find(links, payload, "link")
        if self.payload_link is not None:
            self._set_payload(self.payload_link, payload_mass)

    def _find(self, index: dict[str, int], name: str, kind: str) -> int:
        if name not in index:
            raise UserError(f"{self.robot.urdf}: the robot description names {kind} {name!r}, which the URDF lacks")
        return index[name]

    def _set_payload(self, link: int, mass: float) -> None:
        if mass > 0.0:
            old = pb.getDynamicsInfo(self.body, link, physicsClientId=self.client)
            inertia = np.array(old[2]) * (mass / old[0])
            pb.changeDynamics(
                self.body, link, mass=mass, localInertiaDiagonal=inertia.tolist(), physicsClientId=self.client
            )
            return
        pb.changeDynamics(self.body, link, mass=0.0, localInertiaDiagonal=[0.0, 0.0, 0.0], physicsClientId=self.client)
        pb.setCollisionFilterGroupMask(self.body, link, 0, 0, physicsClientId=self.client)
        pb.changeVisualShape(self.body, link, rgbaColor=HIDDEN_RGBA, physicsClientId=self.client)

    def place(self, pose: Pose2D, arm_joints: FloatArray) -> None:
        """Put ``base_link`` at ``pose`` (map, on the floor), at rest, with the arm at ``arm_joints`` (rad)."""
        rotation = _rotation(_yaw_quaternion(pose.yaw))
        position = np.array([pose.x, pose.y, 0.0]) + rotation @ self._inertial_offset
        orientation = pb.multiplyTransforms(
            [0, 0, 0], _yaw_quaternion(pose.yaw), [0, 0, 0], self._inertial_orientation
        )[1]
        pb.resetBasePositionAndOrientation(self.body, position.tolist(), orientation, physicsClientId=self.client)
        pb.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        for joint in self.wheels:
            pb.resetJointState(self.body, joint, 0.0, 0.0, physicsClientId=self.client)
        for joint, q in zip(self.arm, arm_joints):
            pb.resetJointState(self.body, joint, float(q), 0.0, physicsClientId=self.client)

    def _base_frames(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Rotation (3x3) and origin (3,) of ``base_link`` in ``map``, and the base's centre of mass (3,)."""
        position, orientation = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        rotation = _rotation(orientation) @ self._inertial_rotation.T
        centre = np.array(position)
        return rotation, centre - rotation @ self._inertial_offset, centre

    def base_transform(self) -> tuple[FloatArray, FloatArray]:
        """Rotation (3x3) and origin (3,) of ``base_link`` in ``map``."""
        rotation, origin, _ = self._base_frames()
        return rotation, origin

    def base_state(self) -> tuple[Pose2D, float, Twist]:
        """Planar pose of ``base_link`` in ``map``, the height (m) of its origin, and its velocity expressed
        in ``base_link`` (m/s, rad/s)."""
        rotation, origin, centre = self._base_frames()
        linear, angular = pb.getBaseVelocity(self.body, physicsClientId=self.client)
        (ax, ay, az), (rx, ry, rz) = angular, (origin - centre).tolist()
        swept = np.array([ay * rz - az * ry, az * rx - ax * rz, ax * ry - ay * rx])  # angular x (origin - centre)
        v = rotation.T @ (np.array(linear) + swept)
        w = rotation.T @ np.array(angular)
        return planar_pose(rotation, origin), float(origin[2]), Twist(vx=float(v[0]), wz=float(w[2]), vy=float(v[1]))

    def drive_wheels(self, left: float, right: float) -> None:
        """Wheel speed targets (rad/s), reached within the wheel torque limit. pybullet keeps them until they
        are set anew, so targets equal to the last ones are not sent again."""
        if (left, right) == self._wheel_targets:
            return
        self._wheel_targets = (left, right)
        pb.setJointMotorControlArray(
            self.body,
            self.wheels,
            pb.VELOCITY_CONTROL,
            targetVelocities=[left, right],
            forces=[self.wheel_torque, self.wheel_torque],
            physicsClientId=self.client,
        )

    def wheel_speeds(self) -> tuple[float, float]:
        """Measured (left, right) wheel speeds (rad/s)."""
        left, right = pb.getJointStates(self.body, self.wheels, physicsClientId=self.client)
        return left[1], right[1]

    def command_arm(self, q: FloatArray) -> None:
        """Joint targets (rad) for the arm's position servos."""
        arm = self.robot.arm
        for joint, target, torque, speed in zip(self.arm, q, arm.torque_limits, arm.velocity_limits):
            pb.setJointMotorControl2(
                self.body,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=float(target),
                force=torque,
                maxVelocity=speed,
                positionGain=self.position_gain,
                velocityGain=self.velocity_gain,
                physicsClientId=self.client,
            )

    def arm_joints(self) -> FloatArray:
        """Measured arm angles (rad)."""
        return np.array([s[0] for s in pb.getJointStates(self.body, self.arm, physicsClientId=self.client)])

    def ee_position(self) -> FloatArray:
        """Position (m) of the end-effector link in ``map``."""
        state = pb.getLinkState(self.body, self.ee_link, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(state[4])

    def touching(self) -> set[int]:
        """Bodies the robot is in contact with after the last physics step."""
        return {c[2] for c in pb.getContactPoints(bodyA=self.body, physicsClientId=self.client)}
