"""Parameters: a nav2 controller_server file carries over; impossible values are user errors."""

from __future__ import annotations

import pytest
from lpbench_purepursuit.params import DEFAULTS, PurePursuitParams

from lpbench_core.errors import UserError
from lpbench_core.params import merge_params, read_param_file

NAV2_FILE = """\
controller_server:
  ros__parameters:
    use_sim_time: true
    controller_frequency: 20.0
    controller_plugins: ["FollowPath"]
    FollowPath:
      plugin: "nav2_regulated_pure_pursuit_controller::RegulatedPurePursuitController"
      desired_linear_vel: 0.5
      lookahead_dist: 0.6
      min_lookahead_dist: 0.3
      max_lookahead_dist: 0.9
      lookahead_time: 1.5
      rotate_to_heading_angular_vel: 1.2
      transform_tolerance: 0.1
      use_velocity_scaled_lookahead_dist: false
      min_approach_linear_velocity: 0.05
      approach_velocity_scaling_dist: 0.6
      use_collision_detection: true
      max_allowed_time_to_collision_up_to_carrot: 1.0
      use_regulated_linear_velocity_scaling: true
      use_fixed_curvature_lookahead: false
      curvature_lookahead_dist: 0.25
      use_cost_regulated_linear_velocity_scaling: false
      regulated_linear_scaling_min_radius: 0.9
      regulated_linear_scaling_min_speed: 0.25
      use_rotate_to_heading: true
      allow_reversing: false
      rotate_to_heading_min_angle: 0.785
      max_angular_accel: 3.2
      max_robot_pose_search_dist: 10.0
      use_interpolation: true
      stateful: true
"""


def test_a_nav2_rpp_section_carries_over(tmp_path):
    path = tmp_path / "nav2_params.yaml"
    path.write_text(NAV2_FILE)
    params = PurePursuitParams.from_params(merge_params(DEFAULTS, read_param_file(path, DEFAULTS), str(path)))
    assert (params.desired_linear_vel, params.lookahead_dist, params.max_angular_accel) == (0.5, 0.6, 3.2)
    assert params.use_velocity_scaled_lookahead_dist is False
    assert params.use_cost_regulated_linear_velocity_scaling is False
    assert params.xy_goal_tolerance == DEFAULTS["xy_goal_tolerance"]  # not in the section: the default


def test_the_defaults_are_flat_plain_data():
    assert all(isinstance(v, (bool, int, float)) for v in DEFAULTS.values())
    assert DEFAULTS["desired_linear_vel"] == 0.8


@pytest.mark.parametrize("overrides, message", [
    ({"desired_linear_vel": -0.5}, "desired_linear_vel must be a finite number >= 0"),
    ({"lookahead_time": 0.0}, "lookahead_time must be above 0"),
    ({"min_lookahead_dist": 2.0}, "min_lookahead_dist must not exceed max_lookahead_dist"),
    ({"allow_reversing": True}, "allow_reversing is not supported"),
    ({"cost_scaling_gain": 1.5}, "cost_scaling_gain must be at most 1"),
])
def test_impossible_parameters_are_user_errors(overrides, message):
    with pytest.raises(UserError, match=message):
        PurePursuitParams.from_params({**DEFAULTS, **overrides})
