"""Terms of the band's objective, with real IPOPT solves of the band problem: the via-point term
(``weight_viapoint * |p_j - via_j|²``) and the car-like turning-radius term
(``weight_kinematics_turning_radius * max(0, min_turning_radius |dth| - |d|)²``), each checked as a
value (the objective at the initial band, with the term and without) and as behaviour (what the optimised
band does with it and without it); the preferred turning direction of an oscillation recovery, as a
value (its behaviour is in ``test_oscillation.py``); the obstacle penalty raised to teb's
``obstacle_cost_exponent``, as a value and as behaviour; and the obstacle weights of teb's weight
adaptation, as a value."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from lpbench_core.robot import RobotModel
from lpbench_teb.band import Band
from lpbench_teb.config import DEFAULTS
from lpbench_teb.footprint import Capsule
from lpbench_teb.plugin import make_teb
from lpbench_teb.problem import BandProblem, ProblemSpec, Solution
from tests.teb.conftest import model_clearance

SIZE = 11
"""Poses per band: ten 0.3 s intervals."""
RADIUS = 1.5
"""m: the minimum turning radius, that of the quarter circle from the start to :data:`CORNER`."""
CORNER = (RADIUS, RADIUS, math.pi / 2)
"""A goal a quarter turn to the left: the quarter circle of radius :data:`RADIUS` reaches it."""
ARC_HEIGHT = 0.8
"""m the via-points' arc rises above the straight line from (0, 0) to (3, 0)."""


def spec_of(robot: RobotModel, **params: Any) -> ProblemSpec:
    """The problem spec of a TEB planner with ``params`` (bands of :data:`SIZE` poses only, so building it
    compiles one problem)."""
    return make_teb({**DEFAULTS, "min_samples": SIZE, "max_samples": SIZE, **params}, robot).spec


def straight_band(goal: tuple[float, float, float]) -> Band:
    """Poses evenly from (0, 0, 0) to ``goal``, heading included, 0.3 s apart."""
    return Band(np.linspace([0.0, 0.0, 0.0], goal, SIZE), np.full(SIZE - 1, 0.3))


def solve(spec: ProblemSpec, band: Band, via: np.ndarray | None = None, turn: int = 0,
          near: np.ndarray | None = None) -> Solution:
    """``band`` optimised from rest to a stop, with no obstacle near (every obstacle point 1 km away) but
    the one point per inner pose of ``near`` (SIZE-2, 2) when given, a via-point on every inner pose when
    ``via`` (SIZE-2, 2) is given, and the preferred turning direction ``turn`` of a spec with one."""
    inner = SIZE - 2
    points = np.full((inner, spec.obstacles_per_pose, 2), 1e3)
    if near is not None:
        points[:, 0] = near
    targets, on = (np.zeros((inner, 2)), np.zeros(inner)) if via is None else (via, np.ones(inner))
    return BandProblem(spec, SIZE).solve(band, (0.0, 0.0), True, points, targets, on, turn=turn)


def initial_cost(spec: ProblemSpec, band: Band, via: np.ndarray | None = None, turn: int = 0,
                 near: np.ndarray | None = None) -> float:
    """The objective at ``band`` itself: IPOPT stopped before its first iteration."""
    return solve(dataclasses.replace(spec, max_iter=0), band, via, turn, near).cost


def arc_via_points(band: Band) -> np.ndarray:
    """A via-point above each inner pose of a straight band along x from 0 to 3 m, on the arc
    y = ARC_HEIGHT sin(pi x / 3)."""
    x = band.poses[1:-1, 0]
    return np.column_stack([x, ARC_HEIGHT * np.sin(math.pi * x / 3.0)])


def turning_radii(band: Band) -> np.ndarray:
    """Per interval: the distance covered over the heading turned (m), as the turning-radius term sees it."""
    d = np.hypot(*np.diff(band.poses[:, :2], axis=0).T)
    return d / np.abs(np.diff(band.poses[:, 2]))


def test_the_via_point_term_is_its_weight_times_the_squared_distances(robot):
    spec = spec_of(robot, weight_viapoint=2.5)
    band = straight_band((3.0, 0.0, 0.0))
    via = arc_via_points(band)
    expected = 2.5 * float(np.sum((band.poses[1:-1, :2] - via) ** 2))  # the band lies on y = 0
    assert initial_cost(spec, band, via) - initial_cost(spec, band) == pytest.approx(expected, rel=1e-9)


def test_via_points_pull_the_band_off_its_straight_line(robot):
    spec = spec_of(robot, weight_viapoint=10.0, no_inner_iterations=100)
    band = straight_band((3.0, 0.0, 0.0))
    # Without via-points the straight band from rest to rest along its own heading is already optimal.
    free = solve(spec, band).band
    assert np.abs(free.poses[:, 1]).max() < 1e-6
    # With them it bends up to their arc: following it costs some time only, against a weight ten times
    # the time cost's; it gets up to at least 90 % of the arc's height.
    pulled = solve(spec, band, arc_via_points(band)).band
    assert pulled.poses[:, 1].max() >= 0.9 * ARC_HEIGHT
    middle = SIZE // 2
    assert pulled.poses[middle, :2] == pytest.approx([1.5, ARC_HEIGHT], abs=0.05)


