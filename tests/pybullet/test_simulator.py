"""The pybullet simulator in small worlds: drive limits, contacts, lasers, seeds, arm sway, plugin contract."""

from __future__ import annotations

import math
from dataclasses import asdict, replace

import numpy as np
import pybullet as pb
import pytest
from lpbench_pybullet.lasers import REACH_MARGIN, LaserArray
from lpbench_pybullet.params import SimulatorParams
from lpbench_pybullet.plugin import lpbench_simulators
from lpbench_pybullet.robot_body import RobotBody

from lpbench_core.errors import UserError
from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.interfaces import Simulator
from lpbench_core.maps import OCCUPIED
from lpbench_core.observation import GroundTruth

from .conftest import QUIET, make_world

RECORD = 0.0125


def drive(sim, cmd: Twist, duration: float) -> list:
    """Apply ``cmd`` and sample the ground truth every record period for ``duration`` seconds."""
    sim.apply(cmd)
    samples = []
    for _ in range(round(duration / RECORD)):
        sim.step(RECORD)
        samples.append(sim.ground_truth())
    return samples


def test_plugin_registers_a_simulator_with_every_parameter():
    (component,) = lpbench_simulators()
    assert component.name == "pybullet"
    assert dict(component.defaults) == asdict(SimulatorParams())
    sim = component.factory(dict(component.defaults))
    assert isinstance(sim, Simulator)


def test_a_speed_step_is_reached_within_the_acceleration_limit(simulate, robot):
    sim = simulate(make_world(), **QUIET)
    samples = drive(sim, Twist(vx=1.0), 1.5)
    t = np.array([g.t for g in samples])
    vx = np.array([g.twist.vx for g in samples])
    assert np.all(vx <= robot.limits.acc_lim_x * t + 0.02)
    reached = t[np.argmax(vx >= 0.98)]
    assert vx.max() >= 0.98 and reached <= 1.0 / robot.limits.acc_lim_x + 0.1
    assert vx[-20:] == pytest.approx(1.0, abs=0.01)
    assert all(abs(g.pose.y) < 0.02 for g in samples)


def test_a_turn_command_turns_the_base_at_that_rate(simulate):
    sim = simulate(make_world(), **QUIET)
    samples = drive(sim, Twist(wz=1.0), 2.0)
    rates = np.array([g.twist.wz for g in samples[-40:]])
    assert rates == pytest.approx(1.0, abs=0.02)
    turned = np.unwrap([g.pose.yaw for g in samples])
    assert turned[-1] - turned[-81] == pytest.approx(1.0, abs=0.03)
    assert math.hypot(samples[-1].pose.x, samples[-1].pose.y) < 0.02


def measured(sim) -> GroundTruth:
    """The ground truth now, with the clearance the simulator leaves for after a trial measured."""
    truth = sim.ground_truth()
    return replace(truth, clearance=sim.clearance(truth.pose, truth.t))


def test_driving_into_a_wall_is_a_contact_with_zero_clearance(simulate):
    sim = simulate(make_world({"id": "wall", "center": [1.5, 0.0], "size": [0.2, 4.0, 1.0]}), **QUIET)
    assert measured(sim).clearance == pytest.approx(1.5 - 0.1 - 0.45, abs=0.01)
    samples = drive(sim, Twist(vx=0.5), 3.0)
    touching = [g for g in samples if g.contact]
    assert touching and all(g.contact == "wall" and g.clearance == 0.0 for g in touching)
    free = [g for g in samples if not g.contact]
    assert all(math.isnan(g.clearance) for g in free)  # measured after the trial, all at once
    gaps = sim.clearances(np.array([g.t for g in free]), np.array([[g.pose.x, g.pose.y, g.pose.yaw] for g in free]))
    assert gaps.min() == pytest.approx(0.0, abs=0.01) and gaps.max() == pytest.approx(0.95, abs=0.01)


def test_an_unmapped_obstacle_is_scanned_but_not_on_the_map(simulate):
    world = make_world(
        {"id": "mapped", "center": [0.0, 3.0], "size": [4.0, 0.3, 1.0]},
        {"id": "stranger", "center": [2.5, 0.0], "size": [0.5, 0.5, 1.0], "mapped": False},
    )
    sim = simulate(world, **QUIET)
    known = sim.known_map()
    stranger, mapped = world.obstacles[1], world.obstacles[0]
    assert not known.occupied(np.array([[stranger.x, stranger.y]]))[0]
    assert known.occupied(np.array([[mapped.x, mapped.y]]))[0]
    assert (known.grid == OCCUPIED).sum() == pytest.approx(4.0 * 0.3 / 0.05**2, rel=0.3)
    points = sim.observe().scan_points_in_map()
    assert stranger.contains(points, margin=0.02).sum() > 20
    assert mapped.contains(points, margin=0.02).sum() > 20


