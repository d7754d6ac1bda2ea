"""The trial page: built from a real stored trial, opened in headless Chromium, checked against the trace."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Pose2D
from lpbench_core.registry import Registry
from lpbench_core.trace import Trace
from lpbench_core.worlds import WorldInstance
from lpbench_reports import build_report
from lpbench_reports.trial_page import (LOCAL_PLAN_POINTS, TRIALS_DIR, build_trial_page, trial_page_name,
                                        write_trial_pages)

from . import browser

TRIAL = ("--world", "playground", "--variant", "moving", "--planner", "dwb", "--seed", "2")
"""A short real trial (some 10 s to run) with all the page draws: obstacles on the map and walkers off it, replans,
a recovery (the local planner finds no legal trajectory as a walker closes in) and the collision that ends it."""

HOSTILE = "<script>alert(1)</script>"

SCAN_MARGIN_M = 0.15
"""How far a drawn scan return may lie from the obstacle it hit: the localisation error, the range noise, and
the pooled beams' angle (at most two beams of 0.5 degrees, 9 cm at 20 m) together stay below it."""


@dataclasses.dataclass(frozen=True)
class StoredTrial:
    folder: Path
    key: str
    trace: Trace
    instance: WorldInstance


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load()


@pytest.fixture(scope="module")
def trial(tmp_path_factory: pytest.TempPathFactory, registry: Registry) -> StoredTrial:
    """The trial run by ``lpbench trial --out`` into a fresh store, as a user would."""
    folder = tmp_path_factory.mktemp("trial")
    subprocess.run([sys.executable, "-m", "lpbench_core", "trial", *TRIAL, "--out", str(folder)], check=True,
                   capture_output=True, text=True, timeout=600)
    with results.open(folder) as stored:
        (trial_id, row), = stored.trials.iterrows()
        trace = stored.trace(int(trial_id))
    return StoredTrial(folder, row["key"], trace, registry.world(row["world"]).instance(row["variant"]))


@pytest.fixture(scope="module")
def page_file(trial: StoredTrial, registry: Registry) -> Path:
    return build_trial_page(trial.folder, trial.key, registry)


