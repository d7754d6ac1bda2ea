"""Among people: how close the robot came to the people in the trial, how soon it would have hit one,
whom it touched and who moved into whom; and SocNavBench's path irregularity.

People come from ``trace.people`` (:class:`~lpbench_core.people.PeopleTracks`), recorded at the sample
times ``trace.t``: positions and velocities in ``map`` (m, m/s) and ``distance``, from the robot's
footprint to each person's disc (m, 0 while they touch). The robot's velocity in ``map`` is
``vx * (cos yaw, sin yaw)`` (m/s): the base drives along its heading. Every value about people is NaN
for a trace without people (or without samples).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from lpbench_core.components import MetricValue
from lpbench_core.geometry import FloatArray
from lpbench_core.people import PeopleTracks, robot_caused, robot_velocity
from lpbench_core.scenario import RunSettings
from lpbench_core.trace import Trace

from .base import TraceMetric
from .signals import time_integral

INTIMATE_DISTANCE_M = 0.45
"""Default outer edge (m) of the intimate zone: Hall's intimate distance ends at 18 in (0.45 m)."""

PERSONAL_DISTANCE_M = 1.2
"""Default outer edge (m) of the personal zone: Hall's personal distance ends at 4 ft (1.2 m)."""

TTC_HORIZON_S = 10.0
"""Default cap (s) of the time to collision: a person walking at 1.4 m/s head-on at the base's 1.0 m/s is
24 m away ten seconds before contact, far beyond what a local planner looks ahead (DWB's ``sim_time`` is
1.7 s, TEB's band reaches 3 m along the path), so trials whose encounters never came closer all score
the cap."""


def _people(trace: Trace) -> PeopleTracks | None:
    """``trace.people``, or ``None`` when there are no people or no samples.

    Raises ``ValueError`` when the people were not recorded at every one of the trace's samples (the
    values that combine the robot's motion with the people's match them sample by sample).
    """
    people = trace.people
    if len(people) == 0 or len(trace) == 0:
        return None
    if len(people.t) != len(trace) or len(people.distance) != len(trace):
        raise ValueError(f"people were recorded at {len(people.distance)} states and {len(people.t)} times, "
                         f"the robot at {len(trace)} samples")
    return people


def _robot_motion(trace: Trace) -> tuple[FloatArray, FloatArray]:
    """The base centre's (N, 1, 2) positions (m) and velocities (m/s) in ``map``, shaped to broadcast
    against the people's (N, P, 2) arrays."""
    velocity = robot_velocity(trace.samples["yaw"], trace.samples["vx"])
    return trace.xy[:, None, :], velocity[:, None, :]


@dataclass(frozen=True)
class PeopleProximity(TraceMetric):
    """How close the footprint came to people (m) and how long someone was inside the robot's intimate
    and personal zones (s), after Hall's proxemics (E. T. Hall, *The Hidden Dimension*, 1966: intimate
    distance up to 18 in = 0.45 m, personal distance up to 4 ft = 1.2 m).

    Distances are ``trace.people.distance``, footprint to the person's disc, so they compare with Hall's
    body-to-body distances. ``people_distance_min`` is the smallest over all samples and persons.
    ``intimate_space_time`` is the trapezoidal integral over the sample times of the flag "some person is
    closer than ``intimate_distance``" (as :class:`~lpbench_metrics.safety.Clearance` integrates its
    exposure); ``personal_space_time`` the same for ``personal_distance``, so it includes the intimate
    time. A trial with several people near at once counts that time once. Distance higher, times lower
    is better.
    """

    NAME = "people_proximity"
    VALUES = (
        MetricValue("people_distance_min", "m", "higher", "smallest distance from the footprint to a person"),
        MetricValue("intimate_space_time", "s", "lower", "time with some person closer than intimate_distance"),
        MetricValue("personal_space_time", "s", "lower", "time with some person closer than personal_distance"),
    )

    intimate_distance: float = INTIMATE_DISTANCE_M
    personal_distance: float = PERSONAL_DISTANCE_M

    def __post_init__(self) -> None:
        self.require_positive("intimate_distance", "personal_distance")

    def compute(self, trace: Trace) -> dict[str, float]:
        people = _people(trace)
        if people is None:
            return self.undefined()
        nearest = people.distance.min(axis=1)
        return {
            "people_distance_min": float(nearest.min()),
            "intimate_space_time": time_integral(people.t, (nearest < self.intimate_distance).astype(float)),
            "personal_space_time": time_integral(people.t, (nearest < self.personal_distance).astype(float)),
        }


