"""MCAP recording: lossless, in rosbag2's layout, readable by two independent readers."""
import json

import numpy as np
import pytest
import yaml

pytest.importorskip("rclpy", exc_type=ImportError)
from rclpy.serialization import deserialize_message  # noqa: E402

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.recording import msgdefs  # noqa: E402
from auv_fsmc.recording.reader import read_bag  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    from rosutil import record_mission
    return record_mission(tmp_path_factory)


def test_every_published_message_is_in_the_file(recorded):
    path, res, published = recorded
    counts = read_bag(path).counts()
    assert set(published) <= set(counts)
    for topic, n in published.items():
        assert counts[topic] == n, topic
    assert counts["/odom"] > 1500


def test_the_recorded_run_is_the_core_simulation(recorded):
    _, res, _ = recorded
    core = simulate(Scenario.from_params_file(config_dir() / "paper_disturbed.yaml"))
    assert res.complete and res.t.shape == core.t.shape
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-8)
    np.testing.assert_allclose(res.tau, core.tau, rtol=0, atol=1e-6)


def test_the_metrics_of_the_recording_are_the_core_runs(recorded):
    """Read back from the bag (the run log's path: status target and complete, the terminal sample,
    the settling windows, arrival distances), the metrics are the core simulator's."""
    from auv_fsmc.recording.report import load_runs
    path, _, _ = recorded
    m = load_runs([path])[0].metrics
    core = simulate(Scenario.from_params_file(config_dir() / "paper_disturbed.yaml")).metrics()
    assert m["steady_steps"] == core["steady_steps"] > 500
    assert [(g["waypoint"], g["steps"]) for g in m["legs"]] == [(g["waypoint"], g["steps"]) for g in core["legs"]]
    for d in ("surge", "heave", "yaw"):
        for k in ("rms_steady", "rms", "effort_after_transient", "total_variation_after_transient", "max_abs_tau",
                  "saturated_share"):
            assert m[d][k] == pytest.approx(core[d][k], rel=1e-5, abs=1e-9), (d, k)
    assert [a["distance"] for a in m["waypoint_arrivals"]] == pytest.approx(
        [a["distance"] for a in core["waypoint_arrivals"]], abs=1e-8)
    assert m["outcome"] == core["outcome"] == "complete"


def test_rosbag2_layout(recorded):
    from mcap.reader import make_reader
    path, _, _ = recorded
    with open(path, "rb") as f:
        r = make_reader(f)
        assert r.get_header().profile == "ros2"
        summary = r.get_summary()
        schemas = {s.name: s for s in summary.schemas.values()}
        odom = schemas["nav_msgs/msg/Odometry"]
        assert odom.encoding == "ros2msg"
        text = odom.data.decode()
        assert text.startswith(msgdefs.msg_text("nav_msgs/msg/Odometry"))
        assert "\n" + "=" * 80 + "\nMSG: std_msgs/Header\n" in text
        assert "MSG: geometry_msgs/PoseWithCovariance" in text and "MSG: builtin_interfaces/Time" in text
        for ch in summary.channels.values():
            assert ch.message_encoding == "cdr"
            assert ch.metadata["topic_type_hash"].startswith("RIHS01_")
            q = yaml.safe_load(ch.metadata["offered_qos_profiles"])
            assert q[0]["reliability"] in ("reliable", "best_effort") and "history" in q[0]
        assert all(c.compression == "zstd" for c in summary.chunk_indexes)
        meta = {m.name: m.metadata for m in r.iter_metadata()}
    info = yaml.safe_load(meta["rosbag2"]["serialized_metadata"])
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == sum(read_bag(path).counts().values())
    d = yaml.safe_load((path.parent / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert d["relative_file_paths"] == [path.name] and d["message_count"] == info["message_count"]
    odom_hash = json.loads((msgdefs._find("nav_msgs", "msg", "Odometry", ".json")).read_text())["type_hashes"][0]
    assert {c.topic: c.metadata["topic_type_hash"] for c in summary.channels.values()}["/odom"] == \
        odom_hash["hash_string"]


def _ours(path):
    out = {}
    for m in read_bag(path).messages:
        out.setdefault(m.topic, []).append(deserialize_message(m.data, msgdefs.message_class(m.type_name)))
    return out


def test_rosbags_reads_file_and_directory_with_equal_values(recorded):
    from rosbags.highlevel import AnyReader
    path, _, _ = recorded
    ours = _ours(path)
    for target in (path.parent, path):
        with AnyReader([target]) as reader:
            seen = {}
            for conn, t, raw in reader.messages():
                seen.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
        assert {k: len(v) for k, v in seen.items()} == {k: len(v) for k, v in ours.items()}
    for a, b in zip(seen["/odom"], ours["/odom"]):
        assert (a.header.stamp.sec, a.header.stamp.nanosec) == (b.header.stamp.sec, b.header.stamp.nanosec)
        assert a.pose.pose.position.x == b.pose.pose.position.x and a.pose.pose.orientation.w == \
            b.pose.pose.orientation.w and a.twist.twist.angular.z == b.twist.twist.angular.z
    for a, b in zip(seen["/cmd_wrench"], ours["/cmd_wrench"]):
        assert (a.wrench.force.x, a.wrench.force.z, a.wrench.torque.z) == \
            (b.wrench.force.x, b.wrench.force.z, b.wrench.torque.z)
    for a, b in zip(seen["/controller/state"], ours["/controller/state"]):
        assert list(a.name) == list(b.name) and list(a.position) == list(b.position)


def test_mcap_ros2_decodes_every_message_with_equal_values(recorded):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    path, _, _ = recorded
    ours = _ours(path)
    got = {}
    with open(path, "rb") as f:
        for schema, channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]) \
                .iter_decoded_messages(log_time_order=True):
            got.setdefault(channel.topic, []).append(decoded)
    assert {k: len(v) for k, v in got.items()} == {k: len(v) for k, v in ours.items()}
    for a, b in zip(got["/guidance/reference"], ours["/guidance/reference"]):
        assert a.pose.pose.position.z == b.pose.pose.position.z and a.twist.twist.linear.x == b.twist.twist.linear.x
    assert len(got["/guidance/path"][0].poses) == 6


