"""A teb_local_planner file as users have it: what lpbench's TEB models loads, what it does not is named."""

from __future__ import annotations

from pathlib import Path

import pytest

from lpbench_core.errors import UserError
from lpbench_core.params import read_param_file
from lpbench_teb.config import TebConfig
from lpbench_teb.plugin import lpbench_local_planners
from tests.parameter_names import nested_file, parameter_names

TEB_FILE = Path(__file__).resolve().parents[1] / "data" / "teb_diff_drive_params.yaml"


def teb():
    (component,) = lpbench_local_planners()
    return component


def test_the_tutorial_file_configures_the_planner_as_it_is():
    component = teb()
    params = component.parameters(read_param_file(TEB_FILE, component.defaults), "local planner 'teb'")
    assert set(params) == set(component.defaults)  # every ignored and fixed key dropped
    assert (params["max_vel_x"], params["max_vel_theta"], params["acc_lim_x"]) == (0.4, 0.3, 0.5)
    obstacles = (params["min_obstacle_dist"], params["weight_obstacle"], params["obstacle_poses_affected"])
    assert obstacles == (0.25, 100.0, 15)
    assert params["footprint_model.type"] == "point" and params["max_samples"] == 500
    assert params["oscillation_recovery"] is True and params["oscillation_filter_duration"] == 10.0
    assert params["enable_homotopy_class_planning"] is True and params["max_number_classes"] == 4
    config = TebConfig.from_params(params)  # the planner's typed view (building it would compile 76 band sizes)
    assert config.weights.obstacle == 100.0 and config.limits.max_vel_x == 0.4


def test_a_file_with_homotopy_classes_by_simple_exploration_is_refused_naming_it(tmp_path):
    component = teb()
    path = tmp_path / "teb_params.yaml"
    path.write_text(TEB_FILE.read_text().replace("enable_multithreading: True", "simple_exploration: True"))
    with pytest.raises(UserError) as refused:
        component.parameters(read_param_file(path, component.defaults), "local planner 'teb'")
    message = str(refused.value)
    assert "\n" not in message and message.startswith("local planner 'teb': settings it does not model: ")
    assert message.count(" (it runs as with ") == 1 and "simple_exploration true (it runs as with false)" in message


def test_a_file_setting_every_parameter_teb_reads_loads_at_the_values_lpbench_s_teb_runs_with(tmp_path):
    component = teb()
    names = parameter_names("teb_parameter_names.txt")
    assert len(names) == 128
    # each at the value lpbench's TEB runs with (an ignored one at any value)
    values = {name: component.fixed.get(name, component.defaults.get(name, 1.0)) for name in names}
    path = nested_file(tmp_path / "teb_params.yaml", "TebLocalPlannerROS", values)
    params = component.parameters(read_param_file(path, component.defaults), "local planner 'teb'")
    assert params == component.defaults
