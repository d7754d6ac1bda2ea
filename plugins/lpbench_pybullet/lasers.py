"""The planar laser scanners, cast together in one batched pybullet ray test from their mounts on the base."""

from __future__ import annotations

import numpy as np

from lpbench_core.geometry import FloatArray
from lpbench_core.observation import LaserScan
from lpbench_core.robot import LaserMount

from .engine import pb
from .scene import SCAN_MASK


class LaserArray:
    """All scanners of the robot. Rays start at each mount (at its height, tilting with the base), reach
    ``range_max`` and hit only what :data:`~lpbench_pybullet.scene.SCAN_MASK` lets them (never the robot).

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
        starts, ends = [], []
        for laser, n in zip(lasers, counts):
            angle = laser.mount.yaw - 0.5 * laser.fov + laser.resolution * np.arange(n)
            origin = np.array([laser.mount.x, laser.mount.y, laser.height])
            direction = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(n)])
            starts.append(np.broadcast_to(origin, (n, 3)))
            ends.append(origin + laser.range_max * direction)
        self._starts = np.vstack(starts) if lasers else np.empty((0, 3))
        self._ends = np.vstack(ends) if lasers else np.empty((0, 3))
        self._max_range = np.repeat([s.range_max for s in lasers], counts)
        self._min_range = np.repeat([s.range_min for s in lasers], counts)
        self._noise = np.repeat(noise_std, counts) if any(noise_std) else None

    @property
    def ray_count(self) -> int:
        """Rays cast per scan, all scanners together."""
        return len(self._starts)

    def scan(self, rotation: FloatArray, origin: FloatArray) -> tuple[LaserScan, ...]:
        """The scans with ``base_link`` at ``rotation`` (3x3) and ``origin`` (3,) in ``map``."""
        if not self.lasers:
            return ()
        starts = self._starts @ rotation.T + origin
        ends = self._ends @ rotation.T + origin
        hits = pb.rayTestBatch(starts, ends, collisionFilterMask=SCAN_MASK, numThreads=self.threads,
                               physicsClientId=self.client)
        body = np.fromiter((h[0] for h in hits), dtype=np.int64, count=len(hits))
        ranges = np.fromiter((h[2] for h in hits), dtype=float, count=len(hits)) * self._max_range
        if self._noise is not None:
            ranges += self._noise * self.rng.standard_normal(len(ranges))
        ranges[(body < 0) | (ranges < self._min_range) | (ranges > self._max_range)] = np.inf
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
