"""One trial's trace as ROS 2 messages in an MCAP file, for Foxglove Studio and ``ros2 bag play``.

Frames: ``map``, ``odom``, ``base_link`` and one per laser, named after it. Stamps are sim time, the trace's
``t`` (s, since the simulator was loaded) as ``builtin_interfaces/Time``; each message's MCAP log and publish
time is its stamp in ns. Each topic holds the trace's records sorted by time, a record at the time of the one
before it moved 1 ns after it, so the stamps of a topic strictly increase (the runner records the cycle whose
planner call failed after the recovery's cycles, the first at its time; a replan can come at the time of the
plan it replaces). Topics:

- ``/clock`` (``rosgraph_msgs/Clock``): each sample time.
- ``/tf_static`` (``tf2_msgs/TFMessage``): ``base_link`` -> each laser, at its mount and height; once.
- ``/tf`` (``tf2_msgs/TFMessage``): ``map`` -> ``odom`` (the localised pose composed with the inverse of the
  odometry pose, as a localiser publishes it) and ``odom`` -> ``base_link`` (the odometry pose), at each cycle
  the planner ran (not those the runner drove itself, whose given columns are NaN).
- ``/odom`` (``nav_msgs/Odometry``, ``odom`` -> ``base_link``): odometry pose and twist, at those cycles.
- ``/cmd_vel`` (``geometry_msgs/Twist``, unstamped as nav2's): the command of each cycle (m/s, rad/s).
- ``/ground_truth/pose`` (``geometry_msgs/PoseStamped``, ``map``): the true base pose, each sample.
- ``/end_effector/actual`` and ``/end_effector/expected`` (``geometry_msgs/PointStamped``, ``map``): the end
  effector, and where the commanded joints would put it, each sample.
- ``/scan/<laser>`` (``sensor_msgs/LaserScan``, the laser's frame): each recorded scan; the simulated lasers take
  all beams at one instant, so ``time_increment`` and ``scan_time`` are 0.
- ``/plan`` (``nav_msgs/Path``, ``map``): each global plan, when it was made.
- ``/local_plan`` (``nav_msgs/Path``, ``map``): each recorded local plan (empty when the planner offered none).
- ``/obstacles`` (``visualization_msgs/MarkerArray``, ``map``), given the world instance: every obstacle as a
  CUBE or CYLINDER (namespace ``mapped``, grey, or ``unmapped``, orange; id: its index in the instance); the
  moving ones again at each cycle, where the simulator had moved them for that cycle's scans.
- ``/footprint`` (``geometry_msgs/PolygonStamped``, ``base_link``): the robot's outline; once.

What is published once is stamped with the earliest time of the trace and offered transient local (latched), as
a static transform broadcaster offers ``/tf_static``. The file's ``lpbench`` metadata record holds the trial's
key, outcome, message, world and components. ``ros2 bag play`` drives sim time with the recorded ``/clock``
(``use_sim_time``); with ``--clock`` the player publishes a clock of its own, so leave the recorded one out.
Messages are encoded here as plain little-endian CDR (a scan's ranges in one copy), many times faster than
mcap_ros2's field-by-field encoder.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, BinaryIO, Callable, Sequence

import numpy as np

from .geometry import FloatArray, Pose2D
from .ros2_messages import definition, schema_name
from .whole_files import write_whole

if TYPE_CHECKING:
    from .robot import RobotModel
    from .trace import ScanSeries, Trace
    from .worlds import Obstacle, WorldInstance

MAP, ODOM, BASE_LINK = "map", "odom", "base_link"
NS_PER_S = 1_000_000_000
MAPPED_RGBA = (0.55, 0.55, 0.6, 1.0)
UNMAPPED_RGBA = (1.0, 0.55, 0.1, 1.0)
"""Marker colours (r, g, b, a in [0, 1]): obstacles on the robot's map grey, the others orange."""
CUBE, CYLINDER = 1, 3
"""``visualization_msgs/Marker`` types."""
GIVEN_COLUMNS = ("pose_x", "pose_y", "pose_yaw", "odom_x", "odom_y", "odom_yaw", "odom_vx", "odom_wz")
"""The cycle columns of what the planner was given; NaN in the cycles the runner drove itself."""
_ZERO_DURATION = "\n    sec: 0\n    nsec: 0"


