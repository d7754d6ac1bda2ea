"""Forward simulation of velocity samples into rollouts (nav2's StandardTrajectoryGenerator and
LimitedAccelGenerator), vectorised over the samples and their steps, in groups of similar length.

Poses are (x, y, yaw) in ``map`` (m, rad; yaw is not wrapped along a rollout); twists are [vx, vy, wz]
in ``base_link`` (m/s, rad/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Pose2D, Twist
from lpbench_core.names import unknown_name_message

from .kinematics import KinematicParameters, project_velocity
from .memo import LastValue

STANDARD = "dwb_plugins::StandardTrajectoryGenerator"
LIMITED_ACCEL = "dwb_plugins::LimitedAccelGenerator"
GENERATORS = (STANDARD, LIMITED_ACCEL)
GROUPS = 6  # rollouts are integrated in groups of similar length, each group only as long as its longest


def _cos_sin(angle: FloatArray) -> tuple[FloatArray, FloatArray]:
    """cos and sin of ``angle`` (rad) from the tangent of its half, to within 1e-15; on rollout arrays
    2-3x faster than np.cos and np.sin (numpy 2.4, x86-64), whose float64 versions are not vectorised."""
    t = np.tan(0.5 * angle)
    t2 = t * t
    q = np.add(1.0, t2)
    np.divide(1.0, q, out=q)
    cos = np.subtract(1.0, t2, out=t2)
    cos *= q
    sin = np.add(t, t, out=t)
    sin *= q
    return cos, sin


@dataclass(frozen=True)
class Rollouts:
    """S simulated trajectories padded to a common length.

    ``poses`` is (S, N, 3); rollout ``s`` has ``counts[s]`` poses, the first being the robot's pose, and
    the padding repeats its last pose. ``step`` (S,) is the time between consecutive poses (s);
    ``commands`` (S, 3) the twist each rollout would send to the base.
    """

    commands: FloatArray
    poses: FloatArray
    counts: NDArray[np.int64]
    step: FloatArray

    def __len__(self) -> int:
        return len(self.commands)

    @property
    def valid(self) -> NDArray[np.bool_]:
        """(S, N) mask of the real (unpadded) poses."""
        return np.arange(self.poses.shape[1]) < self.counts[:, None]

    @cached_property
    def extent(self) -> FloatArray:
        """(S, 4) bounding box [x_min, y_min, x_max, y_max] (m) of each rollout's positions."""
        x, y = self.poses[..., 0], self.poses[..., 1]  # per coordinate: reducing (S, N, 2) is 5x slower
        return np.column_stack([x.min(axis=1), y.min(axis=1), x.max(axis=1), y.max(axis=1)])

    @property
    def last(self) -> FloatArray:
        """(S, 3) final pose of each rollout."""
        return self.poses[:, -1]

    def take(self, index: NDArray[np.intp]) -> Rollouts:
        """The rollouts at ``index``, trimmed to their own longest length."""
        counts = self.counts[index]
        width = int(counts.max()) if len(counts) else 1
        subset = Rollouts(self.commands[index], self.poses[index, :width], counts, self.step[index])
        if "extent" in self.__dict__:  # the boxes found already: the trimmed poses are padding, within them
            subset.__dict__["extent"] = self.extent[index]
        return subset

    def pose_at(self, time: float) -> FloatArray:
        """(S, 3) poses ``time`` seconds into each rollout, linearly interpolated, clamped to its ends."""
        position = np.clip(time / self.step, 0.0, self.counts - 1.0)
        lower = np.floor(position).astype(int)
        upper = np.minimum(lower + 1, self.counts - 1)
        ratio = (position - lower)[:, None]
        rows = np.arange(len(self))
        return self.poses[rows, lower] * (1.0 - ratio) + self.poses[rows, upper] * ratio


