"""Conformance checks: does a registered component honour its interface?

Each check builds the component with its defaults, drives it on a small synthetic scene
(:mod:`lpbench_core.scenes`) and returns the problems it found (an empty list means it conforms). Run them
with ``lpbench check NAME`` or, in a plugin's own tests, with :func:`assert_conforms`.
"""

from __future__ import annotations

import json
import time
from typing import Any, Callable, Iterator

import numpy as np

from . import scenes
from .components import KINDS, Component, Kind, MetricComponent
from .errors import PlanningFailed
from .faults import where_raised
from .geometry import Path, Pose2D, Twist
from .outcome import Outcome, TrialOutcome
from .registry import Registry, kind_label
from .robot import RobotModel, load_robot
from .scenario import RunSettings
from .trace import SAMPLE_COLUMNS, PlanRecord, Trace
from .worlds import World


SETTINGS = RunSettings()
"""The run settings a planner is built with in the checks (the defaults: 20 Hz control, 0.25 m tolerance)."""

BLOCK_GAP = 0.3
"""Gap (m) between the robot's front and the wall across the corridor in the blocked-corridor check."""

COMPUTE_BUDGET_S = 0.5
"""Wall seconds one ``compute()`` call may take in the local-planner check, unless the caller chooses
another budget (``None`` times no call: a test suite on shared, sometimes slow machines)."""


def _descriptor_problems(component: Component) -> Iterator[str]:
    if not component.description.strip():
        yield "the descriptor has no description"
    if not callable(component.factory):
        yield "the descriptor's factory is not callable"
    try:
        json.dumps(dict(component.defaults))
    except (TypeError, ValueError) as exc:
        yield f"default parameters are not plain data (numbers, strings, booleans, lists): {exc}"


def _call(problems: list[str], what: str, fn: Callable[[], Any]) -> Any:
    try:
        return fn()
    except Exception as exc:
        problems.append(f"{what} raised {type(exc).__name__}: {exc} (at {where_raised(exc)})")
        return None


def check_local_planner(component: Component, robot: RobotModel,
                        budget_s: float | None = COMPUTE_BUDGET_S) -> list[str]:
    """Build the planner with its defaults and :data:`SETTINGS`, then

    - drive it 20 cycles of 0.05 s from rest along :func:`~lpbench_core.scenes.corridor_world`'s free
      corridor (commands integrated exactly, no physics): every command a finite Twist within the
      robot's velocity limits, each call within ``budget_s`` wall seconds (unless ``None``), and its
      ``base_link`` origin at least 0.05 m further along the corridor after 1 s;
    - face it, at rest, with the corridor's unmapped wall :data:`BLOCK_GAP` m ahead of the footprint's
      front edge: it must command at most half its ``max_vel_x`` or raise ``PlanningFailed``.
    """
    problems: list[str] = []
    world = scenes.corridor_world()
    planner = _call(problems, "the factory", lambda: component.build(dict(component.defaults), robot, settings=SETTINGS))
    if planner is None:
        return problems
    for method in ("set_plan", "compute", "diagnostics"):
        if not callable(getattr(planner, method, None)):
            problems.append(f"has no {method}() method")
    if problems:
        return problems
    task = world.task(None)
    path = scenes.straight_path(task.start, task.goal)
    if _call(problems, "set_plan()", lambda: planner.set_plan(path, task.goal, scenes.known_map(world))) is None and problems:
        return problems
    pose, velocity, t, dt = task.start, Twist(), 0.0, 0.05
    limits = robot.limits
    for cycle in range(20):
        obs = scenes.observation(world, robot, pose, t=t, velocity=velocity)
        started = time.perf_counter()
        cmd = _call(problems, f"compute() in cycle {cycle}", lambda: planner.compute(obs))
        elapsed = time.perf_counter() - started
        if cmd is None:
            return problems
        if not isinstance(cmd, Twist):
            return problems + [f"compute() returned {type(cmd).__name__}, not a Twist"]
        if not cmd.is_finite():
            return problems + [f"compute() returned a non-finite command {cmd}"]
        if budget_s is not None and elapsed > budget_s:
            problems.append(f"compute() took {elapsed:.3f} s, over the {budget_s} s budget")
        if cmd.vx > limits.max_vel_x + 1e-6 or abs(cmd.wz) > limits.max_vel_theta + 1e-6:
            problems.append(f"compute() exceeds the robot's velocity limits: {cmd}")
        diagnostics = _call(problems, "diagnostics()", planner.diagnostics)
        if diagnostics is not None and not all(
            isinstance(k, str) and isinstance(v, (int, float)) for k, v in dict(diagnostics).items()
        ):
            problems.append("diagnostics() must map names to numbers")
        pose = pose.compose(Pose2D(cmd.vx * dt, 0.0, cmd.wz * dt))
        velocity, t = cmd, t + dt
        if problems:
            return problems
    if pose.x <= task.start.x + 0.05:
        problems.append("made no progress along a free corridor in 1 s from rest (its base_link origin moved "
                        f"{pose.x - task.start.x:.3f} m along the corridor)")
    block_face = min(o.outline()[:, 0].min() for o in world.variants["unmapped"].add)
    front = float(robot.footprint.vertices[:, 0].max())
    blocked = scenes.observation(world, robot, Pose2D(block_face - BLOCK_GAP - front, 0.0), variant="unmapped")
    _call(problems, "set_plan()", lambda: planner.set_plan(path, task.goal, scenes.known_map(world)))
    try:
        cmd = planner.compute(blocked)
        if isinstance(cmd, Twist) and cmd.vx > 0.5 * limits.max_vel_x:
            problems.append(f"commands {cmd.vx:.2f} m/s, starting at rest, towards a wall {BLOCK_GAP} m ahead of the "
                            "footprint's front edge instead of slowing or failing")
    except PlanningFailed:
        pass
    except Exception as exc:
        problems.append(f"compute() facing a blocked corridor raised {type(exc).__name__} (raise PlanningFailed): {exc}")
    return problems


