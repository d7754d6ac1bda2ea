"""The pybullet module, imported without the build banner its C library prints on standard output.

The banner would corrupt machine-readable output such as ``lpbench trial --json``; it is written by C
``printf``, so it is silenced at the file-descriptor level, not through ``sys.stdout``.
"""

from __future__ import annotations

import ctypes
import os
import sys
from types import ModuleType


def _import_quietly() -> ModuleType:
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        import pybullet

        ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)
    return pybullet


pb = _import_quietly()
