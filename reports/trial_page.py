"""The trial page: one self-contained offline HTML page per stored trial, to replay what happened.

The page shows the world with every global plan and the travelled path, and a time slider (with play)
that places the robot's footprint, end effector, latest laser scan and local plan at the slider's
instant, and the people when the trial had them (a disc of each one's radius, with a tail of where they
walked in the last seconds); timelines of commanded and actual velocity, the planner's per-cycle
diagnostics, its compute time, the end-effector error, the clearance and the nearest person's distance,
with the recoveries shaded; and the recoveries and outcome as a list. ``trial.js`` draws all of it on
canvases from one JSON document in the page.

The JSON carries its large arrays as base64 of little-endian typed arrays (``Float32Array`` positions
and values, ``Float64Array`` times, ``Uint16Array`` scan ranges in mm with :data:`NO_RETURN` for no
return, ``Uint32Array`` counts). To keep a page a few hundred kB however long its trial, what it carries
is bounded: :data:`TRACK_POINTS` ground-truth samples, :data:`CHART_BLOCKS` blocks per timeline,
:data:`LOCAL_PLAN_POINTS` poses per local plan, :data:`SCAN_RANGES` scan ranges and :data:`PEOPLE_POINTS`
person positions (see :func:`trial_data`).

Times are the trace's: sim seconds since the simulator loaded the world (the moving obstacles' clock too);
positions are in ``map`` (m), angles in radians.
"""

from __future__ import annotations

import base64
import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping, Sequence, cast

import jinja2
import numpy as np
import pandas as pd
from numpy.typing import NDArray

from lpbench_core import results as results_store
from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray
from lpbench_core.names import unknown_name_message
from lpbench_core.registry import Registry
from lpbench_core.results import NO_RETURN, RANGE_STEP, TRIALS_DIR, Results, range_units, trial_file_name
from lpbench_core.robot import load_robot
from lpbench_core.scenario import Scenario
from lpbench_core.trace import LocalPlans, ScanSeries, Trace
from lpbench_core.whole_files import write_text_whole
from lpbench_core.worlds import Obstacle, WorldInstance

from . import render
from .people import ZONES, has_people, sample_index
from .series import MAX_PATH_POINTS, thinned
from .style import GLOBAL_PATH_COLOUR, OUTCOME_COLOURS, PLANNER_COLOURS

TEMPLATE = "trial.html.j2"
STATIC = ("trial.css", "trial.js")

TRACK_POINTS = 6000
"""Most ground-truth samples (pose, end effector) a page carries: every sample of a trial up to 75 s at
80 Hz, else every k-th (and the last)."""

CHART_BLOCKS = 800
"""A timeline of more than twice this many points is drawn from this many blocks of consecutive points,
each kept as its minimum and maximum (at the block's first and last time): a block is about a pixel wide,
so the line looks as it would through every point."""

LOCAL_PLAN_POINTS = 12
"""Most poses drawn per local plan: every k-th and the last."""

SCAN_RANGES = 100_000
"""Most scan ranges a page carries (200 kB): neighbouring beams are pooled into their nearest return
(at most :data:`MAX_BEAM_POOL` of them), then only every k-th scan is kept."""

MAX_BEAM_POOL = 4
"""Most neighbouring beams pooled into one (2 degrees for the bundled 0.5-degree lasers)."""

PEOPLE_RATE_HZ = 20.0
"""Rate (Hz) at which a page carries the people (the crowd steps at 30 Hz): ``trial.js`` interpolates
linearly between these samples."""

PEOPLE_POINTS = 8000
"""Most person positions (each with its distance) a page carries (96 kB): seven people at
:data:`PEOPLE_RATE_HZ` for 57 s; beyond, a lower rate (ten people for 62 s at 13 Hz)."""

PEOPLE_TAIL_S = 3.0
"""Seconds of each person's walk drawn behind them."""

