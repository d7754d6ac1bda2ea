"""End to end: ``lpbench trial --json`` with the real simulator, global planner and local planners."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from lpbench_pybullet.params import SimulatorParams

from lpbench_core.scenario import RunSettings

WORLDS = ("playground", "office", "warehouse")
ARRIVED = RunSettings().xy_goal_tolerance + 5 * SimulatorParams().localisation_noise_xy
"""How far (m) from the goal the robot may truly end: the goal is judged on its localised pose."""


def trial(*args: str) -> dict:
    proc = subprocess.run([sys.executable, "-m", "lpbench_core", "trial", *args, "--json"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["dwb", "teb"])
@pytest.mark.parametrize("world", WORLDS)
def test_both_planners_reach_the_goal_of_every_static_world(world, planner):
    result = trial("--world", world, "--variant", "static", "--planner", planner)
    assert result["outcome"] == "succeeded", result["message"]
    metrics = result["metrics"]
    assert metrics["collisions"] == 0 and metrics["final_position_accuracy"] <= ARRIVED
    assert result["planner_cycle_ms"]["p95"] > 0 and result["real_time_factor"] > 1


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
