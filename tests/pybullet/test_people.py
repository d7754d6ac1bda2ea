"""People in the pybullet world: the lasers see them, ground truth measures them from the footprint, the
same seed walks them the same way, and the runner ends a trial when the robot runs into one but not when
one walks into a standing robot (and stays against it, not passing through)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.observation import Observation
from lpbench_core.outcome import Outcome
from lpbench_core.robot import RobotModel
from lpbench_core.runner import TrialEnded, TrialLoop
from lpbench_core.scenario import RunSettings

from .conftest import QUIET, make_world

FRONT = 0.45
"""m from ``base_link`` to the footprint's front edge (the MiR100 is 0.90 m long, centred)."""


def people_world(*groups: dict[str, Any]):
    return make_world(variants={"people": {"description": "people", "people": list(groups)}})


def standing(x: float, y: float = 0.0, behaviour: str = "impassive", radius: float = 0.25) -> dict[str, Any]:
    return {"id": "p", "count": 1, "start": {"points": [[x, y]]}, "behaviour": behaviour,
            "radius": [radius, radius]}


def test_the_lasers_see_a_person_and_ground_truth_measures_the_gap_from_the_footprint(simulate):
    sim = simulate(people_world(standing(2.0)), variant="people", **QUIET)
    obs = sim.observe()
    ahead = obs.scan_points()
    ahead = ahead[(np.abs(ahead[:, 1]) < 0.05) & (ahead[:, 0] > 0)]
    assert ahead[:, 0].min() == pytest.approx(2.0 - 0.25, abs=0.01)  # the near side of the person's cylinder
    people = sim.ground_truth().people
    assert people is not None and people.names == ("p_0",)
    assert people.distance[0] == pytest.approx(2.0 - 0.25 - FRONT, abs=1e-3)  # the base settles a little
    assert not people.contact[0]
    truth = sim.ground_truth()
    pose = np.array([[truth.pose.x, truth.pose.y, truth.pose.yaw]])
    assert sim.clearances(np.array([truth.t]), pose)[0] == np.inf  # people are not obstacles


def test_a_world_without_people_has_none(simulate):
    sim = simulate(make_world(), **QUIET)
    assert sim.ground_truth().people is None


def walked(simulate, seed: int) -> np.ndarray:
    group = {"id": "w", "count": 3, "start": {"area": [2.0, -3.0, 8.0, 3.0]}, "waypoints": [[12.0, 0.0], [-3.0, 0.0]]}
    sim = simulate(people_world(group), variant="people", seed=seed, **QUIET)
    track = []
    for _ in range(40):
        sim.step(0.05)
        track.append(sim.ground_truth().people.xy)
    return np.array(track)


def test_the_same_seed_walks_the_same_people_the_same_way(simulate):
    first, again, other = walked(simulate, 3), walked(simulate, 3), walked(simulate, 4)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first[0], other[0])
    assert np.abs(first[-1] - first[0]).max() > 1.0  # they walked


class Standing:
    """A local planner that keeps the robot where it is."""

    def set_plan(self, path: Any, goal: Pose2D, known_map: Any) -> None:
        pass

    def compute(self, obs: Observation) -> Twist:
        return Twist()

    def diagnostics(self) -> dict[str, float]:
        return {}


def loop(sim, robot: RobotModel, settings: RunSettings | None = None) -> TrialLoop:
    return TrialLoop(sim, None, Standing(), Pose2D(0.0, 0.0), Pose2D(10.0, 0.0), settings or RunSettings(), 0, 0,
                     robot)


def test_the_tracker_gives_the_planner_the_person_in_view_and_not_the_one_behind_a_wall(simulate, robot):
    wall = {"id": "wall", "center": [3.0, 0.0], "size": [0.2, 4.0, 1.0]}
    hidden, seen = standing(5.0), standing(1.5, 2.5)
    world = make_world(wall, variants={"people": {"description": "people", "people": [
        hidden | {"id": "hidden"}, seen | {"id": "seen"}]}})
    sim = simulate(world, variant="people", **QUIET)
    trial = loop(sim, robot, RunSettings(track_people=True, track_noise_xy=0.0, track_noise_v=0.0))
    trial.step_cycle()
    truth = sim.ground_truth().people
    assert truth.names == ("hidden_0", "seen_0")  # both stand in the world
    tracked = trial.observe().people
    assert tracked is not None and tracked.names == ("seen_0",)
    np.testing.assert_allclose(tracked.xy, truth.xy[1:], atol=1e-6)


def test_running_into_a_person_ends_the_trial(simulate, robot: RobotModel):
    sim = simulate(people_world(standing(1.2)), variant="people", **QUIET)
    trial = loop(sim, robot)
    trial.pending.append((0.0, Twist(vx=0.5)))
    with pytest.raises(TrialEnded) as ended:
        for _ in range(60):
            trial.step_cycle()
    assert ended.value.outcome.outcome is Outcome.COLLISION
    assert ended.value.outcome.message.startswith("ran into person p_0")
    people = sim.ground_truth().people
    assert people.contact[0] and people.distance[0] == 0.0


def test_a_person_walking_into_a_standing_robot_is_recorded_and_ends_nothing(simulate, robot: RobotModel):
    walker = {**standing(3.0), "waypoints": [[-3.0, 0.0]], "speed": {"mean": 1.0, "std": 0.0}}
    sim = simulate(people_world(walker), variant="people", **QUIET)
    trial = loop(sim, robot)
    touched, x = [], []
    for _ in range(120):  # 6 s: 3 m at 1 m/s would take it through the robot; it stops against it instead
        gt = trial.step_cycle()
        touched.append(bool(gt.people.contact[0]))
        x.append(gt.people.xy[0, 0] - gt.pose.x)
    assert touched[-1] and not touched[0]  # it walked into the robot and stays there, pressing on
    assert min(x) > FRONT + 0.25 - 0.002, min(x)  # its disc never more than the millimetre of contact inside
    trace_people = trial.recorder.freeze(start=Pose2D(0, 0), goal=Pose2D(10, 0), outcome=None, t_goal_received=0.0,
                                         t_end=sim.time, wall_time_s=0.0).people
    assert trace_people.contact[:, 0].any() and len(trace_people.t) == 120 * 4


def test_people_rate_must_divide_the_physics_rate(simulate):
    from lpbench_core.errors import UserError
    from lpbench_pybullet.params import SimulatorParams

    with pytest.raises(UserError, match="people_rate .* must divide physics_rate"):
        SimulatorParams(people_rate=70.0)
