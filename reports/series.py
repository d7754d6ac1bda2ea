"""What the report draws from a trial's trace: thinned paths, turning angles, load acceleration, and
planner compute times summarised as box statistics.

Positions are ``map`` (m), times sim seconds since the goal was received, angles radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import FloatArray
from lpbench_core.trace import Trace
from lpbench_metrics.motion import SMOOTHING_ORDER, SMOOTHING_WINDOW_S
from lpbench_metrics.paper import MIN_STEP_M
from lpbench_metrics.polyline import displacements, spaced_points, turning_angles
from lpbench_metrics.signals import smoothed_derivative

MAX_PATH_POINTS = 500
"""Most points drawn per trial in the trajectory maps."""

MAX_SERIES_POINTS = 2000
"""Most points drawn per time series."""


def thinned(values: FloatArray, limit: int) -> FloatArray:
    """Every k-th row of ``values`` with k chosen so that at most ``limit`` rows remain; the last row is
    always kept so that a path ends where the trial ended."""
    if len(values) <= limit:
        return values
    step = math.ceil((len(values) - 1) / (limit - 1))
    index = np.unique(np.append(np.arange(0, len(values), step), len(values) - 1))
    return values[index]


def turning_angle_points(xy: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Where and how sharply the base turned: the (M, 2) inner points of the path kept
    :data:`~lpbench_metrics.paper.MIN_STEP_M` apart, and the (M,) angle (rad, [0, pi]) between the
    displacements arriving at and leaving each, the terms that ``path_smoothness`` (p_s) sums."""
    points = spaced_points(xy, MIN_STEP_M)
    if len(points) < 3:
        return np.empty((0, 2)), np.empty(0)
    return points[1:-1], turning_angles(displacements(points))


def ee_acceleration(trace: Trace) -> tuple[FloatArray, FloatArray]:
    """Times (s since goal received) and norm of the actual end-effector acceleration (m/s^2), by the same
    smoothed second derivative the ``ee_motion`` metric uses (its default window and order)."""
    acc = smoothed_derivative(trace.ee_actual, trace.t, 2, SMOOTHING_WINDOW_S, SMOOTHING_ORDER)
    both = thinned(np.column_stack([trace.t - trace.t_goal_received, np.linalg.norm(acc, axis=1)]), MAX_SERIES_POINTS)
    return both[:, 0], both[:, 1]


@dataclass(frozen=True)
class BoxStats:
    """Tukey box of a sample: quartiles, whiskers at the furthest values within 1.5 IQR, mean, count."""

    q1: float
    median: float
    q3: float
    lowerfence: float
    upperfence: float
    mean: float
    n: int


def box_stats(values: FloatArray) -> BoxStats | None:
    """The box of the finite ``values``; ``None`` when there are none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    q1, median, q3 = np.percentile(v, [25.0, 50.0, 75.0])
    reach = 1.5 * (q3 - q1)
    inside = v[(v >= q1 - reach) & (v <= q3 + reach)]
    return BoxStats(float(q1), float(median), float(q3), float(inside.min()), float(inside.max()), float(v.mean()),
                    int(v.size))
