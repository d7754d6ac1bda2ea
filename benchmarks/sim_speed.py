"""Speed of the pybullet simulator in the office world: physics real-time factor, and what a trial's calls cost.

Run ``python benchmarks/sim_speed.py``. Prints ``name: value unit`` lines. Times are the process's CPU
time (the physics is single-threaded), so other load on the machine changes them little. The robot drives
a 1 m circle round the free middle of the south-west room, clear of every obstacle (a contact stops the
benchmark: a robot pressed against a wall would time something a trial never runs). Calls are timed as
a trial makes them: per 50 ms control period one ``observe``, then four 12.5 ms ``step`` calls each
followed by ``ground_truth``; scans once a control period, so each starts from where the previous one
reached.

The same trial calls are then timed with 20 people walking the corridor and the rooms' doors by the
social force model (a variant made here from the office's own), and their share of a trial's wall time is
the extra cost per control period over the wall time of a DWB trial's control period (``--cycle-ms``, by
default the 5.8 ms of ``benchmarks/trial_profile.py``'s office trial: 5.66 s over 973 cycles).
"""

from __future__ import annotations

import argparse
import math
import os
import time
from importlib import resources
from pathlib import Path
from typing import Callable

from lpbench_pybullet.params import SimulatorParams
from lpbench_pybullet.sim import PybulletSimulator

from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.observation import GroundTruth
from lpbench_core.robot import load_robot
from lpbench_core.worlds import WorldInstance, load_world, parse_world

DRIVE_TIME = 20.0
SCANS = 500
RECORD_PERIOD = 0.0125
CONTROL_PERIOD = 0.05
CIRCLE_START = Pose2D(3.2, 2.2, math.pi / 2.0)
"""On a 1 m circle round (2.2, 2.2): 0.5 m or more from the walls and the desks all the way round."""
CIRCLE = Twist(vx=0.5, wz=0.5)


def checked(truth: GroundTruth) -> GroundTruth:
    """``truth``, unless the robot touches something."""
    if truth.contact:
        raise RuntimeError(f"the robot touched {truth.contact} at t={truth.t:.2f} s: the figures would be off")
    return truth


def cost_while_driving(sim: PybulletSimulator, call: Callable[[], object], clock: Callable[[], float]) -> float:
    """Mean time (s, by ``clock``) of ``call``, made once a control period while the robot drives on."""
    spent = 0.0
    for _ in range(SCANS):
        sim.step(CONTROL_PERIOD)
        start = clock()
        call()
        spent += clock() - start
    return spent / SCANS


def trial_calls(sim: PybulletSimulator, duration: float) -> dict[str, float]:
    """Mean CPU time (s) of ``observe``, of a control period's ``step`` calls and of ``ground_truth``, made
    as a trial makes them for ``duration`` (s) of sim time."""
    periods = round(duration / CONTROL_PERIOD)
    samples = round(CONTROL_PERIOD / RECORD_PERIOD)
    observe = step = ground_truth = 0.0
    for _ in range(periods):
        start = time.process_time()
        sim.observe()
        observe += time.process_time() - start
        for _ in range(samples):
            start = time.process_time()
            sim.step(RECORD_PERIOD)
            stepped = time.process_time()
            checked(sim.ground_truth())
            ground_truth += time.process_time() - stepped
            step += stepped - start
    return {"observe": observe / periods, "step": step / periods, "ground_truth": ground_truth / (periods * samples)}


PEOPLE = 20
TWENTY_PEOPLE = [
    {"id": "corridor", "count": 12, "start": {"area": [14.0, 9.4, 37.0, 10.6]},
     "waypoints": [[3.0, 10.0], [37.0, 10.0]]},
    {"id": "crossing", "count": 4, "start": {"area": [14.5, 4.5, 15.5, 7.5]},
     "waypoints": [[15.0, 14.5], [15.0, 5.5]]},
    {"id": "room", "count": 4, "start": {"area": [1.0, 12.0, 12.0, 18.5]},
     "goals": {"areas": [[1.0, 12.0, 12.0, 18.5]], "count": 6}},
]
"""Twenty people in the office: along the corridor, through the aligned doors at x = 15 m, and about the
north-west room (none in the south-west room the robot circles in)."""


