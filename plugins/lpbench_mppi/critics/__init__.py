"""nav2 MPPI's critics by name, built from the planner's flat parameters; one module per family."""

from __future__ import annotations

from typing import Any, Callable, Mapping, Protocol

from lpbench_core.costmap import CostmapSettings
from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Footprint

from ..motion import Constraints
from .base import CriticData, CriticParams
from .cost import CostCritic
from .goal import GoalAngleCritic, GoalCritic
from .obstacles import ObstaclesCritic
from .path import PathAlignCritic, PathAngleCritic, PathFollowCritic
from .velocity import ConstraintCritic, PreferForwardCritic, TwirlingCritic, VelocityDeadbandCritic

__all__ = ["Critic", "CriticData", "CriticParams", "make_critics", "CRITICS"]


class Critic(Protocol):
    """Scores a batch: (B,) costs to add (``None`` when it does not apply this cycle)."""

    name: str
    params: CriticParams

    def score(self, data: CriticData) -> FloatArray | None: ...


Builder = Callable[[Mapping[str, Any], Constraints, Footprint, CostmapSettings], Critic]

CRITICS: dict[str, Builder] = {
    "ConstraintCritic": lambda p, c, f, s: ConstraintCritic(p, c),
    "CostCritic": lambda p, c, f, s: CostCritic(p, f, s),
    "ObstaclesCritic": lambda p, c, f, s: ObstaclesCritic(p, f, s),
    "GoalCritic": lambda p, c, f, s: GoalCritic(p),
    "GoalAngleCritic": lambda p, c, f, s: GoalAngleCritic(p),
    "PathAlignCritic": lambda p, c, f, s: PathAlignCritic(p),
    "PathFollowCritic": lambda p, c, f, s: PathFollowCritic(p),
    "PathAngleCritic": lambda p, c, f, s: PathAngleCritic(p, c.vx_min),
    "PreferForwardCritic": lambda p, c, f, s: PreferForwardCritic(p),
    "TwirlingCritic": lambda p, c, f, s: TwirlingCritic(p),
    "VelocityDeadbandCritic": lambda p, c, f, s: VelocityDeadbandCritic(p),
}
"""Every critic of nav2's MPPI controller."""


def make_critics(names: list[str], params: Mapping[str, Any], constraints: Constraints, footprint: Footprint,
                 costmap: CostmapSettings) -> list[Critic]:
    """The enabled critics named in ``names``, in that order (nav2 scores them in the order listed)."""
    critics = []
    for name in names:
        if name not in CRITICS:
            raise UserError(f"mppi: unknown critic {name!r}; choose from {', '.join(CRITICS)}")
        critic = CRITICS[name](params, constraints, footprint, costmap)
        if critic.params.enabled:
            critics.append(critic)
    return critics
