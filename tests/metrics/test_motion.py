"""Jerk, load acceleration and path curvature on motion with known derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_metrics.motion import BaseJerk, EndEffectorMotion, PathCurvature

from .metric_traces import arc, build_trace, square, straight, trace_along

T = np.arange(321) * 0.0125  # 4 s at the 80 Hz record rate


class TestConstantAcceleration:
    """Base speeding up at 0.5 m/s^2 (and 0.2 rad/s^2) carrying the load at 0.5 m/s^2 along x."""

    @pytest.fixture
    def trace(self):
        load = np.column_stack([1.0 + 0.25 * T**2, 0.3 * T, np.ones_like(T)])
        return build_trace(T, vx=0.5 * T, wz=0.2 * T, ee_actual=load, ee_expected=load)

    def test_base_jerk_is_zero(self, trace):
        assert BaseJerk().compute(trace) == pytest.approx(dict.fromkeys(
            ("base_jerk_linear_rms", "base_jerk_linear_max", "base_jerk_angular_rms", "base_jerk_angular_max"), 0.0
        ), abs=1e-8)

    def test_load_feels_the_acceleration_and_no_jerk(self, trace):
        values = EndEffectorMotion().compute(trace)
        assert values["ee_acc_rms"] == pytest.approx(0.5)
        assert values["ee_acc_max"] == pytest.approx(0.5)
        assert values["ee_jerk_rms"] == pytest.approx(0.0, abs=1e-6)
        assert values["ee_jerk_max"] == pytest.approx(0.0, abs=1e-6)


def test_constant_jerk_is_recovered():
    # vx = 3 t^2 has jerk d2(vx)/dt2 = 6 m/s^3 throughout; wz = -t^2 has jerk -2 rad/s^3.
    values = BaseJerk().compute(build_trace(T, vx=3 * T**2, wz=-(T**2)))
    assert values == pytest.approx({
        "base_jerk_linear_rms": 6.0,
        "base_jerk_linear_max": 6.0,
        "base_jerk_angular_rms": 2.0,
        "base_jerk_angular_max": 2.0,
    })


def test_load_jerk_of_a_cubic_motion():
    # Position (t^3, 0, 0): acceleration 6 t (largest 24 m/s^2 at 4 s), jerk 6 m/s^3.
    load = np.column_stack([T**3, np.zeros_like(T), np.zeros_like(T)])
    values = EndEffectorMotion().compute(build_trace(T, ee_actual=load))
    assert values["ee_acc_max"] == pytest.approx(24.0)
    assert values["ee_acc_rms"] == pytest.approx(6.0 * math.sqrt(np.mean(T**2)))
    assert values["ee_jerk_rms"] == pytest.approx(6.0)


@pytest.mark.parametrize("metric", [BaseJerk(), EndEffectorMotion()], ids=lambda m: m.NAME)
@pytest.mark.parametrize("count", [0, 1, 4])
def test_too_few_samples_is_undefined(metric, count):
    assert all(math.isnan(v) for v in metric.compute(build_trace(T[:count])).values())


@pytest.mark.parametrize(("params", "name"), [
    ({"smoothing_order": 2}, "smoothing_order"),
    ({"smoothing_order": 3.0}, "smoothing_order"),
    ({"smoothing_window": 0.0}, "smoothing_window"),
])
def test_rejects_impossible_smoothing(params, name):
    with pytest.raises(UserError, match=name):
        BaseJerk(**params)


class TestPathCurvature:
    def test_arc(self):
        radius = 2.0
        points = arc(radius, math.pi / 2)
        values = PathCurvature().compute(trace_along(points))
        assert values["curvature_max"] == pytest.approx(1.0 / radius, rel=1e-6)
        # Angle and length measured on the same chords: (K - 2) turns of delta over (K - 1) chords of
        # 2 R sin(delta / 2), which is 1/R to within one chord in about sixty.
        assert values["angle_over_length"] == pytest.approx(1.0 / radius, rel=0.03)

    def test_straight_line(self):
        points = straight()
        values = PathCurvature().compute(trace_along(points))
        assert values == pytest.approx({"angle_over_length": 0.0, "curvature_max": 0.0}, abs=1e-12)

    def test_square_turns_three_right_angles_over_four_sides(self):
        points = square(side=2.0)
        values = PathCurvature().compute(trace_along(points))
        assert values["angle_over_length"] == pytest.approx(3 * math.pi / 2 / 8.0, rel=0.01)
        assert values["curvature_max"] > 1.0 / 0.05  # a corner is far sharper than one step

    @pytest.mark.parametrize("count", [0, 1, 30])
    def test_no_motion_is_undefined(self, count):
        values = PathCurvature().compute(build_trace(np.zeros(count)))
        assert all(math.isnan(v) for v in values.values())
