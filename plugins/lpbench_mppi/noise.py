"""Gaussian control noise, as nav2 MPPI's NoiseGenerator draws it, from a seeded numpy Generator.

With ``regenerate_noises`` off (nav2's default) one (B, T) draw per axis is kept and reused every cycle
until a reset draws a new one; with it on, every iteration draws afresh (nav2 draws in a thread between
cycles). Either way the same seed gives the same noise, hence the same trace.
"""

from __future__ import annotations

import numpy as np

from lpbench_core.geometry import FloatArray


class NoiseGenerator:
    """Zero-mean noise of ``vx_std`` (m/s) and ``wz_std`` (rad/s) for ``batch`` sequences of ``steps``."""

    def __init__(self, batch: int, steps: int, vx_std: float, wz_std: float, regenerate: bool,
                 rng: np.random.Generator) -> None:
        self.shape = (batch, steps)
        self.vx_std, self.wz_std = vx_std, wz_std
        self.regenerate = regenerate
        self.rng = rng
        self.vx, self.wz = self._draw()

    def reset(self) -> None:
        """A new draw (nav2 draws on initialisation, reset and fallback)."""
        self.vx, self.wz = self._draw()

    def noises(self) -> tuple[FloatArray, FloatArray]:
        """The (B, T) noise of vx and wz for this iteration."""
        if self.regenerate:
            self.vx, self.wz = self._draw()
        return self.vx, self.wz

    def _draw(self) -> tuple[FloatArray, FloatArray]:
        vx = self.rng.standard_normal(self.shape, dtype=np.float32) * np.float32(self.vx_std)
        wz = self.rng.standard_normal(self.shape, dtype=np.float32) * np.float32(self.wz_std)
        return vx, wz
