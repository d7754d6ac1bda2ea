"""Campaigns on a real Dask cluster: a ``dask scheduler`` and ``dask worker`` processes on localhost, as on a
lab cluster's nodes, driven by ``lpbench run --scheduler``. The cluster stores what the local pool stores
(real pybullet trials). A Dask worker killed in the middle of a trial costs that trial nothing (Dask runs
it again elsewhere) or, once Dask gives up on it, the trial is stored as lost and the run goes on. Trial
processes do not inherit the malloc trimming a Dask nanny sets for its worker. A lost
scheduler, or a worker that cannot run trials, ends the run with one line and exit code 1, storing
nothing for the trials it did not finish; a scheduler that is not there is one line and exit code 2.

:class:`LocalhostCluster` and :func:`stored_trials` also serve ``benchmarks/dask_cluster.py``.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Iterator

import psutil
import pytest
import yaml
from distributed import Client

from .test_stores import (PLUGINS, POLL_S, command, environment, gated_campaign, ok, planned_keys, refused, start,
                          stored_keys, wait_for, write_campaign)
from .test_warm_workers import WALL_CLOCK_CYCLES, WALL_CLOCK_METRICS

DASK = Path(sys.executable).with_name("dask")
"""The ``dask`` command of the interpreter running the tests (its scheduler and workers run lpbench's)."""

STOP_S = 30.0
"""Wall s a cluster process is given to end after SIGTERM before it is killed."""

OWN_GROUP: dict[str, Any] = {"process_group": 0} if sys.version_info >= (3, 11) else {"start_new_session": True}
"""How a cluster process starts: in a process group of its own, to be ended with its children, but (where
Python can) in this session, because the kernel's autogroup scheduling shares a loaded machine's CPUs by
session, and a cluster in sessions of its own would get more of them than the local pool it is compared with."""

WALL_CLOCK_TRIAL_COLUMNS = {"id", "wall_time_s", "created"}
"""Columns of the trials table that differ between two runs of one trial: the row id (the order trials
ended in), the trial's wall time and when it was stored."""

REAL_CAMPAIGN = {
    "name": "dask-cluster",
    "base_seed": 7,
    "trials": 2,
    "scenarios": [{"label": "C", "world": "warehouse", "variant": "static", "task": "restock"},
                  {"label": "C'", "world": "warehouse", "variant": "unmapped", "task": "restock"}],
    "planners": {"dwb": "dwb"},
}
"""Real trials, short ones: DWB on the warehouse's 11 m task, with and without unmapped obstacles."""


class LocalhostCluster:
    """A ``dask scheduler`` on a free port of 127.0.0.1 and ``workers`` ``dask worker`` processes (each
    one single-threaded worker under its nanny, as one node of a lab cluster), logging into ``folder``.
    Entering waits until every worker has joined; leaving ends them all, however the test went."""

    def __init__(self, folder: Path, workers: int = 2, env: dict[str, str] | None = None,
                 worker_args: tuple[str, ...] = ()) -> None:
        self.folder, self.workers, self.worker_args = folder, workers, worker_args
        self.env = env if env is not None else dict(os.environ)
        self.address = ""
        self._procs: list[subprocess.Popen[bytes]] = []

    def __enter__(self) -> LocalhostCluster:
        try:
            scheduler_file = self.folder / "scheduler.json"
            scheduler = self._start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                    "--scheduler-file", str(scheduler_file))
            self.address = self._wait_for_address(scheduler_file, scheduler)
            for i in range(self.workers):
                self._start(f"worker-{i}", "worker", self.address, "--nthreads", "1", "--nworkers", "1",
                            "--no-dashboard", "--name", f"node-{i}", *self.worker_args)
            self._wait_for_workers()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the workers, then the scheduler: SIGTERM to each one's process group (its nanny, worker and
        trial processes), SIGKILL after :data:`STOP_S`."""
        for proc in reversed(self._procs):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in reversed(self._procs):
            try:
                proc.wait(STOP_S)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        self._procs.clear()

    def kill_scheduler(self) -> None:
        """SIGKILL the scheduler (the first process started); the workers stay."""
        scheduler = self._procs.pop(0)
        os.killpg(scheduler.pid, signal.SIGKILL)
        scheduler.wait()

    def trial_processes(self) -> list[psutil.Process]:
        """The lpbench trial processes the cluster's Dask workers have started so far."""
        found = []
        for proc in self._procs:
            with contextlib.suppress(psutil.NoSuchProcess):
                found += [p for p in psutil.Process(proc.pid).children(recursive=True) if _is_trial_process(p)]
        return found

    def log(self) -> str:
        """The last lines of every process's log, for a failing test's message."""
        return "\n".join(f"--- {path.name}\n" + "\n".join(path.read_text(errors="replace").splitlines()[-20:])
                         for path in sorted(self.folder.glob("*.log")))

    def _start(self, name: str, *args: str) -> subprocess.Popen[bytes]:
        with open(self.folder / f"{name}.log", "wb") as log:
            proc = subprocess.Popen([str(DASK), *args], stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    env=self.env, **OWN_GROUP)
        self._procs.append(proc)
        return proc

    def _wait_for_address(self, scheduler_file: Path, scheduler: subprocess.Popen[bytes]) -> str:
        deadline = time.monotonic() + POLL_S
        while True:
            with contextlib.suppress(FileNotFoundError, json.JSONDecodeError):  # not yet written, or half
                return str(json.loads(scheduler_file.read_text())["address"])
            assert scheduler.poll() is None, f"dask scheduler ended ({scheduler.returncode}):\n{self.log()}"
            assert time.monotonic() < deadline, f"no scheduler file after {POLL_S:g} s:\n{self.log()}"
            time.sleep(0.05)

    def _wait_for_workers(self) -> None:
        with Client(self.address, timeout=POLL_S) as client:
            try:
                client.wait_for_workers(self.workers, timeout=POLL_S)
            except TimeoutError as exc:
                raise AssertionError(f"{exc}\n{self.log()}") from None


