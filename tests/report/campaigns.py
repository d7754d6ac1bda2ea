"""The small campaigns the report tests (and ``benchmarks/report_build.py``) build a report of.

It runs the core's in-test components (kinematic simulator, straight-line global planner, go-to-goal
local planner, the ``line`` world) in-process, with every installed plugin loaded too, so that the
bundled metrics compute the paper's values on its traces. Scenario ``A`` is open; in the second one an
unmapped wall stands across the route, so every trial there ends in a collision.

The simulator's localisation is :data:`LOCALISATION_OFFSET` ahead of the truth, so that the goal checker's
threshold (localised x = 6 - 0.25 m) falls between control cycles at both speeds, and its 1 mm noise cannot
move an arrival from one cycle to the next: every open trial arrives at the same time.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

from lpbench_core.campaign import parse_campaign
from lpbench_core.executor import InProcessExecutor, run_campaign
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore

from tests.core.fakes import FAKE

LOCALISATION_OFFSET = 0.0125
"""m the localisation is ahead of the truth in x: a quarter of a 0.05 s cycle at 1 m/s, half of one at 0.5 m/s."""


def fake_campaign(folder: Path, *, trials: int = 6, scenarios: tuple[str, str] = ("A", "A'"),
                  planners: tuple[str, str] = ("fast", "slow"), speeds: tuple[float, float] = (1.0, 0.5)) -> Registry:
    """Run the campaign into ``folder``: two scenarios (open, walled) x two planners (``speeds``, m/s)."""
    registry = Registry.load([FAKE])
    open_label, walled_label = scenarios
    fast, slow = planners
    spec = {
        "name": "report-test",
        "base_seed": 7,
        "trials": trials,
        "scenarios": [{"label": open_label, "world": "line"},
                      {"label": walled_label, "world": "line", "variant": "wall"}],
        "planners": {fast: {"plugin": "gotogoal", "params": {"speed": speeds[0]}},
                     slow: {"plugin": "gotogoal", "params": {"speed": speeds[1]}}},
        "simulator": {"plugin": "kinematic", "params": {"localisation_offset": LOCALISATION_OFFSET}},
        "global_planner": "straight",
        "settings": {"stuck_window": 0.5},
    }
    campaign = parse_campaign(spec, registry)
    with ResultsStore(folder) as store:
        run_campaign(campaign, registry, store, InProcessExecutor(registry))
    return registry


CROWD_CAMPAIGN = {
    "name": "crowd-report-test",
    "base_seed": 5,
    "trials": 1,
    "scenarios": [{"label": "W", "world": "warehouse", "variant": "static", "task": "restock"},
                  {"label": "W-crowd", "world": "warehouse", "variant": "crowd", "task": "restock"}],
    "planners": {"dwb": {"plugin": "dwb"}, "teb": {"plugin": "teb"}},
}
"""A real campaign with people in one scenario only: the warehouse's shortest task, 11 m out of the staging
area into the top aisle, without people and with the seven of its ``crowd`` variant (three pickers walk the
second aisle, two workers the third, two move about the staging area), each bundled planner once. Some 15 s
on two cores."""


def crowd_campaign(folder: Path) -> Path:
    """Run :data:`CROWD_CAMPAIGN` with ``lpbench run`` into ``folder`` as a user would (which writes the
    report and every trial's page there too); returns the campaign file it wrote beside the folder."""
    spec = folder.parent / f"{folder.name}.yaml"
    spec.write_text(yaml.safe_dump(CROWD_CAMPAIGN, sort_keys=False), encoding="utf-8")
    subprocess.run([sys.executable, "-m", "lpbench_core", "run", str(spec), "--out", str(folder), "--workers", "2"],
                   check=True, capture_output=True, text=True, timeout=900)
    return spec


CAMPAIGNS = Path(__file__).resolve().parents[2] / "campaigns"
BARN_WORLDS = ("barn_0000", "barn_0004", "barn_0037", "barn_0039", "barn_0046", "barn_0047")
"""Six of the shipped BARN worlds (campaigns/barn_worlds), enough for a report by difficulty in three bins:
from the easiest quarter to the hardest, with quick trials, and in three of them one planner reaches the
goal and the other does not (at barn.yaml's seeds, first trial: DWB does, TEB does not)."""


def barn_campaign(folder: Path) -> Path:
    """Run ``campaigns/barn.yaml`` on :data:`BARN_WORLDS`, one trial each, with ``lpbench run`` into
    ``folder`` (which writes the report there too); returns the campaign file it wrote beside the folder."""
    spec = yaml.safe_load((CAMPAIGNS / "barn.yaml").read_text(encoding="utf-8"))
    spec |= {"trials": 1, "worlds": [str(CAMPAIGNS / "barn_worlds")],
             "scenarios": [{"world": world, "variant": "static"} for world in BARN_WORLDS]}
    path = folder.parent / f"{folder.name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False), encoding="utf-8")
    subprocess.run([sys.executable, "-m", "lpbench_core", "run", str(path), "--out", str(folder), "--workers", "2"],
                   check=True, capture_output=True, text=True, timeout=1800)
    return path
