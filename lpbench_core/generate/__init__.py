"""Generated worlds: BARN-style obstacle fields, offices and warehouses, each world a file in the world
format (``docs/worlds.md``) with one task whose route for the robot's footprint is guaranteed, an
``unmapped`` variant, and BARN's difficulty measures (``docs/generated_worlds.md``).

For the command line and campaigns:

- :func:`generate` (kind, count, seed, robot) -> the worlds; :func:`write_worlds` puts them in a directory
  as ``<name>.yaml`` with an ``index.json`` (one row per world: parameters, measures, route lengths);
- :func:`import_barn` turns BARN's published 30 x 30 grids into worlds of this format;
- :func:`world_components` registers the worlds of such a directory with lpbench's registry.

The same kind, count, seed and footprint give the same files, byte for byte; world ``k`` is the same
whatever the count.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from lpbench_core.components import WorldComponent, world_file
from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint
from lpbench_core.names import unknown_name_message
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.world_measures import NAMES, carried_difficulty, read_difficulty

from .barn import barn_grid, barn_layout, describe_field, make_barn
from .build import Maker, generate_one, world_from_layout
from .cspace import MARGIN
from .difficulty import Difficulty, world_difficulty
from .office import make_office
from .warehouse import make_warehouse
from .world import GeneratedWorld

__all__ = ["KINDS", "GeneratedWorld", "Difficulty", "NAMES", "generate", "write_worlds", "import_barn",
           "read_difficulty", "read_index", "world_components", "world_difficulty", "INDEX", "carried_difficulty"]

KINDS: dict[str, Maker] = {"barn": make_barn, "office": make_office, "warehouse": make_warehouse}
"""The generators by kind (each also has a fixed code in the seeds: :data:`~.build.KIND_CODES`)."""
INDEX = "index.json"
"""The file of a directory of generated worlds that lists them."""
MAX_COUNT = 100_000


def footprint_of(robot: RobotModel | Footprint | None) -> Footprint:
    """The footprint of ``robot`` (the bundled MiR100 when ``None``)."""
    if robot is None:
        return load_robot().footprint
    return robot if isinstance(robot, Footprint) else robot.footprint


def generate(kind: str, count: int, seed: int, robot: RobotModel | Footprint | None = None,
             margin: float = MARGIN, first: int = 0) -> list[GeneratedWorld]:
    """Worlds ``first`` to ``first + count - 1`` of ``kind`` under ``seed``, named ``<kind>_<index:04d>``,
    for ``robot``'s footprint, grown by ``margin`` (m) wherever routes are checked. A :class:`UserError` for
    an unknown kind, a count below 1 or a negative seed."""
    if kind not in KINDS:
        raise UserError(unknown_name_message("world kind", kind, list(KINDS)))
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_COUNT:
        raise UserError(f"--count must be a whole number from 1 to {MAX_COUNT}, got {count!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"--seed must be a whole number >= 0, got {seed!r}")
    if isinstance(first, bool) or not isinstance(first, int) or first < 0:
        raise UserError(f"the first world's index must be a whole number >= 0, got {first!r}")
    _check_margin(margin)
    footprint = footprint_of(robot)
    return [generate_one(kind, KINDS[kind], seed, index, footprint, margin) for index in range(first, first + count)]


def _check_margin(margin: float) -> None:
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not 0.0 <= margin <= 1.0:
        raise UserError(f"the margin must be a number from 0 to 1 m, got {margin!r}")


def import_barn(grids: Sequence[NDArray[Any] | Path | str] | NDArray[Any] | Path | str,
                robot: RobotModel | Footprint | None = None, names: Sequence[str] | None = None,
                cell: float | None = None, margin: float = MARGIN, seed: int = 0) -> list[GeneratedWorld]:
    """Worlds of BARN's published grids (one, or a list, of arrays or ``.npy`` files; 1 = obstacle; BARN's
    layout: see :mod:`.barn`), named ``names`` or ``barn_import_<file stem or k>``, scaled to ``robot``'s
    footprint (``cell`` m per grid cell; default :func:`~.difficulty.barn_cell`). The ``unmapped``
    variant's obstacles are drawn from ``seed`` and the grid's bytes. A :class:`UserError` names a grid
    that is not one, or leaves the footprint no route."""
    if isinstance(grids, (str, Path, np.ndarray)):
        grids = [grids]
    _check_margin(margin)
    footprint = footprint_of(robot)
    if names is not None and len(names) != len(grids):
        raise UserError(f"import-barn: {len(names)} names for {len(grids)} grids")
    worlds = []
    for k, source in enumerate(grids):
        field = barn_grid(source)
        where = str(source) if isinstance(source, (str, Path)) else f"grid {k}"
        name = names[k] if names is not None else (
            f"barn_import_{Path(source).stem}" if isinstance(source, (str, Path)) else f"barn_import_{k:04d}")
        layout = barn_layout(field, footprint, margin, cell, f"BARN grid {Path(where).name} ({describe_field(field)})",
                             {"source": Path(where).name})
        digest = int.from_bytes(hashlib.sha256(np.packbits(field).tobytes() + bytes(field.shape)).digest()[:8], "big")
        rng = np.random.default_rng(np.random.SeedSequence([seed, digest]))
        world = world_from_layout(layout, rng, name, "barn_import", seed, k, 0, footprint, margin)
        if world is None:
            raise UserError(f"{where}: this BARN grid leaves the robot's footprint no route from the start to the "
                            f"goal at {layout.parameters['cell']:g} m a cell (or no room for an unmapped obstacle)")
        worlds.append(world)
    return worlds


def write_worlds(worlds: Iterable[GeneratedWorld], out: Path | str, overwrite: bool = False) -> list[Path]:
    """Write each world to ``out/<name>.yaml`` and the list of them to ``out/index.json`` (creating
    ``out``; rows of other worlds already in the index are kept). A world file already there with other
    contents is a :class:`UserError` and nothing is written, unless ``overwrite``. Returns the world
    files' paths."""
    out = Path(out)
    worlds = list(worlds)
    names = [w.name for w in worlds]
    if len(set(names)) != len(names):
        raise UserError(f"{out}: two generated worlds would have the same name")
    texts = {out / w.file_name: w.text() for w in worlds}
    clash = sorted(str(p) for p, t in texts.items() if p.exists() and p.read_text(encoding="utf-8") != t)
    if clash and not overwrite:
        raise UserError(f"{out}: {clash[0]} exists with other contents; choose another --out or remove it")
    rows = read_index(out) if (out / INDEX).exists() else []
    out.mkdir(parents=True, exist_ok=True)
    for path, body in texts.items():
        path.write_text(body, encoding="utf-8")
    by_name = {row["name"]: row for row in rows}
    by_name.update({w.name: w.index_row() for w in worlds})
    index = {"format": "lpbench generated worlds 1", "measures": list(NAMES),
             "worlds": [by_name[n] for n in sorted(by_name)]}
    (out / INDEX).write_text(json.dumps(index, indent=1, sort_keys=False) + "\n", encoding="utf-8")
    return list(texts)


def read_index(directory: Path | str) -> list[dict[str, Any]]:
    """The rows of a directory's ``index.json`` (:func:`write_worlds`); a :class:`UserError` when it has none
    or it is not one."""
    path = Path(directory) / INDEX
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return list(data["worlds"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UserError(f"{path}: not an index of generated worlds ({type(exc).__name__}: {exc})") from exc


def world_components(directory: Path | str) -> list[WorldComponent]:
    """One registry descriptor per world file of a directory (``--worlds DIR``), by name; the worlds of a
    directory of generated worlds (one with an ``index.json``) are described by their kind and measures."""
    indexed = (Path(directory) / INDEX).is_file()
    rows = {row["file"]: row for row in read_index(directory)} if indexed else {}
    out = []
    for path in sorted(Path(directory).glob("*.yaml")):
        row = rows.get(path.name)
        text = ""
        if row is not None:
            d = row["difficulty"]
            text = (f"generated {row['kind']}: route {row['route_length']:g} m, tortuosity {d['tortuosity']:.2f}, "
                    f"dispersion {d['dispersion']:.1f}, characteristic dimension {d['characteristic_dimension']:.2f} m")
        out.append(world_file(path, text))
    return out

