"""Where the wall time of one trial goes: a DWB and a TEB trial in the office (static, seed 1).

Prints ``name: value unit`` lines per planner:

- ``process_start``: a fresh ``lpbench trial`` process until it starts the trial (interpreter, imports,
  registry), measured as that process's wall time less the trial's own;
- ``build``: the components' factories (TEB builds its optimisation problems here);
- ``world``: loading the world file, building it in the simulator and its known map;
- ``initial_plan``: the first global plan;
- in the loop: ``physics`` (``step``), ``sensors`` (``observe``), ``ground_truth``, ``local_planner``
  (``compute`` and ``set_plan``), ``replanning`` (path checks and replans), ``recording`` (samples and
  cycles into the trace), and ``loop_other`` (the rest of the loop);
- ``clearances``: after the loop, the clearances the simulator measures for all samples at once;
- ``metrics``: every metric on the trace;
- ``loop_real_time_factor``: sim time over the loop's wall time.

Each phase is timed in-process by wrapping the calls the runner makes, so the figures add up to the
trial's wall time; the wrapping itself costs about a microsecond a call. Run:
``python benchmarks/trial_profile.py [--repeat N]`` (the machine is noisy: repeat, and read the spread).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from collections import defaultdict
from contextlib import contextmanager
from typing import Any, Callable, Iterator

from lpbench_core import runner
from lpbench_core.components import Component
from lpbench_core.faults import Guarded
from lpbench_core.registry import Registry
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario
from lpbench_core.trace import TraceRecorder

WORLD, VARIANT, SEED = "office", "static", 1
PLANNERS = ("dwb", "teb")

PHASE_OF = {
    ("simulator", "step"): "physics",
    ("simulator", "observe"): "sensors",
    ("simulator", "ground_truth"): "ground_truth",
    ("simulator", "load"): "world",
    ("simulator", "known_map"): "world",
    ("local planner", "compute"): "local_planner",
    ("local planner", "set_plan"): "local_planner",
}


class Clock:
    """Seconds spent per phase, and which phase is running (so nested calls are not counted twice)."""

    def __init__(self) -> None:
        self.spent: dict[str, float] = defaultdict(float)
        self.active: str | None = None

    @contextmanager
    def phase(self, name: str) -> Iterator[None]:
        if self.active is not None:
            yield
            return
        self.active, started = name, time.perf_counter()
        try:
            yield
        finally:
            self.spent[name] += time.perf_counter() - started
            self.active = None

    def wrap(self, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            with self.phase(name):
                return fn(*args, **kwargs)

        return timed


def profile(planner: str, registry: Registry) -> dict[str, float]:
    """The phases (s) of one trial with ``planner``, and its loop's real-time factor."""
    clock = Clock()
    plans = 0

    class Timed(Guarded):
        def __getattr__(self, name: str) -> Any:
            nonlocal plans
            value = super().__getattr__(name)
            kind = self._component.split(" '")[0]
            if kind == "global planner" and name == "plan":
                plans += 1
                return clock.wrap("initial_plan" if plans == 1 else "replanning", value)
            phase = PHASE_OF.get((kind, name))
            return clock.wrap(phase, value) if phase and callable(value) else value

    patches = {
        (runner, "Guarded"): Timed,
        (runner.TrialLoop, "path_blocked"): clock.wrap("replanning", runner.TrialLoop.path_blocked),
        (runner.TrialLoop, "replan_own"): clock.wrap("replanning", runner.TrialLoop.replan_own),
        (runner.TrialLoop, "finish"): clock.wrap("clearances", runner.TrialLoop.finish),
        (TraceRecorder, "sample"): clock.wrap("recording", TraceRecorder.sample),
        (TraceRecorder, "cycle"): clock.wrap("recording", TraceRecorder.cycle),
        (runner, "compute_metrics"): clock.wrap("metrics", runner.compute_metrics),
        (Registry, "world"): clock.wrap("world", Registry.world),
        (Component, "build"): clock.wrap("build", Component.build),
    }
    originals = {key: getattr(*key) for key in patches}
    for (owner, name), replacement in patches.items():
        setattr(owner, name, replacement)
    scenario = Scenario(world=WORLD, variant=VARIANT, local_planner=ComponentConfig(planner), seed=SEED,
                        settings=RunSettings(timeout=300.0))
    try:
        loop_started = None
        run_loop = runner.TrialLoop.run

        def timed_run(self: runner.TrialLoop) -> Any:
            nonlocal loop_started
            loop_started = time.perf_counter()
            try:
                return run_loop(self)
            finally:
                clock.spent["loop"] = time.perf_counter() - loop_started

        runner.TrialLoop.run = timed_run  # type: ignore[method-assign]
        started = time.perf_counter()
        result = runner.run_trial(scenario, registry)
        total = time.perf_counter() - started
    finally:
        runner.TrialLoop.run = run_loop  # type: ignore[method-assign]
        for (owner, name), original in originals.items():
            setattr(owner, name, original)
    spent = dict(clock.spent)
    in_loop = ("physics", "sensors", "ground_truth", "local_planner", "replanning", "recording")
    loop_total = spent.pop("loop")
    spent["initial_plan"] = spent.get("initial_plan", 0.0)
    spent["loop_other"] = loop_total - sum(spent.get(k, 0.0) for k in in_loop) - spent["initial_plan"]
    after = ("world", "clearances", "metrics", "build")
    spent["trial_other"] = total - loop_total - sum(spent.get(k, 0.0) for k in after)
    spent["trial_total"] = total
    spent["sim_time"] = result.trace.sim_time_s
    spent["loop_real_time_factor"] = result.trace.sim_time_s / (loop_total - spent["initial_plan"])
    spent["succeeded"] = float(result.trace.succeeded)
    return spent


def process_start(planner: str) -> float:
    """Wall seconds a fresh ``lpbench trial`` process spends outside the trial itself."""
    started = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "lpbench_core", "trial", "--world", WORLD, "--variant", VARIANT,
                           "--planner", planner, "--seed", str(SEED), "--set", "run.timeout=300", "--json"],
                          capture_output=True, text=True, check=True)
    return time.perf_counter() - started - json.loads(proc.stdout)["wall_time_s"]


UNITS = {"loop_real_time_factor": "x", "succeeded": "count", "sim_time": "s"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=1, help="runs per planner (the figures are medians)")
    args = parser.parse_args()
    registry = Registry.load()
    for planner in PLANNERS:
        runs = [profile(planner, registry) for _ in range(args.repeat)]
        starts = [process_start(planner) for _ in range(args.repeat)]
        print(f"{planner}.process_start: {statistics.median(starts):.3f} s")
        for key in sorted(runs[0], key=lambda k: (k in UNITS, k)):
            values = [run.get(key, 0.0) for run in runs]
            spread = f" (min {min(values):.3f}, max {max(values):.3f})" if len(values) > 1 else ""
            print(f"{planner}.{key}: {statistics.median(values):.3f} {UNITS.get(key, 's')}{spread}")


if __name__ == "__main__":
    main()
