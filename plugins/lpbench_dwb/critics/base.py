"""What every trajectory critic shares: the cycle it scores in, its verdict, its weight (nav2's TrajectoryCritic).

A critic scores rollouts (lower is better) and may find some illegal; the planner adds ``weight * score``
over the critics and drives the cheapest legal rollout.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np
from numpy.typing import NDArray

from lpbench_core.geometry import FloatArray, Footprint, Pose2D, Twist
from lpbench_core.maps import KnownMap

from lpbench_core.costmap import LocalCostmap
from ..trajectories import Rollouts

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class Frame:
    """One control cycle as the critics see it: time (s), the robot's pose in ``map`` and twist in
    ``base_link``, the goal, the local part of the global plan (K, 3, map), the local costmap, the known
    map and the scan points (N, 2, map). ``memo`` holds what several critics derive from the same inputs
    (e.g. the path distance grid)."""

    t: float
    pose: Pose2D
    velocity: Twist
    goal: Pose2D
    plan: FloatArray
    costmap: LocalCostmap
    known_map: KnownMap
    scan: FloatArray
    memo: dict[str, Any] = field(default_factory=dict)

    def shared(self, key: str, make: Callable[[], Any]) -> Any:
        """``make()`` computed once per cycle under ``key``."""
        if key not in self.memo:
            self.memo[key] = make()
        return self.memo[key]


@dataclass(frozen=True)
class Verdict:
    """Raw scores (S,) of the rollouts a critic was shown, and the ones it rejects, by reason."""

    scores: FloatArray
    rejected: dict[str, BoolArray] = field(default_factory=dict)


def first_failures(failures: Mapping[str, BoolArray]) -> dict[str, BoolArray]:
    """Per-rollout reasons from per-pose failure masks (S, N) each: a rollout is rejected for the reason
    that fails at its earliest pose, as a critic that stops at the first bad pose reports it."""
    reasons = list(failures)
    if not reasons:
        return {}
    stacked = np.stack([failures[r] for r in reasons])  # (R, S, N)
    failing = stacked.any(axis=0)
    first_pose = np.where(failing.any(axis=1), failing.argmax(axis=1), 0)
    at_first = stacked[:, np.arange(stacked.shape[1]), first_pose]  # (R, S)
    winner = at_first.argmax(axis=0)
    return {r: failing.any(axis=1) & (winner == k) for k, r in enumerate(reasons)}


class Critic:
    """Base class. ``name`` is the critic's entry in the ``critics`` list; its parameters are
    ``<name>.<parameter>``. A ``deferred`` critic is expensive: the planner scores it only for rollouts
    that can still win (short-circuit evaluation) and asks :meth:`confirm` before driving one."""

    deferred = False

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        self.name = name
        self.scale = float(params[f"{name}.scale"])

    @property
    def weight(self) -> float:
        """The factor on this critic's raw score this cycle (nav2's getScale); 0 switches it off."""
        return self.scale

    def reset(self) -> None:
        """Forget any state; called with every new global plan."""

    def prepare(self, frame: Frame) -> None:
        """Precompute what scoring this cycle needs."""

    def score(self, rollouts: Rollouts) -> Verdict:
        raise NotImplementedError

    def lower_bound(self, rollouts: Rollouts) -> FloatArray:
        """For a deferred critic: a cheap floor (S,) under the raw scores :meth:`score` would give."""
        return np.zeros(len(rollouts))

    def confirm(self, rollouts: Rollouts, index: int) -> str | None:
        """An exact check of one rollout before it is driven: the reason it is illegal, or None."""
        return None

    def debrief(self, frame: Frame, command: Twist) -> None:
        """Learn from the command sent this cycle (stateful critics)."""
