"""TEB with tracked people as teb_local_planner's dynamic obstacles, with real IPOPT solves: the constant-velocity
prediction along the band, the dynamic-obstacle term of the objective, the scan clearing around tracked people,
a constructed crossing driven in a closed loop, and that a cycle without tracked people is what it was before.
Scenes are in ``map`` = the robot's start frame."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Footprint, Path, Pose2D, Twist, segment_distances
from lpbench_core.params import read_param_file
from lpbench_core.people import TrackedPeople
from lpbench_core.robot import RobotModel
from lpbench_core.scenario import RunSettings
from lpbench_teb.band import Band
from lpbench_teb.config import DEFAULTS
from lpbench_teb.footprint import footprint_touches_discs
from lpbench_teb.plugin import make_teb
from lpbench_teb.problem import (
    PERSON_FIELDS,
    BandProblem,
    ProblemSpec,
    built_solver,
    dynamic_slots,
    predicted_positions,
)

from .conftest import observe

CONTROL_PERIOD = 0.05
"""s, the runner's default control period (20 Hz)."""
PERSON_RADIUS = 0.25
"""m, a person's disc (the worlds draw radii in [0.2, 0.3])."""
WALK_SPEED = 1.2
"""m/s, the crossing person's speed."""
MEET_X = 4.0
"""m along the robot's way where the crossing person would meet it if neither gave way."""
MEET_T = 4.25
"""s: when the robot, from rest at 2 m/s² up to 1 m/s, reaches :data:`MEET_X` (0.25 m in 0.5 s, then 1 m/s)."""
GOAL = Pose2D(8.0, 0.0)
SIZE = 11
"""Poses of the bands the problem-level tests solve: ten 0.3 s intervals."""


def straight_path(length: float) -> Path:
    xs = np.linspace(0.0, length, int(length / 0.1) + 1)
    return Path.from_xy(np.column_stack([xs, np.zeros_like(xs)]))


def circle(cx: float, cy: float, radius: float, spacing: float = 0.01) -> FloatArray:
    """Points (m, map) every ``spacing`` along the circle of ``radius`` round (cx, cy): a person's outline."""
    a = np.linspace(0.0, 2 * math.pi, max(int(2 * math.pi * radius / spacing), 24), endpoint=False)
    return np.column_stack([cx + radius * np.cos(a), cy + radius * np.sin(a)])


def tracked(xy: FloatArray, velocity: FloatArray, radius: float = PERSON_RADIUS) -> TrackedPeople:
    xy, velocity = np.atleast_2d(xy).astype(float), np.atleast_2d(velocity).astype(float)
    return TrackedPeople(tuple(f"p{i}" for i in range(len(xy))), xy, velocity, np.full(len(xy), radius))


def footprint_to_disc(footprint: Footprint, pose: Pose2D, centre: FloatArray, radius: float) -> float:
    """Distance (m) from the footprint polygon at ``pose`` to the disc at ``centre`` (0 while they overlap),
    as the simulator records a person's ``distance``."""
    local = pose.inverse().transform_points(np.atleast_2d(centre))
    if footprint.contains(local)[0]:
        return 0.0
    v = footprint.vertices
    edges = np.roll(v, -1, axis=0) - v
    gap = segment_distances(np.repeat(local, len(v), axis=0), v, edges).min()
    return max(float(gap) - radius, 0.0)


def base_step(pose: Pose2D, velocity: Twist, cmd: Twist, dt: float = CONTROL_PERIOD) -> tuple[Pose2D, Twist]:
    """One control period of a unicycle base whose twist follows the command within TEB's default
    acceleration limits (as the simulator's drive does)."""
    dv, dw = DEFAULTS["acc_lim_x"] * dt, DEFAULTS["acc_lim_theta"] * dt
    v = Twist(vx=velocity.vx + float(np.clip(cmd.vx - velocity.vx, -dv, dv)),
              wz=velocity.wz + float(np.clip(cmd.wz - velocity.wz, -dw, dw)))
    heading = pose.yaw + v.wz * dt / 2
    return Pose2D(pose.x + v.vx * math.cos(heading) * dt, pose.y + v.vx * math.sin(heading) * dt,
                  pose.yaw + v.wz * dt), v


@dataclasses.dataclass
class Drive:
    """A closed-loop drive: the robot's poses and commands per cycle and its smallest distance to a person."""

    poses: list[Pose2D]
    commands: list[Twist]
    people_distance_min: float
    reached: bool


