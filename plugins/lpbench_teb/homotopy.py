"""Homotopy classes of bands and the roadmap that finds bands in other classes (teb's homotopy-class
planning with its probabilistic roadmap, ``simple_exploration`` off).

Everything is in ``map`` (m, rad).

**Obstacles.** teb's are the costmap's occupied cells, each a point; lpbench's TEB's are the scan's points
(and the tracked people, where they are now). Each point is a *marker*: a band laid across an obstacle
passes between two of its points, so it is in a class of its own, apart from the bands round either side
of it, as in teb.

**Classes.** teb tells classes apart by an H-signature, a complex number summed over its obstacles. For
paths with the same ends, the *winding angles* do the same job exactly: per marker, the angle a path
sweeps around it (:func:`winding`). Two such paths go the same way round every obstacle when no marker's
angles differ by pi or more (paths in different classes differ by a multiple of 2 pi at some marker),
so no threshold needs tuning (teb's ``h_signature_prescaler`` and ``h_signature_threshold`` tune its
complex number). The bands of one cycle share their start (the robot) and their goal (the local goal).

**Roadmap.** As teb's ``ProbRoadmapGraph``: ``roadmap_graph_no_samples`` points drawn uniformly in a
rectangle ``roadmap_graph_area_width`` m wide, centred on the line from start to goal and
``roadmap_graph_area_length_scale`` times as long as it; an edge joins two of start, samples and goal
where it heads forward (the cosine between it and start→goal above ``obstacle_heading_threshold``) and
passes no point nearer than the clearance (``min_obstacle_dist``). Where teb enumerates the roadmap's
paths depth first until it has ``max_number_classes`` bands, :func:`roadmap_paths` takes the shortest
path of each class the roadmap holds, shortest first: the edges head forward, so the roadmap has no
cycles and a class's shortest path is found node by node in order along start→goal.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray, wrap_angle

CLASSES_PER_NODE = 32
"""Most classes of paths from the start kept at one roadmap node (the shortest ones): bounds the search in
a roadmap among many obstacles."""


def winding(path: FloatArray, markers: FloatArray) -> FloatArray:
    """The angle (rad, counter-clockwise positive) the polyline ``path`` (K, 2) sweeps around each of the
    (M, 2) ``markers``: (M,). Each straight segment sweeps less than pi around a point off it."""
    rel = np.asarray(path, dtype=float)[:, None, :] - markers[None, :, :]
    return wrap_angle(np.diff(np.arctan2(rel[..., 1], rel[..., 0]), axis=0)).sum(axis=0)


def same_class(a: FloatArray, b: FloatArray) -> bool:
    """Whether two paths with the same ends, of winding angles ``a`` and ``b`` about the same markers, go
    the same way round every marker."""
    return bool(np.all(np.abs(a - b) < math.pi))


def clear_segments(a: FloatArray, b: FloatArray, points: FloatArray, clearance: float | FloatArray) -> np.ndarray:
    """Which of the (E, 2) → (E, 2) segments pass no point of ``points`` (N, 2) nearer than ``clearance``
    (m; one for all, or (N,) one per point): (E,) bool."""
    if len(points) == 0:
        return np.ones(len(a), dtype=bool)
    clearance = np.asarray(clearance, dtype=float)
    d = b - a
    length2 = np.maximum((d * d).sum(axis=1), 1e-18)
    rel = points[None, :, :] - a[:, None, :]
    t = np.clip((rel * d[:, None, :]).sum(axis=2) / length2[:, None], 0.0, 1.0)
    gap = rel - t[..., None] * d[:, None, :]
    return ((gap * gap).sum(axis=2) >= clearance * clearance).all(axis=1)


def roadmap_nodes(
    start: FloatArray, goal: FloatArray, samples: int, width: float, length_scale: float,
    rng: np.random.Generator,
) -> FloatArray:
    """Start, ``samples`` points drawn uniformly in the roadmap's rectangle, and goal: (samples + 2, 2).
    The rectangle is ``width`` m across, centred on start→goal, and ``length_scale`` times its length,
    centred on its middle."""
    axis = goal - start
    length = float(np.hypot(*axis))
    along, across = axis / length, np.array([-axis[1], axis[0]]) / length
    origin = start + 0.5 * (1.0 - length_scale) * length * along - 0.5 * width * across
    u = rng.uniform(0.0, length * length_scale, samples)
    v = rng.uniform(0.0, width, samples)
    drawn = origin + u[:, None] * along + v[:, None] * across
    return np.vstack([start, drawn, goal])


def roadmap_paths(
    nodes: FloatArray, points: FloatArray, clearance: float | FloatArray, heading_threshold: float,
) -> list[tuple[FloatArray, FloatArray]]:
    """The shortest path through the roadmap of ``nodes`` (start first, goal last; see
    :func:`roadmap_nodes`) in each class it holds, shortest first: (K, 2) from start to goal, with its
    winding angles about the obstacle ``points`` (N,). Edges head forward (cosine with start→goal above
    ``heading_threshold``, at least 0) and keep ``clearance`` (m; one for all, or (N,) one per point) from
    the points."""
    axis = nodes[-1] - nodes[0]
    along = axis / np.hypot(*axis)
    order = np.argsort((nodes - nodes[0]) @ along, kind="stable")  # every edge runs forward along this
    rank = np.empty(len(nodes), dtype=int)
    rank[order] = np.arange(len(nodes))
    i, j = np.nonzero(rank[:, None] < rank[None, :])
    d = nodes[j] - nodes[i]
    length = np.hypot(d[:, 0], d[:, 1])
    ahead = (d @ along) > heading_threshold * np.maximum(length, 1e-12)
    i, j, length = i[ahead], j[ahead], length[ahead]
    keep = clear_segments(nodes[i], nodes[j], points, clearance)
    i, j, length = i[keep], j[keep], length[keep]
    bearing = np.arctan2(nodes[:, None, 1] - points[None, :, 1], nodes[:, None, 0] - points[None, :, 0])
    turns = wrap_angle(bearing[j] - bearing[i])  # (E, N): what each edge sweeps round each point
    start, goal = 0, len(nodes) - 1
    # per node: the classes of paths reaching it, each (winding angles, length, node sequence)
    reached: dict[int, list[tuple[FloatArray, float, list[int]]]] = {start: [(np.zeros(len(points)), 0.0, [start])]}
    for node in order:
        if node not in reached or node == goal:
            continue
        for e in np.flatnonzero(i == node):
            target = int(j[e])
            arriving = reached.setdefault(target, [])
            for angles, travelled, route in reached[node]:
                _admit(arriving, (angles + turns[e], travelled + float(length[e]), [*route, target]))
    return [(nodes[route], angles) for angles, _, route in sorted(reached.get(goal, []), key=lambda entry: entry[1])]


def _admit(classes: list[tuple[FloatArray, float, list[int]]], path: tuple[FloatArray, float, list[int]]) -> None:
    """Add ``path`` to the ``classes`` reaching a node: it replaces a longer one of its class, is dropped
    for a shorter one, or is a new class; at most :data:`CLASSES_PER_NODE` (the shortest) are kept."""
    for index, (angles, travelled, _) in enumerate(classes):
        if same_class(angles, path[0]):
            if path[1] < travelled:
                classes[index] = path
            return
    classes.append(path)
    if len(classes) > CLASSES_PER_NODE:
        classes.remove(max(classes, key=lambda entry: entry[1]))
