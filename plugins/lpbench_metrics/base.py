"""The base class of the bundled metrics: parameters as dataclass fields, values declared once."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, fields
from typing import Any, ClassVar

from lpbench_core.components import MetricValue
from lpbench_core.errors import UserError
from lpbench_core.trace import Trace


@dataclass(frozen=True)
class TraceMetric(ABC):
    """A metric over one :class:`~lpbench_core.trace.Trace`.

    Subclasses are frozen dataclasses whose fields are the metric's parameters (each with its default),
    ``NAME`` is the name the metric is registered under and ``VALUES`` declare, in order, every number
    :meth:`compute` returns.
    """

    NAME: ClassVar[str]
    VALUES: ClassVar[tuple[MetricValue, ...]]

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Every parameter with its default value (the descriptor's ``defaults``)."""
        return {f.name: f.default for f in fields(cls) if f.default is not MISSING}

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> TraceMetric:
        """The metric factory: ``params`` are the defaults updated with the user's values."""
        return cls(**params)

    @classmethod
    def undefined(cls) -> dict[str, float]:
        """Every declared value set to NaN (what a trace without the needed data gives)."""
        return {value.name: math.nan for value in cls.VALUES}

    @abstractmethod
    def compute(self, trace: Trace) -> dict[str, float]:
        """The declared values for ``trace``, NaN where undefined."""

    def require_positive(self, *names: str) -> None:
        """Raise :class:`UserError` naming the first of these parameters that is not a finite number above 0."""
        for name in names:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise UserError(f"metric {self.NAME!r}: parameter {name} must be a number above 0, got {value!r}")