def drive_among(planner, people_xy: FloatArray, people_v: FloatArray, track: bool, limit: float = 14.0) -> Drive:
    """Drive ``planner`` from the origin along +x to :data:`GOAL` among people walking at constant velocity
    (they do not give way), the scan seeing each person's outline and, with ``track``, the observation
    carrying them as tracked people; stops at the goal or after ``limit`` s."""
    people_xy, people_v = np.atleast_2d(people_xy).astype(float), np.atleast_2d(people_v).astype(float)
    planner.set_plan(straight_path(GOAL.x), GOAL, None)
    pose, velocity, t = Pose2D(0.0, 0.0), Twist(), 0.0
    poses, commands, nearest = [pose], [], math.inf
    footprint = planner.robot.footprint
    while t < limit:
        xy = people_xy + t * people_v
        scene = np.vstack([circle(x, y, PERSON_RADIUS) for x, y in xy])
        obs = observe(scene, pose, velocity, t)
        if track:
            obs = dataclasses.replace(obs, people=tracked(xy, people_v))
        try:
            cmd = planner.compute(obs)
        except PlanningFailed:
            cmd = Twist()  # as the runner does: stop for this cycle (the band is rebuilt in the next)
        commands.append(cmd)
        if planner.diagnostics()["goal_reached"]:
            return Drive(poses, commands, nearest, True)
        pose, velocity = base_step(pose, velocity, cmd)
        t += CONTROL_PERIOD
        poses.append(pose)
        nearest = min([nearest] + [footprint_to_disc(footprint, pose, c, PERSON_RADIUS)
                                   for c in people_xy + t * people_v])
    return Drive(poses, commands, nearest, False)


def crossing_person() -> tuple[FloatArray, FloatArray]:
    """One person walking +y at :data:`WALK_SPEED` who reaches the robot's way at :data:`MEET_X` at
    :data:`MEET_T`, when the robot driving at full speed would get there too."""
    return np.array([[MEET_X, -WALK_SPEED * MEET_T]]), np.array([[0.0, WALK_SPEED]])


def spec_of(robot: RobotModel, **params: Any) -> ProblemSpec:
    """The problem spec with dynamic-obstacle slots of a TEB planner with ``params`` (bands of :data:`SIZE`)."""
    planner = make_teb({**DEFAULTS, "min_samples": SIZE, "max_samples": SIZE, **params}, robot)
    return planner.dynamic_spec


def straight_band(length: float = 3.0) -> Band:
    return Band(np.linspace([0.0, 0.0, 0.0], [length, 0.0, 0.0], SIZE), np.full(SIZE - 1, 0.3))


def initial_cost(spec: ProblemSpec, band: Band, people: FloatArray | None) -> float:
    """The objective at ``band`` itself (IPOPT stopped before its first iteration), no static obstacle near."""
    inner = SIZE - 2
    far = np.full((inner, spec.obstacles_per_pose, 2), 1e3)
    problem = BandProblem(dataclasses.replace(spec, max_iter=0), SIZE)
    return problem.solve(band, (0.0, 0.0), True, far, np.zeros((inner, 2)), np.zeros(inner), people).cost


# -- parameters ---------------------------------------------------------------------------------------------


def test_the_dynamic_obstacle_parameters_have_teb_names_and_defaults():
    assert DEFAULTS["weight_dynamic_obstacle"] == 50.0
    assert DEFAULTS["weight_dynamic_obstacle_inflation"] == 0.1
    assert DEFAULTS["dynamic_obstacle_inflation_dist"] == 0.6
    assert DEFAULTS["include_dynamic_obstacles"] is True  # teb's .cfg says False: lpbench uses what a run tracks
    assert DEFAULTS["max_dynamic_obstacles"] >= 1 and DEFAULTS["dynamic_obstacle_clearing_margin"] > 0.0


def test_the_dynamic_obstacle_parameters_load_from_a_teb_yaml(tmp_path, robot):
    text = """
TebLocalPlannerROS:
  odom_topic: odom
  map_frame: map
  min_obstacle_dist: 0.4
  inflation_dist: 0.6
  include_dynamic_obstacles: true
  dynamic_obstacle_inflation_dist: 0.8
  weight_obstacle: 50
  weight_dynamic_obstacle: 25.0
  weight_dynamic_obstacle_inflation: 0.2
"""
    path = tmp_path / "teb_local_planner_params.yaml"
    path.write_text(text)
    params = read_param_file(path, DEFAULTS)
    assert params["weight_dynamic_obstacle"] == 25.0 and params["dynamic_obstacle_inflation_dist"] == 0.8
    one_size = {"min_samples": SIZE, "max_samples": SIZE}  # build one problem size only
    spec = make_teb({**DEFAULTS, **params, **one_size}, robot).dynamic_spec
    assert spec.weights.dynamic_obstacle == 25.0 and spec.weights.dynamic_obstacle_inflation == 0.2
    assert spec.dynamic_obstacle_inflation_dist == 0.8 and spec.min_obstacle_dist == 0.4
    assert spec.dynamic_obstacles == DEFAULTS["max_dynamic_obstacles"]
    assert make_teb({**DEFAULTS, "include_dynamic_obstacles": False, **one_size}, robot).dynamic_spec is None


