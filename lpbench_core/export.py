"""``lpbench export``: stored trials written in formats other tools read (MCAP for Foxglove and ROS 2).

Each trial goes into a file of its own, named as its trial page is (``trial-<key>-<hash>.mcap``). The
exporter's library is imported when a trial is exported, not with the CLI.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

from . import results
from .errors import UserError
from .names import unknown_name_message
from .registry import Registry
from .results import TRIALS_DIR, trial_file_name
from .robot import load_robot
from .scenario import Scenario

Writer = Callable[..., dict[str, int]]
"""``writer(trace, path, robot=..., instance=..., key=...)``: writes one trial, returns messages per topic."""


def _mcap_writer() -> Writer:
    from .mcap_export import write_mcap

    return write_mcap


FORMATS: dict[str, tuple[str, Callable[[], Writer]]] = {"mcap": (".mcap", _mcap_writer)}
"""Format name -> (file suffix, the function that loads its writer)."""


def export(folder: Path, fmt: str, registry: Registry, key: str | None = None, out: Path | None = None) -> list[Path]:
    """Write the trial ``key`` of the results in ``folder`` to the file ``out``, or, without ``key``, every
    stored trial into the folder ``out``; by default into ``folder/trials``. Returns the files written."""
    if fmt not in FORMATS:
        raise UserError(unknown_name_message("export format", fmt, list(FORMATS)))
    suffix, load = FORMATS[fmt]
    with results.open(folder) as stored:
        trials = stored.trials
        keys = list(trials["key"])
        if key is not None and key not in keys:
            raise UserError(f"{folder}: {unknown_name_message('trial', key, keys)}")
        chosen = trials[trials["key"] == key] if key is not None else trials
        writer = load()
        written = []
        for trial_id, row in chosen.iterrows():
            if key is not None and out is not None:
                target = out
            else:
                target = (out or Path(folder) / TRIALS_DIR) / trial_file_name(str(row["key"]), suffix)
            scenario = Scenario.from_dict(json.loads(row["scenario"]))
            writer(stored.trace(int(trial_id)), target, robot=load_robot(scenario.robot, scenario.payload_mass),
                   instance=registry.scene(scenario.world, scenario.variant), key=str(row["key"]))
            written.append(target)
    return written
