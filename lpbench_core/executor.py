"""Running a campaign's trials: each in its own process with a wall-clock limit, on local workers or a
Dask cluster, behind one interface. Results are stored by the calling process alone, one transaction per
trial, as each trial ends; trials already stored are skipped (resume).
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Protocol

from .campaign import Campaign, PlannedTrial
from .errors import UserError
from .registry import Registry
from .results import ResultsStore, TrialRecord
from .runner import TrialResult, lost_trial, run_trial
from .worker import TrialJob

DEFAULT_TRIAL_LIMIT_S = 900.0

ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""Thread-pool settings of the numeric libraries that a trial process gets as 1 unless the user set them:
a campaign runs one trial per core already, and library threads competing for those cores spin and slow
every trial down (the quick campaign's speed-up from 1 to 2 workers went from 1.7-1.9x to 1.9-2.0x)."""


@dataclass(frozen=True)
class Lost:
    """A trial whose process did not deliver a result: why, and after how long (wall s)."""

    reason: str
    wall_time_s: float


def run_isolated(job: TrialJob, limit_s: float, on_start: Callable[[subprocess.Popen[bytes]], None] | None = None
                 ) -> TrialResult | Lost:
    """Run ``job`` in a fresh ``python -m lpbench_core.worker`` process, killed after ``limit_s`` wall seconds."""
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="lpbench-trial-") as tmp:
        out = Path(tmp) / "result.pickle"
        env = {**{name: "1" for name in ONE_THREAD}, **os.environ}
        proc = subprocess.Popen([sys.executable, "-m", "lpbench_core.worker", str(out)], stdin=subprocess.PIPE,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
        if on_start:
            on_start(proc)
        try:
            _, err = proc.communicate(pickle.dumps(job), timeout=limit_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            return Lost(f"trial exceeded the wall-clock limit of {limit_s:g} s and was killed",
                        time.perf_counter() - started)
        elapsed = time.perf_counter() - started
        if proc.returncode != 0 or not out.exists():
            lines = [ln for ln in err.decode(errors="replace").strip().splitlines() if ln.strip()]
            last = lines[-1] if lines else "no output"
            return Lost(f"trial process died (exit code {proc.returncode}): {last}", elapsed)
        with out.open("rb") as f:
            return pickle.load(f)


class Executor(Protocol):
    """Runs jobs and yields each job's result as it completes, in any order."""

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult | Lost]]: ...

    def close(self) -> None: ...


class InProcessExecutor:
    """Trials one after another in this process, without isolation: for debugging and for API users who
    want a trial's exceptions in their own debugger."""

    def __init__(self, registry: Registry) -> None:
        self.registry = registry

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult | Lost]]:
        for planned, job in jobs:
            yield planned, run_trial(job.scenario, self.registry)

    def close(self) -> None:
        pass


class LocalExecutor:
    """``workers`` trial processes at a time on this machine."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._live: set[subprocess.Popen[bytes]] = set()
        self._lock = threading.Lock()
        self._pool = ThreadPoolExecutor(self.workers, thread_name_prefix="lpbench-trial")

    def _track(self, proc: subprocess.Popen[bytes]) -> None:
        with self._lock:
            self._live.add(proc)

    def _run(self, job: TrialJob, limit_s: float) -> TrialResult | Lost:
        return run_isolated(job, limit_s, self._track)

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult | Lost]]:
        futures: dict[Future[TrialResult | Lost], PlannedTrial] = {
            self._pool.submit(self._run, job, limit_s): planned for planned, job in jobs
        }
        for future in as_completed(futures):
            yield futures[future], future.result()

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
        with self._lock:
            for proc in self._live:
                if proc.poll() is None:
                    proc.kill()


class DaskExecutor:
    """Trials as tasks on a Dask distributed cluster: an existing scheduler, or a LocalCluster of
    ``local_workers`` single-threaded worker processes. Each task still runs its trial in a child process."""

    def __init__(self, scheduler: str | None = None, local_workers: int | None = None) -> None:
        from distributed import Client, LocalCluster

        self._cluster = None
        if scheduler:
            try:
                self.client = Client(scheduler, timeout="10s")
            except OSError as exc:
                raise UserError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        else:
            self._cluster = LocalCluster(n_workers=local_workers or os.cpu_count() or 1, threads_per_worker=1,
                                         processes=True, dashboard_address=None)
            self.client = Client(self._cluster)

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult | Lost]]:
        from distributed import as_completed as dask_completed

        futures = {self.client.submit(run_isolated, job, limit_s, key=f"lpbench-{planned.key}-{time.time_ns()}",
                                      pure=False): planned for planned, job in jobs}
        for future in dask_completed(futures):
            planned = futures[future]
            try:
                yield planned, future.result()
            except Exception as exc:  # a lost worker: the task's result never came back
                yield planned, Lost(f"dask task failed: {type(exc).__name__}: {exc}", 0.0)

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


@dataclass(frozen=True)
class CampaignRun:
    """What a run did: trials run now, trials found already stored, how many of those run failed, and the
    faults of plugins' ``lpbench_trial_finished`` hooks (one line each)."""

    ran: int
    skipped: int
    failed: int
    hook_faults: list[str]


Progress = Callable[[PlannedTrial, TrialRecord], None]


def pending_trials(campaign: Campaign, store: ResultsStore, resume: bool) -> list[PlannedTrial]:
    """The trials still to run; without ``resume`` a store holding any of them is an error."""
    stored = store.keys()
    done = [t for t in campaign.trials if t.key in stored]
    if done and not resume:
        raise UserError(
            f"{store.path} already holds {len(done)} trials of this campaign; pass --resume to run only the "
            "missing ones, or choose another --out"
        )
    return [t for t in campaign.trials if t.key not in stored]


def run_campaign(campaign: Campaign, registry: Registry, store: ResultsStore, executor: Executor, *,
                 resume: bool = False, limit_s: float = DEFAULT_TRIAL_LIMIT_S, plugin_modules: tuple[str, ...] = (),
                 progress: Progress | None = None) -> CampaignRun:
    """Run every pending trial on ``executor``, storing each as soon as it ends."""
    todo = pending_trials(campaign, store, resume)
    store.set_info("campaign", _campaign_info(campaign))
    failed = 0
    hook_faults: list[str] = []
    jobs = [(planned, TrialJob(planned.scenario, plugin_modules)) for planned in todo]
    for planned, outcome in executor.results(jobs, limit_s):
        result = outcome if isinstance(outcome, TrialResult) else lost_trial(
            planned.scenario, registry, outcome.reason, outcome.wall_time_s)
        record = TrialRecord(planned.key, campaign.name, planned.cell, planned.trial_index, planned.scenario,
                             result.trace, result.metrics, result.versions)
        store.add(record)
        hook_faults += registry.trial_finished(record)
        failed += not result.trace.succeeded
        if progress:
            progress(planned, record)
    return CampaignRun(len(todo), len(campaign.trials) - len(todo), failed, hook_faults)


def _campaign_info(campaign: Campaign) -> dict[str, Any]:
    return {"name": campaign.name, "spec": campaign.spec, "source": str(campaign.source) if campaign.source else None,
            "trials": len(campaign.trials)}