PLAN_COLOURS = (GLOBAL_PATH_COLOUR,) + tuple(PLANNER_COLOURS)
"""The first global plan, then the replans in turn."""

DEFAULT_DIAGNOSTIC = "planner.cost"
"""The diagnostic the page shows first when the planner reports it (DWB's and TEB's both do)."""

CHART_COLOURS = {"commanded": "#0b5cad", "actual": "#d81b60", "value": "#2e7d32"}

F32, F64, U16, U32 = "<f4", "<f8", "<u2", "<u4"


def trial_page_name(key: str) -> str:
    """File name of a trial's page (:func:`~lpbench_core.results.trial_file_name`)."""
    return trial_file_name(key, ".html")


def build_trial_page(folder: Path, key: str, registry: Registry | None = None, out: Path | None = None) -> Path:
    """Write the page of the stored trial ``key`` of the results in ``folder``; default out: folder / 'trials' /
    trial_page_name(key). Unknown key -> UserError (one line, naming close matches).

    ``registry`` provides the world drawn under the trial (by default every installed plugin's)."""
    folder = Path(folder)
    registry = registry or Registry.load()
    with results_store.open(folder) as stored:
        trials = stored.trials
        found = trials.index[trials["key"] == key]
        if not len(found):
            raise UserError(f"{folder}: {unknown_name_message('trial', key, trials['key'])}")
        page = _page(stored, int(found[0]), trials.loc[found[0]], registry)
    target = Path(out) if out is not None else folder / TRIALS_DIR / trial_page_name(key)
    write_text_whole(target, page)
    return target


def write_trial_pages(stored: Results, folder: Path, registry: Registry) -> dict[str, str]:
    """Write every stored trial's page under folder/'trials'; returns key -> the page's path relative to folder
    (for the report's links)."""
    pages = {}
    for trial_id, row in stored.trials.iterrows():
        relative = f"{TRIALS_DIR}/{trial_page_name(row['key'])}"
        write_text_whole(Path(folder) / relative, _page(stored, int(trial_id), row, registry))
        pages[row["key"]] = relative
    return pages


def _page(stored: Results, trial_id: int, row: pd.Series, registry: Registry) -> str:
    """The page of one stored trial (``row`` of :attr:`Results.trials`)."""
    trace = stored.trace(trial_id)
    scenario = Scenario.from_dict(json.loads(row["scenario"]))
    instance = registry.scene(row["world"], row["variant"])
    data = trial_data(trace, instance, _footprint(scenario.robot, scenario.payload_mass),
                      scenario.settings.control_period, 1.0 / scenario.settings.record_rate)
    assets = {name.replace(".", "_"): render._static(name) for name in STATIC}
    return _template().render(data=render.script_json(json.dumps(data, separators=(",", ":"), allow_nan=False)),
                              **assets, **_facts(row, trace, instance, data))


@lru_cache(maxsize=1)
def _template() -> jinja2.Template:
    return render.environment().get_template(TEMPLATE)


@lru_cache(maxsize=8)
def _footprint(robot: str | None, payload_mass: float | None) -> tuple[tuple[float, float], ...]:
    """The footprint polygon (K vertices, m, ``base_link``) of the robot a trial ran (read once per robot)."""
    return tuple((float(x), float(y)) for x, y in load_robot(robot, payload_mass).footprint.vertices)


def _facts(row: pd.Series, trace: Trace, instance: WorldInstance | None, data: Mapping[str, Any]) -> dict[str, Any]:
    """The header's and the lists' values: what ran, how it ended, its plans and recoveries (from the page's
    JSON ``data``)."""
    outcome = trace.outcome.outcome.value
    if pd.notna(row["task"]):
        task = row["task"]
    else:  # the world's first, named when the world is known
        task = instance.world.task(None).name if instance else "(its first task)"
    return {
        "key": row["key"], "world": row["world"], "variant": row["variant"], "task": task,
        "planner": row["planner"], "plugin": row["planner_plugin"], "seed": int(row["seed"]),
        "outcome": outcome, "outcome_colour": OUTCOME_COLOURS.get(outcome, "#616161"),
        "message": trace.outcome.message, "t_goal": trace.t_goal_received, "t_end": trace.t_end,
        "sim_time": trace.sim_time_s, "wall_time": trace.wall_time_s,
        "replans": max(len(trace.plans) - 1, 0), "recoveries": data["recoveries"], "plans": data["plans"],
        "events": _events(data["recoveries"], trace),
        "people": len(data["people"]["names"]) if "people" in data else 0,
    }


