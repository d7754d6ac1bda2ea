"""The dynamic window and the rollouts: nav2's iterator semantics, acceleration limits, integration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Pose2D, Twist
from lpbench_dwb.kinematics import KinematicParameters, VelocitySampler, axis_samples
from lpbench_dwb.plugin import DEFAULTS
from lpbench_dwb.trajectories import TrajectoryGenerator

from .conftest import known_map, observe, straight_path, world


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


def test_commands_never_exceed_the_acceleration_limits(make_planner):
    rng = np.random.default_rng(7)
    planner = make_planner()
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
        assert planner.diagnostics()["sim_period"] == pytest.approx(dt)
        t += 1.0


def test_constant_twist_rollout_follows_the_arc_and_steps_by_granularity():
    kin = KinematicParameters.from_params(DEFAULTS)
    generator = TrajectoryGenerator.from_params(DEFAULTS, kin)
    twists = np.array([[1.0, 0.0, 0.0], [0.5, 0.0, 0.5], [0.0, 0.0, 1.5]])
    rollouts = generator.roll_out(Pose2D(1.0, 2.0, 0.0), Twist(), twists)
    assert list(rollouts.counts) == [34 + 2, 34 + 2, 102 + 2]  # steps + start + repeated last point
    assert rollouts.last[0] == pytest.approx([2.7, 2.0, 0.0])
    radius, angle = 1.0, 0.5 * 1.7  # the 0.5 m/s, 0.5 rad/s arc
    expected = [1.0 + radius * math.sin(angle), 2.0 + radius * (1 - math.cos(angle)), angle]
    assert rollouts.last[1] == pytest.approx(expected, abs=0.03)
    assert rollouts.last[2][:2] == pytest.approx([1.0, 2.0]) and rollouts.last[2][2] == pytest.approx(2.55)


def test_standard_generator_ramps_from_the_current_twist():
    params = {
        **DEFAULTS,
        "trajectory_generator_name": "dwb_plugins::StandardTrajectoryGenerator",
        "limit_vel_cmd_in_traj": True,
    }
    generator = TrajectoryGenerator.from_params(params, KinematicParameters.from_params(params))
    rollouts = generator.roll_out(Pose2D(0, 0), Twist(), np.array([[1.0, 0.0, 0.0]]))
    # accelerating at 2 m/s² reaches 1 m/s after 0.5 s, so it covers 0.25 m less than at constant speed
    assert rollouts.last[0, 0] == pytest.approx(1.7 - 0.25, abs=0.03)
    assert rollouts.commands[0, 0] == pytest.approx(2.0 * 1.7 / 34)  # the first step's velocity