def test_the_turning_radius_term_penalises_turns_tighter_than_the_minimum_radius(robot):
    band = straight_band(CORNER)
    car, free = spec_of(robot, min_turning_radius=RADIUS), spec_of(robot)
    # The straight band covers |d| = 1.5 sqrt(2) / 10 = 0.212 m per interval while turning pi / 20 rad, for
    # which a car needs 1.5 pi / 20 = 0.236 m: every interval falls short by 0.0235 m.
    d = math.hypot(RADIUS, RADIUS) / (SIZE - 1)
    dth = (math.pi / 2) / (SIZE - 1)
    expected = DEFAULTS["weight_kinematics_turning_radius"] * (SIZE - 1) * (RADIUS * dth - d) ** 2
    assert initial_cost(car, band) - initial_cost(free, band) == pytest.approx(expected, rel=1e-6)


def test_a_car_like_band_turns_no_tighter_than_the_minimum_radius(robot):
    band = straight_band(CORNER)
    tight = solve(spec_of(robot, no_inner_iterations=100), band)
    assert turning_radii(tight.band).min() < 0.5 * RADIUS  # the time-optimal band turns sharply near its ends
    car = solve(spec_of(robot, min_turning_radius=RADIUS, weight_kinematics_turning_radius=10.0,
                        no_inner_iterations=100), band)
    # The quarter circle of radius RADIUS reaches the goal turning at exactly that radius: with the term
    # weighted well above the time cost the band keeps to it, within the 5 % a shorter time buys.
    assert turning_radii(car.band).min() >= 0.95 * RADIUS


@pytest.mark.parametrize("tracked_people", [False, True], ids=["static", "with-people-slots"])
def test_the_preferred_turn_weighs_the_turns_against_it_among_the_band_s_first_three(robot, tracked_people):
    planner = make_teb({**DEFAULTS, "min_samples": SIZE, "max_samples": SIZE, "weight_prefer_rotdir": 7.0}, robot)
    plain = planner.dynamic_spec if tracked_people else planner.spec
    turning = dataclasses.replace(plain, preferred_turn=True)
    band = straight_band((3.0, 0.0, 0.0))
    band.poses[1:5, 2] = [-0.2, -0.1, 0.3, -0.4]  # rotations -0.2, +0.1, +0.4, then -0.7 (not counted) and more
    left = 7.0 * 0.2**2  # preferring left, the right turns weigh
    right = 7.0 * (0.1**2 + 0.4**2)
    base = initial_cost(plain, band)
    assert initial_cost(turning, band, turn=1) - base == pytest.approx(left, rel=1e-9)
    assert initial_cost(turning, band, turn=-1) - base == pytest.approx(right, rel=1e-9)
    with pytest.raises(ValueError, match="turning direction"):
        solve(plain, band, turn=1)


def test_the_obstacle_cost_exponent_raises_the_penalty_relative_to_min_obstacle_dist(robot):
    band = straight_band((3.0, 0.0, 0.0))
    above = np.column_stack([band.poses[1:-1, 0], np.full(SIZE - 2, 0.3)])  # 0.3 m from the line model
    linear, squared = spec_of(robot), spec_of(robot, obstacle_cost_exponent=2.0)
    penalty = DEFAULTS["min_obstacle_dist"] + DEFAULTS["penalty_epsilon"] - 0.3  # 0.3 m short
    raised = 0.5 * (penalty / 0.5) ** 2  # teb's min_obstacle_dist * (penalty / min_obstacle_dist) ^ exponent
    expected = DEFAULTS["weight_obstacle"] * (SIZE - 2) * (raised**2 - penalty**2)
    got = initial_cost(squared, band, near=above) - initial_cost(linear, band, near=above)
    assert got == pytest.approx(expected, rel=1e-9)
    # at the tutorial's exponent 4 a small shortfall costs little: the band passes nearer, and sooner
    linear_band, raised_band = (solve(spec_of(robot, obstacle_cost_exponent=e, no_inner_iterations=100), band,
                                      near=above).band for e in (1.0, 4.0))
    line = (Capsule((-0.157, 0.0), (0.157, 0.0)),)  # the default line model

    def clearance(band: Band) -> float:  # from each inner pose to its point
        return float(np.diagonal(model_clearance(band.poses[1:-1], above, line)).min())

    assert clearance(raised_band) < clearance(linear_band) - 0.1
    assert raised_band.duration < linear_band.duration