@dataclass(frozen=True)
class TrajectoryGenerator:
    """Rolls twists out over ``sim_time``.

    With the standard generator the dynamic window spans ``sim_time`` and each rollout accelerates from the
    current twist towards its sample under the limits; with the limited-acceleration generator the window
    spans one control period (``sim_period``) and each sample is held constant. Steps are
    ``linear_granularity`` metres / ``angular_granularity`` radians apart, or ``time_granularity`` seconds
    with ``discretize_by_time``.
    """

    name: str
    kinematics: KinematicParameters
    sim_time: float
    discretize_by_time: bool
    time_granularity: float
    linear_granularity: float
    angular_granularity: float
    include_last_point: bool
    limit_vel_cmd_in_traj: bool
    _layouts: LastValue[_Layout] = field(default_factory=LastValue, init=False, repr=False, compare=False)

    @classmethod
    def from_params(cls, params: Mapping[str, Any], kinematics: KinematicParameters) -> TrajectoryGenerator:
        name = str(params["trajectory_generator_name"])
        if name not in GENERATORS:
            raise UserError(unknown_name_message("dwb trajectory_generator_name", name, GENERATORS))
        generator = cls(
            name=name,
            kinematics=kinematics,
            sim_time=float(params["sim_time"]),
            discretize_by_time=bool(params["discretize_by_time"]),
            time_granularity=float(params["time_granularity"]),
            linear_granularity=float(params["linear_granularity"]),
            angular_granularity=float(params["angular_granularity"]),
            include_last_point=bool(params["include_last_point"]),
            limit_vel_cmd_in_traj=bool(params["limit_vel_cmd_in_traj"]),
        )
        if (
            min(
                generator.sim_time,
                generator.time_granularity,
                generator.linear_granularity,
                generator.angular_granularity,
            )
            <= 0
        ):
            raise UserError("dwb: sim_time, time_granularity, linear_granularity and angular_granularity must be > 0")
        return generator

    @property
    def ramps(self) -> bool:
        """Whether rollouts accelerate from the current twist (standard) instead of holding the sample."""
        return self.name == STANDARD

    def window_time(self, sim_period: float) -> float:
        """The time (s) over which the velocity window reaches from the current twist."""
        return self.sim_time if self.ramps else sim_period

    def step_counts(self, twists: FloatArray) -> NDArray[np.int64]:
        """Number of integration steps per twist (at least one)."""
        if self.discretize_by_time:
            steps = np.full(len(twists), np.ceil(self.sim_time / self.time_granularity))
        else:
            linear = np.hypot(twists[:, 0], twists[:, 1]) * self.sim_time / self.linear_granularity
            angular = np.abs(twists[:, 2]) * self.sim_time / self.angular_granularity
            steps = np.ceil(np.maximum(linear, angular))
        return np.maximum(steps, 1).astype(np.int64)

    def roll_out(self, start: Pose2D, current: Twist, twists: FloatArray) -> Rollouts:
        """Simulate each (S, 3) twist from ``start`` (map) with Euler steps, as nav2 does.

        What one axis contributes to a rollout depends only on its sample and the step count, so it is
        computed once per distinct pair, over the longest rollout, and shared: the same operations on the
        same inputs, hence the same bits, and the first ``n`` steps do not depend on how many follow."""
        layout = self._layouts.get((twists.shape, twists.tobytes()), lambda: self._layout(twists))
        kin = self.kinematics
        wz, turn = self._axis(current.wz, kin.acc_lim_theta, kin.decel_lim_theta, layout.turn)
        vx, forward = self._axis(current.vx, kin.acc_lim_x, kin.decel_lim_x, layout.forward)
        vy, left = np.zeros(len(layout.left.target)), None
        sideways = current.vy != 0.0 or layout.sideways
        if sideways:
            vy, left = self._axis(current.vy, kin.acc_lim_y, kin.decel_lim_y, layout.left)
        turn[:, 0] += start.yaw
        yaw = np.cumsum(turn, axis=1, out=turn)
        heading = np.empty_like(yaw)  # each step moves along the heading it starts with
        heading[:, 0] = start.yaw
        heading[:, 1:] = yaw[:, :-1]
        cos, sin = _cos_sin(heading)
        # coordinate-major, so that each coordinate's row is contiguous; poses is the (S, N, 3) view of it
        coords = np.empty((3, len(twists), layout.n_max + 1 + self.include_last_point))
        coords[:, :, 0] = np.array([start.x, start.y, start.yaw])[:, None]
        for group in layout.groups:
            n, members, rows = group.steps, group.members, group.turn
            c, s, ahead = cos[rows, :n], sin[rows, :n], forward[group.forward, :n]
            # x + 1j * y: one running sum adds both coordinates, each exactly as a sum of its own would
            path = np.empty((len(members), n), dtype=complex)
            dx, dy = path.real, path.imag
            np.multiply(ahead, c, out=dx)
            np.multiply(ahead, s, out=dy)
            if sideways:
                aside = left[group.left, :n]
                dx -= aside * s
                dy += aside * c
            dx[:, 0] += start.x
            dy[:, 0] += start.y
            np.cumsum(path, axis=1, out=path)
            coords[0, members, 1 : n + 1] = dx
            coords[1, members, 1 : n + 1] = dy
            coords[2, members, 1 : n + 1] = yaw[rows, :n]
            coords[:, members, n + 1 :] = coords[:, members, n : n + 1]  # padding, include_last_point: last pose
        commands = twists
        if self.ramps and self.limit_vel_cmd_in_traj:  # the twist of each rollout's first step
            commands = np.column_stack([vx[layout.forward.pair_of], vy[layout.left.pair_of], wz[layout.turn.pair_of]])
        return Rollouts(commands, coords.transpose(1, 2, 0), layout.steps + 1 + self.include_last_point, layout.dt)

    def _layout(self, twists: FloatArray) -> _Layout:
        """What integrating ``twists`` needs besides the start pose and twist (see :class:`_Layout`)."""
        steps = self.step_counts(twists)
        dt = self.sim_time / steps
        dt.flags.writeable = False  # shared by the rollouts of every cycle with these samples
        n_max = int(steps.max())
        turn, forward, left = (_AxisSteps.of(twists[:, axis], steps, dt, n_max) for axis in (2, 0, 1))
        groups = tuple(
            _Group(int(steps[members].max()), members, turn.pair_of[members], forward.pair_of[members],
                   left.pair_of[members])
            for members in np.array_split(np.argsort(steps, kind="stable"), min(GROUPS, len(twists)))
        )
        return _Layout(steps, dt, n_max, turn, forward, left, bool(twists[:, 1].any()), groups)

    def _axis(
        self, current: float, accel: float, decel: float, axis: _AxisSteps
    ) -> tuple[FloatArray, FloatArray]:
        """One velocity axis of the rollouts, per (sample, steps) pair of ``axis``: the (U,) velocity (m/s or
        rad/s) of each pair's first step and its (U, n) displacement per step (m or rad; 0 past the end)."""
        if not self.ramps:
            return axis.target[:, 0], axis.target * axis.active
        velocity = project_velocity(current, accel, decel, axis.elapsed, axis.target)
        first = velocity[:, 0].copy()
        return first, np.multiply(velocity, axis.active, out=velocity)


