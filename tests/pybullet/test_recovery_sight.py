"""What the recoveries see in the pybullet world: the obstacles on the map as well as the scan, so that they
keep clear of a mapped obstacle the lasers pass over (or see too sparsely)."""

from __future__ import annotations

import numpy as np
import pytest

from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.recoveries import run_recovery
from lpbench_core.robot import RobotModel
from lpbench_core.runner import TrialLoop
from lpbench_core.scenario import RunSettings

from .conftest import QUIET, make_world

LOW = 0.1
"""Height (m) of a pallet the lasers, which scan 0.19 m above the floor, pass over."""


def test_a_spin_keeps_clear_of_a_mapped_pallet_the_lasers_pass_over(simulate, robot: RobotModel):
    # The pallet's corner (0.38, 0.36) lies 0.523 m from the centre, inside the 0.537 m the footprint's
    # corners sweep: turning left, the front-left corner (0.45, 0.293) passes through it; turning right,
    # every corner moves away from it (the rear-left one ends at 57 degrees, left of the pallet's x = 0.38).
    world = make_world({"id": "pallet", "center": [0.88, 0.86], "size": [1.0, 1.0, LOW]})
    sim = simulate(world, **QUIET)
    loop = TrialLoop(sim, None, None, Pose2D(0.0, 0.0), Pose2D(10.0, 0.0), RunSettings(), 0, 0, robot)
    seen = loop.returns_outside(sim.observe())
    assert not len(seen) or np.hypot(seen[:, 0], seen[:, 1]).min() > 2.0  # the lasers do not see it
    points = loop.obstacle_points(1.0)
    assert len(points) and np.isclose(points, [0.38, 0.36], atol=1e-3).all(axis=1).any()  # its corner
    assert run_recovery("spin", loop, RunSettings()) == "turned 1.57 rad to the right"
    assert sim.ground_truth().contact == ""


def test_obstacle_points_are_in_base_link_and_within_the_distance_asked(simulate, robot: RobotModel):
    world = make_world({"id": "crate", "center": [2.0, 0.0], "size": [0.4, 0.4, 1.0]})
    sim = simulate(world, start=Pose2D(1.0, 0.0, np.pi / 2), **QUIET)
    loop = TrialLoop(sim, None, None, Pose2D(1.0, 0.0, np.pi / 2), Pose2D(10.0, 0.0), RunSettings(), 0, 0, robot)
    points = loop.obstacle_points(1.2)
    assert len(points) and (np.hypot(points[:, 0], points[:, 1]) <= 1.2).all()
    # facing +y, the crate's near face x = 1.8 (0.8 m ahead in map x) is 0.8 m to the robot's right
    assert points[:, 1].max() == pytest.approx(-0.8, abs=0.005)
    assert np.abs(points[:, 0]).max() == pytest.approx(0.2, abs=0.005)  # the crate is 0.4 m wide


def test_a_recovery_starts_from_rest(simulate, robot: RobotModel):
    sim = simulate(make_world(), **QUIET)
    loop = TrialLoop(sim, None, None, Pose2D(0.0, 0.0), Pose2D(10.0, 0.0), RunSettings(), 0, 0, robot)
    for _ in range(30):  # 1.5 s at full speed: up to 1 m/s in 0.5 s at 2 m/s²
        loop.drive(Twist(robot.limits.max_vel_x, 0.0))
    moving = sim.observe()
    assert moving.velocity.vx == pytest.approx(robot.limits.max_vel_x, abs=0.02)
    loop.come_to_rest()
    stopped = sim.observe()
    assert abs(stopped.velocity.vx) < 0.01 and abs(stopped.velocity.wz) < 0.01
    # braking at 2 m/s² from 1 m/s takes 0.5 s over 0.25 m, and the stop command lands at a cycle's start
    braking = robot.limits.max_vel_x / -robot.limits.decel_lim_x
    assert stopped.t - moving.t == pytest.approx(braking, abs=2 * loop.control_period)
    assert stopped.pose.x - moving.pose.x == pytest.approx(robot.limits.max_vel_x * braking / 2, abs=0.05)
