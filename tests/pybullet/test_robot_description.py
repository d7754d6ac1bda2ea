"""The bundled robot: robot.yaml loads, and the DH model reproduces the URDF's end-effector pose."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from lpbench_core.robot import RobotModel


@pytest.fixture
def urdf_arm(robot: RobotModel):
    """The URDF loaded with its base_link fixed at the origin; yields (client, body, joint index by name)."""
    client = pb.connect(pb.DIRECT)
    body = pb.loadURDF(str(robot.urdf), useFixedBase=True, physicsClientId=client)
    index = {}
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        index[info[1].decode()] = j
        index[info[12].decode()] = j
    yield client, body, index
    pb.disconnect(physicsClientId=client)


def test_robot_yaml_describes_the_paper_robot(robot):
    assert np.ptp(robot.footprint.vertices, axis=0) == pytest.approx([0.90, 0.586])
    assert robot.wheel_radius == 0.0625 and robot.wheel_separation == pytest.approx(0.4452)
    assert robot.limits.max_vel_x == 1.0 and robot.limits.max_vel_theta == 1.5
    assert robot.arm.torque_limits == (330.0, 330.0, 150.0, 56.0, 56.0, 56.0)
    assert robot.payload_mass == 5.0
    assert [s.name for s in robot.lasers] == ["front_laser", "back_laser"]
    assert all(math.degrees(s.fov) == pytest.approx(270.0) for s in robot.lasers)


def test_urdf_masses(robot, urdf_arm):
    client, body, index = urdf_arm
    mass = {
        name: pb.getDynamicsInfo(body, index[name], physicsClientId=client)[0]
        for name in index
        if name.endswith("link")
    }
    arm = (
        "ur_base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
    )
    gripper = ("rg6_body_link", "rg6_finger_left_link", "rg6_finger_right_link")
    free = pb.loadURDF(
        str(robot.urdf), basePosition=[5.0, 0.0, 0.0], flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
    )
    chassis = pb.getDynamicsInfo(free, -1, physicsClientId=client)[0]
    base = chassis + sum(m for name, m in mass.items() if "wheel" in name or "caster" in name)
    assert sum(mass[n] for n in arm) == pytest.approx(32.7, abs=0.1)
    assert sum(mass[n] for n in gripper) == pytest.approx(1.25)
    assert base == pytest.approx(77.0)
    assert mass["payload_link"] == 5.0


def test_dh_forward_kinematics_matches_the_urdf(robot, urdf_arm):
    client, body, index = urdf_arm
    rng = np.random.default_rng(0)
    for q in [np.asarray(robot.transport_pose), *rng.uniform(-math.pi, math.pi, (20, 6))]:
        for name, angle in zip(robot.arm.joints, q):
            pb.resetJointState(body, index[name], angle, physicsClientId=client)
        state = pb.getLinkState(body, index[robot.ee_link], computeForwardKinematics=True, physicsClientId=client)
        expected = robot.arm.forward(q)
        assert np.linalg.norm(np.array(state[4]) - expected[:3, 3]) < 1e-3
        rotation = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        assert np.abs(rotation - expected[:3, :3]).max() < 1e-4


def test_transport_pose_carries_the_load_over_the_base(robot):
    tcp = robot.arm.forward(robot.transport_pose)
    x, y, z = tcp[:3, 3]
    assert abs(x) < 0.45 and abs(y) < 0.293 and z > 0.6
    assert tcp[:3, 2] == pytest.approx([0.0, 0.0, -1.0], abs=1e-2)
