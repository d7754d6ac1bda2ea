"""Each recovery behaviour on a constructed case: the MiR100 footprint next to walls sampled as scan
returns, driven exactly (a kinematic body), so every expected motion follows from the geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.recoveries import arc_poses, clearance, run_recovery
from lpbench_core.robot import load_robot
from lpbench_core.scenario import RunSettings

FOOTPRINT = load_robot().footprint
HALF_LENGTH, HALF_WIDTH = FOOTPRINT.vertices[:, 0].max(), FOOTPRINT.vertices[:, 1].max()
SETTINGS = RunSettings()


def wall(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Points every 2 cm along a wall from (x0, y0) to (x1, y1), in the world frame (m)."""
    n = int(math.hypot(x1 - x0, y1 - y0) / 0.02) + 1
    return np.column_stack([np.linspace(x0, x1, n), np.linspace(y0, y1, n)])


class Body:
    """A robot that moves exactly as commanded among fixed points, knowing every one of them."""

    footprint = FOOTPRINT
    control_period = 0.05

    def __init__(self, points: np.ndarray, pose: Pose2D = Pose2D(0.0, 0.0, 0.0)) -> None:
        self.points, self.pose, self.cycles, self.resets = points, pose, [], 0

    def obstacle_points(self, within: float = math.inf) -> np.ndarray:
        local = self.pose.inverse().transform_points(self.points)
        return local[np.linalg.norm(local, axis=1) <= within]

    def drive(self, cmd: Twist) -> None:
        self.cycles.append(cmd)
        self.pose = self.pose.compose(arc_poses(cmd, self.control_period)[-1])
        assert not FOOTPRINT.contains(self.obstacle_points()).any(), f"the footprint hit a wall at {self.pose}"

    def reset_local_planner(self) -> None:
        self.resets += 1

    def clearance(self) -> float:
        return clearance(FOOTPRINT, self.obstacle_points(), Pose2D(0.0, 0.0))


GAP = 0.1
"""The gap (m) between the footprint's left side and the wall it drives along."""


def alongside_a_wall() -> Body:
    """Parallel to a long wall on its left, GAP off it: the footprint's corners, 0.537 m from its centre,
    would reach into the wall 0.393 m away if it turned on the spot."""
    return Body(wall(-5.0, HALF_WIDTH + GAP, 5.0, HALF_WIDTH + GAP))


def test_spin_refuses_where_a_corner_would_swing_into_the_wall():
    body = alongside_a_wall()
    assert math.hypot(HALF_LENGTH, HALF_WIDTH) > HALF_WIDTH + GAP
    assert run_recovery("spin", body, SETTINGS) == "nothing: no room to turn 1.57 rad either way"
    assert body.cycles == []


def test_backing_up_straight_keeps_the_robot_as_close_to_the_wall():
    body = alongside_a_wall()
    assert run_recovery("back_up", body, SETTINGS) == "backed up 0.3 m"
    assert body.pose.x == pytest.approx(-0.3, abs=1e-9) and body.clearance() == pytest.approx(GAP, abs=1e-9)


def test_escape_frees_the_robot_alongside_a_wall_so_that_it_can_turn():
    body = alongside_a_wall()
    result = run_recovery("escape", body, SETTINGS)
    # A 1 m arc would swing the rear corner 0.078 m towards the wall (more than the 0.1 m gap less the
    # 0.03 m a motion keeps); a 2 m one swings it 0.044 m and gives room to turn, with the escape's 0.1 m
    # to spare, once the centre is 0.637 m off the wall: 1 - cos(theta) = (0.637 - 0.393) / 2 m, i.e.
    # after 2 m * 0.4985 rad = 0.997 m, so at the checked pose (every 0.02 m) of 1.00 m.
    assert result.startswith("drove 1.00") and "forwards on a 2.0 m radius arc to room to turn" in result, result
    assert HALF_WIDTH + GAP - body.pose.y > FOOTPRINT.circumscribed_radius + 0.1
    assert body.pose.y == pytest.approx(-(FOOTPRINT.circumscribed_radius + 0.1 - HALF_WIDTH - GAP), abs=0.01)
    assert run_recovery("spin", body, SETTINGS).startswith("turned 1.57 rad")


def test_escape_does_nothing_with_room_to_turn_already():
    body = Body(np.empty((0, 2)))
    assert run_recovery("escape", body, SETTINGS) == "nothing: there is room to turn on the spot already"
    assert body.cycles == []


def test_escape_gains_clearance_where_no_arc_leads_to_room_to_turn():
    # a 1 m corridor (too narrow to turn in anywhere), the robot centred, a post 0.04 m off its front edge
    body = Body(np.vstack([wall(-5.0, 0.5, 5.0, 0.5), wall(-5.0, -0.5, 5.0, -0.5), [[HALF_LENGTH + 0.04, -0.25]]]))
    result = run_recovery("escape", body, SETTINGS)
    assert "backwards straight to more clearance: clearance 0.04 -> 0.21 m" in result, result
    assert body.clearance() == pytest.approx(0.5 - HALF_WIDTH, abs=1e-6)  # as far from the walls as from the post


def test_spin_turns_towards_the_free_side():
    # a post the front-left corner would hit turning left; turning right takes the body away from it
    post = np.array([[0.40, HALF_WIDTH + 0.037]])
    assert math.hypot(*post[0]) < FOOTPRINT.circumscribed_radius
    body = Body(post)
    assert run_recovery("spin", body, SETTINGS) == "turned 1.57 rad to the right"
    assert body.pose.yaw == pytest.approx(-math.pi / 2, abs=1e-6)


def test_back_up_refuses_with_a_wall_close_behind():
    body = Body(wall(-HALF_LENGTH - 0.2, -2.0, -HALF_LENGTH - 0.2, 2.0))
    assert run_recovery("back_up", body, SETTINGS) == "nothing: no room to back up 0.3 m"
    assert body.cycles == []


def test_wait_stands_still_for_the_wait_time_then_stops():
    body = Body(np.empty((0, 2)))
    assert run_recovery("wait", body, RunSettings(wait_time=2.0)) == "waited 2 s"
    assert len(body.cycles) == 41 and all(c == Twist() for c in body.cycles)


def test_clear_costmap_restarts_the_local_planner():
    body = Body(np.empty((0, 2)))
    assert run_recovery("clear_costmap", body, SETTINGS) == "local planner restarted on the current path"
    assert body.resets == 1 and body.cycles == []


def test_clearance_is_the_distance_from_the_outline():
    points = np.array([[HALF_LENGTH + 0.25, 0.0], [0.0, -HALF_WIDTH - 0.4]])
    assert clearance(FOOTPRINT, points, Pose2D(0.0, 0.0)) == pytest.approx(0.25)
    assert clearance(FOOTPRINT, points, Pose2D(0.1, 0.0)) == pytest.approx(0.15)
    assert clearance(FOOTPRINT, np.array([[0.0, 0.0]]), Pose2D(0.0, 0.0)) == 0.0
