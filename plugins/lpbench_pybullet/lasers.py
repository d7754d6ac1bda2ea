"""The planar laser scanners, cast together in batched pybullet ray tests from their mounts on the base.

Bullet walks each ray's whole length through its bounding-volume trees, so a 29 m ray costs several
times a 3 m one even when both hit a wall at 2 m. Each scan therefore first casts every ray only as far
as it reached in the previous scan plus :data:`REACH_MARGIN`, and casts on to ``range_max`` only the rays
that hit nothing that far. A hit is the nearest surface on the part cast, and the second cast covers the
rest, so the ranges are those of single full-length rays.
"""

from __future__ import annotations

from operator import itemgetter

import numpy as np

from lpbench_core.geometry import FloatArray
from lpbench_core.observation import LaserScan
from lpbench_core.robot import LaserMount

from .engine import pb
from .scene import SCAN_MASK

REACH_MARGIN = 0.5
"""How far (m) beyond the previous scan's return each ray is first cast."""
OVERLAP = 1e-3
"""How far (m) the second cast of a ray starts before the end of its first, so no surface falls between."""


class LaserArray:
    """All scanners of the robot, casting in pybullet client ``client`` (the simulator's copy of the
    obstacles alone). Rays start at each mount (at its height, tilting with the base), reach ``range_max``
    and hit only what :data:`~lpbench_pybullet.scene.SCAN_MASK` lets them (never the robot).

    ``noise_std`` (m) per scanner scales seeded Gaussian range noise; returns outside
    [range_min, range_max], and rays that hit nothing, read ``inf``.
    """

    def __init__(
        self, client: int, lasers: tuple[LaserMount, ...], noise_std: tuple[float, ...], rng: np.random.Generator,
        threads: int = 1,
    ) -> None:
        self.client = client
        self.threads = threads
        self.lasers = lasers
        self.rng = rng
        counts = [round(s.fov / s.resolution) + 1 for s in lasers]
        self._slices = np.cumsum([0, *counts])
        starts, directions = [], []
        for laser, n in zip(lasers, counts):
            angle = laser.mount.yaw - 0.5 * laser.fov + laser.resolution * np.arange(n)
            starts.append(np.tile([laser.mount.x, laser.mount.y, laser.height], (n, 1)))
            directions.append(np.column_stack([np.cos(angle), np.sin(angle), np.zeros(n)]))
        self._starts = np.vstack(starts) if lasers else np.empty((0, 3))
        self._directions = np.vstack(directions) if lasers else np.empty((0, 3))
        self._max_range = np.repeat([s.range_max for s in lasers], counts).astype(float)
        self._min_range = np.repeat([s.range_min for s in lasers], counts)
        self._noise = np.repeat(noise_std, counts) if any(noise_std) else None
        self._reach = self._max_range.copy()

    @property
    def ray_count(self) -> int:
        """Rays cast per scan, all scanners together."""
        return len(self._starts)

    def scan(self, rotation: FloatArray, origin: FloatArray) -> tuple[LaserScan, ...]:
        """The scans with ``base_link`` at ``rotation`` (3x3) and ``origin`` (3,) in ``map``."""
        if not self.lasers:
            return ()
        starts = self._starts @ rotation.T + origin
        directions = self._directions @ rotation.T
        first = np.minimum(self._reach + REACH_MARGIN, self._max_range)
        hit, ranges = self._cast(starts, directions, np.zeros_like(first), first)
        again = np.flatnonzero(~hit & (first < self._max_range))
        if len(again):
            hit[again], ranges[again] = self._cast(starts[again], directions[again], first[again] - OVERLAP,
                                                   self._max_range[again])
        self._reach = np.where(hit, ranges, self._max_range)
        if self._noise is not None:
            ranges += self._noise * self.rng.standard_normal(len(ranges))
        ranges[~hit | (ranges < self._min_range) | (ranges > self._max_range)] = np.inf
        return tuple(
            LaserScan(
                mount=laser.mount,
                angle_min=-0.5 * laser.fov,
                angle_increment=laser.resolution,
                ranges=ranges[a:b],
                range_min=laser.range_min,
                range_max=laser.range_max,
            )
            for laser, a, b in zip(self.lasers, self._slices[:-1], self._slices[1:])
        )

    def _cast(self, starts: FloatArray, directions: FloatArray, near: FloatArray,
              far: FloatArray) -> tuple[np.ndarray, FloatArray]:
        """Whether each ray hits between ``near`` and ``far`` (m) along it, and the range (m) of the hit."""
        hits = pb.rayTestBatch(starts + near[:, None] * directions, starts + far[:, None] * directions,
                               collisionFilterMask=SCAN_MASK, numThreads=self.threads, physicsClientId=self.client)
        hit = np.fromiter(map(itemgetter(0), hits), dtype=np.int64, count=len(hits)) >= 0
        fraction = np.fromiter(map(itemgetter(2), hits), dtype=float, count=len(hits))
        return hit, near + fraction * (far - near)