def test_the_scan_ignores_the_robot_and_reports_misses_as_inf(simulate, robot):
    sim = simulate(make_world(), **QUIET)
    scans = sim.observe().scans
    assert len(scans) == 2
    for scan, laser in zip(scans, robot.lasers):
        assert len(scan.ranges) == 541 and np.isinf(scan.ranges).all()
        assert scan.mount == laser.mount and scan.range_max == 29.0


def test_a_moving_obstacle_is_where_its_waypoints_put_it(simulate):
    world = make_world(
        {
            "id": "walker",
            "center": [3.0, -2.0],
            "size": [0.4, 0.4, 1.8],
            "waypoints": [[3.0, -2.0], [3.0, 2.0]],
            "speed": 1.0,
        }
    )
    sim = simulate(world, **QUIET)
    drive(sim, Twist(), 2.0)
    walker = world.obstacles[0]
    x, y = walker.position_at(sim.time)
    assert (x, y) == pytest.approx((3.0, 0.0))
    points = sim.observe().scan_points_in_map()
    near = points[np.hypot(points[:, 0] - x, points[:, 1] - y) < 0.35]
    assert len(near) > 10
    assert measured(sim).clearance == pytest.approx(3.0 - 0.2 - 0.45, abs=0.01)


def test_the_same_seed_repeats_a_trial_and_another_seed_does_not(simulate):
    world = make_world({"id": "post", "shape": "cylinder", "center": [2.0, 1.0], "radius": 0.3})

    def run(seed: int):
        sim = simulate(world, seed=seed)
        truths, observations = [], []
        for k in range(40):
            sim.apply(Twist(vx=0.6, wz=0.4 * math.sin(0.2 * k)))
            sim.step(0.05)
            truths.append(measured(sim))
            observations.append(sim.observe())
        return truths, observations

    def truth_trace(truths):
        return np.array(
            [[g.pose.x, g.pose.y, g.pose.yaw, g.twist.vx, g.twist.wz, *g.ee_actual, g.clearance] for g in truths]
        )

    def observation_trace(observations):
        return np.array(
            [[o.pose.x, o.pose.y, o.odom_pose.x, o.velocity.wz, *o.scans[0].ranges[:200]] for o in observations]
        )

    first, second, other = run(7), run(7), run(8)
    assert np.array_equal(truth_trace(first[0]), truth_trace(second[0]))
    assert np.array_equal(observation_trace(first[1]), observation_trace(second[1]))
    assert not np.array_equal(observation_trace(first[1]), observation_trace(other[1]))
    localisation_error = [math.hypot(o.pose.x - g.pose.x, o.pose.y - g.pose.y) for o, g in zip(*first)]
    assert 0.0 < max(localisation_error) < 0.05


def test_noise_off_observes_the_truth(simulate):
    sim = simulate(make_world(), start=Pose2D(1.0, 2.0, 0.5), **QUIET)
    obs, truth = sim.observe(), sim.ground_truth()
    assert (obs.pose.x, obs.pose.y, obs.pose.yaw) == pytest.approx((truth.pose.x, truth.pose.y, truth.pose.yaw))
    assert (truth.pose.x, truth.pose.y, truth.pose.yaw) == pytest.approx((1.0, 2.0, 0.5), abs=2e-3)


def test_the_end_effector_sways_while_braking_and_settles_at_rest(simulate, robot):
    sim = simulate(make_world(), **QUIET)
    rest = sim.ground_truth()
    assert np.linalg.norm(rest.ee_actual - robot.ee_in_map(rest.pose, np.array(robot.transport_pose))) < 2e-3
    drive(sim, Twist(vx=1.0), 1.0)
    braking = drive(sim, Twist(), 0.5)
    settled = drive(sim, Twist(), 2.0)
    error = lambda g: np.linalg.norm(g.ee_actual - g.ee_expected)
    assert max(map(error, braking)) > 2.0 * error(settled[-1])
    assert error(settled[-1]) < error(settled[0])


def test_the_arm_follows_its_trajectory_while_the_base_drives(simulate, robot):
    start = list(robot.transport_pose)
    end = [start[0] + 0.5, *start[1:4], start[4] - 0.5, start[5]]
    world = make_world(variants={"arm": {"arm_trajectory": {"times": [0.0, 1.0], "joints": [start, end]}}})
    sim = simulate(world, variant="arm", **QUIET)
    samples = drive(sim, Twist(vx=0.3), 2.0)
    assert sim.observe().arm_joints == pytest.approx(end, abs=0.01)
    final = samples[-1]
    assert np.linalg.norm(final.ee_actual - final.ee_expected) < 5e-3
    assert np.linalg.norm(samples[-1].ee_expected - samples[0].ee_expected) > 0.3


