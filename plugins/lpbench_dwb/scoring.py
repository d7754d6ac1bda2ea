"""Choosing the rollout to drive (nav2's DWBLocalPlanner::coreScoringAlgorithm).

Total cost = sum over critics of ``weight * score``, added up in the order of the ``critics`` list as nav2
accumulates it (so totals equal in exact arithmetic compare as nav2's do); a rollout any critic rejects is
discarded. The lowest total wins; among equal totals the earliest sample in the sampler's order (nav2
replaces its best only on a strictly lower total), i.e. the lowest vx, then vy, then wz. Critics with
weight 0 are skipped altogether. With short-circuit evaluation, deferred (expensive) critics are scored
only for rollouts whose cost so far plus the critic's cheap lower bound can still beat the best one
found, which leaves the choice unchanged.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from lpbench_core.errors import PlanningFailed

from .critics import Critic
from .trajectories import Rollouts

CHUNK = 32  # rollouts a deferred critic scores at once


@dataclass(frozen=True)
class Choice:
    """The winning rollout: its index, total cost and each critic's weighted score; how many were sampled
    and how many no critic rejected."""

    index: int
    total: float
    weighted: dict[str, float]
    samples: int
    legal: int


class _Ledger:
    """Scores and rejections gathered while the critics look at the rollouts."""

    def __init__(self, critics: Sequence[Critic], size: int) -> None:
        self.critics = critics
        self.weighted = {c.name: np.zeros(size) for c in critics}
        self.total = np.zeros(size)
        self.illegal = np.zeros(size, dtype=bool)
        self.reasons: list[tuple[int, str, NDArray[np.intp]]] = []

    def add(self, critic: Critic, index: NDArray[np.intp] | slice, rollouts: Rollouts, retotal: bool = True) -> None:
        """Score ``rollouts`` (the ones at ``index``) with ``critic``; with ``retotal`` their totals are summed
        anew (a batch of critics may defer that to its last one: the totals then come out the same)."""
        verdict = critic.score(rollouts)
        self.weighted[critic.name][index] = critic.weight * verdict.scores
        if retotal:
            total = np.zeros_like(self.total[index])
            for weighted in self.weighted.values():  # in list order; a critic not yet scored adds exactly 0
                total += weighted[index]
            self.total[index] = total
        positions = np.arange(len(self.total))[index]
        for reason, mask in verdict.rejected.items():
            self.reject(critic, reason, positions[mask])

    def reject(self, critic: Critic, reason: str, index: NDArray[np.intp]) -> None:
        self.illegal[index] = True
        self.reasons.append((self.critics.index(critic), reason, np.asarray(index)))

    def best(self, considered: NDArray[np.bool_]) -> int | None:
        """The lowest total among the ``considered`` legal rollouts, the earliest on ties (argmin's first)."""
        usable = considered & ~self.illegal
        return int(np.where(usable, self.total, np.inf).argmin()) if usable.any() else None

    def failure(self) -> PlanningFailed:
        """Each rejected rollout is charged to the first critic (in list order) that rejected it."""
        owner = np.full(len(self.total), len(self.critics))
        why = np.empty(len(self.total), dtype=object)
        for rank, reason, index in sorted(self.reasons, key=lambda r: r[0]):
            fresh = index[owner[index] > rank]
            owner[fresh], why[fresh] = rank, reason
        parts = []
        for rank, critic in enumerate(self.critics):
            mine = Counter(why[owner == rank])
            if mine:
                detail = ", ".join(f"{reason} {count}" for reason, count in mine.most_common())
                parts.append(f"{critic.name} rejected {sum(mine.values())} ({detail})")
        return PlanningFailed(f"no legal trajectory: 0 of {len(self.total)} samples legal; " + "; ".join(parts))


def choose(critics: Sequence[Critic], rollouts: Rollouts, short_circuit: bool) -> Choice:
    """The best legal rollout; raises :class:`PlanningFailed` naming what rejected them all."""
    size = len(rollouts)
    ledger = _Ledger(critics, size)
    active = [c for c in critics if c.weight != 0.0]
    deferred = [c for c in active if c.deferred]
    upfront = [c for c in active if not c.deferred]
    for rank, critic in enumerate(upfront):
        ledger.add(critic, slice(None), rollouts, retotal=rank == len(upfront) - 1)
    scored = np.ones(size, dtype=bool)
    if deferred:
        scored[:] = False
        bound = ledger.total + sum(c.weight * c.lower_bound(rollouts) for c in deferred)
        order = np.lexsort((np.arange(size), bound))
        order = order[~ledger.illegal[order]]
        pointer = 0
        while True:
            while pointer < len(order):
                best = ledger.best(scored)
                head = order[pointer]
                if short_circuit and best is not None and (bound[head], head) > (ledger.total[best], best):
                    break
                chunk = order[pointer : pointer + (CHUNK if short_circuit else len(order))]
                pointer += len(chunk)
                chunk = chunk[~ledger.illegal[chunk]]
                subset = rollouts.take(chunk)
                for critic in deferred:
                    ledger.add(critic, chunk, subset)
                scored[chunk] = True
            candidates = [ledger.best(scored)] if short_circuit else list(np.flatnonzero(scored & ~ledger.illegal))
            if candidates == [None]:
                break
            for index in candidates:
                for critic in deferred:
                    reason = critic.confirm(rollouts, int(index))
                    if reason is not None:
                        ledger.reject(critic, reason, np.array([index]))
                        break
            if not short_circuit or ledger.best(scored) == candidates[0]:
                break
    best = ledger.best(scored)
    if best is None:
        raise ledger.failure()
    return Choice(
        index=best,
        total=float(ledger.total[best]),
        weighted={name: float(w[best]) for name, w in ledger.weighted.items()},
        samples=size,
        legal=int(size - ledger.illegal.sum()),
    )
