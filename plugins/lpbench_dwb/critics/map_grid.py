"""Map-grid critics: distances (in cells) over the local costmap to the plan or to the local goal.

As nav2's MapGridCritic, a grid holds for every cell the Manhattan distance (cells) to the nearest target
cell (what nav2's brushfire from the targets over 4-neighbours, ranked by Manhattan distance, yields
exactly), a rollout is scored by the grid under its poses (``aggregation_type``: ``last``, ``sum`` or
``product``), and the weight is ``resolution * 0.5 * scale``. The align variants score a point
``forward_point_distance`` (m) ahead of each pose, so they reward heading along the path or at the goal.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from scipy.ndimage import distance_transform_cdt

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Footprint

from lpbench_core.costmap import NO_INFORMATION, LocalCostmap
from ..plan import densify
from ..trajectories import Rollouts
from .base import Critic, Frame, Verdict
from .obstacles import OFF_GRID

AGGREGATIONS = ("last", "sum", "product")
UNREACHABLE = "Trajectory Hits Unreachable Area."


def _plan_cells(costmap: LocalCostmap, xy: FloatArray) -> tuple[np.ndarray, np.ndarray]:
    """Cells of the first unbroken run of (P, 2) path points that lie on known cells of the costmap."""
    i, j, inside = costmap.cells(xy)
    on_map = inside & (costmap.costs[i, j] != NO_INFORMATION)
    if not on_map.any():
        return i[:0], j[:0]
    start = int(on_map.argmax())
    off = np.flatnonzero(~on_map[start:])
    stop = start + int(off[0]) if len(off) else len(xy)
    return i[start:stop], j[start:stop]


def _manhattan_to_nearest(shape: tuple[int, int], rows: np.ndarray, cols: np.ndarray) -> FloatArray:
    """For every cell, the least |di| + |dj| to any of the target cells (whole numbers, exact)."""
    if len(rows) == 1:  # one target (the goal critics'): in closed form, 5x faster than the transform
        rows_off, cols_off = (np.abs(np.arange(size, dtype=float) - at) for size, at in zip(shape, (rows[0], cols[0])))
        return np.add.outer(rows_off, cols_off)
    others = np.ones(shape, dtype=bool)
    others[rows, cols] = False
    return distance_transform_cdt(others, metric="taxicab").astype(float)


class MapGridCritic(Critic):
    """Shared scoring of the grid critics. ``stop_on_failure`` critics check every pose (off the grid or
    on an unreachable cell is illegal); the others score only what their aggregation needs."""

    stop_on_failure = True
    forward_point_distance = 0.0

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.aggregation = str(params[f"{name}.aggregation_type"]).lower()
        if self.aggregation not in AGGREGATIONS:
            raise UserError(
                f"dwb: {name}.aggregation_type must be one of {', '.join(AGGREGATIONS)}, not {self.aggregation!r}"
            )
        self.resolution = float(params["local_costmap.resolution"])
        self._grid: FloatArray = np.empty((0, 0))
        self._reachable = False
        self._costmap: LocalCostmap | None = None
        self._frame: Frame | None = None

    @property
    def weight(self) -> float:
        return self.resolution * 0.5 * self.scale

    def targets(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns of the cells this critic measures distance to."""
        raise NotImplementedError

    def grid(self, frame: Frame) -> FloatArray | None:
        """Distances (cells) to the targets, or None without any target on the costmap."""
        rows, cols = self.targets(frame)
        return _manhattan_to_nearest(frame.costmap.shape, rows, cols) if len(rows) else None

    def prepare(self, frame: Frame) -> None:
        self._costmap, self._frame = frame.costmap, frame
        grid = self.grid(frame)
        self._reachable = grid is not None
        # nav2 scores cells no target reaches with one more than the number of cells
        self._grid = grid if grid is not None else np.full(frame.costmap.shape, frame.costmap.costs.size + 1.0)

    def score(self, rollouts: Rollouts) -> Verdict:
        if self.aggregation == "last":
            values, inside = self._values(rollouts, last=True)
            scores = values
        else:
            values, inside = self._values(rollouts, last=False)
            valid = rollouts.valid
            inside = (inside | ~valid).all(axis=1)
            scores = (
                np.where(valid, values, 0.0).sum(axis=1)
                if self.aggregation == "sum"
                else np.where(valid, values, 1.0).prod(axis=1)
            )
        if not self.stop_on_failure:
            return Verdict(scores, {OFF_GRID: ~inside})
        if self._reachable:
            return Verdict(scores, {OFF_GRID: ~self._costmap.contains(rollouts.extent)})
        # no target: every pose, the robot's own first, lies on an unreachable cell
        return Verdict(scores, {UNREACHABLE: np.ones(len(rollouts), dtype=bool)})

    def _values(self, rollouts: Rollouts, last: bool) -> tuple[FloatArray, np.ndarray]:
        """Grid values under the points ``forward_point_distance`` ahead of the rollouts' last (or all) poses,
        and which are on it. The cells are found once per cycle for the critics looking as far ahead."""
        distance, costmap = self.forward_point_distance, self._costmap
        poses = "last" if last else "all"
        key = f"cells {distance!r} m ahead of the {poses} poses of rollouts {id(rollouts)}"
        # the memo holds on to the rollouts, so that no other object takes their id this cycle
        _, (i, j, inside) = self._frame.shared(
            key, lambda: (rollouts, costmap.cells(_ahead(rollouts.last if last else rollouts.poses, distance)))
        )
        return self._grid[i, j], inside