def _recoveries(trace: Trace) -> list[dict[str, Any]]:
    """The recoveries the trial ran (:meth:`~lpbench_core.recoveries.RecoveryRecord.to_dict`: t, t_end in sim s,
    name, reason, result)."""
    return [dict(r) for r in cast("list[dict[str, Any]]", trace.meta.get("recoveries") or [])]


def _events(recoveries: Sequence[Mapping[str, Any]], trace: Trace) -> list[dict[str, Any]]:
    """The rows of the page's event list in time order (``t``, ``t_end`` in sim s): each recovery, and each of
    the runner's own replans that found no path, after which the robot drove on along its old path."""
    events = [{**r, "kind": "recovery"} for r in recoveries]
    events += [{"kind": "failed-replan", "t": r["t"], "t_end": None, "name": "replan found no path, old path kept",
                "reason": r["reason"], "result": r["message"]}
               for r in cast("list[dict[str, Any]]", trace.meta.get("failed_replans") or [])]
    return sorted(events, key=lambda event: event["t"])


def trial_data(trace: Trace, instance: WorldInstance | None, footprint: Sequence[tuple[float, float]],
               control_period: float, sample_period: float) -> dict[str, Any]:
    """The page's JSON document for ``trace`` (its scene ``instance`` when known, the robot's ``footprint``
    in ``base_link``, the control and ground-truth sample periods in s)."""
    times = trace.t
    cycles = _sorted_cycles(trace.cycles)
    sample_series = {"vx": trace.samples["vx"], "wz": trace.samples["wz"],
                     "ee_error_mm": 1e3 * np.linalg.norm(trace.ee_actual - trace.ee_expected, axis=1),
                     "clearance": trace.samples["clearance"]}
    crowded = has_people(trace)
    if crowded:
        sample_series["people_distance"] = _nearest_person(trace)
    planner_call = _planner_calls(cycles)
    cycle_series = {"cmd_vx": cycles["cmd_vx"], "cmd_wz": cycles["cmd_wz"],
                    "compute_ms": np.where(planner_call, 1e3 * cycles["compute_s"], np.nan),
                    **{name: values for name, values in cycles.items() if name.startswith("planner.")}}
    sample_t, sample_series = _envelope(times, sample_series, CHART_BLOCKS)
    cycle_t, cycle_series = _envelope(cycles["t"], cycle_series, CHART_BLOCKS)
    series = {name: {"base": base, "values": _b64(values, F32)}
              for base, group in (("samples", sample_series), ("cycles", cycle_series))
              for name, values in group.items()}
    data = {
        "time": {"start": float(times[0]) if len(times) else trace.t_goal_received,
                 "end": max(trace.t_end, float(times[-1]) if len(times) else trace.t_end),
                 "step": sample_period, "control_period": control_period},
        "bounds": _bounds(instance, trace),
        "obstacles": [_obstacle(o) for o in instance.obstacles] if instance else [],
        "footprint": [list(v) for v in footprint],
        "start": [trace.start.x, trace.start.y, trace.start.yaw],
        "goal": [trace.goal.x, trace.goal.y, trace.goal.yaw],
        "plans": [{"t": p.t, "reason": p.reason, "planning_s": p.planning_time_s,
                   "colour": PLAN_COLOURS[k % len(PLAN_COLOURS)], "xy": _b64(thinned(p.path.xy, MAX_PATH_POINTS), F32)}
                  for k, p in enumerate(trace.plans)],
        "track": _track(trace),
        "timebases": {"samples": _b64(sample_t, F32), "cycles": _b64(cycle_t, F32)},
        "series": series,
        "charts": _charts(sorted(name for name in cycle_series if name.startswith("planner.")), crowded),
        "views": _views(trace.scans, trace.local_plans, cycles),
        "recoveries": _recoveries(trace),
    }
    if crowded:  # a trial without people keeps the page it had before lpbench had people
        data["people"] = _people(trace)
    return data


