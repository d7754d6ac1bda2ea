"""teb_local_planner's oscillation recovery: noticing a robot that rocks where it stands, and the turning
direction its band is then made to prefer.

Every cycle the command of the cycle before goes into a buffer of the last ``oscillation_filter_duration``
seconds of commands (zero after a cycle that found none), each normalised by its limit: v by ``max_vel_x``
forwards and ``max_vel_x_backwards`` backwards, omega by ``max_vel_theta`` (or, for a car-like robot, by the
larger of that and the current top speed over ``min_turning_radius``). Once the buffer is half full the
robot oscillates when the means of both lie within ``oscillation_v_eps`` and ``oscillation_omega_eps`` of
zero while omega changed sign more than once. At the first detection the recovery takes the direction the
robot is turning then (its measured omega: left when positive, otherwise right); the band prefers it
(:mod:`lpbench_teb.problem`, ``weight_prefer_rotdir``) as long as detections go on and for
``oscillation_recovery_min_duration`` seconds after the last. Times are the observations' sim times (s).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from lpbench_core.geometry import Twist

from .config import Limits, TebConfig

LEFT, RIGHT, NONE = 1, -1, 0
"""Preferred turning directions: counter-clockwise (omega > 0), clockwise, none."""


@dataclass
class OscillationRecovery:
    """The detector and the direction it prefers (:data:`LEFT`, :data:`RIGHT` or :data:`NONE`)."""

    limits: Limits
    capacity: int
    """Commands the buffer holds (the filter duration over the control period)."""
    v_eps: float
    omega_eps: float
    min_duration: float
    direction: int = field(default=NONE, init=False)
    _v: deque[float] = field(init=False)
    _omega: deque[float] = field(init=False)
    _last_detected: float = field(default=-math.inf, init=False)

    def __post_init__(self) -> None:
        self._v, self._omega = deque(maxlen=self.capacity), deque(maxlen=self.capacity)

    @classmethod
    def from_config(cls, config: TebConfig, control_period: float) -> OscillationRecovery | None:
        """The recovery of ``config`` for a planner called every ``control_period`` s; ``None`` when
        ``oscillation_recovery`` is off or the filter holds no command."""
        capacity = round(float(config["oscillation_filter_duration"]) / control_period)
        if not config["oscillation_recovery"] or capacity < 1:
            return None
        return cls(
            config.limits,
            capacity,
            float(config["oscillation_v_eps"]),
            float(config["oscillation_omega_eps"]),
            float(config["oscillation_recovery_min_duration"]),
        )

    def update(self, last_command: Twist, measured_omega: float, t: float) -> int:
        """Take the previous cycle's command (``base_link``) and the robot's measured turn rate (rad/s) at
        sim time ``t`` (s); the direction the band is to prefer this cycle."""
        lim = self.limits
        v = last_command.vx
        if v > 0.0:
            v /= lim.max_vel_x
        elif v < 0.0 and lim.max_vel_x_backwards > 0.0:
            v /= lim.max_vel_x_backwards
        omega_max = lim.max_vel_theta
        top_speed = lim.max_vel_x if last_command.vx >= 0.0 else lim.max_vel_x_backwards
        if lim.min_turning_radius != 0.0 and top_speed > 0.0:
            omega_max = max(top_speed / abs(lim.min_turning_radius), omega_max)
        self._v.append(v)
        self._omega.append(last_command.wz / omega_max)
        recently = t - self._last_detected < self.min_duration
        if self._oscillating():
            if not recently:
                self.direction = LEFT if measured_omega > 0.0 else RIGHT
            self._last_detected = t
        elif not recently:
            self.direction = NONE
        return self.direction

    def _oscillating(self) -> bool:
        if len(self._omega) < self.capacity // 2:
            return False
        omega = np.fromiter(self._omega, float, len(self._omega))
        sign_changes = int(np.count_nonzero(np.diff(np.sign(omega))))
        return (
            abs(float(np.mean(np.fromiter(self._v, float, len(self._v))))) < self.v_eps
            and abs(float(np.mean(omega))) < self.omega_eps
            and sign_changes > 1
        )
