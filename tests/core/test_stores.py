"""Stores: one campaign per folder (or single trials), one writer at a time, damaged stores refused and
left as they are, read-only folders read, a full disk, and signals that stop a run --resume completes.

Every store here is a real ``results.db`` written by real ``lpbench`` processes running the in-test
components (``tests.core.fakes``; ``tests.core.gated`` for a trial that runs until the test lets it end).
Full disks are tmpfs mounts and read-only folders read-only bind mounts (as root; a test that cannot
mount is skipped), so SQLite and the file system fail as they do in the field.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import multiprocessing
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Callable, Iterator

import pytest
import yaml

from lpbench_core import results
from lpbench_core.campaign import load_campaign
from lpbench_core.errors import UserError
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.runner import run_trial
from lpbench_core.store_lock import WriterLock
from lpbench_core.store_owner import Claim

from .fakes import FAKE
from .test_runner import scenario

ROOT = Path(__file__).resolve().parents[2]
PLUGINS = ("--plugin", "tests.core.fakes", "--plugin", "tests.core.gated")
TRIAL = ("trial", "--world", "line", "--simulator", "kinematic", "--global-planner", "straight",
         "--planner", "gotogoal", "--plugin", "tests.core.fakes")
POLL_S = 120.0
"""How long a test waits for a running ``lpbench`` to reach a state before it fails."""


def write_campaign(path: Path, *, name: str = "stores", base_seed: int = 5, trials: int = 2,
                   planners: dict | None = None, far: bool = False) -> Path:
    """A campaign of the in-test components: scenario A (and A2 on the far task), planner ``ok``."""
    scenarios = [{"label": "A", "world": "line"}] + ([{"label": "A2", "world": "line", "task": "far"}] if far else [])
    path.write_text(yaml.safe_dump({
        "name": name, "base_seed": base_seed, "trials": trials, "scenarios": scenarios,
        "planners": planners or {"ok": {"plugin": "gotogoal"}},
        "simulator": "kinematic", "global_planner": "straight", "metrics": ["travelled_x"],
    }))
    return path


def gated_campaign(tmp_path: Path) -> tuple[Path, Path]:
    """Two ``ok`` trials that end at once, then two that wait for the returned gate file to exist."""
    gate = tmp_path / "gate"
    planners = {"ok": {"plugin": "gotogoal"}, "waits": {"plugin": "gated", "params": {"gate": str(gate)}}}
    return write_campaign(tmp_path / "gated.yaml", planners=planners), gate


def environment(**extra: str) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
            "LPBENCH_DISABLE_PLUGIN_AUTOLOAD": "1", **extra}


def command(*args: object) -> list[str]:
    return [sys.executable, "-m", "lpbench_core", *map(str, args)]


def lpbench(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(command(*args), capture_output=True, text=True, env=environment())


def start(*args: object, **env: str) -> subprocess.Popen[str]:
    return subprocess.Popen(command(*args), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=environment(**env), start_new_session=True, preexec_fn=default_sigint)


def default_sigint() -> None:
    """In a child: SIGINT as a terminal delivers it, also when the suite itself was started in the
    background by a shell, which leaves SIGINT ignored for all its children (and Python then too)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def refused(proc: subprocess.CompletedProcess[str], *says: str, code: int = 2) -> str:
    """The one error line of a command that ended with ``code`` and no traceback; it says each of ``says``.
    A refusal (2) writes nothing else on stderr; a fault mid-run (1) ends what the run wrote."""
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("lpbench: error: ")]
    assert proc.returncode == code, proc.stderr
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.splitlines()[-1] == lines[0] and (code != 2 or proc.stderr.count("\n") == 1), proc.stderr
    for text in says:
        assert text in lines[0], lines[0]
    return lines[0]


def ok(proc: subprocess.CompletedProcess[str]) -> subprocess.CompletedProcess[str]:
    assert proc.returncode == 0, proc.stderr
    return proc


def stored_keys(folder: Path) -> list[str]:
    """Keys stored so far, read beside a writer that may be running; none before the store exists."""
    db = folder / "results.db"
    if not db.exists():
        return []
    with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as conn:
        return [key for (key,) in conn.execute("SELECT key FROM trials")]


