"""Each critic on a constructed case, and the local costmap they read."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    CostmapSettings,
    LocalCostmap,
)
from lpbench_core.geometry import Path, Pose2D, Twist
from lpbench_core.scenario import RunSettings
from lpbench_dwb.critics import CRITICS, Frame
from lpbench_dwb.kinematics import KinematicParameters
from lpbench_dwb.plan import GlobalPlan, PruneSettings
from lpbench_dwb.plugin import DEFAULTS
from lpbench_dwb.trajectories import TrajectoryGenerator

from .conftest import known_map, outline_points, straight_path, world

STRAIGHT, LEFT, RIGHT = [0.5, 0.0, 0.0], [0.5, 0.0, 0.6], [0.5, 0.0, -0.6]


class Cycle:
    """A planning cycle put together by hand: costmap, local plan, frame, and rollouts of chosen twists."""

    def __init__(
        self, robot, pose: Pose2D, path: Path, goal: Pose2D, obstacles=(), velocity: Twist = Twist(), t: float = 0.0
    ):
        self.settings = CostmapSettings.from_params(DEFAULTS)
        self.footprint = self.settings.padded(robot.footprint)
        w = world(list(obstacles))
        kmap = known_map(w)
        scan = outline_points(w.obstacles)
        self.costmap = LocalCostmap.build(self.settings, self.footprint.inscribed_radius, pose, kmap, scan)
        plan = GlobalPlan(path.poses, PruneSettings.from_params(DEFAULTS)).local_part(pose, 2.5)
        self.frame = Frame(t, pose, velocity, goal, plan, self.costmap, kmap, scan)
        self.generator = TrajectoryGenerator.from_params(DEFAULTS, KinematicParameters.from_params(DEFAULTS))

    def critic(self, name: str, **overrides):
        params = {**DEFAULTS, "xy_goal_tolerance": RunSettings().xy_goal_tolerance, **overrides}
        critic = CRITICS[name](name, params, self.footprint)
        critic.prepare(self.frame)
        return critic

    def rollouts(self, *twists):
        return self.generator.roll_out(self.frame.pose, self.frame.velocity, np.array(twists, dtype=float))


def test_costmap_inflates_like_nav2(robot):
    c = Cycle(
        robot,
        Pose2D(0, 0),
        straight_path((0, 0), (2, 0)),
        Pose2D(2, 0),
        [{"id": "wall", "center": [1.0, 0.0], "size": [0.1, 2.0]}],
    )
    costs = lambda *xy: c.costmap.lookup(c.costmap.costs, np.array(xy, dtype=float))[0]
    inscribed = c.footprint.inscribed_radius
    assert costs([0.975, 0.0])[0] == LETHAL_OBSTACLE
    assert costs([0.975 - inscribed + 0.05, 0.0])[0] == INSCRIBED_INFLATED_OBSTACLE
    d = 0.45  # cell centre 0.45 m from the wall's nearest lethal cell centre
    assert costs([0.975 - d, 0.0])[0] == int(252 * math.exp(-10.0 * (d - inscribed)))
    assert costs([0.975 - 0.7, 0.0])[0] == 0
    beyond_map = Cycle(robot, Pose2D(9.0, 0), straight_path((9, 0), (9.5, 0)), Pose2D(9.5, 0))
    assert beyond_map.costmap.lookup(beyond_map.costmap.costs, np.array([[10.5, 0.0]]))[0][0] == NO_INFORMATION


def test_base_obstacle_prefers_lower_cost_and_rejects_hitting(robot):
    c = Cycle(
        robot,
        Pose2D(0, 0),
        straight_path((0, 0), (3, 0)),
        Pose2D(3, 0),
        [{"id": "box", "center": [1.2, 0.9], "size": [0.4, 0.4]}],
    )
    verdict = c.critic("BaseObstacle").score(c.rollouts(LEFT, RIGHT, [1.0, 0.0, 0.0]))
    assert verdict.scores[1] < verdict.scores[0]
    into = Cycle(
        robot,
        Pose2D(0, 0),
        straight_path((0, 0), (3, 0)),
        Pose2D(3, 0),
        [{"id": "box", "center": [1.0, 0.0], "size": [0.4, 0.4]}],
    )
    rejected = into.critic("BaseObstacle").score(into.rollouts([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])).rejected
    assert list(rejected["Trajectory Hits Obstacle."]) == [True, False]


def test_obstacle_footprint_rejects_a_corner_strike_the_centre_misses(robot):
    # a post beside the path: the centre passes 0.33 m from it, outside the inscribed radius, but the
    # rectangular footprint (half width 0.30 m) sweeping a left turn clips it with its right rear corner
    post = [{"id": "post", "shape": "cylinder", "center": [0.0, -0.45], "radius": 0.1}]
    c = Cycle(robot, Pose2D(0, 0), straight_path((0, 0), (3, 0)), Pose2D(3, 0), post)
    turn = c.rollouts([0.0, 0.0, 1.0])
    assert not c.critic("BaseObstacle").score(turn).rejected["Trajectory Hits Obstacle."][0]
    footprint = c.critic("ObstacleFootprint")
    assert footprint.score(turn).scores[0] == LETHAL_OBSTACLE
    assert footprint.confirm(turn, 0) == "Trajectory Hits Obstacle."
    ahead = c.rollouts([0.5, 0.0, 0.0])
    assert footprint.confirm(ahead, 0) is None


def test_path_align_prefers_heading_along_the_path(robot):
    c = Cycle(robot, Pose2D(0, 0.0), straight_path((0, 0), (3, 0)), Pose2D(3, 0))
    critic = c.critic("PathAlign")
    scores = critic.score(c.rollouts([0.3, 0.0, 0.0], [0.3, 0.0, 0.5])).scores
    assert scores[0] < scores[1]
    assert critic.weight == pytest.approx(0.05 * 0.5 * 32.0)
    near_goal = Cycle(robot, Pose2D(2.95, 0), straight_path((0, 0), (3, 0)), Pose2D(3, 0)).critic("PathAlign")
    assert near_goal.weight == 0.0


def test_path_and_goal_distance_prefer_getting_closer(robot):
    c = Cycle(robot, Pose2D(0, 0.6), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    for name in ("PathDist", "GoalDist"):
        scores = c.critic(name).score(c.rollouts([0.5, 0.0, -0.5], [0.5, 0.0, 0.5])).scores
        assert scores[0] < scores[1], name
    slow_fast = c.critic("GoalDist").score(c.rollouts([0.2, 0.0, 0.0], [0.8, 0.0, 0.0])).scores
    assert slow_fast[1] < slow_fast[0]


def test_goal_align_prefers_the_nose_towards_the_goal(robot):
    c = Cycle(robot, Pose2D(1.0, 0.0, math.pi / 2), straight_path((1, 0), (2, 0)), Pose2D(2.0, 0.0))
    scores = c.critic("GoalAlign").score(c.rollouts([0.0, 0.0, -0.9], [0.0, 0.0, 0.9])).scores
    assert scores[0] < scores[1]


def test_rotate_to_goal_slows_then_turns_in_place(robot):
    path, goal = straight_path((0, 0), (2, 0)), Pose2D(2.0, 0.0, 1.0)
    moving = Cycle(robot, Pose2D(1.9, 0), path, goal, velocity=Twist(vx=0.3))
    verdict = moving.critic("RotateToGoal").score(moving.rollouts([0.35, 0.0, 0.0], [0.25, 0.0, 0.0]))
    assert list(verdict.rejected["Not slowing down near goal."]) == [True, False]
    stopped = Cycle(robot, Pose2D(1.9, 0), path, goal, velocity=Twist(vx=0.05))
    critic = stopped.critic("RotateToGoal")
    verdict = critic.score(stopped.rollouts([0.05, 0.0, 0.5], [0.0, 0.0, 0.5], [0.0, 0.0, -0.5]))
    assert list(verdict.rejected["Nonrotation command near goal."]) == [True, False, False]
    assert verdict.scores[1] < verdict.scores[2]
    far = Cycle(robot, Pose2D(0.5, 0), path, goal)
    assert not far.critic("RotateToGoal").score(far.rollouts(STRAIGHT)).scores.any()


def test_oscillation_rejects_flipping_back_until_the_robot_has_turned(robot):
    c = Cycle(robot, Pose2D(0, 0), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    critic = c.critic("Oscillation")
    critic.debrief(c.frame, Twist(wz=0.5))
    critic.debrief(c.frame, Twist(wz=-0.5))  # a flip: turning left again is now oscillating
    verdict = critic.score(c.rollouts([0.0, 0.0, 0.5], [0.0, 0.0, -0.5]))
    assert list(verdict.rejected["Trajectory is oscillating."]) == [True, False]
    turned = Cycle(robot, Pose2D(0, 0, 0.3), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    critic.debrief(turned.frame, Twist(wz=-0.5))
    assert not critic.score(c.rollouts([0.0, 0.0, 0.5])).rejected["Trajectory is oscillating."].any()


def test_prefer_forward_and_twirling_penalise_reversing_and_spinning(robot):
    c = Cycle(robot, Pose2D(0, 0), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    twists = c.rollouts([-0.3, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.0, 1.0])
    assert list(c.critic("PreferForward").score(twists).scores) == [1.0, 0.0, 10.0]
    assert list(c.critic("Twirling").score(twists).scores) == [0.0, 0.0, 1.0]


def test_obstacle_critics_score_the_last_pose_and_footprint_weighs_by_resolution(robot):
    # nav2's BaseObstacleCritic::scoreTrajectory keeps the last pose's cost (sum_scores: the sum), after
    # checking every pose. The robot backs onto a wall 0.09 m behind its rear edge (inscribed cost 253)
    # and the rollout drives 0.81 m away (0.2, 0.4, then 0.5 m/s for 1.6 s, in 0.1 s steps): its last
    # outline lies 0.9 m from the wall, beyond the 0.55 m inflation, and so does its centre.
    wall = [{"id": "wall", "center": [0.0, 0.8], "size": [6.0, 0.1]}]
    c = Cycle(robot, Pose2D(0.0, 0.2, -math.pi / 2), straight_path((0, 0.2), (0, -2)), Pose2D(0, -2), wall)
    away = c.rollouts([0.5, 0.0, 0.0])
    assert away.last[0, 1] == pytest.approx(0.2 - 0.81)
    footprint = c.critic("ObstacleFootprint")
    assert footprint._highest_costs(away.poses[0, :1])[0] == INSCRIBED_INFLATED_OBSTACLE
    assert footprint.score(away).scores[0] == 0.0
    assert footprint.weight == pytest.approx(0.05 * DEFAULTS["ObstacleFootprint.scale"])
    base = c.critic("BaseObstacle")
    assert c.costmap.lookup(c.costmap.costs, np.array([0.0, 0.2]))[0] > 0
    assert base.score(away).scores[0] == 0.0
    assert base.weight == DEFAULTS["BaseObstacle.scale"]
    summed = c.critic("BaseObstacle", **{"BaseObstacle.sum_scores": True}).score(away).scores[0]
    on_path = c.costmap.lookup(c.costmap.costs, away.poses[0, : away.counts[0], :2])[0]
    assert summed == on_path.sum() > 0


def test_path_distance_is_the_least_manhattan_distance_to_the_path(robot):
    # The plan runs from 10 cells east of the robot's cell to 20 cells north of it (the line 2x + y = 20 in
    # cells). Along it |x| + |y| = 20 - x, least (10) at its start; nav2's brushfire over 4-neighbours
    # finds that. The path cell nearest in the plane (by the foot of the perpendicular) is 11 away.
    here = Pose2D(0.025, 0.025)
    path = straight_path((0.525, 0.025), (0.025, 1.025))
    c = Cycle(robot, here, path, Pose2D(0.025, 1.025))
    in_place = c.rollouts([0.0, 0.0, 0.5])
    assert c.critic("PathDist").score(in_place).scores[0] == 10.0


def test_oscillation_resets_once_the_robot_has_moved_and_with_a_new_plan(robot):
    c = Cycle(robot, Pose2D(0, 0), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    critic = c.critic("Oscillation")
    critic.debrief(c.frame, Twist(vx=0.3))
    critic.debrief(c.frame, Twist(vx=-0.1))  # a flip of vx: forward is now oscillating
    forward = c.rollouts([0.3, 0.0, 0.0])
    assert critic.score(forward).rejected["Trajectory is oscillating."][0]
    nearby = Cycle(robot, Pose2D(-0.04, 0), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    critic.debrief(nearby.frame, Twist(vx=-0.1))  # 0.04 m from where it flipped: still oscillating
    assert critic.score(forward).rejected["Trajectory is oscillating."][0]
    moved = Cycle(robot, Pose2D(-0.06, 0), straight_path((0, 0), (2, 0)), Pose2D(2, 0))
    critic.debrief(moved.frame, Twist(vx=-0.1))  # beyond oscillation_reset_dist (0.05 m)
    assert not critic.score(forward).rejected["Trajectory is oscillating."][0]
    critic.debrief(c.frame, Twist(vx=0.3))
    critic.debrief(c.frame, Twist(vx=-0.1))
    critic.reset()  # a new plan
    assert not critic.score(forward).rejected["Trajectory is oscillating."][0]