def _qos(latched: bool) -> str:
    """A channel's ``offered_qos_profiles`` as rosbag2 records them, with numeric policies (read by Humble and
    later): reliable, automatic liveliness, keep last 1 transient local when ``latched``, else keep last 10
    volatile."""
    depth, durability = (1, 1) if latched else (10, 2)
    return (f"- history: 1\n  depth: {depth}\n  reliability: 1\n  durability: {durability}\n"
            f"  deadline:{_ZERO_DURATION}\n  lifespan:{_ZERO_DURATION}\n  liveliness: 1\n"
            f"  liveliness_lease_duration:{_ZERO_DURATION}\n  avoid_ros_namespace_conventions: false")


class _Cdr:
    """One message's serialisation in plain little-endian CDR (encapsulation ``00 01 00 00``), as ROS 2 sends and
    rosbag2 records it: each primitive aligned to its size, counted from the end of the 4-byte header."""

    __slots__ = ("buf",)

    def __init__(self) -> None:
        self.buf = bytearray(b"\x00\x01\x00\x00")

    def _align(self, size: int) -> None:
        pad = -(len(self.buf) - 4) % size
        if pad:
            self.buf += bytes(pad)

    def f64(self, *values: float) -> None:
        self._align(8)
        self.buf += struct.pack(f"<{len(values)}d", *values)

    def f32(self, *values: float) -> None:
        self._align(4)
        self.buf += struct.pack(f"<{len(values)}f", *values)

    def i32(self, *values: int) -> None:
        self._align(4)
        self.buf += struct.pack(f"<{len(values)}i", *values)

    def flag(self, value: bool) -> None:
        self.buf.append(1 if value else 0)

    def length(self, count: int) -> None:
        """The element count that starts a sequence."""
        self._align(4)
        self.buf += struct.pack("<I", count)

    def string(self, text: str) -> None:
        data = text.encode()
        self.length(len(data) + 1)
        self.buf += data + b"\x00"

    def time(self, ns: int) -> None:
        """A ``builtin_interfaces/Time`` (or ``Duration``) of ``ns`` nanoseconds: int32 sec, uint32 nanosec."""
        self._align(4)
        self.buf += struct.pack("<iI", *divmod(ns, NS_PER_S))

    def header(self, ns: int, frame: str) -> None:
        self.time(ns)
        self.string(frame)

    def pose(self, x: float, y: float, z: float, yaw: float) -> None:
        """A ``geometry_msgs/Pose`` (or ``Transform``) of a planar heading ``yaw`` (rad) about z."""
        self.f64(x, y, z, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))

    def f32_sequence(self, values: np.ndarray) -> None:
        self.length(len(values))
        self.buf += np.ascontiguousarray(values, dtype="<f4").tobytes()

    def done(self) -> bytes:
        return bytes(self.buf)


@dataclass(frozen=True)
class _Topic:
    """The messages of one topic: type ``pkg/Type``, stamps (ns, strictly increasing) and CDR payloads."""

    name: str
    type: str
    stamps: list[int]
    payloads: list[bytes]
    latched: bool = False


def _stamps(t: FloatArray) -> tuple[np.ndarray, list[int]]:
    """The order (stable, by time) of the times ``t`` (s) and their stamps (ns) in that order, each at least 1 ns
    after the one before."""
    ns = np.rint(np.asarray(t, dtype=float) * NS_PER_S).astype(np.int64)
    order = np.argsort(ns, kind="stable")
    k = np.arange(len(ns), dtype=np.int64)
    return order, (np.maximum.accumulate(ns[order] - k) + k).tolist()