def check_global_planner(component: Component, robot: RobotModel) -> list[str]:
    problems: list[str] = []
    world = scenes.corridor_world()
    known = scenes.known_map(world)
    task = world.task(None)
    planner = _call(problems, "the factory", lambda: component.build(dict(component.defaults), robot, settings=SETTINGS))
    if planner is None:
        return problems
    first = _call(problems, "plan()", lambda: planner.plan(task.start, task.goal, known, 7))
    if first is None:
        return problems
    if not isinstance(first, Path) or len(first) < 2:
        return problems + [f"plan() must return a Path of at least two poses, got {first!r}"]
    if not np.isfinite(first.poses).all():
        problems.append("plan() returned non-finite poses")
    if first.pose(0).distance_to(task.start) > 0.1 or first.pose(-1).distance_to(task.goal) > 0.3:
        problems.append("the path does not run from the start to the goal")
    if known.occupied(first.xy).any():
        problems.append("the path crosses occupied cells of the known map")
    again = _call(problems, "plan()", lambda: planner.plan(task.start, task.goal, known, 7))
    if isinstance(again, Path) and (again.poses.shape != first.poses.shape or not np.allclose(again.poses, first.poses)):
        problems.append("the same seed gave a different path")
    inside = Pose2D(task.goal.x, world.bounds[3] + 5.0)
    try:
        planner.plan(task.start, inside, known, 7)
        problems.append("plan() to a goal outside the map returned a path instead of raising PlanningFailed")
    except PlanningFailed:
        pass
    except Exception as exc:
        problems.append(f"plan() to a goal outside the map raised {type(exc).__name__}, not PlanningFailed")
    return problems


def check_simulator(component: Component, robot: RobotModel) -> list[str]:
    problems: list[str] = []
    world = scenes.corridor_world()
    sim = _call(problems, "the factory", lambda: component.build(dict(component.defaults)))
    if sim is None:
        return problems
    try:
        task = world.task(None)
        if _call(problems, "load()", lambda: sim.load(world.instance("unmapped"), robot, task.start, 1)) is None and problems:
            return problems
        if abs(sim.time) > 1e-9:
            problems.append(f"time is {sim.time} after load(), expected 0")
        known = _call(problems, "known_map()", sim.known_map)
        if known is not None and known.occupied(np.array([[world.task(None).goal.x / 2, 0.0]])).any():
            problems.append("known_map() shows an obstacle that is not mapped")
        sim.apply(Twist(0.3, 0.0))
        _call(problems, "step()", lambda: sim.step(0.05))
        if abs(sim.time - 0.05) > 1e-6:
            problems.append(f"time is {sim.time} after step(0.05), expected 0.05")
        obs = _call(problems, "observe()", sim.observe)
        if obs is not None and not (obs.is_finite() and len(obs.scans) >= 1):
            problems.append("observe() must give a finite pose and at least one laser scan")
        gt = _call(problems, "ground_truth()", sim.ground_truth)
        if gt is not None and not (np.isfinite(gt.ee_actual).all() and np.isfinite(gt.ee_expected).all()):
            problems.append("ground_truth() has non-finite end-effector positions")
    finally:
        _call(problems, "close()", sim.close)
    return problems


