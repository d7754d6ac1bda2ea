"""One trial in its own process: ``python -m lpbench_core.worker RESULT_PATH`` reads a pickled
:class:`TrialJob` on stdin and writes the pickled :class:`~lpbench_core.runner.TrialResult` to RESULT_PATH.

A process per trial is what lets a campaign cut off a planner that hangs or crashes the interpreter:
the parent kills the process at the wall-clock limit and records the trial as an error.
"""

from __future__ import annotations

import importlib
import pickle
import sys
from dataclasses import dataclass

from .plugins import PluginInfo
from .registry import Registry
from .runner import run_trial
from .scenario import Scenario


@dataclass(frozen=True)
class TrialJob:
    """What a worker needs: the scenario and the importable modules of plugins not installed as
    distributions (registered in addition to the entry points)."""

    scenario: Scenario
    plugin_modules: tuple[str, ...] = ()


def registry_for(plugin_modules: tuple[str, ...]) -> Registry:
    extra = [(importlib.import_module(name), PluginInfo(name, f"module {name}", "local")) for name in plugin_modules]
    return Registry.load(extra)


def main(argv: list[str]) -> int:
    job: TrialJob = pickle.load(sys.stdin.buffer)
    result = run_trial(job.scenario, registry_for(job.plugin_modules))
    with open(argv[0], "wb") as out:
        pickle.dump(result, out, protocol=pickle.HIGHEST_PROTOCOL)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
