"""Progress along the global path and the pure-pursuit carrot on it. Positions in ``map`` (m)."""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray, Path

PATH_SPACING = 0.05
"""Spacing (m) the global path is resampled to, so progress and the carrot move smoothly along it."""


class PathTracker:
    """The global path, resampled, with the index of the point the robot was last matched to.

    The match only moves forward, and only within a search distance ahead, so a path that passes
    near itself (a U-turn round an obstacle) is not cut short.
    """

    def __init__(self, path: Path, search_dist: float) -> None:
        self.xy = path.resampled(PATH_SPACING).xy
        self.s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.xy, axis=0), axis=1))])
        self.search_dist = search_dist
        self.index = 0

    def locate(self, position: FloatArray) -> int:
        """Match ``position`` to the closest path point within the search distance ahead of the last match."""
        window = slice(self.index, int(np.searchsorted(self.s, self.s[self.index] + self.search_dist, "right")))
        distances = np.linalg.norm(self.xy[window] - position, axis=1)
        self.index += int(np.argmin(distances))
        return self.index

    def remaining(self, position: FloatArray) -> float:
        """Length (m) of the path left: from ``position`` to the matched point, then along the path."""
        return float(np.linalg.norm(self.xy[self.index] - position) + self.s[-1] - self.s[self.index])

    def carrot(self, position: FloatArray, lookahead: float, interpolate: bool = True) -> FloatArray:
        """The point where a circle of radius ``lookahead`` round ``position`` first leaves the path after the
        matched point (without ``interpolate``: the first path point outside the circle); the path's end
        when it ends inside the circle."""
        ahead = self.xy[self.index:]
        beyond = np.flatnonzero(np.linalg.norm(ahead - position, axis=1) >= lookahead)
        if len(beyond) == 0:
            return self.xy[-1]
        j = int(beyond[0])
        if j == 0 or not interpolate:
            return ahead[j]
        a, e = ahead[j - 1], ahead[j] - ahead[j - 1]
        f = a - position
        ee, fe = float(e @ e), float(f @ e)
        t = (-fe + math.sqrt(max(fe * fe - ee * (float(f @ f) - lookahead**2), 0.0))) / ee
        return a + min(max(t, 0.0), 1.0) * e