def with_people(path: Path) -> WorldInstance:
    """The office with :data:`TWENTY_PEOPLE` as a variant of its own."""
    import yaml

    raw = yaml.safe_load(path.read_text())
    raw["variants"]["twenty_people"] = {"description": "twenty people", "people": TWENTY_PEOPLE}
    return parse_world(raw, path).instance("twenty_people")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cycle-ms", type=float, default=5.8, help="wall ms of a DWB trial's control period")
    args = parser.parse_args()
    path = Path(str(resources.files("lpbench_worlds") / "office.yaml"))
    world = load_world(path)
    params = SimulatorParams()
    sim = PybulletSimulator(params)
    sim.load(world.instance("static"), load_robot(), CIRCLE_START, seed=0)
    sim.apply(CIRCLE)

    start = time.process_time()
    sim.step(DRIVE_TIME)
    physics = time.process_time() - start
    checked(sim.ground_truth())

    start = time.process_time()
    for _ in range(round(DRIVE_TIME / RECORD_PERIOD)):
        sim.step(RECORD_PERIOD)
        checked(sim.ground_truth())
    recorded = time.process_time() - start

    calls = trial_calls(sim, DRIVE_TIME)

    def scan() -> object:
        return sim.lasers.scan(*sim.body.base_transform())

    scan_one_thread = cost_while_driving(sim, scan, time.process_time)
    sim.lasers.threads = 0  # the scan_threads: 0 setting, all cores; wall time, as CPU time adds threads up
    scan_all_cores = cost_while_driving(sim, scan, time.perf_counter)
    sim.lasers.threads = params.scan_threads
    checked(sim.ground_truth())

    sim.close()

    crowded = PybulletSimulator(params)
    crowded.load(with_people(path), load_robot(), CIRCLE_START, seed=0)
    crowded.apply(CIRCLE)
    crowded.step(DRIVE_TIME)
    people_calls = trial_calls(crowded, DRIVE_TIME)
    crowded.close()
    samples = round(CONTROL_PERIOD / RECORD_PERIOD)

    def per_period(c: dict[str, float]) -> float:
        return c["observe"] + c["step"] + samples * c["ground_truth"]

    extra = per_period(people_calls) - per_period(calls)

    print(f"world: {world.name} ({len(world.obstacles)} obstacles)")
    print(f"physics_rate: {params.physics_rate:g} Hz")
    print(f"real_time_factor_physics: {DRIVE_TIME / physics:.1f} x")
    print(f"real_time_factor_with_ground_truth_at_80hz: {DRIVE_TIME / recorded:.1f} x")
    print(f"step_per_control_period: {calls['step'] * 1e3:.3f} ms ({CONTROL_PERIOD * 1e3:g} ms of physics, driving)")
    print(f"ground_truth: {calls['ground_truth'] * 1e3:.3f} ms (per call, driving)")
    print(f"observe: {calls['observe'] * 1e3:.3f} ms (per call, driving)")
    rays = sim.lasers.ray_count
    print(f"scan_both_lasers: {scan_one_thread * 1e3:.3f} ms ({rays} rays, one thread, CPU time, driving)")
    print(f"scan_both_lasers_all_cores: {scan_all_cores * 1e3:.3f} ms (wall time, {os.cpu_count()} cores)")
    print(f"people_{PEOPLE}.step_per_control_period: {people_calls['step'] * 1e3:.3f} ms (driving)")
    print(f"people_{PEOPLE}.ground_truth: {people_calls['ground_truth'] * 1e3:.3f} ms (per call, driving)")
    print(f"people_{PEOPLE}.observe: {people_calls['observe'] * 1e3:.3f} ms (per call, driving)")
    print(f"people_{PEOPLE}.real_time_factor_simulator: {CONTROL_PERIOD / per_period(people_calls):.1f} x "
          f"(without people {CONTROL_PERIOD / per_period(calls):.1f} x)")
    print(f"people_{PEOPLE}.extra_per_control_period: {extra * 1e3:.3f} ms")
    print(f"people_{PEOPLE}.share_of_trial_wall_time: {100.0 * extra / (args.cycle_ms * 1e-3 + extra):.1f} % "
          f"(of a {args.cycle_ms:g} ms control period)")


if __name__ == "__main__":
    main()