def wait_for(condition: Callable[[], bool], what: str, proc: subprocess.Popen[str]) -> None:
    """Poll ``condition`` until it holds; fail when ``proc`` ends first or it takes over :data:`POLL_S`."""
    deadline = time.monotonic() + POLL_S
    while not condition():
        assert proc.poll() is None, f"lpbench ended ({proc.returncode}) before {what}: {proc.stderr.read()}"
        assert time.monotonic() < deadline, f"no {what} after {POLL_S:g} s"
        time.sleep(0.05)


def planned_keys(campaign: Path) -> set[str]:
    spec = yaml.safe_load(campaign.read_text())
    labels = [s["label"] for s in spec["scenarios"]]
    return {f"{label}|{planner}#{i}" for label in labels for planner in spec["planners"] for i in range(spec["trials"])}


def digest(folder: Path) -> str:
    return hashlib.sha256((folder / "results.db").read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> tuple[Path, Path]:
    """A campaign file and the folder ``lpbench run`` stored its two trials in; tests work on copies."""
    base = tmp_path_factory.mktemp("template")
    path = write_campaign(base / "stores.yaml")
    ok(lpbench("run", path, "--out", base / "out", "--no-report", *PLUGINS))
    return path, base / "out"


@pytest.fixture
def stored(template, tmp_path) -> tuple[Path, Path]:
    """This test's copy of the template: its campaign file and folder."""
    path, folder = template
    shutil.copytree(folder, tmp_path / "out")
    return Path(shutil.copy(path, tmp_path / "stores.yaml")), tmp_path / "out"


@pytest.fixture
def mount(request) -> Iterator[Callable[..., None]]:
    """``mount(*options, target)``: mount as this test, unmounted after it; skipped where not permitted."""
    mounted: list[Path] = []

    def run(*args: object) -> None:
        target = Path(args[-1])
        proc = subprocess.run(["mount", *map(str, args)], capture_output=True, text=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount here: {proc.stderr.strip()}")
        if target not in mounted:
            mounted.append(target)

    yield run
    for target in reversed(mounted):
        subprocess.run(["umount", str(target)], check=True)


@pytest.fixture
def read_only(mount) -> Iterator[Callable[[Path], None]]:
    """Make a folder impossible to write: a read-only bind mount over it (as root), else its mode."""
    shut: list[Path] = []

    def make(folder: Path) -> None:
        if os.geteuid() != 0:
            folder.chmod(0o555)
            shut.append(folder)
            return
        mount("--bind", folder, folder)
        mount("-o", "remount,bind,ro", folder)

    yield make
    for folder in shut:
        folder.chmod(0o755)


@pytest.fixture
def tmpfs(mount, tmp_path) -> Callable[[str], Path]:
    """A tmpfs of the given size (``mount -o size=``), as a folder."""

    def make(size: str) -> Path:
        if os.geteuid() != 0:
            pytest.skip("a small file system needs root to mount")
        target = tmp_path / f"tmpfs-{size}"
        target.mkdir()
        mount("-t", "tmpfs", "-o", f"size={size}", "tmpfs", target)
        return target

    return make


def fill(folder: Path) -> None:
    """Use up every byte left on ``folder``'s file system."""
    fd = os.open(folder / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        with contextlib.suppress(OSError):
            while True:
                os.write(fd, bytes(4096))
    finally:
        os.close(fd)


# One campaign per folder -------------------------------------------------------------------------------


@pytest.mark.parametrize(("change", "flags"), [
    pytest.param({"base_seed": 6}, ["--resume"], id="another base seed, resumed"),
    pytest.param({"base_seed": 6}, [], id="another base seed"),
    pytest.param({"trials": 3}, ["--resume"], id="more trials, resumed"),
    pytest.param({"planners": {"ok": {"plugin": "gotogoal", "params": {"speed": 0.5}}}}, ["--resume"],
                 id="a label reused for other parameters, resumed"),
    pytest.param({"name": "another"}, [], id="another name"),
])
def test_another_campaign_is_refused_naming_the_stored_one(stored, change, flags):
    path, folder = stored
    before = digest(folder)
    write_campaign(path, **change)
    proc = lpbench("run", path, "--out", folder, *flags, *PLUGINS)
    refused(proc, "holds campaign 'stores' (fingerprint ", "--extend")
    assert digest(folder) == before and not (folder / "results.lock").exists()


def test_single_trials_and_a_campaign_never_share_a_folder(stored, tmp_path):
    path, folder = stored
    before = digest(folder)
    refused(lpbench(*TRIAL, "--out", folder), "holds campaign 'stores'", "not single trials")
    assert digest(folder) == before
    trials = tmp_path / "trials"
    for seed in (1, 2):  # a folder of single trials takes any number of them
        ok(lpbench(*TRIAL, "--seed", seed, "--out", trials))
    refused(lpbench(*TRIAL, "--seed", 2, "--out", trials), "already holds this trial")
    before = digest(trials)
    for flags in ([], ["--resume"], ["--extend"]):
        refused(lpbench("run", path, "--out", trials, *flags, *PLUGINS), "holds single trials", "not campaign 'stores'")
    assert digest(trials) == before
    assert sorted(stored_keys(trials)) == ["line/static|gotogoal#seed=1", "line/static|gotogoal#seed=2"]


def test_extend_adds_planners_and_trials_to_the_stored_campaign(stored):
    path, folder = stored
    original = path.read_text()
    write_campaign(path, trials=3)
    ok(lpbench("run", path, "--out", folder, "--extend", "--no-report", *PLUGINS))
    slow = {"plugin": "gotogoal", "params": {"speed": 0.5}}
    write_campaign(path, trials=3, planners={"ok": {"plugin": "gotogoal"}, "slow": slow})
    ran = ok(lpbench("run", path, "--out", folder, "--extend", "--no-report", *PLUGINS))
    assert "3 trials run (0 did not succeed), 3 already stored, 6 in the campaign" in ran.stderr
    keys = stored_keys(folder)
    assert len(keys) == len(set(keys)) and set(keys) == planned_keys(path)
    assert "0 trials run" in ok(lpbench("run", path, "--out", folder, "--resume", "--no-report", *PLUGINS)).stderr
    path.write_text(original)  # the folder now holds the extended campaign, not the one it began with
    refused(lpbench("run", path, "--out", folder, "--resume", *PLUGINS), "holds campaign 'stores'")


@pytest.mark.parametrize(("change", "says"), [
    pytest.param({"name": "another"}, "not campaign 'another'", id="another name"),
    pytest.param({"base_seed": 6, "trials": 3}, "holds trial 'A|ok#0' as it ran", id="more trials, other seeds"),
    pytest.param({"trials": 1}, "holds trial 'A|ok#1', which campaign 'stores' no longer plans", id="fewer trials"),
    pytest.param({"planners": {"ok": {"plugin": "gotogoal", "params": {"speed": 0.5}}}}, "now plans it otherwise",
                 id="other parameters"),
])
def test_extend_refuses_what_does_not_extend_the_stored_campaign(stored, change, says):
    path, folder = stored
    before = digest(folder)
    write_campaign(path, **change)
    refused(lpbench("run", path, "--out", folder, "--extend", *PLUGINS), says)
    assert digest(folder) == before


def test_a_store_written_before_owners_were_recorded_is_known_by_its_trials(stored):
    path, folder = stored
    with contextlib.closing(sqlite3.connect(folder / "results.db")) as conn, conn:
        conn.execute("DELETE FROM info WHERE key = 'owner'")
    before = digest(folder)
    write_campaign(path, base_seed=6)
    refused(lpbench("run", path, "--out", folder, "--resume", *PLUGINS), "holds trial 'A|ok#", "otherwise")
    assert digest(folder) == before
    write_campaign(path, trials=3)  # the same campaign, grown: its stored trials are its own
    ok(lpbench("run", path, "--out", folder, "--resume", "--no-report", *PLUGINS))
    assert set(stored_keys(folder)) == planned_keys(path)
    with results.open(folder) as store:
        assert store.info()["owner"]["name"] == "stores"


def test_a_store_fingerprinted_with_the_defaults_in_it_resumes_and_takes_the_fingerprint_without(stored):
    path, folder = stored
    claim = Claim.of_campaign(load_campaign(path, Registry.load([FAKE], autoload=False)))
    with contextlib.closing(sqlite3.connect(folder / "results.db")) as conn, conn:
        conn.execute("PRAGMA foreign_keys = ON")
        conn.execute("UPDATE info SET value = ? WHERE key = 'owner'",
                     (json.dumps({"kind": "campaign", "name": "stores", "fingerprint": claim.full_fingerprint}),))
        conn.execute("DELETE FROM trials WHERE key = 'A|ok#1'")  # as a run cut short leaves it
    resumed = ok(lpbench("run", path, "--out", folder, "--resume", "--no-report", *PLUGINS))
    assert "1 trials run (0 did not succeed), 1 already stored" in resumed.stderr
    with results.open(folder) as store:
        assert store.info()["owner"]["fingerprint"] == claim.owner.fingerprint
        assert sorted(store.trials.key) == ["A|ok#0", "A|ok#1"]


def test_a_component_default_changed_since_the_trials_ran_refuses_the_resume_and_one_added_since_does_not(stored):
    path, folder = stored

    def ran_with(change: Callable[[dict], None]) -> None:
        """Rewrite every stored trial's record of its global planner's parameters, as another lpbench ran it."""
        with contextlib.closing(sqlite3.connect(folder / "results.db")) as conn, conn:
            for key, text in conn.execute("SELECT key, meta FROM trials").fetchall():
                meta = json.loads(text)
                change(meta["params"]["global_planner"])
                conn.execute("UPDATE trials SET meta = ? WHERE key = ?", (json.dumps(meta), key))

    ran_with(lambda params: params.pop("fail_replans_near"))  # before the planner had the parameter
    with contextlib.closing(sqlite3.connect(folder / "results.db")) as conn, conn:
        conn.execute("PRAGMA foreign_keys = ON")
        conn.execute("DELETE FROM trials WHERE key = 'A|ok#1'")
    resumed = ok(lpbench("run", path, "--out", folder, "--resume", "--no-report", *PLUGINS))
    assert "1 trials run (0 did not succeed), 1 already stored" in resumed.stderr
    ran_with(lambda params: params.update(fail_replans_near=2.0))  # when 2.0 was its default
    refused(lpbench("run", path, "--out", folder, "--resume", "--no-report", *PLUGINS),
            "holds trial 'A|ok#0' as it ran, and campaign 'stores' would now run it otherwise "
            "(params.global_planner.fail_replans_near: 2.0 as it ran, 0.0 now); choose another --out")
    assert sorted(stored_keys(folder)) == ["A|ok#0", "A|ok#1"]  # nothing stored is lost


# One writer at a time ----------------------------------------------------------------------------------


def test_a_second_writer_is_refused_at_once_naming_the_first(tmp_path):
    path, gate = gated_campaign(tmp_path)
    out = tmp_path / "out"
    first = start("run", path, "--out", out, "--workers", 2, "--no-report", *PLUGINS)
    try:
        wait_for(lambda: len(stored_keys(out)) == 2, "the two trials that do not wait", first)
        holder = f"is being written by pid {first.pid} on {socket.gethostname()}"
        refused(lpbench("run", path, "--out", out, "--resume", *PLUGINS), holder, f"(python -m lpbench_core run {path}")
        refused(lpbench(*TRIAL, "--out", out), holder)
        ok(lpbench("show", out))  # reading needs no lock
        gate.touch()
        assert first.wait(POLL_S) == 0, first.stderr.read()
    finally:
        first.kill()
    keys = stored_keys(out)
    assert len(keys) == len(set(keys)) and set(keys) == planned_keys(path)
    assert not (out / "results.lock").exists()


def test_a_held_lock_is_refused_and_a_released_one_taken(tmp_path):
    lock_path = tmp_path / "results.lock"
    first = WriterLock(lock_path)
    first.acquire()
    with pytest.raises(UserError, match=f"being written by pid {os.getpid()} on "):
        WriterLock(lock_path).acquire()
    with ResultsStore(tmp_path / "store") as store:  # another folder, another lock
        with pytest.raises(UserError, match="is being written by pid"):
            ResultsStore(store.path.parent)
    first.release()
    assert not lock_path.exists()
    again = WriterLock(lock_path)
    again.acquire()
    again.release()


def dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


@pytest.mark.parametrize("left_by", ["a process that ended", "a live process that is not lpbench", "garbage"])
def test_a_lock_file_left_behind_is_taken(tmp_path, left_by):
    """A lock file whose holder is gone: the lock is the kernel's flock, not the pid in the file, so a
    pid that ended, or that a live process reuses, never stands in the way."""
    folder = tmp_path / "out"
    folder.mkdir()
    sleeper = subprocess.Popen(["sleep", "600"])
    try:
        pid = {"a process that ended": dead_pid(), "a live process that is not lpbench": sleeper.pid}.get(left_by)
        record = json.dumps({"pid": pid, "host": socket.gethostname(), "command": "lpbench run", "since": "then"})
        (folder / "results.lock").write_text(record if pid else "\x00garbage")
        with ResultsStore(folder) as store:
            assert json.loads((folder / "results.lock").read_text())["pid"] == os.getpid()
            assert store.keys() == set()
        assert not (folder / "results.lock").exists()
    finally:
        sleeper.kill()
        sleeper.wait()


def hold_then_fork(lock_path: Path, forked: Connection) -> None:
    """Take the lock, fork a child that lives on, and end without releasing (as ``kill -9`` would)."""
    WriterLock(lock_path).acquire()
    child = multiprocessing.get_context("fork").Process(target=time.sleep, args=(600,))
    child.start()
    forked.send(child.pid)
    os._exit(0)


def test_a_process_forked_by_the_writer_does_not_keep_its_lock(tmp_path):
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    writer = context.Process(target=hold_then_fork, args=(tmp_path / "results.lock", sender))
    writer.start()
    assert receiver.poll(POLL_S)
    child = receiver.recv()
    writer.join()
    try:
        os.kill(child, 0)  # alive, with a copy of the writer's descriptors
        lock = WriterLock(tmp_path / "results.lock")
        lock.acquire()
        lock.release()
    finally:
        os.kill(child, signal.SIGKILL)


# Damaged stores ---------------------------------------------------------------------------------------


def drop_table(db: Path) -> None:
    with contextlib.closing(sqlite3.connect(db)) as conn, conn:
        conn.execute("DROP TABLE metrics")


def drop_column(db: Path) -> None:
    with contextlib.closing(sqlite3.connect(db)) as conn, conn:
        conn.execute("ALTER TABLE trials DROP COLUMN seed")


def overwrite_page(index: Callable[[int], int]) -> Callable[[Path], None]:
    def damage(db: Path) -> None:
        pages = db.stat().st_size // 4096
        with db.open("r+b") as f:
            f.seek(index(pages) * 4096)
            f.write(bytes(range(256)) * 16)
    return damage


def truncate(db: Path) -> None:
    os.truncate(db, db.stat().st_size // 2)


def not_a_database(db: Path) -> None:
    db.write_text("trial,outcome\nA|ok#0,succeeded\n")


def empty_file(db: Path) -> None:
    db.write_bytes(b"")


def another_database(db: Path) -> None:
    db.unlink()
    with contextlib.closing(sqlite3.connect(db)) as conn, conn:
        conn.execute("CREATE TABLE trials (x)")


DAMAGES = {
    "a table dropped": (drop_table, "damaged (table metrics is missing)"),
    "a column dropped": (drop_column, "damaged (table trials lacks column seed)"),
    "the second page overwritten": (overwrite_page(lambda pages: 1), "damaged ("),
    "a middle page overwritten": (overwrite_page(lambda pages: pages // 2), "damaged ("),
    "cut in half": (truncate, "damaged ("),
    "not a database": (not_a_database, "not an lpbench results file (file is not a database)"),
    "an empty file": (empty_file, "not an lpbench results file"),
    "another database": (another_database, "damaged (table info is missing)"),
}


@pytest.mark.parametrize("damage", DAMAGES)
def test_a_damaged_store_is_refused_for_reading_and_writing_and_left_as_it_is(stored, damage):
    _, folder = stored
    make, says = DAMAGES[damage]
    make(folder / "results.db")
    before = digest(folder)
    with pytest.raises(UserError, match=r"results\.db: ") as reading:
        results.open(folder)
    with pytest.raises(UserError, match=r"results\.db: ") as writing:
        ResultsStore(folder)
    for error in (reading, writing):
        assert says in str(error.value) and "\n" not in str(error.value)
    assert digest(folder) == before and not (folder / "results.lock").exists()


@pytest.mark.parametrize("damage", ["a table dropped", "the second page overwritten", "not a database"])
def test_show_report_and_resume_refuse_a_damaged_store_in_one_line(stored, damage):
    path, folder = stored
    make, says = DAMAGES[damage]
    make(folder / "results.db")
    before = digest(folder)
    for args in (("show", folder), ("report", folder), ("run", path, "--out", folder, "--resume", *PLUGINS)):
        refused(lpbench(*args), says)
    assert digest(folder) == before
    assert not (folder / "report.html").exists()
    if damage == "a table dropped":  # never "repaired" by creating it anew
        with contextlib.closing(sqlite3.connect(folder / "results.db")) as conn:
            assert conn.execute("SELECT count(*) FROM sqlite_master WHERE name = 'metrics'").fetchone() == (0,)


# Read-only folders ------------------------------------------------------------------------------------


def unflushed_store(folder: Path) -> int:
    """A store whose trials are all still in its write-ahead log, as a killed writer leaves it: a copy
    of the files taken while the writer has them open. Returns how many trials it holds."""
    registry = Registry.load([FAKE], autoload=False)
    trial = run_trial(scenario(), registry)
    live = folder.parent / "live"
    with ResultsStore(live) as store:
        for index in range(3):
            store.add(TrialRecord(f"A|ok#{index}", "stores", "A|ok", index, trial.scenario, trial.trace, trial.metrics))
        folder.mkdir()
        for name in ("results.db", "results.db-wal", "results.db-shm"):
            shutil.copy(live / name, folder / name)
    assert (folder / "results.db-wal").stat().st_size > 0
    return 3


@pytest.mark.parametrize("left", ["closed", "with trials in its write-ahead log"])
def test_a_read_only_folder_is_read_and_never_written(stored, tmp_path, read_only, left):
    path, folder = stored
    if left == "closed":
        for name in ("results.db-wal", "results.db-shm"):
            (folder / name).unlink(missing_ok=True)
        count = 2
    else:
        folder = tmp_path / "unflushed"
        count = unflushed_store(folder)
    read_only(folder)
    with results.open(folder) as store:
        assert len(store.trials) == count and len(store.metrics_wide()) == count
    ok(lpbench("show", folder))
    ok(lpbench("report", folder, "--out", tmp_path / "elsewhere" / "report.html"))
    assert (tmp_path / "elsewhere" / "report.html").stat().st_size > 0
    refused(lpbench("report", folder), f"cannot write {folder / 'trials'}/")  # the first trial's page
    refused(lpbench("run", path, "--out", folder, "--resume", *PLUGINS), f"cannot write {folder / 'results.lock'}")
    refused(lpbench(*TRIAL, "--out", folder / "sub"), f"cannot create {folder / 'sub'}")
    files = ["results.db"] if left == "closed" else ["results.db", "results.db-shm", "results.db-wal"]
    assert sorted(os.listdir(folder)) == files


def test_an_output_that_cannot_be_a_folder_is_refused(stored, tmp_path):
    path, _ = stored
    (tmp_path / "a file").write_text("not a folder")
    refused(lpbench("run", path, "--out", tmp_path / "a file", *PLUGINS), "cannot create")
    refused(lpbench("run", path, "--out", tmp_path / "a file" / "out", *PLUGINS), "cannot create")
    assert (tmp_path / "a file").read_text() == "not a folder"


# A full disk ------------------------------------------------------------------------------------------


def test_a_full_disk_refuses_the_run_before_it_starts(stored, tmpfs):
    path, _ = stored
    disk = tmpfs("64k")
    fill(disk)
    refused(lpbench("run", path, "--out", disk / "out", *PLUGINS), "No space left on device")
    refused(lpbench(*TRIAL, "--out", disk / "trials"), "No space left on device")
    assert not any(disk.glob("*/*")), list(disk.glob("*/*"))  # no store, no lock: nothing to clean up


def test_a_disk_that_fills_mid_run_keeps_the_stored_trials_and_resume_completes_the_run(tmp_path, tmpfs, mount):
    path = write_campaign(tmp_path / "big.yaml", trials=6, far=True)
    disk = tmpfs("600k")
    out = disk / "out"
    proc = lpbench("run", path, "--out", out, "--workers", 2, "--no-report", *PLUGINS)
    refused(proc, "cannot store trial ", "database or disk is full", "the trials stored before it are kept", code=1)
    with results.open(out) as store:
        kept = set(store.trials["key"])
        assert len(store.metrics_wide()) == len(kept)
    assert 1 <= len(kept) < len(planned_keys(path))
    assert not (out / "results.lock").exists()
    mount("-o", "remount,size=50m", disk)
    ok(lpbench("run", path, "--out", out, "--resume", "--no-report", *PLUGINS))
    keys = stored_keys(out)
    assert len(keys) == len(set(keys)) and set(keys) == planned_keys(path) and kept <= set(keys)


def test_a_report_that_cannot_be_written_leaves_the_old_one_or_none(stored, tmpfs, read_only, tmp_path):
    _, folder = stored
    disk = tmpfs("256k")
    (disk / "old.html").write_text("the report there was")
    fill(disk)
    for name in ("old.html", "new.html"):  # the trials' pages are written first, beside the report
        refused(lpbench("report", folder, "--out", disk / name), f"cannot write {disk / 'trials'}/",
                "No space left on device")
    assert sorted(os.listdir(disk)) == ["filler", "old.html"]
    assert (disk / "old.html").read_text() == "the report there was"
    shut = tmp_path / "shut"
    shut.mkdir()
    read_only(shut)
    refused(lpbench("report", folder, "--out", shut / "report.html"), f"cannot write {shut / 'trials'}/")
    assert os.listdir(shut) == []


# Signals ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("sent", "code", "says"), [pytest.param(signal.SIGTERM, 143, "terminated", id="SIGTERM"),
                                                      pytest.param(signal.SIGINT, 130, "interrupted", id="SIGINT")])
def test_a_signal_stops_the_run_and_resume_completes_it(tmp_path, sent, code, says):
    path, gate = gated_campaign(tmp_path)
    out, scratch = tmp_path / "out", tmp_path / "scratch"
    scratch.mkdir()
    proc = start("run", path, "--out", out, "--workers", 2, "--no-report", *PLUGINS, TMPDIR=str(scratch))
    try:
        wait_for(lambda: len(stored_keys(out)) == 2, "the two trials that do not wait", proc)
        proc.send_signal(sent)  # the run's process alone, not its trial processes
        assert proc.wait(POLL_S) == code
    finally:
        proc.kill()
    stderr = proc.stderr.read()
    assert f"lpbench: {says}; stored trials are kept" in stderr and "Traceback" not in stderr, stderr
    with pytest.raises(ProcessLookupError):  # its trial processes are gone with it
        os.killpg(proc.pid, 0)
    assert os.listdir(scratch) == [] and not (out / "results.lock").exists()
    assert sorted(stored_keys(out)) == ["A|ok#0", "A|ok#1"]
    gate.touch()
    ran = ok(lpbench("run", path, "--out", out, "--resume", "--no-report", *PLUGINS))
    assert "2 trials run (0 did not succeed), 2 already stored, 4 in the campaign" in ran.stderr
    keys = stored_keys(out)
    assert len(keys) == len(set(keys)) and set(keys) == planned_keys(path)
