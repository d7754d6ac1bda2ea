"""People in a trial as the recorder keeps them: where each person was, how fast they walked, and how
close the robot came, at every ground-truth sample.

Positions and velocities are in ``map`` (m, m/s). ``distance`` is from the robot's footprint to the
person's disc (m; 0 while they touch), ``contact`` whether the simulator's contact test found the robot
touching that person (:func:`touching`: from a distance of 0 until it opens to :data:`CONTACT_RELEASE`).
Persons keep their order (``names``) throughout a trial.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from .geometry import FloatArray

CONTACT_RELEASE = 0.05
"""m the gap between the footprint and a person's disc must open to before their contact ends. A person
pressing on the robot is kept out of the footprint only at the crowd's steps (30 Hz by default), and
in between the robot may draw a few centimetres away (3.3 cm at 1 m/s): without this margin such a
contact would end and begin again at every step, and one push would count as dozens of contacts."""


def touching(distance: FloatArray, before: NDArray[np.bool_] | None) -> NDArray[np.bool_]:
    """(P,) whether the robot touches each person, from the (P,) ``distance`` (m) of each disc from the
    footprint and whom it touched at the sample ``before`` (``None`` at the first): a contact begins at
    a distance of 0 and lasts until the distance reaches :data:`CONTACT_RELEASE`."""
    now = distance <= 0.0
    if before is not None:
        now |= before & (distance < CONTACT_RELEASE)
    return now


@dataclass(frozen=True)
class PeopleState:
    """Every person at one instant: their ``names`` and (P,) ``radius`` (m, the same at every instant), (P, 2)
    positions (m) and velocities (m/s) in ``map``, (P,) distances (m) from the robot's footprint to each
    person's disc and (P,) contact flags."""

    names: tuple[str, ...]
    radius: FloatArray
    xy: FloatArray
    velocity: FloatArray
    distance: FloatArray
    contact: NDArray[np.bool_]


