"""Long-lived trial processes: reused trial after trial, replaced after a trial that hangs or kills its
process, killed on close and on Ctrl-C. Real processes throughout; the fakes' ``pid`` mode records which
process ran a trial."""

from __future__ import annotations

import _thread
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from lpbench_core import results
from lpbench_core.campaign import PlannedTrial, parse_campaign
from lpbench_core.executor import LocalExecutor, run_campaign
from lpbench_core.results import ResultsStore
from lpbench_core.runner import TrialResult
from lpbench_core.worker import TrialJob, registry_for
from lpbench_core.workers import Lost, WorkerPool

from .test_campaigns import FAKES, GENEROUS_LIMIT_S, HANG_LIMIT_S, importable_fakes, spec  # noqa: F401 - an autouse fixture
from .test_stores import default_sigint


@pytest.fixture(scope="module")
def registry():
    return registry_for((FAKES,))


def trials_of(registry, modes: tuple[str, ...], trials: int = 1) -> dict[tuple[str, str, int], PlannedTrial]:
    """The fake campaign's trials by (scenario label, mode, trial index)."""
    campaign = parse_campaign(spec(trials=trials, modes=modes), registry)
    return {(t.scenario_label, t.scenario.local_planner.name, t.trial_index): t for t in campaign.trials}


def job(trial: PlannedTrial, plugin_modules: tuple[str, ...] = (FAKES,)) -> tuple[PlannedTrial, TrialJob]:
    return trial, TrialJob(trial.scenario, plugin_modules)


def in_order(executor: LocalExecutor, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
             ) -> list[TrialResult | Lost]:
    """Each job's result on ``executor``, in the order of ``jobs``."""
    done = {planned.key: outcome for planned, outcome in executor.results(jobs, limit_s)}
    return [done[planned.key] for planned, _ in jobs]


def run_in_order(jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float, workers: int = 1
                 ) -> list[TrialResult | Lost]:
    """Each job's result, in the order of ``jobs``, on a new executor (one worker runs them in turn)."""
    executor = LocalExecutor(workers)
    try:
        return in_order(executor, jobs, limit_s)
    finally:
        executor.close()


def pid_of(result: TrialResult | Lost) -> int:
    """The process that ran a successful ``pid``-mode trial."""
    assert isinstance(result, TrialResult) and result.trace.succeeded, result
    (pid,) = set(result.trace.cycles["planner.pid"])
    return int(pid)


def worker_children(parent: int) -> set[int]:
    """The trial processes that ``parent`` started and that are still running."""
    found = set()
    for entry in Path("/proc").iterdir():
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes()
        except (OSError, ValueError):
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent and b"lpbench_core.worker" in cmdline:
            found.add(int(entry.name))
    return found


def alive(pid: int) -> bool:
    """Whether a thread of the process ``pid`` still runs. A zombie, dead but not reaped, does not; but a
    killed process's main thread is a zombie before its other threads have ended, and only once they
    have can its parent reap it."""
    try:
        tasks = list(Path(f"/proc/{pid}/task").iterdir())
    except OSError:  # reaped
        return False
    return any(state not in ("Z", "X", None) for state in map(thread_state, tasks))


