"""Files written whole: under a temporary name beside the target, then renamed over it, so that a write
that fails (disk full, a folder that cannot be written, an exception in the writer) leaves the file there
was, or none, never part of one."""

from __future__ import annotations

import os
import uuid
from pathlib import Path
from typing import BinaryIO, Callable

from .errors import UserError


def write_whole(target: Path, write: Callable[[BinaryIO], None]) -> None:
    """Create ``target``'s folder if need be, let ``write`` fill a temporary file beside it, and rename that
    over ``target`` once it is on disk; an :class:`OSError` becomes a one-line :class:`UserError`. A failed
    write removes the folder it created."""
    temporary = target.with_name(f".{target.name}.{uuid.uuid4().hex[:12]}.partial")
    created = not target.parent.exists()
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with temporary.open("xb") as file:
            write(file)
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, target)
    except BaseException as exc:
        try:
            temporary.unlink(missing_ok=True)
            if created:
                target.parent.rmdir()
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise UserError(f"cannot write {target}: {exc.strerror or exc}") from None
        raise


def write_text_whole(target: Path, text: str) -> None:
    """:func:`write_whole` of ``text`` in UTF-8."""
    write_whole(target, lambda file: file.write(text.encode("utf-8")))