def test_weight_adaptation_multiplies_the_obstacle_weights_and_leaves_the_inflation_s(robot):
    band = straight_band((3.0, 0.0, 0.0))
    above = np.column_stack([band.poses[1:-1, 0], np.full(SIZE - 2, 0.3)])
    spec = spec_of(robot)
    adapted = spec.with_obstacle_weights_times(4.0)
    assert adapted.shape == spec.shape  # the same compiled problem, other numbers
    assert (adapted.weights.obstacle, adapted.weights.dynamic_obstacle) == (200.0, 200.0)
    assert adapted.weights.inflation == spec.weights.inflation
    penalty = DEFAULTS["min_obstacle_dist"] + DEFAULTS["penalty_epsilon"] - 0.3
    expected = 3.0 * DEFAULTS["weight_obstacle"] * (SIZE - 2) * penalty**2
    got = initial_cost(adapted, band, near=above) - initial_cost(spec, band, near=above)
    assert got == pytest.approx(expected, rel=1e-9)


def test_a_band_of_start_and_goal_alone_is_resized_to_the_fewest_poses_a_problem_takes(robot):
    """Found in a warehouse crowd trial: a short band of its two fixed poses stayed two poses, and building
    its problem raised."""
    short = Band(np.array([[0.0, 0.0, 0.0], [0.2, 0.0, 0.1]]), np.array([0.2]))
    resized = short.resized(dt_ref=0.3, dt_hysteresis=0.1, min_samples=3, max_samples=20)
    assert len(resized) == 3
    assert np.array_equal(resized.poses[[0, -1]], short.poses) and resized.dts == pytest.approx([0.1, 0.1])
    assert resized.poses[1] == pytest.approx([0.1, 0.0, 0.05])
    BandProblem(spec_of(robot), len(resized))  # builds


def test_a_band_of_start_and_goal_alone_associates_no_obstacle():
    """A band shrunk to its two fixed poses has no inner pose to pull: no points, and no fault."""
    from lpbench_core.geometry import Pose2D
    from lpbench_teb.obstacles import ObstacleField

    field = ObstacleField(np.array([[1.0, 0.2], [1.5, -0.3]]), Pose2D(0.0, 0.0), 10.0, 1.5)
    association = field.associate(np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), 4, 10)
    assert association.points.shape == (0, 4, 2)


def test_the_cost_terms_a_choice_among_bands_weighs_are_the_objective_s_time_obstacle_and_via_point_terms(robot):
    band = straight_band((3.0, 0.0, 0.0))
    inner = band.poses[1:-1]
    above = np.column_stack([inner[:, 0], np.full(SIZE - 2, 0.3)])  # 0.3 m from the line model
    via = arc_via_points(band)
    person = np.array([[1.5, -0.8, 0.0, 0.0, 0.3]])  # standing 0.8 m to the right of the middle, 0.3 m across
    spec = dataclasses.replace(spec_of(robot, max_samples=SIZE), dynamic_obstacles=1, max_iter=0)
    points = np.full((SIZE - 2, spec.obstacles_per_pose, 2), 1e3)
    points[:, 0] = above
    solution = BandProblem(spec, SIZE).solve(band, (0.0, 0.0), True, points, via, np.ones(SIZE - 2), person,
                                             with_terms=True)
    line = (Capsule((-0.157, 0.0), (0.157, 0.0)),)
    to_person = model_clearance(inner, person[:, :2], line)[:, 0] - 0.3
    d, eps, inflation = DEFAULTS["min_obstacle_dist"], DEFAULTS["penalty_epsilon"], DEFAULTS["inflation_dist"]
    static = (DEFAULTS["weight_obstacle"] * (SIZE - 2) * (d + eps - 0.3) ** 2
              + DEFAULTS["weight_inflation"] * (SIZE - 2) * (inflation - 0.3) ** 2)
    dynamic = (DEFAULTS["weight_dynamic_obstacle"] * np.sum(np.maximum(0.0, d + eps - to_person) ** 2)
               + DEFAULTS["weight_dynamic_obstacle_inflation"]
               * np.sum(np.maximum(0.0, DEFAULTS["dynamic_obstacle_inflation_dist"] - to_person) ** 2))
    assert dynamic > 0.0
    terms = solution.terms
    assert terms.time == pytest.approx(DEFAULTS["weight_optimaltime"] * (SIZE - 1) * 0.3**2, rel=1e-12)
    assert terms.obstacles == pytest.approx(static + dynamic, rel=1e-9)
    assert terms.via == pytest.approx(DEFAULTS["weight_viapoint"] * np.sum(via[:, 1] ** 2), rel=1e-9)
    assert terms.time + terms.obstacles + terms.via <= solution.cost
    assert solution.cost - (terms.time + terms.obstacles + terms.via) == pytest.approx(
        initial_cost(spec_of(robot, max_samples=SIZE), band) - terms.time, rel=1e-9)  # the rest: the motion's own
    assert BandProblem(spec, SIZE).solve(band, (0.0, 0.0), True, points, via, np.ones(SIZE - 2), person).terms is None