@dataclass(frozen=True)
class TrackedPeople:
    """The people as a tracker reports them to a planner: (P, 2) positions (m) and velocities (m/s) in
    ``map`` and (P,) radii (m), in the order of ``names``."""

    names: tuple[str, ...]
    xy: FloatArray
    velocity: FloatArray
    radius: FloatArray

    def __len__(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class PeopleTracks:
    """Every person over a trial: ``xy`` and ``velocity`` (N, P, 2), ``distance`` and ``contact`` (N, P) at
    the (N,) sample times ``t`` (s), for the P persons ``names`` of ``radius`` (P,) m."""

    names: tuple[str, ...]
    radius: FloatArray
    t: FloatArray
    xy: FloatArray
    velocity: FloatArray
    distance: FloatArray
    contact: NDArray[np.bool_]

    @classmethod
    def empty(cls) -> PeopleTracks:
        """No people (a world without them, or a trace recorded before lpbench had them)."""
        return cls((), np.empty(0), np.empty(0), np.empty((0, 0, 2)), np.empty((0, 0, 2)), np.empty((0, 0)),
                   np.empty((0, 0), dtype=bool))

    @classmethod
    def from_states(cls, t: Sequence[float], states: Sequence[PeopleState]) -> PeopleTracks:
        """The tracks of ``states`` taken at times ``t`` (s); the persons are those of the first state."""
        if not states or not states[0].names:
            return cls.empty()
        names = states[0].names
        p = len(names)
        return cls(names, np.asarray(states[0].radius, dtype=float), np.asarray(t, dtype=float),
                   np.array([s.xy for s in states], dtype=float).reshape(-1, p, 2),
                   np.array([s.velocity for s in states], dtype=float).reshape(-1, p, 2),
                   np.array([s.distance for s in states], dtype=float).reshape(-1, p),
                   np.array([s.contact for s in states], dtype=bool).reshape(-1, p))

    def __len__(self) -> int:
        """The number of persons."""
        return len(self.names)


TRACK_GATE = 0.1
"""m beyond a person's radius within which a scan return counts as on them: a return lies on the disc's
edge, off it by the range noise (a few cm)."""

TRACK_MIN_RETURNS = 3
"""Scan returns that must lie on a person for the tracker to see them: a leg or body detector needs a few
points of an outline (a person of 0.25 m radius 10 m off meets 5 rays of a 0.5-degree scanner)."""
TRACK_MEMORY = 1.0
"""s a person stays tracked after the scans last saw them, as a tracker coasts through a short occlusion."""

TRACK_STREAM = 0x5452434B
"""Mixed with the trial's seed into the tracker's noise ("TRCK"), a stream apart from every other."""


class PeopleTracker:
    """The people a laser-based tracker reports, from the true ones and the scan returns.

    A person is *seen* when at least ``min_returns`` returns lie on their disc (within their radius plus
    :data:`TRACK_GATE` of their centre), so nobody is tracked through a wall or out of the lasers' range.
    A seen person is reported where they are, with seeded Gaussian errors of ``noise_xy`` m on each
    coordinate of the position and ``noise_v`` m/s on each of the velocity; the radius as it is. A person
    no longer seen stays reported for ``memory`` s after the last sighting, walked on from where they were
    then at the velocity then reported (a tracker's constant-velocity prediction), and is dropped after.
    """

    def __init__(self, seed: int, noise_xy: float, noise_v: float, min_returns: int = TRACK_MIN_RETURNS,
                 memory: float = TRACK_MEMORY) -> None:
        self.rng = np.random.default_rng([seed, TRACK_STREAM])
        self.noise_xy, self.noise_v = noise_xy, noise_v
        self.min_returns, self.memory = min_returns, memory
        self._seen_t: FloatArray | None = None  # per person: when the scans last saw them (s), -inf for never
        self._seen_xy: FloatArray = np.empty((0, 2))  # per person: the position (m) and velocity (m/s)
        self._seen_v: FloatArray = np.empty((0, 2))  # reported then, in map

    def track(self, people: PeopleState, t: float, returns: FloatArray) -> TrackedPeople:
        """The people reported at time ``t`` (s), with ``returns`` the (N, 2) scan returns in ``map`` then."""
        shape = people.xy.shape
        # errors for everyone, seen or not: one person's do not depend on who else is hidden
        xy = people.xy + self.noise_xy * self.rng.standard_normal(shape)
        velocity = people.velocity + self.noise_v * self.rng.standard_normal(shape)
        if self._seen_t is None:
            self._seen_t = np.full(len(people.names), -np.inf)
            self._seen_xy, self._seen_v = np.zeros(shape), np.zeros(shape)
        seen = returns_on_discs(returns, people.xy, people.radius + TRACK_GATE) >= self.min_returns
        self._seen_t[seen], self._seen_xy[seen], self._seen_v[seen] = t, xy[seen], velocity[seen]
        held = ~seen & (t - self._seen_t <= self.memory)
        xy[held] = self._seen_xy[held] + (t - self._seen_t[held])[:, None] * self._seen_v[held]
        velocity[held] = self._seen_v[held]
        reported = np.flatnonzero(seen | held)
        return TrackedPeople(tuple(people.names[i] for i in reported), xy[reported], velocity[reported],
                             people.radius[reported])


def returns_on_discs(returns: FloatArray, centres: FloatArray, radii: FloatArray) -> NDArray[np.intp]:
    """(P,) how many of the (N, 2) ``returns`` lie on each disc of the (P, 2) ``centres`` and (P,) ``radii``
    (m): a return counts for the nearest centre, when within that disc's radius of it."""
    if len(centres) == 0 or len(returns) == 0:
        return np.zeros(len(centres), dtype=np.intp)
    distance, nearest = cKDTree(centres).query(returns, distance_upper_bound=float(radii.max()))
    on = np.isfinite(distance)
    on[on] = distance[on] <= radii[nearest[on]]
    return np.bincount(nearest[on], minlength=len(centres))


def robot_velocity(yaw: FloatArray | float, vx: FloatArray | float) -> FloatArray:
    """The base's velocity (..., 2) in ``map`` (m/s) from its heading (rad) and forward speed ``vx`` (m/s):
    the base drives along its heading."""
    return np.stack([vx * np.cos(yaw), vx * np.sin(yaw)], axis=-1)


def robot_caused(robot_xy: FloatArray, robot_v: FloatArray, person_xy: FloatArray,
                 person_v: FloatArray) -> NDArray[np.bool_]:
    """Whether the robot ran into each person rather than the person into the robot: with ``u`` the unit
    vector from the robot's centre to the person's, the robot moves towards the person, ``robot_v . u > 0``,
    and faster than the person towards the robot, ``robot_v . u > -person_v . u``. Positions (m) and
    velocities (m/s) in ``map``, arrays (..., 2) that broadcast against each other. A tie (both standing)
    is the person's, and so is a contact while both move apart (one sliding along the other's side)."""
    offset = person_xy - robot_xy
    length = np.linalg.norm(offset, axis=-1, keepdims=True)
    towards = np.divide(offset, length, out=np.zeros(np.broadcast_shapes(offset.shape, length.shape)),
                        where=length > 0.0)
    robot_towards = np.sum(robot_v * towards, axis=-1)
    return (robot_towards > 0.0) & (robot_towards > -np.sum(person_v * towards, axis=-1))
