"""Straightening a route under a cost rate: polylines (K, 2) in ``map`` (m) made cheaper by straight segments.

A :data:`Rate` gives the cost per metre driven at points (``inf`` where the robot may not be). A segment's
cost is its length times the mean rate at samples :data:`SAMPLES_PER_CELL` to a grid cell's width along
it. Where the rate grows near obstacles, a straighter segment that passes closer to them is not cheaper,
so these passes shorten a route without taking it back to the walls, unlike shortcuts that ask only for
free space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from lpbench_core.geometry import FloatArray

Rate = Callable[[FloatArray, FloatArray], FloatArray]
"""Cost per metre driven (at least 1, ``inf`` where the robot may not be) at each of (N, 2) points, heading
along the matching one of (N, 2) unit vectors."""

SAMPLES_PER_CELL = 1
"""Samples per cell width along a segment whose cost is measured."""
GAIN = 1e-3
"""Least lowering of the cost (m) that moves a vertex: less is the sampling's rounding."""
SLACK = 1e-3
"""Relative excess cost up to which a straighter polyline counts as no dearer: it absorbs the sampling's
rounding, which would otherwise keep vertices that lie on a straight line."""


@dataclass(frozen=True)
class PathCost:
    """What a polyline's segments cost under ``rate``, sampled every ``resolution / SAMPLES_PER_CELL`` m."""

    rate: Rate
    resolution: float

    def segments(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """Costs of the segments from each of the (N, 2) points ``a`` to the matching one of ``b``."""
        a, b = np.atleast_2d(a), np.atleast_2d(b)
        lengths = np.hypot(*(b - a).T)
        counts = np.maximum(np.ceil(SAMPLES_PER_CELL * lengths / self.resolution), 1).astype(np.intp)
        owner = np.repeat(np.arange(len(a)), counts)
        starts = np.cumsum(counts) - counts
        f = (np.arange(counts.sum()) - starts[owner] + 0.5) / counts[owner]
        heading = (b - a) / np.maximum(lengths, 1e-12)[:, None]
        rates = self.rate(a[owner] + f[:, None] * (b - a)[owner], heading[owner])
        return np.add.reduceat(rates, starts) * lengths / counts


def straightened(cost: PathCost, route: FloatArray) -> FloatArray:
    """The vertices (M, 2) of ``route`` (K, 2) kept by straight shortcuts: from each kept vertex on, a far
    later one whose straight segment costs no more than the route's stretch it replaces (by :data:`SLACK`),
    found by doubling the reach while shortcuts pay, then bisecting. A finite shortcut always pays for a
    stretch with a segment of infinite cost (a route along the footprint's limit may graze it between
    cells)."""
    segments = cost.segments(route[:-1], route[1:])
    finite = np.isfinite(segments)
    along = np.concatenate([[0.0], np.cumsum(np.where(finite, segments, 0.0))])
    infinite = np.concatenate([[0], np.cumsum(~finite)])

    def pays(a: int, b: int) -> bool:
        direct = float(cost.segments(route[a], route[b])[0])
        if not math.isfinite(direct):
            return False
        return bool(infinite[b] > infinite[a]) or direct <= (1.0 + SLACK) * (along[b] - along[a])

    kept = [0]
    last = len(route) - 1
    while kept[-1] < last:
        a = kept[-1]
        good, bad = a + 1, last + 1
        while good < last:
            b = min(2 * good - a, last)
            if not pays(a, b):
                bad = b
                break
            good = b
        while bad - good > 1:
            middle = (good + bad) // 2
            good, bad = (middle, bad) if pays(a, middle) else (good, middle)
        kept.append(good)
    return route[kept]


def lengths(vectors: FloatArray) -> FloatArray:
    """Lengths of (N, 2) vectors."""
    return np.hypot(vectors[:, 0], vectors[:, 1])


def unit(vectors: FloatArray) -> FloatArray:
    """(N, 2) vectors scaled to unit length; (1, 0) for those of no length."""
    norm = lengths(vectors)[:, None]
    return np.where(norm > 1e-12, vectors / np.maximum(norm, 1e-12), [1.0, 0.0])


def relaxed(cost: PathCost, vertices: FloatArray, largest: float, smallest: float) -> FloatArray:
    """The polyline (M, 2) with its inner vertices dropped where the segment past them costs no more (by
    :data:`SLACK`), else moved while a move lowers the cost of their two segments: a pattern search, towards
    or away from the middle of a vertex's neighbours or along either of its segments (at most half way), by
    a step from ``largest`` m, doubled (up to ``largest``) each time a move pays by :data:`GAIN` and halved
    each time none does, down to ``smallest`` m. Every other vertex is
    searched at once (their neighbours stay), alternately. The ends stay."""
    v = np.array(vertices, dtype=float)
    step = np.full(len(v), largest)
    parity = 1
    while len(v) > 2 and step[1:-1].max() >= smallest:
        k = np.arange(parity, len(v) - 1, 2)
        k = k[step[k] >= smallest]
        parity = 3 - parity
        if not len(k):
            continue
        u = unit(0.5 * (v[k - 1] + v[k + 1]) - v[k])
        back, ahead = (unit(v[k + d] - v[k]) for d in (-1, 1))
        here = np.stack([v[k], v[k] + step[k, None] * u, v[k] - step[k, None] * u,
                         v[k] + np.minimum(step[k], 0.5 * lengths(v[k - 1] - v[k]))[:, None] * back,
                         v[k] + np.minimum(step[k], 0.5 * lengths(v[k + 1] - v[k]))[:, None] * ahead], axis=1)
        before, after = (np.repeat(v[k + d][:, None], 5, axis=1).reshape(-1, 2) for d in (-1, 1))
        through = (cost.segments(before, here.reshape(-1, 2)) + cost.segments(here.reshape(-1, 2), after)).reshape(-1, 5)
        past = cost.segments(v[k - 1], v[k + 1])
        dropped = np.isfinite(through[:, 0]) & (past <= (1.0 + SLACK) * through[:, 0])
        best = np.argmin(through[:, 1:], axis=1)
        gains = through[np.arange(len(k)), 1 + best] < through[:, 0] - GAIN
        moving = gains & ~dropped
        v[k[moving]] = here[moving, 1 + best[moving]]
        step[k[moving]] = np.minimum(2.0 * step[k[moving]], largest)
        step[k[~gains & ~dropped]] /= 2.0
        v, step = np.delete(v, k[dropped], axis=0), np.delete(step, k[dropped])
    return v
