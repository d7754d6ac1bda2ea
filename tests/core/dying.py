"""In-test local planners that end the process running their trial, for the tests of lost trials (load with
``--plugin tests.core.dying`` beside the fakes): one that writes lines on stderr and exits, and one that
kills the process that started its trial process (a Dask worker), and only that one."""

from __future__ import annotations

import os
import signal
import sys
import time

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl

from .fakes import GoToGoal


class Chatty(GoToGoal):
    """Drives as ``gotogoal`` does, after writing ``lines`` on stderr at its first call; with ``exit_code``
    other than -1 it then ends its process with that code instead."""

    def __init__(self, params, robot):
        super().__init__({"mode": "ok", "speed": 1.0}, robot)
        self.lines, self.exit_code = params["lines"], params["exit_code"]

    def compute(self, obs):
        if self.calls == 0:
            print("\n".join(self.lines), file=sys.stderr, flush=True)
            if self.exit_code != -1:
                os._exit(self.exit_code)
        return super().compute(obs)


class KillsItsParent(GoToGoal):
    """At its first call, kills the process ``victim`` (by pid) when that is its trial process's parent, then
    waits to be ended; raises when ``victim`` is anything else, so a mistake cannot kill the test run."""

    def __init__(self, params, robot):
        super().__init__({"mode": "ok", "speed": 1.0}, robot)
        self.victim = int(params["victim"])

    def compute(self, obs):
        if os.getppid() != self.victim:
            raise RuntimeError(f"process {self.victim} is not this trial process's parent ({os.getppid()})")
        os.kill(self.victim, signal.SIGKILL)
        time.sleep(3600)  # the trial process ends once it sees its parent gone
        return super().compute(obs)


@hookimpl
def lpbench_local_planners():
    return [
        LocalPlannerComponent("chatty", Chatty, "writes on stderr, then drives or exits",
                              {"lines": [], "exit_code": -1}),
        LocalPlannerComponent("kills_its_parent", KillsItsParent, "kills the trial process's parent", {"victim": 0}),
    ]