def probe_times(trace: Trace) -> list[float]:
    """Instants the probe sets: between two samples early on, exactly at a sample mid-way, and just before the end."""
    t, n = trace.t, len(trace)
    return [float(t[n // 4] + 0.4 * (t[n // 4 + 1] - t[n // 4])), float(t[n // 2]), float(t[-1] - 0.03)]


def slider_time(trace: Trace) -> float:
    return float(trace.t[len(trace) // 3])


@pytest.fixture(scope="module")
def probe(page_file: Path, trial: StoredTrial, chromium: str, tmp_path_factory: pytest.TempPathFactory) -> dict:
    work = tmp_path_factory.mktemp("trial-browser")
    return browser.load_trial(chromium, page_file, work, probe_times(trial.trace), slider_time(trial.trace)).probe


def sample_at(trace: Trace, t: float) -> int:
    """The sample at or before ``t``."""
    return int(np.searchsorted(trace.t, t, side="right")) - 1


def test_the_page_is_written_where_the_report_links_to(page_file, trial):
    assert page_file == trial.folder / TRIALS_DIR / trial_page_name(trial.key)


def test_page_loads_without_script_errors(probe):
    assert probe["ready"]
    assert probe["errors"] == []


def test_footprint_is_at_the_true_pose_of_the_sample_at_or_before_the_slider(probe, trial):
    trace = trial.trace
    assert [shown["time"] for shown in probe["at"]] == probe_times(trace)
    assert probe["slider"]["time"] == pytest.approx(slider_time(trace), abs=1e-9)  # the slider steps by samples
    for shown in probe["at"] + [probe["slider"]]:
        k = sample_at(trace, shown["time"])
        pose = shown["pose"]
        assert pose["t"] == trace.t[k]
        assert [pose["x"], pose["y"], pose["yaw"]] == pytest.approx(
            [trace.samples["x"][k], trace.samples["y"][k], trace.samples["yaw"][k]], abs=1e-5)  # float32 on the page
        assert shown["map"]["ee"] == pytest.approx(
            [trace.samples["ee_actual_x"][k], trace.samples["ee_actual_y"][k]], abs=1e-5)


def test_map_draws_the_world_every_plan_and_the_path(probe, trial):
    instance, trace = trial.instance, trial.trace
    assert any(not o.mapped for o in instance.obstacles) and any(o.moves for o in instance.obstacles)
    assert len(trace.plans) > 1  # replans, drawn dashed
    for shown in probe["at"]:
        assert shown["map"]["base"] == {"obstacles": sum(not o.moves for o in instance.obstacles),
                                        "plans": len(trace.plans), "pathPoints": len(trace)}
        moving = {m["id"]: (m["x"], m["y"]) for m in shown["map"]["moving"]}
        assert moving.keys() == {o.id for o in instance.obstacles if o.moves}
        for o in instance.obstacles:
            if o.moves:  # where the simulator had them: Obstacle.position_at(sim time since load)
                assert moving[o.id] == pytest.approx(o.position_at(shown["time"]), abs=1e-9)
        assert shown["ink"] > 10_000  # pixels drawn on the map canvas


def distance_to_obstacles(points: FloatArray, instance: WorldInstance, t: float) -> FloatArray:
    """Distance (m) of each of the (N, 2) map points to the nearest obstacle outline (a surface a laser sees)
    where the obstacles stood at ``t``: inside an obstacle counts as far as outside."""
    edges = []
    for o in instance.obstacles:
        x, y = o.position_at(t)
        outline = o.outline(segments=96) + np.subtract((x, y), (o.x, o.y))
        edges.append(np.stack([outline, np.roll(outline, -1, axis=0)], axis=1))
    a, b = np.concatenate(edges)[:, 0], np.concatenate(edges)[:, 1]  # (E, 2) each: segment ends
    along = np.clip(np.einsum("nek,ek->ne", points[:, None, :] - a, b - a) / np.einsum("ek,ek->e", b - a, b - a), 0, 1)
    nearest = a + along[..., None] * (b - a)
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def test_scan_is_the_latest_one_drawn_from_the_localised_pose_through_the_mount(probe, trial):
    trace = trial.trace
    called = np.isfinite(trace.cycles["pose_x"])
    for shown in probe["at"]:
        drawn = {scan["name"]: scan for scan in shown["map"]["scans"]}
        assert drawn.keys() == {series.name for series in trace.scans}
        for series in trace.scans:
            scan = drawn[series.name]
            i = int(np.searchsorted(series.t, shown["time"], side="right")) - 1
            assert scan["t"] == series.t[i]
            cycle = np.flatnonzero(called & (trace.cycles["t"] == series.t[i]))[0]
            localised = Pose2D(*(trace.cycles[f"pose_{c}"][cycle] for c in ("x", "y", "yaw")))
            laser = localised.compose(series.mount)
            assert scan["origin"] == pytest.approx([laser.x, laser.y, laser.yaw], abs=1e-5)
            points = np.reshape(scan["points"], (-1, 2))
            returns = int(np.isfinite(series.ranges[i]).sum())
            assert returns / 4 <= len(points) <= returns  # neighbouring beams pooled, at most four
            assert (distance_to_obstacles(points, trial.instance, series.t[i]) <= SCAN_MARGIN_M).mean() >= 0.95


def test_local_plan_is_the_one_current_at_the_slider(probe, trial):
    plans = trial.trace.local_plans
    shown_plans = 0
    for shown in probe["at"]:
        i = int(np.searchsorted(plans.t, shown["time"], side="right")) - 1
        poses, drawn = plans[i][:, :2], shown["map"]["localPlan"]
        if not len(poses):
            assert drawn is None
            continue
        shown_plans += 1
        assert drawn["t"] == plans.t[i]
        points = np.reshape(drawn["points"], (-1, 2))
        assert min(len(poses), 2) <= len(points) <= LOCAL_PLAN_POINTS
        assert points[0] == pytest.approx(poses[0], abs=1e-5) and points[-1] == pytest.approx(poses[-1], abs=1e-5)
        distances = np.linalg.norm(points[:, None, :] - poses[None, :, :], axis=2).min(axis=1)
        assert distances.max() < 1e-5  # each point drawn is one of the plan's poses
    assert shown_plans >= 2


def test_every_timeline_draws_its_lines_the_recoveries_and_the_marker(probe, trial):
    trace = trial.trace
    recoveries = trace.meta["recoveries"]
    assert recoveries
    start, end = probe["range"]["start"], probe["range"]["end"]
    assert (start, end) == (trace.t[0], trace.t_end)
    cycles = trace.cycles
    for shown in probe["at"]:
        charts = {chart["id"]: chart for chart in shown["charts"]}
        assert list(charts) == ["velocity", "turn-rate", "diagnostics", "compute", "ee-error", "clearance"]
        assert charts["velocity"]["drawn"]["cmd_vx"] == len(cycles["t"])  # every cycle's command
        assert charts["turn-rate"]["drawn"]["cmd_wz"] == len(cycles["t"])
        assert charts["compute"]["drawn"]["compute_ms"] == np.isfinite(cycles["pose_x"]).sum()  # planner calls only
        assert {name: 0 < n <= len(trace) for name, n in charts["velocity"]["drawn"].items()} == {
            "cmd_vx": True, "vx": True}
        for chart in charts.values():
            assert chart["drawn"] and all(n > 0 for n in chart["drawn"].values())
            assert chart["spans"] == len(recoveries)
            plot = chart["plot"]
            at = plot["left"] + (shown["time"] - start) / (end - start) * (plot["right"] - plot["left"])
            assert abs(chart["marker"] - at) <= 1.0
    diagnostics = {name for name in cycles if name.startswith("planner.")}
    assert probe["diagnostics"] == {name: np.isfinite(cycles[name]).sum() for name in diagnostics}
    assert all(ink > 1000 for ink in probe["chartInk"])


def test_clicking_a_timeline_moves_the_slider_there(probe):
    start, end = probe["range"]["start"], probe["range"]["end"]
    plot = probe["clicked"]["plot"]
    pixel = (end - start) / (plot["right"] - plot["left"])  # s per CSS pixel
    assert probe["clicked"]["time"] == pytest.approx((start + end) / 2, abs=pixel)


def test_play_advances_the_time(probe):
    assert probe["played"]["playing"]
    assert probe["played"]["time"] > probe["range"]["start"]


def test_header_and_lists_show_the_plans_the_recoveries_and_the_outcome(probe, trial):
    trace = trial.trace
    header = probe["header"]
    for shown in (trial.key, "playground / moving", "dwb", trace.outcome.outcome.value, trace.outcome.message,
                  f"{trace.sim_time_s:.2f} s", f"replans\t{len(trace.plans) - 1}"):
        assert shown in header
    assert len(probe["plans"]) == len(trace.plans)
    for text, plan in zip(probe["plans"], trace.plans):
        assert " ".join(text.split()).startswith(f"t = {plan.t:.2f} s: {plan.reason}")
    recoveries = trace.meta["recoveries"]
    assert len(probe["events"]) == len(recoveries) + 1
    for text, recovery in zip(probe["events"], recoveries):
        assert recovery["name"] in text and recovery["reason"] in text and recovery["result"] in text
    assert trace.outcome.outcome.value in probe["events"][-1] and trace.outcome.message in probe["events"][-1]


def test_the_event_list_shows_the_replans_that_found_no_path_among_the_recoveries(trial, registry, chromium,
                                                                                 tmp_path):
    folder = tmp_path / "store"
    shutil.copytree(trial.folder, folder, ignore=shutil.ignore_patterns(TRIALS_DIR))
    recoveries = trial.trace.meta["recoveries"]
    first, last = recoveries[0]["t"], trial.trace.t_end
    failed = [{"t": first - 0.5, "reason": "replan: path blocked by sensed obstacles", "message": "boxed in"},
              {"t": (first + last) / 2, "reason": "replan: periodic", "message": f"no way round {HOSTILE}"}]
    with sqlite3.connect(folder / results.DB_NAME) as conn:  # as the runner stores them (runner's tests)
        meta = json.loads(conn.execute("SELECT meta FROM trials").fetchone()[0])
        conn.execute("UPDATE trials SET meta = ?", (json.dumps({**meta, "failed_replans": failed}),))
    conn.close()
    loaded = browser.load_trial(chromium, build_trial_page(folder, trial.key, registry), tmp_path, [first], first)
    assert loaded.probe["errors"] == []
    events = loaded.probe["events"][:-1]  # the last row is the outcome
    expected = sorted([(r["t"], r["name"]) for r in recoveries] + [(f["t"], "replan found no path") for f in failed])
    assert len(events) == len(expected)
    for text, (t, name) in zip(events, expected):
        assert text.startswith(f"{t:.2f}") and name in text
    for replan in failed:
        row = next(text for text in events if text.startswith(f"{replan['t']:.2f}"))
        assert replan["reason"] in row and replan["message"] in row
    assert HOSTILE not in loaded.dom


def test_the_page_needs_no_network_and_stays_small(page_file, probe):
    text = page_file.read_text(encoding="utf-8")
    assert probe["links"] == []  # no element fetches or links anything
    assert not re.search(r"""(?:src|href)\s*=|url\(|@import""", text, re.IGNORECASE)
    assert "plotly" not in text.lower()
    assert page_file.stat().st_size < 600_000


def test_an_unknown_key_names_the_close_matches(trial, registry):
    with pytest.raises(UserError, match="did you mean") as raised:
        build_trial_page(trial.folder, trial.key.replace("seed=2", "seed=3"), registry)
    message = str(raised.value)
    assert repr(trial.key) in message and "\n" not in message


def test_page_names_are_safe_and_distinct_for_keys_differing_in_punctuation():
    keys = ["office/static|dwb#seed=1", "office/static|dwb#seed-1", "office static dwb seed 1",
            "office-static-dwb-seed-1", "office/static|dwb#seed=1 ", "../../etc/passwd", HOSTILE, "", "é/ü",
            "a" * 400]
    names = [trial_page_name(key) for key in keys]
    assert len(set(names)) == len(keys)
    for name in names:
        assert re.fullmatch(r"trial-[A-Za-z0-9._-]*-[0-9a-f]{8}\.html", name) and len(name) < 255
    digest = hashlib.sha1(keys[0].encode()).hexdigest()[:8]
    assert names[0] == f"trial-office-static-dwb-seed-1-{digest}.html"
    assert trial_page_name(keys[0]) == names[0]


def test_write_trial_pages_returns_each_pages_path_for_the_reports_links(trial, registry):
    with results.open(trial.folder) as stored:
        pages = write_trial_pages(stored, trial.folder, registry)
    assert pages == {trial.key: f"{TRIALS_DIR}/{trial_page_name(trial.key)}"}
    assert "lpbenchTrial" in (trial.folder / pages[trial.key]).read_text(encoding="utf-8")


def test_without_the_worlds_plugin_the_page_draws_the_trial_alone(trial, chromium, tmp_path):
    page = build_trial_page(trial.folder, trial.key, Registry.load(autoload=False), out=tmp_path / "alone.html")
    t = probe_times(trial.trace)[1]
    loaded = browser.load_trial(chromium, page, tmp_path, [t], t).probe
    assert loaded["errors"] == []
    shown = loaded["at"][0]
    assert shown["map"]["base"]["obstacles"] == 0 and shown["map"]["moving"] == []
    assert shown["pose"]["t"] == trial.trace.t[sample_at(trial.trace, t)]
    assert len(shown["map"]["scans"]) == len(trial.trace.scans)


def test_markup_in_a_key_and_a_message_shows_as_text(trial, registry, chromium, tmp_path):
    folder = tmp_path / "store"
    shutil.copytree(trial.folder, folder, ignore=shutil.ignore_patterns(TRIALS_DIR))
    with sqlite3.connect(folder / results.DB_NAME) as conn:
        conn.execute("UPDATE trials SET key = ?, message = ?", (HOSTILE, HOSTILE))
    conn.close()
    page = build_trial_page(folder, HOSTILE, registry)
    t = probe_times(trial.trace)[0]
    loaded = browser.load_trial(chromium, page, tmp_path, [t], t)
    assert loaded.probe["errors"] == []  # an alert() would be recorded here
    assert loaded.probe["key"] == HOSTILE and HOSTILE in loaded.probe["events"][-1]
    assert HOSTILE not in loaded.dom


def test_a_trial_stored_before_views_were_recorded_gets_its_page_and_report(trial, registry, chromium, tmp_path):
    folder = tmp_path / "older"
    shutil.copytree(trial.folder, folder, ignore=shutil.ignore_patterns(TRIALS_DIR))
    given = ("pose_x", "pose_y", "pose_yaw", "odom_x", "odom_y", "odom_yaw", "odom_vx", "odom_wz")
    with sqlite3.connect(folder / results.DB_NAME) as conn:  # as lpbench stored a trial before trace_rate existed
        conn.execute(f"DELETE FROM trace_columns WHERE part NOT IN ('samples', 'cycles') "
                     f"OR name IN ({', '.join('?' * len(given))})", given)
        conn.execute("UPDATE trials SET meta = json_remove(meta, '$.scans')")
    conn.close()
    page = build_trial_page(folder, trial.key, registry)
    t = probe_times(trial.trace)[1]
    shown = browser.load_trial(chromium, page, tmp_path, [t], t).probe
    assert shown["errors"] == []
    assert shown["at"][0]["pose"]["t"] == trial.trace.t[sample_at(trial.trace, t)]
    assert shown["at"][0]["map"]["scans"] == []
    assert build_report(folder, registry).is_file()
