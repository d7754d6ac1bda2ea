"""The timed elastic band: a sequence of poses and the time intervals between them.

Poses are ``(x, y, theta)`` in ``map`` (m, rad); ``theta`` is kept *unwrapped* along the band (each one
within pi of its predecessor) so the optimiser sees a smooth heading sequence. ``dts`` are the N-1 time
intervals (s) from each pose to the next.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import FloatArray, Pose2D, wrap_angle


def unwrap_from(theta0: float, thetas: FloatArray) -> FloatArray:
    """``thetas`` re-expressed so the first is within pi of ``theta0`` and each within pi of the last."""
    steps = wrap_angle(np.diff(np.concatenate([[theta0], thetas])))
    return theta0 + np.cumsum(steps)


def split_intervals(pieces: np.ndarray) -> tuple[np.ndarray, FloatArray]:
    """For intervals cut into ``pieces`` (ints >= 1) equal parts each: per part, the interval it lies in and
    where in it it starts, as a fraction ``j / pieces`` of the interval (``j`` = 0 … pieces - 1)."""
    interval = np.repeat(np.arange(len(pieces)), pieces)
    first = np.repeat(np.cumsum(pieces) - pieces, pieces)  # per part, the index of its interval's first part
    return interval, (np.arange(len(interval)) - first) / pieces[interval]


@dataclass(frozen=True)
class Band:
    poses: FloatArray
    dts: FloatArray

    @classmethod
    def along(cls, start: Pose2D, waypoints: FloatArray, max_vel_x: float, max_vel_theta: float) -> Band:
        """A band from ``start`` through the (M, 3) ``waypoints`` (x, y, theta), the last being the goal.

        Each interval is the time to cover its segment at ``max_vel_x`` or its turn at ``max_vel_theta``,
        whichever is longer (teb's initialisation from a plan); the optimiser then shapes it.
        """
        xy = np.vstack([[start.x, start.y], waypoints[:, :2]])
        theta = np.concatenate([[start.yaw], unwrap_from(start.yaw, waypoints[:, 2])])
        poses = np.column_stack([xy, theta])
        dist = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        turn = np.abs(np.diff(theta))
        dts = np.maximum(np.maximum(dist / max_vel_x, turn / max_vel_theta), 1e-2)
        return cls(poses, dts)

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def times(self) -> FloatArray:
        """Time (s) at each pose since the start of the band."""
        return np.concatenate([[0.0], np.cumsum(self.dts)])

    @property
    def duration(self) -> float:
        return float(self.dts.sum())

    def as_array(self) -> FloatArray:
        """(N, 4): x, y, theta (rad, wrapped), time since the band's start (s)."""
        return np.column_stack([self.poses[:, :2], wrap_angle(self.poses[:, 2]), self.times])

    def moved_to(self, start: Pose2D, goal: Pose2D) -> Band:
        """This band re-anchored for a new cycle: poses the robot has passed are dropped, the first pose
        becomes ``start`` and the last ``goal`` (both in ``map``); headings re-unwrapped from ``start``.

        A pose counts as passed when a later pose among the first few is nearer to ``start``
        (teb's pruning, which only looks a few poses ahead so a band that loops back is not cut short).
        """
        look = min(len(self) - 1, 10)
        nearest = int(np.argmin(np.hypot(*(self.poses[:look, :2] - [start.x, start.y]).T)))
        poses = self.poses[nearest:].copy()
        dts = self.dts[nearest:].copy()
        if len(poses) < 3:
            poses = np.vstack([poses[:1], poses[-1:], poses[-1:]])
            dts = np.full(2, dts.sum() / 2.0)
        poses[0] = [start.x, start.y, start.yaw]
        poses[-1] = [goal.x, goal.y, goal.yaw]
        poses[:, 2] = unwrap_from(start.yaw, poses[:, 2])
        if len(self) - nearest < 3:
            poses[1] = (poses[0] + poses[-1]) / 2.0
        return Band(poses, np.maximum(dts, 1e-2))

    def resized(self, dt_ref: float, dt_hysteresis: float, min_samples: int, max_samples: int) -> Band:
        """teb's automatic resizing: intervals longer than ``dt_ref + dt_hysteresis`` are split into pieces of
        about ``dt_ref`` (new poses interpolated in time), and the pose after an interval shorter than
        ``dt_ref - dt_hysteresis`` is removed (merging it with the next), keeping the band within
        ``[min_samples, max_samples]`` poses; a band of fewer poses gets ``min_samples`` evenly spaced in
        time. Start and goal are never removed."""
        dts = self.dts
        long = dts > dt_ref + dt_hysteresis
        pieces = np.ones(len(dts), dtype=int)
        if long.any():
            pieces[long] = np.maximum(np.round(dts[long] / dt_ref), 2).astype(int)
        if pieces.sum() - len(dts) > max_samples - len(self):
            pieces[:] = 1
        t = t_new = self.times
        if (pieces > 1).any():
            seg, frac = split_intervals(pieces)
            t_new = np.append(t[seg] + frac * dts[seg], t[-1])
        short = np.diff(t_new) < dt_ref - dt_hysteresis
        drop = np.zeros(len(t_new), dtype=bool)
        drop[1:-1] = short[:-1]
        drop[1:-1] &= ~np.concatenate([[False], drop[1:-2]])
        if len(t_new) - drop.sum() >= min_samples:
            t_new = t_new[~drop]
        if len(t_new) < min_samples:  # start and goal alone (a short band): poses evenly in time between them
            t_new = np.linspace(t[0], t[-1], min_samples)
        if len(t_new) == len(t) and (t_new == t).all() and (np.diff(t) > 0.0).all():
            poses = self.poses.astype(float)  # np.interp at its own, increasing, times gives its samples
        else:
            poses = np.column_stack([np.interp(t_new, t, self.poses[:, i]) for i in range(3)])
        return Band(poses, np.diff(t_new))

    def twist_to(self, index: int, dt: float) -> tuple[float, float]:
        """The velocity (m/s, rad/s) that drives from the first pose to pose ``index`` in ``dt`` s: signed
        distance along the start heading over ``dt``, and heading change over ``dt``."""
        d = self.poses[index] - self.poses[0]
        dist = float(np.hypot(d[0], d[1]))
        forward = d[0] * np.cos(self.poses[0, 2]) + d[1] * np.sin(self.poses[0, 2])
        sign = 1.0 if forward >= 0.0 else -1.0
        return sign * dist / dt, float(d[2]) / dt
