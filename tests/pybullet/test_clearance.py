"""Footprint-to-obstacle distances against a brute-force nearest-neighbour search on sampled outlines, and
the simulator's culled nearest-obstacle distance against measuring every obstacle, in every shipped world
and in the trace of a real trial."""

from __future__ import annotations

import math
from collections.abc import Callable

import lpbench_worlds
import numpy as np
import pytest
from lpbench_pybullet.clearance import FootprintClearance
from scipy.spatial import cKDTree

from lpbench_core.geometry import Footprint, Pose2D
from lpbench_core.registry import Registry
from lpbench_core.robot import load_robot
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario
from lpbench_core.worlds import WorldInstance

from .conftest import QUIET

FOOTPRINT = Footprint.rectangle(0.9, 0.586)
WORLDS = {c.name: c.factory() for c in lpbench_worlds.lpbench_worlds()}


def boundary(polygon: np.ndarray, per_edge: int = 400) -> np.ndarray:
    s = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None, None]
    start, end = polygon, np.roll(polygon, -1, axis=0)
    return (start + s * (end - start)).reshape(-1, 2)


def box(x: float, y: float, yaw: float, length: float, width: float) -> np.ndarray:
    return Pose2D(x, y, yaw).transform_points(Footprint.rectangle(length, width).vertices)


def test_distances_to_boxes_and_circles_match_brute_force():
    rng = np.random.default_rng(3)
    pose = Pose2D(1.0, -0.5, 0.7)
    outline = FOOTPRINT.at(pose)
    ours = cKDTree(boundary(outline))
    boxes = np.array(
        [box(*rng.uniform(-2, 4, 2), rng.uniform(-math.pi, math.pi), *rng.uniform(0.2, 1.5, 2)) for _ in range(40)]
    )
    centres = rng.uniform(-2, 4, (40, 2))
    radii = rng.uniform(0.1, 0.6, 40)
    clearance = FootprintClearance(FOOTPRINT.vertices)

    got = clearance.to_polygons(pose, boxes)
    for polygon, distance in zip(boxes, got):
        if distance > 0.0:
            brute = ours.query(boundary(polygon))[0].min()
            assert distance == pytest.approx(brute, abs=5e-3)
    got = clearance.to_circles(pose, centres, radii)
    for centre, radius, distance in zip(centres, radii, got):
        if distance > 0.0:
            assert distance == pytest.approx(max(ours.query(centre)[0] - radius, 0.0), abs=5e-3)
    assert (got == 0.0).any()


def test_overlap_is_zero_even_when_no_vertex_is_inside():
    clearance = FootprintClearance(FOOTPRINT.vertices)
    crossing = box(0.0, 0.0, 0.0, 0.2, 3.0)  # a thin bar straight across the base
    assert clearance.to_polygons(Pose2D(0.0, 0.0, 0.0), crossing[None])[0] == 0.0
    inside = clearance.to_circles(Pose2D(0.0, 0.0, 0.0), np.array([[0.1, 0.0]]), np.array([0.05]))
    assert inside[0] == 0.0


def test_separate_box_has_its_gap_as_distance():
    clearance = FootprintClearance(FOOTPRINT.vertices)
    wall = box(2.0, 0.0, 0.0, 0.2, 4.0)
    assert clearance.to_polygons(Pose2D(0.0, 0.0, 0.0), wall[None])[0] == pytest.approx(2.0 - 0.1 - 0.45)


def every_obstacle(instance: WorldInstance) -> Callable[[Pose2D, float], float]:
    """The distance (m) from the footprint at a pose to the nearest obstacle at a time (s), measuring every
    obstacle of ``instance`` where its waypoints put it."""
    clearance = FootprintClearance(load_robot().footprint.vertices)
    boxes = [o for o in instance.obstacles if o.shape == "box"]
    standing = np.array([o.outline() for o in boxes if not o.moves]).reshape(-1, 4, 2)
    walking = [(o, o.outline()) for o in boxes if o.moves]
    cylinders = [o for o in instance.obstacles if o.shape == "cylinder"]
    radii = np.array([o.radius for o in cylinders])

    def distance(pose: Pose2D, t: float) -> float:
        moved = [outline + np.subtract(o.position_at(t), (o.x, o.y)) for o, outline in walking]
        outlines = np.concatenate([standing, np.array(moved).reshape(-1, 4, 2)])
        centres = np.array([o.position_at(t) for o in cylinders]).reshape(-1, 2)
        to_circles = clearance.to_circles(pose, centres, radii)
        return float(np.concatenate([clearance.to_polygons(pose, outlines), to_circles]).min())

    return distance


def poses_around(instance: WorldInstance, rng: np.random.Generator, count: int) -> list[Pose2D]:
    """Random poses: half anywhere in the world and a little beyond, half within a metre of an obstacle's
    corner (inside it too), where which obstacle is nearest and whether it overlaps are closest calls."""
    x0, y0, x1, y1 = instance.world.bounds
    anywhere = rng.uniform((x0 - 1.0, y0 - 1.0), (x1 + 1.0, y1 + 1.0), (count // 2, 2))
    corners = np.vstack([o.outline(8) for o in instance.obstacles])
    near = corners[rng.integers(len(corners), size=count - len(anywhere))]
    near += rng.uniform(-1.0, 1.0, near.shape)
    yaws = rng.uniform(-math.pi, math.pi, count)
    return [Pose2D(float(x), float(y), float(yaw)) for (x, y), yaw in zip(np.vstack([anywhere, near]), yaws)]


@pytest.mark.parametrize("world, variant", [(w, v) for w in sorted(WORLDS) for v in sorted(WORLDS[w].variants)])
def test_the_simulators_clearance_is_that_to_every_obstacle_to_the_last_bit(simulate, world, variant):
    instance = WORLDS[world].instance(variant)
    sim = simulate(WORLDS[world], variant, **QUIET)
    rng = np.random.default_rng(17)
    poses = poses_around(instance, rng, 500)
    times = rng.uniform(0.0, 120.0, len(poses)).tolist()
    expected = list(map(every_obstacle(instance), poses, times))
    assert list(map(sim.clearance, poses, times)) == expected
    as_array = np.array([[p.x, p.y, p.yaw] for p in poses])
    assert sim.clearances(np.array(times), as_array).tolist() == expected  # all at once, as after a trial
    assert min(expected) == 0.0 and max(expected) > 1.0  # overlaps and open floor both among the poses


def test_a_trials_recorded_clearance_is_that_to_every_obstacle_at_each_sample():
    """The pybullet simulator measures the clearance after the trial, for all samples at once: the trace of
    a trial among moving obstacles holds, at each sample, the distance to every obstacle then."""
    scenario = Scenario(world="playground", variant="moving", local_planner=ComponentConfig("dwb"), seed=6,
                        settings=RunSettings(timeout=10.0))
    samples = run_trial(scenario, Registry.load()).trace.samples
    measure = every_obstacle(WORLDS["playground"].instance("moving"))
    free = samples["contact"] == 0.0
    poses = [Pose2D(float(x), float(y), float(yaw)) for x, y, yaw in zip(samples["x"], samples["y"], samples["yaw"])]
    expected = [measure(pose, float(t)) if ok else 0.0 for pose, t, ok in zip(poses, samples["t"], free)]
    assert samples["clearance"].tolist() == expected
    assert len(expected) > 700 and max(expected) - min(expected) > 0.5
