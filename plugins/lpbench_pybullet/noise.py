"""Seeded noise: one independent numpy stream per source, and the slowly wandering localisation error.

Each source draws from its own generator spawned from the trial seed, so the draws of one source never
shift another's: the same seed gives a bit-identical trial, another seed different noise everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import Pose2D, wrap_angle

SOURCES = ("start", "localisation", "odometry", "scan")


@dataclass(frozen=True)
class NoiseStreams:
    """The generators of every noise source, spawned from one seed."""

    start: np.random.Generator
    localisation: np.random.Generator
    odometry: np.random.Generator
    scan: np.random.Generator

    @classmethod
    def from_seed(cls, seed: int) -> NoiseStreams:
        children = np.random.SeedSequence(seed).spawn(len(SOURCES))
        return cls(**{name: np.random.default_rng(child) for name, child in zip(SOURCES, children)})


class LocalisationError:
    """A first-order Gauss-Markov error on (x, y, yaw): stationary standard deviations ``std`` (m, m, rad),
    correlation time ``tau`` (s; 0 gives white noise). Stands in for a particle filter's estimate."""

    def __init__(self, std: tuple[float, float, float], tau: float, rng: np.random.Generator) -> None:
        self.std = np.asarray(std, dtype=float)
        self.tau = tau
        self.rng = rng
        self.error = self.std * rng.standard_normal(3) if self.std.any() else np.zeros(3)
        self.t = 0.0

    def apply(self, truth: Pose2D, t: float) -> Pose2D:
        """The localised pose at time ``t`` (s): the truth plus the error advanced to ``t``."""
        if self.std.any():
            decay = math.exp(-(t - self.t) / self.tau) if self.tau > 0.0 else 0.0
            fresh = self.std * math.sqrt(1.0 - decay * decay) * self.rng.standard_normal(3)
            self.error = decay * self.error + fresh
        self.t = t
        ex, ey, eyaw = (float(e) for e in self.error)
        return Pose2D(truth.x + ex, truth.y + ey, float(wrap_angle(truth.yaw + eyaw)))
