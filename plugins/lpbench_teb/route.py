"""The global path as the band follows it: progress along it, the local goal ahead, and via-points.

All positions are in ``map`` (m), headings in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import FloatArray, Path, Pose2D

SPACING = 0.05
"""Resolution (m) the global path is resampled to."""


@dataclass(frozen=True)
class LocalPlan:
    """The part of the global path the band spans this cycle.

    ``waypoints`` (M, 3) run from just after the robot to ``goal`` inclusive; ``final`` is true when
    ``goal`` is the task's goal; ``via`` (V, 2) are the via-points (empty when disabled).
    """

    waypoints: FloatArray
    goal: Pose2D
    final: bool
    via: FloatArray


class Route:
    """A global path and how far along it the robot has come (teb prunes the plan behind the robot)."""

    def __init__(self, path: Path, goal: Pose2D, overwrite_orientation: bool) -> None:
        self.goal = goal
        self._source = path
        self._path = path.resampled(SPACING) if len(path) > 1 else Path(np.array([[goal.x, goal.y, goal.yaw]]))
        self._arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self._path.xy, axis=0), axis=1))])
        self._heading = np.unwrap(self._path.poses[:, 2])
        """Headings (rad) of the resampled path, unwrapped along it."""
        self._overwrite = overwrite_orientation
        self._progress = 0

    def advance(self, position: Pose2D, window: float) -> None:
        """Move the progress to the path point nearest ``position`` within ``window`` (m of arc) ahead."""
        ahead = np.searchsorted(self._arc, self._arc[self._progress] + window, side="right")
        segment = self._path.xy[self._progress : ahead]
        self._progress += int(np.argmin(np.hypot(*(segment - [position.x, position.y]).T)))

    def local_plan(self, lookahead: float, spacing: float, via_sep: float) -> LocalPlan:
        """Path points up to ``lookahead`` (m of arc) past the progress, every ``spacing`` m, ending at the
        local goal; via-points every ``via_sep`` m in between when ``via_sep`` > 0."""
        s0 = self._arc[self._progress]
        end = int(np.searchsorted(self._arc, s0 + lookahead, side="right")) - 1
        final = end == len(self._path) - 1
        goal = self.goal if final else self._goal_at(end)
        stations = np.arange(s0 + spacing, self._arc[end] - spacing / 2.0, spacing)
        xy = np.column_stack([np.interp(stations, self._arc, self._path.xy[:, i]) for i in range(2)])
        heading = np.interp(stations, self._arc, self._heading)
        waypoints = np.vstack([np.column_stack([xy, heading]), [goal.x, goal.y, goal.yaw]])
        via = np.empty((0, 2))
        if via_sep > 0.0:
            marks = np.arange(s0 + via_sep, self._arc[end] - via_sep / 2.0, via_sep)
            via = np.column_stack([np.interp(marks, self._arc, self._path.xy[:, i]) for i in range(2)])
        return LocalPlan(waypoints, goal, final, via)

    def _goal_at(self, index: int) -> Pose2D:
        """The local goal at a resampled path point: heading along the path (teb's
        ``global_plan_overwrite_orientation``) or that of the nearest pose of the original path."""
        x, y, heading = self._path.poses[index]
        if not self._overwrite:
            nearest = int(np.argmin(np.hypot(*(self._source.xy - [x, y]).T)))
            heading = self._source.poses[nearest, 2]
        return Pose2D(float(x), float(y), float(heading))

    def distance_to_goal(self, position: Pose2D) -> float:
        return math.hypot(position.x - self.goal.x, position.y - self.goal.y)
