"""Straightening a route over a cost grid: polylines (K, 2) in ``map`` (m) made cheaper by straight segments.

A segment's cost is its length times the mean cost rate (per metre, ``inf`` where a cell may not be
entered) of the grid cells under samples :data:`SAMPLES_PER_CELL` to a cell width along it. Where the
rate grows near obstacles, a straighter segment that passes closer to them is not cheaper, so these
passes shorten a route without taking it back to the walls, unlike shortcuts that only ask for free space.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray

from .grid import ClearanceGrid

SAMPLES_PER_CELL = 2
"""Samples per cell width along a segment whose cost is measured."""


def segment_costs(grid: ClearanceGrid, rate: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Costs of the straight segments from each of the (N, 2) points ``a`` to the matching one of ``b``."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    lengths = np.hypot(*(b - a).T)
    counts = np.maximum(np.ceil(SAMPLES_PER_CELL * lengths / grid.resolution), 1).astype(np.intp)
    owner = np.repeat(np.arange(len(a)), counts)
    starts = np.cumsum(counts) - counts
    f = (np.arange(counts.sum()) - starts[owner] + 0.5) / counts[owner]
    rates = rate[grid.cells(a[owner] + f[:, None] * (b - a)[owner])]
    return np.add.reduceat(rates, starts) * lengths / counts


def straightened(grid: ClearanceGrid, rate: FloatArray, route: FloatArray) -> FloatArray:
    """The vertices (M, 2) of ``route`` (K, 2) kept by straight shortcuts: from each kept vertex on, a far
    later one whose straight segment costs no more than the route's stretch it replaces, found by
    doubling the reach while shortcuts pay, then bisecting."""
    along = np.concatenate([[0.0], np.cumsum(segment_costs(grid, rate, route[:-1], route[1:]))])

    def pays(a: int, b: int) -> bool:
        cost = float(segment_costs(grid, rate, route[a], route[b])[0])
        return math.isfinite(cost) and cost <= along[b] - along[a]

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


def relaxed(grid: ClearanceGrid, rate: FloatArray, vertices: FloatArray, largest: float, smallest: float) -> FloatArray:
    """The polyline (M, 2) with each inner vertex dropped where the segment past it costs no more, else moved
    while a move lowers the cost of its two segments: a pattern search, towards or away from the middle of
    its neighbours or across, by a step from ``largest`` m halved each time no move pays, down to ``smallest``
    m. The ends stay."""
    v = np.array(vertices, dtype=float)
    step = np.full(len(v), largest)
    k = 1
    while len(v) > 2:
        if k >= len(v) - 1:
            if step[1:-1].max() < smallest:
                break
            k = 1
        if step[k] < smallest:
            k += 1
            continue
        towards = 0.5 * (v[k - 1] + v[k + 1]) - v[k]
        norm = float(np.hypot(*towards))
        u = towards / norm if norm > 1e-12 else np.array([1.0, 0.0])
        moved = v[k] + step[k] * np.array([u, -u, [-u[1], u[0]], [u[1], -u[0]]])
        near, far = np.repeat(v[k - 1:k], 4, axis=0), np.repeat(v[k + 1:k + 2], 4, axis=0)
        costs = segment_costs(grid, rate, np.vstack([v[k - 1], v[k], v[k - 1], near, moved]),
                              np.vstack([v[k], v[k + 1], v[k + 1], moved, far]))
        now, past, after = costs[0] + costs[1], costs[2], costs[3:7] + costs[7:]
        if math.isfinite(now) and past <= now:
            v, step = np.delete(v, k, axis=0), np.delete(step, k)
            continue
        better = np.flatnonzero(after < now)
        if len(better):
            v[k] = moved[better[0]]
        else:
            step[k] /= 2.0
        k += 1
    return v
