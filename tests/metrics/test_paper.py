"""The paper's six metrics on synthetic traces whose answers are worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Path, Pose2D
from lpbench_core.outcome import Outcome
from lpbench_core.trace import PlanRecord
from lpbench_metrics.paper import (
    AreaBetweenPaths,
    DistanceTravelled,
    EndEffectorError,
    FinalPositionAccuracy,
    PathSmoothness,
    TimeTaken,
)

from .metric_traces import arc, build_trace, square, straight, trace_along


class TestPathSmoothness:
    def test_straight_line_has_no_turns(self):
        values = PathSmoothness().compute(trace_along(straight()))
        assert values["path_smoothness"] == pytest.approx(0.0, abs=1e-12)
        assert values["path_smoothness_raw"] == pytest.approx(0.0, abs=1e-12)

    def test_round_a_square_turns_three_right_angles(self):
        # Back at the start after four sides; the fourth corner is never turned (the path ends there).
        values = PathSmoothness().compute(trace_along(square()))
        assert values["path_smoothness"] == pytest.approx(3 * math.pi / 2, rel=1e-9)
        assert values["path_smoothness_raw"] == pytest.approx(3 * math.pi / 2, rel=1e-9)

    def test_arc_sums_to_the_angle_turned(self):
        # Displacements are chords: the first and last each miss half a chord's central angle (about
        # min_step / R for the spaced points) and the last stretch shorter than min_step is not measured,
        # so p_s lies less than two chord angles below the angle turned.
        radius, angle = 2.0, math.pi / 2
        points = arc(radius, angle)
        values = PathSmoothness().compute(trace_along(points))
        chord_angle = 0.051 / radius  # chords just over min_step, sampled every 0.001 m
        assert angle - 2 * chord_angle <= values["path_smoothness"] <= angle
        # Every sample: chords of central angle delta, each turning delta from the last; one delta short.
        delta = angle / (len(points) - 1)
        assert values["path_smoothness_raw"] == pytest.approx(angle - delta, rel=1e-9)

    def test_noisy_standstill_is_smooth_by_default_but_not_raw(self):
        rng = np.random.default_rng(7)
        jitter = rng.normal(0.0, 1e-3, size=(2000, 2))
        values = PathSmoothness().compute(trace_along(jitter))
        assert values["path_smoothness"] == 0.0
        # Random directions turn pi/2 on average: about 2000 * pi/2 rad.
        assert values["path_smoothness_raw"] > 1000.0

    def test_stopping_mid_path_does_not_hide_the_turn(self):
        # Repeated samples (zero-length displacements) at the corner have no direction and are skipped.
        points = np.vstack([straight(1.0), np.repeat([[1.0, 0.0]], 50, axis=0), [[1.0, y] for y in (0.5, 1.0)]])
        values = PathSmoothness().compute(trace_along(points))
        assert values["path_smoothness"] == pytest.approx(math.pi / 2)
        assert values["path_smoothness_raw"] == pytest.approx(math.pi / 2)

    @pytest.mark.parametrize("points", [np.zeros((1, 2)), np.zeros((40, 2))], ids=["one sample", "no motion"])
    def test_no_displacement_sums_to_zero(self, points):
        values = PathSmoothness().compute(trace_along(points))
        assert values == {"path_smoothness": 0.0, "path_smoothness_raw": 0.0}

    def test_no_samples_is_undefined(self):
        assert all(math.isnan(v) for v in PathSmoothness().compute(build_trace([])).values())

    @pytest.mark.parametrize("min_step", [0.0, -0.1, math.inf, "5cm"])
    def test_rejects_impossible_min_step(self, min_step):
        with pytest.raises(UserError, match="min_step"):
            PathSmoothness(min_step=min_step)


class TestEndEffectorError:
    def test_integrates_the_absolute_error_per_axis(self):
        t = np.arange(0.0, 10.0 + 1e-9, 0.5)
        actual = np.zeros((len(t), 3))
        # x: constant 0.1 m -> 1.0 m*s; y: ramp 0..0.2 m -> 1.0 m*s; z: t - 5 changes sign -> 2 * 12.5 m*s.
        expected = np.column_stack([np.full_like(t, 0.1), 0.02 * t, t - 5.0])
        values = EndEffectorError().compute(build_trace(t, ee_actual=actual, ee_expected=expected))
        assert values == pytest.approx({"ee_error_x": 1.0, "ee_error_y": 1.0, "ee_error_z": 25.0})

    def test_sign_of_the_error_does_not_matter(self):
        t = np.linspace(0.0, 2.0, 9)
        offset = np.tile([0.0, 0.0, 0.3], (len(t), 1))
        above = EndEffectorError().compute(build_trace(t, ee_actual=np.zeros_like(offset), ee_expected=offset))
        below = EndEffectorError().compute(build_trace(t, ee_actual=offset, ee_expected=np.zeros_like(offset)))
        assert above == below == pytest.approx({"ee_error_x": 0.0, "ee_error_y": 0.0, "ee_error_z": 0.6})

    def test_one_sample_spans_no_time(self):
        values = EndEffectorError().compute(build_trace([3.0], ee_actual=[[1, 2, 3]], ee_expected=[[0, 0, 0]]))
        assert values == {"ee_error_x": 0.0, "ee_error_y": 0.0, "ee_error_z": 0.0}


class TestDistanceTravelled:
    def test_straight_line(self):
        assert DistanceTravelled().compute(trace_along(straight(10.0)))["distance_travelled"] == \
            pytest.approx(10.0)

    def test_there_and_back_counts_both_ways(self):
        points = np.vstack([straight(1.0), straight(1.0)[::-1]])
        assert DistanceTravelled().compute(trace_along(points))["distance_travelled"] == pytest.approx(2.0)

    def test_square(self):
        assert DistanceTravelled().compute(trace_along(square(2.0)))["distance_travelled"] == \
            pytest.approx(8.0)

    def test_no_motion(self):
        assert DistanceTravelled().compute(trace_along(np.ones((5, 2)))) == {"distance_travelled": 0.0}


class TestAreaBetweenPaths:
    def test_constant_offset_from_the_global_path(self):
        # Global path y = 0 with waypoints 0.5 m apart; the robot drives 0.2 m to its left sampled every
        # 0.01 m: every matched point is 0.2 m off, so A = 0.2^2 * 10 m = 0.4 m^3.
        plan = straight(10.0, spacing=0.5)
        travelled = straight(10.0) + [0.0, 0.2]
        values = AreaBetweenPaths().compute(trace_along(travelled, plan=plan))
        assert values["area_between_paths"] == pytest.approx(0.4)
        assert values["path_deviation_mean"] == pytest.approx(0.2)
        assert values["path_deviation_max"] == pytest.approx(0.2)
        # The paper matches sample i (x = 0.01 i) with waypoint i (x = 0.5 i) for i = 0..20:
        # d_between = sum(0.49^2 i^2 + 0.2^2) = 0.2401 * 2870 + 21 * 0.04, then * 10 m / 21.
        paper = (0.2401 * 2870 + 21 * 0.04) * 10.0 / 21
        assert values["area_between_paths_paper"] == pytest.approx(paper)

    def test_paper_variant_agrees_when_points_line_up(self):
        plan = straight(10.0, spacing=0.5)
        values = AreaBetweenPaths().compute(trace_along(plan + [0.0, 0.2], plan=plan))
        assert values["area_between_paths_paper"] == pytest.approx(0.4)
        assert values["area_between_paths"] == pytest.approx(0.4)

    def test_following_the_path_exactly_gives_zero(self):
        values = AreaBetweenPaths().compute(trace_along(square(), plan=square(spacing=0.25)))
        assert values["area_between_paths"] == pytest.approx(0.0, abs=1e-20)
        assert values["path_deviation_max"] == pytest.approx(0.0, abs=1e-12)

    def test_the_first_plan_is_the_reference_after_a_replan(self):
        trace = trace_along(straight(10.0), plan=straight(10.0, spacing=0.5))
        trace.plans.append(PlanRecord(5.0, Path.from_xy(straight(10.0) + [0.0, 3.0]), 0.01, "blocked"))
        assert AreaBetweenPaths().compute(trace)["area_between_paths"] == pytest.approx(0.0, abs=1e-20)

    def test_without_a_global_path_is_undefined(self):
        values = AreaBetweenPaths().compute(trace_along(straight()))
        assert all(math.isnan(v) for v in values.values())

    def test_standing_at_the_start(self):
        values = AreaBetweenPaths().compute(trace_along(np.tile([0.0, 0.5], (10, 1)), plan=straight()))
        assert values["area_between_paths"] == 0.0  # nothing travelled
        assert values["path_deviation_max"] == pytest.approx(0.5)


class TestFinalPositionAccuracy:
    def test_distance_and_paper_square(self):
        trace = build_trace([0.0, 1.0], x=[0.0, 3.0], y=[0.0, 4.0], yaw=[0.0, 3.0], goal=Pose2D(0.0, 0.0, -3.0))
        values = FinalPositionAccuracy().compute(trace)
        assert values["final_position_accuracy"] == pytest.approx(5.0)
        assert values["final_position_accuracy_sq"] == pytest.approx(25.0)
        assert values["final_heading_error"] == pytest.approx(2 * math.pi - 6.0)  # across the +-pi seam

    def test_measured_for_a_failed_trial_too(self):
        trace = build_trace([0.0], x=[1.0], goal=Pose2D(4.0, 0.0), outcome=Outcome.TIMEOUT)
        assert FinalPositionAccuracy().compute(trace)["final_position_accuracy"] == pytest.approx(3.0)


class TestTimeTaken:
    def test_goal_reached(self):
        trace = build_trace(np.linspace(1.0, 21.0, 5), t_goal_received=1.0)
        assert TimeTaken().compute(trace) == {"time_taken": pytest.approx(20.0)}

    @pytest.mark.parametrize("outcome", [o for o in Outcome if o is not Outcome.SUCCEEDED])
    def test_goal_not_reached_is_undefined(self, outcome):
        assert math.isnan(TimeTaken().compute(build_trace([0.0, 5.0], outcome=outcome))["time_taken"])