def _is_trial_process(proc: psutil.Process) -> bool:
    with contextlib.suppress(psutil.Error):
        return "lpbench_core.worker" in proc.cmdline()
    return False


def stored_trials(db: Path) -> dict[str, dict[str, Any]]:
    """Every stored value of every trial in ``db``, by key, less those measured on the wall clock: the
    trials row, metric values, trace columns (the raw bytes of each array) and global plans."""
    trials: dict[str, dict[str, Any]] = {}
    with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as conn:
        conn.row_factory = sqlite3.Row
        for row in conn.execute("SELECT * FROM trials"):
            tid = row["id"]
            trial = {name: row[name] for name in row.keys() if name not in WALL_CLOCK_TRIAL_COLUMNS}
            trial["metrics"] = {name: value for name, value in conn.execute(
                "SELECT name, value FROM metrics WHERE trial_id = ?", (tid,)) if name not in WALL_CLOCK_METRICS}
            trial["trace_columns"] = {(part, name): bytes(data) for part, name, data in conn.execute(
                "SELECT part, name, data FROM trace_columns WHERE trial_id = ?", (tid,))
                if name not in WALL_CLOCK_CYCLES}
            trial["plans"] = [tuple(plan) for plan in conn.execute(
                "SELECT idx, t, reason, poses FROM plans WHERE trial_id = ? ORDER BY idx", (tid,))]
            trials[row["key"]] = trial
    return trials


def real_environment() -> dict[str, str]:
    """The environment of lpbench and Dask processes that run real trials: the installed plugins load."""
    return environment(LPBENCH_DISABLE_PLUGIN_AUTOLOAD="0")


