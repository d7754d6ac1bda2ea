"""Parameter files as users have them: a plugin may declare keys it accepts and ignores (settings of
another implementation, as nav2 MPPI's ``motion_model`` or ``<Critic>.enabled``); any other unknown key
is still refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.errors import UserError
from lpbench_core.params import read_param_file

MPPI_FILE = Path(__file__).resolve().parents[1] / "data" / "nav2_mppi_params.yaml"

CRITICS = ("ConstraintCritic", "CostCritic", "GoalCritic", "GoalAngleCritic", "PathAlignCritic", "PathFollowCritic",
           "PathAngleCritic", "PreferForwardCritic")

MPPI_LIKE = LocalPlannerComponent(
    "mppi_like",
    factory=lambda params, robot: None,
    description="declares what a diff-drive MPPI uses of nav2's MPPI parameters",
    defaults={
        "time_steps": 56, "model_dt": 0.05, "batch_size": 1000, "vx_std": 0.2, "wz_std": 0.4, "vx_max": 0.5,
        "vx_min": -0.35, "wz_max": 1.9, "iteration_count": 1, "temperature": 0.3, "gamma": 0.015,
        "critics": list(CRITICS), **{f"{c}.cost_weight": 1.0 for c in CRITICS},
        **{f"{c}.threshold_to_consider": 0.5 for c in ("GoalCritic", "GoalAngleCritic", "PreferForwardCritic",
                                                      "PathAlignCritic", "PathFollowCritic", "PathAngleCritic")},
    },
    ignored=("motion_model", "visualize", "TrajectoryVisualizer.*", "vy_std", "vy_max", "*.enabled",
             "*.cost_power", "CostCritic.*", "PathAlignCritic.*", "PathFollowCritic.*", "PathAngleCritic.*"),
)


def load(path: Path) -> dict:
    return MPPI_LIKE.parameters(read_param_file(path, MPPI_LIKE.defaults), "local planner 'mppi_like'")


def test_nav2s_mppi_section_loads_unchanged_for_a_plugin_that_declares_it():
    params = load(MPPI_FILE)
    assert (params["batch_size"], params["vx_min"], params["wz_max"]) == (2000, -0.35, 1.9)
    assert params["critics"] == list(CRITICS)
    assert params["PathAlignCritic.cost_weight"] == 14.0 and params["CostCritic.cost_weight"] == 3.81
    assert params["GoalCritic.threshold_to_consider"] == 1.4
    assert not {"motion_model", "visualize", "vy_max", "GoalCritic.enabled", "CostCritic.critical_cost"} & set(params)
    assert set(params) == set(MPPI_LIKE.defaults)


@pytest.mark.parametrize(("line", "error"), [
    ("      gama: 0.1", "unknown parameter 'gama'; did you mean 'gamma'"),
    ("      GoalCritic.enable: true", "unknown parameter 'GoalCritic.enable'"),
    ("      motion_models: diff_drive", "unknown parameter 'motion_models'"),
])
def test_an_undeclared_key_is_still_refused(tmp_path, line, error):
    text = MPPI_FILE.read_text().replace("      gamma: 0.015\n", f"      gamma: 0.015\n{line}\n")
    path = tmp_path / "params.yaml"
    path.write_text(text)
    with pytest.raises(UserError, match=error):
        load(path)


def test_an_ignored_key_is_accepted_from_the_command_line_too():
    assert MPPI_LIKE.parameters({"motion_model": "Omni", "vx_max": 0.8}, "--set") == {**MPPI_LIKE.defaults, "vx_max": 0.8}


ONE_BAND = LocalPlannerComponent(
    "one_band",
    factory=lambda params, robot: None,
    description="models teb's band without its homotopy classes and obstacle weight growth",
    defaults={"max_vel_x": 0.4, "weight_obstacle": 50.0},
    fixed={"enable_homotopy_class_planning": False, "weight_adapt_factor": 1.0, "costmap_converter_plugin": ""},
)


def test_a_fixed_setting_at_the_value_the_component_runs_as_with_is_accepted_and_dropped():
    given = {"enable_homotopy_class_planning": False, "weight_adapt_factor": 1, "costmap_converter_plugin": "",
             "max_vel_x": 0.8}
    assert ONE_BAND.parameters(given, "--set") == {"max_vel_x": 0.8, "weight_obstacle": 50.0}


def test_fixed_settings_at_other_values_are_refused_together_in_one_line():
    given = {"enable_homotopy_class_planning": True, "weight_adapt_factor": 2, "max_vel_x": 0.8}
    with pytest.raises(UserError) as refused:
        ONE_BAND.parameters(given, "local planner 'one_band'")
    assert str(refused.value) == (
        "local planner 'one_band': settings it does not model: enable_homotopy_class_planning true (it runs as "
        "with false); weight_adapt_factor 2 (it runs as with 1.0); set them so, or leave them out"
    )


@pytest.mark.parametrize(("name", "value"), [
    ("enable_homotopy_class_planning", 0),  # a number is not a boolean
    ("weight_adapt_factor", True),  # nor a boolean a number
    ("costmap_converter_plugin", "costmap_converter::CostmapToPolygonsDBSMCCH"),
])
def test_a_fixed_setting_matches_only_its_own_kind_of_value(name, value):
    with pytest.raises(UserError, match=f"does not model: {name} "):
        ONE_BAND.parameters({name: value}, "--set")
