"""Parameter sets that differ only in limits, weights and distances share the band problems a process has
built (a tuning run's candidates build none after the first), and each still gets its own results: real
IPOPT solves, compared bit for bit with those of a solver built afresh for the same spec."""

from __future__ import annotations

from typing import Any

import numpy as np

from lpbench_core.robot import RobotModel
from lpbench_teb.band import Band
from lpbench_teb.config import DEFAULTS
from lpbench_teb.plugin import make_teb
from lpbench_teb.problem import BandProblem, ProblemSpec, Solution, built_solver

SIZE = 12
"""Poses per band (a size no other test builds with these settings)."""


def spec_of(robot: RobotModel, **params: Any) -> ProblemSpec:
    return make_teb({**DEFAULTS, "min_samples": SIZE, "max_samples": SIZE, **params}, robot).spec


def solve(spec: ProblemSpec) -> Solution:
    """A straight 3 m band from rest to a stop past an obstacle point 0.3 m beside its middle."""
    band = Band(np.linspace([0.0, 0.0, 0.0], [3.0, 0.0, 0.0], SIZE), np.full(SIZE - 1, 0.3))
    inner = SIZE - 2
    obstacles = np.broadcast_to([1.5, 0.3], (inner, spec.obstacles_per_pose, 2)).copy()
    return BandProblem(spec, SIZE).solve(band, (0.0, 0.0), True, obstacles, np.zeros((inner, 2)), np.zeros(inner))


def bits(solution: Solution) -> tuple[bytes, bytes, float, int]:
    return solution.band.poses.tobytes(), solution.band.dts.tobytes(), solution.cost, solution.iterations


def test_specs_differing_only_in_numbers_share_a_solver_and_keep_their_own_results(robot):
    first = spec_of(robot)
    other = spec_of(robot, weight_obstacle=7.0, weight_optimaltime=3.0, max_vel_x=0.6, min_obstacle_dist=0.4)
    assert first.shape == other.shape and first != other
    built_solver.cache_clear()
    of_first = solve(first)
    built = built_solver.cache_info().currsize
    of_other = solve(other)
    assert built_solver.cache_info().currsize == built  # no new solver for the other spec
    assert bits(of_other) != bits(of_first)
    built_solver.cache_clear()
    assert bits(solve(other)) == bits(of_other)  # a solver built for ``other`` alone gives the same bits


def test_a_spec_with_another_term_or_solver_setting_gets_its_own_solver(robot):
    """The terms an objective has, and IPOPT's options, are part of the problem, not its parameters."""
    plain = spec_of(robot)
    shapes = {
        spec_of(robot, weight_shortest_path=1.0).shape,
        spec_of(robot, min_turning_radius=0.5).shape,
        spec_of(robot, inflation_dist=0.1).shape,  # not beyond min_obstacle_dist: no inflation term
        spec_of(robot, no_inner_iterations=7).shape,
        spec_of(robot, obstacles_per_pose=3).shape,
    }
    assert plain.shape not in shapes and len(shapes) == 5
