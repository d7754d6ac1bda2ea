"""The results store: one SQLite file (``results.db``) per output folder.

Each trial is written in one transaction (its row, metric values, trace columns and plans), so an
interrupted run never leaves half a trial. Trace columns are stored as raw little-endian float64 arrays.
Read it back with :func:`open`, which gives pandas DataFrames.
"""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path as FsPath
from typing import Any, Mapping

import numpy as np
import pandas as pd

from .errors import UserError
from .geometry import Path, Pose2D
from .outcome import Outcome, TrialOutcome
from .provenance import machine_info, package_versions
from .scenario import Scenario
from .trace import PlanRecord, Trace

DB_NAME = "results.db"
REPORT_NAME = "report.html"
"""The HTML report of the folder's trials (``lpbench report``), beside its results."""
SCHEMA_VERSION = 1
SCHEMA = """
CREATE TABLE IF NOT EXISTS info (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    id INTEGER PRIMARY KEY,
    key TEXT UNIQUE NOT NULL,
    campaign TEXT NOT NULL,
    cell TEXT NOT NULL,
    trial_index INTEGER NOT NULL,
    world TEXT NOT NULL,
    variant TEXT NOT NULL,
    task TEXT,
    planner TEXT NOT NULL,
    planner_plugin TEXT NOT NULL,
    params TEXT NOT NULL,
    seed INTEGER NOT NULL,
    outcome TEXT NOT NULL,
    message TEXT NOT NULL,
    sim_time_s REAL NOT NULL,
    wall_time_s REAL NOT NULL,
    scenario TEXT NOT NULL,
    versions TEXT NOT NULL,
    machine TEXT NOT NULL,
    meta TEXT NOT NULL,
    created TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS metrics (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    value REAL,
    PRIMARY KEY (trial_id, name)
);
CREATE TABLE IF NOT EXISTS trace_columns (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    part TEXT NOT NULL,
    name TEXT NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (trial_id, part, name)
);
CREATE TABLE IF NOT EXISTS plans (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    idx INTEGER NOT NULL,
    t REAL NOT NULL,
    planning_time_s REAL NOT NULL,
    reason TEXT NOT NULL,
    poses BLOB NOT NULL,
    PRIMARY KEY (trial_id, idx)
);
"""

@dataclass(frozen=True)
class TrialRecord:
    """A trial as stored: where it belongs in its campaign, what ran, and what came out."""

    key: str
    campaign: str
    cell: str
    trial_index: int
    scenario: Scenario
    trace: Trace
    metrics: Mapping[str, float]
    versions: Mapping[str, str] = field(default_factory=package_versions)
    machine: Mapping[str, Any] = field(default_factory=machine_info)

    @property
    def outcome(self) -> TrialOutcome:
        return self.trace.outcome


def _blob(array: np.ndarray) -> bytes:
    return np.ascontiguousarray(array, dtype="<f8").tobytes()


def _array(blob: bytes) -> np.ndarray:
    return np.frombuffer(blob, dtype="<f8").copy()


class ResultsStore:
    """Writes trials into ``results.db``; safe to reopen and append to (resume)."""

    def __init__(self, path: FsPath | str) -> None:
        path = FsPath(path)
        if path.is_dir() or path.suffix != ".db":
            path = path / DB_NAME
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.conn = sqlite3.connect(path, timeout=30.0)
        self.conn.execute("PRAGMA foreign_keys = ON")
        self.conn.execute("PRAGMA journal_mode = WAL")
        with self.conn:
            self.conn.executescript(SCHEMA)
            self.conn.execute("INSERT OR IGNORE INTO info VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def set_info(self, key: str, value: Any) -> None:
        with self.conn:
            self.conn.execute("INSERT OR REPLACE INTO info VALUES (?, ?)", (key, json.dumps(value)))

    def keys(self) -> set[str]:
        return {row[0] for row in self.conn.execute("SELECT key FROM trials")}

    def add(self, record: TrialRecord) -> int:
        """Store one trial, all or nothing. A key already stored is an error (nothing is overwritten)."""
        trace, sc = record.trace, record.scenario
        with self.conn:
            cur = self.conn.execute(
                "INSERT INTO trials (key, campaign, cell, trial_index, world, variant, task, planner, "
                "planner_plugin, params, seed, outcome, message, sim_time_s, wall_time_s, scenario, versions, "
                "machine, meta, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    record.key, record.campaign, record.cell, record.trial_index, sc.world, sc.variant, sc.task,
                    sc.local_planner.name, sc.local_planner.plugin, json.dumps(dict(sc.local_planner.params)),
                    sc.seed, trace.outcome.outcome.value, trace.outcome.message, trace.sim_time_s,
                    trace.wall_time_s, json.dumps(sc.to_dict()), json.dumps(dict(record.versions)),
                    json.dumps(dict(record.machine)), json.dumps(_jsonable(_trace_meta(trace))),
                    datetime.now(timezone.utc).isoformat(timespec="seconds"),
                ),
            )
            trial_id = int(cur.lastrowid)
            self.conn.executemany(
                "INSERT INTO metrics VALUES (?, ?, ?)",
                [(trial_id, name, None if np.isnan(v) else float(v)) for name, v in record.metrics.items()],
            )
            columns = [("samples", n, a) for n, a in trace.samples.items()] + [
                ("cycles", n, a) for n, a in trace.cycles.items()
            ]
            self.conn.executemany(
                "INSERT INTO trace_columns VALUES (?, ?, ?, ?)", [(trial_id, p, n, _blob(a)) for p, n, a in columns]
            )
            self.conn.executemany(
                "INSERT INTO plans VALUES (?, ?, ?, ?, ?, ?)",
                [(trial_id, i, p.t, p.planning_time_s, p.reason, _blob(p.path.poses)) for i, p in enumerate(trace.plans)],
            )
        return trial_id