def thread_state(task: Path) -> str | None:
    """The state letter of a thread's ``/proc`` entry (``None`` when the thread has just ended)."""
    try:
        return (task / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def wait_for_workers(parent: int, count: int) -> set[int]:
    """The trial processes of ``parent`` once there are ``count`` of them."""
    deadline = time.monotonic() + GENEROUS_LIMIT_S
    while len(found := worker_children(parent)) < count:
        assert time.monotonic() < deadline, f"{parent} started {len(found)} trial processes, not {count}"
        time.sleep(0.05)
    return found


def test_one_worker_runs_every_trial_in_one_process(registry):
    jobs = [job(t) for t in trials_of(registry, ("pid",), trials=3).values()]
    pids = {pid_of(r) for r in run_in_order(jobs, GENEROUS_LIMIT_S)}
    assert len(pids) == 1 and os.getpid() not in pids


def test_two_workers_share_the_trials_between_two_processes(registry):
    jobs = [job(t) for t in trials_of(registry, ("pid",), trials=3).values()]
    pids = [pid_of(r) for r in run_in_order(jobs, GENEROUS_LIMIT_S, workers=2)]
    assert len(set(pids)) <= 2 and max(pids.count(p) for p in pids) >= 3


def test_a_pools_trial_processes_start_without_the_variables_it_unsets(registry, monkeypatch):
    monkeypatch.setenv("LPBENCH_TEST_UNSET", "1")
    monkeypatch.setenv("LPBENCH_TEST_KEPT", "1")
    trial = next(iter(trials_of(registry, ("pid",)).values()))
    pool = WorkerPool(unset=("LPBENCH_TEST_UNSET",))
    try:
        pid = pid_of(pool.run(job(trial)[1], GENEROUS_LIMIT_S))
        environ = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    finally:
        pool.close()
    assert b"LPBENCH_TEST_KEPT=1" in environ
    assert not any(entry.startswith(b"LPBENCH_TEST_UNSET=") for entry in environ)


def test_a_hanging_trial_is_cut_off_and_its_worker_replaced(registry):
    t = trials_of(registry, ("pid", "hang"), trials=2)
    executor = LocalExecutor(1)
    try:  # only the hanging trial runs under the short limit
        (before,) = in_order(executor, [job(t["A", "pid", 0])], GENEROUS_LIMIT_S)
        (hung,) = in_order(executor, [job(t["A", "hang", 0])], HANG_LIMIT_S)
        after, last = in_order(executor, [job(t["A", "pid", 1]), job(t["A2", "pid", 0])], GENEROUS_LIMIT_S)
    finally:
        executor.close()
    assert isinstance(hung, Lost)
    assert hung.reason == f"trial exceeded the wall-clock limit of {HANG_LIMIT_S:g} s and was killed"
    assert pid_of(before) != pid_of(after) == pid_of(last)


def test_a_trial_that_kills_its_process_is_an_error_and_later_trials_go_on(tmp_path, registry):
    campaign = parse_campaign(spec(trials=1, modes=("pid", "exit", "sigkill")), registry)
    executor = LocalExecutor(1)
    with ResultsStore(tmp_path) as store:
        try:
            run = run_campaign(campaign, registry, store, executor, limit_s=GENEROUS_LIMIT_S, plugin_modules=(FAKES,))
        finally:
            executor.close()
    assert (run.ran, run.failed) == (6, 4)
    with results.open(tmp_path) as stored:
        trials = stored.trials
        pids = {int(stored.trace(int(i)).cycles["planner.pid"][0]) for i in trials.index[trials.planner == "pid"]}
    by_mode = trials.groupby("planner")
    died = "trial process died (exit code 3): fake planner: exiting the process"
    assert set(by_mode.get_group("exit").message) == {died}
    assert set(by_mode.get_group("sigkill").message) == {"trial process died (exit code -9): no output"}
    assert set(by_mode.get_group("pid").outcome) == {"succeeded"} and len(pids) == 2
    assert set(trials.outcome[trials.planner != "pid"]) == {"error"}


def test_a_worker_killed_between_trials_costs_no_trial(registry):
    t = trials_of(registry, ("pid",), trials=2)
    executor = LocalExecutor(1)
    try:
        ((_, first),) = executor.results([job(t["A", "pid", 0])], GENEROUS_LIMIT_S)
        os.kill(pid_of(first), signal.SIGKILL)
        while alive(pid_of(first)):
            time.sleep(0.05)
        ((_, second),) = executor.results([job(t["A", "pid", 1])], GENEROUS_LIMIT_S)
    finally:
        executor.close()
    assert pid_of(second) != pid_of(first)


def test_a_job_that_raises_costs_its_trial_not_the_worker(registry):
    t = trials_of(registry, ("pid",), trials=2)
    first, broken, second = run_in_order(
        [job(t["A", "pid", 0]), job(t["A2", "pid", 0], ("tests.core.no_such_plugin",)), job(t["A", "pid", 1])],
        GENEROUS_LIMIT_S)
    assert isinstance(broken, Lost)
    assert broken.reason == "trial raised ModuleNotFoundError: No module named 'tests.core.no_such_plugin'"
    assert pid_of(first) == pid_of(second)


def test_close_kills_every_worker_even_one_running_a_trial(registry):
    t = trials_of(registry, ("pid", "hang"))
    executor = LocalExecutor(2)
    running = executor.results([job(t["A", "pid", 0]), job(t["A", "hang", 0])], GENEROUS_LIMIT_S)
    try:
        planned, outcome = next(running)
        assert planned.scenario.local_planner.name == "pid"
        workers = wait_for_workers(os.getpid(), 2)
    finally:
        executor.close()
    assert pid_of(outcome) in workers
    assert not [pid for pid in workers if alive(pid)]


def start_hanging_run(tmp_path: Path) -> tuple[subprocess.Popen[bytes], set[int]]:
    """``lpbench run`` of two hanging trials on two workers, and its workers once both run."""
    path = tmp_path / "hang.yaml"
    path.write_text(yaml.safe_dump(spec(trials=1, modes=("hang",))))
    command = [sys.executable, "-m", "lpbench_core", "run", str(path), "--out", str(tmp_path / "out"),
               "--workers", "2", "--plugin", FAKES]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=default_sigint)
    try:
        return proc, wait_for_workers(proc.pid, 2)
    except BaseException:
        os.killpg(proc.pid, signal.SIGKILL)
        raise


