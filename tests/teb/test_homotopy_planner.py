"""TEB with homotopy-class planning (``enable_homotopy_class_planning``), with real IPOPT solves on
constructed scenes (map frame = robot start frame)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.geometry import Pose2D
from lpbench_core.params import read_param_file
from lpbench_teb.config import DEFAULTS
from lpbench_teb.plugin import lpbench_local_planners, make_teb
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
    from lpbench_core.errors import UserError

    with pytest.raises(UserError, match=message.replace("[", r"\[").replace("]", r"\]")):
        make_teb({**CLASSES, key: value}, robot)


def test_the_roadmap_s_sample_count_goes_by_either_of_its_two_names(robot):
    from lpbench_core.errors import UserError
    from lpbench_teb.config import TebConfig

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
