"""The band optimisation as a nonlinear program, built once per band size and solved with IPOPT.

Decision variables: the N-2 inner poses ``(x, y, theta)`` (``map``, m, rad) and the N-1 intervals ``dT`` (s).
Parameters (changing every cycle, so one symbolic problem serves all cycles): start and goal poses,
the measured velocity at the start, whether the band must stop at its goal, ``k`` obstacle points per
inner pose, a via-point (with an on/off weight) per inner pose and, in the problems built for tracked
people (``ProblemSpec.dynamic_obstacles`` > 0), the time at each inner pose and that many dynamic
obstacles, each a position, a velocity and a radius (unused slots hold an obstacle 1 km away that stands
still, which costs nothing). Last come the planner's limits, weights and distances
(:attr:`ProblemSpec.numbers`): they enter the objective as symbols, so a problem is built once per band
size and :class:`ProblemShape` (which terms the objective has, the obstacle slots, the footprint model,
IPOPT's options), and parameter sets that differ only in numbers, as a tuning run's candidates do, share
it with the same bits as a problem built for each. The problem without dynamic obstacles is exactly the
problem lpbench's TEB solved before it had them.

Hard constraints are only those that can never conflict with the robot's situation:

- the start pose (the robot's) and the goal pose (the local goal) are fixed: they are parameters, not
  variables;
- every ``dT`` is bounded below by :data:`DT_MIN` > 0, so velocities stay finite.

Everything else is a weighted squared penalty, as in teb: the robot may start closer to an obstacle than
``min_obstacle_dist``, faster than a limit (odometry noise, a lowered limit) or off the non-holonomic arc,
and hard constraints would then make the problem infeasible where a penalty still yields the best
compromise. Per pose pair i -> i+1 with ``d = p_{i+1} - p_i``:

- time: ``weight_optimaltime * dT_i²`` (teb's time-optimal edge; with intervals kept near ``dt_ref`` by the
  resizing this minimises the band's duration);
- non-holonomic arc: ``weight_kinematics_nh * ((cos th_i + cos th_{i+1}) d_y - (sin th_i + sin th_{i+1}) d_x)²``;
- forward drive: ``weight_kinematics_forward_drive * max(0, -d . (cos th_i, sin th_i))²``;
- velocity: ``v_i = d . (cos th_m, sin th_m) / dT_i`` with the mid heading ``th_m`` (the signed arc chord
  when the arc condition holds), ``omega_i = (th_{i+1} - th_i) / dT_i``, penalised outside
  ``[-max_vel_x_backwards, max_vel_x]`` and ``[-max_vel_theta, max_vel_theta]`` shrunk by ``penalty_epsilon``;
- acceleration: ``(v_{i+1} - v_i) / ((dT_i + dT_{i+1}) / 2)``, from the measured velocity over ``dT_0`` at
  the start and to zero over the last ``dT`` at a stopping goal, penalised outside ``±acc_lim`` (shrunk);
- turning radius (car-like only, ``min_turning_radius`` > 0): ``max(0, r_min |dth| - |d|)²``;
- shortest path: ``weight_shortest_path * |d|²``;
- obstacles: for each inner pose and obstacle point, with ``dist`` the distance from the footprint model
  and ``pen = max(0, min_obstacle_dist + penalty_epsilon - dist)``, ``weight_obstacle * pen²`` (with an
  ``obstacle_cost_exponent`` ``e`` other than 1, teb's ``weight_obstacle * (min_obstacle_dist *
  (pen / min_obstacle_dist)^e)²``) and, when ``inflation_dist > min_obstacle_dist``,
  ``weight_inflation * max(0, inflation_dist - dist)²``;
- via-points: ``weight_viapoint * |p_j - via_j|²`` for the inner poses a via-point is attached to;
- dynamic obstacles (teb's ``EdgeDynamicObstacle``, every inner pose with every dynamic obstacle): the
  obstacle at ``c`` moving at ``u`` with radius ``R`` is predicted at constant velocity to
  ``c + u t_j`` at inner pose ``j``, where ``t_j = dT_0 + ... + dT_{j-1}`` is the band's time to that pose;
  with ``dist`` the distance from the footprint model at pose ``j`` to that point less ``R``,
  ``weight_dynamic_obstacle * max(0, min_obstacle_dist + penalty_epsilon - dist)²`` plus
  ``weight_dynamic_obstacle_inflation * max(0, dynamic_obstacle_inflation_dist - dist)²`` (the second
  always, as in teb's edge, not only when the inflation distance exceeds ``min_obstacle_dist``).
  As in teb, which builds the edge with the time the band takes to the pose, ``t_j`` is a parameter of
  the solve: the sum of the band's intervals before the pose as they stand when the solve starts; each
  outer round (a new solve) takes the new intervals. The term therefore moves the poses, not the timing.
  (Making ``t_j`` the sum of the interval variables inside the problem was tried: it tripled the time to
  build a problem, and on a crossing the solver used the timing to race a person to the local goal ahead
  of them, and lost.)
- preferred turning direction (teb's ``EdgePreferRotDir``, only in the problems an oscillation recovery
  solves, :mod:`lpbench_teb.oscillation`): with the direction ``r`` a parameter (+1 left, -1 right),
  ``weight_prefer_rotdir * max(0, -r * dth_i)²`` for the first :data:`PREFERRED_TURNS` rotations, ``dth_i``
  wrapped into (-pi, pi].
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass, fields

import casadi as ca
import numpy as np

from lpbench_core.geometry import FloatArray

from .band import Band
from .config import Limits, Weights
from .footprint import Capsule
from .obstacles import FAR

DT_MIN = 0.01
"""Lower bound (s) of every time interval."""

SOLVED = 0
STOPPED_EARLY = 1
FAILED = 2
_SOLVED_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
_EARLY_STATUSES = ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded")
PREFERRED_TURNS = 3
"""Rotations at the start of the band a preferred turning direction applies to (teb's)."""
PERSON_FIELDS = 5
"""Columns of a dynamic obstacle: x, y (m, ``map``), vx, vy (m/s, ``map``), radius (m)."""


@dataclass(frozen=True)
class ProblemShape:
    """What a symbolic problem is built from besides its size: the footprint model, the obstacle slots,
    which optional terms the objective has, and IPOPT's settings. Limits, weights and distances are not
    part of it: they are parameters of every solve, so parameter sets that differ only in them (a tuning
    run's candidates) share the problems a process has built."""

    footprint: tuple[Capsule, ...]
    obstacles_per_pose: int
    dynamic_obstacles: int
    shortest_path: bool
    """Whether the objective has teb's shortest-path term (``weight_shortest_path`` > 0)."""
    turning_radius: bool
    """Whether it has the turning-radius term (``min_turning_radius`` > 0: a car-like robot)."""
    inflation: bool
    """Whether it has the inflation term (``inflation_dist`` > ``min_obstacle_dist``)."""
    obstacle_cost_exponent: bool
    """Whether the obstacle penalty is raised to teb's ``obstacle_cost_exponent`` (other than 1, with a
    positive ``min_obstacle_dist``)."""
    dynamic_inflation: bool
    """Whether it has the dynamic obstacles' inflation term (``weight_dynamic_obstacle_inflation`` > 0)."""
    preferred_turn: bool
    """Whether it has teb's preferred turning direction (during an oscillation recovery)."""
    max_iter: int
    max_cpu_time: float
    hessian_approximation: str


@dataclass(frozen=True)
class ProblemSpec:
    """Everything a problem depends on apart from its size: limits, weights, obstacle model, solver settings."""

    limits: Limits
    weights: Weights
    penalty_epsilon: float
    min_obstacle_dist: float
    inflation_dist: float
    dynamic_obstacle_inflation_dist: float
    obstacle_cost_exponent: float
    footprint: tuple[Capsule, ...]
    obstacles_per_pose: int
    dynamic_obstacles: int
    """Dynamic-obstacle slots of the problem; 0 for the problem without them (no tracked people)."""
    max_iter: int
    max_cpu_time: float
    hessian_approximation: str
    preferred_turn: bool = False
    """Whether the band is made to prefer a turning direction (the problems of an oscillation recovery)."""

    @functools.cached_property
    def shape(self) -> ProblemShape:
        """The symbolic problem this spec is solved with."""
        return ProblemShape(
            footprint=self.footprint,
            obstacles_per_pose=self.obstacles_per_pose,
            dynamic_obstacles=self.dynamic_obstacles,
            shortest_path=self.weights.shortest_path > 0.0,
            turning_radius=self.limits.min_turning_radius > 0.0,
            inflation=self.inflation_dist > self.min_obstacle_dist,
            obstacle_cost_exponent=self.obstacle_cost_exponent != 1.0 and self.min_obstacle_dist > 0.0,
            dynamic_inflation=self.weights.dynamic_obstacle_inflation > 0.0,
            preferred_turn=self.preferred_turn,
            max_iter=self.max_iter,
            max_cpu_time=self.max_cpu_time,
            hessian_approximation=self.hessian_approximation,
        )

    def with_obstacle_weights_times(self, multiplier: float) -> ProblemSpec:
        """This spec with ``weight_obstacle`` and ``weight_dynamic_obstacle`` times ``multiplier`` (teb's
        weight adaptation; the inflation weights stay): the same problem, other numbers."""
        w = self.weights
        weights = dataclasses.replace(w, obstacle=w.obstacle * multiplier,
                                      dynamic_obstacle=w.dynamic_obstacle * multiplier)
        return dataclasses.replace(self, weights=weights)

    @functools.cached_property
    def numbers(self) -> FloatArray:
        """The limits, the weights (in their fields' order), ``penalty_epsilon``, ``min_obstacle_dist``,
        ``inflation_dist``, ``dynamic_obstacle_inflation_dist`` and ``obstacle_cost_exponent``: the last
        parameters of every solve."""
        scalars = [getattr(self, name) for name in _SCALARS]
        return np.array([*_values(self.limits), *_values(self.weights), *scalars], dtype=float)


_SCALARS = ("penalty_epsilon", "min_obstacle_dist", "inflation_dist", "dynamic_obstacle_inflation_dist",
            "obstacle_cost_exponent")


def _values(settings: Limits | Weights) -> list[float]:
    """The fields of ``settings``, in their order."""
    return [getattr(settings, f.name) for f in fields(settings)]


def _symbolic_spec(shape: ProblemShape) -> tuple[ProblemSpec, ca.SX]:
    """A spec of ``shape`` whose numbers are symbols, and the vector of them in :attr:`ProblemSpec.numbers`
    order. The objective is built from it exactly as from numbers, so a solve gives the same bits."""
    limits = ca.SX.sym("limits", len(fields(Limits)))
    weights = ca.SX.sym("weights", len(fields(Weights)))
    scalars = ca.SX.sym("scalars", len(_SCALARS))
    spec = ProblemSpec(
        Limits(*ca.vertsplit(limits)),
        Weights(*ca.vertsplit(weights)),
        *ca.vertsplit(scalars),
        footprint=shape.footprint,
        obstacles_per_pose=shape.obstacles_per_pose,
        dynamic_obstacles=shape.dynamic_obstacles,
        max_iter=shape.max_iter,
        max_cpu_time=shape.max_cpu_time,
        hessian_approximation=shape.hessian_approximation,
        preferred_turn=shape.preferred_turn,
    )
    return spec, ca.vertcat(limits, weights, scalars)


@dataclass(frozen=True)
class CostTerms:
    """The parts of a band's objective that teb's choice among bands in several homotopy classes weighs
    apart: the time term (``weight_optimaltime`` times the sum of the squared intervals), the obstacle
    terms (static and dynamic, with their inflation) and the via-point term."""

    time: float
    obstacles: float
    via: float


@dataclass(frozen=True)
class Solution:
    """One IPOPT solve: the optimised band, a status code (:data:`SOLVED`, :data:`STOPPED_EARLY` — the
    last iterate is used — or :data:`FAILED`), the IPOPT status text, iterations, objective, wall time (s),
    and the objective's :class:`CostTerms` at the optimised band when they were asked for."""

    band: Band
    status: int
    message: str
    iterations: int
    cost: float
    solve_time: float
    terms: CostTerms | None = None


def _interval_penalty(value: ca.SX, low: ca.SX, high: ca.SX, eps: ca.SX) -> ca.SX:
    """How far ``value`` lies outside ``[low + eps, high - eps]`` (teb's penaltyBoundToInterval)."""
    return ca.fmax(0, value - (high - eps)) + ca.fmax(0, (low + eps) - value)


def _capsule_distance(px: ca.SX, py: ca.SX, capsule: Capsule) -> ca.SX:
    """Distance (m) from points given in ``base_link`` to a capsule."""
    (ax, ay), (bx, by) = capsule.a, capsule.b
    ux, uy = bx - ax, by - ay
    length2 = ux * ux + uy * uy
    rx, ry = px - ax, py - ay
    if length2 > 0.0:
        t = ca.fmin(ca.fmax((rx * ux + ry * uy) / length2, 0), 1)
        rx, ry = rx - t * ux, ry - t * uy
    return ca.sqrt(rx * rx + ry * ry + 1e-12) - capsule.r


class _Objective:
    """The objective's terms for problems of ``shape``, built from :attr:`spec`: a spec of that shape whose
    limits, weights and distances are the symbols :attr:`settings`."""

    def __init__(self, shape: ProblemShape) -> None:
        self.shape = shape
        self.spec, self.settings = _symbolic_spec(shape)

    def motion(self, x: ca.SX, y: ca.SX, th: ca.SX, dt: ca.SX, vel0: ca.SX, stop: ca.SX) -> ca.SX:
        lim, w, eps = self.spec.limits, self.spec.weights, self.spec.penalty_epsilon
        dx, dy, dth = ca.diff(x), ca.diff(y), ca.diff(th)
        c0, s0 = ca.cos(th[:-1]), ca.sin(th[:-1])
        c1, s1 = ca.cos(th[1:]), ca.sin(th[1:])
        mid = (th[:-1] + th[1:]) / 2
        v = (dx * ca.cos(mid) + dy * ca.sin(mid)) / dt
        omega = dth / dt
        mean_dt = (dt[:-1] + dt[1:]) / 2
        acc_v = ca.vertcat((v[0] - vel0[0]) / dt[0], ca.diff(v) / mean_dt, stop * (-v[-1]) / dt[-1])
        acc_w = ca.vertcat((omega[0] - vel0[1]) / dt[0], ca.diff(omega) / mean_dt, stop * (-omega[-1]) / dt[-1])
        cost = w.optimaltime * ca.sumsqr(dt)
        cost += w.kinematics_nh * ca.sumsqr((c0 + c1) * dy - (s0 + s1) * dx)
        cost += w.kinematics_forward_drive * ca.sumsqr(ca.fmax(0, -(dx * c0 + dy * s0)))
        cost += w.max_vel_x * ca.sumsqr(_interval_penalty(v, -lim.max_vel_x_backwards, lim.max_vel_x, eps))
        cost += w.max_vel_theta * ca.sumsqr(_interval_penalty(omega, -lim.max_vel_theta, lim.max_vel_theta, eps))
        cost += w.acc_lim_x * ca.sumsqr(_interval_penalty(acc_v, -lim.acc_lim_x, lim.acc_lim_x, eps))
        cost += w.acc_lim_theta * ca.sumsqr(_interval_penalty(acc_w, -lim.acc_lim_theta, lim.acc_lim_theta, eps))
        if self.shape.shortest_path:
            cost += w.shortest_path * ca.sumsqr(ca.vertcat(dx, dy))
        if self.shape.turning_radius:
            arc = ca.sqrt(dx * dx + dy * dy + 1e-12)
            turn = ca.sqrt(dth * dth + 1e-12)
            cost += w.kinematics_turning_radius * ca.sumsqr(ca.fmax(0, lim.min_turning_radius * turn - arc))
        return cost

    def _footprint_distance(self, x: ca.SX, y: ca.SX, th: ca.SX, px: ca.SX, py: ca.SX) -> ca.SX:
        """Distance (m) from the footprint model at each inner pose (``x``, ``y``, ``th``: (M,)) to the
        ``map`` points ``px``, ``py`` (M, K) of that pose's row."""
        k = px.shape[1]
        ox, oy = px - ca.repmat(x, 1, k), py - ca.repmat(y, 1, k)
        c, s = ca.repmat(ca.cos(th), 1, k), ca.repmat(ca.sin(th), 1, k)
        local_x, local_y = c * ox + s * oy, -s * ox + c * oy
        dist = _capsule_distance(local_x, local_y, self.spec.footprint[0])
        for capsule in self.spec.footprint[1:]:
            dist = ca.fmin(dist, _capsule_distance(local_x, local_y, capsule))
        return dist

    def obstacles(self, x: ca.SX, y: ca.SX, th: ca.SX, obstacles: ca.SX) -> ca.SX:
        spec, w = self.spec, self.spec.weights
        k = spec.obstacles_per_pose
        dist = self._footprint_distance(x, y, th, obstacles[:, :k], obstacles[:, k:])
        penalty = ca.fmax(0, spec.min_obstacle_dist + spec.penalty_epsilon - dist)
        if self.shape.obstacle_cost_exponent:
            penalty = spec.min_obstacle_dist * (penalty / spec.min_obstacle_dist) ** spec.obstacle_cost_exponent
        cost = w.obstacle * ca.sumsqr(penalty)
        if self.shape.inflation:
            cost += w.inflation * ca.sumsqr(ca.fmax(0, spec.inflation_dist - dist))
        return cost

    def dynamic_obstacles(self, x: ca.SX, y: ca.SX, th: ca.SX, t: ca.SX, people: ca.SX) -> ca.SX:
        """teb's dynamic-obstacle edge for every inner pose and every slot of ``people`` (the table of
        ``spec.dynamic_obstacles`` rows x, y, vx, vy, radius, stacked column by column): each obstacle
        predicted at constant velocity to the time ``t`` (M,) s at which the band reaches the pose."""
        spec, w = self.spec, self.spec.weights
        m, d = x.shape[0], spec.dynamic_obstacles
        table = ca.reshape(people, d, PERSON_FIELDS)
        px = ca.repmat(table[:, 0].T, m, 1) + ca.mtimes(t, table[:, 2].T)
        py = ca.repmat(table[:, 1].T, m, 1) + ca.mtimes(t, table[:, 3].T)
        dist = self._footprint_distance(x, y, th, px, py) - ca.repmat(table[:, 4].T, m, 1)
        cost = w.dynamic_obstacle * ca.sumsqr(ca.fmax(0, spec.min_obstacle_dist + spec.penalty_epsilon - dist))
        if self.shape.dynamic_inflation:
            cost += w.dynamic_obstacle_inflation * ca.sumsqr(ca.fmax(0, spec.dynamic_obstacle_inflation_dist - dist))
        return cost

    def preferred_turn(self, th: ca.SX, direction: ca.SX) -> ca.SX:
        """teb's preferred turning direction on the band's first :data:`PREFERRED_TURNS` rotations (headings
        ``th`` of all poses, start included): ``direction`` +1 penalises turns to the right, -1 to the left."""
        k = min(PREFERRED_TURNS, th.shape[0] - 1)
        dth = th[1 : k + 1] - th[:k]
        dth = ca.atan2(ca.sin(dth), ca.cos(dth))
        return self.spec.weights.prefer_rotdir * ca.sumsqr(ca.fmax(0, -direction * dth))


def _nlp(shape: ProblemShape, size: int) -> tuple[dict[str, ca.SX], ca.SX]:
    """The NLP of the problem of ``shape`` for bands of ``size`` poses (variables ``x``, parameters ``p``,
    objective ``f``), and the :class:`CostTerms` of its objective as an SX vector."""
    objective = _Objective(shape)
    m, k = size - 2, shape.obstacles_per_pose
    q = ca.SX.sym("q", 3 * m)
    dt = ca.SX.sym("dt", size - 1)
    start, goal, vel0 = ca.SX.sym("start", 3), ca.SX.sym("goal", 3), ca.SX.sym("vel0", 2)
    stop = ca.SX.sym("stop")
    obstacles = ca.SX.sym("obstacles", m * k * 2)
    via = ca.SX.sym("via", m * 2)
    via_on = ca.SX.sym("via_on", m)
    x = ca.vertcat(start[0], q[:m], goal[0])
    y = ca.vertcat(start[1], q[m : 2 * m], goal[1])
    th = ca.vertcat(start[2], q[2 * m :], goal[2])
    cost = objective.motion(x, y, th, dt, vel0, stop)
    obstacle_cost = objective.obstacles(q[:m], q[m : 2 * m], q[2 * m :], ca.reshape(obstacles, m, 2 * k))
    cost += obstacle_cost
    w = objective.spec.weights
    via_cost = w.viapoint * ca.sum1(via_on * ((q[:m] - via[:m]) ** 2 + (q[m : 2 * m] - via[m:]) ** 2))
    cost += via_cost
    parameters = [start, goal, vel0, stop, obstacles, via, via_on]
    if shape.dynamic_obstacles > 0:
        times = ca.SX.sym("times", m)
        people = ca.SX.sym("people", shape.dynamic_obstacles * PERSON_FIELDS)
        dynamic_cost = objective.dynamic_obstacles(q[:m], q[m : 2 * m], q[2 * m :], times, people)
        cost += dynamic_cost
        obstacle_cost += dynamic_cost
        parameters += [times, people]
    if shape.preferred_turn:
        direction = ca.SX.sym("direction")
        cost += objective.preferred_turn(th, direction)
        parameters.append(direction)
    parameters.append(objective.settings)
    terms = ca.vertcat(w.optimaltime * ca.sumsqr(dt), obstacle_cost, via_cost)
    return {"x": ca.vertcat(q, dt), "p": ca.vertcat(*parameters), "f": cost}, terms


@functools.lru_cache(maxsize=None)
def built_cost_terms(shape: ProblemShape, size: int) -> ca.Function:
    """The :class:`CostTerms` of the problem of ``shape`` for bands of ``size`` poses, as a function of its
    variables and parameters (built once per process, when a band's terms are first asked for)."""
    nlp, terms = _nlp(shape, size)
    return ca.Function(f"teb_terms_{size}", [nlp["x"], nlp["p"]], [terms])


@functools.lru_cache(maxsize=None)
def built_solver(shape: ProblemShape, size: int) -> tuple[ca.Function, ca.DM]:
    """The IPOPT solver of the problem of ``shape`` for bands of ``size`` poses, and the lower bounds of its
    variables (converted for the solver once: converting takes tens of µs); built once per process
    (building takes tens of ms)."""
    nlp, _ = _nlp(shape, size)
    m = size - 2
    options = {
        "print_time": False,
        "error_on_fail": False,
        "calc_lam_p": False,  # the multipliers of the parameters: a gradient evaluation per solve, never read
        "ipopt": {
            "print_level": 0,
            "sb": "yes",
            "max_iter": shape.max_iter,
            "max_cpu_time": shape.max_cpu_time,
            "linear_solver": "mumps",
            "hessian_approximation": shape.hessian_approximation,
            "warm_start_init_point": "yes",
            "mu_init": 1e-3,
            "tol": 1e-2,
            "acceptable_tol": 1.0,
            "acceptable_obj_change_tol": 1e-3,
            "acceptable_iter": 1,
        },
    }
    solver = ca.nlpsol(f"teb_{size}", "ipopt", nlp, options)
    return solver, ca.DM(np.concatenate([np.full(3 * m, -np.inf), np.full(size - 1, DT_MIN)]))


class BandProblem:
    """The NLP for bands of ``size`` poses (``size`` >= 3) with ``spec``'s settings: the problem of
    ``spec.shape`` and ``size`` (built once per process), solved with ``spec.numbers`` as parameters."""

    def __init__(self, spec: ProblemSpec, size: int) -> None:
        if size < 3:
            raise ValueError("a band needs at least three poses")
        self.spec, self.size = spec, size
        self._solver, self._lbx = built_solver(spec.shape, size)

    def solve(
        self,
        band: Band,
        velocity: tuple[float, float],
        stop_at_goal: bool,
        obstacles: FloatArray,
        via: FloatArray,
        via_on: FloatArray,
        people: FloatArray | None = None,
        turn: int = 0,
        with_terms: bool = False,
    ) -> Solution:
        """Optimise ``band`` (its inner poses and intervals are the initial guess, its ends are fixed).

        ``velocity`` is the measured (v, omega) at the start (m/s, rad/s); ``obstacles`` (N-2, k, 2) and
        ``via`` (N-2, 2) are ``map`` points per inner pose, ``via_on`` (N-2,) 1 where a via-point applies;
        ``people`` (at most ``spec.dynamic_obstacles`` rows of x, y (m), vx, vy (m/s), radius (m) in
        ``map``, now) the dynamic obstacles of a problem built with slots for them, predicted to the times
        of ``band``'s poses; ``turn`` the direction (+1 left, -1 right) a problem built with the preferred
        turning direction prefers. ``with_terms`` adds the objective's :class:`CostTerms` to a finite
        solution.
        """
        if len(band) != self.size:
            raise ValueError(f"band of {len(band)} poses given to the problem for {self.size}")
        m = self.size - 2
        x0 = np.concatenate([band.poses[1:-1].T.ravel(), band.dts])
        parts = [
            band.poses[0],
            band.poses[-1],
            velocity,
            [1.0 if stop_at_goal else 0.0],
            obstacles.transpose(2, 1, 0).ravel(),  # the (N-2, 2k) table [x of the k slots | y of them], by column
            via.ravel(order="F"),
            via_on,
        ]
        if self.spec.dynamic_obstacles > 0:
            parts.append(band.times[1:-1])
            parts.append(dynamic_slots(people, self.spec.dynamic_obstacles, band.poses[0]).ravel(order="F"))
        elif people is not None and len(people):
            raise ValueError("dynamic obstacles given to a problem built without slots for them")
        if self.spec.preferred_turn:
            parts.append([float(turn)])
        elif turn:
            raise ValueError("a turning direction given to a problem built without the preferred turn")
        parts.append(self.spec.numbers)
        p = np.concatenate(parts)
        began = time.perf_counter()
        result = self._solver(x0=x0, p=p, lbx=self._lbx)
        elapsed = time.perf_counter() - began
        stats = self._solver.stats()
        message = str(stats.get("return_status", "unknown"))
        z = result["x"].full().ravel()
        cost = float(result["f"])
        finite = math.isfinite(cost) and bool(np.isfinite(z).all())
        if message in _SOLVED_STATUSES and finite:
            status = SOLVED
        elif message in _EARLY_STATUSES and finite:
            status = STOPPED_EARLY
        else:
            status = FAILED
        poses = band.poses.copy()
        if finite:
            poses[1:-1] = z[: 3 * m].reshape(3, m).T
        dts = z[3 * m :] if finite else band.dts
        terms = None
        if with_terms and finite:
            terms = CostTerms(*built_cost_terms(self.spec.shape, self.size)(z, p).full().ravel().tolist())
        return Solution(Band(poses, dts), status, message, int(stats.get("iter_count", 0)), cost, elapsed, terms)


def dynamic_slots(people: FloatArray | None, slots: int, start: FloatArray) -> FloatArray:
    """The (``slots``, :data:`PERSON_FIELDS`) table of a problem's dynamic obstacles: the rows of ``people``
    (x, y, vx, vy, radius), then fillers :data:`~lpbench_teb.obstacles.FAR` m from the band's ``start``
    that stand still and have no radius."""
    rows = np.empty((0, PERSON_FIELDS)) if people is None else np.asarray(people, dtype=float)
    rows = rows.reshape(-1, PERSON_FIELDS)
    if len(rows) > slots:
        raise ValueError(f"{len(rows)} dynamic obstacles given to a problem with {slots} slots")
    filler = np.zeros((slots - len(rows), PERSON_FIELDS))
    filler[:, 0], filler[:, 1] = start[0] + FAR, start[1]
    return np.vstack([rows, filler])


def predicted_positions(people: FloatArray, times: FloatArray) -> FloatArray:
    """Where the dynamic obstacles ``people`` (P, :data:`PERSON_FIELDS`) are at ``times`` (K,) s from now,
    walking on at their velocity: (K, P, 2) in ``map`` (m)."""
    return people[None, :, :2] + np.asarray(times, dtype=float)[:, None, None] * people[None, :, 2:4]
