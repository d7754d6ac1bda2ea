"""A teb_local_planner file as users have it: what lpbench's TEB models loads, what it does not is named."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from lpbench_core.errors import UserError
from lpbench_core.params import read_param_file
from lpbench_teb.config import TebConfig
from lpbench_teb.plugin import lpbench_local_planners
from tests.parameter_names import nested_file, parameter_names

TEB_FILE = Path(__file__).resolve().parents[1] / "data" / "teb_diff_drive_params.yaml"
UNMODELLED = {"enable_homotopy_class_planning": "False"}
"""The tutorial file's settings lpbench's TEB does not model, and the values it runs as with."""


def teb():
    (component,) = lpbench_local_planners()
    return component


def edited(tmp_path: Path) -> Path:
    """The file with its unmodelled settings set to what lpbench's TEB runs as with, as a user would."""
    lines = []
    for line in TEB_FILE.read_text().splitlines():
        key = line.strip().partition(":")[0]
        lines.append(f"  {key}: {UNMODELLED[key]}" if key in UNMODELLED else line)
    path = tmp_path / "teb_params.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_the_tutorial_file_is_refused_naming_the_setting_lpbench_s_teb_does_not_model():
    component = teb()
    with pytest.raises(UserError) as refused:
        component.parameters(read_param_file(TEB_FILE, component.defaults), "local planner 'teb'")
    message = str(refused.value)
    assert "\n" not in message and message.startswith("local planner 'teb': settings it does not model: ")
    assert "enable_homotopy_class_planning true (it runs as with false)" in message
    assert message.count(" (it runs as with ") == len(UNMODELLED)


def test_with_those_settings_at_lpbench_s_values_the_file_configures_the_planner(tmp_path):
    component = teb()
    params = component.parameters(read_param_file(edited(tmp_path), component.defaults), "local planner 'teb'")
    assert set(params) == set(component.defaults)  # every ignored and fixed key dropped
    assert (params["max_vel_x"], params["max_vel_theta"], params["acc_lim_x"]) == (0.4, 0.3, 0.5)
    obstacles = (params["min_obstacle_dist"], params["weight_obstacle"], params["obstacle_poses_affected"])
    assert obstacles == (0.25, 100.0, 15)
    assert params["footprint_model.type"] == "point" and params["max_samples"] == 500
    assert params["oscillation_recovery"] is True and params["oscillation_filter_duration"] == 10.0
    config = TebConfig.from_params(params)  # the planner's typed view (building it would compile 76 band sizes)
    assert config.weights.obstacle == 100.0 and config.limits.max_vel_x == 0.4


def test_lpbench_trial_with_the_tutorial_file_stops_before_the_trial_with_one_line(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "lpbench_core", "trial", "--world", "playground", "--planner", "teb",
         "--params", str(TEB_FILE), "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "settings it does not model: " in run.stderr
    assert not (tmp_path / "out").exists()


def test_a_file_setting_every_parameter_teb_reads_loads_at_the_values_lpbench_s_teb_runs_with(tmp_path):
    component = teb()
    names = parameter_names("teb_parameter_names.txt")
    assert len(names) == 128
    # each at the value lpbench's TEB runs with (an ignored one at any value)
    values = {name: component.fixed.get(name, component.defaults.get(name, 1.0)) for name in names}
    path = nested_file(tmp_path / "teb_params.yaml", "TebLocalPlannerROS", values)
    params = component.parameters(read_param_file(path, component.defaults), "local planner 'teb'")
    assert params == component.defaults
