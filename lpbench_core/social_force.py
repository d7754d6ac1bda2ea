"""Pedestrians: the social force model, stepped with the physics, numpy over all people at once.

Every person is a disc on the floor. Positions are in the ``map`` frame (REP-103: x, y in metres, headings
in radians counter-clockwise from +x), velocities m/s in ``map``, forces per unit mass (accelerations)
m/s², times s. The core imports no simulator: a simulator builds a :class:`Crowd` (:func:`lpbench_core.crowd.crowd_for` from
a world's variant and the trial seed), calls :meth:`Crowd.step` at its physics rate with the robot's
:class:`RobotState`, and puts its bodies at :attr:`Crowd.positions`.

Each person i feels (``docs/worlds.md``, People, gives every value and its source):

- the desired force ``(v0_i e_i - v_i) / tau`` towards its next waypoint (Helbing & Molnár 1995);
- the repulsion of every other person j (Moussaïd et al. 2009, as in pedsim and HuNavSim's lightsfm),
  with d the distance between the two discs' surfaces: ``D = lambda (v_i - v_j) + e_ij``, ``B = gamma |D|``,
  ``t = D / |D|``, theta the angle from t to e_ij, ``f = -A exp(-d / B) [exp(-(n' B theta)^2) t +
  sign(theta) exp(-(n B theta)^2) t_left]``. Its anisotropy: the range B grows with the speed of approach,
  and the angular exponentials weaken it for people off the line of approach, while the second term makes
  people step aside. An exactly head-on encounter (theta = 0) steps to the right, so it cannot deadlock;
- the repulsion of each static obstacle ``A_w exp(-d_w / B_w)`` along the normal of its nearest point,
  d_w the distance from the disc's surface to the obstacle's outline (negative inside);
- the robot, by behaviour (after HuNavSim): ``regular`` feels it as a person (Moussaïd's force, d the
  distance to the footprint polygon, the robot's velocity); ``impassive`` not at all, and walks into it;
  ``scared`` as a person plus, while it sees the robot within ``scared_range``, ``k_s / d`` away from it
  (HuNavSim's scared force), which keeps it about 1.5 m off; ``curious``, once it sees the robot within
  ``curious_range``, leaves its route, walks up to ``curious_stop_gap`` from the footprint, stays there
  ``curious_dwell`` s (or until ``curious_max`` s have passed) and walks on, curious only once.

Bodies: whatever its behaviour, nobody walks through the robot. A person the step took into the footprint
is put back on its outline (a millimetre inside, so the contact counts) and keeps walking: an impassive
person walks into the robot, stays against it pressing on and slides round it.

"Sees" means: within the range, inside the field of view (HuNavSim's pi/2 + 0.17 rad either side of the
heading; a person who has seen the robot keeps it in mind while it stays in range and in sight) and no
obstacle outline crosses the line between them; it is checked every ``perception_period`` s.

Integration is semi-implicit Euler (velocity first, then position with the new velocity), the speed capped
at ``max_speed_factor`` times the desired speed (Helbing & Molnár 1995). Every random draw (speeds, radii,
starts, goals) happens once, in :func:`lpbench_core.crowd.build_crowd`, from a generator seeded by the trial seed; stepping is
deterministic, so the same seed and the same robot motion give bit-identical tracks.

Speed: the obstacle force looks only at each person's candidate obstacles, those within ``wall_cutoff``
plus ``candidate_margin`` of it when they were chosen; they are chosen again for everyone as soon as the
fastest person could have walked ``candidate_margin`` (time since the choice times the speed cap), so
every obstacle within ``wall_cutoff`` of a person is always among its candidates: the force is exact up to
the cutoff. The robot's outline is one more candidate column, so one pass finds the nearest points of the
obstacles and of the robot, and the robot is one more partner column in the force between people.
Vectors are held as complex numbers (x + iy) internally: one numpy call does a 2-D operation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .geometry import FloatArray, Footprint, Pose2D, Twist
from .people_walls import FAR, TINY, Walls, as_complex, convex_ccw, inverse_squares, nearest_gaps
from .worlds import BEHAVIOURS

REGULAR, IMPASSIVE, CURIOUS, SCARED = (BEHAVIOURS.index(b) for b in ("regular", "impassive", "curious", "scared"))

BODY_DEPTH = 1.0e-3
"""m a person held against the robot overlaps its footprint, so that the contact registers: a disc put
exactly on the outline may measure a hair outside it by rounding."""

_WALKING, _APPROACHING, _SATISFIED = 0, 1, 2  # a curious person's state
_UNSET = object()  # no robot outline written yet
_ANY, _SUM = np.logical_or.reduce, np.add.reduce  # without ndarray.any's and .sum's Python wrappers


@dataclass(frozen=True)
class SocialForceParams:
    """The model's parameters; the defaults and their sources are listed in ``docs/worlds.md`` (People)."""

    relaxation_time: float = 0.5
    """tau (s): how fast a person adapts to its desired velocity (Helbing & Molnár 1995; pedsim, lightsfm)."""
    max_speed_factor: float = 1.3
    """Speed cap as a multiple of the desired speed (Helbing & Molnár 1995)."""
    social_strength: float = 4.5
    """A (m/s²) of the force between people (Moussaïd et al. 2009)."""
    social_lambda: float = 2.0
    """lambda (s/m): weight of the velocity difference against the unit direction in D (Moussaïd et al. 2009)."""
    social_gamma: float = 0.35
    """gamma (m): the range B = gamma |D| (Moussaïd et al. 2009)."""
    social_n: float = 2.0
    """n: angular width of the sidestep term (Moussaïd et al. 2009)."""
    social_n_prime: float = 3.0
    """n': angular width of the braking term (Moussaïd et al. 2009)."""
    wall_strength: float = 10.0
    """A_w (m/s²) of the obstacle force (pedsim's and lightsfm's forceFactorObstacle, HuNavSim's default)."""
    wall_range: float = 0.2
    """B_w (m) of the obstacle force (lightsfm's forceSigmaObstacle; pedsim uses 0.8)."""
    wall_cutoff: float = 2.0
    """m: obstacles farther than this from a person's surface exert nothing (10 e^-10 ≈ 5e-4 m/s²)."""
    candidate_margin: float = 0.5
    """m anyone may walk before the candidate obstacles are chosen again (exactness, not accuracy)."""
    waypoint_tolerance: float = 0.3
    """m: a waypoint counts as reached within this distance of the person's centre (HuNavSim's goal radius)."""
    view_half_angle: float = math.pi / 2.0 + 0.17
    """rad either side of the heading in which a person sees the robot (HuNavSim's line of sight)."""
    perception_period: float = 0.1
    """s between checks of who sees the robot (and updates of standing people's headings)."""
    scared_range: float = 3.0
    """m (surface to footprint) within which a scared person flees a robot it sees (HuNavSim's default)."""
    scared_strength: float = 4.0
    """k_s (m²/s²; the force is k_s / d): HuNavSim's other_force_factor 20 times forceSigmaObstacle 0.2 m."""
    scared_min_gap: float = 0.2
    """m: the scared force's 1/d is taken no closer than this (at most 20 m/s², so a scared person pinned
    between robot and wall is not pushed into the wall)."""
    curious_range: float = 5.0
    """m (surface to footprint) within which a curious person who sees the robot goes to it."""
    curious_stop_gap: float = 1.0
    """m from its surface to the footprint at which a curious person stops."""
    curious_slowdown: float = 1.0
    """m before the stop over which a curious person slows down linearly (and backs off inside it)."""
    curious_dwell: float = 10.0
    """s a curious person stays near the robot (within 0.3 m of the stop) before walking on."""
    curious_max: float = 40.0
    """s after which a curious person walks on anyway (HuNavSim's curious duration)."""


