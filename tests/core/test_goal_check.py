"""The runner's goal checker judges the heading too: a robot at the goal's position facing the wrong way has
not arrived, whatever its planner thinks."""

from __future__ import annotations

import math

import pytest

from lpbench_core.components import LocalPlannerComponent, WorldComponent
from lpbench_core.geometry import Twist, wrap_angle
from lpbench_core.hookspecs import hookimpl
from lpbench_core.outcome import Outcome
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario
from lpbench_core.trace import Trace
from lpbench_core.worlds import parse_world

from .fakes import FAKE

GOAL_YAW = math.pi / 2
TURN_RATE = 1.0
"""rad/s the planner turns at once it stands on the goal: 0.05 rad per 0.05 s control cycle."""

SIDEWAYS = parse_world({
    "name": "sideways",
    "bounds": [-2, -3, 6, 3],
    "obstacles": [{"id": "post", "center": [1.5, 2.5], "size": [0.2, 0.2, 1.0]}],
    "tasks": [{"name": "main", "start": [0, 0, 0], "goal": [3, 0, GOAL_YAW]}],
})
"""A goal 3 m straight ahead that must be faced to the left."""


class ArriveThenTurn:
    """Drives straight ahead (+x, where the goal lies) until it stands within 5 cm of the goal's position,
    then turns on the spot at :data:`TURN_RATE` (``turn: true``) or stands still (``turn: false``)."""

    def __init__(self, params: dict, robot: object) -> None:
        self.turn = params["turn"]

    def set_plan(self, path, goal, known_map) -> None:
        self.goal = goal

    def compute(self, obs) -> Twist:
        if obs.pose.distance_to(self.goal) > 0.05:
            return Twist(0.5, 0.0)
        return Twist(0.0, TURN_RATE if self.turn else 0.0)

    def diagnostics(self) -> dict[str, float]:
        return {}


class Sideways:
    @staticmethod
    @hookimpl
    def lpbench_local_planners():
        return [LocalPlannerComponent("arrive_then_turn", ArriveThenTurn, "drives to the goal, then turns",
                                      {"turn": True})]

    @staticmethod
    @hookimpl
    def lpbench_worlds():
        return [WorldComponent("sideways", lambda: SIDEWAYS, "a goal to be faced to the left")]


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE, (Sideways, PluginInfo("sideways", "lpbench-test-sideways", "0"))], autoload=False)


def run(registry: Registry, turn: bool, **settings: float) -> Trace:
    sc = Scenario(world="sideways", variant="static", task="main",
                  local_planner=ComponentConfig("arrive_then_turn", {"turn": turn}),
                  global_planner=ComponentConfig("straight"), simulator=ComponentConfig("kinematic"),
                  seed=2, settings=RunSettings(**settings), metrics=())
    return run_trial(sc, registry).trace


def heading_error(trace: Trace) -> float:
    return abs(float(wrap_angle(trace.samples["yaw"][-1] - GOAL_YAW)))


@pytest.mark.parametrize("tolerance", [0.25, 0.5])
def test_the_trial_succeeds_only_once_the_heading_is_within_tolerance(registry, tolerance):
    trace = run(registry, turn=True, yaw_goal_tolerance=tolerance)
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    # Within 0.25 m of the goal from x = 2.75 on, but facing +x; it drives on to x >= 2.95 and turns there,
    # 0.05 rad per cycle (the kinematic simulator localises the heading exactly): the goal checker lets it
    # go at the first whole number of cycles k with pi/2 - 0.05 k <= tolerance.
    cycles = math.ceil((GOAL_YAW - tolerance) / (TURN_RATE * 0.05))
    assert trace.samples["yaw"][-1] == pytest.approx(cycles * TURN_RATE * 0.05, abs=1e-9)
    assert heading_error(trace) <= tolerance
    assert trace.samples["x"][-1] == pytest.approx(2.95, abs=0.03)


def test_standing_on_the_goal_facing_the_wrong_way_is_not_success(registry):
    trace = run(registry, turn=False, stuck_window=1.0)
    assert trace.outcome.outcome is Outcome.STUCK
    assert trace.xy[-1] == pytest.approx([2.95, 0.0], abs=0.03)  # on the goal's position all along
    assert heading_error(trace) == pytest.approx(GOAL_YAW)
