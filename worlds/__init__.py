"""The bundled world pack: every ``*.yaml`` world file in this folder (format: ``docs/worlds.md``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from lpbench_core.components import WorldComponent, world_file
from lpbench_core.hookspecs import hookimpl

DESCRIPTIONS = {
    "playground": "open yard with scattered obstacles (the paper's A)",
    "office": "rooms, doors, corridors and furniture (the paper's B)",
    "warehouse": "shelf rows and pallets (the paper's C)",
}


@hookimpl
def lpbench_worlds() -> list[WorldComponent]:
    folder = Path(str(resources.files(__name__)))
    return [world_file(p, DESCRIPTIONS.get(p.stem, "")) for p in sorted(folder.glob("*.yaml"))]
