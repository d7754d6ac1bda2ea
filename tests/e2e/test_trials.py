"""End to end: ``lpbench trial --json`` with the real simulator, global planner and local planners."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

WORLDS = ("playground", "office", "warehouse")
LOCALISATION_NOISE_XY = 0.01
"""Standard deviation (m) of the localisation error in x and in y, set for these trials."""
XY_GOAL_TOLERANCE = 0.25
"""The goal checker's tolerance (m) on the localised position, set for these trials."""
PLANNER_BUDGET_S = 600.0
"""Wall seconds one planner call may take: only a hang reaches it, so a slow machine costs no trial."""
SCENARIO = (f"--set=sim.localisation_noise_xy={LOCALISATION_NOISE_XY}",
            f"--set=run.xy_goal_tolerance={XY_GOAL_TOLERANCE}", f"--set=run.planner_budget={PLANNER_BUDGET_S}")
"""What these trials set explicitly, beside world, variant and planner."""
ARRIVED = XY_GOAL_TOLERANCE + 5 * LOCALISATION_NOISE_XY
"""How far (m) from the goal the robot may truly end: the goal is judged on its localised pose, which is
within 5 standard deviations of the truth (a radial error beyond that has probability exp(-12.5))."""
TRIAL_LIMIT_S = 3600.0
"""Wall seconds a trial's process may take: only a hang reaches it."""


def trial(*args: str) -> dict:
    proc = subprocess.run([sys.executable, "-m", "lpbench_core", "trial", *args, *SCENARIO, "--json"],
                          capture_output=True, text=True, timeout=TRIAL_LIMIT_S)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["dwb", "teb"])
@pytest.mark.parametrize("world", WORLDS)
def test_both_planners_reach_the_goal_of_every_static_world(world, planner):
    result = trial("--world", world, "--variant", "static", "--planner", planner)
    assert result["outcome"] == "succeeded", result["message"]
    assert result["params"]["simulator"]["localisation_noise_xy"] == LOCALISATION_NOISE_XY
    metrics = result["metrics"]
    assert metrics["collisions"] == 0 and metrics["final_position_accuracy"] <= ARRIVED
    # timings are reported, whatever the machine's speed
    assert result["planner_cycle_ms"]["p95"] > 0 and math.isfinite(result["real_time_factor"])


@pytest.mark.slow
@pytest.mark.parametrize("world", WORLDS)
def test_teb_goes_round_the_unmapped_obstacles(world):
    static = trial("--world", world, "--variant", "static", "--planner", "teb")
    unmapped = trial("--world", world, "--variant", "unmapped", "--planner", "teb")
    assert unmapped["outcome"] == "succeeded", unmapped["message"]
    assert unmapped["metrics"]["distance_travelled"] >= static["metrics"]["distance_travelled"] - 1.0


@pytest.mark.slow
def test_dwb_goes_round_the_office_obstacles():
    result = trial("--world", "office", "--variant", "unmapped", "--planner", "dwb")
    assert result["outcome"] == "succeeded", result["message"]
