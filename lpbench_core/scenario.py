"""A scenario: everything one trial depends on, so that (scenario, versions) reproduces the trace."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any, Literal, Mapping

from .errors import UserError
from .recoveries import RECOVERIES
from .schema import Either, Fields, Flag, Key, ListOf, Number, Text

ReplanPolicy = Literal["never", "on_failure", "on_blocked", "rate"]
REPLAN_POLICIES = ("never", "on_failure", "on_blocked", "rate")
InitialPath = Literal["scenario", "trial"]
INITIAL_PATHS = ("scenario", "trial")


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
    - ``planner_budget``: CPU seconds one local-planner call may take (the trial process's CPU time, so
      that other jobs on the machine cannot end a trial).
    - ``replan``: ``never``; ``on_failure`` (when the local planner finds no command); ``on_blocked``
      (on failure, and when a check every ``1/path_check_rate`` s finds a scan return closer to the path
      ahead than the footprint's inscribed radius, as nav2's IsPathValid finds inscribed cost on it; a
      replan that finds no path then keeps the old one); or ``rate`` (every ``1/replan_rate`` s, and on
      failure). At most ``max_replans`` replans of the runner's own (blocked path, periodic); those after
      a recovery count against ``max_recoveries``.
    - ``initial_path``: ``scenario`` (every trial of a scenario, with every planner, sets out on the same
      global path, planned from the task's start with the scenario's ``plan_seed``, so trials differ by
      sensor noise and the local planner alone) or ``trial`` (each trial plans its own from its localised
      start with its own seed). Replans are always the trial's own.
    - ``recoveries``: the behaviours (:mod:`lpbench_core.recoveries`) run, one per failure, in turn, when
      the local planner finds no command or makes no progress, or a replan after a recovery finds no
      path; each is followed by a replan (an empty list: replan only). The trial ends ``planner_failed``
      at the failure after ``max_recoveries`` have been answered.
    - ``spin_angle`` (rad), ``spin_speed`` (rad/s), ``wait_time`` (s), ``backup_distance`` (m),
      ``backup_speed`` (m/s), ``escape_distance`` (m), ``escape_speed`` (m/s): the behaviours' motions.
    - ``latency``: ``lockstep`` (physics waits for the planner), ``measured`` (each call's compute time
      is charged as command delay), or a fixed delay in seconds. Delays are rounded up to the record period.
    - ``trace_rate``: scans and local plans recorded per second of the control loop (at most one per
      cycle), for the trial page and the export; 0 records none. They change no outcome and no metric.
    - ``track_people``: give planners the people their lasers see, as a laser-based tracker would
      (``Observation.people``: each person's position, velocity and radius in ``map``, with seeded
      Gaussian errors of ``track_noise_xy`` m and ``track_noise_v`` m/s; a person stays tracked for a
      second after the scans last saw them: :class:`~lpbench_core.people.PeopleTracker`); off, planners
      see people in their scans only.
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
    initial_path: InitialPath = "scenario"
    recoveries: tuple[str, ...] = RECOVERIES
    max_recoveries: int = 12
    spin_angle: float = math.pi / 2
    spin_speed: float = 0.5
    wait_time: float = 5.0
    backup_distance: float = 0.3
    backup_speed: float = 0.1
    escape_distance: float = 1.5
    escape_speed: float = 0.1
    latency: str | float = "lockstep"
    trace_rate: float = 5.0
    track_people: bool = False
    track_noise_xy: float = 0.05
    track_noise_v: float = 0.1

    def __post_init__(self) -> None:
        checked = SETTINGS.check({f.name: getattr(self, f.name) for f in fields(self)}, "run settings")
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        ratio = self.record_rate / self.control_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise UserError(
                f"record_rate ({self.record_rate} Hz) must be a whole multiple of control_rate ({self.control_rate} Hz)"
            )

    @classmethod
    def from_mapping(cls, data: Any, where: str = "run settings") -> RunSettings:
        """Settings from a mapping users wrote (a campaign's ``settings``, ``--set run.KEY``), checked
        against :data:`SETTINGS` (types, ranges, unknown keys) with ``where`` in every message."""
        return cls(**SETTINGS.check(data, where))

    @property
    def control_period(self) -> float:
        return 1.0 / self.control_rate

    @property
    def samples_per_cycle(self) -> int:
        return round(self.record_rate / self.control_rate)


POSITIVE = Number(minimum=0.0, above=True)
NON_NEGATIVE = Number(minimum=0.0)

SETTINGS = Fields({
    "control_rate": Key(POSITIVE, "Hz, local-planner calls"),
    "record_rate": Key(POSITIVE, "Hz, ground-truth samples; a whole multiple of control_rate"),
    "xy_goal_tolerance": Key(POSITIVE, "m, the goal checker shared by every planner (on the localised pose)"),
    "yaw_goal_tolerance": Key(POSITIVE, "rad"),
    "timeout": Key(POSITIVE, "sim s from goal received"),
    "stuck_window": Key(POSITIVE, "s; less than stuck_distance of motion in that time is stuck"),
    "stuck_distance": Key(POSITIVE, "m"),
    "progress_window": Key(POSITIVE, "s; less than progress_distance in that time is a failure (a recovery)"),
    "progress_distance": Key(POSITIVE, "m (nav2's progress checker)"),
    "planner_budget": Key(POSITIVE, "CPU s one local-planner call may take"),
    "replan": Key(Text(choices=REPLAN_POLICIES), "when the runner replans"),
    "replan_rate": Key(POSITIVE, "Hz, with replan: rate"),
    "path_check_rate": Key(POSITIVE, "Hz, with replan: on_blocked"),
    "max_replans": Key(Number(integer=True, minimum=0), "replans of the runner's own (blocked path, periodic)"),
    "initial_path": Key(Text(choices=INITIAL_PATHS), "one initial path per scenario, or per trial"),
    "recoveries": Key(ListOf(Text(choices=RECOVERIES)), "behaviours run in turn, one per failure"),
    "max_recoveries": Key(Number(integer=True, minimum=0), "failures answered before the trial ends planner_failed"),
    "spin_angle": Key(POSITIVE, "rad turned by spin"),
    "spin_speed": Key(POSITIVE, "rad/s"),
    "wait_time": Key(NON_NEGATIVE, "s stood still by wait"),
    "backup_distance": Key(POSITIVE, "m backed up straight by back_up"),
    "backup_speed": Key(POSITIVE, "m/s"),
    "escape_distance": Key(POSITIVE, "m at most along escape's arcs"),
    "escape_speed": Key(POSITIVE, "m/s"),
    "latency": Key(Either((Text(choices=("lockstep", "measured")), NON_NEGATIVE)),
                   "lockstep, measured, or s of command delay"),
    "trace_rate": Key(NON_NEGATIVE, "Hz, scans and local plans kept in the trace; 0 for none"),
    "track_people": Key(Flag(), "planners get the people their lasers see, as a tracker would (Observation.people)"),
    "track_noise_xy": Key(NON_NEGATIVE, "m, standard deviation of a tracked person's position"),
    "track_noise_v": Key(NON_NEGATIVE, "m/s, standard deviation of a tracked person's velocity"),
}, what="a mapping of run settings")
"""Every run setting: its type, range and meaning (``docs/campaigns.md`` shows this table)."""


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
    """One trial's inputs: where, what task, which components with which parameters, which seeds.

    ``seed`` seeds the trial's noise and its replans; ``plan_seed`` the initial global path when the run
    setting ``initial_path`` is ``scenario`` (a campaign derives it from the scenario alone)."""

    world: str
    variant: str
    local_planner: ComponentConfig
    task: str | None = None
    global_planner: ComponentConfig = ComponentConfig("ompl")
    simulator: ComponentConfig = ComponentConfig("pybullet")
    seed: int = 0
    plan_seed: int = 0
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
            plan_seed=int(data.get("plan_seed", 0)),
            settings=RunSettings.from_mapping(data.get("settings", {})),
            robot=data.get("robot"),
            payload_mass=data.get("payload_mass"),
            metrics=tuple(metrics) if metrics is not None else None,
        )