def _stamped(name: str, type_: str, t: FloatArray, encode: Callable[[int, int], bytes]) -> _Topic:
    """A topic of one message per time ``t[i]`` (s): ``encode(stamp_ns, i)``."""
    order, stamps = _stamps(t)
    return _Topic(name, type_, stamps, [encode(ns, int(i)) for ns, i in zip(stamps, order)])


def _once(name: str, type_: str, ns: int, payload: bytes) -> _Topic:
    return _Topic(name, type_, [ns], [payload], latched=True)


# -- messages ---------------------------------------------------------------------------------------------------

def _clock(ns: int) -> bytes:
    cdr = _Cdr()
    cdr.time(ns)
    return cdr.done()


def _pose_stamped(ns: int, frame: str, x: float, y: float, yaw: float) -> bytes:
    cdr = _Cdr()
    cdr.header(ns, frame)
    cdr.pose(x, y, 0.0, yaw)
    return cdr.done()


def _point_stamped(ns: int, frame: str, x: float, y: float, z: float) -> bytes:
    cdr = _Cdr()
    cdr.header(ns, frame)
    cdr.f64(x, y, z)
    return cdr.done()


def _twist(vx: float, wz: float) -> bytes:
    """Forward speed (m/s) and yaw rate (rad/s) in ``base_link``."""
    cdr = _Cdr()
    cdr.f64(vx, 0.0, 0.0, 0.0, 0.0, wz)
    return cdr.done()


def _odometry(ns: int, pose: Pose2D, vx: float, wz: float) -> bytes:
    """Odometry: ``pose`` of ``base_link`` in ``odom`` (m, rad), twist in ``base_link`` (m/s, rad/s), covariances 0."""
    cdr = _Cdr()
    cdr.header(ns, ODOM)
    cdr.string(BASE_LINK)
    cdr.pose(pose.x, pose.y, 0.0, pose.yaw)
    cdr.f64(*[0.0] * 36)
    cdr.f64(vx, 0.0, 0.0, 0.0, 0.0, wz)
    cdr.f64(*[0.0] * 36)
    return cdr.done()


def _transforms(ns: int, transforms: Sequence[tuple[str, str, Pose2D, float]]) -> bytes:
    """A ``TFMessage`` of (parent, child, planar pose of the child in the parent, child's height z (m))."""
    cdr = _Cdr()
    cdr.length(len(transforms))
    for parent, child, pose, z in transforms:
        cdr.header(ns, parent)
        cdr.string(child)
        cdr.pose(pose.x, pose.y, z, pose.yaw)
    return cdr.done()


def _laser_scan(ns: int, scan: ScanSeries, ranges: np.ndarray) -> bytes:
    cdr = _Cdr()
    cdr.header(ns, scan.name)
    angle_max = scan.angle_min + (len(ranges) - 1) * scan.angle_increment
    cdr.f32(scan.angle_min, angle_max, scan.angle_increment, 0.0, 0.0, scan.range_min, scan.range_max)
    cdr.f32_sequence(ranges)
    cdr.length(0)
    return cdr.done()


def _path(ns: int, poses: FloatArray) -> bytes:
    """A ``nav_msgs/Path`` in ``map`` through (K, 3) poses x, y (m), yaw (rad), each stamped as the path."""
    cdr = _Cdr()
    cdr.header(ns, MAP)
    cdr.length(len(poses))
    for x, y, yaw in np.asarray(poses, dtype=float).tolist():
        cdr.header(ns, MAP)
        cdr.pose(x, y, 0.0, yaw)
    return cdr.done()


def _polygon(ns: int, frame: str, vertices: FloatArray) -> bytes:
    """A ``PolygonStamped`` of (K, 2) vertices (m) on the floor of ``frame``."""
    cdr = _Cdr()
    cdr.header(ns, frame)
    cdr.length(len(vertices))
    for x, y in np.asarray(vertices, dtype=float).tolist():
        cdr.f32(x, y, 0.0)
    return cdr.done()


