"""Properties of DWB's dynamic window over generated limits and start velocities: no sample is beyond the
velocity limits, whatever the robot is doing when the window is taken (even moving faster than they
allow), and every sample is reachable from the start velocity under the acceleration limits."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lpbench_core.geometry import Twist
from lpbench_dwb.kinematics import EPSILON, SPEED_SLACK, KinematicParameters, VelocitySampler, axis_samples

PROPERTY = settings(max_examples=150, deadline=None, database=None)
"""Moderate example counts, no deadline (the machine is shared and noisy), no example files in the tree."""

ROUNDING = 1e-12
"""Slack (m/s, rad/s) for the rounding of ``start +- rate * dt``, which the window computes differently."""

speeds = st.floats(0.0, 3.0)
rates = st.floats(0.0, 5.0)
velocities = st.floats(-5.0, 5.0)
"""Start velocities (m/s, rad/s): within the limits and well outside them, both ways."""
window_times = st.floats(1e-3, 2.0)
"""Window spans (s): from a control period (LimitedAccelGenerator) to beyond nav2's ``sim_time`` (Standard)."""


@st.composite
def limits(draw: st.DrawFn) -> KinematicParameters:
    """Drive limits as nav2's parameter checks admit them: min <= max per axis, accelerations >= 0,
    decelerations <= 0; the speed bounds may be disabled (negative)."""
    low_x, high_x = sorted(draw(st.tuples(velocities, velocities)))
    low_y, high_y = sorted(draw(st.tuples(velocities, velocities)))
    if draw(st.booleans()):
        low_y = high_y = 0.0  # a differential drive
    return KinematicParameters(
        min_vel_x=low_x,
        max_vel_x=high_x,
        min_vel_y=low_y,
        max_vel_y=high_y,
        max_vel_theta=draw(speeds),
        min_speed_xy=draw(st.one_of(st.just(-1.0), speeds)),
        max_speed_xy=draw(st.one_of(st.just(-1.0), speeds)),
        min_speed_theta=draw(st.one_of(st.just(-1.0), speeds)),
        acc_lim_x=draw(rates),
        acc_lim_y=draw(rates),
        acc_lim_theta=draw(rates),
        decel_lim_x=-draw(rates),
        decel_lim_y=-draw(rates),
        decel_lim_theta=-draw(rates),
    )


counts = st.integers(1, 25)


@PROPERTY
@given(limits(), st.builds(Twist, vx=velocities, wz=velocities, vy=velocities), window_times, counts, counts, counts)
def test_no_sample_of_the_window_is_beyond_the_velocity_limits(
    kinematics: KinematicParameters, current: Twist, dt: float, vx_samples: int, vy_samples: int, vtheta_samples: int
):
    twists = VelocitySampler(kinematics, vx_samples, vy_samples, vtheta_samples).samples(current, dt)
    vx, vy, wz = twists.T
    assert np.all((kinematics.min_vel_x <= vx) & (vx <= kinematics.max_vel_x + EPSILON))
    assert np.all((kinematics.min_vel_y <= vy) & (vy <= kinematics.max_vel_y + EPSILON))
    assert np.all(np.abs(wz) <= kinematics.max_vel_theta + EPSILON)
    if kinematics.max_speed_xy >= 0.0:
        assert np.all(vx**2 + vy**2 <= kinematics.max_speed_xy**2 + SPEED_SLACK)
    assert not np.any((vx == 0.0) & (vy == 0.0) & (wz == 0.0))


@PROPERTY
@given(velocities, velocities, velocities, rates, rates, window_times, counts)
def test_every_axis_sample_is_within_the_limits_and_one_window_of_acceleration(
    current: float, a: float, b: float, accel: float, decel: float, dt: float, count: int
):
    lowest, highest = min(a, b), max(a, b)
    values = axis_samples(current, lowest, highest, accel, -decel, dt, count)
    start = min(max(current, lowest), highest)  # a robot beyond its limits is taken back within them at once
    assert len(values) >= 1
    assert np.all(np.diff(values) >= 0.0)
    assert np.all((lowest <= values) & (values <= highest + EPSILON))
    assert np.all((start - decel * dt - ROUNDING <= values) & (values <= start + accel * dt + EPSILON + ROUNDING))