# -- the problem -----------------------------------------------------------------------------------------------


def test_predicted_positions_walk_on_at_constant_velocity_along_the_band():
    band = Band(np.zeros((5, 3)), np.array([0.2, 0.3, 0.4, 0.5]))
    people = np.array([[1.0, 2.0, 0.5, -1.0, 0.3], [-3.0, 0.0, 0.0, 1.2, 0.2]])
    predicted = predicted_positions(people, band.times)
    assert band.times.tolist() == pytest.approx([0.0, 0.2, 0.5, 0.9, 1.4])
    for k, t in enumerate(band.times):
        assert predicted[k, 0] == pytest.approx([1.0 + 0.5 * t, 2.0 - 1.0 * t])
        assert predicted[k, 1] == pytest.approx([-3.0, 1.2 * t])


def test_unused_slots_hold_still_obstacles_far_away():
    slots = dynamic_slots(np.array([[1.0, 2.0, 0.5, 0.0, 0.3]]), 3, np.array([5.0, 6.0, 0.0]))
    assert slots.shape == (3, PERSON_FIELDS)
    assert slots[0].tolist() == [1.0, 2.0, 0.5, 0.0, 0.3]
    assert slots[1:].tolist() == [[1005.0, 6.0, 0.0, 0.0, 0.0]] * 2
    with pytest.raises(ValueError):
        dynamic_slots(np.zeros((4, PERSON_FIELDS)), 3, np.zeros(3))


def test_the_dynamic_obstacle_term_penalises_the_predicted_distance_at_each_pose_time(robot):
    """The objective's dynamic-obstacle term at a straight band equals teb's edge summed over the inner poses,
    with the person where the constant-velocity model puts them at each pose's cumulative time."""
    spec = spec_of(robot, **{"footprint_model.type": "point"})  # the distance is then from base_link's origin
    band = straight_band()
    # a person crossing the band's line: at (1.5, -1.2) now, walking +y at 1.2 m/s, radius 0.25 m
    person = np.array([[1.5, -1.2, 0.0, 1.2, PERSON_RADIUS]])
    times = band.times[1:-1]
    centres = predicted_positions(person, times)[:, 0]
    dist = np.hypot(*(band.poses[1:-1, :2] - centres).T) - PERSON_RADIUS
    w = spec.weights
    below_min = np.maximum(0.0, spec.min_obstacle_dist + spec.penalty_epsilon - dist)
    below_inflation = np.maximum(0.0, spec.dynamic_obstacle_inflation_dist - dist)
    expected = w.dynamic_obstacle * np.sum(below_min**2) + w.dynamic_obstacle_inflation * np.sum(below_inflation**2)
    assert expected > 0.0
    without = initial_cost(spec, band, None)
    assert initial_cost(spec, band, person) - without == pytest.approx(expected, rel=1e-9)
    # the same person standing still at its start costs nothing here: only the prediction brings it near
    assert initial_cost(spec, band, np.array([[1.5, -1.2, 0.0, 0.0, PERSON_RADIUS]])) == pytest.approx(without)


def test_the_band_keeps_clear_of_where_the_person_will_be(robot):
    """Optimised from rest to rest in a few rounds (each predicting the person to the band's times as the
    round starts, as the planner's outer rounds do), the band keeps clear of the person at every pose's
    time, where the band optimised without them would run into them."""
    spec = dataclasses.replace(spec_of(robot), max_iter=100, max_cpu_time=600.0)
    person = np.array([[1.5, -1.2, 0.0, 1.2, PERSON_RADIUS]])
    inner = SIZE - 2
    far = np.full((inner, spec.obstacles_per_pose, 2), 1e3)
    no_via = (np.zeros((inner, 2)), np.zeros(inner))

    def gaps(band: Band) -> list[float]:
        centres = predicted_positions(person, band.times)[:, 0]
        return [footprint_to_disc(robot.footprint, Pose2D(*p), c, PERSON_RADIUS) for p, c in zip(band.poses, centres)]

    band = straight_band()
    for _ in range(4):
        band = BandProblem(spec, SIZE).solve(band, (0.0, 0.0), True, far, *no_via, person).band
    free = BandProblem(spec, SIZE).solve(straight_band(), (0.0, 0.0), True, far, *no_via).band
    assert min(gaps(free)) == 0.0
    assert min(gaps(band)) > 0.05  # the line footprint model keeps the corners some 0.09 m away


