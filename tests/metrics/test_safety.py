"""Contacts and clearance on traces with hand-computed exposure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_metrics.safety import Clearance, Collisions

from .metric_traces import build_trace


class TestCollisions:
    def test_counts_contact_onsets_and_time_in_contact(self):
        # Flag 0 1 1 0 1 0 at 1 s: two onsets; trapezoids 0.5 + 1 + 0.5 + 0.5 + 0.5 = 3 s.
        trace = build_trace(np.arange(6.0), contact=[0, 1, 1, 0, 1, 0])
        assert Collisions().compute(trace) == {"collisions": 2.0, "contact_time": pytest.approx(3.0)}

    def test_contact_from_the_first_sample_is_an_onset(self):
        assert Collisions().compute(build_trace(np.arange(3.0), contact=[1, 0, 0]))["collisions"] == 1.0

    def test_no_contact(self):
        assert Collisions().compute(build_trace(np.arange(4.0))) == {"collisions": 0.0, "contact_time": 0.0}

    def test_no_samples_is_undefined(self):
        assert all(math.isnan(v) for v in Collisions().compute(build_trace([])).values())


class TestClearance:
    def test_passing_an_obstacle(self):
        # Clearance |t - 5| * 0.1 m for t = 0..10 s: closest 0 m at 5 s, mean 2.5 m*s / 10 s. Below
        # 0.25 m at t = 3..7: four whole intervals and two halves at the edges = 5 s, half the trial.
        t = np.arange(11.0)
        values = Clearance(safety_distance=0.25).compute(build_trace(t, clearance=0.1 * np.abs(t - 5.0)))
        assert values == pytest.approx({
            "clearance_min": 0.0,
            "clearance_mean": 0.25,
            "time_within_safety_distance": 5.0,
            "fraction_within_safety_distance": 0.5,
        })

    def test_default_safety_distance(self):
        t = np.arange(3.0)
        values = Clearance().compute(build_trace(t, clearance=[0.29, 0.31, 0.31]))
        assert values["time_within_safety_distance"] == pytest.approx(0.5)

    def test_one_sample(self):
        values = Clearance().compute(build_trace([2.0], clearance=[0.1]))
        assert values["clearance_min"] == values["clearance_mean"] == pytest.approx(0.1)
        assert values["time_within_safety_distance"] == 0.0
        assert math.isnan(values["fraction_within_safety_distance"])

    @pytest.mark.parametrize("distance", [0.0, -1.0, math.nan])
    def test_rejects_impossible_safety_distance(self, distance):
        with pytest.raises(UserError, match="safety_distance"):
            Clearance(safety_distance=distance)
