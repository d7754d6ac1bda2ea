"""Recovery behaviours: what the runner does when the local planner fails or makes no progress.

As nav2's navigation behaviour tree does, each failure runs the next behaviour of the run setting
``recoveries`` (round robin), and the runner then plans anew from where the robot is. The behaviours
move the robot only where there is room for the whole footprint along the motion, among what the robot
knows lies around it: its current laser scan and the obstacles on its map (as nav2's behaviours check
their motion against the local costmap, which holds both). A scan alone is too sparse for this: a corner
seen edge-on, or a rack end between two beams, has no return near it, and a turn would sweep into it.

- ``clear_costmap``: the local planner starts afresh on the current path (``set_plan`` again: stateful
  critics and what it has accumulated are dropped), as nav2's ClearLocalCostmap;
- ``escape``: drive a gentle arc (radius 1 m or more), forwards or backwards, away from what is near
  until there is room to turn on the spot with :data:`ESCAPE_MARGIN` to spare (within
  ``escape_distance``); frees a robot parked alongside a
  wall, where a turn on the spot would swing a corner into it and backing up straight stays as close;
- ``spin``: turn on the spot by ``spin_angle`` towards the free side, as nav2's Spin;
- ``wait``: stand still for ``wait_time`` (moving obstacles may clear), as nav2's Wait;
- ``back_up``: drive straight back ``backup_distance`` at ``backup_speed``, as nav2's BackUp.

A behaviour that finds no room does nothing and says so; every one is recorded in the trace (what, when,
why, and what it did); one the trial ends during is recorded too. Frames: obstacle points in
``base_link`` at the start of the behaviour; twists in ``base_link`` (m/s, rad/s); times in sim seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from .geometry import FloatArray, Footprint, Pose2D, Twist

COLLISION_MARGIN = 0.03
"""Room (m) a behaviour keeps between the footprint and every scan return along its motion."""

ESCAPE_MARGIN = 0.1
"""Room (m) ``escape`` leaves for the turn on the spot it makes possible: more than a motion keeps, so that
a local planner on a 0.05 m costmap (whose cells reach up to 0.07 m beyond the points that mark them),
and the next scan's noise, find the turn free too."""

MOTION_STEP = 0.02
"""Spacing (m along the motion, or rad of turn at the circumscribed radius) of the poses a motion is
checked at."""

ESCAPE_CURVATURES = (-1.0, -0.5, 0.0, 0.5, 1.0)
"""Curvatures (1/m) of the arcs ``escape`` tries, forwards and backwards: radii of at least 1 m."""


@dataclass(frozen=True)
class RecoveryRecord:
    """One recovery: when it started (sim s since load) and ended, which behaviour, the failure it
    answered, and what it did (or why it did nothing)."""

    t: float
    t_end: float
    name: str
    reason: str
    result: str

    def to_dict(self) -> dict[str, object]:
        return {"t": self.t, "t_end": self.t_end, "name": self.name, "reason": self.reason, "result": self.result}


class Body(Protocol):
    """What a behaviour needs of the trial: the robot's footprint, what lies around it, and a way to drive."""

    footprint: Footprint
    control_period: float

    def obstacle_points(self, within: float) -> FloatArray:
        """What the robot knows lies within ``within`` (m) of its centre, as points (N, 2) in ``base_link``
        (m): the current scan's returns (the robot's own outline left out) and points along the outlines
        of the obstacles on its map, at the localised pose."""

    def drive(self, cmd: Twist) -> None:
        """Command ``cmd`` for one control period (recorded as a cycle; a contact ends the trial)."""

    def reset_local_planner(self) -> None:
        """Give the local planner the current path again, so it starts afresh."""


class RecoverySettings(Protocol):
    """The behaviours' parameters, as :class:`~lpbench_core.scenario.RunSettings` holds them."""

    spin_angle: float  # rad
    spin_speed: float  # rad/s
    wait_time: float  # s
    backup_distance: float  # m
    backup_speed: float  # m/s
    escape_distance: float  # m along the arc
    escape_speed: float  # m/s


