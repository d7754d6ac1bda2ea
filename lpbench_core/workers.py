"""Long-lived trial processes, seen from the process that hands them jobs.

A :class:`TrialProcess` is one ``python -m lpbench_core.worker`` (:mod:`lpbench_core.worker`) that runs
job after job over its stdin and stdout pipes. Each job has a wall-clock limit: a trial that overruns it
is cut off by killing the process, one that kills the process is lost with the last line the process
wrote on stderr; either way the next job starts a new process. A :class:`WorkerPool` shares such
processes among the threads that run jobs.

Pipes and a process started with ``subprocess`` rather than ``multiprocessing``: the process gets its
environment (:data:`ONE_THREAD`) before the numeric libraries read it at import, its stderr is the
parent's to read, it never re-imports the parent's ``__main__``, and the same code serves a Dask task.
"""

from __future__ import annotations

import os
import pickle
import select
import subprocess
import sys
import threading
import time
from dataclasses import dataclass

from .runner import TrialResult
from .worker import FRAME_HEADER, JobFailed, TrialJob, frame

ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""Thread-pool settings of the numeric libraries that a trial process gets as 1 unless the user set them:
a campaign runs one trial per core already, and library threads competing for those cores spin and slow
every trial down (the quick campaign's speed-up from 1 to 2 workers went from 1.7-1.9x to 1.9-2.0x)."""

CHUNK = 1 << 20
"""Bytes read from a pipe at a time."""

STDERR_TAIL = 8192
"""Bytes of a process's stderr kept, for the last line of a process that died."""

EXIT_WAIT_S = 5.0
"""Wall s given a process whose stdout has closed to exit and close its stderr, before it is killed."""


@dataclass(frozen=True)
class Lost:
    """A trial whose process did not deliver a result: why, and after how long (wall s)."""

    reason: str
    wall_time_s: float


class TrialProcess:
    """One long-lived trial process, started on the first job and again after a trial that cost it, with
    this process's environment less the variables named in ``unset``. :meth:`run` is called by one thread
    at a time; :meth:`close` may be called from any thread."""

    def __init__(self, unset: tuple[str, ...] = ()) -> None:
        self._unset = unset
        self._lock = threading.Lock()
        self._proc: subprocess.Popen[bytes] | None = None
        self._busy = False
        self._closed = False
        self._stderr = bytearray()

    def run(self, job: TrialJob, limit_s: float) -> TrialResult | Lost:
        """``job``'s result, or why it has none; the trial is cut off after ``limit_s`` wall seconds,
        counted from now (so a process started for it spends some of them starting)."""
        started = time.perf_counter()
        if self._proc is not None and self._proc.poll() is not None:  # it ended between trials: none is lost
            self._end(self._proc)
        with self._lock:
            if self._closed:
                return Lost("the executor was closed before the trial started", 0.0)
            if self._proc is None:
                self._proc = _spawn(self._unset)
            proc, self._busy = self._proc, True
        try:
            return self._exchange(proc, frame(job), started, started + limit_s, limit_s)
        finally:
            with self._lock:
                self._busy = False

    def close(self) -> None:
        """Kill the process and reap it; later jobs are lost without starting. The pipes of a process
        that was running a trial are closed by the thread running it, which then finds it dead."""
        with self._lock:
            self._closed, proc, busy = True, self._proc, self._busy
        if proc is None:
            return
        proc.kill()
        if busy:
            proc.wait()
        else:
            self._end(proc)

    def _exchange(self, proc: subprocess.Popen[bytes], request: bytes, started: float, deadline: float,
                  limit_s: float) -> TrialResult | Lost:
        assert proc.stdin and proc.stdout and proc.stderr
        stdin, stdout, stderr = proc.stdin.fileno(), proc.stdout.fileno(), proc.stderr.fileno()
        self._read_stderr(stderr, 0.0)
        self._stderr.clear()  # what the process wrote before this job belongs to earlier ones
        pending = memoryview(request)
        reply = bytearray()
        readers = [stdout, stderr]
        while True:
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                proc.kill()
                self._end(proc)
                return Lost(f"trial exceeded the wall-clock limit of {limit_s:g} s and was killed",
                            time.perf_counter() - started)
            readable, writable, _ = select.select(readers, [stdin] if pending else [], [], remaining)
            if writable:
                try:
                    pending = pending[os.write(stdin, pending):]
                except BrokenPipeError:  # the process is gone: its stdout ends next
                    pending = pending[len(pending):]
            if stderr in readable and not self._keep_stderr(os.read(stderr, CHUNK)):
                readers.remove(stderr)
            if stdout in readable:
                data = os.read(stdout, CHUNK)
                if not data:
                    return self._died(proc, started)
                reply += data
                if _whole(reply):
                    answer = pickle.loads(reply[FRAME_HEADER.size:])
                    if isinstance(answer, JobFailed):
                        return Lost(f"trial raised {answer.reason}", time.perf_counter() - started)
                    assert isinstance(answer, TrialResult)
                    return answer

    def _died(self, proc: subprocess.Popen[bytes], started: float) -> Lost:
        """The trial of a process that closed its stdout: gone, with its exit code and last stderr line."""
        assert proc.stderr
        self._read_stderr(proc.stderr.fileno(), EXIT_WAIT_S)
        try:
            proc.wait(EXIT_WAIT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
        self._end(proc)
        lines = [ln.strip() for ln in self._stderr.decode(errors="replace").splitlines() if ln.strip()]
        return Lost(f"trial process died (exit code {proc.returncode}): {lines[-1] if lines else 'no output'}",
                    time.perf_counter() - started)

    def _read_stderr(self, fd: int, wait_s: float) -> None:
        """Keep what is on stderr now, or, with ``wait_s``, until it closes (waiting at most that long)."""
        deadline = time.perf_counter() + wait_s
        while select.select([fd], [], [], max(0.0, deadline - time.perf_counter()))[0]:
            if not self._keep_stderr(os.read(fd, CHUNK)):
                return

    def _keep_stderr(self, data: bytes) -> bool:
        """Add ``data`` to the kept tail of stderr; false at its end."""
        self._stderr += data
        del self._stderr[:-STDERR_TAIL]
        return bool(data)

    def _end(self, proc: subprocess.Popen[bytes]) -> None:
        """Reap the (killed or exited) process and close its pipes; the next job starts a new one."""
        proc.wait()
        for pipe in (proc.stdin, proc.stdout, proc.stderr):
            if pipe:
                pipe.close()
        with self._lock:
            if self._proc is proc:
                self._proc = None


def _whole(reply: bytearray) -> bool:
    """Whether ``reply`` holds a whole frame."""
    return len(reply) >= FRAME_HEADER.size and len(reply) >= FRAME_HEADER.size + FRAME_HEADER.unpack_from(reply)[0]


def _spawn(unset: tuple[str, ...]) -> subprocess.Popen[bytes]:
    """A new trial process without the environment variables ``unset``, its pipes non-blocking on this side."""
    env = {**{name: "1" for name in ONE_THREAD}, **os.environ}
    for name in unset:
        env.pop(name, None)
    proc = subprocess.Popen([sys.executable, "-m", "lpbench_core.worker", str(os.getpid())],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    for pipe in (proc.stdin, proc.stdout, proc.stderr):
        assert pipe
        os.set_blocking(pipe.fileno(), False)
    return proc


class WorkerPool:
    """Trial processes shared by the threads that run jobs: a job takes the idle process used last (the
    warmest) or, when none is idle, a new one, so there are as many processes as jobs ever ran at once.
    The processes start without the environment variables named in ``unset``."""

    def __init__(self, unset: tuple[str, ...] = ()) -> None:
        self._unset = unset
        self._lock = threading.Lock()
        self._idle: list[TrialProcess] = []
        self._all: list[TrialProcess] = []
        self._closed = False

    def run(self, job: TrialJob, limit_s: float) -> TrialResult | Lost:
        """:meth:`TrialProcess.run` on an idle process."""
        with self._lock:
            if self._idle:
                process = self._idle.pop()
            else:
                process = TrialProcess(self._unset)
                self._all.append(process)
            if self._closed:
                process.close()
        try:
            return process.run(job, limit_s)
        finally:
            with self._lock:
                self._idle.append(process)

    def close(self) -> None:
        """Kill every process; jobs after this are lost without starting."""
        with self._lock:
            self._closed = True
            processes = list(self._all)
        for process in processes:
            process.close()
