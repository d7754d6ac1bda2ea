"""Rounding a diff-drive path's corners: turns on the spot replaced by arcs where they are free and pay.

A path of states (N, 3) (x, y in m and yaw in rad, ``map``), read as "turn on the spot, then drive
straight", turns on the spot at each vertex. A footprint longer than it is wide sweeps its corners
round when it does, which a tight place may not leave room for, and a local planner following the path
cuts the corner anyway. Each inner vertex is replaced by the widest arc of :data:`RADII` (m) tangent to
its two segments, within the halves of them nearest the vertex, that the footprint drives free and
that costs no more than the corner it cuts (under the route's :class:`PathCost`); where none does, the
vertex stays.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from lpbench_core.geometry import FloatArray, wrap_angle

from .straightening import SLACK, PathCost

RADII = (1.0, 0.5, 0.25)
"""Arc radii (m) tried at each corner, widest first."""
ARC_STEP = 0.15
"""Largest turn (rad) between consecutive states along an arc."""
SHARPEST = 0.05
"""Turns (rad) below which a corner is left as it is."""

MotionCheck = Callable[[FloatArray, FloatArray], bool]
"""Whether the footprint drives free from one (x, y, yaw) state to the next."""


def arc(before: FloatArray, corner: FloatArray, after: FloatArray, radius: float) -> FloatArray | None:
    """States (K, 3) along the arc of ``radius`` (m) tangent to the segments from ``before`` to ``corner``
    and on to ``after`` (x, y each), headed along it, from the tangent point on the first segment to the one
    on the second; ``None`` if either tangent point lies beyond the half of its segment nearest the corner."""
    incoming, outgoing = corner - before, after - corner
    lengths = np.hypot(*incoming), np.hypot(*outgoing)
    start = math.atan2(incoming[1], incoming[0])
    turn = float(wrap_angle(math.atan2(outgoing[1], outgoing[0]) - start))
    tangent = radius * math.tan(abs(turn) / 2.0)
    if not tangent <= 0.5 * min(lengths):
        return None
    first = corner - tangent * incoming / lengths[0]
    side = math.copysign(1.0, turn)
    centre = first + side * radius * np.array([-incoming[1], incoming[0]]) / lengths[0]
    t = np.linspace(0.0, 1.0, max(math.ceil(abs(turn) / ARC_STEP), 1) + 1)
    angle = turn * t
    c, s = np.cos(angle), np.sin(angle)
    offset = first - centre
    points = centre + np.column_stack([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]])
    return np.column_stack([points, wrap_angle(start + angle)])


def rounded(states: FloatArray, cost: PathCost, free: MotionCheck) -> FloatArray:
    """The states (N, 3) with each inner corner replaced by the widest free arc that pays, the ends kept."""
    out = [states[:1]]
    for before, corner, after in zip(states[:-2], states[1:-1], states[2:]):
        heading_in = math.atan2(*(corner[:2] - before[:2])[::-1])
        if abs(wrap_angle(math.atan2(*(after[:2] - corner[:2])[::-1]) - heading_in)) < SHARPEST:
            out.append(corner[None, :])
            continue
        widest = _widest(before[:2], corner[:2], after[:2], cost, free)
        out.append(corner[None, :] if widest is None else widest)
    out.append(states[-1:])
    return np.vstack(out)


def _widest(before: FloatArray, corner: FloatArray, after: FloatArray, cost: PathCost,
            free: MotionCheck) -> FloatArray | None:
    for radius in RADII:
        states = arc(before, corner, after, radius)
        if states is None:
            continue
        cut = cost.segments(np.array([states[0, :2], corner]), np.array([corner, states[-1, :2]])).sum()
        if cost.segments(states[:-1, :2], states[1:, :2]).sum() > (1.0 + SLACK) * cut:
            continue
        if all(free(a, b) for a, b in zip(states[:-1], states[1:])):
            return states
    return None
