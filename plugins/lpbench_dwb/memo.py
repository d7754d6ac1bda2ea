"""A one-entry memo for what a planner derives from inputs that usually repeat from one cycle to the next
(the velocity sample set of the standard generator, whose window covers the whole velocity range)."""

from __future__ import annotations

from typing import Callable, Generic, TypeVar

Value = TypeVar("Value")


class LastValue(Generic[Value]):
    """The value made for the most recent key; a new key replaces it."""

    def __init__(self) -> None:
        self._key: object = None
        self._value: Value | None = None

    def get(self, key: object, make: Callable[[], Value]) -> Value:
        """``make()``, or the value it gave last time if ``key`` equals the last key."""
        if self._value is None or key != self._key:
            self._key, self._value = key, make()
        return self._value
