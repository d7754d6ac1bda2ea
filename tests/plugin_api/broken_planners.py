"""A plugin of deliberately broken local planners, for testing that the conformance checks catch them.

It imports only lpbench_core, so the slow test can also package this file on its own as a distribution.
"""

from __future__ import annotations

import math
import time

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.geometry import Twist
from lpbench_core.hookspecs import hookimpl


class BrokenPlanner:
    """Follows nothing; each subclass breaks the contract in its own way."""

    def __init__(self, params, robot) -> None:
        self.params = params

    def set_plan(self, path, goal, known_map) -> None:
        self.goal = goal

    def compute(self, obs):
        return Twist(0.2, 0.0)

    def diagnostics(self):
        return {}


class Reckless(BrokenPlanner):
    """Commands 3 m/s and 4 rad/s (beyond the MiR100's 1.0 m/s and 1.5 rad/s) and reports words, not numbers."""

    def compute(self, obs):
        return Twist(3.0, 4.0)

    def diagnostics(self):
        return {"mode": "flat out"}


class TupleCommand(BrokenPlanner):
    """Returns a plain (vx, wz) tuple instead of a Twist."""

    def compute(self, obs):
        return (0.5, 0.0)


class NanCommand(BrokenPlanner):
    """Returns a Twist with a NaN speed."""

    def compute(self, obs):
        return Twist(math.nan, 0.0)


SLEEP_S = 0.1
"""Wall seconds each of :class:`Sleepy`'s calls takes at least."""


class Sleepy(BrokenPlanner):
    """Commands what it should, after sleeping :data:`SLEEP_S` in every call."""

    def compute(self, obs):
        time.sleep(SLEEP_S)
        return super().compute(obs)


@hookimpl
def lpbench_local_planners() -> list[LocalPlannerComponent]:
    return [
        LocalPlannerComponent("reckless", Reckless, description="", defaults={}),
        LocalPlannerComponent("tuple_command", TupleCommand, "returns a tuple", {}),
        LocalPlannerComponent("nan_command", NanCommand, "returns NaN", {}),
        LocalPlannerComponent("sleepy", Sleepy, "sleeps in every call", {}),
    ]