def test_the_feasibility_check_finds_a_disc_touching_or_inside_the_footprint(robot):
    footprint = robot.footprint  # 0.90 m x 0.586 m: x in [-0.45, 0.45], y in [-0.293, 0.293]
    poses = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, math.pi / 2]])
    radii = np.array([0.25])
    touching = np.array([[[0.0, 0.54]], [[10.0, 0.0]]])  # 0.247 m off the left side; inside the second
    assert footprint_touches_discs(footprint, poses, touching, radii).tolist() == [True, True]
    clear = np.array([[[0.0, 0.55]], [[10.0, 0.8]]])  # 0.257 m off the side; 0.35 m ahead of the turned front
    assert footprint_touches_discs(footprint, poses, clear, radii).tolist() == [False, False]
    assert footprint_touches_discs(footprint, poses, np.empty((2, 0, 2)), np.empty(0)).tolist() == [False, False]


# -- the planner ---------------------------------------------------------------------------------------------


def test_without_tracked_people_the_commands_are_those_of_the_static_problem(robot):
    """people=None (and an empty TrackedPeople) gives bit-identical commands to a planner with dynamic
    obstacles off, on the crossing seen by the scan only."""
    xy, v = crossing_person()
    on = drive_among(make_teb(dict(DEFAULTS), robot), xy, v, track=False, limit=3.0)
    off = drive_among(make_teb({**DEFAULTS, "include_dynamic_obstacles": False}, robot), xy, v, track=False,
                      limit=3.0)
    assert [(c.vx, c.wz) for c in on.commands] == [(c.vx, c.wz) for c in off.commands]
    planner = make_teb(dict(DEFAULTS), robot)
    planner.set_plan(straight_path(GOAL.x), GOAL, None)
    scene = circle(2.0, 1.0, PERSON_RADIUS)
    none = planner.compute(observe(scene, Pose2D(0.0, 0.0)))
    assert planner.diagnostics()["dynamic_obstacles"] == 0.0
    planner = make_teb(dict(DEFAULTS), robot)
    planner.set_plan(straight_path(GOAL.x), GOAL, None)
    empty = planner.compute(dataclasses.replace(observe(scene, Pose2D(0.0, 0.0)),
                                                people=tracked(np.empty((0, 2)), np.empty((0, 2)))))
    assert (none.vx, none.wz) == (empty.vx, empty.wz)


def test_the_problem_without_tracked_people_has_no_dynamic_obstacle_parameters(robot):
    """The problem a cycle without tracked people solves is the static one, with exactly the parameters it
    had before dynamic obstacles existed: start, goal, velocity, stop flag, k obstacle points, a via-point and
    its weight per inner pose, then the spec's settings."""
    planner = make_teb({**DEFAULTS, "min_samples": SIZE, "max_samples": SIZE}, robot)
    assert planner.spec.dynamic_obstacles == 0
    slots = DEFAULTS["max_dynamic_obstacles"]
    assert planner.dynamic_spec == dataclasses.replace(planner.spec, dynamic_obstacles=slots)
    inner, k = SIZE - 2, DEFAULTS["obstacles_per_pose"]
    static = BandProblem(planner.spec, SIZE)._solver.size1_in("p")
    assert static == 3 + 3 + 2 + 1 + inner * k * 2 + inner * 2 + inner + len(planner.spec.numbers)
    dynamic = BandProblem(planner.dynamic_spec, SIZE)._solver.size1_in("p")
    assert dynamic == static + inner + DEFAULTS["max_dynamic_obstacles"] * PERSON_FIELDS
    with pytest.raises(ValueError, match="without slots"):
        far = np.full((inner, k, 2), 1e3)
        BandProblem(planner.spec, SIZE).solve(straight_band(), (0.0, 0.0), True, far, np.zeros((inner, 2)),
                                               np.zeros(inner), np.zeros((1, PERSON_FIELDS)))


def test_include_dynamic_obstacles_false_ignores_tracked_people(robot):
    xy, v = crossing_person()
    scan_only = drive_among(make_teb({**DEFAULTS, "include_dynamic_obstacles": False}, robot), xy, v, track=False,
                            limit=2.0)
    tracked_off = drive_among(make_teb({**DEFAULTS, "include_dynamic_obstacles": False}, robot), xy, v, track=True,
                              limit=2.0)
    assert [(c.vx, c.wz) for c in scan_only.commands] == [(c.vx, c.wz) for c in tracked_off.commands]