def test_a_ctrl_c_noted_while_the_main_thread_waits_still_stops_the_results(registry):
    """A SIGINT that lands just before the main thread starts waiting for a trial is noted by Python's C
    handler without interrupting the wait; ``_thread.interrupt_main`` notes one in just that way. The
    results must still stop at once, not when the hanging trial ends (here: when the watchdog closes the
    executor after the generous limit)."""
    jobs = [job(t) for t in trials_of(registry, ("hang",)).values()]
    executor = LocalExecutor(1)
    watchdog = threading.Timer(20.0, executor.close)
    interrupted: list[float] = []

    def interrupt() -> None:
        wait_for_workers(os.getpid(), 1)
        time.sleep(0.5)  # the main thread is waiting for the trial by now
        interrupted.append(time.monotonic())
        _thread.interrupt_main()

    helper = threading.Thread(target=interrupt, daemon=True)
    try:
        watchdog.start()
        helper.start()
        with pytest.raises(KeyboardInterrupt):
            for _ in executor.results(jobs, GENEROUS_LIMIT_S):
                pass
        stopped = time.monotonic()
    finally:
        watchdog.cancel()
        executor.close()
    assert stopped - interrupted[0] < 10.0


@pytest.mark.parametrize("to_group", [True, False], ids=["ctrl-c", "parent-alone"])
def test_sigint_leaves_no_trial_process_behind(tmp_path, to_group):
    proc, workers = start_hanging_run(tmp_path)
    try:
        if to_group:  # as Ctrl-C in a terminal: the workers get it too
            os.killpg(proc.pid, signal.SIGINT)
        else:  # the parent must end its workers itself
            proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=GENEROUS_LIMIT_S)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err
    assert not [pid for pid in workers if alive(pid)]


def test_workers_end_with_a_run_killed_by_sigkill(tmp_path):
    proc, workers = start_hanging_run(tmp_path)
    proc.kill()  # the parent alone, which cannot clean up: its workers see it gone
    proc.wait()
    deadline = time.monotonic() + GENEROUS_LIMIT_S
    try:
        while any(alive(pid) for pid in workers):
            assert time.monotonic() < deadline, "trial processes outlived their run"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
