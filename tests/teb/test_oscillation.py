"""teb's oscillation recovery: the detector on command sequences, and the planner that rocks in place on
real IPOPT solves (map frame = robot start frame)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Path, Pose2D, Twist
from lpbench_teb.config import DEFAULTS, TebConfig
from lpbench_teb.oscillation import LEFT, NONE, RIGHT, OscillationRecovery
from lpbench_teb.plugin import make_teb

PERIOD = 0.05
"""Control period (s): 200 commands in teb's 10 s filter."""


def recovery(**params) -> OscillationRecovery:
    return OscillationRecovery.from_config(TebConfig.from_params({**DEFAULTS, **params}), PERIOD)


def feed(detector: OscillationRecovery, commands, measured_omega: float = 0.3, t0: float = 0.0) -> list[int]:
    """The direction after each command, one command a control period from ``t0``."""
    return [detector.update(cmd, measured_omega, t0 + k * PERIOD) for k, cmd in enumerate(commands)]


def rocking(count: int, v: float = 0.0) -> list[Twist]:
    """Commands turning left and right in turn at a third of ``max_vel_theta`` (1.5 rad/s)."""
    return [Twist(vx=v, wz=0.5 if k % 2 else -0.5) for k in range(count)]


def test_rocking_is_found_once_half_the_filter_is_full_and_the_robot_s_turn_picks_the_direction():
    detector = recovery()
    directions = feed(detector, rocking(100), measured_omega=-0.2)
    assert directions[:99] == [NONE] * 99  # 99 of the 200 commands: not yet half full
    assert directions[99] == RIGHT
    assert feed(recovery(), rocking(100), measured_omega=0.2)[99] == LEFT


def test_the_direction_stays_while_rocking_goes_on_and_for_the_minimum_duration_after_the_last():
    detector = recovery()
    feed(detector, rocking(100), measured_omega=0.2)  # found at t = 4.95 s
    assert feed(detector, rocking(60), measured_omega=-0.2, t0=5.0) == [LEFT] * 60  # the robot's turn is not read again
    steady = feed(detector, [Twist(vx=0.5)] * 300, t0=8.0)
    # the 160 rocking commands keep the mean speed below 10 % of max_vel_x for 39 steady ones (the 39th
    # at 9.9 s, the last detection); the direction goes 10 s after it
    last = 8.0 + 38 * PERIOD
    for k, direction in enumerate(steady):
        assert direction == (LEFT if 8.0 + k * PERIOD - last < 10.0 else NONE)
    assert steady[-1] == NONE


@pytest.mark.parametrize(
    "commands",
    [
        [Twist(wz=0.5)] * 200,  # turning on the spot one way: no sign change
        rocking(200, v=0.15),  # rocking while driving on at 15 % of max_vel_x
        [Twist(wz=0.5 if k < 100 else -0.2) for k in range(200)],  # one change of direction only
        [Twist(wz=0.5 if k % 2 else -0.1) for k in range(200)],  # a mean turn of 13 % of max_vel_theta
    ],
    ids=["steady-turn", "driving", "one-reversal", "turning-on-average"],
)
def test_commands_that_are_not_rocking_in_place_are_not_an_oscillation(commands):
    assert set(feed(recovery(), commands)) == {NONE}


def test_backwards_speed_counts_against_the_backwards_limit():
    # 0.03 m/s backwards is 15 % of max_vel_x_backwards (0.2 m/s) but 3 % of max_vel_x (1.0 m/s)
    assert set(feed(recovery(), rocking(200, v=-0.03))) == {NONE}
    assert feed(recovery(max_vel_x_backwards=1.0), rocking(200, v=-0.03))[-1] != NONE


def test_the_filter_is_the_duration_over_the_control_period_and_the_recovery_can_be_switched_off():
    assert recovery().capacity == 200
    assert recovery(oscillation_filter_duration=1.0).capacity == 20
    assert recovery(oscillation_recovery=False) is None
    assert recovery(oscillation_filter_duration=0.0) is None
    with pytest.raises(UserError, match="oscillation_v_eps"):
        recovery(oscillation_v_eps=-0.1)


def rock_in_place(robot, make_obs, cycles: int, **params) -> tuple[list[Twist], list[float]]:
    """A robot between walls 0.8 m in front and behind, its goal 2 m to its side, seen facing one way and
    then the other in turn (so each cycle's band turns the other way); the commands and the
    ``preferred_turn`` diagnostic of each cycle. Filter 1 s: detected at the 10th cycle."""
    walls = np.vstack([np.column_stack([np.full(601, x), np.linspace(-3.0, 3.0, 601)]) for x in (0.8, -0.8)])
    planner = make_teb({**DEFAULTS, "oscillation_filter_duration": 1.0, **params}, robot)
    planner.set_plan(Path.from_xy(np.column_stack([np.zeros(21), np.linspace(0.0, 2.0, 21)])),
                     Pose2D(0.0, 2.0, math.pi / 2), None)
    commands, turns = [], []
    for k in range(cycles):
        facing_away = k % 2 == 1  # yaw pi: the goal is on the right
        pose = Pose2D(0.0, 0.0, math.pi if facing_away else 0.0)
        commands.append(planner.compute(make_obs(walls, pose, Twist(wz=-0.2 if facing_away else 0.2), k * PERIOD)))
        turns.append(planner.diagnostics()["preferred_turn"])
    return commands, turns


def test_a_robot_rocking_in_place_gets_a_band_that_prefers_the_way_it_was_turning(robot, make_obs):
    commands, turns = rock_in_place(robot, make_obs, 14)
    plain, plain_turns = rock_in_place(robot, make_obs, 14, oscillation_recovery=False)
    assert turns == [0.0] * 9 + [float(RIGHT)] * 5 and set(plain_turns) == {0.0}
    assert [c.wz > 0 for c in plain] == [k % 2 == 0 for k in range(14)]  # the rocking itself
    assert commands[:9] == plain[:9]  # no recovery, no difference
    # facing the other way, the goal on the left: the preferred right turn holds the left turn back
    for k in (10, 12):
        assert commands[k].wz < plain[k].wz - 0.3


def test_with_no_weight_on_the_preferred_direction_the_recovery_changes_no_command(robot, make_obs):
    commands, turns = rock_in_place(robot, make_obs, 12, weight_prefer_rotdir=0.0)
    plain, _ = rock_in_place(robot, make_obs, 12, oscillation_recovery=False)
    assert turns[-1] == float(RIGHT) and commands == plain
