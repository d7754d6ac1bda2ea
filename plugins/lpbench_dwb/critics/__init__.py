"""The trajectory critics of nav2's dwb_critics, by the names a ``critics`` list uses."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint
from lpbench_core.names import unknown_name_message

from .base import Critic, Frame, Verdict
from .goal import RotateToGoalCritic
from .map_grid import GoalAlignCritic, GoalDistCritic, PathAlignCritic, PathDistCritic
from .motion import OscillationCritic, PreferForwardCritic, TwirlingCritic
from .obstacles import BaseObstacleCritic, ObstacleFootprintCritic

CRITICS: dict[str, type[Critic]] = {
    "BaseObstacle": BaseObstacleCritic,
    "ObstacleFootprint": ObstacleFootprintCritic,
    "GoalAlign": GoalAlignCritic,
    "PathAlign": PathAlignCritic,
    "PathDist": PathDistCritic,
    "GoalDist": GoalDistCritic,
    "RotateToGoal": RotateToGoalCritic,
    "Oscillation": OscillationCritic,
    "PreferForward": PreferForwardCritic,
    "Twirling": TwirlingCritic,
}


def make_critics(names: Sequence[str], params: Mapping[str, Any], footprint: Footprint) -> list[Critic]:
    """The critics named in ``names``, in that order (the order nav2 scores them in)."""
    if isinstance(names, str) or not names:
        raise UserError("dwb: critics must be a non-empty list of critic names")
    if len(set(names)) != len(names):
        raise UserError(f"dwb: critics lists a critic twice: {list(names)}")
    for name in names:
        if name not in CRITICS:
            raise UserError(unknown_name_message("dwb critic", str(name), CRITICS))
    return [CRITICS[name](name, params, footprint) for name in names]


__all__ = ["CRITICS", "Critic", "Frame", "Verdict", "make_critics"]
