"""How teb chooses among bands in several homotopy classes: each band's selection cost, which bands are
detours to drop, and which band the command comes from.

Bands are in ``map`` (m, rad, s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import wrap_angle

from .band import Band
from .config import TebConfig
from .problem import Solution


@dataclass(frozen=True)
class SelectionRule:
    """teb's ``selection_*`` settings: the factors on the obstacle and via-point terms of a band's cost,
    whether the band's duration replaces its time term, and the factors that favour the band followed
    last cycle (``selection_cost_hysteresis``) and the band in the global plan's class
    (``selection_prefer_initial_plan``)."""

    obstacle_scale: float
    via_scale: float
    alternative_time: bool
    hysteresis: float
    prefer_initial: float

    @classmethod
    def from_config(cls, config: TebConfig) -> SelectionRule:
        return cls(
            obstacle_scale=float(config["selection_obst_cost_scale"]),
            via_scale=float(config["selection_viapoint_cost_scale"]),
            alternative_time=bool(config["selection_alternative_time_cost"]),
            hysteresis=float(config["selection_cost_hysteresis"]),
            prefer_initial=float(config["selection_prefer_initial_plan"]),
        )

    def cost(self, solution: Solution) -> float:
        """The band's cost as teb weighs it when choosing (teb's ``computeCurrentCost``): the objective
        with its obstacle and via-point terms scaled and, with ``alternative_time``, the band's duration
        (s) in place of its time term."""
        terms = solution.terms
        if terms is None:
            raise ValueError("a band is chosen by its cost terms: solve it with_terms")
        cost = solution.cost + (self.obstacle_scale - 1.0) * terms.obstacles + (self.via_scale - 1.0) * terms.via
        if self.alternative_time:
            cost += solution.band.duration - terms.time
        return cost

    def choose(self, costs: list[float], last_best: int | None, initial: int | None) -> int:
        """The index of the cheapest band: the cost of the band followed last cycle (``last_best``) times
        ``hysteresis``, that of the band in the global plan's class (``initial``, when it is not the last
        best) times ``prefer_initial``; the first of equals."""
        weighed = list(costs)
        if initial is not None and initial != last_best:
            weighed[initial] *= self.prefer_initial
        if last_best is not None:
            weighed[last_best] *= self.hysteresis
        return int(np.argmin(weighed))


def start_heading(band: Band, length: float) -> float | None:
    """The direction (rad) from the band's start to its first pose more than ``length`` (m) from it; ``None``
    when no pose is that far (teb then cannot tell where the band leaves to)."""
    offsets = band.poses[1:, :2] - band.poses[0, :2]
    beyond = np.flatnonzero(np.hypot(offsets[:, 0], offsets[:, 1]) > length)
    if len(beyond) == 0:
        return None
    dx, dy = offsets[beyond[0]]
    return math.atan2(dy, dx)


def is_detour(band: Band, best_heading: float, best_duration: float, length: float, tolerance: float,
              max_ratio: float) -> bool:
    """Whether ``band`` is a detour teb drops beside the best band, which leaves its start heading
    ``best_heading`` (rad, :func:`start_heading` over ``length`` m) and takes ``best_duration`` (s): it
    leaves in a direction more than ``tolerance`` (rad) off that (a band too short to tell counts as a
    detour) or takes more than ``max_ratio`` times that duration (at least 1 s)."""
    heading = start_heading(band, length)
    if heading is None or abs(float(wrap_angle(heading - best_heading))) > tolerance:
        return True
    return band.duration / max(best_duration, 1.0) > max_ratio
