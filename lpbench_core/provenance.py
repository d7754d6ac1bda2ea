"""What a trial ran with: the components and the distributions that provided them, package versions and
the machine. Stored with every trial, so (scenario, versions) reproduces it."""

from __future__ import annotations

import os
import platform
from importlib import metadata
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .registry import Registry
    from .scenario import Scenario

VERSIONED = ("lpbench", "numpy", "pybullet", "casadi", "ompl", "python-fcl", "pluggy", "pandas")
"""Distributions whose version is stored with every trial, besides those of the components it used."""


def package_versions(extra: tuple[str, ...] = ()) -> dict[str, str]:
    """Installed versions of lpbench, its engines and ``extra`` distributions (plugins)."""
    out = {}
    for name in dict.fromkeys(VERSIONED + extra):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def machine_info() -> dict[str, Any]:
    return {
        "node": platform.node(),
        "system": f"{platform.system()} {platform.release()}",
        "machine": platform.machine(),
        "processor": platform.processor(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
    }


def component_origins(registry: Registry, scenario: Scenario, metrics: list[str]) -> dict[str, Any]:
    """Each component of ``scenario`` with the plugin, distribution and version that provided it:
    ``{"simulator": {...}, "global_planner": {...}, "local_planner": {...}, "world": {...},
    "metrics": [{...}, ...]}``, each ``{"name", "plugin", "distribution", "version"}``."""

    def origin(kind: Any, name: str) -> dict[str, str]:
        info = registry.origin(kind, name)
        return {"name": name, "plugin": info.name, "distribution": info.distribution, "version": info.version}

    return {
        "simulator": origin("simulator", scenario.simulator.plugin),
        "global_planner": origin("global_planner", scenario.global_planner.plugin),
        "local_planner": origin("local_planner", scenario.local_planner.plugin),
        "world": origin("world", scenario.world),
        "metrics": [origin("metric", name) for name in metrics],
    }


def trial_versions(components: dict[str, Any]) -> dict[str, str]:
    """:func:`package_versions` with every distribution that provided one of ``components``
    (as :func:`component_origins` gives them) added; plugins loaded as bare modules have none."""
    entries = [components[k] for k in ("simulator", "global_planner", "local_planner", "world")]
    entries += components["metrics"]
    return package_versions(tuple(e["distribution"] for e in entries))