@dataclass(frozen=True)
class TimeToCollision(TraceMetric):
    """The smallest time to collision (s) over the trial and every person, capped at ``horizon``.

    At each sample, robot and person are extrapolated at their current velocities in ``map`` (the
    robot's is ``vx`` along its heading). The robot is modelled as the disc round its centre whose
    radius makes the recorded footprint distance ``d`` exact, ``r_eff = |dp| - R - d`` for the person's
    radius ``R`` and the centre offset ``dp = p_person - p_robot``; contact is at the smallest
    ``tau >= 0`` with ``|dp + dv tau| = R + r_eff = |dp| - d``, ``dv = v_person - v_robot``. The disc
    comes exactly as close to the person as the footprint does, so the time is exact for a round robot
    and while the footprint's point nearest the person lies on the line between the centres (a face
    approached square-on); otherwise it approximates how the footprint's nearest point closes, and the
    rotation ``wz`` is not extrapolated. It is 0 while touching (``d <= 0``) and ``horizon`` when the two
    would not meet within it, or never (moving apart, or passing wide), so a mean over trials stays
    finite. Higher is better.
    """

    NAME = "time_to_collision"
    VALUES = (
        MetricValue("time_to_collision_min", "s", "higher",
                    "smallest time to contact with a person at constant velocities, capped at horizon"),
    )

    horizon: float = TTC_HORIZON_S

    def __post_init__(self) -> None:
        self.require_positive("horizon")

    def compute(self, trace: Trace) -> dict[str, float]:
        people = _people(trace)
        if people is None:
            return self.undefined()
        robot_xy, robot_velocity = _robot_motion(trace)
        tau = _times_to_contact(people.xy - robot_xy, people.velocity - robot_velocity, people.distance)
        return {"time_to_collision_min": float(np.minimum(tau, self.horizon).min())}


def _times_to_contact(offset: FloatArray, relative_velocity: FloatArray, distance: FloatArray) -> FloatArray:
    """Time (s) until two discs touch whose centres are ``dp = offset`` (..., 2) m apart (the second's
    centre less the first's) with relative velocity ``dv = relative_velocity`` (..., 2) m/s, given their
    gap ``d = distance`` (...) m: the smallest ``tau >= 0`` with ``|dp + dv tau| = |dp| - d``.

    0 where the gap is 0 (or below), ``inf`` where they never touch. With ``a = |dv|^2``, ``b = dp.dv``
    and ``c = |dp|^2 - (|dp| - d)^2 = d (2 |dp| - d)``, the earlier root of ``a tau^2 + 2 b tau + c = 0``
    is taken as ``c / (-b + sqrt(b^2 - a c))`` (no cancellation, and finite as ``a`` goes to 0).
    """
    a = np.einsum("...i,...i", relative_velocity, relative_velocity)
    b = np.einsum("...i,...i", offset, relative_velocity)
    c = distance * (2.0 * np.linalg.norm(offset, axis=-1) - distance)
    discriminant = b * b - a * c
    closing = (c > 0.0) & (b < 0.0) & (discriminant >= 0.0)
    tau = np.where(distance <= 0.0, 0.0, np.inf)
    tau[closing] = c[closing] / (np.sqrt(discriminant[closing]) - b[closing])
    return tau