def test_report_writes_tables_and_figures(recorded, tmp_path):
    from auv_fsmc.recording.report import write_report
    path, res, _ = recorded
    files = write_report([path, path.parent], tmp_path, labels=["a", "b"])
    for k in ("trajectory", "plan", "tracking_surge", "tracking_heave", "tracking_yaw", "fuzzy_weights"):
        assert files[k].stat().st_size > 10_000
    m = json.loads(files["json"].read_text())
    assert m[0]["heave"]["rms_after_transient"] == pytest.approx(res.metrics()["heave"]["rms_after_transient"])
    assert "## Comparison" in files["markdown"].read_text()


def test_metadata_counts_each_topic_as_recorded(recorded):
    """Per-topic message counts in metadata.yaml and the rosbag2 record are each topic's own
    (a total written for every topic is caught), and they match what `rosbags` reads."""
    from rosbags.highlevel import AnyReader
    path, _, _ = recorded
    counts = read_bag(path).counts()
    assert len(set(counts.values())) > 1          # the topics differ: a shared total could not match
    d = yaml.safe_load((path.parent / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    per_topic = {t["topic_metadata"]["name"]: t["message_count"] for t in d["topics_with_message_count"]}
    assert per_topic == counts
    with AnyReader([path.parent]) as r:
        theirs = {c.topic: c.msgcount for c in r.connections}
    assert theirs == counts


def test_repair_keeps_log_and_publish_times_apart(tmp_path):
    """Messages whose publish time (the DDS source time) differs from their log time keep both, in
    their own fields, through mcap_repair (a swap would shift every message by its latency)."""
    from auv_fsmc.recording.bag_writer import BagWriter
    from auv_fsmc.recording.reader import read_bag
    from auv_fsmc.recording.repair import repair
    w = BagWriter(tmp_path / "src" / "src_0.mcap")
    w.add_topic("/chatter", "std_msgs/msg/String")
    times = [(10**9 + k * 10**7, 10**9 + k * 10**7 - 3_000_000 - k) for k in range(20)]
    for log, pub in times:
        w.write("/chatter", b"\x00\x01\x00\x00\x02\x00\x00\x00a\x00", log, pub)
    w.close()
    out, _ = repair(tmp_path / "src", tmp_path / "fixed")
    got = [(m.log_time, m.publish_time) for m in read_bag(out.parent).messages]
    assert got == times


NOISY = {"plant_sim": {"noise_position": 0.1, "noise_angle": 0.01, "seed": 3}}


@pytest.fixture(scope="module")
def recorded_noisy(tmp_path_factory):
    from rosutil import record_mission
    return record_mission(tmp_path_factory, "paper.yaml", NOISY)


def test_noisy_odometry_is_recorded_beside_the_true_state_and_judged_on_it(recorded_noisy):
    """plant_sim publishes pose_gt once per step when its odometry is noisy; the report reads it from the
    bag and judges the run on it, as the core judges the same run."""
    from auv_fsmc.recording.report import load_runs
    path, res, _ = recorded_noisy
    bag = read_bag(path)
    counts = bag.counts()
    assert len(res.t) <= counts["/pose_gt"] <= counts["/odom"]        # once per step, never resent
    m = load_runs([path])[0].metrics
    core = simulate(Scenario.from_params_file(config_dir() / "paper.yaml", NOISY)).metrics()
    assert m["judged_on"] == core["judged_on"] == "true state" and m["truth_missing"] == 0
    for k in ("waypoint_misses",):
        for mine, theirs in ((m[k], core[k]), (m["measured"][k], core["measured"][k])):
            assert [x["waypoint"] for x in mine] == [x["waypoint"] for x in theirs]
            assert [x["distance"] for x in mine] == pytest.approx([x["distance"] for x in theirs], abs=1e-9)
    for k in ("sphere_margin_min", "path_error_rms", "energy_per_km"):
        assert m[k] == pytest.approx(core[k], rel=1e-6), k
    for d in ("surge", "heave", "yaw"):
        assert m[d]["rms_steady"] == pytest.approx(core[d]["rms_steady"], rel=1e-5)
        assert m["measured"][d]["rms_steady"] == pytest.approx(core["measured"][d]["rms_steady"], rel=1e-5)
    # the true and the measured heave differ by the noise: the truth is not the odometry relabelled
    assert m["measured"]["heave"]["rms_steady"] > 2 * m["heave"]["rms_steady"]


def test_a_plant_without_noise_publishes_no_ground_truth(recorded):
    path, _, _ = recorded
    assert read_bag(path).counts().get("/pose_gt", 0) == 0      # the recorder knows the topic; nothing on it