def _nearest_person(trace: Trace) -> FloatArray:
    """The distance (m) from the footprint to the nearest person at each of the trace's samples."""
    people = trace.people
    nearest = people.distance.min(axis=1)
    if len(people.t) == len(trace) and np.array_equal(people.t, trace.t):
        return nearest
    return np.interp(trace.t, people.t, nearest)


def _people(trace: Trace) -> dict[str, Any]:
    """The people as ``trial.js`` places them: names, radii (m), and at about :data:`PEOPLE_RATE_HZ` (within
    :data:`PEOPLE_POINTS`) the (K,) times (s), each person's position (K, P, 2; m, ``map``) and distance from
    the footprint (K, P; m); with the zones the disc colours and the timeline mark (name, outer edge m, fill)."""
    people = trace.people
    kept = sample_index(people.t, PEOPLE_RATE_HZ, len(people), PEOPLE_POINTS)
    return {"names": list(people.names), "radius": [float(r) for r in people.radius], "tail": PEOPLE_TAIL_S,
            "t": _b64(people.t[kept], F64), "xy": _b64(people.xy[kept], F32),
            "distance": _b64(people.distance[kept], F32), "zones": _zones()}


def _zones() -> list[dict[str, Any]]:
    return [{"name": name, "upto": edge, "fill": fill} for name, edge, fill in ZONES]


def _b64(values: np.ndarray, dtype: str) -> str:
    """``values`` as base64 of their bytes in the little-endian ``dtype``."""
    return base64.b64encode(np.ascontiguousarray(values, dtype=dtype).tobytes()).decode("ascii")


def _planner_calls(cycles: Mapping[str, FloatArray]) -> NDArray[np.bool_]:
    """Which cycles called the planner: those with the pose it was given (NaN in the cycles the runner drove
    itself, the recoveries'); in a store from before lpbench recorded that pose, those that took any time."""
    return np.isfinite(cycles["pose_x"]) if "pose_x" in cycles else cycles["compute_s"] > 0.0


