"""The dynamic window and the rollouts: nav2's iterator semantics, acceleration limits, integration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Pose2D, Twist
from lpbench_dwb.kinematics import KinematicParameters, VelocitySampler, axis_samples
from lpbench_dwb.plugin import DEFAULTS
from lpbench_dwb.trajectories import LIMITED_ACCEL, TrajectoryGenerator

from .conftest import known_map, observe, straight_path, world

LIMITED = {**DEFAULTS, "trajectory_generator_name": LIMITED_ACCEL}


def test_axis_window_spans_one_period_of_acceleration_and_includes_zero_when_crossing_it():
    values = axis_samples(0.5, 0.0, 1.0, 2.0, -2.0, 0.05, 20)
    assert len(values) == 20 and values[0] == pytest.approx(0.4) and values[-1] == pytest.approx(0.6)
    crossing = axis_samples(0.0, -1.5, 1.5, 2.5, -2.5, 0.05, 4)  # -0.125, -0.0417, 0.0417, 0.125 and 0
    assert list(np.round(crossing, 4)) == [-0.125, -0.0417, 0.0, 0.0417, 0.125]
    assert list(axis_samples(0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 5)) == [0.0]  # vy of a differential drive


def test_sampler_skips_standing_still_and_orders_vx_outermost():
    kin = KinematicParameters.from_params(DEFAULTS)
    twists = VelocitySampler.from_params(DEFAULTS, kin).samples(Twist(), 0.05)
    assert not ((twists[:, 0] == 0) & (twists[:, 2] == 0)).any()
    assert np.all(np.diff(twists[:, 0]) >= 0)
    assert set(twists[:, 1]) == {0.0}
    assert len(twists) == 20 * 21 - 1  # 20 vx x (20 wz + zero), minus standing still


def test_wrong_deceleration_sign_is_a_user_error():
    with pytest.raises(UserError, match="decel_lim_x"):
        KinematicParameters.from_params({**DEFAULTS, "decel_lim_x": 2.0})


def test_limited_accel_commands_never_exceed_the_acceleration_limits(make_planner):
    rng = np.random.default_rng(7)
    planner = make_planner(trajectory_generator_name=LIMITED_ACCEL)
    planner.set_plan(straight_path((0, 0), (6, 0)), Pose2D(6, 0), known_map(world([])))
    t = 0.0
    for _ in range(60):
        dt = float(rng.uniform(0.02, 0.1))
        current = Twist(vx=float(rng.uniform(0.0, 1.0)), wz=float(rng.uniform(-1.5, 1.5)))
        pose = Pose2D(float(rng.uniform(0, 2)), float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.5, 0.5)))
        planner.compute(observe(pose, np.empty((0, 2)), t, current))
        t += dt
        cmd = planner.compute(observe(pose, np.empty((0, 2)), t, current))
        assert abs(cmd.vx - current.vx) / dt <= DEFAULTS["acc_lim_x"] + 1e-6
        assert abs(cmd.wz - current.wz) / dt <= DEFAULTS["acc_lim_theta"] + 1e-6
        assert planner.diagnostics()["sim_period"] == pytest.approx(min(dt, planner.default_period))
        t += 1.0  # a gap, as a recovery behaviour leaves: the next window is nav2's, one control period
        planner.set_plan(straight_path((0, 0), (6, 0)), Pose2D(6, 0), known_map(world([])))
        planner.compute(observe(pose, np.empty((0, 2)), t, current))
        assert planner.diagnostics()["sim_period"] == planner.default_period


def test_limited_accel_rollout_holds_the_twist_along_the_arc_and_steps_by_granularity():
    kin = KinematicParameters.from_params(LIMITED)
    generator = TrajectoryGenerator.from_params(LIMITED, kin)
    twists = np.array([[1.0, 0.0, 0.0], [0.5, 0.0, 0.5], [0.0, 0.0, 1.5]])
    rollouts = generator.roll_out(Pose2D(1.0, 2.0, 0.0), Twist(), twists)
    assert list(rollouts.counts) == [34 + 2, 34 + 2, 102 + 2]  # steps + start + repeated last point
    assert rollouts.last[0] == pytest.approx([2.7, 2.0, 0.0])
    radius, angle = 1.0, 0.5 * 1.7  # the 0.5 m/s, 0.5 rad/s arc
    expected = [1.0 + radius * math.sin(angle), 2.0 + radius * (1 - math.cos(angle)), angle]
    assert rollouts.last[1] == pytest.approx(expected, abs=0.03)
    assert rollouts.last[2][:2] == pytest.approx([1.0, 2.0]) and rollouts.last[2][2] == pytest.approx(2.55)


def test_standard_generator_ramps_from_the_current_twist():
    params = {**DEFAULTS, "limit_vel_cmd_in_traj": True}  # nav2's default generator
    generator = TrajectoryGenerator.from_params(params, KinematicParameters.from_params(params))
    rollouts = generator.roll_out(Pose2D(0, 0), Twist(), np.array([[1.0, 0.0, 0.0]]))
    # accelerating at 2 m/s² reaches 1 m/s after 0.5 s, so it covers 0.25 m less than at constant speed
    assert rollouts.last[0, 0] == pytest.approx(1.7 - 0.25, abs=0.03)
    assert rollouts.commands[0, 0] == pytest.approx(2.0 * 1.7 / 34)  # the first step's velocity


def test_the_window_spans_sim_time_by_default_and_one_control_period_with_limited_accel():
    # nav2: StandardTrajectoryGenerator samples what the limits reach in sim_time (2 m/s² x 1.7 s = 3.4
    # m/s, so from rest all of [0, 1] m/s and [-1.5, 1.5] rad/s), LimitedAccelGenerator in sim_period
    kin = KinematicParameters.from_params(DEFAULTS)
    sampler = VelocitySampler.from_params(DEFAULTS, kin)
    standard = TrajectoryGenerator.from_params(DEFAULTS, kin)
    limited = TrajectoryGenerator.from_params(LIMITED, kin)
    wide = sampler.samples(Twist(), standard.window_time(0.05))
    assert (wide[:, 0].min(), wide[:, 0].max()) == (0.0, pytest.approx(1.0))
    assert (wide[:, 2].min(), wide[:, 2].max()) == (pytest.approx(-1.5), pytest.approx(1.5))
    narrow = sampler.samples(Twist(), limited.window_time(0.05))
    assert narrow[:, 0].max() == pytest.approx(0.1) and narrow[:, 2].max() == pytest.approx(0.125)


def test_a_speed_at_the_limit_but_for_rounding_is_admitted_as_nav2_admits_it():
    # nav2's isValidSpeed allows single-precision slack: 0.1 + 0.2 m/s is 0.30000000000000004 in doubles
    kin = KinematicParameters.from_params({**DEFAULTS, "max_speed_xy": 0.3})
    assert list(kin.valid_speeds(np.array([[0.1 + 0.2, 0.0, 0.0], [0.3001, 0.0, 0.0]]))) == [True, False]
