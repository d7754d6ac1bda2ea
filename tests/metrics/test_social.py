"""Metrics among people, and path irregularity, on traces with hand-computed values.

Unless a test says otherwise, people have a 0.25 m radius and the robot is a disc of 0.5 m: the recorded
distance is the centre distance less 0.75 m.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Pose2D
from lpbench_metrics.social import PathIrregularity, PeopleCollisions, PeopleProximity, TimeToCollision

from .metric_traces import build_people_trace, build_trace

PEOPLE_VALUES = ("people_distance_min", "intimate_space_time", "personal_space_time", "time_to_collision_min",
                 "people_collisions", "people_collisions_robot_caused")


def people_values(trace) -> dict[str, float]:
    """Every value about people, at the default parameters."""
    return {**PeopleProximity().compute(trace), **TimeToCollision().compute(trace), **PeopleCollisions().compute(trace)}


class TestProximity:
    def test_a_person_standing_inside_the_intimate_zone(self):
        # Robot standing at the origin for 5 s; a person's centre 1.05 m away: 0.3 m from the robot.
        trace = build_people_trace(np.arange(11) * 0.5, [[1.05, 0.0]])
        assert PeopleProximity().compute(trace) == pytest.approx(
            {"people_distance_min": 0.3, "intimate_space_time": 5.0, "personal_space_time": 5.0})

    def test_a_person_standing_inside_the_personal_zone_only(self):
        # 1.5 m centre to centre: 0.75 m, beyond 0.45 m and within 1.2 m, all 5 s.
        trace = build_people_trace(np.arange(11) * 0.5, [[0.0, 1.5]])
        assert PeopleProximity().compute(trace) == pytest.approx(
            {"people_distance_min": 0.75, "intimate_space_time": 0.0, "personal_space_time": 5.0})

    def test_time_with_several_people_near_counts_once(self):
        trace = build_people_trace(np.arange(11) * 0.5, [[1.05, 0.0], [-1.05, 0.0]])
        assert PeopleProximity().compute(trace)["intimate_space_time"] == pytest.approx(5.0)

    def test_driving_past_a_standing_person(self):
        # Robot along y = 0 at 0.5 m/s, x = -5 .. 5 m, sampled each second; person at (0, 1): distance
        # sqrt(x^2 + 1) - 0.75. Intimate (< 0.45 m): x^2 < 1.2^2 - 1 = 0.44, at x = -0.5, 0, 0.5 (t = 9..11 s):
        # two whole intervals and two halves at the edges = 3 s. Personal (< 1.2 m): x^2 < 1.95^2 - 1 = 2.8025,
        # at x = -1.5 .. 1.5 (t = 7..13 s): 6 + 1 = 7 s. Closest at x = 0: 1 - 0.75 = 0.25 m.
        t = np.arange(21.0)
        trace = build_people_trace(t, [[0.0, 1.0]], x=0.5 * t - 5.0, vx=0.5)
        assert PeopleProximity().compute(trace) == pytest.approx(
            {"people_distance_min": 0.25, "intimate_space_time": 3.0, "personal_space_time": 7.0})

    def test_thresholds_are_parameters(self):
        trace = build_people_trace(np.arange(11) * 0.5, [[0.0, 1.5]])
        values = PeopleProximity(intimate_distance=0.8, personal_distance=0.5).compute(trace)
        assert values["intimate_space_time"] == pytest.approx(5.0)
        assert values["personal_space_time"] == 0.0


class TestTimeToCollision:
    def test_head_on_approach(self):
        # Robot heading +y at 1 m/s from the origin, a person from (0, 5) walking -y at 1.5 m/s, for 1 s: the gap
        # 5 - 0.75 m closes at 2.5 m/s, and is smallest at the last sample, 5 - 2.5 * 1 - 0.75 = 1.75 m.
        t = np.arange(5) * 0.25
        xy = np.stack([np.zeros_like(t), 5.0 - 1.5 * t], axis=1)[:, None, :]
        trace = build_people_trace(t, xy, people_velocity=[0.0, -1.5], y=t, yaw=math.pi / 2, vx=1.0)
        expected = (5.0 - 2.5 * 1.0 - 0.25 - 0.5) / (1.0 + 1.5)
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == pytest.approx(expected)

    def test_the_robot_is_as_wide_as_its_recorded_distance_says(self):
        # A footprint reaching 0.85 m ahead (the recorder says 3 - 0.25 - 0.85 = 1.9 m to a person 3 m ahead),
        # whatever disc the helper would have drawn: the person walking at 1 m/s closes 1.9 m in 1.9 s.
        trace = build_people_trace([0.0], [[3.0, 0.0]], people_velocity=[-1.0, 0.0], people_distance=[[1.9]])
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == pytest.approx(1.9)

    def test_a_person_passing_off_centre(self):
        # Standing robot; a person at (4, 0.6) walking -x at 1 m/s. Contact when the centres are 0.75 m apart:
        # (4 - tau)^2 + 0.6^2 = 0.75^2, 4 - tau = sqrt(0.5625 - 0.36) = 0.45, tau = 3.55 s.
        trace = build_people_trace([0.0], [[4.0, 0.6]], people_velocity=[-1.0, 0.0])
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == pytest.approx(3.55)

    @pytest.mark.parametrize(("xy", "velocity"), [([4.0, 0.8], [-1.0, 0.0]), ([4.0, 0.0], [1.0, 0.0]),
                                                  ([4.0, 0.0], [0.0, 0.0])],
                             ids=["passing wide", "walking away", "both standing"])
    def test_never_meeting_is_the_horizon(self, xy, velocity):
        trace = build_people_trace([0.0], [xy], people_velocity=velocity)
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == 10.0

    def test_capped_at_the_horizon(self):
        # 30 - 0.75 m closing at 1 m/s: 29.25 s, beyond the default 10 s.
        trace = build_people_trace([0.0], [[30.0, 0.0]], people_velocity=[-1.0, 0.0])
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == 10.0
        assert TimeToCollision(horizon=40.0).compute(trace)["time_to_collision_min"] == pytest.approx(29.25)

    def test_touching_is_zero(self):
        trace = build_people_trace([0.0, 1.0], [[0.7, 0.0]])
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == 0.0

    def test_the_smallest_over_people(self):
        # Robot at 1 m/s along +x towards a person standing 3 m ahead (2.25 m in 2.25 s) and away from one behind.
        trace = build_people_trace([0.0], [[3.0, 0.0], [-1.0, 0.0]], vx=1.0)
        assert TimeToCollision().compute(trace)["time_to_collision_min"] == pytest.approx(2.25)


class TestPeopleCollisions:
    def test_the_robot_driving_into_a_standing_person(self):
        # x = t at 1 m/s towards a person at (2, 0): touching from x = 1.25 m on, one contact, the robot's.
        t = np.arange(9) * 0.25
        trace = build_people_trace(t, [[2.0, 0.0]], x=t, vx=1.0)
        assert PeopleCollisions().compute(trace) == {"people_collisions": 1.0, "people_collisions_robot_caused": 1.0}

    def test_a_person_walking_into_a_stopped_robot(self):
        t = np.arange(9) * 0.25
        xy = np.stack([2.0 - t, np.zeros_like(t)], axis=1)[:, None, :]
        trace = build_people_trace(t, xy, people_velocity=[-1.0, 0.0])
        assert PeopleCollisions().compute(trace) == {"people_collisions": 1.0, "people_collisions_robot_caused": 0.0}

    @pytest.mark.parametrize(("robot_vx", "person_vx", "robot_caused"), [
        (1.0, -0.5, 1.0),  # head-on, the robot faster
        (0.5, -1.0, 0.0),  # head-on, the person faster
        (1.0, 0.5, 1.0),   # the robot catching up with a person walking away from it
        (-0.5, -1.0, 0.0),  # the person catching up with the robot backing away
        (-0.2, 0.5, 0.0),  # both moving apart (one sliding past the other's side): the robot ran into nobody
    ])
    def test_whoever_moves_towards_the_other_faster(self, robot_vx, person_vx, robot_caused):
        # Touching from the first sample, the person 0.7 m ahead of the robot along +x.
        trace = build_people_trace([0.0], [[0.7, 0.0]], people_velocity=[person_vx, 0.0], vx=robot_vx)
        assert PeopleCollisions().compute(trace)["people_collisions_robot_caused"] == robot_caused

    def test_the_rule_follows_the_robots_heading(self):
        # Robot facing -y, backing (vx = -1 m/s) towards a person standing at (0, 0.7) behind it: its own doing.
        trace = build_people_trace([0.0], [[0.0, 0.7]], yaw=-math.pi / 2, vx=-1.0)
        assert PeopleCollisions().compute(trace)["people_collisions_robot_caused"] == 1.0

    def test_two_separate_contacts_count_two(self):
        # Both standing: ties go to the person (the robot's 0 m/s does not exceed the person's).
        trace = build_people_trace(np.arange(6.0), [[3.0, 0.0]], people_contact=[[0], [1], [1], [0], [1], [0]])
        assert PeopleCollisions().compute(trace) == {"people_collisions": 2.0, "people_collisions_robot_caused": 0.0}

    def test_each_person_touched_is_a_contact(self):
        trace = build_people_trace(np.arange(3.0), [[0.7, 0.0], [-0.7, 0.0]], people_contact=[[1, 1], [1, 1], [0, 1]])
        assert PeopleCollisions().compute(trace)["people_collisions"] == 2.0

    def test_no_contact(self):
        trace = build_people_trace(np.arange(3.0), [[3.0, 0.0]])
        assert PeopleCollisions().compute(trace) == {"people_collisions": 0.0, "people_collisions_robot_caused": 0.0}


class TestWithoutPeople:
    def test_people_values_are_undefined_and_path_irregularity_is_not(self):
        trace = build_trace(np.arange(5.0), x=np.arange(5.0), goal=Pose2D(10.0, 0.0))
        values = people_values(trace)
        assert list(values) == list(PEOPLE_VALUES)
        assert all(math.isnan(v) for v in values.values())
        assert PathIrregularity().compute(trace) == {"path_irregularity": 0.0}

    def test_no_samples(self):
        trace = build_trace([])
        assert all(math.isnan(v) for v in people_values(trace).values())
        assert math.isnan(PathIrregularity().compute(trace)["path_irregularity"])

    def test_people_recorded_at_other_times_are_refused(self):
        trace = build_people_trace(np.arange(3.0), [[3.0, 0.0]])
        shorter = dataclasses.replace(trace, samples={k: v[:2] for k, v in trace.samples.items()})
        with pytest.raises(ValueError, match="3 states and 3 times, the robot at 2 samples"):
            TimeToCollision().compute(shorter)


class TestPathIrregularity:
    def test_driving_straight_at_the_goal(self):
        x = np.linspace(0.0, 10.0, 101)
        trace = build_trace(np.arange(101) * 0.1, x=x, vx=1.0, goal=Pose2D(10.0, 0.0))
        assert PathIrregularity().compute(trace)["path_irregularity"] == pytest.approx(0.0, abs=1e-12)

    def test_a_constant_offset_heading(self):
        # Moving along +x towards a goal ahead on the x axis while heading 0.3 rad off it.
        x = np.linspace(0.0, 5.0, 51)
        trace = build_trace(np.arange(51) * 0.1, x=x, yaw=0.3, goal=Pose2D(10.0, 0.0))
        assert PathIrregularity().compute(trace)["path_irregularity"] == pytest.approx(0.3)

    def test_passing_beside_the_goal(self):
        # Heading +x at (0, 0), (1, 0), (2, 0) with the goal at (3, 1): angles atan(1/3), atan(1/2), pi/4, and
        # atan(1/3) + atan(1/2) = pi/4, so the mean is (pi/2) / 3. The last sample, at the goal, is skipped.
        trace = build_trace(np.arange(4.0), x=[0.0, 1.0, 2.0, 3.0], y=[0.0, 0.0, 0.0, 1.0], goal=Pose2D(3.0, 1.0))
        assert PathIrregularity().compute(trace)["path_irregularity"] == pytest.approx(math.pi / 6)

    def test_backing_towards_the_goal(self):
        trace = build_trace(np.arange(3.0), x=[0.0, 0.5, 1.0], yaw=math.pi, vx=-0.5, goal=Pose2D(5.0, 0.0))
        assert PathIrregularity().compute(trace)["path_irregularity"] == pytest.approx(math.pi)

    def test_the_maps_origin_does_not_matter(self):
        # Heading +x at (0, 10) with the goal at (10, 10): 0, though the position vector is a quarter turn off
        # the line to the goal (what SocNavBench's code measures).
        trace = build_trace(np.arange(3.0), x=[0.0, 0.5, 1.0], y=10.0, goal=Pose2D(10.0, 10.0))
        assert PathIrregularity().compute(trace)["path_irregularity"] == pytest.approx(0.0)

    def test_turning_at_the_goal_is_not_path_irregularity(self):
        # Two samples driving at the goal (0), then two 0.1 m short of it turned a quarter turn away: skipped
        # inside the default 0.25 m, counted inside 0.05 m, (0 + 0 + pi/2 + pi/2) / 4 = pi/4.
        trace = build_trace(np.arange(4.0), x=[0.0, 1.0, 1.9, 1.9], yaw=[0.0, 0.0, math.pi / 2, math.pi / 2],
                            goal=Pose2D(2.0, 0.0))
        assert PathIrregularity().compute(trace)["path_irregularity"] == pytest.approx(0.0)
        nearer = PathIrregularity(xy_goal_tolerance=0.05)
        assert nearer.compute(trace)["path_irregularity"] == pytest.approx(math.pi / 4)

    def test_standing_at_the_goal_is_undefined(self):
        trace = build_trace(np.arange(3.0), x=2.0, goal=Pose2D(2.0, 0.0))
        assert math.isnan(PathIrregularity().compute(trace)["path_irregularity"])


@pytest.mark.parametrize(("metric", "parameter"), [
    (PeopleProximity, "intimate_distance"), (PeopleProximity, "personal_distance"), (TimeToCollision, "horizon"),
    (PathIrregularity, "xy_goal_tolerance"),
])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
def test_rejects_impossible_parameters(metric, parameter, value):
    with pytest.raises(UserError, match=parameter):
        metric(**{parameter: value})

