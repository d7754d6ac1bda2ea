"""The footprint clearance the recorder samples (and ``clearance_min`` reports), at the distances where it
matters: a few centimetres from rotated boxes, cylinders and moving boxes, from a rotated robot, against an
exact construction and against FCL's distance, with overlaps included rather than skipped."""

from __future__ import annotations

import math

import fcl
import numpy as np
import pytest
from lpbench_pybullet.clearance import FootprintClearance

from lpbench_core.geometry import FloatArray, Footprint, Pose2D
from lpbench_core.robot import load_robot

from .conftest import QUIET, make_world

FOOTPRINT = load_robot().footprint
GAPS = [0.01, 0.2]
"""m: near-but-not-touching, the distances a contact test must not round to 0."""
ROBOT_YAWS = [0.0, 0.4, 2.5]
BOXES = {"diamond": (0.4, 0.4, math.pi / 4), "slanted": (0.6, 0.3, math.pi / 6), "square-on": (0.2, 2.0, 0.0)}
"""Box obstacles as (length, width, yaw) (m, rad)."""
RADIUS = 0.3
"""m, of the cylinders."""


def rightmost(points: FloatArray) -> FloatArray:
    return points[np.argmax(points[:, 0])]


def box_beside(robot: Pose2D, length: float, width: float, yaw: float, gap: float) -> tuple[FloatArray, FloatArray]:
    """A box's outline (4, 2) and centre placed so that its leftmost vertex lies ``gap`` straight to the
    right (+x) of the footprint's rightmost corner. The footprint then lies left of one vertical line, the
    box right of another ``gap`` further on, and the two extreme points face each other across them: the
    distance between the two is exactly ``gap`` (or 0 when ``gap`` <= 0: they overlap or touch)."""
    outline = Pose2D(0.0, 0.0, yaw).transform_points(Footprint.rectangle(length, width).vertices)
    shift = rightmost(FOOTPRINT.at(robot)) - outline[np.argmin(outline[:, 0])] + (gap, 0.0)
    return outline + shift, shift


def circle_beside(robot: Pose2D, radius: float, gap: float) -> FloatArray:
    """The centre of a circle ``gap`` straight to the right of the footprint's rightmost corner: the
    footprint lies left of the corner's vertical line, so the corner is its nearest point to the centre."""
    return rightmost(FOOTPRINT.at(robot)) + (gap + radius, 0.0)


@pytest.mark.parametrize("gap", [*GAPS, 0.0, -0.01])
@pytest.mark.parametrize("robot_yaw", ROBOT_YAWS)
@pytest.mark.parametrize("box", sorted(BOXES))
def test_the_distance_to_a_box_beside_the_footprint_is_the_gap(box, robot_yaw, gap):
    robot = Pose2D(1.0, -2.0, robot_yaw)
    outline, _ = box_beside(robot, *BOXES[box], gap)
    got = FootprintClearance(FOOTPRINT.vertices).to_polygons(robot, outline[None])[0]
    assert got == pytest.approx(max(gap, 0.0), abs=1e-12)


@pytest.mark.parametrize("gap", [*GAPS, 0.0, -0.01])
@pytest.mark.parametrize("robot_yaw", ROBOT_YAWS)
def test_the_distance_to_a_circle_beside_the_footprint_is_the_gap(robot_yaw, gap):
    robot = Pose2D(1.0, -2.0, robot_yaw)
    centre = circle_beside(robot, RADIUS, gap)
    got = FootprintClearance(FOOTPRINT.vertices).to_circles(robot, centre[None], np.array([RADIUS]))[0]
    assert got == pytest.approx(max(gap, 0.0), abs=1e-12)


def fcl_distance(a: fcl.CollisionObject, b: fcl.CollisionObject) -> float:
    """FCL's distance between two solids, 0 where they collide."""
    if fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()):
        return 0.0
    return float(fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult()))


