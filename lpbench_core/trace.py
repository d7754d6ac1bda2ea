"""The record of one trial: columnar arrays of ground truth, per-cycle planner data, every plan, and
what the robot saw and planned locally at a reduced rate.

``samples`` are taken at the recorder's fixed rate from the simulator's ground truth (see
:class:`~lpbench_core.observation.GroundTruth`); ``cycles`` once per control cycle; ``scans`` and
``local_plans`` at the run's ``trace_rate`` (see :class:`~lpbench_core.scenario.RunSettings`). Times are
sim time (s) since the simulator was loaded; positions are in ``map`` (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .geometry import FloatArray, Path, Pose2D, Twist
from .observation import GroundTruth, LaserScan, Observation
from .outcome import Outcome, TrialOutcome
from .people import PeopleState, PeopleTracks

SAMPLE_COLUMNS = (
    "t",
    "x",
    "y",
    "yaw",
    "vx",
    "wz",
    "ee_actual_x",
    "ee_actual_y",
    "ee_actual_z",
    "ee_expected_x",
    "ee_expected_y",
    "ee_expected_z",
    "clearance",
    "contact",
)
"""Sample columns: time (s), base pose (m, rad), base twist (m/s, rad/s), EE positions (m), clearance (m),
contact (1.0 while touching anything but the floor)."""
_CLEARANCE = SAMPLE_COLUMNS.index("clearance")

CYCLE_COLUMNS = ("t", "compute_s", "cmd_vx", "cmd_wz", "pose_x", "pose_y", "pose_yaw", "odom_x", "odom_y",
                 "odom_yaw", "odom_vx", "odom_wz")
"""Cycle columns: time (s), planner compute time (s, perf_counter), commanded twist (m/s, rad/s), and what
the planner was given: the localised pose (``map``; m, rad), the odometry pose (``odom``) and twist
(``base_link``; m/s, rad/s). The given columns are NaN in the cycles the runner drove itself (the
recoveries). A planner's ``diagnostics()`` add more columns, prefixed ``planner.``."""


@dataclass(frozen=True)
class ScanSeries:
    """One laser's scans at the trace rate: ``ranges[i]`` (m, float32; ``inf`` where there was no return)
    was taken at ``t[i]`` (s) by a scanner at ``mount`` in ``base_link``, beam ``k`` at angle
    ``angle_min + k * angle_increment`` (rad) in the scanner's frame, as ``sensor_msgs/LaserScan``."""

    name: str
    mount: Pose2D
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    t: FloatArray
    ranges: NDArray[np.float32]

    def geometry(self) -> dict[str, object]:
        """Everything but the arrays, as JSON-ready values."""
        return {"name": self.name, "mount": [self.mount.x, self.mount.y, self.mount.yaw],
                "angle_min": self.angle_min, "angle_increment": self.angle_increment,
                "range_min": self.range_min, "range_max": self.range_max}


@dataclass(frozen=True)
class LocalPlans:
    """The local planner's plan at the trace rate (DWB's chosen rollout, TEB's band): plan ``i``, current at
    ``t[i]`` (s), is ``poses[offsets[i]:offsets[i + 1]]``, (x, y, yaw) in ``map`` (m, rad). A cycle whose
    planner offered no plan has an empty one."""

    t: FloatArray
    offsets: NDArray[np.int64]
    poses: FloatArray

    @classmethod
    def empty(cls) -> LocalPlans:
        return cls(np.empty(0), np.zeros(1, dtype=np.int64), np.empty((0, 3)))

    @classmethod
    def from_plans(cls, times: Sequence[float], plans: Sequence[FloatArray]) -> LocalPlans:
        counts = [len(p) for p in plans]
        poses = np.vstack(plans) if plans else np.empty((0, 3))
        return cls(np.asarray(times, dtype=float), np.concatenate([[0], np.cumsum(counts, dtype=np.int64)]), poses)

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, i: int) -> FloatArray:
        """Plan ``i``: (K, 3) poses in ``map``."""
        return self.poses[self.offsets[i]:self.offsets[i + 1]]


@dataclass(frozen=True)
class PlanRecord:
    """A global plan: when it was made (sim s), how long it took (wall s) and why."""

    t: float
    path: Path
    planning_time_s: float
    reason: str


@dataclass
class Trace:
    """Everything recorded in one trial. Metrics read this and nothing else."""

    samples: dict[str, FloatArray]
    cycles: dict[str, FloatArray]
    plans: list[PlanRecord]
    start: Pose2D
    goal: Pose2D
    outcome: TrialOutcome
    t_goal_received: float
    t_end: float
    wall_time_s: float = 0.0
    meta: dict[str, object] = field(default_factory=dict)
    scans: tuple[ScanSeries, ...] = ()
    local_plans: LocalPlans = field(default_factory=LocalPlans.empty)
    people: PeopleTracks = field(default_factory=PeopleTracks.empty)

    def __len__(self) -> int:
        return len(self.samples["t"])

    @property
    def t(self) -> FloatArray:
        return self.samples["t"]

    @property
    def xy(self) -> FloatArray:
        """Base positions (N, 2) in ``map``."""
        return np.column_stack([self.samples["x"], self.samples["y"]])

    @property
    def ee_actual(self) -> FloatArray:
        return np.column_stack([self.samples[f"ee_actual_{a}"] for a in "xyz"])

    @property
    def ee_expected(self) -> FloatArray:
        return np.column_stack([self.samples[f"ee_expected_{a}"] for a in "xyz"])

    @property
    def global_path(self) -> Path | None:
        """The first plan, the one the trial set out to follow (``None`` when planning failed)."""
        return self.plans[0].path if self.plans else None

    @property
    def succeeded(self) -> bool:
        return self.outcome.outcome is Outcome.SUCCEEDED

    @property
    def sim_time_s(self) -> float:
        return self.t_end - self.t_goal_received


