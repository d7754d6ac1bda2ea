"""Opening ``results.db``: its schema, and the checks every connection passes before it is used.

A store is created whole, under a temporary name renamed into place. An existing file is checked (an
SQLite file, every table and column of the schema, ``PRAGMA quick_check``) and refused when it fails,
never altered to fit: a damaged store stays as it was found. A folder that cannot be written is still
read: through an immutable connection, or through a read-only one when the write-ahead log holds trials
not yet copied into the file.
"""

from __future__ import annotations

import functools
import os
import sqlite3
from pathlib import Path
from urllib.parse import quote

from .errors import UserError

DB_NAME = "results.db"
SCHEMA_VERSION = 1
SCHEMA = """
CREATE TABLE info (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE trials (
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
CREATE TABLE metrics (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    value REAL,
    PRIMARY KEY (trial_id, name)
);
CREATE TABLE trace_columns (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    part TEXT NOT NULL,
    name TEXT NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (trial_id, part, name)
);
CREATE TABLE plans (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    idx INTEGER NOT NULL,
    t REAL NOT NULL,
    planning_time_s REAL NOT NULL,
    reason TEXT NOT NULL,
    poses BLOB NOT NULL,
    PRIMARY KEY (trial_id, idx)
);
"""


class StoreWriteError(Exception):
    """The store refused a write (disk full, an I/O error): a fault of the run, not a mistake in its input.
    The transaction was rolled back; what was stored before it is intact."""


def open_for_writing(path: Path) -> sqlite3.Connection:
    """A checked connection to write ``path``, created (with the schema) when there is no such file."""
    if not path.exists():
        _create(path)
    try:
        conn = sqlite3.connect(path, timeout=30.0)
    except sqlite3.Error as exc:
        raise UserError(f"cannot open {path}: {exc}") from None
    try:
        _check(conn, path)
        conn.execute("PRAGMA journal_mode = WAL")
        conn.execute("PRAGMA foreign_keys = ON")
    except BaseException:
        conn.close()
        raise
    return conn


def open_for_reading(path: Path) -> sqlite3.Connection:
    """A read-only, checked connection to ``path``, also when its folder cannot be written."""
    wal = Path(f"{path}-wal")
    writable = os.access(path.parent, os.W_OK)
    mode = "mode=ro" if writable or (wal.exists() and wal.stat().st_size > 0) else "immutable=1"
    try:
        conn = sqlite3.connect(f"file:{quote(str(path))}?{mode}", uri=True)
    except sqlite3.Error as exc:
        raise UserError(f"cannot read {path}: {exc}") from None
    try:
        _check(conn, path)
    except BaseException:
        conn.close()
        raise
    return conn


def _check(conn: sqlite3.Connection, path: Path) -> None:
    """Refuse (:class:`UserError`) a file that is not an lpbench results file, is damaged, or is newer."""
    try:
        problem = _problem(conn)
    except sqlite3.OperationalError as exc:
        raise UserError(f"cannot read {path}: {exc}") from None
    except sqlite3.DatabaseError as exc:
        problem = f"not an lpbench results file ({exc})" if str(exc) == "file is not a database" else f"damaged ({exc})"
    if problem:
        raise UserError(f"{path}: {problem}")


def _problem(conn: sqlite3.Connection) -> str | None:
    """What is wrong with the database behind ``conn``, or ``None``."""
    integrity = conn.execute("PRAGMA quick_check(1)").fetchone()[0]
    if integrity != "ok":  # e.g. "*** in database main ***\nPage 2: btreeInitPage() returns error code 11"
        return f"damaged ({integrity.splitlines()[-1]})"
    tables, expected = _tables(conn), _schema_tables()
    if not tables.keys() & expected.keys():
        return "not an lpbench results file (it has none of the tables of one)"
    for table, columns in expected.items():
        if table not in tables:
            return f"damaged (table {table} is missing)"
        if missing := [c for c in columns if c not in tables[table]]:
            return f"damaged (table {table} lacks column {', '.join(missing)})"
    row = conn.execute("SELECT value FROM info WHERE key = 'schema_version'").fetchone()
    if row is None or not str(row[0]).isdigit():
        return "damaged (no schema version)"
    if int(row[0]) > SCHEMA_VERSION:
        return f"written by a newer lpbench (schema {row[0]}; this one reads schema {SCHEMA_VERSION} and older)"
    return None


def _create(path: Path) -> None:
    """A new store at ``path``: built under a temporary name and renamed into place whole, so that a file
    named ``path`` always was a complete store (the caller holds the writer lock: no other creates it)."""
    new = path.with_name(f".{path.name}.{os.getpid()}.new")
    try:
        conn = sqlite3.connect(new)
        try:  # the schema goes into the file itself (a rollback journal), then the file turns to WAL
            conn.executescript(f"BEGIN; {SCHEMA} INSERT INTO info VALUES ('schema_version', '{SCHEMA_VERSION}');"
                               " COMMIT;")
            conn.execute("PRAGMA journal_mode = WAL")
        finally:
            conn.close()
        os.replace(new, path)
    except (sqlite3.Error, OSError) as exc:
        for suffix in ("", "-wal", "-shm"):
            Path(f"{new}{suffix}").unlink(missing_ok=True)
        raise UserError(f"cannot create {path}: {getattr(exc, 'strerror', None) or exc}") from None


def _tables(conn: sqlite3.Connection) -> dict[str, list[str]]:
    """Every table of the database with its columns."""
    names = [name for (name,) in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
    return {name: [row[1] for row in conn.execute("SELECT * FROM pragma_table_info(?)", (name,))] for name in names}


@functools.cache
def _schema_tables() -> dict[str, list[str]]:
    """Every table of :data:`SCHEMA` with its columns."""
    conn = sqlite3.connect(":memory:")
    try:
        conn.executescript(SCHEMA)
        return _tables(conn)
    finally:
        conn.close()
