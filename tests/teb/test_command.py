"""How TEB turns a band into a command: the pose it drives to, and teb's saturation of the result."""

from __future__ import annotations

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_teb.band import Band
from lpbench_teb.command import CommandRule
from lpbench_teb.config import DEFAULTS, TebConfig


def rule(**params) -> CommandRule:
    return CommandRule.from_config(TebConfig.from_params({**DEFAULTS, **params}))


def straight(dts: list[float], speed: float = 0.5, turn: float = 0.0) -> Band:
    """A band along x from the origin, each interval ``speed`` m/s and ``turn`` rad/s for its ``dts``."""
    t = np.concatenate([[0.0], np.cumsum(dts)])
    return Band(np.column_stack([speed * t, np.zeros_like(t), turn * t]), np.asarray(dts, dtype=float))


def test_by_default_the_command_drives_to_the_second_pose_in_the_first_interval():
    band = Band(np.array([[0.0, 0.0, 0.0], [0.3, 0.1, 0.2], [0.9, 0.3, 0.3]]), np.array([0.4, 0.5]))
    assert rule().target(band) == (1, 0.4)
    command = rule().command(band)
    assert command.vx == pytest.approx(np.hypot(0.3, 0.1) / 0.4) and command.wz == pytest.approx(0.2 / 0.4)


def test_a_look_ahead_pose_is_reached_unless_the_intervals_on_the_way_add_up_to_dt_ref_times_the_count():
    assert rule(control_look_ahead_poses=3).target(straight([0.2, 0.2, 0.2, 0.2])) == (3, pytest.approx(0.6))
    # dt_ref 0.3: 3 poses may take 0.9 s; the second interval ends at 1.0 s, so the command drives there
    assert rule(control_look_ahead_poses=3).target(straight([0.4, 0.6, 0.2, 0.2])) == (2, pytest.approx(1.0))
    command = rule(control_look_ahead_poses=3).command(straight([0.4, 0.6, 0.2], speed=0.5, turn=0.1))
    assert (command.vx, command.wz) == (pytest.approx(0.5), pytest.approx(0.1))


def test_the_look_ahead_stays_clear_of_the_band_s_end_by_prevent_look_ahead_poses_near_goal():
    band = straight([0.1] * 5)  # six poses
    assert rule(control_look_ahead_poses=9).target(band)[0] == 5
    assert rule(control_look_ahead_poses=9, prevent_look_ahead_poses_near_goal=2).target(band)[0] == 3
    assert rule(control_look_ahead_poses=2, prevent_look_ahead_poses_near_goal=7).target(band)[0] == 1


def test_each_component_is_saturated_on_its_own_unless_saturation_is_proportional():
    default = rule()  # max_vel_x 1.0, max_vel_x_backwards 0.2, max_vel_theta 1.5
    assert (default.saturated(2.0, 0.75).vx, default.saturated(2.0, 0.75).wz) == (1.0, 0.75)
    assert (default.saturated(-0.5, -3.0).vx, default.saturated(-0.5, -3.0).wz) == (-0.2, -1.5)
    proportional = rule(use_proportional_saturation=True)
    assert (proportional.saturated(2.0, 0.75).vx, proportional.saturated(2.0, 0.75).wz) == (1.0, 0.375)
    assert (proportional.saturated(0.6, 3.0).vx, proportional.saturated(0.6, 3.0).wz) == (0.3, 1.5)
    assert (proportional.saturated(0.0, -3.0).vx, proportional.saturated(0.0, -3.0).wz) == (0.0, -1.5)


def test_max_vel_trans_caps_speed_after_saturation_and_zero_backward_speed_leaves_backward_commands_alone():
    assert rule().saturated(0.9, 0.0).vx == 0.9  # max_vel_trans 0: as max_vel_x
    capped = rule(max_vel_trans=0.6)
    assert capped.saturated(0.9, 1.0).vx == 0.6 and capped.saturated(0.9, 1.0).wz == 1.0
    assert rule(max_vel_trans=0.1).saturated(-0.5, 0.0).vx == -0.1
    assert rule(max_vel_x_backwards=0.0).saturated(-0.5, 0.0).vx == -0.5


@pytest.mark.parametrize("key, value", [("control_look_ahead_poses", 0), ("prevent_look_ahead_poses_near_goal", -1),
                                        ("max_vel_trans", -0.1), ("trans_stopped_vel", -0.1),
                                        ("min_resolution_collision_check_angular", 0.0)])
def test_impossible_command_and_check_settings_are_refused(key, value):
    with pytest.raises(UserError, match=key):
        TebConfig.from_params({**DEFAULTS, key: value})
