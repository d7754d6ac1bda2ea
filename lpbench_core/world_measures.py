"""The difficulty measures a generated world carries (``lpbench_core.generate`` measures and writes them):
their names, units and which way each makes a world harder, reading them back from a world file, and one
combined difficulty over a set of worlds. It imports neither the generators nor scipy, so that a trial and
the command line can read a world's measures without loading them.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Mapping, Sequence

import numpy as np
import yaml

from .errors import UserError

if TYPE_CHECKING:
    from .worlds import World

NAMES = ("distance_to_closest_obstacle", "average_visibility", "dispersion", "characteristic_dimension",
         "tortuosity", "route_length")
"""The measures in BARN's order (its ``metrics_files``), then the route length."""
UNITS = {"distance_to_closest_obstacle": "m", "average_visibility": "m", "dispersion": "1",
         "characteristic_dimension": "m", "tortuosity": "1", "route_length": "m"}
HARDER_WHEN = {"distance_to_closest_obstacle": "smaller", "average_visibility": "smaller", "dispersion": "larger",
               "characteristic_dimension": "smaller", "tortuosity": "larger", "route_length": "larger"}
"""Which way each measure makes a world harder."""

_MEASURE = re.compile(r"^#\s+(\w+):\s+(\S+)")


def read_difficulty(path: Path | str) -> dict[str, float]:
    """The measures a generated world file carries, by name (:data:`NAMES`), from its ``difficulty`` key or
    its comment block; a :class:`UserError` when it carries none."""
    path = Path(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    out: dict[str, float] = {}
    if "difficulty:" in lines:
        data = yaml.safe_load("\n".join(lines))
        out = {k: float(v) for k, v in (data.get("difficulty") or {}).items()}
    elif "# difficulty:" in lines:
        for line in lines[lines.index("# difficulty:") + 1:]:
            match = _MEASURE.match(line)
            if not match or not line.startswith("#   "):
                break
            out[match.group(1)] = float(match.group(2))
    if set(NAMES) - set(out):
        raise UserError(f"{path}: carries no difficulty measures (not a generated world?)")
    return {name: out[name] for name in NAMES}


def carried_difficulty(world: World) -> dict[str, float]:
    """The difficulty measures ``world``'s file carries (a generated world's), by name; none for another."""
    if world.source is None:
        return {}
    try:
        return read_difficulty(world.source)
    except UserError:  # a world file of another kind carries none
        return {}


def z_scores(rows: Sequence[Mapping[str, float]], names: Iterable[str] = NAMES[:5]) -> list[dict[str, float]]:
    """Each row's measures as BARN normalises them over its dataset (``normalize_metrics.py``):
    (value - mean) / standard deviation over ``rows``, by name; 0 where every row has the same value."""
    out: list[dict[str, float]] = [{} for _ in rows]
    for name in names:
        values = np.array([row[name] for row in rows], dtype=float)
        spread = float(values.std())
        for k, v in enumerate(values):
            out[k][name] = float((v - values.mean()) / spread) if spread > 0.0 else 0.0
    return out


def combined_difficulty(rows: Sequence[Mapping[str, float]]) -> list[float]:
    """One difficulty per row: the mean of BARN's five measures as :func:`z_scores` over ``rows``, each
    signed so that larger is harder (:data:`HARDER_WHEN`). Dimensionless; 0 is the set's average world."""
    names = NAMES[:5]
    signs = {name: 1.0 if HARDER_WHEN[name] == "larger" else -1.0 for name in names}
    return [float(np.mean([signs[name] * z[name] for name in names])) for z in z_scores(rows, names)]