def _marker(cdr: _Cdr, ns: int, index: int, obstacle: Obstacle, x: float, y: float) -> None:
    """The ``Marker`` of ``obstacle`` with its centre at (x, y) (m, ``map``), standing on the floor."""
    cdr.header(ns, MAP)
    cdr.string("mapped" if obstacle.mapped else "unmapped")
    cylinder = obstacle.shape == "cylinder"
    cdr.i32(index, CYLINDER if cylinder else CUBE, 0)  # id, type, action ADD
    cdr.pose(x, y, 0.5 * obstacle.height, obstacle.yaw)
    cdr.f64(*((2.0 * obstacle.radius, 2.0 * obstacle.radius) if cylinder else obstacle.size[:2]), obstacle.height)
    cdr.f32(*(MAPPED_RGBA if obstacle.mapped else UNMAPPED_RGBA))
    cdr.time(0)  # lifetime: forever
    cdr.flag(False)  # frame_locked
    cdr.length(0)  # points
    cdr.length(0)  # colors
    cdr.string("")  # texture_resource
    cdr.header(0, "")  # texture: a CompressedImage with no format and no data
    cdr.string("")
    cdr.length(0)
    cdr.length(0)  # uv_coordinates
    cdr.string("")  # text
    cdr.string("")  # mesh_resource
    cdr.string("")  # mesh_file: no filename, no data
    cdr.length(0)
    cdr.flag(False)  # mesh_use_embedded_materials


def _marker_array(ns: int, t: float, shown: Sequence[tuple[int, Obstacle]]) -> bytes:
    """The markers of the (index, obstacle) pairs ``shown``, each where it is at time ``t`` (s)."""
    cdr = _Cdr()
    cdr.length(len(shown))
    for index, obstacle in shown:
        _marker(cdr, ns, index, obstacle, *obstacle.position_at(t))
    return cdr.done()


# -- topics -----------------------------------------------------------------------------------------------------

def _first_time(trace: Trace) -> float:
    """The earliest time (s) the trace holds: the stamp of what is published once."""
    series = [trace.t, trace.cycles["t"], trace.local_plans.t, *(scan.t for scan in trace.scans),
              np.array([plan.t for plan in trace.plans])]
    return min((float(np.min(s)) for s in series if len(s)), default=trace.t_goal_received)


def _sample_topics(trace: Trace) -> list[_Topic]:
    """``/clock``, the true pose and the end effector, at each sample."""
    s = {name: column.tolist() for name, column in trace.samples.items()}

    def point(prefix: str) -> Callable[[int, int], bytes]:
        x, y, z = s[f"{prefix}_x"], s[f"{prefix}_y"], s[f"{prefix}_z"]
        return lambda ns, i: _point_stamped(ns, MAP, x[i], y[i], z[i])

    return [
        _stamped("/clock", "rosgraph_msgs/Clock", trace.t, lambda ns, i: _clock(ns)),
        _stamped("/ground_truth/pose", "geometry_msgs/PoseStamped", trace.t,
                 lambda ns, i: _pose_stamped(ns, MAP, s["x"][i], s["y"][i], s["yaw"][i])),
        _stamped("/end_effector/actual", "geometry_msgs/PointStamped", trace.t, point("ee_actual")),
        _stamped("/end_effector/expected", "geometry_msgs/PointStamped", trace.t, point("ee_expected")),
    ]


