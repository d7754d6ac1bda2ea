"""MCAP export of a real stored trial (playground, walkers, DWB: it replans, recovers and collides), read back
with the mcap reader and mcap_ros2's decoder, and checked against the trace it came from."""

from __future__ import annotations

import dataclasses
import math
from collections import defaultdict

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.errors import UserError
from lpbench_core.mcap_export import write_mcap
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.robot import load_robot
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, Scenario
from lpbench_core.trace import LocalPlans

KEY = "playground/moving|dwb#seed=2"
TYPES = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/odom": "nav_msgs/msg/Odometry",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/ground_truth/pose": "geometry_msgs/msg/PoseStamped",
    "/end_effector/actual": "geometry_msgs/msg/PointStamped",
    "/end_effector/expected": "geometry_msgs/msg/PointStamped",
    "/scan/front_laser": "sensor_msgs/msg/LaserScan",
    "/scan/back_laser": "sensor_msgs/msg/LaserScan",
    "/plan": "nav_msgs/msg/Path",
    "/local_plan": "nav_msgs/msg/Path",
    "/obstacles": "visualization_msgs/msg/MarkerArray",
    "/footprint": "geometry_msgs/msg/PolygonStamped",
}
GIVEN = ("pose_x", "pose_y", "pose_yaw", "odom_x", "odom_y", "odom_yaw", "odom_vx", "odom_wz")


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """The trial as ``lpbench trial --out`` stores it, read back: (trace, world instance, robot)."""
    registry, robot = Registry.load(), load_robot()
    scenario = Scenario(world="playground", variant="moving", local_planner=ComponentConfig("dwb"), seed=2,
                        metrics=("outcome",))
    result = run_trial(scenario, registry, robot)
    folder = tmp_path_factory.mktemp("store")
    with ResultsStore(folder) as store:
        store.add(TrialRecord(KEY, "trial", KEY.split("#")[0], 0, scenario, result.trace, result.metrics))
    with results.open(folder) as res:
        trace = res.trace(int(res.trials.index[0]))
    return trace, registry.world("playground").instance("moving"), robot


