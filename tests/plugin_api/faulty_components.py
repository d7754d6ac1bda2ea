"""Components whose code raises, for testing that a fault ends the trial (outcome ``error``, with where it
was raised) and never the process. Load with ``--plugin tests.plugin_api.faulty_components``."""

from __future__ import annotations

from lpbench_core.components import LocalPlannerComponent, MetricComponent, MetricValue, SimulatorComponent
from lpbench_core.geometry import Twist
from lpbench_core.hookspecs import hookimpl


def refuse_to_build(params, robot):
    raise RuntimeError("cannot build")


class DividesByZero:
    """Accepts a plan, then divides by zero in its first ``compute``."""

    def __init__(self, params, robot) -> None:
        self.speed = params["speed"]

    def set_plan(self, path, goal, known_map) -> None:
        self.goal = goal

    def compute(self, obs) -> Twist:
        return Twist(self.speed / 0.0, 0.0)

    def diagnostics(self):
        return {}


def unbuildable_metric(params):
    raise ValueError("no such table")


@hookimpl
def lpbench_local_planners() -> list[LocalPlannerComponent]:
    return [
        LocalPlannerComponent("factory_raises", refuse_to_build, "its factory raises"),
        LocalPlannerComponent("compute_raises", DividesByZero, "its compute raises", {"speed": 0.3}),
        LocalPlannerComponent("code_missing", refuse_to_build, "its code is not installed",
                              module="lpbench_faulty.not_installed"),
    ]


@hookimpl
def lpbench_metrics() -> list[MetricComponent]:
    return [MetricComponent("unbuildable", unbuildable_metric, "its factory raises",
                            values=(MetricValue("unbuildable_value", "m", "lower"),))]


class FailsToLoad:
    """A simulator whose ``load`` raises."""

    time = 0.0

    def __init__(self, params) -> None:
        self.closed = False

    def load(self, world, robot, start, seed) -> None:
        raise OSError("no display")

    def close(self) -> None:
        self.closed = True


@hookimpl
def lpbench_simulators() -> list[SimulatorComponent]:
    return [SimulatorComponent("load_raises", FailsToLoad, "its load raises")]
