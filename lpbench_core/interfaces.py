"""The interfaces every component implements. See ``docs/plugins.md`` for the full contract.

A component is made by the factory of its descriptor (:mod:`lpbench_core.components`):

- simulator: ``factory(params) -> Simulator``
- global planner: ``factory(params, robot) -> GlobalPlanner``
- local planner: ``factory(params, robot) -> LocalPlanner``
- metric: ``factory(params) -> Metric``
- world: ``factory() -> World``

``params`` is the descriptor's defaults updated with the user's values (unknown keys are rejected, and
keys the descriptor declares ``ignored`` are dropped, before the factory is called).

A planner's factory that declares a ``settings`` parameter (``factory(params, robot, settings)``) is given
the trial's :class:`~lpbench_core.scenario.RunSettings`: the control rate (``settings.control_rate``, Hz;
``settings.control_period``, s), the goal tolerances the runner judges arrival by
(``settings.xy_goal_tolerance``, m; ``settings.yaw_goal_tolerance``, rad), the per-call budget and the
rest, so a planner need not repeat them as parameters of its own. One that declares a ``seed`` parameter
is given the trial's seed (an int), for a planner that samples: the same trial then samples the same.

An exception a component raises (other than ``PlanningFailed`` where the interface allows it) ends the
trial with outcome ``error``; its message names the component and the ``file:line`` where it was raised.
"""

from __future__ import annotations

from typing import Mapping, Protocol, runtime_checkable

from .geometry import Path, Pose2D, Twist
from .maps import KnownMap
from .observation import GroundTruth, Observation
from .robot import RobotModel
from .trace import Trace
from .worlds import WorldInstance


@runtime_checkable
class Simulator(Protocol):
    """Physics of the robot in a world. Time only advances in :meth:`step` (lockstep with the runner).

    Optional: a ``clearances(t, poses)`` method, for a simulator whose :meth:`ground_truth` leaves the
    clearance NaN to measure it after the trial, all samples at once (cheaper than one at a time): given
    the times (S,) s and base poses (S, 3: x, y, yaw in ``map``) of those samples, it returns their
    clearances (S,) m. The runner calls it once, after the last sample and before :meth:`close`.
    """

    def load(self, world: WorldInstance, robot: RobotModel, start: Pose2D, seed: int) -> None:
        """Build the world and spawn the robot at ``start`` (map frame); seed every noise source."""

    @property
    def time(self) -> float:
        """Sim time (s) since :meth:`load`."""

    def known_map(self) -> KnownMap:
        """The robot's map: the objects marked mapped only."""

    def observe(self) -> Observation:
        """Sensors now: localisation, odometry, scans (which see every obstacle), arm joints."""

    def apply(self, cmd: Twist) -> None:
        """Set the base's velocity target (``base_link``); the drive applies its limits."""

    def step(self, duration: float) -> None:
        """Advance physics by ``duration`` seconds (a whole number of physics steps)."""

    def ground_truth(self) -> GroundTruth:
        """The true state now, for the recorder."""

    def close(self) -> None:
        """Release the physics engine."""


@runtime_checkable
class GlobalPlanner(Protocol):
    """Plans on the known map only."""

    def plan(self, start: Pose2D, goal: Pose2D, known_map: KnownMap, seed: int) -> Path:
        """A collision-free path from ``start`` to ``goal`` (map frame); raise ``PlanningFailed(reason)``
        when there is none within the planner's limits. The same seed must give the same path."""


@runtime_checkable
class LocalPlanner(Protocol):
    """Turns the global path into velocity commands, seeing only what a real robot sees.

    Optional: a ``local_plan()`` method returning the plan behind the last command, (K, 3) poses
    (x, y, yaw) in ``map``, or ``None``. The runner records it at the run's ``trace_rate`` for the trial page
    and the export (DWB gives its chosen rollout, TEB its band); a planner without it records none.
    """

    def set_plan(self, path: Path, goal: Pose2D, known_map: KnownMap) -> None:
        """A new global path to follow (map frame), called before the first cycle and after each replan."""

    def compute(self, obs: Observation) -> Twist:
        """The command (``base_link``) for this cycle; raise ``PlanningFailed(reason)`` when no admissible
        command exists. Must return within the scenario's per-call budget."""

    def diagnostics(self) -> Mapping[str, float]:
        """Numbers about the last cycle (costs, iterations, solver status…) stored in the trace."""


@runtime_checkable
class Metric(Protocol):
    """Computes one or more named values from a finished trial's trace."""

    def compute(self, trace: Trace) -> Mapping[str, float]:
        """Values keyed by the names the descriptor declares; NaN where a value is undefined."""