def arc_poses(twist: Twist, duration: float, step: float = MOTION_STEP, reach: float = 0.0) -> list[Pose2D]:
    """Poses (relative to the start) a unicycle reaches driving ``twist`` for ``duration`` s, at most
    ``step`` m apart along the way, counting a turn's sweep at radius ``reach`` (m)."""
    sweep = abs(twist.vx) * duration + abs(twist.wz) * duration * reach
    count = max(1, math.ceil(sweep / step))
    poses = []
    for k in range(1, count + 1):
        t = duration * k / count
        heading = twist.wz * t
        if abs(twist.wz) < 1e-9:
            poses.append(Pose2D(twist.vx * t, 0.0, 0.0))
        else:
            radius = twist.vx / twist.wz
            poses.append(Pose2D(radius * math.sin(heading), radius * (1.0 - math.cos(heading)), heading))
    return poses


def clearance(footprint: Footprint, points: FloatArray, pose: Pose2D) -> float:
    """Distance (m) from the footprint at ``pose`` to the nearest of ``points`` (both relative to the
    start), 0 when a point lies inside; ``inf`` without points."""
    if not len(points):
        return math.inf
    local = pose.inverse().transform_points(points)
    if footprint.contains(local).any():
        return 0.0
    v, w = footprint.vertices, np.roll(footprint.vertices, -1, axis=0)
    edge = w - v
    along = np.einsum("nkd,kd->nk", local[:, None, :] - v[None], edge) / np.einsum("kd,kd->k", edge, edge)
    nearest = v[None] + np.clip(along, 0.0, 1.0)[..., None] * edge[None]
    return float(np.linalg.norm(local[:, None, :] - nearest, axis=2).min())


def motion_is_free(footprint: Footprint, points: FloatArray, poses: list[Pose2D],
                   margin: float = COLLISION_MARGIN) -> bool:
    """Whether no point comes within ``margin`` (m) of the footprint at any of ``poses``."""
    return not any(footprint.contains(p.inverse().transform_points(points), margin).any() for p in poses)


class RecoveryFailed(Exception):
    """A behaviour that found no room to act; its message says why."""


def _drive_for(body: Body, cmd: Twist, duration: float) -> None:
    """Drive ``cmd`` for ``duration`` s in whole control periods (the command scaled so that the motion
    is exactly ``cmd`` times ``duration``), then stop."""
    cycles = max(1, math.ceil(duration / body.control_period - 1e-9))
    scale = duration / (cycles * body.control_period)
    for _ in range(cycles):
        body.drive(Twist(cmd.vx * scale, cmd.wz * scale))
    body.drive(Twist())


def clear_costmap(body: Body, settings: RecoverySettings) -> str:
    body.reset_local_planner()
    return "local planner restarted on the current path"


def wait(body: Body, settings: RecoverySettings) -> str:
    _drive_for(body, Twist(), settings.wait_time)
    return f"waited {settings.wait_time:g} s"


def _within(body: Body, travel: float) -> float:
    """How far (m) from the centre a point can matter to a motion of ``travel`` m."""
    return travel + body.footprint.circumscribed_radius + COLLISION_MARGIN


def spin(body: Body, settings: RecoverySettings) -> str:
    points = body.obstacle_points(_within(body, 0.0))
    duration = settings.spin_angle / settings.spin_speed
    reach = body.footprint.circumscribed_radius
    for sign, side in ((1.0, "left"), (-1.0, "right")):
        cmd = Twist(0.0, sign * settings.spin_speed)
        if motion_is_free(body.footprint, points, arc_poses(cmd, duration, reach=reach)):
            _drive_for(body, cmd, duration)
            return f"turned {settings.spin_angle:.2f} rad to the {side}"
    raise RecoveryFailed(f"no room to turn {settings.spin_angle:.2f} rad either way")