def test_scan_returns_of_a_used_person_are_not_static_obstacles(robot):
    """A person standing on the path (a little off its line, which would be a saddle of the objective),
    tracked: the returns of their outline, within radius + dynamic_obstacle_clearing_margin of the tracked
    position, are cleared from the static points, those of a wall beside them stay, and the band keeps
    clear of the person as one dynamic obstacle."""
    person = circle(1.8, -0.1, PERSON_RADIUS)
    wall = np.column_stack([np.linspace(0.0, 4.0, 401), np.full(401, 1.2)])
    planner = make_teb(dict(DEFAULTS), robot)
    obs = dataclasses.replace(observe(np.vstack([person, wall]), Pose2D(0.0, 0.0)),
                              people=tracked([[1.8, -0.1]], [[0.0, 0.0]]))
    points = obs.scan_points_in_map()
    on_person = planner._on_people(points, np.array([[1.8, -0.1, 0.0, 0.0, PERSON_RADIUS]]))
    near_person = np.hypot(points[:, 0] - 1.8, points[:, 1] + 0.1) < PERSON_RADIUS + 0.01
    assert near_person.any() and on_person.tolist() == near_person.tolist()
    planner.set_plan(straight_path(GOAL.x), GOAL, None)
    planner.compute(obs)
    assert planner.diagnostics()["dynamic_obstacles"] == 1.0
    gaps = [footprint_to_disc(robot.footprint, Pose2D(*p[:3]), [1.8, -0.1], PERSON_RADIUS) for p in planner.last_band]
    assert min(gaps) > 0.0


def test_a_run_that_does_not_track_people_builds_their_problems_only_when_needed(robot):
    # an iteration limit no other test uses, so that this planner's problems are not built in the process yet
    params = {**DEFAULTS, "min_samples": SIZE, "max_samples": SIZE, "no_inner_iterations": 51}
    planner = make_teb(params, robot, settings=RunSettings(track_people=False))
    built = built_solver.cache_info().currsize
    planner.set_plan(straight_path(3.0), Pose2D(3.0, 0.0), None)
    obs = dataclasses.replace(observe(circle(1.5, 1.0, PERSON_RADIUS), Pose2D(0.0, 0.0)),
                              people=tracked([[1.5, 1.0]], [[0.0, 0.0]]))
    planner.compute(obs)
    assert planner.diagnostics()["dynamic_obstacles"] == 1.0
    assert built_solver.cache_info().currsize == built + 1  # the problem with slots, built on first use


def test_the_nearest_people_to_the_band_fill_the_slots(robot):
    planner = make_teb({**DEFAULTS, "max_dynamic_obstacles": 2}, robot)
    planner.set_plan(straight_path(GOAL.x), GOAL, None)
    # four people standing still: two far off the way, two beside it
    xy = np.array([[2.0, 6.0], [1.5, 0.9], [3.0, -8.0], [2.5, -1.0]])
    obs = dataclasses.replace(observe(np.vstack([circle(x, y, PERSON_RADIUS) for x, y in xy]), Pose2D(0.0, 0.0)),
                              people=tracked(xy, np.zeros_like(xy)))
    band = Band.along(Pose2D(0.0, 0.0), np.array([[1.0, 0.0, 0.0], [3.0, 0.0, 0.0]]), 1.0, 1.5)
    used = planner._dynamic_obstacles(obs.people, band)
    assert used[:, :2].tolist() == [[1.5, 0.9], [2.5, -1.0]]
    planner.compute(obs)
    assert planner.diagnostics()["dynamic_obstacles"] == 2.0


def test_tracking_the_crossing_person_keeps_the_robot_further_from_them(robot):
    """The issue's test: on a constructed crossing (a person walks across the robot's way at 1.2 m/s, timed
    to meet it), TEB with the person tracked keeps a larger people_distance_min than TEB that sees them only
    in its scan, and still reaches the goal."""
    xy, v = crossing_person()
    scan_only = drive_among(make_teb(dict(DEFAULTS), robot), xy, v, track=False)
    with_tracking = drive_among(make_teb(dict(DEFAULTS), robot), xy, v, track=True)
    assert with_tracking.reached
    assert with_tracking.people_distance_min > scan_only.people_distance_min
    assert with_tracking.people_distance_min > 0.05  # never touching
    assert min(p.y for p in with_tracking.poses) < -0.3  # it passes behind the person (who walks +y)
