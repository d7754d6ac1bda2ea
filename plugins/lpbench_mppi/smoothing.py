"""nav2 MPPI's Savitzky–Golay smoothing of the optimal control sequence.

A 9-point window: quadratic (``sgf_order`` 2: coefficients (-21, 14, 39, 54, 59, 54, 39, 14, -21) / 231)
or linear (``sgf_order`` 1: the mean of 9). The four commands sent before pad the sequence on the left,
its last value on the right; the last value itself is left as it is. Sequences shorter than 21 steps
are not smoothed, as in nav2.
"""

from __future__ import annotations

import numpy as np

from lpbench_core.geometry import FloatArray

QUADRATIC = np.array([-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0]) / 231.0
LINEAR = np.full(9, 1.0 / 9.0)
HISTORY = 4
MIN_STEPS = 21


def savitzky_golay(sequence: FloatArray, history: FloatArray, order: int = 2) -> FloatArray:
    """The smoothed (T,) ``sequence`` (one velocity axis), ``history`` the (4,) values sent before it, oldest first."""
    if len(sequence) < MIN_STEPS:
        return np.array(sequence, copy=True)
    kernel = QUADRATIC if order == 2 else LINEAR
    padded = np.concatenate([history, sequence, np.full(HISTORY, sequence[-1])])
    out = np.array(sequence, copy=True)
    out[:-1] = np.correlate(padded, kernel, mode="valid")[: len(sequence) - 1]
    return out


class ControlHistory:
    """The last four commands (vx, wz) the smoother pads with, oldest first; zero after a reset."""

    def __init__(self) -> None:
        self.values = np.zeros((HISTORY, 2))

    def reset(self) -> None:
        self.values[:] = 0.0

    def push(self, vx: float, wz: float) -> None:
        self.values = np.vstack([self.values[1:], [[vx, wz]]])