@dataclass(frozen=True)
class _AxisSteps:
    """One velocity axis of S rollouts of at most ``n`` steps, reduced to its U distinct (sample, steps)
    pairs (samples told apart by their bits, so 0.0 and -0.0 differ): the (U, 1) sample of each pair, the
    (U, n) time (s) at the end of each of its steps, each step's duration (s; 0 past the rollout's end),
    and the (S,) pair of each rollout."""

    target: FloatArray
    elapsed: FloatArray
    active: FloatArray
    pair_of: NDArray[np.intp]

    @classmethod
    def of(cls, targets: FloatArray, steps: NDArray[np.int64], dt: FloatArray, n: int) -> _AxisSteps:
        """The pairs of (S,) samples ``targets`` (m/s or rad/s) integrated in ``steps`` steps of ``dt`` s."""
        code = np.unique(targets.view(np.int64), return_inverse=True)[1]
        _, rows, pair_of = np.unique(steps * (code.max() + 1) + code, return_index=True, return_inverse=True)
        target, steps, dt = targets[rows, None], steps[rows, None], dt[rows, None]
        k = np.arange(1, n + 1)
        return cls(target, k * dt, (k <= steps) * dt, pair_of)


@dataclass(frozen=True)
class _Group:
    """Rollouts integrated together, only as far as the longest of them (``steps``): their indices and
    the pair of each on the yaw, forward and sideways axes."""

    steps: int
    members: NDArray[np.intp]
    turn: NDArray[np.intp]
    forward: NDArray[np.intp]
    left: NDArray[np.intp]


@dataclass(frozen=True)
class _Layout:
    """What integrating a sample set needs besides the start pose and twist, kept while the samples repeat:
    (S,) step counts and step durations (s), the longest count, each axis's pairs, whether any sample
    moves sideways, and the groups of similar length."""

    steps: NDArray[np.int64]
    dt: FloatArray
    n_max: int
    turn: _AxisSteps
    forward: _AxisSteps
    left: _AxisSteps
    sideways: bool
    groups: tuple[_Group, ...]
