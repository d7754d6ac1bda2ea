"""The results store: one SQLite file (``results.db``) per output folder.

Each trial is written in one transaction (its row, metric values, trace columns and plans), so an
interrupted run never leaves half a trial. Samples and cycles are stored as raw little-endian float64
arrays; the scans and local plans (``trace_columns`` parts ``scan:<laser>`` and ``local_plans``) as
zlib-compressed ``.npy`` arrays, ranges in whole millimetres (uint16) split into their high and low bytes
(which compress apart a third better than together). Read it back with :func:`open`,
which gives pandas DataFrames. Every connection, for reading or for
writing, first checks the file (:mod:`lpbench_core.store_file`).
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import sqlite3
import zlib
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path as FsPath
from typing import Any, Callable, Iterator, Mapping

import numpy as np
import pandas as pd

from .errors import UserError
from .geometry import Path, Pose2D
from .outcome import Outcome, TrialOutcome
from .provenance import machine_info, package_versions
from .scenario import Scenario
from .store_file import DB_NAME, StoreWriteError, open_for_reading, open_for_writing
from .store_lock import WriterLock
from .store_owner import Claim, Owner, admit, as_stored, recorded_owner
from .people import PeopleTracks
from .trace import LocalPlans, PlanRecord, ScanSeries, Trace

REPORT_NAME = "report.html"
"""The HTML report of the folder's trials (``lpbench report``), beside its results."""

TRIALS_DIR = "trials"
"""The folder, beside the results, of each trial's page and exports."""


MAX_STEM = 200
"""Most characters of a key kept in a file name (with the prefix and digest, under 255)."""


def trial_file_name(key: str, suffix: str) -> str:
    """A file name for the trial ``key``: the key with every run of characters other than letters, digits,
    ``.``, ``_`` and ``-`` made one ``-`` (at most :data:`MAX_STEM` of them), and the first 8 hex digits of
    its SHA-1 (keys that differ only in those characters stay apart)."""
    readable = re.sub(r"[^A-Za-z0-9._-]+", "-", key).strip("-")[:MAX_STEM]
    return f"trial-{readable}-{hashlib.sha1(key.encode()).hexdigest()[:8]}{suffix}"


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


def _packed(array: np.ndarray) -> bytes:
    """``array`` as a zlib-compressed ``.npy`` file (dtype and shape kept)."""
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return zlib.compress(buffer.getvalue(), 6)


def _unpacked(blob: bytes) -> np.ndarray:
    return np.load(io.BytesIO(zlib.decompress(blob)), allow_pickle=False)


RANGE_STEP = 1e-3
"""Metres per stored range unit: a tenth of the bundled lasers' noise."""

NO_RETURN = 0xFFFF
"""The stored range of a beam without a return (and of one beyond 65.5 m)."""


def range_units(ranges: np.ndarray) -> np.ndarray:
    """Ranges (m; ``inf`` where no return) as uint16 :data:`RANGE_STEP` units, :data:`NO_RETURN` for none."""
    scaled = np.rint(ranges / RANGE_STEP)
    return np.where(scaled < NO_RETURN, scaled, NO_RETURN).astype(np.uint16)


def _ranges_stored(ranges: np.ndarray) -> np.ndarray:
    """(M, B) ranges (m) as (2, M, B) bytes: high, then low, of each range's :func:`range_units`."""
    units = range_units(ranges)
    return np.stack([units >> 8, units & 0xFF]).astype(np.uint8)


def _ranges_read(stored: np.ndarray) -> np.ndarray:
    units = (stored[0].astype(np.uint16) << 8) | stored[1]
    return np.where(units == NO_RETURN, np.inf, units * RANGE_STEP).astype(np.float32)


def _view_columns(trace: Trace) -> list[tuple[str, str, bytes]]:
    """(part, name, blob) of the scans and local plans of ``trace``."""
    plans = trace.local_plans
    columns = [("local_plans", "t", _packed(plans.t)), ("local_plans", "offsets", _packed(plans.offsets)),
               ("local_plans", "poses", _packed(plans.poses.astype("<f4")))] if len(plans) else []
    for scan in trace.scans:
        columns += [(f"scan:{scan.name}", "t", _packed(scan.t)),
                    (f"scan:{scan.name}", "ranges", _packed(_ranges_stored(scan.ranges)))]
    return columns


