"""Properties of the recorder's clearance (footprint to obstacle, on the floor plane) over generated scenes:
never negative, 0 exactly when the footprint touches an obstacle, and equal to a distance computed
independently, from the support functions of the two convex shapes rather than from their edges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from lpbench_pybullet.clearance import FootprintClearance, NearestObstacle

from lpbench_core.geometry import FloatArray, Footprint, Pose2D
from lpbench_core.robot import load_robot

PROPERTY = settings(max_examples=80, deadline=None, database=None)
"""Moderate example counts, no deadline (the machine is shared and noisy), no example files in the tree."""

ROUNDING = 1e-9
"""Distances (m) closer to 0 than this are contact or not by the last bits; they decide nothing here."""

ROBOT = load_robot().footprint

angles = st.floats(-math.pi, math.pi)
near = st.floats(-4.0, 4.0)
"""Obstacle positions (m) relative to the robot: some overlap the footprint, most do not."""
sides = st.floats(0.05, 2.0)


def _normals(polygon: FloatArray) -> FloatArray:
    """Both unit normals of each edge of ``polygon`` (K, 2)."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack([edges[:, 1], -edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    return np.vstack([normals, -normals])


def separation(a: FloatArray, b: FloatArray) -> float:
    """Signed distance (m) between two convex polygons (or points) given by their vertices (K, 2): how far
    apart they are, or less than 0 by how deep they overlap.

    It is the largest gap ``min(b . u) - max(a . u)`` over unit directions ``u``. Apart, no direction
    separates them by more than their nearest points are apart, and the direction from one nearest point
    to the other separates them by exactly that; those points are a vertex and a vertex (``u`` along
    their difference) or a vertex and an edge (``u`` normal to the edge). Overlapping, the largest gap
    is minus the shortest push that parts them, along an edge normal. So the largest gap over these
    directions is the answer.
    """
    u = np.vstack([*(_normals(p) for p in (a, b) if len(p) > 2), (b[None] - a[:, None]).reshape(-1, 2)])
    length = np.linalg.norm(u, axis=1)
    u = u[length > 0.0] / length[length > 0.0, None]
    return float(((b @ u.T).min(axis=0) - (a @ u.T).max(axis=0)).max())


def check(distance: float, apart: float) -> None:
    """``distance`` is the clearance of shapes ``apart`` (signed, m): not negative, 0 exactly when they
    meet, otherwise the gap. Shapes within rounding of touching decide nothing and are skipped."""
    assume(abs(apart) >= ROUNDING)
    assert distance >= 0.0
    assert (distance == 0.0) == (apart < 0.0)
    assert distance == pytest.approx(max(apart, 0.0), abs=ROUNDING)


@st.composite
def footprints(draw: st.DrawFn) -> Footprint:
    """The robot's footprint or any rectangle about ``base_link``'s origin."""
    return draw(st.one_of(st.just(ROBOT), st.builds(Footprint.rectangle, sides, sides)))


def box(x: float, y: float, yaw: float, length: float, width: float) -> FloatArray:
    """The counter-clockwise outline (4, 2) of a box of ``length`` x ``width`` (m) at (x, y, yaw)."""
    return Pose2D(x, y, yaw).transform_points(Footprint.rectangle(length, width).vertices)


poses = st.builds(Pose2D, st.floats(-20.0, 20.0), st.floats(-20.0, 20.0), angles)
boxes = st.builds(lambda x, y, yaw, length, width: (x, y, yaw, length, width), near, near, angles, sides, sides)
circles = st.tuples(near, near, st.floats(0.01, 1.0))


def placed(pose: Pose2D, obstacle: tuple[float, ...]) -> tuple[float, ...]:
    """An obstacle given relative to the robot at ``pose``, placed in ``map``."""
    x, y, *rest = obstacle
    at = pose.compose(Pose2D(x, y, rest[0] if len(rest) == 3 else 0.0))
    return (at.x, at.y, at.yaw, *rest[1:]) if len(rest) == 3 else (at.x, at.y, *rest)


@PROPERTY
@given(footprints(), poses, st.lists(boxes, min_size=1, max_size=8))
def test_distance_to_a_box_is_never_negative_and_zero_only_in_contact(footprint: Footprint, pose: Pose2D, around):
    outlines = np.array([box(*placed(pose, b)) for b in around])
    got = FootprintClearance(footprint.vertices).to_polygons(pose, outlines)
    for outline, distance in zip(outlines, got):
        check(distance, separation(footprint.at(pose), outline))


@PROPERTY
@given(footprints(), poses, st.lists(circles, min_size=1, max_size=8))
def test_distance_to_a_circle_is_never_negative_and_zero_only_in_contact(footprint: Footprint, pose: Pose2D, around):
    centres = np.array([placed(pose, c)[:2] for c in around])
    radii = np.array([c[2] for c in around])
    got = FootprintClearance(footprint.vertices).to_circles(pose, centres, radii)
    for centre, radius, distance in zip(centres, radii, got):
        check(distance, separation(footprint.at(pose), centre[None]) - radius)


@PROPERTY
@given(
    footprints(),
    st.lists(st.tuples(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0), angles, sides, sides), max_size=12),
    st.lists(st.tuples(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0), angles, sides, sides), max_size=3),
    st.lists(st.tuples(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0), st.floats(0.01, 1.0)), max_size=3),
    st.lists(st.builds(Pose2D, st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), angles), min_size=1, max_size=6),
)
def test_nearest_obstacle_is_the_nearest_of_them_all(footprint, standing, walking, cylinders, visits):
    """The recorder's clearance of a world: the culled search per floor square, for the robot's poses all at
    once as after a trial, against measuring every obstacle independently."""
    static = np.array([box(*b) for b in standing]).reshape(-1, 4, 2)
    moving = np.array([box(*b) for b in walking]).reshape(-1, 4, 2)
    centres, radii = np.array([c[:2] for c in cylinders]).reshape(-1, 2), np.array([c[2] for c in cylinders])
    nearest = NearestObstacle(FootprintClearance(footprint.vertices), static)
    poses = np.array([[pose.x, pose.y, pose.yaw] for pose in visits])
    measured = nearest.distances(poses, np.broadcast_to(moving, (len(visits), *moving.shape)), centres, radii)
    for pose, distance in zip(visits, measured.tolist()):
        outline = footprint.at(pose)
        apart = min(
            [separation(outline, polygon) for polygon in (*static, *moving)]
            + [separation(outline, c[None]) - r for c, r in zip(centres, radii)],
            default=math.inf,
        )
        if math.isinf(apart):
            assert distance == math.inf
        else:
            check(distance, apart)