def _cycle_topics(trace: Trace) -> list[_Topic]:
    """``/tf`` and ``/odom`` at each cycle the planner was given an observation; ``/cmd_vel`` at every cycle."""
    c = trace.cycles
    given = np.flatnonzero(np.all([np.isfinite(c[name]) for name in GIVEN_COLUMNS], axis=0))
    g = {name: c[name][given].tolist() for name in GIVEN_COLUMNS}
    vx, wz = c["cmd_vx"].tolist(), c["cmd_wz"].tolist()

    def odom(i: int) -> Pose2D:
        return Pose2D(g["odom_x"][i], g["odom_y"][i], g["odom_yaw"][i])

    def tf(ns: int, i: int) -> bytes:
        localised = Pose2D(g["pose_x"][i], g["pose_y"][i], g["pose_yaw"][i])
        return _transforms(ns, [(MAP, ODOM, localised.compose(odom(i).inverse()), 0.0),
                                (ODOM, BASE_LINK, odom(i), 0.0)])

    return [
        _stamped("/tf", "tf2_msgs/TFMessage", c["t"][given], tf),
        _stamped("/odom", "nav_msgs/Odometry", c["t"][given],
                 lambda ns, i: _odometry(ns, odom(i), g["odom_vx"][i], g["odom_wz"][i])),
        _stamped("/cmd_vel", "geometry_msgs/Twist", c["t"], lambda ns, i: _twist(vx[i], wz[i])),
    ]


def _view_topics(trace: Trace) -> list[_Topic]:
    """Each laser's scans, the global plans and the local plans."""
    topics = [_stamped(f"/scan/{scan.name}", "sensor_msgs/LaserScan", scan.t,
                       lambda ns, i, scan=scan: _laser_scan(ns, scan, scan.ranges[i])) for scan in trace.scans]
    plans = trace.plans
    topics.append(_stamped("/plan", "nav_msgs/Path", np.array([p.t for p in plans]),
                           lambda ns, i: _path(ns, plans[i].path.poses)))
    local = trace.local_plans
    topics.append(_stamped("/local_plan", "nav_msgs/Path", local.t, lambda ns, i: _path(ns, local[i])))
    return topics


def _static_topics(trace: Trace, robot: RobotModel, first_ns: int) -> list[_Topic]:
    """``/footprint`` and, for a trace with scans, ``/tf_static``: each laser at its mount and height (0 m for a
    laser ``robot`` does not describe)."""
    heights = {laser.name: laser.height for laser in robot.lasers}
    lasers = [(BASE_LINK, scan.name, scan.mount, heights.get(scan.name, 0.0)) for scan in trace.scans]
    footprint = _polygon(first_ns, BASE_LINK, robot.footprint.vertices)
    static = [_once("/tf_static", "tf2_msgs/TFMessage", first_ns, _transforms(first_ns, lasers))] if lasers else []
    return [*static, _once("/footprint", "geometry_msgs/PolygonStamped", first_ns, footprint)]


def _obstacle_topic(trace: Trace, instance: WorldInstance, first: float) -> _Topic:
    """``/obstacles``: all at time ``first`` (s), then the moving ones at each later cycle time."""
    everything = list(enumerate(instance.obstacles))
    moving = [(k, o) for k, o in everything if o.moves]
    later = [t for t in np.unique(trace.cycles["t"]).tolist() if t > first] if moving else []
    times = np.array([first, *later])
    _, stamps = _stamps(times)
    payloads = [_marker_array(ns, t, everything if k == 0 else moving)
                for k, (ns, t) in enumerate(zip(stamps, times.tolist()))]
    return _Topic("/obstacles", "visualization_msgs/MarkerArray", stamps, payloads, latched=True)


def _topics(trace: Trace, robot: RobotModel, instance: WorldInstance | None) -> list[_Topic]:
    """Every topic with at least one message, ``/clock`` first (it leads the messages of its time)."""
    first = _first_time(trace)
    first_ns = round(first * NS_PER_S)
    topics = [*_sample_topics(trace), *_static_topics(trace, robot, first_ns), *_cycle_topics(trace),
              *_view_topics(trace)]
    if instance is not None:
        topics.append(_obstacle_topic(trace, instance, first))
    return [topic for topic in topics if topic.payloads]