def _trace_meta(trace: Trace) -> dict[str, Any]:
    """The trace's own metadata plus what :meth:`Results.trace` needs to rebuild it."""
    return {
        **trace.meta,
        "start": [trace.start.x, trace.start.y, trace.start.yaw],
        "goal": [trace.goal.x, trace.goal.y, trace.goal.yaw],
        "t_goal_received": trace.t_goal_received,
    }


def _jsonable(value: Any) -> Any:
    return json.loads(json.dumps(value, default=str))


class Results:
    """A read-only view of a ``results.db`` as pandas DataFrames."""

    def __init__(self, path: FsPath) -> None:
        self.path = path
        self.conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> Results:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def info(self) -> dict[str, Any]:
        rows = self.conn.execute("SELECT key, value FROM info").fetchall()
        return {k: (json.loads(v) if k != "schema_version" else int(v)) for k, v in rows}

    @property
    def trials(self) -> pd.DataFrame:
        """One row per trial (index ``id``)."""
        return pd.read_sql_query("SELECT * FROM trials ORDER BY id", self.conn, index_col="id")

    @property
    def metrics(self) -> pd.DataFrame:
        """Long form: ``trial_id``, ``name``, ``value`` (NaN where undefined)."""
        return pd.read_sql_query("SELECT trial_id, name, value FROM metrics ORDER BY trial_id, name", self.conn)

    def metrics_wide(self) -> pd.DataFrame:
        """Trials joined with one column per metric value."""
        wide = self.metrics.pivot(index="trial_id", columns="name", values="value")
        return self.trials.join(wide, how="left")

    def samples(self, trial_id: int) -> pd.DataFrame:
        """The ground-truth samples of one trial, one column per trace column."""
        return pd.DataFrame(self._columns(trial_id, "samples"))

    def traces(self) -> pd.DataFrame:
        """Samples of every trial in long form, with a ``trial_id`` column."""
        ids = [row[0] for row in self.conn.execute("SELECT id FROM trials ORDER BY id")]
        frames = [self.samples(i).assign(trial_id=i) for i in ids]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def _columns(self, trial_id: int, part: str) -> dict[str, np.ndarray]:
        rows = self.conn.execute(
            "SELECT name, data FROM trace_columns WHERE trial_id = ? AND part = ?", (trial_id, part)
        ).fetchall()
        return {name: _array(data) for name, data in rows}

    def trace(self, trial_id: int) -> Trace:
        """The full :class:`Trace` of one trial, as it was recorded."""
        row = self.conn.execute(
            "SELECT scenario, outcome, message, sim_time_s, wall_time_s, meta FROM trials WHERE id = ?", (trial_id,)
        ).fetchone()
        if row is None:
            raise UserError(f"{self.path}: no trial {trial_id}")
        scenario_json, outcome, message, sim_time, wall_time, meta = row
        plans = [
            PlanRecord(t, Path(_array(poses).reshape(-1, 3)), pt, reason)
            for t, pt, reason, poses in self.conn.execute(
                "SELECT t, planning_time_s, reason, poses FROM plans WHERE trial_id = ? ORDER BY idx", (trial_id,)
            )
        ]
        meta_d = json.loads(meta)
        t0 = float(meta_d.get("t_goal_received", 0.0))
        return Trace(
            samples=self._columns(trial_id, "samples"),
            cycles=self._columns(trial_id, "cycles"),
            plans=plans,
            start=Pose2D(*meta_d.get("start", (0.0, 0.0, 0.0))),
            goal=Pose2D(*meta_d.get("goal", (0.0, 0.0, 0.0))),
            outcome=TrialOutcome(Outcome(outcome), message),
            t_goal_received=t0,
            t_end=t0 + sim_time,
            wall_time_s=wall_time,
            meta=meta_d,
        )


def open(path: FsPath | str) -> Results:  # noqa: A001 - the store's public entry point reads as results.open
    """Open ``results.db`` (or the folder holding it) for reading."""
    path = FsPath(path)
    if path.is_dir():
        path = path / DB_NAME
    if not path.is_file():
        raise UserError(f"no results at {path}")
    try:
        results = Results(path)
        results.conn.execute("SELECT 1 FROM trials LIMIT 1")
    except sqlite3.DatabaseError as exc:
        raise UserError(f"{path}: not an lpbench results file ({exc})") from None
    return results