def synthetic_trace(samples: int = 200, succeeded: bool = True) -> Trace:
    """A robot driving 4 m along +x at 1 m/s, for exercising metrics."""
    t = np.linspace(0.0, 4.0, samples)
    cols = {name: np.zeros(samples) for name in SAMPLE_COLUMNS}
    cols.update(t=t, x=t.copy(), vx=np.ones(samples), ee_actual_x=t + 0.3, ee_expected_x=t + 0.31,
                ee_actual_z=np.full(samples, 1.2), ee_expected_z=np.full(samples, 1.2), clearance=np.full(samples, 1.0))
    cycles = {"t": t[::4], "compute_s": np.full(len(t[::4]), 1e-3), "cmd_vx": np.ones(len(t[::4])),
              "cmd_wz": np.zeros(len(t[::4]))}
    plan = PlanRecord(0.0, Path.from_xy(np.array([[0.0, 0.0], [4.0, 0.0]])).resampled(0.05), 0.01, "initial")
    outcome = TrialOutcome(Outcome.SUCCEEDED if succeeded else Outcome.COLLISION, "")
    return Trace(cols, cycles, [plan], Pose2D(0, 0), Pose2D(4, 0), outcome, 0.0, 4.0, 0.5)


def check_metric(component: Component) -> list[str]:
    assert isinstance(component, MetricComponent)
    problems: list[str] = []
    metric = _call(problems, "the factory", lambda: component.build(dict(component.defaults)))
    if metric is None:
        return problems
    declared = {v.name for v in component.values}
    for v in component.values:
        if v.better not in ("lower", "higher", "none"):
            problems.append(f"value {v.name!r}: better must be 'lower', 'higher' or 'none'")
    for succeeded in (True, False):
        values = _call(problems, "compute()", lambda: metric.compute(synthetic_trace(succeeded=succeeded)))
        if values is None:
            return problems
        if set(values) != declared:
            problems.append(f"compute() returned {sorted(values)}, but the descriptor declares {sorted(declared)}")
        if not all(isinstance(v, (int, float)) for v in values.values()):
            problems.append("compute() must return numbers (NaN where undefined)")
    one = _call(problems, "compute() on a one-sample trace", lambda: metric.compute(synthetic_trace(samples=1)))
    if one is not None and not all(isinstance(v, (int, float)) for v in one.values()):
        problems.append("compute() on a one-sample trace must return numbers")
    return problems


def check_world(component: Component) -> list[str]:
    problems: list[str] = []
    world = _call(problems, "the factory", component.factory)
    if world is None:
        return problems
    if not isinstance(world, World):
        return problems + [f"the factory returned {type(world).__name__}, not a World"]
    for variant in world.variants:
        instance = _call(problems, f"variant {variant!r}", lambda: world.instance(variant))
        if instance is not None:
            for task in world.tasks:
                for pose, label in ((task.start, "start"), (task.goal, "goal")):
                    hit = [o.id for o in instance.obstacles if not o.moves and o.contains(np.array([[pose.x, pose.y]]))[0]]
                    if hit:
                        problems.append(f"variant {variant!r}, task {task.name!r}: the {label} is inside {', '.join(hit)}")
    return problems


def check(registry: Registry, kind: Kind, name: str, robot: RobotModel | None = None, *,
          budget_s: float | None = COMPUTE_BUDGET_S) -> list[str]:
    """Problems of the component ``name`` of ``kind`` (empty when it conforms); ``budget_s`` is a local
    planner's wall-clock budget per call (:data:`COMPUTE_BUDGET_S`; ``None``: calls are not timed)."""
    component = registry.get(kind, name)
    problems = list(_descriptor_problems(component))
    if kind in ("simulator", "global_planner", "local_planner"):
        robot = robot or load_robot()
    if kind == "local_planner":
        problems += check_local_planner(component, robot, budget_s)  # type: ignore[arg-type]
    elif kind == "global_planner":
        problems += check_global_planner(component, robot)  # type: ignore[arg-type]
    elif kind == "simulator":
        problems += check_simulator(component, robot)  # type: ignore[arg-type]
    elif kind == "metric":
        problems += check_metric(component)
    else:
        problems += check_world(component)
    return problems


def kinds_of(registry: Registry, name: str) -> list[Kind]:
    """The kinds under which ``name`` is registered."""
    return [kind for kind in KINDS if name in registry.names(kind)]  # type: ignore[misc]


def assert_conforms(kind: Kind, name: str, registry: Registry | None = None, *,
                    budget_s: float | None = COMPUTE_BUDGET_S) -> None:
    """For a plugin's own tests: fail with every problem found (``budget_s`` as in :func:`check`)."""
    problems = check(registry or Registry.load(), kind, name, budget_s=budget_s)
    assert not problems, f"{kind_label(kind)} {name!r} does not conform:\n- " + "\n- ".join(problems)
