"""Integrals and smoothed derivatives of sampled signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_metrics.signals import smoothed_derivative, time_average, time_integral

DT = 0.0125
T = np.arange(801) * DT  # 10 s at 80 Hz


def test_jerk_of_an_acceleration_step_stays_near_the_step():
    # Accelerate at 1 m/s^2 for 5 s, then cruise: the jerk is zero except within half a window of 5 s.
    window = 0.25
    speed = np.minimum(T, 5.0)
    jerk = smoothed_derivative(speed, T, 2, window, 3)
    far = np.abs(T - 5.0) > window / 2 + DT
    assert np.abs(jerk[far]).max() == pytest.approx(0.0, abs=1e-9)
    assert np.abs(jerk[~far]).max() > 1.0


def test_smoothing_tames_the_noise_plain_differences_amplify():
    # Constant speed plus 1 mm/s noise: twice-differenced, the noise becomes jerk of several m/s^3.
    rng = np.random.default_rng(2)
    speed = 0.5 + rng.normal(0.0, 1e-3, len(T))
    plain = np.gradient(np.gradient(speed, T), T)
    smoothed = smoothed_derivative(speed, T, 2, 0.25, 3)
    assert np.sqrt(np.mean(plain**2)) > 1.0
    assert np.sqrt(np.mean(smoothed**2)) < np.sqrt(np.mean(plain**2)) / 20


def test_window_narrows_to_a_short_trace():
    t = T[:7]
    assert smoothed_derivative(t**3, t, 3, 1.0, 3) == pytest.approx(np.full(7, 6.0))


def test_time_integral_and_average():
    t = np.array([0.0, 1.0, 3.0])
    values = np.array([0.0, 2.0, 2.0])
    assert time_integral(t, values) == pytest.approx(5.0)
    assert time_average(t, values) == pytest.approx(5.0 / 3.0)
    assert time_average(t[:1], values[1:2]) == 2.0
    assert math.isnan(time_average(t[:0], values[:0]))