def _people_columns(trace: Trace) -> list[tuple[str, str, bytes]]:
    """(part, name, blob) of the people of ``trace`` (none without people): positions, velocities and
    distances as float32 (0.1 mm at 1 km), contacts as bytes."""
    people = trace.people
    if not len(people):
        return []
    return [("people", "radius", _packed(people.radius)), ("people", "t", _packed(people.t)),
            ("people", "xy", _packed(people.xy.astype("<f4"))),
            ("people", "velocity", _packed(people.velocity.astype("<f4"))),
            ("people", "distance", _packed(people.distance.astype("<f4"))),
            ("people", "contact", _packed(people.contact.astype(np.uint8)))]


class ResultsStore:
    """Writes trials into ``results.db``; safe to reopen and append to (resume). One process at a time
    holds a store open for writing (``results.lock``, :mod:`lpbench_core.store_lock`); what it holds is
    checked on opening (:mod:`lpbench_core.store_file`) and belongs to one owner (:mod:`lpbench_core.store_owner`)."""

    def __init__(self, path: FsPath | str) -> None:
        path = FsPath(path)
        if path.is_dir() or path.suffix != ".db":
            path = path / DB_NAME
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UserError(f"cannot create {path.parent}: {exc.strerror or exc}") from None
        self.path = path
        self._lock = WriterLock(path.with_suffix(".lock"))
        self._lock.acquire()
        try:
            self.conn = open_for_writing(path)
        except BaseException:
            self._lock.release()
            raise

    def close(self) -> None:
        try:
            self.conn.close()
        finally:
            self._lock.release()

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def _writing(self, what: str) -> Iterator[sqlite3.Connection]:
        """One transaction; a write the database refuses (disk full, I/O error) is a :class:`StoreWriteError`."""
        try:
            with self.conn:
                yield self.conn
        except sqlite3.OperationalError as exc:
            raise StoreWriteError(f"cannot store {what} in {self.path}: {exc}") from None

    def set_info(self, key: str, value: Any) -> None:
        with self._writing(f"the {key} information") as conn:
            conn.execute("INSERT OR REPLACE INTO info VALUES (?, ?)", (key, json.dumps(value)))

    def keys(self) -> set[str]:
        return {row[0] for row in self.conn.execute("SELECT key FROM trials")}

    def owner(self) -> Owner | None:
        """Whose trials the store holds; ``None`` for a new store."""
        info = dict(self.conn.execute("SELECT key, value FROM info"))
        try:
            return recorded_owner(info, bool(self.keys()))
        except (ValueError, KeyError, TypeError):
            raise UserError(f"{self.path}: damaged (its owner record cannot be read)") from None

    def admit(self, claim: Claim, *, extend: bool = False) -> None:
        """Refuse ``claim`` when the store holds another owner's trials (:func:`store_owner.admit`);
        nothing is written: :meth:`set_owner` records the owner once the writer has checked the rest."""
        try:
            meta = "meta" if claim.params else "NULL"  # the parameters a trial ran with, when compared
            rows = self.conn.execute(f"SELECT key, scenario, {meta} FROM trials ORDER BY cell, trial_index").fetchall()
            stored = {key: json.loads(text) for key, text, _ in rows}
            ran = {key: json.loads(record).get("params") for key, _, record in rows if record is not None}
        except ValueError:
            raise UserError(f"{self.path}: damaged (a stored trial's scenario or record cannot be read)") from None
        admit(str(self.path), self.owner(), stored, claim, extend, ran)

    def set_owner(self, owner: Owner) -> None:
        with self._writing("the owner record") as conn:
            conn.execute("INSERT OR REPLACE INTO info VALUES ('owner', ?)", (owner.to_json(),))

    def add(self, record: TrialRecord) -> int:
        """Store one trial, all or nothing. A key already stored is an error (nothing is overwritten)."""
        trace, sc = record.trace, record.scenario
        with self._writing(f"trial {record.key}") as conn:
            cur = conn.execute(
                "INSERT INTO trials (key, campaign, cell, trial_index, world, variant, task, planner, "
                "planner_plugin, params, seed, outcome, message, sim_time_s, wall_time_s, scenario, versions, "
                "machine, meta, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    record.key, record.campaign, record.cell, record.trial_index, sc.world, sc.variant, sc.task,
                    sc.local_planner.name, sc.local_planner.plugin, json.dumps(dict(sc.local_planner.params)),
                    sc.seed, trace.outcome.outcome.value, trace.outcome.message, trace.sim_time_s,
                    trace.wall_time_s, json.dumps(sc.to_dict()), json.dumps(dict(record.versions)),
                    json.dumps(dict(record.machine)), json.dumps(as_stored(_trace_meta(trace))),
                    datetime.now(timezone.utc).isoformat(timespec="seconds"),
                ),
            )
            trial_id = int(cur.lastrowid)
            conn.executemany(
                "INSERT INTO metrics VALUES (?, ?, ?)",
                [(trial_id, name, None if np.isnan(v) else float(v)) for name, v in record.metrics.items()],
            )
            columns = [("samples", n, _blob(a)) for n, a in trace.samples.items()] + [
                ("cycles", n, _blob(a)) for n, a in trace.cycles.items()
            ] + _view_columns(trace) + _people_columns(trace)
            conn.executemany(
                "INSERT INTO trace_columns VALUES (?, ?, ?, ?)", [(trial_id, p, n, b) for p, n, b in columns]
            )
            conn.executemany(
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
        "scans": [scan.geometry() for scan in trace.scans],
        **({"people": list(trace.people.names)} if len(trace.people) else {}),
    }