@pytest.fixture(scope="module")
def exported(stored, tmp_path_factory):
    """(counts returned, {topic: [(log_time, publish_time, decoded message)]} in file order, schema names,
    offered QoS profiles, metadata records), each by topic or name."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    trace, instance, robot = stored
    path = tmp_path_factory.mktemp("mcap") / "trial.mcap"
    counts = write_mcap(trace, path, robot=robot, instance=instance, key=KEY)
    messages: dict[str, list] = defaultdict(list)
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        qos = {c.topic: c.metadata["offered_qos_profiles"] for c in summary.channels.values()}
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            messages[channel.topic].append((message.log_time, message.publish_time, decoded))
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    return counts, dict(messages), schemas, qos, metadata


def ns(t: float) -> int:
    return round(t * 1e9)


def yaw_of(q) -> float:
    assert q.x == 0.0 and q.y == 0.0 and q.z ** 2 + q.w ** 2 == pytest.approx(1.0)
    return 2.0 * math.atan2(q.z, q.w)


def wrapped(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def given_cycles(trace) -> np.ndarray:
    return np.flatnonzero(np.all([np.isfinite(trace.cycles[c]) for c in GIVEN], axis=0))


def test_the_trial_exercises_what_the_export_must_handle(stored):
    trace, instance, _ = stored
    assert any(o.moves for o in instance.obstacles) and any(not o.mapped for o in instance.obstacles)
    assert len(given_cycles(trace)) < len(trace.cycles["t"])  # the runner drove some cycles itself
    assert len(trace.plans) > 1 and len(trace.scans) == 2 and len(trace.local_plans) > 0


def test_every_topic_is_there_with_its_type_and_as_many_messages_as_the_trace_implies(stored, exported):
    trace, instance, _ = stored
    counts, messages, schemas, _, _ = exported
    assert schemas == TYPES
    cycle_t = trace.cycles["t"]
    moving_updates = len(np.unique(cycle_t[cycle_t > trace.t[0]]))
    expected = {
        "/clock": len(trace), "/ground_truth/pose": len(trace), "/end_effector/actual": len(trace),
        "/end_effector/expected": len(trace), "/tf": len(given_cycles(trace)), "/odom": len(given_cycles(trace)),
        "/cmd_vel": len(cycle_t), "/scan/front_laser": len(trace.scans[0].t), "/scan/back_laser": len(trace.scans[1].t),
        "/plan": len(trace.plans), "/local_plan": len(trace.local_plans), "/tf_static": 1, "/footprint": 1,
        "/obstacles": 1 + moving_updates,
    }
    assert {topic: len(m) for topic, m in messages.items()} == expected
    assert counts == expected


def test_stamps_are_sim_time_and_strictly_increase_on_every_topic(stored, exported):
    trace = stored[0]
    messages = exported[1]
    for topic, entries in messages.items():
        log_times = np.array([log for log, _, _ in entries])
        assert all(log == publish for log, publish, _ in entries), topic
        assert (np.diff(log_times) > 0).all(), topic
        for log, _, msg in entries:
            stamp = msg.clock if topic == "/clock" else getattr(getattr(msg, "header", None), "stamp", None)
            if stamp is not None:
                assert stamp.sec * 1_000_000_000 + stamp.nanosec == log, topic
    assert [log for log, _, _ in messages["/clock"]] == [ns(t) for t in trace.t]
    # records at one time (two cycles around a recovery) are kept, the later 1 ns after the earlier
    cmd_times = np.array([log for log, _, _ in messages["/cmd_vel"]])
    assert np.abs(cmd_times - np.sort([ns(t) for t in trace.cycles["t"]])).max() <= 2


def test_a_scan_holds_the_recorded_ranges_at_the_laser_angles(stored, exported):
    trace = stored[0]
    for scan in trace.scans:
        decoded = exported[1][f"/scan/{scan.name}"]
        for k in (0, len(scan.t) // 2, len(scan.t) - 1):
            log, _, msg = decoded[k]
            assert log == ns(scan.t[k]) and msg.header.frame_id == scan.name
            np.testing.assert_array_equal(np.array(msg.ranges, dtype=np.float32), scan.ranges[k])
            assert msg.angle_min == pytest.approx(scan.angle_min, rel=1e-6)
            assert msg.angle_max == pytest.approx(scan.angle_min + 540 * scan.angle_increment, rel=1e-6)
            assert len(msg.ranges) == 541 and msg.intensities == []
            assert (msg.range_min, msg.range_max) == pytest.approx((scan.range_min, scan.range_max), rel=1e-6)


def test_the_tf_chain_map_odom_base_link_gives_the_localised_pose(stored, exported):
    trace = stored[0]
    c = trace.cycles
    by_time = {log: msg for log, _, msg in exported[1]["/tf"]}
    for k in given_cycles(trace)[::25]:
        map_odom, odom_base = by_time[ns(c["t"][k])].transforms
        assert (map_odom.header.frame_id, map_odom.child_frame_id) == ("map", "odom")
        assert (odom_base.header.frame_id, odom_base.child_frame_id) == ("odom", "base_link")
        a, b = map_odom.transform, odom_base.transform
        assert (b.translation.x, b.translation.y) == pytest.approx((c["odom_x"][k], c["odom_y"][k]))
        yaw_a = yaw_of(a.rotation)
        rotation = np.array([[math.cos(yaw_a), -math.sin(yaw_a)], [math.sin(yaw_a), math.cos(yaw_a)]])
        xy = rotation @ [b.translation.x, b.translation.y] + [a.translation.x, a.translation.y]
        assert xy == pytest.approx([c["pose_x"][k], c["pose_y"][k]], abs=1e-9)
        assert wrapped(yaw_a + yaw_of(b.rotation) - c["pose_yaw"][k]) == pytest.approx(0.0, abs=1e-9)


def test_odometry_and_commands_are_those_of_the_cycles(stored, exported):
    trace = stored[0]
    c = trace.cycles
    odom = {log: msg for log, _, msg in exported[1]["/odom"]}
    for k in given_cycles(trace)[::40]:
        msg = odom[ns(c["t"][k])]
        assert (msg.header.frame_id, msg.child_frame_id) == ("odom", "base_link")
        p = msg.pose.pose
        assert (p.position.x, p.position.y) == pytest.approx((c["odom_x"][k], c["odom_y"][k]))
        assert wrapped(yaw_of(p.orientation) - c["odom_yaw"][k]) == pytest.approx(0.0, abs=1e-9)
        twist = msg.twist.twist
        assert (twist.linear.x, twist.angular.z) == pytest.approx((c["odom_vx"][k], c["odom_wz"][k]))
    first_cmd = exported[1]["/cmd_vel"][0][2]
    k0 = int(np.argmin(c["t"]))
    assert (first_cmd.linear.x, first_cmd.angular.z) == pytest.approx((c["cmd_vx"][k0], c["cmd_wz"][k0]))


def test_the_true_pose_and_the_end_effector_are_those_of_the_samples(stored, exported):
    trace = stored[0]
    s = trace.samples
    k = len(trace) // 3
    pose = exported[1]["/ground_truth/pose"][k][2]
    assert pose.header.frame_id == "map"
    assert (pose.pose.position.x, pose.pose.position.y) == pytest.approx((s["x"][k], s["y"][k]))
    assert wrapped(yaw_of(pose.pose.orientation) - s["yaw"][k]) == pytest.approx(0.0, abs=1e-9)
    for which in ("actual", "expected"):
        point = exported[1][f"/end_effector/{which}"][k][2].point
        assert (point.x, point.y, point.z) == pytest.approx(tuple(s[f"ee_{which}_{a}"][k] for a in "xyz"))


def test_plans_and_local_plans_are_paths_in_map(stored, exported):
    trace = stored[0]
    plans = exported[1]["/plan"]
    for (log, _, msg), record in zip(plans, sorted(trace.plans, key=lambda p: p.t)):
        assert abs(log - ns(record.t)) <= len(trace.plans) and msg.header.frame_id == "map"
        poses = np.array([[p.pose.position.x, p.pose.position.y, yaw_of(p.pose.orientation)] for p in msg.poses])
        np.testing.assert_allclose(poses[:, :2], record.path.poses[:, :2])
        np.testing.assert_allclose(np.vectorize(wrapped)(poses[:, 2] - record.path.poses[:, 2]), 0.0, atol=1e-9)
    local = trace.local_plans
    for k in (0, len(local) - 1):
        log, _, msg = exported[1]["/local_plan"][k]
        assert log == ns(local.t[k])
        xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses]).reshape(-1, 2)
        np.testing.assert_allclose(xy, local[k][:, :2])


def test_static_transforms_and_footprint_come_once_and_latched(stored, exported):
    trace, _, robot = stored
    _, messages, _, qos, _ = exported
    (log, _, tf_static), = messages["/tf_static"]
    assert log == ns(trace.t[0])
    heights = {laser.name: laser.height for laser in robot.lasers}
    for transform, scan in zip(tf_static.transforms, trace.scans, strict=True):
        assert (transform.header.frame_id, transform.child_frame_id) == ("base_link", scan.name)
        t = transform.transform.translation
        assert (t.x, t.y, t.z) == pytest.approx((scan.mount.x, scan.mount.y, heights[scan.name]))
        assert wrapped(yaw_of(transform.transform.rotation) - scan.mount.yaw) == pytest.approx(0.0, abs=1e-12)
    (_, _, footprint), = messages["/footprint"]
    assert footprint.header.frame_id == "base_link"
    points = np.array([[p.x, p.y] for p in footprint.polygon.points])
    np.testing.assert_allclose(points, robot.footprint.vertices, atol=1e-6)
    for topic in ("/tf_static", "/footprint", "/obstacles"):
        assert "durability: 1" in qos[topic]  # transient local
    assert "durability: 2" in qos["/tf"]  # volatile


def test_obstacles_are_markers_coloured_by_mapped_and_the_walkers_move(stored, exported):
    trace, instance, _ = stored
    arrays = exported[1]["/obstacles"]
    first = arrays[0][2].markers
    assert len(first) == len(instance.obstacles)
    for marker, obstacle in zip(first, instance.obstacles, strict=True):
        assert marker.header.frame_id == "map" and marker.action == 0
        assert marker.ns == ("mapped" if obstacle.mapped else "unmapped")
        rgb = (0.55, 0.55, 0.6) if obstacle.mapped else (1.0, 0.55, 0.1)
        assert (marker.color.r, marker.color.g, marker.color.b) == pytest.approx(rgb, rel=1e-6)
        if obstacle.shape == "cylinder":
            assert marker.type == 3 and marker.scale.x == marker.scale.y == 2 * obstacle.radius
        else:
            assert marker.type == 1 and (marker.scale.x, marker.scale.y) == obstacle.size[:2]
            assert wrapped(yaw_of(marker.pose.orientation) - obstacle.yaw) == pytest.approx(0.0, abs=1e-12)
        assert (marker.scale.z, marker.pose.position.z) == pytest.approx((obstacle.height, obstacle.height / 2))
    moving = {k: o for k, o in enumerate(instance.obstacles) if o.moves}
    for log, _, array in arrays[1:]:
        assert sorted(m.id for m in array.markers) == sorted(moving)
        for marker in array.markers:
            t = log / 1e9
            assert (marker.pose.position.x, marker.pose.position.y) == pytest.approx(moving[marker.id].position_at(t))


def test_the_walkers_markers_stand_where_the_lasers_saw_them(stored, exported):
    """Scan returns on a walker's surface, in ``map`` via the true pose: many more with the markers of the scan's
    own time than with those of half a second before or after."""
    trace = stored[0]
    arrays = exported[1]["/obstacles"]
    times = np.array([log for log, _, _ in arrays])
    s = trace.samples

    def returns_on_walkers(shift: int) -> int:
        hits = 0
        for scan in trace.scans:
            angles = scan.angle_min + scan.angle_increment * np.arange(scan.ranges.shape[1])
            for k, t in enumerate(scan.t):
                j = int(np.searchsorted(times, ns(t)))
                if not (j < len(times) and times[j] == ns(t)) or not 0 < j + shift < len(arrays):
                    continue
                i = int(np.argmin(np.abs(s["t"] - t)))
                c, si = math.cos(s["yaw"][i]), math.sin(s["yaw"][i])
                m = scan.mount
                r = scan.ranges[k].astype(float)
                a = angles + m.yaw
                lx, ly = m.x + r * np.cos(a), m.y + r * np.sin(a)
                x, y = s["x"][i] + c * lx - si * ly, s["y"][i] + si * lx + c * ly
                for marker in arrays[j + shift][2].markers:
                    gap = np.hypot(x - marker.pose.position.x, y - marker.pose.position.y) - marker.scale.x / 2
                    hits += int(np.sum(np.abs(gap[np.isfinite(gap)]) < 0.05))
        return hits

    same = returns_on_walkers(0)
    assert same > 100
    assert same > 3 * max(returns_on_walkers(-10), returns_on_walkers(10))


def test_a_plan_made_at_the_time_of_the_one_before_comes_1_ns_after_it(stored, tmp_path):
    from mcap.reader import make_reader

    trace, _, robot = stored
    first = trace.plans[0]
    twice = dataclasses.replace(trace, plans=[first, dataclasses.replace(first, reason="replan: periodic")])
    path = tmp_path / "twice.mcap"
    assert write_mcap(twice, path, robot=robot)["/plan"] == 2
    with open(path, "rb") as stream:
        times = [message.log_time for _, _, message in make_reader(stream).iter_messages(topics=["/plan"])]
    assert times == [ns(first.t), ns(first.t) + 1]


def test_the_metadata_names_the_trial_and_its_outcome(stored, exported):
    trace = stored[0]
    lpbench = exported[4]["lpbench"]
    assert lpbench["key"] == KEY
    assert (lpbench["outcome"], lpbench["message"]) == (trace.outcome.outcome.value, trace.outcome.message)
    assert (lpbench["world"], lpbench["variant"], lpbench["local_planner"]) == ("playground", "moving", "dwb")


def test_without_a_world_instance_there_are_no_obstacles_and_without_views_no_scans(stored, tmp_path):
    trace, _, robot = stored
    bare = dataclasses.replace(trace, scans=(), local_plans=LocalPlans.empty())  # as with trace_rate 0
    counts = write_mcap(bare, tmp_path / "bare.mcap", robot=robot)
    assert counts["/footprint"] == 1 and counts["/clock"] == len(trace)
    assert not {"/obstacles", "/tf_static", "/local_plan", "/scan/front_laser"} & set(counts)
    assert [p.name for p in tmp_path.iterdir()] == ["bare.mcap"]


@pytest.mark.parametrize("where", ["file/trial.mcap", "folder"])
def test_a_path_that_cannot_be_written_is_a_user_error_and_leaves_nothing(stored, tmp_path, where):
    trace, _, robot = stored
    (tmp_path / "file").write_text("not a folder")
    (tmp_path / "folder").mkdir()
    with pytest.raises(UserError, match=r"^cannot write .*: \S") as caught:
        write_mcap(trace, tmp_path / where, robot=robot)
    assert "\n" not in str(caught.value)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["file", "folder"]


def test_a_missing_folder_is_made(stored, tmp_path):
    trace, _, robot = stored
    write_mcap(trace, tmp_path / "new" / "trial.mcap", robot=robot)
    assert [p.name for p in (tmp_path / "new").iterdir()] == ["trial.mcap"]