class TraceRecorder:
    """Collects samples and cycles during a trial and freezes them into a :class:`Trace`."""

    def __init__(self, laser_names: Sequence[str] = ()) -> None:
        self._samples: list[tuple[float, ...]] = []
        self._cycles: list[tuple[float, ...]] = []
        self._diagnostics: list[Mapping[str, float]] = []
        self.plans: list[PlanRecord] = []
        self._laser_names = tuple(laser_names)
        self._view_times: list[float] = []
        self._scans: list[tuple[LaserScan, ...]] = []
        self._local_plans: list[FloatArray] = []
        self._people: list[PeopleState] = []
        self._people_t: list[float] = []

    def sample(self, gt: GroundTruth) -> None:
        p, v, a, e = gt.pose, gt.twist, gt.ee_actual, gt.ee_expected
        self._samples.append(
            (gt.t, p.x, p.y, p.yaw, v.vx, v.wz, a[0], a[1], a[2], e[0], e[1], e[2], gt.clearance, float(bool(gt.contact)))
        )
        if gt.people is not None:
            self._people.append(gt.people)
            self._people_t.append(gt.t)

    def fill_clearances(self, clearances: Callable[[FloatArray, FloatArray], FloatArray]) -> None:
        """Give the samples recorded with a NaN clearance theirs from ``clearances(t, poses)``: their times
        (S,) s and base poses (S, 3: x, y, yaw in ``map``) in, (S,) m out, all in one call."""
        missing = [k for k, row in enumerate(self._samples) if math.isnan(row[_CLEARANCE])]
        if not missing:
            return
        rows = np.array([self._samples[k][:4] for k in missing])
        values = np.asarray(clearances(rows[:, 0], rows[:, 1:]), dtype=float)
        if values.shape != (len(missing),):
            raise ValueError(f"clearances() gave {values.shape} values for {len(missing)} samples")
        for k, value in zip(missing, values.tolist()):
            row = self._samples[k]
            self._samples[k] = (*row[:_CLEARANCE], value, *row[_CLEARANCE + 1 :])

    def cycle(self, t: float, compute_s: float, cmd: Twist, diagnostics: Mapping[str, float],
              obs: Observation | None = None) -> None:
        """A control cycle: its command, and the observation the planner was given (``None`` when the runner
        drove the cycle itself)."""
        if obs is None:
            given: tuple[float, ...] = (np.nan,) * 8
        else:
            p, o, v = obs.pose, obs.odom_pose, obs.velocity
            given = (p.x, p.y, p.yaw, o.x, o.y, o.yaw, v.vx, v.wz)
        self._cycles.append((t, compute_s, cmd.vx, cmd.wz, *given))
        self._diagnostics.append(diagnostics)

    def view(self, obs: Observation, local_plan: FloatArray | None) -> None:
        """What the robot saw (``obs``'s scans) and planned locally ((K, 3) poses in ``map``, kept as a copy,
        or ``None``)."""
        self._view_times.append(obs.t)
        self._scans.append(obs.scans)
        self._local_plans.append(np.empty((0, 3)) if local_plan is None else np.array(local_plan, dtype=float))

    def plan(self, record: PlanRecord) -> None:
        self.plans.append(record)

    def freeze(self, *, start: Pose2D, goal: Pose2D, outcome: TrialOutcome, t_goal_received: float, t_end: float,
               wall_time_s: float, meta: dict[str, object] | None = None) -> Trace:
        samples = _columns(self._samples, SAMPLE_COLUMNS)
        cycles = _columns(self._cycles, CYCLE_COLUMNS)
        keys = sorted({k for d in self._diagnostics for k in d})
        for key in keys:
            cycles[f"planner.{key}"] = np.array([float(d.get(key, np.nan)) for d in self._diagnostics])
        people = PeopleTracks.from_states(self._people_t, self._people)
        return Trace(samples, cycles, list(self.plans), start, goal, outcome, t_goal_received, t_end, wall_time_s,
                     dict(meta or {}), self._scan_series(), LocalPlans.from_plans(self._view_times, self._local_plans),
                     people)

    def _scan_series(self) -> tuple[ScanSeries, ...]:
        """One series per laser of the first view (a laser missing from a later view ends the series)."""
        if not self._scans:
            return ()
        series = []
        for k, first in enumerate(self._scans[0]):
            taken = [(t, scans[k].ranges) for t, scans in zip(self._view_times, self._scans) if len(scans) > k]
            name = self._laser_names[k] if k < len(self._laser_names) else f"laser{k}"
            series.append(ScanSeries(name, first.mount, first.angle_min, first.angle_increment, first.range_min,
                                     first.range_max, np.array([t for t, _ in taken]),
                                     np.array([r for _, r in taken], dtype=np.float32)))
        return tuple(series)


def _columns(rows: list[tuple[float, ...]], names: tuple[str, ...]) -> dict[str, FloatArray]:
    array = np.array(rows, dtype=float).reshape(-1, len(names))
    return {name: array[:, k].copy() for k, name in enumerate(names)}