def _sorted_cycles(cycles: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
    """The cycle columns in time order: a cycle whose planner call failed is recorded after the recovery's
    own cycles, at the earlier time it was called."""
    order = np.argsort(cycles["t"], kind="stable")
    return {name: values[order] for name, values in cycles.items()}


def _envelope(t: FloatArray, columns: Mapping[str, FloatArray],
              blocks: int) -> tuple[FloatArray, dict[str, FloatArray]]:
    """``columns`` over the times ``t`` (ascending) as they are, or when there are more than twice ``blocks``
    of them, each block of k consecutive values as its finite minimum then maximum, at the block's first
    and last time (NaN where the block has no finite value)."""
    if len(t) <= 2 * blocks:
        return t, dict(columns)
    starts = np.arange(0, len(t), math.ceil(len(t) / blocks))
    ends = np.append(starts[1:], len(t)) - 1
    pairs = {name: np.column_stack([np.fmin.reduceat(v, starts), np.fmax.reduceat(v, starts)]).ravel()
             for name, v in columns.items()}
    return np.column_stack([t[starts], t[ends]]).ravel(), pairs


def _track(trace: Trace) -> dict[str, str]:
    """The ground truth the slider places: sample times (s), base pose (m, rad) and the actual end
    effector's position (m), every sample or every k-th (:data:`TRACK_POINTS`)."""
    kept = thinned(np.arange(len(trace)), TRACK_POINTS)
    s = trace.samples
    return {"t": _b64(s["t"][kept], F64), "x": _b64(s["x"][kept], F32), "y": _b64(s["y"][kept], F32),
            "yaw": _b64(s["yaw"][kept], F32), "ee_x": _b64(s["ee_actual_x"][kept], F32),
            "ee_y": _b64(s["ee_actual_y"][kept], F32)}


def _charts(diagnostics: Sequence[str], people: bool = False) -> list[dict[str, Any]]:
    """The timelines, top to bottom: title, unit, and lines (series, label, colour[, dashed]); the diagnostics
    chart shows one of its ``choices`` at a time; with ``people``, the nearest person's distance over the
    proxemic ``zones`` last."""
    def line(series: str, label: str, dashed: bool = False) -> dict[str, Any]:
        return {"series": series, "label": label, "colour": CHART_COLOURS.get(label, CHART_COLOURS["value"]),
                "dashed": dashed}

    charts = [
        {"id": "velocity", "title": "Linear velocity", "unit": "m/s",
         "lines": [line("cmd_vx", "commanded", dashed=True), line("vx", "actual")]},
        {"id": "turn-rate", "title": "Angular velocity", "unit": "rad/s",
         "lines": [line("cmd_wz", "commanded", dashed=True), line("wz", "actual")]},
    ]
    if diagnostics:
        shown = DEFAULT_DIAGNOSTIC if DEFAULT_DIAGNOSTIC in diagnostics else diagnostics[0]
        charts.append({"id": "diagnostics", "title": "Planner diagnostics", "unit": "", "choices": list(diagnostics),
                       "lines": [line(shown, "value")]})
    return charts + [
        {"id": "compute", "title": "Compute time per planner call", "unit": "ms", "reference": "control_period",
         "lines": [line("compute_ms", "value")]},
        {"id": "ee-error", "title": "End-effector error |actual − expected|", "unit": "mm",
         "lines": [line("ee_error_mm", "value")]},
        {"id": "clearance", "title": "Clearance to the nearest obstacle", "unit": "m",
         "lines": [line("clearance", "value")]},
    ] + ([{"id": "people", "title": "Distance from the footprint to the nearest person", "unit": "m",
           "zones": _zones(), "lines": [line("people_distance", "value")]}] if people else [])


def _bounds(instance: WorldInstance | None, trace: Trace) -> list[float]:
    """The map's extent (x0, y0, x1, y1; m): the world's bounds, else what the trial covered and 1 m more."""
    if instance is not None:
        return [float(b) for b in instance.world.bounds]
    points = np.vstack([trace.xy, [[trace.start.x, trace.start.y], [trace.goal.x, trace.goal.y]],
                        *(p.path.xy for p in trace.plans)])
    low, high = points.min(axis=0) - 1.0, points.max(axis=0) + 1.0
    return [float(low[0]), float(low[1]), float(high[0]), float(high[1])]


def _obstacle(o: Obstacle) -> dict[str, Any]:
    """An obstacle as ``trial.js`` draws it (its ``positionAt`` is :meth:`Obstacle.position_at`)."""
    return {"id": o.id, "shape": o.shape, "x": o.x, "y": o.y, "yaw": o.yaw, "length": o.size[0], "width": o.size[1],
            "radius": o.radius, "mapped": o.mapped, "moves": o.moves, "waypoints": [list(p) for p in o.waypoints],
            "speed": o.speed, "loop": o.loop}


def _views(scans: Sequence[ScanSeries], plans: LocalPlans, cycles: Mapping[str, FloatArray]) -> dict[str, Any]:
    """The scans (pooled, and every k-th, to :data:`SCAN_RANGES`), each laser's pose in ``map`` when it was
    taken (the localised pose of its cycle through the laser's mount), and the local plans (every k-th too)."""
    pool, every = _scan_reduction(scans)
    lasers = []
    for scan in scans:
        kept = np.arange(0, len(scan.t), every)
        origins = _laser_poses(cycles, scan.t[kept], scan.mount.as_array())
        if origins is None:
            continue
        lasers.append({"name": scan.name, "t": _b64(scan.t[kept], F64), "origin": _b64(origins, F32),
                       "beams": math.ceil(scan.ranges.shape[1] / pool),
                       "angle_min": scan.angle_min + 0.5 * (pool - 1) * scan.angle_increment,
                       "angle_step": pool * scan.angle_increment, "range_min": scan.range_min,
                       "range_max": scan.range_max, "unit": RANGE_STEP, "no_return": NO_RETURN,
                       "ranges": _b64(_pooled_units(scan.ranges[kept], pool), U16)})
    return {"lasers": lasers, "local_plans": _local_plans(plans, every)}


def _scan_reduction(scans: Sequence[ScanSeries]) -> tuple[int, int]:
    """(beams pooled into one, every k-th scan kept) that bring the scans within :data:`SCAN_RANGES`."""
    total = sum(scan.ranges.size for scan in scans)
    pool = min(MAX_BEAM_POOL, max(1, math.ceil(total / SCAN_RANGES)))
    pooled = sum(len(scan.t) * math.ceil(scan.ranges.shape[1] / pool) for scan in scans)
    return pool, max(1, math.ceil(pooled / SCAN_RANGES))


def _pooled_units(ranges: np.ndarray, pool: int) -> np.ndarray:
    """(M, B) ranges (m; inf = no return) as (M, ceil(B / pool)) :func:`~lpbench_core.results.range_units`,
    each the nearest return of ``pool`` neighbouring beams (:data:`NO_RETURN` where none of them returned)."""
    units = range_units(ranges)
    pooled = units[:, ::pool].copy()
    for k in range(1, pool):  # the k-th beam of each group; the last group may have fewer
        part = units[:, k::pool]
        np.minimum(pooled[:, :part.shape[1]], part, out=pooled[:, :part.shape[1]])
    return pooled


def _laser_poses(cycles: Mapping[str, FloatArray], times: FloatArray, mount: FloatArray) -> FloatArray | None:
    """(M, 3) poses in ``map`` (m, rad) of a laser at ``mount`` (x, y, yaw in ``base_link``) at ``times``: the
    localised pose of the last planner cycle at or before each; ``None`` when no cycle had one."""
    called = np.isfinite(cycles["pose_x"])
    if not called.any():
        return None
    at = np.maximum(np.searchsorted(cycles["t"][called], times, side="right") - 1, 0)
    x, y, yaw = (cycles[f"pose_{c}"][called][at] for c in ("x", "y", "yaw"))
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([x + c * mount[0] - s * mount[1], y + s * mount[0] + c * mount[1], yaw + mount[2]])


def _local_plans(plans: LocalPlans, every: int) -> dict[str, str]:
    """Every ``every``-th local plan with at most :data:`LOCAL_PLAN_POINTS` of its poses (every k-th and the
    last): times (s), pose counts, and the (x, y) of the poses (m, ``map``) one plan after the other."""
    chosen = np.arange(0, len(plans), every)
    counts = np.diff(plans.offsets)[chosen]
    steps = np.maximum(1, np.ceil((counts - 1) / (LOCAL_PLAN_POINTS - 1))).astype(np.int64)
    plan_of = np.repeat(np.arange(len(chosen)), counts)
    position = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    keep = (position % steps[plan_of] == 0) | (position == counts[plan_of] - 1)
    index = np.repeat(plans.offsets[chosen], counts) + position
    return {"t": _b64(plans.t[chosen], F64), "counts": _b64(np.bincount(plan_of[keep], minlength=len(chosen)), U32),
            "xy": _b64(plans.poses[index[keep], :2], F32)}
