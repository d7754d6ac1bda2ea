"""Time series sampled at the recorder's rate: integrals, averages and smoothed derivatives.

Times are sim seconds; values keep their own units (the integral multiplies them by s, the k-th
derivative divides them by s^k).

scipy's ``integrate`` and ``signal`` are imported by the functions that use them: together they take
about 0.9 s, and every ``lpbench`` command that loads the plugins (``worlds``, ``plugins``, ``report``,
``compare``) would pay for them without computing a metric.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray


def time_integral(t: FloatArray, values: FloatArray) -> float:
    """Trapezoidal integral of ``values`` over the sample times ``t`` (value unit times s)."""
    from scipy.integrate import trapezoid

    return float(trapezoid(values, t)) if len(t) > 1 else 0.0


def time_average(t: FloatArray, values: FloatArray) -> float:
    """Time-weighted mean of ``values`` (trapezoidal); the value itself for a single sample, NaN for none."""
    if len(t) == 0:
        return math.nan
    duration = float(t[-1] - t[0])
    return time_integral(t, values) / duration if duration > 0.0 else float(np.mean(values))


def smoothed_derivative(values: FloatArray, t: FloatArray, order: int, window_s: float, polyorder: int) -> FloatArray:
    """The ``order``-th time derivative of ``values`` (along axis 0) by a Savitzky-Golay filter.

    Each sample's derivative is that of the degree-``polyorder`` polynomial fitted by least squares to the
    samples within ``window_s`` seconds around it (narrowed to the trace's length when shorter; at the ends
    the fit covers the first or last window). Polynomials of degree up to ``polyorder`` come out exact. The
    filter assumes a uniform rate; the median sample interval is used. Returns NaNs when there are too few
    samples to fit the polynomial.
    """
    if len(t) < 2:
        return np.full(np.shape(values), np.nan)
    dt = float(np.median(np.diff(t)))
    window = _odd_at_most(max(round(window_s / dt), polyorder + 2), len(t))
    if window <= polyorder:
        return np.full(np.shape(values), np.nan)
    from scipy.signal import savgol_filter

    return savgol_filter(values, window, polyorder, deriv=order, delta=dt, axis=0, mode="interp")


def _odd_at_most(count: int, limit: int) -> int:
    """``count`` rounded up to an odd number, capped at the largest odd number not above ``limit``."""
    count = min(count | 1, limit)
    return count if count % 2 else count - 1
