"""The planner on constructed scenes (lpbench_core.scenes): a corridor, its laser scans and straight paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from lpbench_purepursuit.planner import Mode

from lpbench_core import scenes
from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import Path, Pose2D, Twist

CORRIDOR = scenes.corridor_world()
WIDE = scenes.corridor_world(width=6.0)
TIGHT = scenes.corridor_world(width=1.0)
GOAL = Pose2D(12.0, 0.0, 1.0)
HALF_LENGTH = 0.45  # MiR100: 0.90 m long


def follow(planner, world, path=None, goal=GOAL):
    planner.set_plan(path or scenes.straight_path(Pose2D(0, 0), goal), goal, scenes.known_map(world))
    return planner


def command(planner, world, robot, pose, velocity=None, variant="static", t=0.0):
    return planner.compute(scenes.observation(world, robot, pose, variant=variant, t=t, velocity=velocity or Twist()))


def test_cruises_down_a_free_corridor(make_planner, robot):
    planner = follow(make_planner(), CORRIDOR)
    cmd = command(planner, CORRIDOR, robot, Pose2D(2.0, 0.0), Twist(0.8, 0.0))
    assert cmd.vx == pytest.approx(0.8)
    assert abs(cmd.wz) < 1e-6
    assert planner.diagnostics()["mode"] == Mode.TRACK


def test_turns_in_place_towards_a_path_behind_within_the_angular_acceleration(make_planner, robot):
    planner = follow(make_planner(), CORRIDOR)
    facing_back = Pose2D(2.0, 0.0, -3.0)  # the path lies 3 rad to the left
    start = command(planner, CORRIDOR, robot, facing_back)
    assert start.vx == 0.0 and start.wz == pytest.approx(2.5 / 20.0)  # max_angular_accel / controller_frequency
    assert planner.diagnostics()["mode"] == Mode.ROTATE_TO_PATH
    turning = command(planner, CORRIDOR, robot, facing_back, Twist(0.0, 1.0))
    assert turning.wz == pytest.approx(1.0)


def test_slows_on_a_tight_arc(make_planner, robot):
    bearing = math.radians(30)
    path = Path.from_xy(np.array([[2.0, 0.0], [2.0 + 4 * math.cos(bearing), 4 * math.sin(bearing)]])).resampled(0.05)
    regulated = command(follow(make_planner(), WIDE, path), WIDE, robot, Pose2D(2.0, 0.0))
    # at rest the lookahead is min_lookahead_dist (0.5 m): curvature 2 sin(30°) / 0.5 = 2, radius 0.5 m
    assert regulated.wz / regulated.vx == pytest.approx(2.0, rel=1e-3)
    assert regulated.vx == pytest.approx(0.8 * 0.5 / 0.9, rel=1e-3)
    plain = command(follow(make_planner(use_regulated_linear_velocity_scaling=False), WIDE, path), WIDE, robot,
                    Pose2D(2.0, 0.0))
    assert plain.wz == pytest.approx(1.5)  # 0.8 m/s on radius 0.5 m would turn at 1.6 rad/s: slowed to the limit
    assert plain.vx == pytest.approx(0.75, rel=1e-3)


def test_a_fixed_curvature_lookahead_steers_by_the_nearer_carrot(make_planner, robot):
    bearing = math.radians(30)
    path = Path.from_xy(np.array([[2.0, 0.0], [2.0 + 4 * math.cos(bearing), 4 * math.sin(bearing)]])).resampled(0.05)
    near = make_planner(use_fixed_curvature_lookahead=True, curvature_lookahead_dist=0.25,
                        use_regulated_linear_velocity_scaling=False, desired_linear_vel=0.3)
    cmd = command(follow(near, WIDE, path), WIDE, robot, Pose2D(2.0, 0.0))
    assert cmd.wz / cmd.vx == pytest.approx(2 * math.sin(bearing) / 0.25, rel=1e-3)


def test_slows_on_the_approach_to_the_goal(make_planner, robot):
    planner = follow(make_planner(), CORRIDOR)
    assert command(planner, CORRIDOR, robot, Pose2D(10.5, 0.0), Twist(0.8, 0.0)).vx == pytest.approx(0.8)
    assert command(planner, CORRIDOR, robot, Pose2D(11.5, 0.0), Twist(0.4, 0.0)).vx == pytest.approx(0.4, abs=0.01)


def test_turns_to_the_goal_heading_at_the_goal_then_stops(make_planner, robot):
    planner = follow(make_planner(), CORRIDOR)
    turn = command(planner, CORRIDOR, robot, Pose2D(11.9, 0.0, 0.0), Twist(0.0, 0.5))
    assert turn.vx == 0.0 and turn.wz > 0.5
    assert planner.diagnostics()["mode"] == Mode.ROTATE_TO_GOAL
    assert command(planner, CORRIDOR, robot, Pose2D(11.9, 0.05, 0.95)) == Twist()
    assert planner.diagnostics()["mode"] == Mode.ARRIVED


def test_slows_stops_and_fails_before_an_unmapped_block(make_planner, robot):
    """Closed loop at 20 Hz towards a box across the corridor (faces at x = 5.8 m) that only the lasers see."""
    planner = follow(make_planner(), CORRIDOR)
    pose, velocity, t, dt = Pose2D(0.0, 0.0), Twist(), 0.0, 0.05
    speeds, blocked_at = [], None
    with pytest.raises(PlanningFailed, match="blocked for 1.0 s by an obstacle"):
        for _ in range(400):
            velocity = command(planner, CORRIDOR, robot, pose, velocity, variant="unmapped", t=t)
            if planner.diagnostics()["mode"] == Mode.BLOCKED and blocked_at is None:
                blocked_at = t
            speeds.append((pose.x, velocity.vx))
            pose, t = pose.compose(Pose2D(velocity.vx * dt, 0.0, velocity.wz * dt)), t + dt
    gap = 5.8 - (pose.x + HALF_LENGTH)
    assert 0.05 < gap < 0.2  # close, with the footprint padding kept
    assert t - blocked_at == pytest.approx(1.0, abs=dt + 1e-9)
    x, v = np.array(speeds).T
    assert v[x < 3.0].min() == pytest.approx(0.8)
    approach = 5.8 - (x + HALF_LENGTH) < 1.2
    assert np.all(np.diff(v[approach]) <= 1e-12)  # slowing all the way
    # the free arc ahead (gap less the padding) always lasts max_allowed_time_to_collision_up_to_carrot
    assert np.all(v[approach] <= (5.8 - (x[approach] + HALF_LENGTH) - 0.05) / 1.5 + 1e-9)


def test_without_collision_detection_it_does_not_stop_for_the_block(make_planner, robot):
    near = Pose2D(5.2, 0.0)
    careful = command(follow(make_planner(), CORRIDOR), CORRIDOR, robot, near, variant="unmapped")
    careless = command(follow(make_planner(use_collision_detection=False), CORRIDOR), CORRIDOR, robot, near,
                       variant="unmapped")
    assert careful.vx < 0.1
    assert careless.vx == pytest.approx(0.25)  # only the proximity regulation, down to its floor


def test_does_not_turn_in_place_where_the_corners_would_hit(make_planner, robot):
    planner = follow(make_planner(), TIGHT)
    assert command(planner, TIGHT, robot, Pose2D(2.0, 0.0, math.pi)) == Twist()
    assert planner.diagnostics()["mode"] == Mode.BLOCKED


def test_diagnostics_are_named_numbers(make_planner, robot):
    planner = follow(make_planner(), CORRIDOR)
    command(planner, CORRIDOR, robot, Pose2D(2.0, 0.0), Twist(0.8, 0.0))
    diagnostics = planner.diagnostics()
    assert set(diagnostics) == {"mode", "lookahead_dist", "curvature", "clearance", "free_arc", "blocked_s"}
    assert diagnostics["lookahead_dist"] == pytest.approx(1.2)
    assert diagnostics["clearance"] == pytest.approx(1.5 - 0.293, abs=0.02)
    assert all(isinstance(v, float) for v in diagnostics.values())


def test_without_a_plan_it_fails_in_plain_words(make_planner, robot):
    with pytest.raises(PlanningFailed, match="no global path"):
        command(make_planner(), CORRIDOR, robot, Pose2D(0.0, 0.0))
