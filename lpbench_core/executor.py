"""Running a campaign's trials: in long-lived trial processes with a wall-clock limit per trial, on local
workers or a Dask cluster, behind one interface. Results are stored by the calling process alone, one
transaction per trial, as each trial ends; trials already stored are skipped (resume).
"""

from __future__ import annotations

import functools
import logging
import os
import time
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Protocol

from .campaign import Campaign, PlannedTrial
from .errors import UserError
from .registry import Registry
from .results import ResultsStore, TrialRecord
from .runner import TrialResult, lost_trial, run_trial
from .worker import TrialJob
from .workers import Lost, WorkerPool
from .world_folders import folders_of

DEFAULT_TRIAL_LIMIT_S = 900.0
SIGNAL_CHECK_S = 0.2
"""Longest spell (s) the main thread waits for trials before it looks at the signals it got. Python acts on
a signal in the main thread, between bytecodes: a Ctrl-C that lands just before the thread blocks in an
untimed wait is noted but not acted on until the wait ends, which for a hanging trial is never."""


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
    """``workers`` long-lived trial processes on this machine, each running trial after trial."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._processes = WorkerPool()
        self._threads = ThreadPoolExecutor(self.workers, thread_name_prefix="lpbench-trial")

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult | Lost]]:
        futures: dict[Future[TrialResult | Lost], PlannedTrial] = {
            self._threads.submit(self._processes.run, job, limit_s): planned for planned, job in jobs
        }
        order = {future: k for k, future in enumerate(futures)}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=SIGNAL_CHECK_S, return_when=FIRST_COMPLETED)
            for future in sorted(done, key=order.__getitem__):
                yield futures[future], future.result()

    def close(self) -> None:
        """Cancel the jobs not started and kill every trial process."""
        self._threads.shutdown(wait=False, cancel_futures=True)
        self._processes.close()


class ClusterFault(Exception):
    """The Dask cluster stopped running the campaign: its scheduler went away, or a worker could not run a
    trial's task (a fault of the run, not of a trial). What was stored before it is intact."""


def _first_line(exc: BaseException) -> str:
    lines = str(exc).strip().splitlines()
    return lines[0] if lines else "no message"


class DaskExecutor:
    """Trials as tasks on a Dask distributed cluster: an existing scheduler, or a LocalCluster of
    ``local_workers`` single-threaded worker processes. Each Dask worker runs its tasks' trials in
    long-lived trial processes of its own (:func:`run_on_dask_worker`). Connecting to a scheduler waits
    at most Dask's ``distributed.comm.timeouts.connect`` (30 s unless configured)."""

    def __init__(self, scheduler: str | None = None, local_workers: int | None = None) -> None:
        from distributed import Client, LocalCluster

        self._cluster = None
        if scheduler:
            try:
                self.client = Client(scheduler)
            except ValueError as exc:  # not an address: no port, an unknown scheme
                raise UserError(f"--scheduler {scheduler!r}: {exc}") from None
            except OSError as exc:
                raise UserError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        else:
            self._cluster = LocalCluster(n_workers=local_workers or os.cpu_count() or 1, threads_per_worker=1,
                                         processes=True, dashboard_address=None)
            self.client = Client(self._cluster)

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult | Lost]]:
        from distributed import KilledWorker
        from distributed import as_completed as dask_completed

        futures = {self.client.submit(run_on_dask_worker, job, limit_s, key=f"lpbench-{planned.key}-{time.time_ns()}",
                                      pure=False): planned for planned, job in jobs}
        for future in dask_completed(futures):
            planned = futures[future]
            try:
                outcome = future.result()
            except KilledWorker as exc:  # the workers that ran it died, as often as Dask allows: a lost trial
                outcome = Lost(f"dask task failed: {type(exc).__name__}: {exc}", 0.0)
            except CancelledError as exc:  # the scheduler is gone (or cancelled it): no fault of the trial
                raise ClusterFault(f"the Dask scheduler at {self.client.scheduler.address} dropped trial "
                                   f"{planned.key} ({getattr(exc, 'reason', 'cancelled')})") from None
            except Exception as exc:  # the task raised outside its trial process: the worker is not fit to run trials
                raise ClusterFault(f"a Dask worker could not run trial {planned.key}: {type(exc).__name__}: "
                                   f"{_first_line(exc)}") from None
            yield planned, outcome

    def close(self) -> None:
        """Close the client (and the LocalCluster). A client still trying to reconnect to a lost scheduler
        logs the attempt it cancels with a traceback; that log is muted while it closes."""
        client_log = logging.getLogger("distributed.client")
        level = client_log.level
        client_log.setLevel(logging.CRITICAL)
        try:
            self.client.close()
        finally:
            client_log.setLevel(level)
        if self._cluster is not None:
            self._cluster.close()


NANNY_MEMORY_SETTINGS = ("MALLOC_TRIM_THRESHOLD_",)
"""What a Dask nanny sets in its worker's environment (``distributed.nanny.pre-spawn-environ``, 64 KiB)
so that the worker hands freed memory back to the system at once. A trial process that inherited it
would hand back and fault in again the memory its physics steps and solves free: on 2 cores, two such
trials at once each ran 25-40 % slower (``benchmarks/dask_cluster.py``'s campaign on the local pool with
and without it set). A Dask worker's trial processes start with glibc's default instead."""


@functools.cache
def dask_worker_pool() -> WorkerPool:
    """The trial processes of this (Dask worker) process, without :data:`NANNY_MEMORY_SETTINGS`. They end
    when it does: their stdin closes, or they see their parent gone."""
    return WorkerPool(unset=NANNY_MEMORY_SETTINGS)


def run_on_dask_worker(job: TrialJob, limit_s: float) -> TrialResult | Lost:
    """A Dask task: ``job`` in one of the Dask worker's long-lived trial processes."""
    return dask_worker_pool().run(job, limit_s)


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
    """Run every pending trial on ``executor``, storing each as soon as it ends; workers load the plugin
    modules and the world folders (:func:`~lpbench_core.world_folders.folders_of`) of ``registry`` too."""
    todo = pending_trials(campaign, store, resume)
    store.set_info("campaign", _campaign_info(campaign))
    failed = 0
    hook_faults: list[str] = []
    folders = folders_of(registry)
    jobs = [(planned, TrialJob(planned.scenario, plugin_modules, folders)) for planned in todo]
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