def back_up(body: Body, settings: RecoverySettings) -> str:
    cmd = Twist(-settings.backup_speed, 0.0)
    duration = settings.backup_distance / settings.backup_speed
    points = body.obstacle_points(_within(body, settings.backup_distance))
    if not motion_is_free(body.footprint, points, arc_poses(cmd, duration)):
        raise RecoveryFailed(f"no room to back up {settings.backup_distance:g} m")
    _drive_for(body, cmd, duration)
    return f"backed up {settings.backup_distance:g} m"


def room_to_turn(footprint: Footprint, points: FloatArray, pose: Pose2D, margin: float = COLLISION_MARGIN) -> bool:
    """Whether the footprint at ``pose`` can turn on the spot: no point within its circumscribed radius
    (plus ``margin``) of the ``base_link`` origin."""
    reach = footprint.circumscribed_radius + margin
    return not len(points) or bool(np.hypot(points[:, 0] - pose.x, points[:, 1] - pose.y).min() > reach)


def escape(body: Body, settings: RecoverySettings) -> str:
    """Of the gentle arcs forwards and backwards (:data:`ESCAPE_CURVATURES`), drive the shortest stretch,
    within ``escape_distance``, that ends where the robot has room to turn on the spot; where none does,
    the stretch that ends with the most clearance, if that gains any."""
    points = body.obstacle_points(_within(body, settings.escape_distance))
    here = clearance(body.footprint, points, Pose2D(0.0, 0.0))
    if room_to_turn(body.footprint, points, Pose2D(0.0, 0.0), ESCAPE_MARGIN):
        raise RecoveryFailed("there is room to turn on the spot already")
    duration = settings.escape_distance / settings.escape_speed
    turning: tuple[float, Twist] | None = None  # shortest stretch (s) that ends with room to turn
    widest: tuple[float, float, Twist] | None = None  # most clearance (m), after how long (s)
    for direction in (1.0, -1.0):
        for curvature in ESCAPE_CURVATURES:
            cmd = Twist(direction * settings.escape_speed, curvature * settings.escape_speed)
            poses = arc_poses(cmd, duration)
            for k, pose in enumerate(poses, start=1):
                if not motion_is_free(body.footprint, points, [pose]):
                    break
                elapsed = duration * k / len(poses)
                if room_to_turn(body.footprint, points, pose, ESCAPE_MARGIN):
                    if turning is None or elapsed < turning[0] - 1e-9:
                        turning = (elapsed, cmd)
                    break
                gained = clearance(body.footprint, points, pose)
                if widest is None or gained > widest[0] + 1e-9:
                    widest = (gained, elapsed, cmd)
    if turning is not None:
        elapsed, cmd = turning
        aim = "room to turn"
    elif widest is not None and widest[0] > here + COLLISION_MARGIN:
        _, elapsed, cmd = widest
        aim = "more clearance"
    else:
        raise RecoveryFailed(f"no arc within {settings.escape_distance:g} m gains clearance on the {here:.2f} m there is")
    _drive_for(body, cmd, elapsed)
    way = "forwards" if cmd.vx > 0 else "backwards"
    shape = f"on a {abs(cmd.vx / cmd.wz):.1f} m radius arc" if cmd.wz else "straight"
    after = clearance(body.footprint, body.obstacle_points(_within(body, settings.escape_distance)), Pose2D(0.0, 0.0))
    return f"drove {elapsed * settings.escape_speed:.2f} m {way} {shape} to {aim}: clearance {here:.2f} -> {after:.2f} m"


BEHAVIOURS: dict[str, Callable[[Body, RecoverySettings], str]] = {
    "clear_costmap": clear_costmap,
    "escape": escape,
    "spin": spin,
    "wait": wait,
    "back_up": back_up,
}
RECOVERIES = tuple(BEHAVIOURS)
"""Every recovery behaviour, in the runner's default order."""


def run_recovery(name: str, body: Body, settings: RecoverySettings) -> str:
    """Run the behaviour ``name``; what it did, or ``"nothing: <why>"`` when it found no room."""
    try:
        return BEHAVIOURS[name](body, settings)
    except RecoveryFailed as exc:
        return f"nothing: {exc}"
