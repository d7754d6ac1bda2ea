"""Faults in a component's code: which component raised what, and where.

A fault ends the trial with outcome ``error``, never the process. Its message is one line naming the
component, the exception and the ``file:line`` where it was raised; the full traceback is kept beside it.
"""

from __future__ import annotations

import sys
import traceback
from pathlib import Path
from typing import Any, Callable, TypeVar

from .errors import PlanningFailed, UserError

T = TypeVar("T")

PASSED_THROUGH: tuple[type[BaseException], ...] = (PlanningFailed, UserError)
"""Exceptions that are part of a component's contract, not faults: they reach the caller unchanged."""


def _short_path(filename: str) -> str:
    """``filename`` relative to the longest ``sys.path`` entry that holds it (``lpbench_dwb/planner.py``),
    or as it is when none does."""
    path = Path(filename)
    best: Path | None = None
    for entry in sys.path:
        try:
            relative = path.relative_to(Path(entry or ".").resolve())
        except ValueError:
            continue
        if best is None or len(relative.parts) < len(best.parts):
            best = relative
    return str(best) if best is not None else filename


def where_raised(exc: BaseException) -> str:
    """``file:line`` of the innermost frame of ``exc``'s traceback (``?`` when it has none)."""
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return "?"
    last = frames[-1]
    return f"{_short_path(last.filename)}:{last.lineno}"


class ComponentFault(Exception):
    """An exception raised by a component's code; ``str()`` is the one-line message."""

    def __init__(self, component: str, exc: BaseException) -> None:
        self.component = component
        self.error = exc
        self.location = where_raised(exc)
        self.traceback = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        text = " ".join(str(exc).split())  # one line, whatever the exception's message holds
        super().__init__(f"{component} raised {type(exc).__name__}: {text} (at {self.location})")


def call(component: str, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``fn(*args, **kwargs)``; an exception other than :data:`PASSED_THROUGH` becomes a
    :class:`ComponentFault` naming ``component`` (e.g. ``"local planner 'dwb'"``)."""
    try:
        return fn(*args, **kwargs)
    except PASSED_THROUGH:
        raise
    except Exception as exc:
        raise ComponentFault(component, exc) from exc


class Guarded:
    """A component whose method calls go through :func:`call`, so any fault names the component.

    Attribute reads (e.g. a simulator's ``time``) are guarded too.
    """

    def __init__(self, target: Any, component: str) -> None:
        self._target = target
        self._component = component

    def __getattr__(self, name: str) -> Any:
        value = call(self._component, getattr, self._target, name)
        if not callable(value):
            return value

        def guarded(*args: Any, **kwargs: Any) -> Any:
            return call(self._component, value, *args, **kwargs)

        return guarded


def optional_method(component: Any, name: str) -> Callable[..., Any] | None:
    """``component``'s method ``name`` (guarded when ``component`` is), or ``None`` when it has none: for
    the methods an interface makes optional."""
    target = component._target if isinstance(component, Guarded) else component
    if not callable(getattr(target, name, None)):
        return None
    method: Callable[..., Any] = getattr(component, name)
    return method
