"""How the robot moved: jerk of the base, acceleration and jerk of the load, and the path's curvature.

Derivatives are Savitzky-Golay derivatives (:func:`~lpbench_metrics.signals.smoothed_derivative`):
each finite difference multiplies sample noise by about 1/dt (80 at the 80 Hz record rate), so plain
differences would make a jerk mostly noise. The local polynomial fit over ``smoothing_window`` seconds
keeps the estimate exact for motion that is a polynomial of degree ``smoothing_order`` over the window
and averages noise away; shorter windows follow faster changes and pass more noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.components import MetricValue
from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray
from lpbench_core.trace import Trace

from .base import TraceMetric
from .paper import MIN_STEP_M
from .polyline import displacements, menger_curvature, path_length, spaced_points, turning_angles
from .signals import smoothed_derivative

SMOOTHING_WINDOW_S = 0.25
"""Default fit window (s): 21 samples at 80 Hz, about five control cycles, so changes of command
(every 0.05 s) are resolved while sample noise is averaged over many samples."""

SMOOTHING_ORDER = 3
"""Default fit degree: cubic, the lowest that has a jerk of its own (from positions, the third
derivative)."""


def _rms_and_max(values: FloatArray) -> tuple[float, float]:
    """Root mean square and largest absolute value; NaN for no (or undefined) values."""
    if values.size == 0 or np.isnan(values).all():
        return math.nan, math.nan
    return float(np.sqrt(np.mean(values**2))), float(np.max(np.abs(values)))


@dataclass(frozen=True)
class _SmoothedDerivatives(TraceMetric):
    """Parameters and checks shared by the metrics that differentiate sampled signals."""

    smoothing_window: float = SMOOTHING_WINDOW_S
    smoothing_order: int = SMOOTHING_ORDER

    def __post_init__(self) -> None:
        self.require_positive("smoothing_window")
        order = self.smoothing_order
        if isinstance(order, bool) or not isinstance(order, int) or order < 3:
            raise UserError(
                f"metric {self.NAME!r}: parameter smoothing_order must be an integer of at least 3 "
                f"(a jerk needs a cubic fit), got {self.smoothing_order!r}"
            )

    def derivative(self, values: FloatArray, t: FloatArray, order: int) -> FloatArray:
        return smoothed_derivative(values, t, order, self.smoothing_window, self.smoothing_order)


@dataclass(frozen=True)
class BaseJerk(_SmoothedDerivatives):
    """Linear (m/s^3) and angular (rad/s^3) jerk of the base: second time derivatives of the recorded
    ``vx`` and ``wz`` (``base_link``), as root mean square over the samples and largest magnitude.

    NaN with too few samples for the fit. Lower is gentler.
    """

    NAME = "base_jerk"
    VALUES = (
        MetricValue("base_jerk_linear_rms", "m/s^3", "lower", "root mean square of d2(vx)/dt2"),
        MetricValue("base_jerk_linear_max", "m/s^3", "lower", "largest |d2(vx)/dt2|"),
        MetricValue("base_jerk_angular_rms", "rad/s^3", "lower", "root mean square of d2(wz)/dt2"),
        MetricValue("base_jerk_angular_max", "rad/s^3", "lower", "largest |d2(wz)/dt2|"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        linear_rms, linear_max = _rms_and_max(self.derivative(trace.samples["vx"], trace.t, 2))
        angular_rms, angular_max = _rms_and_max(self.derivative(trace.samples["wz"], trace.t, 2))
        return {
            "base_jerk_linear_rms": linear_rms,
            "base_jerk_linear_max": linear_max,
            "base_jerk_angular_rms": angular_rms,
            "base_jerk_angular_max": angular_max,
        }


@dataclass(frozen=True)
class EndEffectorMotion(_SmoothedDerivatives):
    """Acceleration (m/s^2) and jerk (m/s^3) the load feels: the norm of the second and third time
    derivatives of the actual end-effector position in ``map``, as root mean square and largest value.

    The acceleration is kinematic (gravity is not included); base and arm motion both contribute.
    NaN with too few samples for the fit. Lower is gentler on the load.
    """

    NAME = "ee_motion"
    VALUES = (
        MetricValue("ee_acc_rms", "m/s^2", "lower", "root mean square of the end-effector acceleration norm"),
        MetricValue("ee_acc_max", "m/s^2", "lower", "largest end-effector acceleration norm"),
        MetricValue("ee_jerk_rms", "m/s^3", "lower", "root mean square of the end-effector jerk norm"),
        MetricValue("ee_jerk_max", "m/s^3", "lower", "largest end-effector jerk norm"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        position = trace.ee_actual
        acc_rms, acc_max = _rms_and_max(np.linalg.norm(self.derivative(position, trace.t, 2), axis=1))
        jerk_rms, jerk_max = _rms_and_max(np.linalg.norm(self.derivative(position, trace.t, 3), axis=1))
        return {"ee_acc_rms": acc_rms, "ee_acc_max": acc_max, "ee_jerk_rms": jerk_rms, "ee_jerk_max": jerk_max}


@dataclass(frozen=True)
class PathCurvature(TraceMetric):
    """Shape of the travelled base path, on points kept ``min_step`` (m) apart (as for ``p_s``).

    ``angle_over_length`` (rad/m, Bench-MR's AOL): the sum of turning angles over the length of that
    polyline. ``curvature_max`` (1/m): the largest curvature of the circle through three consecutive
    points (Menger curvature: exactly 1/R on an arc of radius R, ``inf`` where the path doubles back).
    ``angle_over_length`` is NaN when the base never moved ``min_step``, ``curvature_max`` when fewer
    than three points were kept. Turning on the spot is not path curvature and does not show. Lower is
    straighter.
    """

    NAME = "path_curvature"
    VALUES = (
        MetricValue("angle_over_length", "rad/m", "lower", "sum of turning angles over path length (Bench-MR AOL)"),
        MetricValue("curvature_max", "1/m", "lower", "largest Menger curvature of the travelled path"),
    )

    min_step: float = MIN_STEP_M

    def __post_init__(self) -> None:
        self.require_positive("min_step")

    def compute(self, trace: Trace) -> dict[str, float]:
        points = spaced_points(trace.xy, self.min_step)
        length = path_length(points)
        curvature = menger_curvature(points)
        turned = float(turning_angles(displacements(points)).sum())
        return {
            "angle_over_length": turned / length if length > 0.0 else math.nan,
            "curvature_max": float(np.max(curvature)) if curvature.size else math.nan,
        }
