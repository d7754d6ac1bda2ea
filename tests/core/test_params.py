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
