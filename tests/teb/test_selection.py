"""teb's choice among bands in several homotopy classes (lpbench_teb.selection)."""

from __future__ import annotations

import math

import pytest

from lpbench_teb.band import Band
from lpbench_teb.problem import SOLVED, CostTerms, Solution
from lpbench_teb.selection import SelectionRule, is_detour, start_heading
from tests.teb.conftest import band_through

TEB_RULE = SelectionRule(obstacle_scale=100.0, via_scale=1.0, alternative_time=False, hysteresis=1.0,
                         prefer_initial=0.95)
"""teb's defaults."""


def solution(cost: float, terms: CostTerms | None, band: Band | None = None) -> Solution:
    return Solution(band or band_through((0, 0), (1, 0), (2, 0)), SOLVED, "Solve_Succeeded", 3, cost, 0.01, terms)


def test_a_band_s_cost_scales_its_obstacle_and_via_point_terms():
    solved = solution(10.0, CostTerms(time=2.0, obstacles=0.5, via=1.0))
    assert TEB_RULE.cost(solved) == pytest.approx(10.0 + 99 * 0.5)
    rule = SelectionRule(obstacle_scale=1.0, via_scale=3.0, alternative_time=False, hysteresis=1.0,
                         prefer_initial=1.0)
    assert rule.cost(solved) == pytest.approx(10.0 + 2 * 1.0)
    with pytest.raises(ValueError, match="with_terms"):
        TEB_RULE.cost(solution(10.0, None))


def test_with_the_alternative_time_cost_the_band_s_duration_replaces_its_time_term():
    band = band_through((0, 0), (1, 0), (2, 0), (3, 0))  # 1.2 s
    rule = SelectionRule(obstacle_scale=1.0, via_scale=1.0, alternative_time=True, hysteresis=1.0, prefer_initial=1.0)
    solved = solution(10.0, CostTerms(time=2.0, obstacles=0.0, via=0.0), band)
    assert rule.cost(solved) == pytest.approx(10.0 - 2.0 + 1.2)


def test_the_cheapest_band_is_chosen_with_the_last_one_s_and_the_plan_s_class_favoured():
    costs = [10.0, 10.4, 9.9]
    assert TEB_RULE.choose(costs, last_best=None, initial=None) == 2
    assert TEB_RULE.choose(costs, last_best=None, initial=1) == 1  # 10.4 x 0.95 = 9.88
    hysteresis = SelectionRule(100.0, 1.0, False, hysteresis=0.98, prefer_initial=0.95)
    assert hysteresis.choose(costs, last_best=0, initial=None) == 0  # 10 x 0.98 = 9.8
    assert hysteresis.choose(costs, last_best=0, initial=0) == 0  # the last best's factor alone
    assert hysteresis.choose([9.7, 10.4, 9.9], last_best=2, initial=None) == 0
    assert TEB_RULE.choose([1.0, 1.0], last_best=None, initial=None) == 0  # the first of equals


def test_a_band_s_start_heading_is_towards_its_first_pose_beyond_the_length():
    band = band_through((0, 0), (0.1, 0.1), (0.3, 0.5), (1.0, 0.5))
    assert start_heading(band, 0.4) == pytest.approx(math.atan2(0.5, 0.3))
    assert start_heading(band, 0.1) == pytest.approx(math.pi / 4)
    assert start_heading(band, 2.0) is None


def test_a_band_leaving_backwards_or_taking_too_long_is_a_detour():
    ahead = band_through((0, 0), (1, 0), (2, 0), (3, 0))
    behind = band_through((0, 0), (-1, 0.2), (-1, 2), (3, 0))
    aside = band_through((0, 0), (0.6, 0.6), (2, 0), (3, 0))
    short = band_through((0, 0), (0.1, 0), (0.2, 0))
    kwargs = dict(best_heading=0.0, best_duration=1.5, length=0.4, tolerance=math.pi / 2, max_ratio=3.0)
    assert not is_detour(ahead, **kwargs)
    assert is_detour(behind, **kwargs)
    assert not is_detour(aside, **kwargs)  # 45° off
    assert is_detour(aside, **{**kwargs, "tolerance": math.pi / 8})
    assert is_detour(short, **kwargs)  # too short to tell where it leaves to
    slow = band_through((0, 0), (1, 0), (2, 0), (3, 0), dt=1.6)  # 4.8 s against 1.5 s
    assert is_detour(slow, **kwargs)
    assert not is_detour(slow, **{**kwargs, "best_duration": 2.0})
    assert not is_detour(band_through((0, 0), (1, 0), (2, 0), (3, 0), dt=0.9), **{**kwargs, "best_duration": 0.2})
