"""A scenario: everything one trial depends on, so that (scenario, versions) reproduces the trace."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any, Literal, Mapping

from .errors import UserError
from .names import unknown_name_message

ReplanPolicy = Literal["never", "on_failure", "on_blocked", "rate"]
REPLAN_POLICIES = ("never", "on_failure", "on_blocked", "rate")


@dataclass(frozen=True)
class RunSettings:
    """How the runner drives and judges a trial. Rates in Hz, times in sim seconds unless noted.

    - ``control_rate``: local-planner calls per second; ``record_rate``: ground-truth samples per second
      (a whole multiple of the control rate).
    - ``xy_goal_tolerance`` (m), ``yaw_goal_tolerance`` (rad): the goal checker shared by every planner.
      It judges the localised pose at each control cycle, as nav2's goal checker does: the trial ends
      where the robot believes it has arrived, and ``final_position_accuracy`` measures the truth.
    - ``timeout``: sim time allowed from goal received; ``stuck_window``/``stuck_distance``: a base that
      moves less than ``stuck_distance`` (m) for ``stuck_window`` seconds is stuck.
    - ``progress_window``/``progress_distance``: a base that moves less than ``progress_distance`` (m) in
      ``progress_window`` seconds makes no progress, which counts as a local-planner failure (as nav2's
      progress checker does): the runner replans, unless ``replan`` is ``never``.
    - ``planner_budget``: wall seconds one local-planner call may take.
    - ``replan``: ``never``; ``on_failure`` (when the local planner finds no command); ``on_blocked``
      (on failure, and when a check every ``1/path_check_rate`` s finds a scan return closer to the path
      ahead than the footprint's inscribed radius, as nav2's IsPathValid finds inscribed cost on it; a
      replan that finds no path then keeps the old one); or ``rate`` (every ``1/replan_rate`` s, and on
      failure). At most ``max_replans`` replans.
    - ``backup_distance`` (m), ``backup_speed`` (m/s): when a replan fails, the robot backs up this far
      (as nav2's BackUp recovery) and the runner tries once more; 0 disables it.
    - ``latency``: ``lockstep`` (physics waits for the planner), ``measured`` (each call's compute time
      is charged as command delay), or a fixed delay in seconds. Delays are rounded up to the record period.
    """

    control_rate: float = 20.0
    record_rate: float = 80.0
    xy_goal_tolerance: float = 0.25
    yaw_goal_tolerance: float = 0.25
    timeout: float = 240.0
    stuck_window: float = 15.0
    stuck_distance: float = 0.1
    progress_window: float = 8.0
    progress_distance: float = 0.3
    planner_budget: float = 2.0
    replan: ReplanPolicy = "on_blocked"
    replan_rate: float = 0.5
    path_check_rate: float = 1.0
    max_replans: int = 20
    backup_distance: float = 0.3
    backup_speed: float = 0.1
    latency: str | float = "lockstep"

    def __post_init__(self) -> None:
        for name in ("control_rate", "record_rate", "timeout", "planner_budget", "stuck_window", "replan_rate",
                     "path_check_rate", "progress_window", "backup_speed"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise UserError(f"run setting {name!r} must be a positive number, got {value!r}")
        ratio = self.record_rate / self.control_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise UserError(
                f"record_rate ({self.record_rate} Hz) must be a whole multiple of control_rate ({self.control_rate} Hz)"
            )
        if self.replan not in REPLAN_POLICIES:
            raise UserError(unknown_name_message("replan policy", str(self.replan), REPLAN_POLICIES))
        if isinstance(self.latency, str):
            if self.latency not in ("lockstep", "measured"):
                raise UserError(f"latency must be 'lockstep', 'measured' or seconds, got {self.latency!r}")
        elif not math.isfinite(self.latency) or self.latency < 0:
            raise UserError(f"latency must be a non-negative number of seconds, got {self.latency!r}")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> RunSettings:
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise UserError(unknown_name_message("run setting", key, known))
        try:
            return cls(**data)
        except TypeError as exc:
            raise UserError(f"run settings: {exc}") from None

    @property
    def control_period(self) -> float:
        return 1.0 / self.control_rate

    @property
    def samples_per_cycle(self) -> int:
        return round(self.record_rate / self.control_rate)


@dataclass(frozen=True)
class ComponentConfig:
    """A component by plugin name with the user's parameter values (merged with defaults at run time).

    ``label`` names the configuration in tables (e.g. ``dwb-slow``); it defaults to the plugin name.
    """

    plugin: str
    params: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""

    @property
    def name(self) -> str:
        return self.label or self.plugin


@dataclass(frozen=True)
class Scenario:
    """One trial's inputs: where, what task, which components with which parameters, which seed."""

    world: str
    variant: str
    local_planner: ComponentConfig
    task: str | None = None
    global_planner: ComponentConfig = ComponentConfig("ompl")
    simulator: ComponentConfig = ComponentConfig("pybullet")
    seed: int = 0
    settings: RunSettings = RunSettings()
    robot: str | None = None
    payload_mass: float | None = None
    metrics: tuple[str, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["metrics"] = list(self.metrics) if self.metrics is not None else None
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        def component(d: Mapping[str, Any]) -> ComponentConfig:
            return ComponentConfig(d["plugin"], dict(d.get("params", {})), d.get("label", ""))

        metrics = data.get("metrics")
        return cls(
            world=data["world"],
            variant=data["variant"],
            local_planner=component(data["local_planner"]),
            task=data.get("task"),
            global_planner=component(data.get("global_planner", {"plugin": "ompl"})),
            simulator=component(data.get("simulator", {"plugin": "pybullet"})),
            seed=int(data.get("seed", 0)),
            settings=RunSettings.from_mapping(data.get("settings", {})),
            robot=data.get("robot"),
            payload_mass=data.get("payload_mass"),
            metrics=tuple(metrics) if metrics is not None else None,
        )