@dataclass(frozen=True, eq=False)
class RobotState:
    """The robot as people perceive it, in ``map``: ``base_link`` at (``x``, ``y``) m heading ``yaw`` rad,
    moving at (``vx``, ``vy``) m/s in the ``map`` frame (not ``base_link``); its outline is ``footprint``
    (a convex polygon in ``base_link``) or, without one, a disc of ``radius`` m about ``base_link``."""

    x: float
    y: float
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    footprint: Footprint | None = None
    radius: float = 0.0

    @classmethod
    def at(cls, pose: Pose2D, twist: Twist | None = None, footprint: Footprint | None = None,
           radius: float = 0.0) -> RobotState:
        """From the ``base_link`` pose in ``map`` and its twist in ``base_link`` (vx forward, vy left)."""
        twist = twist or Twist()
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return cls(pose.x, pose.y, pose.yaw, c * twist.vx - s * twist.vy, s * twist.vx + c * twist.vy,
                   footprint, radius)

    def outline(self) -> FloatArray:
        """The footprint's vertices (K, 2) in ``map`` (one vertex, the centre, for a disc)."""
        if self.footprint is None:
            return np.array([[self.x, self.y]])
        return self.footprint.at(Pose2D(self.x, self.y, self.yaw))


class Crowd:
    """Every person's state, as arrays over the P people (index order = :attr:`ids`).

    Positions (P, 2) m and velocities (P, 2) m/s in ``map`` (:attr:`positions`, :attr:`velocities`);
    :attr:`radius` (P,) m; :attr:`desired_speed` (P,) m/s; :attr:`behaviour` (P,) codes into
    ``worlds.BEHAVIOURS``; each person's route (waypoints in ``map``), :attr:`waypoint`, the index of the
    one it heads for, and :attr:`loop`. A route has one waypoint or more; a person whose route is only its
    start stands. ``walls``: the static obstacles; ``params``: the model's parameters.
    """

    def __init__(self, positions: FloatArray, routes: Sequence[FloatArray], desired_speed: FloatArray,
                 radius: FloatArray, behaviour: Sequence[str] | str = "regular", loop: Sequence[bool] | bool = True,
                 walls: Walls | None = None, params: SocialForceParams = SocialForceParams(),
                 velocities: FloatArray | None = None, ids: Sequence[str] | None = None,
                 heights: FloatArray | None = None) -> None:
        self._pos = np.array(positions, dtype=float).reshape(-1, 2)
        n = len(self._pos)
        self._vel = np.zeros((n, 2)) if velocities is None else np.array(velocities, dtype=float).reshape(n, 2)
        self._z = self._pos.view(np.complex128)[:, 0]  # views: updating them in place updates the (P, 2) arrays
        self._v = self._vel.view(np.complex128)[:, 0]
        self.params = params
        self.radius = np.broadcast_to(np.asarray(radius, dtype=float), (n,)).copy()
        self.desired_speed = np.broadcast_to(np.asarray(desired_speed, dtype=float), (n,)).copy()
        names = [behaviour] * n if isinstance(behaviour, str) else list(behaviour)
        if len(names) != n or set(names) - set(BEHAVIOURS):
            raise ValueError(f"behaviours must be {n} of {', '.join(BEHAVIOURS)}; got {names}")
        self.behaviour = np.array([BEHAVIOURS.index(b) for b in names], dtype=np.int8)
        self.loop = np.broadcast_to(np.asarray(loop, dtype=bool), (n,)).copy()
        self.ids = tuple(ids) if ids is not None else tuple(f"person_{k}" for k in range(n))
        self.heights = np.broadcast_to(np.asarray(1.7 if heights is None else heights, dtype=float), (n,)).copy()
        lengths = [len(np.asarray(r, dtype=float).reshape(-1, 2)) for r in routes]
        if len(routes) != n or 0 in lengths:
            raise ValueError(f"every one of the {n} people needs a route of one waypoint or more")
        self._route = np.zeros((n, max(lengths or [1])), dtype=complex)
        for k, r in enumerate(routes):
            c = as_complex(r)
            self._route[k, :len(c)] = c
            self._route[k, len(c):] = c[-1]
        self.route_length = np.array(lengths, dtype=np.intp)
        self.loop &= self.route_length > 1
        self.waypoint = np.zeros(n, dtype=np.intp)
        """Index into each route of the waypoint being walked to."""
        self.finished = np.zeros(n, dtype=bool)
        """Whether a person without a loop has reached its last waypoint (it stands there)."""
        self.time = 0.0
        """s stepped since construction."""
        self._rows = np.arange(n)
        self._walls = walls if walls is not None and walls.count else None
        self._goal_speed = self.desired_speed.copy()  # 0 for people who stand
        self._max_speed = params.max_speed_factor * self.desired_speed
        self._fastest = float(self._max_speed.max()) if n else 0.0
        self._curious = np.full(n, _WALKING, dtype=np.int8)
        self._curious_time = np.zeros(n)
        self._dwell_time = np.zeros(n)
        self._aware = np.zeros(n, dtype=bool)  # has seen the robot and keeps it in mind
        self._perceives = bool(np.isin(self.behaviour, (CURIOUS, SCARED)).any())
        self._since_perception = params.perception_period  # the first step looks
        self._last_robot: tuple[np.ndarray, np.ndarray] | None = None  # gap, normal: for perception
        # who does not feel the robot: FAR is added to its gap in the pair force
        self._robot_offset = np.where(self.behaviour == IMPASSIVE, FAR, 0.0)
        self._scared_aware = np.zeros(n)  # 1.0 for a scared person who sees the robot
        self._any_scared_aware = self._any_approaching = False
        self._approaching = np.zeros(0, dtype=np.intp)  # indices of curious people going to the robot
        # pairs [i, j]: people in columns j < n, the robot in column n; the buffers and views persist
        self._pairs = np.zeros((n, n + 1), dtype=complex)
        self._pair_dv = np.zeros((n, n + 1), dtype=complex)
        rsum = np.zeros((n, n + 1))
        rsum[:, :n] = self.radius[:, None] + self.radius[None, :]
        rsum[self._rows, self._rows] = -FAR  # a person's own gap is huge: it exerts nothing on itself
        self._views = {
            True: (self._pairs, self._pair_dv, rsum),
            False: (self._pairs[:, :n], self._pair_dv[:, :n], rsum[:, :n]),
        }
        self._people_pairs, self._people_dv = self._pairs[:, :n], self._pair_dv[:, :n]
        self._robot_pairs, self._robot_dv = self._pairs[:, n], self._pair_dv[:, n]
        self._diagonal = self._pairs.reshape(-1)[::n + 2]
        self._z_row, self._z_col = self._z[None, :], self._z[:, None]
        self._v_row, self._v_col = self._v[None, :], self._v[:, None]
        self._exponent_factors = -np.array([params.social_n_prime ** 2, params.social_n ** 2])[:, None, None]
        self._exponents = np.zeros((2, n, n + 1))
        self._coefficient = np.zeros((n, n + 1), dtype=complex)
        # the robot's outline, features padded to _width, and the footprint it was made from
        self._width = self._walls.starts.shape[0] if self._walls is not None else 1
        self._robot_local: tuple[np.ndarray, np.ndarray] = (np.zeros(1, dtype=complex), np.zeros(1, dtype=complex))
        self._robot_key: object = _UNSET
        self._choose_candidates()
        self._target = self._route[self._rows, self.waypoint]
        self._set_tolerance()
        self._advance(np.abs(self._target - self._z))
        self._heading = np.angle(self._target - self._z)

    # --- what a simulator reads -------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self._pos)

    @property
    def positions(self) -> FloatArray:
        """(P, 2) centres in ``map`` (m), a copy."""
        return self._pos.copy()

    @property
    def velocities(self) -> FloatArray:
        """(P, 2) velocities in ``map`` (m/s), a copy."""
        return self._vel.copy()

    @property
    def headings(self) -> FloatArray:
        """(P,) yaw (rad, ``map``) a body should show: the direction of walking, or for a standing person
        the last one (a curious person by the robot faces it)."""
        return np.where(np.abs(self._v) > 0.1, np.angle(self._v), self._heading)

    @property
    def curious_state(self) -> np.ndarray:
        """(P,) 0 walking its route, 1 going to or standing by the robot, 2 walked on (curious only once)."""
        return self._curious.copy()

    # --- stepping ----------------------------------------------------------------------------------------

    def step(self, dt: float, robot: RobotState | None = None) -> None:
        """Advance every person by ``dt`` seconds (semi-implicit Euler) among the static obstacles, the
        other people and ``robot`` (None: no robot)."""
        n = len(self._pos)
        self.time += dt
        if n == 0:
            return
        p = self.params
        z, v = self._z, self._v
        # the desired velocity: towards the waypoint at the desired speed (0 for who stands)
        to = self._target - z
        dist = np.abs(to)
        if _ANY(dist < self._tolerance):
            self._advance(dist)
            to = self._target - z
            dist = np.abs(to)
        dist += TINY
        desired = to * np.divide(self._goal_speed, dist, out=dist)
        # obstacles: exp(-gap / B_w) along each candidate's normal; the robot's outline in the last column
        self._place_robot(robot)
        gap, normal = nearest_gaps(self._z_col, self._c_starts, self._c_edges, self._c_inverse, self._c_radii,
                               self._c_offsets)
        walls = gap[:, :-1] * (-1.0 / p.wall_range)
        np.exp(walls, out=walls)
        walls *= p.wall_strength
        force = _SUM(walls * normal[:, :-1], axis=1)
        # people (and the robot in the last column): Moussaïd et al. 2009
        pairs, pair_dv, rsum = self._views[robot is not None]
        np.subtract(self._z_row, self._z_col, out=self._people_pairs)
        self._diagonal[:] = 1.0  # a person's own column, kept finite (its gap is huge)
        np.subtract(self._v_col, self._v_row, out=self._people_dv)
        if robot is not None:
            robot_gap, robot_normal = gap[:, -1], normal[:, -1]
            self._last_robot = (robot_gap, robot_normal)
            np.negative(robot_normal, out=self._robot_pairs)
            np.subtract(v, complex(robot.vx, robot.vy), out=self._robot_dv)
        pair_gap = np.abs(pairs)
        e = pairs / pair_gap
        pair_gap -= rsum
        if robot is not None:
            np.add(robot_gap, self._robot_offset, out=pair_gap[:, n])
        push = _SUM(self._moussaid(e, pair_gap, pair_dv), axis=1)
        push *= -p.social_strength
        force += push
        # behaviours towards the robot
        self._since_perception += dt
        if self._since_perception >= p.perception_period:
            self._heading = self.headings
            if self._perceives:
                self._perceive(self._since_perception, robot)
            self._since_perception = 0.0
        if robot is not None:
            if self._any_scared_aware:
                flee = np.maximum(robot_gap, p.scared_min_gap)
                np.divide(self._scared_aware, flee, out=flee)
                flee *= p.scared_strength
                force += flee * robot_normal
            if self._any_approaching:
                desired = self._curious_desire(desired)
        # semi-implicit Euler, the speed capped
        desired -= v
        desired *= dt / p.relaxation_time
        force *= dt
        desired += force
        v += desired
        speed = np.abs(v)
        if _ANY(speed > self._max_speed):
            v *= np.minimum(1.0, self._max_speed / (speed + TINY))
        z += v * dt
        if robot is not None:
            self._hold_off_robot(robot_gap, dt)
        self._since_choice += dt
        if self._since_choice * self._fastest > p.candidate_margin:
            self._choose_candidates()

    def _hold_off_robot(self, gap: np.ndarray, dt: float) -> None:
        """Nobody walks through the robot: whoever's disc the step took into the footprint (of those whose
        surface was ``gap`` m from it, less than a step of ``dt`` s away) is moved back out along the normal
        of its nearest edge to :data:`BODY_DEPTH` inside. Only the position is held: the velocity stays the
        one the person walks with, so a person pressing on slides along the outline, and a contact it
        began counts as its own (:func:`lpbench_core.people.robot_caused` compares velocities)."""
        who = np.flatnonzero(gap < self._max_speed * dt)
        if not len(who):
            return
        depth, normal = nearest_gaps(self._z[who], self._robot_starts[:, who], self._robot_edges[:, who],
                                     self._c_inverse[:, who, -1], self._c_radii[who, -1])
        inside = depth < -BODY_DEPTH
        if not _ANY(inside):
            return
        who = who[inside]
        self._z[who] += (-BODY_DEPTH - depth[inside]) * normal[inside]

    def _moussaid(self, e: np.ndarray, gap: np.ndarray, dv: np.ndarray) -> np.ndarray:
        """The force on i of partners in directions ``e`` (unit, complex) at surface distances ``gap`` (m,
        overwritten), ``dv`` = v_i - v_j (m/s), divided by -A (Moussaïd et al. 2009)."""
        p = self.params
        d = dv * p.social_lambda
        d += e
        length = np.abs(d)
        length += TINY
        d /= length  # t, the interaction direction
        c = e * d.conj()
        theta = np.arctan2(c.imag + 0.0, c.real)  # from t to e; + 0.0 makes -0.0 +0.0: head-on steps right
        b = length
        b *= p.social_gamma
        x = np.divide(gap, b, out=gap)
        b *= theta
        b *= b  # (B theta)^2
        exponents = self._exponents[:, :, :b.shape[1]]  # [0]: braking, [1]: stepping aside
        np.multiply(self._exponent_factors, b, out=exponents)
        exponents -= x
        np.exp(exponents, out=exponents)
        np.copysign(exponents[1], theta, out=exponents[1])
        coefficient = self._coefficient[:, :b.shape[1]]
        coefficient.real = exponents[0]
        coefficient.imag = exponents[1]
        coefficient *= d
        return coefficient

    def _advance(self, dist: np.ndarray) -> None:
        """Move on to the next waypoint whoever has reached theirs (not a curious person off its route)."""
        reached = dist < self._tolerance
        if not reached.any():
            return
        following = self.waypoint + 1
        at_end = following >= self.route_length
        self.waypoint = np.where(reached, np.where(at_end & self.loop, 0, np.minimum(following, self.route_length - 1)),
                                 self.waypoint)
        stops = reached & at_end & ~self.loop
        self.finished |= stops
        self._goal_speed[stops] = 0.0
        self._target = self._route[self._rows, self.waypoint]
        self._set_tolerance()

    def _set_tolerance(self) -> None:
        """The waypoint tolerance per person: -1 (never reached) for who stands at the end of its route or
        has left it for the robot."""
        self._tolerance = np.where(self.finished | (self._curious == _APPROACHING), -1.0,
                                   self.params.waypoint_tolerance)

    def _choose_candidates(self) -> None:
        """For every person, the obstacles within ``wall_cutoff + candidate_margin`` of its surface, as
        (K, P, M + 1) features; the last column is the robot's."""
        self._since_choice = 0.0
        self._robot_key = _UNSET
        n, width, walls = len(self._z), self._width, self._walls
        if walls is None or n == 0:
            chosen = np.zeros((n, 0), dtype=np.intp)
            starts, edges, inverse, radii = (np.zeros((width, 0), dtype=complex), np.zeros((width, 0), dtype=complex),
                                             np.zeros((width, 0)), np.zeros(0))
        else:
            gap, _ = walls.gaps(self._z)
            near = gap - self.radius[:, None] < self.params.wall_cutoff + self.params.candidate_margin
            count = int(near.sum(axis=1).max())
            order = np.argsort(np.where(near, gap, np.inf), axis=1, kind="stable")[:, :count]
            chosen = np.where(np.take_along_axis(near, order, axis=1), order, walls.count)
            pad = ((0, width - walls.starts.shape[0]), (0, 0))
            starts = np.pad(walls.starts, pad, mode="edge")
            edges = np.pad(walls.edges, pad, mode="edge")
            inverse = np.pad(walls.inverse_lengths, pad, mode="edge")
            radii = walls.radii
        robot = np.full((n, 1), -1)
        columns = np.concatenate([chosen, robot], axis=1)  # -1: the robot's column, filled in below

        def gather(table: np.ndarray, fill: complex | float) -> np.ndarray:
            table = np.concatenate([table, np.full(table.shape[:-1] + (1,), fill, dtype=table.dtype)], axis=-1)
            return np.ascontiguousarray(table[..., columns])

        self._c_starts = gather(starts, FAR)
        self._c_edges = gather(edges, 0.0)
        self._c_inverse = gather(inverse, 0.0)
        self._c_radii = gather(radii, 0.0) + self.radius[:, None]
        self._c_offsets = np.arange(self._c_radii.size).reshape(self._c_radii.shape)

    def _place_robot(self, robot: RobotState | None) -> None:
        """Write the robot's outline in ``map`` into the last candidate column (far away without one)."""
        key = None if robot is None else robot.footprint
        if key is not self._robot_key:
            if robot is not None and robot.footprint is not None and len(robot.footprint.vertices) > self._width:
                self._width = len(robot.footprint.vertices)
                self._choose_candidates()
            self._robot_key = key
            if robot is None:
                self._c_starts[:, :, -1] = FAR
                self._c_edges[:, :, -1] = 0.0
                self._c_inverse[:, :, -1] = 0.0
                self._c_radii[:, -1] = self.radius
                return
            if robot.footprint is None:
                local = edges = np.zeros(1, dtype=complex)
            else:
                local = as_complex(convex_ccw(robot.footprint.vertices, "robot footprint"))
                edges = np.roll(local, -1) - local
            pad = (0, self._width - len(local))
            self._robot_local = (np.pad(local, pad, mode="edge"), np.pad(edges, pad, mode="edge"))
            self._c_inverse[:, :, -1] = inverse_squares(self._robot_local[1])[:, None]
            self._c_radii[:, -1] = self.radius + (0.0 if robot.footprint is not None else robot.radius)
            self._robot_starts, self._robot_edges = self._c_starts[:, :, -1], self._c_edges[:, :, -1]
        if robot is None:
            return
        local, edges = self._robot_local
        turn = complex(math.cos(robot.yaw), math.sin(robot.yaw))
        self._robot_starts[:] = (local * turn + complex(robot.x, robot.y))[:, None]
        self._robot_edges[:] = (edges * turn)[:, None]

    def _perceive(self, elapsed: float, robot: RobotState | None) -> None:
        """Who sees the robot now; curious people's state and clocks move on by ``elapsed`` s. Without a
        robot nobody sees one, and a curious person on its way to it goes back to its route."""
        p = self.params
        curious = self.behaviour == CURIOUS
        if robot is None or self._last_robot is None:
            self._aware[:] = False
            self._curious[curious & (self._curious == _APPROACHING)] = _WALKING
        else:
            gap, normal = self._last_robot
            toward = -normal
            in_view = np.abs(np.angle(toward * np.exp(-1j * self._heading))) <= p.view_half_angle
            reach = np.where(curious, p.curious_range, p.scared_range)
            seen = (gap <= reach) & (in_view | self._aware) & np.isin(self.behaviour, (CURIOUS, SCARED))
            if seen.any() and self._walls is not None:
                robot_side = self._z - normal * (gap + self.radius)  # the footprint's nearest point
                sight = np.flatnonzero(seen)
                seen[sight[self._walls.blocks(self._z[sight], robot_side[sight])]] = False
            self._aware = seen
            approaching = curious & (self._curious == _APPROACHING)
            self._curious_time[approaching] += elapsed
            self._dwell_time[approaching & (np.abs(gap - p.curious_stop_gap) <= 0.3)] += elapsed
            done = approaching & ((self._dwell_time >= p.curious_dwell) | (self._curious_time >= p.curious_max))
            self._curious[done] = _SATISFIED
            self._curious[curious & (self._curious == _WALKING) & seen] = _APPROACHING
            standing = (self._curious == _APPROACHING) & (np.abs(self._v) <= 0.1)
            self._heading = np.where(standing, np.angle(toward), self._heading)
        approaching = self._curious == _APPROACHING
        self._approaching = np.flatnonzero(approaching)
        self._any_approaching = bool(approaching.any())
        self._set_tolerance()
        self._robot_offset = np.where((self.behaviour == IMPASSIVE) | approaching, FAR, 0.0)
        self._scared_aware = (self._aware & (self.behaviour == SCARED)).astype(float)
        self._any_scared_aware = bool(self._scared_aware.any())

    def _curious_desire(self, desired: np.ndarray) -> np.ndarray:
        """Curious people going to the robot head for its nearest point, slowing to a stop at
        ``curious_stop_gap`` (and stepping back inside it); everyone else keeps ``desired``."""
        p = self.params
        gap, normal = self._last_robot  # type: ignore[misc]
        who = self._approaching
        ramp = (gap[who] - p.curious_stop_gap) * (1.0 / p.curious_slowdown)
        np.maximum(ramp, -1.0, out=ramp)
        np.minimum(ramp, 1.0, out=ramp)
        ramp *= self.desired_speed[who]
        desired[who] = normal[who] * -ramp
        return desired