# -- the file ---------------------------------------------------------------------------------------------------

def _metadata(trace: Trace, instance: WorldInstance | None, key: str) -> dict[str, str]:
    """The ``lpbench`` metadata record: what ran and how it ended (keys without a known value left out)."""
    components = trace.meta.get("components", {})
    named = {kind: str(c.get("name", "")) for kind, c in components.items() if isinstance(c, dict)}
    data = {
        "key": key,
        "outcome": trace.outcome.outcome.value,
        "message": trace.outcome.message,
        "world": instance.world.name if instance is not None else named.get("world", ""),
        "variant": instance.variant.name if instance is not None else "",
        "local_planner": named.get("local_planner", ""),
        "global_planner": named.get("global_planner", ""),
        "simulator": named.get("simulator", ""),
        "start": json.dumps([trace.start.x, trace.start.y, trace.start.yaw]),
        "goal": json.dumps([trace.goal.x, trace.goal.y, trace.goal.yaw]),
        "t_goal_received": repr(trace.t_goal_received),
        "t_end": repr(trace.t_end),
        "wall_time_s": repr(trace.wall_time_s),
        "params": json.dumps(trace.meta["params"], default=str) if "params" in trace.meta else "",
        "recoveries": json.dumps(trace.meta["recoveries"], default=str) if "recoveries" in trace.meta else "",
    }
    return {name: value for name, value in data.items() if value or name in ("key", "outcome", "message")}


def _write(stream: BinaryIO, topics: Sequence[_Topic], metadata: dict[str, str]) -> None:
    """Write an MCAP file of profile ``ros2`` to ``stream``: the messages of all ``topics`` in time order."""
    from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
    from mcap.writer import CompressionType, Writer

    from . import __version__

    writer = Writer(stream, compression=CompressionType.ZSTD)
    writer.start(profile=Profile.ROS2, library=f"lpbench {__version__}")
    schemas: dict[str, int] = {}
    channels = []
    for topic in topics:
        if topic.type not in schemas:
            schemas[topic.type] = writer.register_schema(schema_name(topic.type), SchemaEncoding.ROS2,
                                                         definition(topic.type).encode())
        channels.append(writer.register_channel(topic.name, MessageEncoding.CDR, schemas[topic.type],
                                                {"offered_qos_profiles": _qos(topic.latched)}))
    stamps = np.concatenate([np.asarray(topic.stamps, dtype=np.int64) for topic in topics])
    which = np.repeat(np.arange(len(topics)), [len(topic.stamps) for topic in topics])
    index = np.concatenate([np.arange(len(topic.stamps)) for topic in topics])
    for m in np.argsort(stamps, kind="stable").tolist():
        k, i, ns = int(which[m]), int(index[m]), int(stamps[m])
        writer.add_message(channels[k], log_time=ns, data=topics[k].payloads[i], publish_time=ns, sequence=i)
    writer.add_metadata("lpbench", metadata)
    writer.finish()


def write_mcap(trace: Trace, path: FsPath, *, robot: RobotModel, instance: WorldInstance | None = None,
               key: str = "") -> dict[str, int]:
    """Write one trial's trace as ROS 2 messages into the MCAP file at ``path``; returns the number of messages
    per topic (a topic without any, such as ``/obstacles`` without ``instance``, is left out of the file).

    ``robot`` gives the footprint and the lasers' heights; ``instance``, the trial's world variant, the obstacle
    markers (none without it); ``key`` names the trial in the file's metadata. The file is written whole
    (:mod:`lpbench_core.whole_files`): a ``path`` that cannot be written is a :class:`~lpbench_core.errors.UserError`
    and leaves nothing behind.
    """
    path = FsPath(path)
    topics = _topics(trace, robot, instance)
    metadata = _metadata(trace, instance, key)
    write_whole(path, lambda stream: _write(stream, topics, metadata))
    return {topic.name: len(topic.payloads) for topic in topics}
