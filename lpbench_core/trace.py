"""The record of one trial: columnar arrays of ground truth, per-cycle planner data, and every plan.

``samples`` are taken at the recorder's fixed rate from the simulator's ground truth (see
:class:`~lpbench_core.observation.GroundTruth`); ``cycles`` once per control cycle. Times are sim time (s)
since the simulator was loaded; positions are in ``map`` (m).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .geometry import FloatArray, Path, Pose2D, Twist
from .observation import GroundTruth
from .outcome import Outcome, TrialOutcome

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

CYCLE_COLUMNS = ("t", "compute_s", "cmd_vx", "cmd_wz")
"""Cycle columns: time (s), planner compute time (s, perf_counter), commanded twist (m/s, rad/s). A planner's
``diagnostics()`` add more columns, prefixed ``planner.``."""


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

    def __init__(self) -> None:
        self._samples: list[tuple[float, ...]] = []
        self._cycles: list[tuple[float, float, float, float]] = []
        self._diagnostics: list[Mapping[str, float]] = []
        self.plans: list[PlanRecord] = []

    def sample(self, gt: GroundTruth) -> None:
        p, v, a, e = gt.pose, gt.twist, gt.ee_actual, gt.ee_expected
        self._samples.append(
            (gt.t, p.x, p.y, p.yaw, v.vx, v.wz, a[0], a[1], a[2], e[0], e[1], e[2], gt.clearance, float(bool(gt.contact)))
        )

    def cycle(self, t: float, compute_s: float, cmd: Twist, diagnostics: Mapping[str, float]) -> None:
        self._cycles.append((t, compute_s, cmd.vx, cmd.wz))
        self._diagnostics.append(diagnostics)

    def plan(self, record: PlanRecord) -> None:
        self.plans.append(record)

    def freeze(self, *, start: Pose2D, goal: Pose2D, outcome: TrialOutcome, t_goal_received: float, t_end: float,
               wall_time_s: float, meta: dict[str, object] | None = None) -> Trace:
        samples = _columns(self._samples, SAMPLE_COLUMNS)
        cycles = _columns(self._cycles, CYCLE_COLUMNS)
        keys = sorted({k for d in self._diagnostics for k in d})
        for key in keys:
            cycles[f"planner.{key}"] = np.array([float(d.get(key, np.nan)) for d in self._diagnostics])
        return Trace(samples, cycles, list(self.plans), start, goal, outcome, t_goal_received, t_end, wall_time_s,
                     dict(meta or {}))


def _columns(rows: list[tuple[float, ...]], names: tuple[str, ...]) -> dict[str, FloatArray]:
    array = np.array(rows, dtype=float).reshape(-1, len(names))
    return {name: array[:, k].copy() for k, name in enumerate(names)}
