"""The pedestrian model, run for real: people pass each other, react to the robot by behaviour, keep out of
walls, walk their routes, and the same seed gives the same tracks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint, Pose2D, Twist
from lpbench_core.crowd import build_crowd, crowd_for
from lpbench_core.people_walls import Walls
from lpbench_core.social_force import BODY_DEPTH, Crowd, RobotState, SocialForceParams
from lpbench_core.worlds import PeopleGroup, SpeedDistribution, parse_world

DT = 1.0 / 30.0  # s, the rate the simulator steps people at by default (people_rate)
FOOTPRINT = Footprint.rectangle(0.90, 0.586)  # the MiR100's outline


def box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """An axis-aligned box outline (map frame, m)."""
    return np.array([[x1, y1], [x0, y1], [x0, y0], [x1, y0]])


CORRIDOR = Walls([box(0.0, -0.2, 20.0, 0.0), box(0.0, 3.0, 20.0, 3.2)])  # 3 m wide, along x


def walk(crowd: Crowd, seconds: float, robot=None, dt: float = DT) -> np.ndarray:
    """The people's positions (T, P, 2) after every step of ``seconds``; ``robot``: a RobotState, or a
    function of the time (s) giving one."""
    track = []
    for k in range(int(round(seconds / dt))):
        crowd.step(dt, robot(k * dt) if callable(robot) else robot)
        track.append(crowd.positions)
    return np.array(track)


def gaps_to(robot: RobotState, track: np.ndarray, radius: float) -> np.ndarray:
    """Distance (m) from a person's disc to the robot's footprint along a (T, 2) track (< 0: overlap)."""
    return Walls([robot.outline()]).distances(track) - radius


def lone(behaviour: str, start=(2.0, 1.5), goal=(18.0, 1.5), walls: Walls | None = None, **params) -> Crowd:
    return Crowd([start], [[goal]], [1.3], [0.3], behaviour, False, walls, SocialForceParams(**params))


@pytest.mark.parametrize("dt", [1.0 / 240.0, 1.0 / 60.0, DT])
@pytest.mark.parametrize(("speeds", "radius"), [((1.34, 1.34), 0.3), ((1.8, 0.8), 0.25), ((1.8, 1.8), 0.3)])
def test_two_people_head_on_pass_each_other_without_touching(dt, speeds, radius):
    crowd = Crowd([[2.0, 1.5], [18.0, 1.5]], [[[18.0, 1.5]], [[2.0, 1.5]]], speeds, [radius, radius], "regular", False,
                  CORRIDOR)
    track = walk(crowd, 25.0, dt=dt)
    gap = np.linalg.norm(track[:, 0] - track[:, 1], axis=1) - 2 * radius
    assert gap.min() > 0.0  # discs never overlap
    assert crowd.finished.all()  # both reached their goals
    assert np.linalg.norm(crowd.positions - [[18.0, 1.5], [2.0, 1.5]], axis=1).max() < 0.8
    lateral = np.abs(track[:, :, 1] - 1.5).max(axis=0)
    assert (lateral > 0.2).all() and (lateral < 1.0).all()  # each stepped aside, and not into the walls
    # each to its own right: the one walking +x went to smaller y, the other to larger y
    passing = np.argmin(np.abs(track[:, 0, 0] - track[:, 1, 0]))
    assert track[passing, 0, 1] < 1.5 < track[passing, 1, 1]


@pytest.mark.parametrize("dt", [1.0 / 240.0, 1.0 / 60.0, DT])
def test_a_regular_person_steps_aside_for_a_stopped_robot(dt):
    robot = RobotState(10.0, 1.5, 0.0, footprint=FOOTPRINT)  # standing across the person's straight route
    crowd = lone("regular")
    track = walk(crowd, 25.0, robot, dt)[:, 0]
    assert gaps_to(robot, track, 0.3).min() > 0.1
    deviation = np.abs(track[:, 1] - 1.5).max()
    assert 0.4 < deviation < 1.5  # past the robot's half-width (0.29 m) plus its own radius, not much more
    assert crowd.finished[0]


def test_an_impassive_person_walks_into_the_robot_and_stays_against_it():
    robot = RobotState(10.0, 1.5, 0.0, footprint=FOOTPRINT)
    crowd = lone("impassive")
    track = walk(crowd, 25.0, robot)[:, 0]
    gaps = gaps_to(robot, track, 0.3)
    assert gaps.min() == pytest.approx(-BODY_DEPTH, abs=1e-9)  # into the footprint's outline, not through it
    assert gaps[-1] < 0.0 and not crowd.finished[0]  # still pressing on at the end: it ignores the robot
    assert np.abs(track[:, 1] - 1.5).max() < 1e-9  # and never steps aside


def test_an_impassive_person_off_the_robots_centre_line_slides_round_it():
    robot = RobotState(10.0, 1.5, 0.0, footprint=FOOTPRINT)
    crowd = lone("impassive", start=(2.0, 1.95), goal=(18.0, 1.95))  # its disc overlaps the robot's corner
    track = walk(crowd, 25.0, robot)[:, 0]
    gaps = gaps_to(robot, track, 0.3)
    assert gaps.min() >= -BODY_DEPTH - 1e-9 and (gaps < 0.0).any()  # it touched the corner, no deeper
    assert crowd.finished[0]  # and got past


def test_nobody_walks_through_a_robot_driving_at_them():
    def robot(t: float) -> RobotState:
        return RobotState.at(Pose2D(16.0 - 0.8 * t, 1.5, math.pi), Twist(vx=0.8), FOOTPRINT)

    crowd = lone("impassive")
    track = walk(crowd, 20.0, robot)[:, 0]
    gaps = np.array([gaps_to(robot(k * DT), track[k:k + 1], 0.3)[0] for k in range(len(track))])
    assert gaps.min() >= -BODY_DEPTH - 1e-9  # pushed back by it: never inside the footprint
    assert track[-1, 0] < 2.0  # all the way back past its start, in front of the robot


def test_a_scared_person_keeps_a_wider_berth_than_a_regular_one():
    robot = RobotState(10.0, 1.5, 0.0, footprint=FOOTPRINT)
    closest = {}
    for behaviour in ("regular", "scared"):
        crowd = lone(behaviour)
        closest[behaviour] = gaps_to(robot, walk(crowd, 40.0, robot)[:, 0], 0.3).min()
        assert crowd.finished[0]
    assert closest["scared"] > 1.0
    assert closest["scared"] > closest["regular"] + 0.8


def test_a_regular_person_makes_way_for_a_robot_driving_at_it():
    def robot(t: float) -> RobotState:
        return RobotState.at(Pose2D(16.0 - 0.8 * t, 1.5, math.pi), Twist(vx=0.8), FOOTPRINT)

    crowd = lone("regular")
    track = walk(crowd, 20.0, robot)[:, 0]
    gaps = [gaps_to(robot(k * DT), track[k:k + 1], 0.3)[0] for k in range(len(track))]
    assert min(gaps) > 0.05
    assert crowd.finished[0]


@pytest.mark.parametrize("dt", [1.0 / 240.0, 1.0 / 60.0, DT])
def test_a_curious_person_walks_up_to_the_robot_stays_a_while_and_walks_on(dt):
    robot = RobotState(10.0, 1.0, 0.0, footprint=FOOTPRINT)  # 3 m off the person's route at y = 4
    params = SocialForceParams()
    crowd = lone("curious", start=(2.0, 4.0), goal=(18.0, 4.0))
    track, states = [], []
    for _ in range(int(40.0 / dt)):
        crowd.step(dt, robot)
        track.append(crowd.positions[0])
        states.append(int(crowd.curious_state[0]))
    track, states = np.array(track), np.array(states)
    gap = gaps_to(robot, track, 0.3)
    assert states[0] == 0 and set(states) == {0, 1, 2}
    assert (np.diff(states) >= 0).all()  # curious once: walking, by the robot, walked on
    speed = np.linalg.norm(np.diff(track, axis=0), axis=1) / dt
    standing = (states[1:] == 1) & (speed < 0.05)
    assert standing.sum() * dt > 5.0  # it stood by the robot for a while
    assert np.abs(gap[1:][standing] - params.curious_stop_gap).max() < 0.25  # about 1 m from the footprint
    assert gap.min() > 0.5  # never bumped into it
    assert crowd.finished[0]  # and then went on to its goal


@pytest.mark.parametrize(("start", "wall"), [((2.0, 4.0), box(0.0, 2.4, 20.0, 2.6)), ((2.5, 4.0), None)],
                         ids=["behind a wall", "behind its back"])
def test_a_curious_person_ignores_a_robot_it_cannot_see(start, wall):
    robot = RobotState(10.0, 1.0, 0.0, footprint=FOOTPRINT) if wall is not None else RobotState(1.0, 4.0, 0.0,
                                                                                                  footprint=FOOTPRINT)
    crowd = lone("curious", start=start, goal=(18.0, 4.0), walls=Walls([wall]) if wall is not None else None)
    seen = set()
    for _ in range(int(20.0 / DT)):
        crowd.step(DT, robot)
        seen.add(int(crowd.curious_state[0]))
    assert seen == {0}
    assert crowd.finished[0]


WALL_WITH_GAP = Walls([box(9.9, 0.0, 10.1, 6.0), box(9.9, 7.4, 10.1, 12.0)])  # a door at y 6.0-7.4


@pytest.mark.parametrize("dt", [1.0 / 240.0, 1.0 / 60.0, DT])
def test_people_walk_through_the_gap_in_a_wall_and_never_through_the_wall(dt):
    crowd = Crowd([[5.0, 3.0], [5.0, 4.5], [4.0, 1.0]], [[[15.0, 8.0]]] * 3, [1.34, 1.0, 1.6], [0.25, 0.3, 0.2],
                  "regular", False, WALL_WITH_GAP)
    track = walk(crowd, 40.0, dt=dt)
    clearance = np.array([WALL_WITH_GAP.distances(track[:, k]) - crowd.radius[k] for k in range(3)])
    assert clearance.min() > 0.0  # no disc ever touched the wall
    for k in range(3):
        crossing = np.argmax(track[:, k, 0] > 10.0)
        assert 6.0 + crowd.radius[k] <= track[crossing, k, 1] <= 7.4 - crowd.radius[k]  # through the door
    assert crowd.finished.all()


def test_people_held_up_by_a_wall_stay_on_their_side():
    crowd = Crowd([[5.0, 3.0], [4.0, 1.0]], [[[15.0, 3.0]]] * 2, [1.34, 1.8], [0.25, 0.3], "regular", False,
                  WALL_WITH_GAP)  # the goal straight behind the wall: a local minimum they cannot leave
    track = walk(crowd, 30.0)
    assert (track[:, :, 0] < 9.9 - 0.2).all()
    assert not crowd.finished.any()


def test_looping_routes_cycle_and_open_routes_stop_at_their_end():
    square = [[2.0, 2.0], [6.0, 2.0], [6.0, 6.0], [2.0, 6.0]]
    crowd = Crowd([[2.0, 2.0], [12.0, 2.0]], [square, [[16.0, 2.0], [16.0, 6.0]]], [1.2, 1.2], [0.25, 0.25],
                  "regular", [True, False])
    visited = []
    for _ in range(int(60.0 / DT)):
        crowd.step(DT)
        if not visited or visited[-1] != crowd.waypoint[0]:
            visited.append(int(crowd.waypoint[0]))
    assert visited[:9] == [1, 2, 3, 0, 1, 2, 3, 0, 1]  # round and round (its start is waypoint 0)
    assert not crowd.finished[0]
    assert crowd.finished[1] and crowd.waypoint[1] == 1
    assert np.linalg.norm(crowd.positions[1] - [16.0, 6.0]) < 0.8
    assert np.linalg.norm(crowd.velocities[1]) < 0.01  # standing at the end of its route


def test_a_person_hurried_from_behind_stays_below_the_speed_cap():
    def robot(t: float) -> RobotState:  # catching up with a slow walker at 1 m/s
        return RobotState.at(Pose2D(1.0 + t, 1.5, 0.0), Twist(vx=1.0), FOOTPRINT)

    crowd = Crowd([[4.0, 1.5]], [[[18.0, 1.5]]], [0.5], [0.25], "regular", False)
    top = 0.0
    for k in range(int(15.0 / DT)):
        crowd.step(DT, robot(k * DT))
        top = max(top, float(np.linalg.norm(crowd.velocities[0])))
    assert top == pytest.approx(1.3 * 0.5)  # pushed up to the cap (uncapped, it would reach 0.84 m/s)


WORLD = {
    "name": "hall",
    "bounds": [0.0, 0.0, 20.0, 12.0],
    "areas": {"west": [1.0, 1.0, 6.0, 11.0], "east": [14.0, 1.0, 19.0, 11.0]},
    "obstacles": [{"id": "pillar", "shape": "cylinder", "radius": 0.5, "center": [10.0, 6.0]},
                  {"id": "kiosk", "size": [1.0, 2.0], "center": [3.5, 6.0]}],
    "tasks": [{"name": "main", "start": [10.0, 1.0, 1.5708], "goal": [10.0, 11.0, 1.5708]}],
    "variants": {"crowd": {"people": [
        {"count": 6, "start": {"area": "west"}, "goals": {"areas": ["east", "west"], "count": 4}},
        {"id": "visitors", "count": 2, "start": {"area": "east"}, "waypoints": [[15.0, 3.0], [15.0, 9.0]],
         "behaviour": "curious", "speed": {"mean": 1.0, "std": 0.2, "min": 0.6, "max": 1.4}},
        {"id": "guard", "count": 1, "start": {"points": [[10.0, 9.0]]}, "behaviour": "scared"},
    ]}},
}


def robot_crossing(t: float) -> RobotState:
    """The robot driving north through the hall at 0.6 m/s."""
    return RobotState.at(Pose2D(10.0, 1.0 + 0.6 * min(t, 15.0), math.pi / 2), Twist(vx=0.6 if t < 15.0 else 0.0),
                         FOOTPRINT)


def test_the_same_seed_gives_the_same_tracks_and_another_seed_other_people():
    instance = parse_world(WORLD).instance("crowd")
    tracks, speeds, starts = {}, {}, {}
    for label, seed in (("a", 7), ("b", 7), ("c", 8)):
        crowd = crowd_for(instance, seed, keep_clear=[(10.0, 1.0, 0.6)])
        starts[label] = crowd.positions
        speeds[label] = crowd.desired_speed
        tracks[label] = walk(crowd, 10.0, robot_crossing)
    assert np.array_equal(tracks["a"], tracks["b"])
    assert not np.array_equal(speeds["a"], speeds["c"])
    assert not np.array_equal(starts["a"], starts["c"])


def test_a_crowd_is_drawn_from_its_groups():
    instance = parse_world(WORLD).instance("crowd")
    crowd = crowd_for(instance, 3, keep_clear=[(10.0, 1.0, 0.6)])
    assert crowd.ids == ("people_0_0", "people_0_1", "people_0_2", "people_0_3", "people_0_4", "people_0_5",
                         "visitors_0", "visitors_1", "guard_0")
    p = crowd.positions
    x0, y0, x1, y1 = WORLD["areas"]["west"]
    assert ((p[:6] >= [x0, y0]) & (p[:6] <= [x1, y1])).all()
    assert ((p[6:8, 0] >= 14.0) & (p[6:8, 0] <= 19.0)).all()
    assert p[8].tolist() == [10.0, 9.0]
    walls = Walls.from_obstacles(instance.obstacles)
    assert (walls.distances(p) >= crowd.radius + 0.05).all()  # clear of the kiosk and the pillar
    apart = np.linalg.norm(p[:, None] - p[None], axis=2) - crowd.radius[:, None] - crowd.radius[None]
    assert (apart[~np.eye(len(p), dtype=bool)] >= 0.1).all()
    assert (np.hypot(p[:, 0] - 10.0, p[:, 1] - 1.0) >= 0.6 + crowd.radius + 0.1).all()  # the robot's start
    assert ((crowd.radius >= 0.2) & (crowd.radius <= 0.3)).all()
    assert ((crowd.desired_speed[:6] >= 0.5) & (crowd.desired_speed[:6] <= 1.8)).all()
    assert ((crowd.desired_speed[6:8] >= 0.6) & (crowd.desired_speed[6:8] <= 1.4)).all()
    routes = crowd._route
    assert (crowd.route_length[:6] == 4).all()
    east, west = routes[:6, [0, 2]], routes[:6, [1, 3]]  # goals alternate between the two areas
    assert ((east.real >= 14.0) & (east.real <= 19.0)).all() and ((west.real >= 1.0) & (west.real <= 6.0)).all()
    assert np.allclose(routes[6, :2], [15 + 3j, 15 + 9j])
    assert crowd.route_length[8] == 1 and crowd.finished[8]  # the guard has no route: it stands
    assert crowd.behaviour.tolist() == [0] * 6 + [2, 2, 3]


def test_a_group_draws_the_same_people_whatever_the_other_groups():
    one = PeopleGroup(id="a", count=3, start_area=(0.0, 0.0, 10.0, 10.0), goal_areas=((0.0, 0.0, 10.0, 10.0),),
                      goal_count=3)
    other = PeopleGroup(id="b", count=2, start_area=(20.0, 0.0, 30.0, 10.0), waypoints=((25.0, 5.0),),
                        speed=SpeedDistribution(mean=1.0))
    alone = build_crowd([one], Walls(), seed=11)
    together = build_crowd([other, one], Walls(), seed=11)  # drawn from streams keyed by the id, not the order
    for name in ("positions", "desired_speed", "radius"):
        assert np.array_equal(getattr(alone, name), getattr(together, name)[2:])
    assert np.array_equal(alone._route, together._route[2:, :3])


def test_an_area_too_small_for_its_group_is_refused_naming_the_world():
    group = PeopleGroup(id="packed", count=40, start_area=(0.0, 0.0, 2.0, 2.0))
    with pytest.raises(UserError, match="people group 'packed', person .*: found no free place in the area"):
        build_crowd([group], Walls(), seed=1)
    packed = {**WORLD, "variants": {"crowd": {"people": [{"count": 40, "start": {"area": [1, 1, 3, 3]}}]}}}
    with pytest.raises(UserError, match=r"^hall: variant 'crowd', seed 5: people group 'people_0', person \d+: "):
        crowd_for(parse_world(packed).instance("crowd"), 5)


def test_walls_measure_signed_distances_to_boxes_and_circles():
    walls = Walls([box(0.0, 0.0, 2.0, 1.0)], [(5.0, 0.0, 0.5)])
    points = np.array([[1.0, 2.0], [3.0, 2.0], [1.0, 0.8], [5.0, 1.5], [5.0, 0.2], [2.5, 0.5]])
    expected = [1.0, math.hypot(1.0, 1.0), -0.2, 1.0, -0.3, 0.5]
    assert walls.distances(points) == pytest.approx(expected)
    gap, normal = walls.gaps(points[:, 0] + 1j * points[:, 1])
    assert normal[0, 0] == pytest.approx(1j)  # from the box's top edge up to the point
    assert normal[2, 0] == pytest.approx(1j)  # inside, near the top edge: out through it (the push)
    with pytest.raises(ValueError, match="not convex"):
        Walls([np.array([[0, 0], [2, 0], [1, 0.2], [2, 1], [0, 1]])])


def test_the_robot_velocity_is_taken_into_the_map_frame():
    robot = RobotState.at(Pose2D(1.0, 2.0, math.pi / 2), Twist(vx=0.5, vy=0.1), FOOTPRINT)
    assert (robot.vx, robot.vy) == pytest.approx((-0.1, 0.5))
    assert robot.outline() == pytest.approx(FOOTPRINT.at(Pose2D(1.0, 2.0, math.pi / 2)))