def run(*args: object, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(command("run", *args, "--no-report"), capture_output=True, text=True, env=env)


@pytest.fixture
def real_campaign(tmp_path: Path) -> Path:
    path = tmp_path / "dask-cluster.yaml"
    path.write_text(yaml.safe_dump(REAL_CAMPAIGN, sort_keys=False))
    return path


@pytest.mark.slow
def test_a_cluster_of_two_workers_stores_what_the_local_pool_stores(tmp_path, real_campaign):
    env = real_environment()
    local = run(real_campaign, "--out", tmp_path / "local", "--workers", 2, env=env)
    assert local.returncode == 0, local.stderr
    with LocalhostCluster(tmp_path, env=env) as cluster:
        dask = run(real_campaign, "--out", tmp_path / "dask", "--scheduler", cluster.address, env=env)
        assert dask.returncode == 0, f"{dask.stderr}\n{cluster.log()}"
        assert 1 <= len(cluster.trial_processes()) <= 2  # each Dask worker ran its trials in one trial process
    on_pool, on_cluster = stored_trials(tmp_path / "local/results.db"), stored_trials(tmp_path / "dask/results.db")
    assert set(on_cluster) == planned_keys(real_campaign)
    assert all(t["trace_columns"] and t["metrics"] and t["plans"] for t in on_cluster.values())
    differing = sorted(key for key in on_pool if on_pool[key] != on_cluster[key])
    assert not differing, f"stored differently: {differing}"


def gated_trials(tmp_path: Path) -> tuple[Path, Path]:
    """A campaign of two trials that wait for the returned gate file to exist: on two single-threaded
    workers, one runs on each, and nothing else is on either."""
    gate = tmp_path / "gate"
    waits = {"plugin": "gated", "params": {"gate": str(gate)}}
    path = write_campaign(tmp_path / "gated.yaml", planners={"waits": waits})
    return path, gate


@contextlib.contextmanager
def both_trials_waiting(tmp_path: Path, cluster_env: dict[str, str]) -> Iterator[tuple[LocalhostCluster, Path, Path]]:
    """Run :func:`gated_trials` on a new cluster; inside the block (given the cluster, the campaign and the
    run's ``--out``) a trial waits on each Dask worker, in a trial process of its own; leaving it opens the
    gate, and the run must end with exit code 0."""
    path, gate = gated_trials(tmp_path)
    out = tmp_path / "out"
    with LocalhostCluster(tmp_path, env=cluster_env) as cluster:
        proc = start("run", path, "--out", out, "--scheduler", cluster.address, "--no-report", *PLUGINS)
        try:
            # a trial process exists only once a trial runs, and these two cannot end before the gate opens
            wait_for(lambda: len(cluster.trial_processes()) == 2, "a waiting trial on each worker", proc)
            yield cluster, path, out
            gate.touch()
            assert proc.wait(POLL_S) == 0, f"{proc.stderr.read()}\n{cluster.log()}"
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def run_killing_a_worker(tmp_path: Path, cluster_env: dict[str, str]) -> dict[str, dict[str, Any]]:
    """SIGKILL one Dask worker while :func:`both_trials_waiting`; the trials stored by the run, which must
    have stored every trial once."""
    with both_trials_waiting(tmp_path, cluster_env) as (cluster, path, out):
        victim = cluster.trial_processes()[0].parent()
        assert victim is not None
        victim.kill()
        victim.wait(POLL_S)
    keys = stored_keys(out)
    assert len(keys) == len(set(keys)) and set(keys) == planned_keys(path)
    return stored_trials(out / "results.db")


@pytest.mark.slow
def test_trial_processes_do_not_inherit_the_nannys_malloc_trimming(tmp_path):
    with both_trials_waiting(tmp_path, environment()) as (cluster, _, _):
        for trial_process in cluster.trial_processes():
            dask_worker = trial_process.parent()
            assert dask_worker is not None
            assert dask_worker.environ().get("MALLOC_TRIM_THRESHOLD_") == "65536"  # the nanny's setting
            assert "MALLOC_TRIM_THRESHOLD_" not in trial_process.environ()
            assert trial_process.environ()["OMP_NUM_THREADS"] == "1"  # the nanny's other settings stay


@pytest.mark.slow
def test_a_trial_whose_dask_worker_is_killed_runs_again_on_another(tmp_path):
    trials = run_killing_a_worker(tmp_path, environment())
    assert {t["outcome"] for t in trials.values()} == {"succeeded"}


@pytest.mark.slow
def test_a_trial_dask_gives_up_on_is_stored_as_lost(tmp_path):
    trials = run_killing_a_worker(tmp_path, environment(DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="0"))
    assert sorted(t["outcome"] for t in trials.values()) == ["error", "succeeded"], trials
    (lost,) = (t for t in trials.values() if t["outcome"] == "error")
    assert lost["message"].startswith("dask task failed: KilledWorker: "), lost["message"]


@pytest.mark.slow
def test_a_lost_scheduler_ends_the_run_keeping_what_it_stored(tmp_path):
    path, gate = gated_campaign(tmp_path)
    out = tmp_path / "out"
    with LocalhostCluster(tmp_path, env=environment()) as cluster:
        proc = start("run", path, "--out", out, "--scheduler", cluster.address, "--no-report", *PLUGINS)
        try:
            wait_for(lambda: len(stored_keys(out)) == 2, "the two trials that do not wait", proc)
            cluster.kill_scheduler()
            proc.wait(POLL_S)
            stderr = proc.stderr.read()
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    line = refused(subprocess.CompletedProcess(proc.args, proc.returncode, "", stderr), "the Dask scheduler at "
                   f"{cluster.address} dropped trial A|waits#", "; the trials stored before it are kept", code=1)
    assert "(scheduler-connection-lost)" in line
    assert sorted(stored_keys(out)) == ["A|ok#0", "A|ok#1"]
    gate.touch()
    ok(subprocess.run(command("run", path, "--out", out, "--resume", "--no-report", *PLUGINS), capture_output=True,
                      text=True, env=environment()))
    assert sorted(stored_keys(out)) == sorted(planned_keys(path))


NO_TRIAL_PROCESSES = '''"""Preloaded by a Dask worker whose trial processes cannot start."""
import lpbench_core.workers


def refuse(unset):
    raise OSError("no trial processes on this node")


lpbench_core.workers._spawn = refuse
'''


@pytest.mark.slow
def test_a_worker_that_cannot_run_trials_ends_the_run_storing_none(tmp_path):
    preload = tmp_path / "no_trial_processes.py"
    preload.write_text(NO_TRIAL_PROCESSES)
    path = write_campaign(tmp_path / "fake.yaml")
    with LocalhostCluster(tmp_path, env=environment(), worker_args=("--preload", str(preload))) as cluster:
        done = run(path, "--out", tmp_path / "out", "--scheduler", cluster.address, *PLUGINS, env=environment())
    refused(done, "a Dask worker could not run trial A|ok#", ": OSError: no trial processes on this node", code=1)
    assert stored_keys(tmp_path / "out") == []


@pytest.fixture
def refused_port() -> Iterator[int]:
    """A port of 127.0.0.1 that refuses connections: bound, never listening, for as long as the test runs."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        yield sock.getsockname()[1]


@pytest.mark.parametrize("address, says", [
    ("tcp://127.0.0.1:{port}", "cannot reach the Dask scheduler at tcp://127.0.0.1:{port}: "),
    ("127.0.0.1", "--scheduler '127.0.0.1': missing port number"),
    ("foo://127.0.0.1:{port}", "--scheduler 'foo://127.0.0.1:{port}': unknown address scheme 'foo'"),
])
def test_a_scheduler_that_is_not_there_is_one_line_and_exit_2(tmp_path, refused_port, address, says):
    address, says = address.format(port=refused_port), says.format(port=refused_port)
    path = write_campaign(tmp_path / "fake.yaml")
    env = environment(DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s")
    refused(run(path, "--out", tmp_path / "out", "--scheduler", address, "--plugin", "tests.core.fakes", env=env), says)
    assert stored_keys(tmp_path / "out") == []