def _ahead(poses: FloatArray, distance: float) -> FloatArray:
    """(..., 2) points ``distance`` m ahead of (..., 3) poses (map)."""
    heading = poses[..., 2]
    return poses[..., :2] + distance * np.stack([np.cos(heading), np.sin(heading)], axis=-1)


def _path_cells(frame: Frame) -> tuple[np.ndarray, np.ndarray]:
    """Cells of the densified local plan on the costmap, computed once per cycle for all grid critics."""
    costmap = frame.costmap
    return frame.shared("path_cells", lambda: _plan_cells(costmap, densify(frame.plan[:, :2], costmap.resolution)))


class PathDistCritic(MapGridCritic):
    """Distance from the rollout's end to the nearest cell of the local plan."""

    def targets(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        return _path_cells(frame)

    def grid(self, frame: Frame) -> FloatArray | None:
        return frame.shared("path_grid", lambda: MapGridCritic.grid(self, frame))


class PathAlignCritic(PathDistCritic):
    """PathDist for a point ``forward_point_distance`` ahead of the rollout's end; off within that
    distance of the goal, where keeping the nose on the path would destabilise the final approach."""

    stop_on_failure = False

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.forward_point_distance = float(params[f"{name}.forward_point_distance"])
        self._near_goal = False

    @property
    def weight(self) -> float:
        return 0.0 if self._near_goal else super().weight

    def prepare(self, frame: Frame) -> None:
        self._near_goal = frame.pose.distance_to(frame.goal) <= self.forward_point_distance
        if not self._near_goal:
            super().prepare(frame)


def _last_plan_cell(frame: Frame, xy: FloatArray) -> tuple[np.ndarray, np.ndarray]:
    rows, cols = _plan_cells(frame.costmap, densify(xy, frame.costmap.resolution))
    return rows[-1:], cols[-1:]


class GoalDistCritic(MapGridCritic):
    """Distance from the rollout's end to the local goal: the last plan cell inside the costmap."""

    def targets(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        rows, cols = _path_cells(frame)
        return rows[-1:], cols[-1:]


class GoalAlignCritic(GoalDistCritic):
    """GoalDist for a point ``forward_point_distance`` ahead of the rollout's end, towards a local goal
    pushed the same distance beyond the plan's end (away from the robot), so the nose points at the goal."""

    stop_on_failure = False

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.forward_point_distance = float(params[f"{name}.forward_point_distance"])

    def targets(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        bearing = math.atan2(frame.goal.y - frame.pose.y, frame.goal.x - frame.pose.x)
        xy = frame.plan[:, :2].copy()
        xy[-1] += self.forward_point_distance * np.array([math.cos(bearing), math.sin(bearing)])
        return _last_plan_cell(frame, xy)