@dataclass(frozen=True)
class PeopleCollisions(TraceMetric):
    """Contacts with people that began (count), and those the robot caused (count).

    A contact begins where a person's ``contact`` flag turns on, per person, the first sample included
    (two people touched at once are two contacts). At that sample, with ``u`` the unit vector from the
    robot's centre to the person's, the robot caused it if its velocity towards the person, ``v_robot.u``,
    is positive and exceeds the person's velocity towards the robot, ``-v_person.u``: the robot ran into
    the person, not the person into a stopped or slower robot (nor did either run into the other while
    both moved apart, one sliding along the other's side). The robot's velocity is ``vx`` along its heading; its
    rotation does not count, so a footprint corner swung into a standing person counts as the person's.
    Lower is better.
    """

    NAME = "people_collisions"
    VALUES = (
        MetricValue("people_collisions", "count", "lower", "number of contacts with people that began"),
        MetricValue("people_collisions_robot_caused", "count", "lower",
                    "contacts that began with the robot moving towards the person faster than the person towards it"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        people = _people(trace)
        if people is None:
            return self.undefined()
        sample, person = np.nonzero(_onsets(people.contact))
        robot_xy, velocity = _robot_motion(trace)
        caused = robot_caused(robot_xy[sample, 0], velocity[sample, 0], people.xy[sample, person],
                              people.velocity[sample, person])
        return {
            "people_collisions": float(len(sample)),
            "people_collisions_robot_caused": float(np.count_nonzero(caused)),
        }


def _onsets(contact: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """(N, P) flags of the samples where each person's contact turns on (on at the first sample too)."""
    before = np.vstack([np.zeros((1, contact.shape[1]), dtype=bool), contact[:-1]])
    return contact & ~before


@dataclass(frozen=True)
class PathIrregularity(TraceMetric):
    """SocNavBench's path irregularity (rad): the mean over the samples of the unsigned angle, in
    [0, pi], between the robot's heading ``yaw`` and the straight line from the base centre to the goal
    ``trace.goal``.

    0 while driving straight at the goal, pi while backing towards it. Samples closer to the goal than
    ``xy_goal_tolerance`` (m; by default the run settings' default, 0.25 m) are skipped: there the robot
    turns to the goal's heading, and the line to a goal centimetres away swings with every centimetre,
    so they would measure the final turn rather than the path. NaN when no sample is that far from the
    goal (an empty trace too).

    SocNavBench (``metrics/cost_functions.py``) averages over the samples the same way, with four
    differences: its code takes the angle to the base's position vector from the ``map`` origin where
    its comment says heading (the value then depends on where the origin is); its docstring defines
    "unnecessary turning per unit path length" in rad/m, which is not what the code computes; it keeps
    the samples at the goal; and a successful episode aims at its own last pose instead of the goal.
    Needs no people. Lower is better.
    """

    NAME = "path_irregularity"
    VALUES = (
        MetricValue("path_irregularity", "rad", "lower",
                    "mean angle between the robot's heading and the straight line to the goal (SocNavBench)"),
    )

    xy_goal_tolerance: float = RunSettings.xy_goal_tolerance

    def __post_init__(self) -> None:
        self.require_positive("xy_goal_tolerance")

    def compute(self, trace: Trace) -> dict[str, float]:
        to_goal = np.array([trace.goal.x, trace.goal.y]) - trace.xy
        away = np.linalg.norm(to_goal, axis=1) >= self.xy_goal_tolerance
        if not away.any():
            return self.undefined()
        yaw, to_goal = trace.samples["yaw"][away], to_goal[away]
        cross = np.cos(yaw) * to_goal[:, 1] - np.sin(yaw) * to_goal[:, 0]
        dot = np.cos(yaw) * to_goal[:, 0] + np.sin(yaw) * to_goal[:, 1]
        return {"path_irregularity": float(np.mean(np.abs(np.arctan2(cross, dot))))}
