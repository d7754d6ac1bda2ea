"""Safety: contacts with the world and how close the footprint came to obstacles.

``clearance`` is the recorded distance (m) from the robot's footprint to the nearest obstacle (0 in
contact); ``contact`` is 1.0 while the robot touches anything but the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.components import MetricValue
from lpbench_core.trace import Trace

from .base import TraceMetric
from .signals import time_average, time_integral

SAFETY_DISTANCE_M = 0.3
"""Default safety distance (m), footprint to obstacle: the base's braking distance from its top speed
(1.0 m/s at 2.0 m/s^2 gives 0.25 m) plus a margin, so a robot inside it could not stop short of an
obstacle that stepped into its way."""


@dataclass(frozen=True)
class Collisions(TraceMetric):
    """Contacts with anything but the floor: how many began (count) and how long they lasted (s).

    A contact begins at every sample where ``contact`` turns on, including the first sample. The time in
    contact is the trapezoidal integral of the contact flag. Lower is better.
    """

    NAME = "collisions"
    VALUES = (
        MetricValue("collisions", "count", "lower", "number of contacts that began (contact flag turning on)"),
        MetricValue("contact_time", "s", "lower", "time spent touching anything but the floor"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        if len(trace) == 0:
            return self.undefined()
        touching = trace.samples["contact"] > 0.5
        onsets = np.count_nonzero(np.diff(touching.astype(np.int8), prepend=0) == 1)
        return {"collisions": float(onsets), "contact_time": time_integral(trace.t, touching.astype(float))}


@dataclass(frozen=True)
class Clearance(TraceMetric):
    """Distance kept from obstacles (m) and exposure inside ``safety_distance`` (m), as in MRPB.

    ``clearance_min`` is the smallest recorded clearance, ``clearance_mean`` its time-weighted mean
    (``inf`` if any recorded clearance is ``inf``: nothing in range). ``time_within_safety_distance`` is
    the trapezoidal integral of the flag ``clearance < safety_distance`` (s) and
    ``fraction_within_safety_distance`` that time over the trial's recorded duration (MRPB's
    obstacle-safety ratio; NaN for a zero-length recording).
    Clearances higher, exposure lower is better.
    """

    NAME = "clearance"
    VALUES = (
        MetricValue("clearance_min", "m", "higher", "smallest distance from the footprint to an obstacle"),
        MetricValue("clearance_mean", "m", "higher", "time-weighted mean distance from the footprint to an obstacle"),
        MetricValue("time_within_safety_distance", "s", "lower", "time with clearance below safety_distance"),
        MetricValue("fraction_within_safety_distance", "1", "lower",
                    "share of the recorded time with clearance below safety_distance"),
    )

    safety_distance: float = SAFETY_DISTANCE_M

    def __post_init__(self) -> None:
        self.require_positive("safety_distance")

    def compute(self, trace: Trace) -> dict[str, float]:
        if len(trace) == 0:
            return self.undefined()
        t, clearance = trace.t, trace.samples["clearance"]
        exposure = time_integral(t, (clearance < self.safety_distance).astype(float))
        duration = float(t[-1] - t[0])
        return {
            "clearance_min": float(np.min(clearance)),
            "clearance_mean": time_average(t, clearance),
            "time_within_safety_distance": exposure,
            "fraction_within_safety_distance": exposure / duration if duration > 0.0 else math.nan,
        }
