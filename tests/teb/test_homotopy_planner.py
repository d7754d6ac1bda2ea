"""TEB with homotopy-class planning (``enable_homotopy_class_planning``), with real IPOPT solves on
constructed scenes (map frame = robot start frame)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.errors import UserError
from lpbench_core.geometry import Pose2D
from lpbench_core.params import read_param_file
from lpbench_core.robot import load_robot
from lpbench_teb.band import Band
from lpbench_teb.config import DEFAULTS, TebConfig
from lpbench_teb.homotopy import winding
from lpbench_teb.planner import Candidate
from lpbench_teb.plugin import lpbench_local_planners, make_teb
from tests.teb.conftest import band_through, box
from tests.teb.test_teb_params import TEB_FILE
from tests.teb.test_teb_planner import straight_path

CLASSES = {**DEFAULTS, "enable_homotopy_class_planning": True}


def room_with_box(make_box, box_y: float = 0.0) -> np.ndarray:
    """A 10 m x 5 m room and a 0.4 m box centred at (1.6, ``box_y``), across the way to (3.5, 0)."""
    return np.vstack([make_box(3.0, 0.0, 5.0, 2.5), make_box(1.6, box_y, 0.2, 0.2)])


def side_at_box(band: np.ndarray) -> int:
    """+1 when the band passes the box at x = 1.6 on its left (y > 0), -1 on its right."""
    return int(np.sign(np.interp(1.6, band[:, 0], band[:, 1])))


def commands(planner, make_obs, scene, cycles: int) -> list[tuple[float, float]]:
    """The commands of ``cycles`` cycles from a robot standing at the origin, towards (3.5, 0)."""
    planner.set_plan(straight_path(3.5), Pose2D(3.5, 0.0), None)
    out = []
    for _ in range(cycles):
        twist = planner.compute(make_obs(scene, Pose2D(0.0, 0.0)))
        out.append((twist.vx, twist.wz))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_box_across_the_way_gets_a_band_on_each_side_and_the_followed_one_is_first(robot, make_obs, make_box, seed):
    planner = make_teb(CLASSES, robot, seed=seed)
    commands(planner, make_obs, room_with_box(make_box), 3)
    bands = planner.class_bands()
    assert planner.diagnostics()["bands"] == len(bands) >= 2
    assert {side_at_box(band) for band in bands} == {1, -1}
    assert np.array_equal(bands[0][:, :3], planner.local_plan())
    assert len(bands) <= DEFAULTS["max_number_classes"]


def test_a_band_of_each_side_is_kept_from_cycle_to_cycle(robot, make_obs, make_box):
    planner = make_teb(CLASSES, robot, seed=0)
    scene = room_with_box(make_box)
    commands(planner, make_obs, scene, 1)
    first = {side_at_box(band) for band in planner.class_bands()}
    for _ in range(5):
        planner.compute(make_obs(scene, Pose2D(0.0, 0.0)))
        assert {side_at_box(band) for band in planner.class_bands()} == first == {1, -1}


def test_with_no_obstacle_on_the_way_classes_change_nothing(robot, make_obs, make_box):
    scene = make_box(3.0, 0.0, 5.0, 2.5)  # the room alone: one class
    alone = commands(make_teb(DEFAULTS, robot), make_obs, scene, 6)
    planner = make_teb(CLASSES, robot, seed=0)
    assert commands(planner, make_obs, scene, 6) == alone  # to the bit
    assert planner.diagnostics()["bands"] == 1.0 and planner.diagnostics()["switched"] == 0.0


def test_one_class_at_most_follows_the_global_plan_s_band_alone(robot, make_obs, make_box):
    scene = room_with_box(make_box, box_y=0.5)
    alone = commands(make_teb(DEFAULTS, robot), make_obs, scene, 6)
    planner = make_teb({**CLASSES, "max_number_classes": 1, "max_number_plans_in_current_class": 1}, robot, seed=0)
    assert commands(planner, make_obs, scene, 6) == alone
    assert len(planner.class_bands()) == 1


def test_the_roadmap_is_drawn_from_the_trial_s_seed(robot, make_obs, make_box):
    scene = room_with_box(make_box)
    runs = [commands(make_teb(CLASSES, robot, seed=seed), make_obs, scene, 4) for seed in (5, 5)]
    assert runs[0] == runs[1]


@pytest.mark.parametrize("box_y, seed", [(0.0, 1), (0.15, 0)])
def test_after_a_switch_the_followed_band_is_kept_for_the_switching_blocking_period(robot, make_obs, make_box,
                                                                                   box_y, seed):
    def switches(period: float) -> list[int]:
        planner = make_teb({**CLASSES, "switching_blocking_period": period}, robot, seed=seed)
        scene = room_with_box(make_box, box_y)
        planner.set_plan(straight_path(3.5), Pose2D(3.5, 0.0), None)
        out = []
        for cycle in range(10):
            planner.compute(make_obs(scene, Pose2D(0.0, 0.0), t=0.1 * cycle))
            out.append(int(planner.diagnostics()["switched"]))
        return out

    free, blocked = switches(0.0), switches(100.0)
    assert sum(free) >= 2  # with no blocking it switches, and switches again 0.1 s or more later
    first = free.index(1)
    assert blocked[: first + 1] == free[: first + 1] and sum(blocked) == 1  # the first switch, then no other


def renewed_sides(params: dict, kept_bands: dict[str, tuple[Band, bool]]) -> list[str]:
    """Which of last cycle's bands (name: band, whether its optimisation succeeded; the first is last
    cycle's followed band) a cycle keeps, around a box at (2, 0) on the way from the origin to (4, 0)."""
    points = box(2.0, 0.0, 0.2, 0.2)
    planner = make_teb({**CLASSES, **params}, load_robot(), seed=0)
    candidates = {name: Candidate(band, winding(band.poses[:, :2], points), optimised=ok)
                  for name, (band, ok) in kept_bands.items()}
    planner._candidates, planner._best = list(candidates.values()), next(iter(candidates.values()))
    kept = planner._renewed(Pose2D(0.0, 0.0), Pose2D(4.0, 0.0), points)
    assert kept[0] is planner._best  # last cycle's followed band first
    return [next(name for name, c in candidates.items() if np.array_equal(c.band.poses[-2], k.band.poses[-2]))
            for k in kept]


