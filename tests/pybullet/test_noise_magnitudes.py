"""The simulator's noise has the magnitudes its parameters state, measured statistically on the real
simulator: the start pose, the localisation error (at load and after driving), the odometry's wheel-radius
error and the laser range noise. Each sample standard deviation must lie within four standard errors of
the stated one, so a noise scaled by 2 or by 0.5 fails every check of it."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pytest
from lpbench_pybullet.params import SimulatorParams
from lpbench_pybullet.sim import PybulletSimulator

from lpbench_core.geometry import Pose2D, Twist, wrap_angle
from lpbench_core.robot import RobotModel

from .conftest import make_world

STATED = {"start_noise_xy": 0.02, "start_noise_yaw": 0.02, "localisation_noise_xy": 0.01,
          "localisation_noise_yaw": 0.005, "odom_drift_std": 0.002}
"""The default magnitudes as :class:`SimulatorParams` documents them (m, rad, relative)."""
SEEDS = range(60)
"""One trial load per seed; each seed's noise streams are independent of the others'."""
START = Pose2D(1.0, -0.5, 0.3)
DRIVE = Twist(vx=0.5)
DRIVE_S = 0.5
"""Long enough to reach 0.5 m/s at the 2 m/s² acceleration limit and roll on at it."""
BOX = make_world(
    {"id": "east", "center": [3.0, 0.0], "size": [0.2, 6.2, 1.0]},
    {"id": "west", "center": [-3.0, 0.0], "size": [0.2, 6.2, 1.0]},
    {"id": "north", "center": [0.0, 3.0], "size": [6.2, 0.2, 1.0]},
    {"id": "south", "center": [0.0, -3.0], "size": [6.2, 0.2, 1.0]},
)
"""Walls 3 m away on every side: both lasers see them at every angle."""


def assert_std(samples: np.ndarray, std: float) -> None:
    """``samples``, zero-mean normal draws, have standard deviation ``std``: their RMS lies within four
    standard errors (``std / sqrt(2 n)`` for the RMS of n draws) of it and their mean within four
    (``std / sqrt(n)``) of zero."""
    samples = np.ravel(samples)
    n = samples.size
    rms = math.sqrt(float(np.mean(samples**2)))
    assert abs(rms - std) <= 4 * std / math.sqrt(2 * n), f"RMS {rms:.4g} of {n} draws, stated {std:.4g}"
    assert abs(float(np.mean(samples))) <= 4 * std / math.sqrt(n)


@dataclass(frozen=True)
class Draws:
    """Per seed (rows): where the robot was placed against the task's start (x, y, yaw), the localisation
    error at load and after driving (x, y, yaw), and the odometry's relative errors: on the forward speed,
    and on the yaw rate as a speed difference of the wheels."""

    start: np.ndarray
    localisation_at_load: np.ndarray
    localisation_driving: np.ndarray
    odometry: np.ndarray


def error(pose: Pose2D, truth: Pose2D) -> list[float]:
    return [pose.x - truth.x, pose.y - truth.y, float(wrap_angle(pose.yaw - truth.yaw))]


@pytest.fixture(scope="module")
def draws(robot: RobotModel) -> Iterator[Draws]:
    """Every seed's draws, with the default parameters."""
    sim = PybulletSimulator(SimulatorParams())
    rows: list[tuple[list[float], list[float], list[float], list[float]]] = []
    try:
        for seed in SEEDS:
            sim.load(BOX.instance("static"), robot, START, seed)
            truth = sim.ground_truth()
            # the settling at load moves the base by about 1e-4 m: 0.5 % of the start noise
            start, at_load = error(truth.pose, START), error(sim.observe().pose, truth.pose)
            sim.apply(DRIVE)
            sim.step(DRIVE_S)
            obs, truth = sim.observe(), sim.ground_truth()
            # Wheels with radii r (1 + e_l), r (1 + e_r) in the odometry: its speed is the true one times
            # 1 + (e_l + e_r) / 2, its yaw rate the true one plus v (e_r - e_l) / separation.
            forward = obs.velocity.vx / truth.twist.vx - 1.0
            turning = (obs.velocity.wz - truth.twist.wz) * robot.wheel_separation / truth.twist.vx
            rows.append((start, at_load, error(obs.pose, truth.pose), [forward, turning]))
        yield Draws(*(np.array(part) for part in zip(*rows)))
    finally:
        sim.close()


def test_the_start_pose_is_off_by_the_start_noise(draws):
    assert_std(draws.start[:, :2], STATED["start_noise_xy"])
    assert_std(draws.start[:, 2], STATED["start_noise_yaw"])


@pytest.mark.parametrize("when", ["localisation_at_load", "localisation_driving"])
def test_the_localisation_error_has_the_localisation_noise(draws, when):
    # The error is a stationary Gauss-Markov process: the same spread at load and 0.5 s later.
    errors = getattr(draws, when)
    assert_std(errors[:, :2], STATED["localisation_noise_xy"])
    assert_std(errors[:, 2], STATED["localisation_noise_yaw"])


def centred(samples: np.ndarray) -> np.ndarray:
    """``samples`` less their mean, scaled by sqrt(n / (n - 1)) to keep their spread."""
    return (samples - samples.mean()) * math.sqrt(len(samples) / (len(samples) - 1))


def test_the_odometry_drifts_by_the_wheel_radius_error(draws):
    # The simulated wheels roll about 7e-4 short of their nominal radius, the same for every seed to within
    # 5e-5: that bias is taken out, the drawn error stays. (e_l + e_r) / 2 and e_r - e_l of two independent
    # N(0, s^2) errors spread by s / sqrt 2 and s sqrt 2.
    forward, turning = (centred(samples) for samples in draws.odometry.T)
    assert_std(np.concatenate([forward * math.sqrt(2), turning / math.sqrt(2)]), STATED["odom_drift_std"])


@pytest.mark.parametrize("scan_noise_std", [None, 0.03])
def test_the_laser_ranges_have_the_scan_noise(simulate, robot, scan_noise_std):
    sim = simulate(BOX, scan_noise_std=scan_noise_std)
    scans = [sim.observe().scans for _ in range(20)]  # the robot stands still: only the noise differs
    for k, laser in enumerate(robot.lasers):
        ranges = np.array([s[k].ranges for s in scans])
        assert np.isfinite(ranges).all()  # every ray hits a wall
        deviation = ranges - ranges.mean(axis=0)
        # deviations from each ray's mean of 20 draws spread by std sqrt(19 / 20)
        assert_std(deviation * math.sqrt(20 / 19), laser.noise_std if scan_noise_std is None else scan_noise_std)
