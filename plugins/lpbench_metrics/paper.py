"""The six metrics of the paper lpbench is built from (section II, A-F), with corrected defaults.

Where the paper's formula is ambiguous or wrong, the default value is the corrected one and the
paper-literal one is returned beside it under a ``_raw``, ``_paper`` or ``_sq`` name. ``x_i`` is the
base centre in ``map`` (the paper's closing remark in section II), sampled at the recorder's rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.components import MetricValue
from lpbench_core.geometry import distances_to_polyline, wrap_angle
from lpbench_core.trace import Trace

from .base import TraceMetric
from .polyline import displacements, path_length, spaced_points, turning_angles
from .signals import time_integral

MIN_STEP_M = 0.05
"""Default spacing (m) of the travelled points that path shape is measured on: well above the pose
jitter of a standing base (sub-millimetre in simulation), well below the turns a planner makes."""


@dataclass(frozen=True)
class PathSmoothness(TraceMetric):
    """Paper A, ``p_s``: sum of the angles (rad) between consecutive displacement vectors of the base.

    ``path_smoothness`` measures the displacements between travelled points kept at least ``min_step`` (m)
    apart (:func:`~lpbench_metrics.polyline.spaced_points`). ``path_smoothness_raw`` is the paper's
    literal sum over every pair of consecutive samples; it grows with the sampling rate and with jitter
    while the robot stands still, so it ranks planners partly by how long they stood. Both skip
    zero-length displacements, which have no direction (the paper's "angle between x_i and x_{i+1}" is
    undefined for them). Turning on the spot moves the base centre by nothing and is not counted.
    Each angle is unsigned, in [0, pi]; lower is smoother.
    """

    NAME = "path_smoothness"
    VALUES = (
        MetricValue("path_smoothness", "rad", "lower",
                    "sum of turning angles between displacements of base positions kept min_step apart"),
        MetricValue("path_smoothness_raw", "rad", "lower",
                    "paper-literal sum of turning angles between the displacements of every sample"),
    )

    min_step: float = MIN_STEP_M

    def __post_init__(self) -> None:
        self.require_positive("min_step")

    def compute(self, trace: Trace) -> dict[str, float]:
        if len(trace) == 0:
            return self.undefined()
        spaced = spaced_points(trace.xy, self.min_step)
        return {
            "path_smoothness": float(turning_angles(displacements(spaced)).sum()),
            "path_smoothness_raw": float(turning_angles(displacements(trace.xy)).sum()),
        }


@dataclass(frozen=True)
class EndEffectorError(TraceMetric):
    """Paper B, ``p_e``: per axis, the time integral (m*s) of |p_expected - p_actual| of the end-effector.

    The trapezoidal rule over the sample times; where the error changes sign between two samples the
    rule slightly overestimates |e|. Expected and actual positions are in ``map``. Lower is steadier.
    """

    NAME = "ee_error"
    VALUES = tuple(
        MetricValue(f"ee_error_{axis}", "m*s", "lower",
                    f"time integral of |expected - actual| end-effector position along {axis}")
        for axis in "xyz"
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        if len(trace) == 0:
            return self.undefined()
        error = np.abs(trace.ee_expected - trace.ee_actual)
        return {f"ee_error_{axis}": time_integral(trace.t, error[:, k]) for k, axis in enumerate("xyz")}


@dataclass(frozen=True)
class DistanceTravelled(TraceMetric):
    """Paper C, ``d_travelled``: sum of the distances (m) between consecutive base positions.

    The paper's text says "end-effector" but its ``x_i`` is the base centre; the base is what is measured.
    Every sample is used. Lower is shorter (compare against the global path's length).
    """

    NAME = "distance_travelled"
    VALUES = (MetricValue("distance_travelled", "m", "lower", "length of the path the base centre travelled"),)

    def compute(self, trace: Trace) -> dict[str, float]:
        if len(trace) == 0:
            return self.undefined()
        return {"distance_travelled": path_length(trace.xy)}


@dataclass(frozen=True)
class AreaBetweenPaths(TraceMetric):
    """Paper D, ``A_between = d_between * d_travelled / m`` (m^3) between the travelled and global paths.

    ``d_between`` is the sum of squared distances of ``m`` matched point pairs. By default each travelled
    point kept ``min_step`` apart (as in :class:`PathSmoothness`) is matched to its nearest point on the
    global path's polyline (exact point-to-segment distance), so ``A_between`` is the mean squared
    deviation times the distance travelled. ``area_between_paths_paper`` matches sample i with waypoint i
    for i < min(N, n) as the paper does, which compares unrelated points when the recorder and the
    planner space their points differently. The global path is the trial's first plan (the one it set
    out to follow), also after a replan. The unit is literally m^2 * m / count = m^3, not an area.
    ``path_deviation_mean``/``_max`` are the distances themselves (m). Lower is closer to the plan.
    """

    NAME = "area_between_paths"
    VALUES = (
        MetricValue("area_between_paths", "m^3", "lower",
                    "mean squared distance to the global path times distance travelled (nearest-point matching)"),
        MetricValue("area_between_paths_paper", "m^3", "lower",
                    "paper-literal: sample i matched with global waypoint i"),
        MetricValue("path_deviation_mean", "m", "lower",
                    "mean distance of the travelled path (points min_step apart) to the global path"),
        MetricValue("path_deviation_max", "m", "lower", "largest distance of the travelled path to the global path"),
    )

    min_step: float = MIN_STEP_M

    def __post_init__(self) -> None:
        self.require_positive("min_step")

    def compute(self, trace: Trace) -> dict[str, float]:
        plan = trace.global_path
        if len(trace) == 0 or plan is None or len(plan) == 0:
            return self.undefined()
        travelled = trace.xy
        length = path_length(travelled)
        deviation = distances_to_polyline(spaced_points(travelled, self.min_step), plan.xy)
        pairs = min(len(travelled), len(plan))
        index_matched = np.sum((travelled[:pairs] - plan.xy[:pairs]) ** 2)
        return {
            "area_between_paths": float(np.mean(deviation**2) * length),
            "area_between_paths_paper": float(index_matched * length / pairs),
            "path_deviation_mean": float(np.mean(deviation)),
            "path_deviation_max": float(np.max(deviation)),
        }


@dataclass(frozen=True)
class FinalPositionAccuracy(TraceMetric):
    """Paper E, ``p_acc``: distance (m) from the base's last recorded position to the goal position.

    The paper writes the squared norm under the name "Euclidean distance"; the distance is
    ``final_position_accuracy`` and the paper's square is ``final_position_accuracy_sq`` (m^2).
    ``final_heading_error`` adds what the paper leaves out, |yaw_final - yaw_goal| wrapped to [0, pi].
    Computed for every trial, reached or not. Lower is better.
    """

    NAME = "final_position_accuracy"
    VALUES = (
        MetricValue("final_position_accuracy", "m", "lower", "distance from the final base position to the goal"),
        MetricValue("final_position_accuracy_sq", "m^2", "lower",
                    "paper-literal squared distance from the final base position to the goal"),
        MetricValue("final_heading_error", "rad", "lower", "unsigned heading difference of the final pose to the goal"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        if len(trace) == 0:
            return self.undefined()
        x, y, yaw = (float(trace.samples[c][-1]) for c in ("x", "y", "yaw"))
        distance = math.hypot(x - trace.goal.x, y - trace.goal.y)
        return {
            "final_position_accuracy": distance,
            "final_position_accuracy_sq": distance**2,
            "final_heading_error": abs(float(wrap_angle(yaw - trace.goal.yaw))),
        }


@dataclass(frozen=True)
class TimeTaken(TraceMetric):
    """Paper F, ``T_taken = t_goal_reached - t_goal_received`` (sim s); NaN when the goal was not reached.

    The paper writes ``t_start - t_end``, which is negative; the sign is corrected. The runner ends a
    successful trial when the goal is reached, so ``t_goal_reached`` is the trace's ``t_end``. It is sim
    time: physics is paused while a planner computes, so the paper's "time taken for computations" is not
    in it (``planner_compute_time`` reports that). Lower is faster.
    """

    NAME = "time_taken"
    VALUES = (
        MetricValue("time_taken", "s", "lower", "sim time from goal received to goal reached; NaN if not reached"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        return {"time_taken": float(trace.sim_time_s) if trace.succeeded else math.nan}
