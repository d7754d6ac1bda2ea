"""Speed of the pybullet simulator in the office world: physics real-time factor and laser scan cost.

Run ``python benchmarks/sim_speed.py``. Prints ``name: value unit`` lines. Times are the process's CPU
time (the physics is single-threaded), so other load on the machine changes them little. Scans and
observations are timed once a control period while the robot drives a 1 m circle in the first room, as a
trial takes them.
"""

from __future__ import annotations

import os
import time
from importlib import resources
from pathlib import Path
from typing import Callable

from lpbench_pybullet.params import SimulatorParams
from lpbench_pybullet.sim import PybulletSimulator

from lpbench_core.geometry import Twist
from lpbench_core.robot import load_robot
from lpbench_core.worlds import load_world

DRIVE_TIME = 20.0
SCANS = 500
RECORD_PERIOD = 0.0125
CONTROL_PERIOD = 0.05


def cost_while_driving(sim: PybulletSimulator, call: Callable[[], object], clock: Callable[[], float]) -> float:
    """Mean time (s, by ``clock``) of ``call``, made once a control period while the robot drives on, as a
    trial makes it (so each scan starts from where the previous one reached)."""
    spent = 0.0
    for _ in range(SCANS):
        sim.step(CONTROL_PERIOD)
        start = clock()
        call()
        spent += clock() - start
    return spent / SCANS


def main() -> None:
    world = load_world(Path(str(resources.files("lpbench_worlds") / "office.yaml")))
    task = world.task(None)
    params = SimulatorParams()
    sim = PybulletSimulator(params)
    sim.load(world.instance("static"), load_robot(), task.start, seed=0)
    sim.apply(Twist(vx=0.5, wz=0.5))

    start = time.process_time()
    sim.step(DRIVE_TIME)
    physics = time.process_time() - start

    start = time.process_time()
    for _ in range(round(DRIVE_TIME / RECORD_PERIOD)):
        sim.step(RECORD_PERIOD)
        sim.ground_truth()
    recorded = time.process_time() - start

    def scan() -> object:
        return sim.lasers.scan(*sim.body.base_transform())

    scan_one_thread = cost_while_driving(sim, scan, time.process_time)
    sim.lasers.threads = 0  # the scan_threads: 0 setting, all cores; wall time, as CPU time adds threads up
    scan_all_cores = cost_while_driving(sim, scan, time.perf_counter)
    sim.lasers.threads = params.scan_threads
    observe = cost_while_driving(sim, sim.observe, time.process_time)

    sim.close()

    print(f"world: {world.name} ({len(world.obstacles)} obstacles)")
    print(f"physics_rate: {params.physics_rate:g} Hz")
    print(f"real_time_factor_physics: {DRIVE_TIME / physics:.1f} x")
    print(f"real_time_factor_with_ground_truth_at_80hz: {DRIVE_TIME / recorded:.1f} x")
    print(f"scan_both_lasers: {scan_one_thread * 1e3:.3f} ms ({sim.lasers.ray_count} rays, one thread, CPU time, driving)")
    print(f"scan_both_lasers_all_cores: {scan_all_cores * 1e3:.3f} ms (wall time, {os.cpu_count()} cores)")
    print(f"observe: {observe * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
