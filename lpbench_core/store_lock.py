"""The writer lock of a results store: one process writes a ``results.db`` at a time.

The lock is ``results.lock`` beside ``results.db``, held with ``flock(2)`` while the store is open for
writing; it names its holder (pid, host, command line, since when), so that a second writer is refused at
once with who is writing. The kernel drops the lock when its holder ends, however it ends (``kill -9``,
a power cut), so a lock file left behind is free to take again, whatever process now has the pid it
names: whether a lock is stale is the kernel's to say, not a guess from a pid that may have been reused.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shlex
import socket
import sys
from datetime import datetime, timezone
from pathlib import Path

from .errors import UserError

_HELD: set[int] = set()
"""Descriptors of the locks this process holds."""


def _drop_in_child() -> None:
    """A process forked without exec closes its copies of the lock descriptors, so that it never keeps a
    store locked after the process that opened it has ended."""
    for fd in _HELD:
        os.close(fd)
    _HELD.clear()


os.register_at_fork(after_in_child=_drop_in_child)


class WriterLock:
    """The lock of one store. :meth:`acquire` refuses at once (:class:`UserError`) while another holds it."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = None

    def acquire(self) -> None:
        fd = self._open_locked()
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(_holder()).encode(), 0)
        except OSError as exc:
            self._release(fd)
            raise UserError(f"cannot write {self.path}: {exc.strerror or exc}") from None
        self._fd = fd
        _HELD.add(fd)

    def release(self) -> None:
        if self._fd is not None:
            _HELD.discard(self._fd)
            self._release(self._fd)
            self._fd = None

    def _open_locked(self) -> int:
        """A descriptor of the lock file, locked; retried when the holder removed the file as it was opened."""
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise UserError(f"cannot write {self.path}: {exc.strerror or exc}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _describe(os.pread(fd, 4096, 0))
                os.close(fd)
                raise UserError(f"{self.path.parent} is being written by {holder}; wait for it to end, "
                                "or choose another folder") from None
            except OSError as exc:
                os.close(fd)
                raise UserError(f"cannot lock {self.path}: {exc.strerror or exc}") from None
            if self._is_file_of(fd):
                return fd
            os.close(fd)

    def _is_file_of(self, fd: int) -> bool:
        """Whether ``fd`` is still the file at :attr:`path` (not one removed since it was opened)."""
        try:
            here = os.stat(self.path)
        except FileNotFoundError:
            return False
        mine = os.fstat(fd)
        return (here.st_dev, here.st_ino) == (mine.st_dev, mine.st_ino)

    def _release(self, fd: int) -> None:
        """Remove the lock file (while still holding it, so no one locks it in between), then unlock it."""
        if self._is_file_of(fd):
            with contextlib.suppress(OSError):
                os.unlink(self.path)
        os.close(fd)


def _holder() -> dict[str, object]:
    """What the lock file says about this process."""
    program = Path(sys.argv[0])
    name = f"python -m {program.parent.name}" if program.name == "__main__.py" else program.name
    return {"pid": os.getpid(), "host": socket.gethostname(), "command": " ".join([name, shlex.join(sys.argv[1:])]),
            "since": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")}


def _describe(record: bytes) -> str:
    """The holder a lock file names, in words."""
    try:
        holder = json.loads(record)
        return f"pid {holder['pid']} on {holder['host']} ({holder['command']}, since {holder['since']})"
    except (ValueError, KeyError, TypeError):  # written as we read it
        return "another process"