BANDS = {
    "best": (band_through((0, 0), (1, 0.6), (2, 0.7), (3, 0.6), (4, 0)), True),
    "right": (band_through((0, 0), (1, -0.6), (2, -0.7), (3, -0.6), (4, 0)), True),
    "left too": (band_through((0, 0), (1, 0.8), (2, 0.9), (3, 0.8), (4, 0)), True),  # the best's class
    "behind": (band_through((0, 0), (-0.8, -0.5), (1.0, -1.2), (3, -0.9), (4, 0)), True),  # leaves backwards
    "slow": (band_through((0, 0), (1, -0.8), (2, -1.0), (3, -0.9), (4, 0), dt=1.8), True),  # 7.2 s against 1.6
    "failed": (band_through((0, 0), (1, -0.9), (2, -1.1), (3, -1.0), (4, 0)), False),
}


def test_a_cycle_keeps_one_band_per_class_and_drops_detours_and_failed_bands():
    assert renewed_sides({}, BANDS) == ["best", "right"]
    right_first = {"best": BANDS["best"], **{k: BANDS[k] for k in ("slow", "failed", "right")}}
    assert renewed_sides({}, right_first) == ["best"]  # as in teb, duplicates go first, then the detour
    kept = renewed_sides({"delete_detours_backwards": False}, BANDS)
    assert kept == ["best", "right"]  # the others of the right-hand class are its duplicates
    loose = {"delete_detours_backwards": False, "max_number_plans_in_current_class": 2}
    assert renewed_sides(loose, BANDS) == ["best", "right", "left too"]  # two in the best band's class
    assert renewed_sides({"delete_detours_backwards": False}, {k: BANDS[k] for k in ("best", "failed")}) == [
        "best", "failed"]  # a failed band is tried again when detours are kept
    assert renewed_sides({"selection_dropping_probability": 1.0}, BANDS) == ["best"]


def test_teb_s_tutorial_file_with_its_homotopy_classes_loads():
    (component,) = lpbench_local_planners()
    params = component.parameters(read_param_file(TEB_FILE, component.defaults), "local planner 'teb'")
    assert params["enable_homotopy_class_planning"] is True
    assert (params["max_number_classes"], params["selection_prefer_initial_plan"]) == (4, 0.9)
    assert params["roadmap_graph_area_width"] == 5


@pytest.mark.parametrize("key, value, message", [
    ("max_number_classes", 0, "max_number_classes must be at least 1"),
    ("max_number_plans_in_current_class", 6, "max_number_plans_in_current_class <= max_number_classes"),
    ("roadmap_graph_area_width", 0.0, "roadmap_graph_area_width must be positive"),
    ("obstacle_heading_threshold", 1.5, "obstacle_heading_threshold must be in [0, 1]"),
    ("selection_dropping_probability", -0.1, "selection_dropping_probability must be in [0, 1]"),
    ("selection_obst_cost_scale", -1.0, "selection_obst_cost_scale must not be negative"),
])
def test_homotopy_settings_out_of_range_are_refused_by_name(robot, key, value, message):
    with pytest.raises(UserError, match=message.replace("[", r"\[").replace("]", r"\]")):
        make_teb({**CLASSES, key: value}, robot)


def test_the_roadmap_s_sample_count_goes_by_either_of_its_two_names(robot):
    assert TebConfig.from_params({}).roadmap_samples == 15
    assert TebConfig.from_params({"roadmap_graph_no_samples": 20}).roadmap_samples == 20  # ROS 1
    assert TebConfig.from_params({"roadmap_graph_samples": 25}).roadmap_samples == 25  # teb's ROS 2 port
    assert TebConfig.from_params({"roadmap_graph_samples": 25, "roadmap_graph_no_samples": 25}).roadmap_samples == 25
    with pytest.raises(UserError, match="two names of the roadmap's sample count"):
        TebConfig.from_params({"roadmap_graph_samples": 25, "roadmap_graph_no_samples": 20})
    for wrong in ("many", 2.5, True):
        with pytest.raises(UserError, match="roadmap_graph_samples must be a whole number"):
            TebConfig.from_params({"roadmap_graph_samples": wrong})


@pytest.mark.slow
def test_a_trial_among_people_reaches_the_goal_following_bands_of_several_classes(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "lpbench_core", "trial", "--world", "playground", "--variant", "crowd",
         "--planner", "teb", "--set", "enable_homotopy_class_planning=true", "--seed", "3",
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    with results.open(tmp_path / "out") as stored:
        (trial_id,) = stored.trials.index
        assert stored.trials.loc[trial_id, "outcome"] == "succeeded"
        cycles = stored.trace(int(trial_id)).cycles
    bands, switched = cycles["planner.bands"], cycles["planner.switched"]
    assert bands.min() == 1 and 2 <= bands.max() <= DEFAULTS["max_number_classes"]
    assert switched.sum() >= 1  # it followed a band of another class than the cycle before's
