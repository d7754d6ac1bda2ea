"""Errors a user can cause. The CLI turns each into one line on stderr and exit code 2."""

from __future__ import annotations


class UserError(Exception):
    """A mistake in the user's input: a bad file, an unknown name, an impossible parameter."""


class UnknownComponentError(UserError, LookupError):
    """A component name that no registered plugin provides."""


class DuplicateComponentError(Exception):
    """Two distributions register a component of one kind under the same name."""


class PlanningFailed(Exception):
    """A planner found no admissible path or command; ``reason`` says why, for the trial's message."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason
