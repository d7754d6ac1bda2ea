"""Optimisation objectives: what the optimising planners and the path simplifier minimise.

- ``path_length``: length of the path in the state space's metric (m; SE(2) adds 0.5 m per radian turned).
- ``path_length_clearance``: that length plus ``clearance_weight`` times the integral of 1 / clearance
  along the path, so each metre driven at clearance ``c`` (m) costs ``1 + clearance_weight / c`` metres.
  This is the balanced length-and-clearance objective of OMPL's optimal-planning tutorial. OMPL's path
  simplifier shortens paths whatever the objective, so set ``simplify: false`` to keep the clearance won.
"""

from __future__ import annotations

from typing import Callable

from ompl import base as ob

OBJECTIVES = ("path_length", "path_length_clearance")
MIN_CLEARANCE = 1e-3
"""Clearance (m) below which the cost rate stops growing, so touching states keep a finite cost."""


class InverseClearanceObjective(ob.OptimizationObjective):
    """The integral of 1 / clearance (1/m) over a motion, by the trapezoidal rule on its end states."""

    def __init__(self, si: ob.SpaceInformation, clearance: Callable[[ob.State], float]) -> None:
        super().__init__(si)
        self._si = si
        self._clearance = clearance

    def stateCost(self, state: ob.State) -> ob.Cost:
        return ob.Cost(1.0 / max(self._clearance(state), MIN_CLEARANCE))

    def motionCost(self, s1: ob.State, s2: ob.State) -> ob.Cost:
        rate = 0.5 * (self.stateCost(s1).value() + self.stateCost(s2).value())
        return ob.Cost(rate * self._si.distance(s1, s2))


def make_objective(
    name: str, si: ob.SpaceInformation, clearance: Callable[[ob.State], float], clearance_weight: float
) -> ob.OptimizationObjective:
    """The objective called ``name`` (one of :data:`OBJECTIVES`) on the space ``si``."""
    length = ob.PathLengthOptimizationObjective(si)
    if name == "path_length":
        return length
    combined = ob.MultiOptimizationObjective(si)
    combined.addObjective(length, 1.0)
    combined.addObjective(InverseClearanceObjective(si, clearance), clearance_weight)
    return combined
