"""Registers the pybullet simulator with lpbench."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict
from typing import TYPE_CHECKING, Any

from lpbench_core.components import SimulatorComponent
from lpbench_core.hookspecs import hookimpl

from .params import SimulatorParams

if TYPE_CHECKING:
    from .sim import PybulletSimulator


def make_simulator(params: Mapping[str, Any]) -> PybulletSimulator:
    """The simulator for ``params`` (the defaults below updated with the user's values)."""
    from .sim import PybulletSimulator

    return PybulletSimulator(SimulatorParams(**params))


def check_simulator(params: Mapping[str, Any]) -> None:
    """The simulator's rules for its parameters (a :class:`UserError` naming the first broken one)."""
    SimulatorParams(**params)


@hookimpl
def lpbench_simulators() -> list[SimulatorComponent]:
    return [
        SimulatorComponent(
            name="pybullet",
            factory=make_simulator,
            description="pybullet rigid-body physics: wheel-driven base, servoed arm, ray-cast lasers, seeded noise",
            defaults=asdict(SimulatorParams()),
            module="lpbench_pybullet.sim",
            check=check_simulator,
        )
    ]
