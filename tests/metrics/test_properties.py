"""Properties of the bundled metrics over generated trials: every value is unchanged when the whole trial
is moved rigidly (rotated and translated in ``map``), except the per-axis end-effector errors, which a
rotation mixes; and a straight path has no turning in it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from lpbench_core.geometry import Path, Pose2D
from lpbench_core.outcome import Outcome
from lpbench_core.registry import Registry
from lpbench_core.runner import compute_metrics
from lpbench_core.trace import Trace
from lpbench_metrics.motion import PathCurvature
from lpbench_metrics.paper import MIN_STEP_M, PathSmoothness

from .metric_traces import build_trace, trace_along

PROPERTY = settings(max_examples=60, deadline=None, database=None)
"""Moderate example counts, no deadline (the machine is shared and noisy), no example files in the tree."""

REGISTRY = Registry.load()
METRICS = [entry.component for entry in REGISTRY.entries("metric") if entry.plugin.name == "metrics"]

MAP_AXES = {"ee_error_x": "ee_error_y", "ee_error_y": "ee_error_x"}
"""Values along an axis of ``map`` (paper B's per-axis integrals), each with the value a quarter turn makes
of it: a translation leaves them alone, a rotation about z mixes them, a quarter turn swaps them."""

RATE_HZ = 80.0
"""The recorder's rate: the smoothed derivatives' default window is 21 samples at it."""

angles = st.floats(-math.pi, math.pi)
coordinates = st.floats(-10.0, 10.0)
steps = st.tuples(angles, st.one_of(st.just(0.0), st.floats(0.005, 0.2)))
"""One displacement of the base between samples: a heading and a length, often none (standing still)."""


def walk(start: tuple[float, float], moves: list[tuple[float, float]]) -> np.ndarray:
    """The (len(moves) + 1, 2) points of a walk from ``start`` by each (heading, length) move."""
    headings, lengths = np.array(moves, dtype=float).reshape(-1, 2).T
    offsets = np.column_stack([lengths * np.cos(headings), lengths * np.sin(headings)])
    return np.vstack([start, start + np.cumsum(offsets, axis=0)])


def clear_of_thresholds(points: np.ndarray, step: float) -> bool:
    """Whether no two points lie within rounding of ``step`` apart: there, which points are kept
    ``min_step`` apart could change with the last bit, and so could every shape metric."""
    gaps = np.linalg.norm(points[:, None] - points[None], axis=-1)
    return bool(np.all(np.abs(gaps - step) > 1e-9))


@st.composite
def trials(draw: st.DrawFn) -> Trace:
    """A trial of 1 to 80 samples at the recorder's rate: the base walking (and standing), any heading,
    velocities, end-effector positions, clearances and contacts, a first plan (or none) and any outcome."""
    base = walk(draw(st.tuples(coordinates, coordinates)), draw(st.lists(steps, max_size=79)))
    assume(clear_of_thresholds(base, MIN_STEP_M))
    n = len(base)
    columns = st.lists(st.floats(-3.0, 3.0), min_size=n, max_size=n)
    ee = [draw(st.lists(st.tuples(coordinates, coordinates, st.floats(0.0, 2.0)), min_size=n, max_size=n))
          for _ in range(2)]
    legs = st.lists(st.tuples(angles, st.floats(0.01, 1.0)), min_size=1, max_size=20)
    plan = walk(draw(st.tuples(coordinates, coordinates)), draw(legs)) if draw(st.booleans()) else None
    return build_trace(
        np.arange(n) / RATE_HZ,
        x=base[:, 0],
        y=base[:, 1],
        yaw=draw(st.lists(angles, min_size=n, max_size=n)),
        vx=draw(columns),
        wz=draw(columns),
        ee_actual=np.array(ee[0]),
        ee_expected=np.array(ee[1]),
        clearance=draw(st.lists(st.floats(0.0, 2.0), min_size=n, max_size=n)),
        contact=draw(st.lists(st.sampled_from([0.0, 1.0]), min_size=n, max_size=n)),
        plan=plan,
        goal=Pose2D(draw(coordinates), draw(coordinates), draw(angles)),
        outcome=draw(st.sampled_from(Outcome)),
        compute_s=draw(st.lists(st.floats(0.0, 0.1), max_size=20)),
        wall_time_s=draw(st.floats(0.0, 10.0)),
    )


def moved(trace: Trace, motion: Pose2D) -> Trace:
    """``trace`` with everything it holds in ``map`` (base poses, end-effector positions, plans, start and
    goal) moved by the rigid motion ``motion``; what is in ``base_link`` or not a place stays as it is."""
    samples = dict(trace.samples)
    for prefix in ("", "ee_actual_", "ee_expected_"):
        xy = motion.transform_points(np.column_stack([samples[f"{prefix}x"], samples[f"{prefix}y"]]))
        samples[f"{prefix}x"], samples[f"{prefix}y"] = xy[:, 0].copy(), xy[:, 1].copy()
    samples["yaw"] = samples["yaw"] + motion.yaw
    plans = [
        dataclasses.replace(
            record,
            path=Path(np.column_stack([motion.transform_points(record.path.xy), record.path.poses[:, 2] + motion.yaw])),
        )
        for record in trace.plans
    ]
    return dataclasses.replace(
        trace,
        samples=samples,
        plans=plans,
        start=motion.compose(trace.start),
        goal=motion.compose(trace.goal),
        meta={},
    )


def same(a: float, b: float) -> bool:
    """Equal to within rounding, NaN equal to NaN and each infinity to itself."""
    if math.isnan(a) or math.isnan(b) or math.isinf(a) or math.isinf(b):
        return (math.isnan(a) and math.isnan(b)) or a == b
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-6)


def metric_values(trace: Trace) -> dict[str, float]:
    """Every bundled metric's values on ``trace``, as the runner computes them; none may have raised."""
    values = compute_metrics(trace, METRICS)
    assert "metric_errors" not in trace.meta
    return values


@PROPERTY
@given(trials(), st.builds(Pose2D, st.floats(-20.0, 20.0), st.floats(-20.0, 20.0), angles))
def test_every_metric_is_unchanged_by_a_rigid_motion_of_the_whole_trial(trace: Trace, motion: Pose2D):
    before, after = metric_values(trace), metric_values(moved(trace, motion))
    assert before.keys() == after.keys()
    assert {name: (before[name], after[name]) for name in before
            if name not in MAP_AXES and not same(before[name], after[name])} == {}


@PROPERTY
@given(trials(), st.floats(-20.0, 20.0), st.floats(-20.0, 20.0), st.integers(-2, 2))
def test_per_axis_values_follow_a_translation_and_a_quarter_turn(trace: Trace, x: float, y: float, quarters: int):
    before, after = metric_values(trace), metric_values(moved(trace, Pose2D(x, y, quarters * math.pi / 2.0)))
    for name, swapped in MAP_AXES.items():
        assert same(before[name], after[name if quarters % 2 == 0 else swapped])


@st.composite
def straight_polylines(draw: st.DrawFn) -> np.ndarray:
    """Points along one line in any direction, each as far along as the previous one or further: repeated
    points, or steps well above rounding (a step of 1e-17 m rounds to a direction of its own)."""
    start = np.array(draw(st.tuples(coordinates, coordinates)))
    heading = draw(angles)
    along = np.cumsum(draw(st.lists(st.one_of(st.just(0.0), st.floats(1e-3, 2.0)), max_size=100)))
    return start + np.concatenate([[0.0], along])[:, None] * [math.cos(heading), math.sin(heading)]


@PROPERTY
@given(straight_polylines(), st.floats(0.01, 0.5))
def test_a_straight_path_has_no_smoothness_penalty(points: np.ndarray, min_step: float):
    values = PathSmoothness(min_step=min_step).compute(trace_along(points))
    assert values["path_smoothness"] == pytest.approx(0.0, abs=1e-9)
    assert values["path_smoothness_raw"] == pytest.approx(0.0, abs=1e-9)


@PROPERTY
@given(straight_polylines(), st.floats(0.01, 0.5))
def test_a_straight_path_has_no_curvature(points: np.ndarray, min_step: float):
    values = PathCurvature(min_step=min_step).compute(trace_along(points))
    assert values["angle_over_length"] == pytest.approx(0.0, abs=1e-9) or math.isnan(values["angle_over_length"])
    assert values["curvature_max"] == pytest.approx(0.0, abs=1e-6) or math.isnan(values["curvature_max"])
