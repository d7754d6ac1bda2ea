"""How a differential-drive base moves between two SE(2) states, for OMPL's motion checks.

OMPL's SE(2) space interpolates x, y and yaw together, so the footprint it checks may slide sideways,
which a differential drive cannot do. A diff drive gets from one state to the next by turning on the
spot to face the next position (or, reversing, to face away from it), driving straight to it, and
turning on the spot to the next heading. :class:`TurnDriveTurn` checks exactly those poses, forwards
first. Frames: ``map``; lengths in m, angles in rad.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from ompl import base as ob

from lpbench_core.geometry import FloatArray, Path, wrap_angle

PosesCheck = Callable[[FloatArray], bool]
"""Whether a body is free at every one of (K, 3) poses."""


def _turn(x: float, y: float, yaw_from: float, yaw_to: float, angle_step: float) -> FloatArray:
    turn = float(wrap_angle(yaw_to - yaw_from))
    steps = max(math.ceil(abs(turn) / angle_step), 1)
    yaw = yaw_from + turn * np.arange(1, steps + 1) / steps
    return np.column_stack([np.full(steps, x), np.full(steps, y), yaw])


def drive_heading(start: FloatArray, end: FloatArray, reverse: bool = False) -> float:
    """The heading (rad) a diff drive holds while driving straight from ``start`` to ``end``."""
    heading = math.atan2(end[1] - start[1], end[0] - start[0])
    return float(wrap_angle(heading + math.pi)) if reverse else heading


def headed(points: FloatArray, first: float, last: float) -> FloatArray:
    """States (K, 3) along a polyline (K, 2) driven forwards: the first with heading ``first``, the last with
    ``last`` (rad), each one between facing along the segment that leaves it."""
    states = np.column_stack([points, np.zeros(len(points))])
    for k in range(1, len(states) - 1):
        states[k, 2] = drive_heading(states[k], states[k + 1])
    states[0, 2], states[-1, 2] = first, last
    return states


def turn_drive_turn(start: FloatArray, end: FloatArray, step: float, angle_step: float,
                    reverse: bool = False) -> FloatArray:
    """Poses (K, 3) along the diff-drive motion from ``start`` to ``end`` (x, y, yaw), driving forwards or
    in ``reverse``, the start excluded, at most ``step`` m of driving or ``angle_step`` rad of turning apart."""
    x0, y0, yaw0 = start
    x1, y1, yaw1 = end
    distance = math.hypot(x1 - x0, y1 - y0)
    if distance < 1e-9:
        return _turn(x1, y1, yaw0, yaw1, angle_step)
    heading = drive_heading(start, end, reverse)
    steps = max(math.ceil(distance / step), 1)
    f = np.arange(1, steps + 1) / steps
    drive = np.column_stack([x0 + f * (x1 - x0), y0 + f * (y1 - y0), np.full(steps, heading)])
    return np.vstack([_turn(x0, y0, yaw0, heading, angle_step), drive, _turn(x1, y1, heading, yaw1, angle_step)])


class TurnDriveTurn(ob.MotionValidator):
    """Valid when ``free`` holds for the poses of the diff-drive motion between the two states, driven
    forwards or, where ``reversing`` is allowed and forwards is not free, backwards.

    ``radius`` (m) is the farthest point of the footprint from its centre: turning steps move it by at
    most ``step`` m, as driving steps do.
    """

    def __init__(self, si: ob.SpaceInformation, free: PosesCheck, step: float, radius: float,
                 reversing: bool) -> None:
        super().__init__(si)
        self.free, self.step, self.angle_step = free, step, step / max(radius, step)
        self.directions = (False, True) if reversing else (False,)

    def checkMotion(self, s1: ob.State, s2: ob.State) -> bool:  # noqa: N802 - OMPL's name
        start = np.array([s1.getX(), s1.getY(), s1.getYaw()])
        return self.reverse(start, np.array([s2.getX(), s2.getY(), s2.getYaw()])) is not None

    def reverse(self, start: FloatArray, end: FloatArray, free: PosesCheck | None = None) -> bool | None:
        """How the motion between two (x, y, yaw) poses is free (by ``free``, else the validator's check):
        ``False`` forwards, ``True`` backwards, ``None`` not at all."""
        free = free or self.free
        return next((r for r in self.directions if free(turn_drive_turn(start, end, self.step, self.angle_step, r))),
                    None)

    def blocked(self, states: FloatArray) -> list[tuple[int, int]]:
        """Runs of consecutive motions between the states (N, 3) that are not free, each as the indices
        ``(a, b)`` of the states it runs from and to; a run goes on past a state that is not free itself, so
        that each run ends where a search for a way round it can end."""
        runs: list[tuple[int, int]] = []
        for k, (a, b) in enumerate(zip(states[:-1], states[1:])):
            ends_blocked = bool(runs) and runs[-1][1] == k and not self.free(states[k:k + 1])
            if not ends_blocked and self.reverse(a, b) is not None:
                continue
            if runs and runs[-1][1] == k:
                runs[-1] = (runs[-1][0], k + 1)
            else:
                runs.append((k, k + 1))
        return runs

    def shortcut(self, states: FloatArray, free: PosesCheck | None = None) -> FloatArray:
        """The states (N, 3) with every state skipped that a free motion (by ``free``, else the validator's
        check) can go past: from each kept state on, the farthest later state it reaches directly. OMPL's
        own simplifier is not used here: its smoothing moves states without asking this validator."""
        kept = [0]
        while kept[-1] < len(states) - 1:
            here = kept[-1]
            kept.append(next(j for j in range(len(states) - 1, here, -1)
                             if j == here + 1 or self.reverse(states[here], states[j], free) is not None))
        return np.asarray(states, dtype=float)[kept]

    def cut_corners(self, states: FloatArray, wide_free: PosesCheck, rng: np.random.Generator,
                    attempts: int) -> FloatArray:
        """The states (N, 3) shortened by cuts between points inside forward segments, as OMPL's
        ``shortcutPath`` makes them: ``attempts`` times, two points at most a third of the path's length
        apart are drawn, and the path between them is replaced by the straight motion from one to the
        other where ``wide_free`` holds for it; then the vertices such motions can skip are dropped.
        ``wide_free`` checks a body grown more than the planning one, so a cut does not bring the path
        closer to obstacles than that body's margin. Vertex shortcuts cannot undo a detour whose vertices
        lie off the way; these cuts can."""
        states = np.array(states, dtype=float)
        for _ in range(attempts):
            segment = np.diff(states[:, :2], axis=0)
            lengths = np.hypot(segment[:, 0], segment[:, 1])
            travelled = np.concatenate([[0.0], np.cumsum(lengths)])
            reach = travelled[-1] / 3.0
            a = rng.uniform(0.0, travelled[-1])
            b = rng.uniform(max(a - reach, 0.0), min(a + reach, travelled[-1]))
            a, b = min(a, b), max(a, b)
            i, j = np.searchsorted(travelled, [a, b], side="right") - 1
            i, j = min(i, len(lengths) - 1), min(j, len(lengths) - 1)
            if j - i < 1 or lengths[i] < 1e-9 or lengths[j] < 1e-9:
                continue
            ends = [self._point_on(states, lengths, travelled, k, at) for k, at in ((i, a), (j, b))]
            if any(end is None for end in ends) or not wide_free(
                    turn_drive_turn(ends[0], ends[1], self.step, self.angle_step)):
                continue
            states = np.vstack([states[:i + 1], ends[0], ends[1], states[j + 1:]])
        return self.shortcut(states, wide_free)

    def _point_on(self, states: FloatArray, lengths: FloatArray, travelled: FloatArray, k: int,
                  at: float) -> FloatArray | None:
        """The pose ``at`` m along the path, on forward segment ``k``, facing along it; ``None`` on a
        segment driven backwards."""
        if len(self.directions) > 1 and self.reverse(states[k], states[k + 1]):
            return None
        f = (at - travelled[k]) / lengths[k]
        x, y = states[k, :2] + f * (states[k + 1, :2] - states[k, :2])
        return np.array([x, y, drive_heading(states[k], states[k + 1])])

    def align_headings(self, states: FloatArray) -> FloatArray:
        """The states (N, 3) with each inner heading set to the one the robot arrives with, so it turns
        straight from one segment's heading to the next, wherever that is free too; where it is not, the
        planned heading (whose turns were checked) stays."""
        out = np.array(states, dtype=float)
        for i in range(1, len(out) - 1):
            arriving = self.reverse(out[i - 1], out[i])
            if arriving is None or np.hypot(*(out[i, :2] - out[i - 1, :2])) < 1e-9:
                continue
            candidate = out[i].copy()
            candidate[2] = drive_heading(out[i - 1], out[i], arriving)
            if self.reverse(out[i - 1], candidate) is not None and self.reverse(candidate, out[i + 1]) is not None:
                out[i] = candidate
        return out

    def path(self, states: FloatArray, spacing: float) -> Path:
        """The path through free states (N, 3): waypoints at most ``spacing`` metres apart along each straight
        segment, holding the heading it is driven with (backwards segments face away from their end), the
        first and last being the start and the goal.

        Read pairwise as "turn on the spot, then drive straight", the path makes exactly the motions that
        were checked: where a state's heading is not the one the robot arrives with, the state itself is a
        waypoint, for the turn on the spot through its heading.
        """
        states = np.asarray(states, dtype=float)
        pieces = [states[:1]]
        arriving = states[0, 2]
        for a, b in zip(states[:-1], states[1:]):
            if len(pieces) > 1 and abs(wrap_angle(a[2] - arriving)) > 1e-9:
                pieces.append(a[None, :])
            arriving = a[2]
            distance = math.hypot(b[0] - a[0], b[1] - a[1])
            if distance < 1e-9:
                continue
            arriving = drive_heading(a, b, bool(self.reverse(a, b)))
            f = np.arange(1, math.ceil(distance / spacing) + 1) / math.ceil(distance / spacing)
            pieces.append(np.column_stack([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), np.full(len(f), arriving)]))
        out = np.vstack(pieces)
        out[-1, 2] = states[-1, 2]
        return Path(out)