def solid(shape: fcl.CollisionGeometry, x: float, y: float, yaw: float = 0.0) -> fcl.CollisionObject:
    """``shape`` standing on the floor (all 1 m tall) at (x, y), turned by ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return fcl.CollisionObject(shape, fcl.Transform(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
                                                    np.array([x, y, 0.5])))


def test_distances_to_boxes_and_cylinders_near_a_rotated_robot_match_fcl_including_overlaps():
    rng = np.random.default_rng(11)
    robot = Pose2D(0.5, 0.2, 0.9)
    length, width = np.ptp(FOOTPRINT.vertices, axis=0)  # the footprint is a rectangle centred on base_link
    body = solid(fcl.Box(length, width, 1.0), robot.x, robot.y, robot.yaw)
    clearance = FootprintClearance(FOOTPRINT.vertices)
    # centres 0.45 to 1.3 m from the robot's: from deep overlap to clear of it by some tenths
    count = 200
    bearing, reach = rng.uniform(-math.pi, math.pi, count), rng.uniform(0.45, 1.3, count)
    centres = np.column_stack([robot.x + reach * np.cos(bearing), robot.y + reach * np.sin(bearing)])
    placed = list(zip(centres, rng.uniform(0.1, 0.8, (count, 2)), rng.uniform(-math.pi, math.pi, count)))
    radii = rng.uniform(0.05, 0.4, count)
    outlines = np.array([Pose2D(x, y, yaw).transform_points(Footprint.rectangle(*size).vertices)
                         for (x, y), size, yaw in placed])
    boxes = [fcl_distance(body, solid(fcl.Box(*size, 1.0), x, y, yaw)) for (x, y), size, yaw in placed]
    cylinders = [fcl_distance(body, solid(fcl.Cylinder(r, 1.0), x, y)) for (x, y), r in zip(centres, radii)]
    assert clearance.to_polygons(robot, outlines) == pytest.approx(boxes, abs=1e-9)
    assert clearance.to_circles(robot, centres, radii) == pytest.approx(cylinders, abs=1e-4)  # FCL's cylinders
    for expected in (boxes, cylinders):  # the sample holds overlaps, near misses and clear ones
        expected = np.array(expected)
        assert (expected == 0).sum() >= 20 and ((expected > 0) & (expected < 0.1)).sum() >= 10
        assert (expected > 0.3).sum() >= 20


def box_entry(obstacle_id: str, length: float, width: float, yaw: float, centre: FloatArray) -> dict:
    return {"id": obstacle_id, "center": [float(centre[0]), float(centre[1])], "size": [length, width, 1.0],
            "yaw": yaw}


def world_with(shape: str, robot: Pose2D, gap: float) -> dict:
    """The world entry of an obstacle of ``shape`` placed ``gap`` beside the footprint at ``robot``."""
    if shape == "cylinder":
        x, y = circle_beside(robot, RADIUS, gap)
        return {"id": "post", "shape": "cylinder", "center": [float(x), float(y)], "radius": RADIUS, "height": 1.0}
    length, width, yaw = BOXES["slanted"]
    _, centre = box_beside(robot, length, width, yaw, gap)
    entry = box_entry("crate", length, width, yaw, centre)
    if shape == "moving box":  # where its first waypoint puts it at t = 0, then off 1 m/s along +y
        entry |= {"waypoints": [entry["center"], [entry["center"][0], entry["center"][1] + 4.0]], "speed": 1.0}
    return entry


@pytest.mark.parametrize("gap", GAPS)
@pytest.mark.parametrize("shape", ["slanted box", "cylinder", "moving box"])
def test_the_simulators_clearance_is_the_gap_to_a_near_obstacle(simulate, shape, gap):
    start = Pose2D(0.0, 0.0, 0.4)
    far = {"id": "far", "center": [10.0, 4.0], "size": [1.0, 1.0, 1.0]}  # always farther than the near one
    sim = simulate(make_world(world_with(shape, start, gap), far), start=start, **QUIET)
    assert sim.clearance(start, 0.0) == pytest.approx(gap, abs=1e-12)
    # what the recorder samples: the settled robot, off its start by about 1e-4 m, not in contact, its
    # clearance left to be measured after the trial
    truth = sim.ground_truth()
    assert truth.contact == "" and math.isnan(truth.clearance)
    pose = np.array([[truth.pose.x, truth.pose.y, truth.pose.yaw]])
    assert sim.clearances(np.array([truth.t]), pose)[0] == pytest.approx(gap, abs=1e-3)