class Results:
    """A read-only view of a ``results.db`` as pandas DataFrames."""

    def __init__(self, path: FsPath) -> None:
        self.path = path
        self.conn = open_for_reading(path)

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

    def _columns(self, trial_id: int, part: str, decode: Callable[[bytes], np.ndarray] = _array
                 ) -> dict[str, np.ndarray]:
        """The columns of one part of a trial's trace, each BLOB read with ``decode``."""
        rows = self.conn.execute(
            "SELECT name, data FROM trace_columns WHERE trial_id = ? AND part = ?", (trial_id, part)
        ).fetchall()
        return {name: decode(data) for name, data in rows}

    def _views(self, trial_id: int, meta: Mapping[str, Any]) -> tuple[tuple[ScanSeries, ...], LocalPlans]:
        """The scans and local plans of one trial (none for a trial recorded without them)."""
        scans = []
        for geometry in meta.get("scans", []):
            columns = self._columns(trial_id, f"scan:{geometry['name']}", _unpacked)
            scans.append(ScanSeries(geometry["name"], Pose2D(*geometry["mount"]), geometry["angle_min"],
                                    geometry["angle_increment"], geometry["range_min"], geometry["range_max"],
                                    columns["t"], _ranges_read(columns["ranges"])))
        plans = self._columns(trial_id, "local_plans", _unpacked)
        local = (LocalPlans(plans["t"], plans["offsets"].astype(np.int64), plans["poses"].astype(float))
                 if plans else LocalPlans.empty())
        return tuple(scans), local

    def _people(self, trial_id: int, meta: Mapping[str, Any]) -> PeopleTracks:
        """The people of one trial (none for a trial without them, or recorded before lpbench had them)."""
        names = tuple(meta.get("people", ()))
        if not names:
            return PeopleTracks.empty()
        c = self._columns(trial_id, "people", _unpacked)
        return PeopleTracks(names, c["radius"], c["t"], c["xy"].astype(float), c["velocity"].astype(float),
                            c["distance"].astype(float), c["contact"].astype(bool))

    def trace(self, trial_id: int, views: bool = True) -> Trace:
        """The full :class:`Trace` of one trial, as it was recorded; without its scans and local plans
        when not ``views`` (reading them takes longer than the rest)."""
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
        scans, local_plans = self._views(trial_id, meta_d) if views else ((), LocalPlans.empty())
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
            scans=scans,
            local_plans=local_plans,
            people=self._people(trial_id, meta_d),
        )


def open(path: FsPath | str) -> Results:  # noqa: A001 - the store's public entry point reads as results.open
    """Open ``results.db`` (or the folder holding it) for reading."""
    path = FsPath(path)
    if path.is_dir():
        path = path / DB_NAME
    if not path.is_file():
        raise UserError(f"no results at {path}")
    return Results(path)