def test_the_expected_end_effector_is_the_robot_models_to_the_last_bit(simulate, robot):
    held = np.array(robot.transport_pose)
    moved = held + np.array([0.5, 0.0, 0.0, 0.0, -0.5, 0.0])
    trajectory = {"times": [0.0, 0.5], "joints": [held.tolist(), moved.tolist()]}
    world = make_world(variants={"arm": {"arm_trajectory": trajectory}})
    for variant, target in (("static", lambda t: held), ("arm", world.variants["arm"].arm_trajectory.at)):
        sim = simulate(world, variant=variant, **QUIET)
        sim.apply(Twist(vx=0.4, wz=0.3))
        for _ in range(20):
            sim.step(0.05)
            truth = sim.ground_truth()
            pose, z, _ = sim.body.base_state()
            assert np.array_equal(truth.ee_expected, robot.ee_in_map(pose, target(sim.time), base_z=z))


def test_wheel_targets_sent_only_when_they_change_drive_as_if_sent_every_physics_step(simulate, monkeypatch):
    world = make_world({"id": "post", "shape": "cylinder", "center": [2.0, 1.0], "radius": 0.3})

    def run() -> np.ndarray:
        sim = simulate(world, seed=5)
        truths = []
        for k in range(60):  # rate-limited stretches and steady ones
            sim.apply(Twist(vx=0.8 if k < 30 else 0.2, wz=0.0 if k % 20 < 10 else 0.6))
            sim.step(0.05)
            g = measured(sim)
            truths.append([g.pose.x, g.pose.y, g.pose.yaw, g.twist.vx, g.twist.wz, *g.ee_actual, g.clearance])
        return np.array(truths)

    send = pb.setJointMotorControlArray
    sent = []
    monkeypatch.setattr(pb, "setJointMotorControlArray", lambda *a, **k: sent.append(1) or send(*a, **k))
    on_change = run()
    assert 0 < len(sent) < 60 * 12  # fewer than one a physics step

    def every_step(body: RobotBody, left: float, right: float) -> None:
        send(body.body, body.wheels, pb.VELOCITY_CONTROL, targetVelocities=[left, right],
             forces=[body.wheel_torque] * 2, physicsClientId=body.client)

    monkeypatch.setattr(RobotBody, "drive_wheels", every_step)
    assert np.array_equal(run(), on_change)


def test_payload_mass_is_a_parameter_and_zero_removes_it(simulate, robot):
    for mass in (0.0, 12.0):
        sim = simulate(make_world(), payload_mass=mass, **QUIET)
        link = sim.body.payload_link
        assert pb.getDynamicsInfo(sim.body.body, link, physicsClientId=sim.client)[0] == mass
    assert sim.ground_truth().ee_actual[2] > 0.6


def test_step_rejects_a_duration_that_is_not_whole_physics_steps(simulate):
    sim = simulate(make_world(), **QUIET)
    with pytest.raises(ValueError, match="whole number"):
        sim.step(0.001)
    sim.step(0.05)
    assert sim.time == pytest.approx(0.05)


def test_render_draws_the_world_from_above(simulate):
    sim = simulate(make_world({"id": "block", "center": [5.0, 0.0], "size": [2.0, 2.0, 1.0]}), **QUIET)
    image = sim.render(80, 40)
    assert image.shape == (40, 80, 3) and image.dtype == np.uint8
    assert image.reshape(-1, 3).std(axis=0).min() > 5.0


@pytest.mark.parametrize("bad", [{"physics_rate": 0}, {"odom_drift_std": -0.1}, {"payload_mass": -1.0}])
def test_impossible_parameters_are_user_errors(bad):
    with pytest.raises(UserError, match=next(iter(bad))):
        SimulatorParams(**bad)


def base_at(x: float, y: float, yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """The rotation and origin of ``base_link`` at a floor pose (m, rad)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([x, y, 0.0])


def test_a_scan_cast_from_the_last_reach_equals_full_length_rays(simulate, robot):
    sim = simulate(make_world({"id": "near", "center": [2.0, 0.0], "size": [0.2, 2.0, 1.0]},
                              {"id": "far", "center": [12.0, 0.0], "size": [0.2, 8.0, 1.0]},
                              {"id": "pillar", "shape": "cylinder", "radius": 0.3, "center": [6.0, 3.0]}), **QUIET)
    lasers = LaserArray(sim.ray_client, robot.lasers, (0.0, 0.0), np.random.default_rng(0))
    lasers.scan(*base_at(0.0, 0.0, 0.0))
    reached = np.concatenate([s.ranges for s in lasers.scan(*base_at(0.0, 0.0, 0.0))])
    moved = base_at(4.0, -1.0, 0.8)  # past the near wall: most rays now reach farther than before
    ranges = np.concatenate([s.ranges for s in lasers.scan(*moved)])
    fresh = LaserArray(sim.ray_client, robot.lasers, (0.0, 0.0), np.random.default_rng(0))
    expected = np.concatenate([s.ranges for s in fresh.scan(*moved)])
    np.testing.assert_allclose(ranges, expected, rtol=0.0, atol=1e-9)
    assert (np.nan_to_num(ranges, posinf=99.0) > np.nan_to_num(reached, posinf=99.0) + REACH_MARGIN).sum() > 100
