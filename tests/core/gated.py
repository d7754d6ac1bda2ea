"""An in-test local planner that waits at its first call until a gate file exists, then drives as
``gotogoal`` does: a trial that is surely running when a test interrupts its campaign, and that
completes once the test opens the gate (load with ``--plugin tests.core.gated`` beside the fakes)."""

from __future__ import annotations

import time
from pathlib import Path

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl

from .fakes import GoToGoal


class Gated(GoToGoal):
    def __init__(self, params, robot):
        super().__init__({"mode": "ok", "speed": 1.0}, robot)
        self.gate = Path(params["gate"])

    def compute(self, obs):
        while not self.gate.exists():
            time.sleep(0.05)
        return super().compute(obs)


@hookimpl
def lpbench_local_planners():
    return [LocalPlannerComponent("gated", Gated, "waits for its gate file, then drives at the goal", {"gate": ""})]
