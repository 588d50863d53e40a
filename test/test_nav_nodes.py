"""Navigation in the loop through the nodes: plant_sim (truth only), nav_sensors, nav_filter,
los_guidance and fsmc_controller in lock-step fly the core simulator's run, and hostile sensor
messages beside the real ones are rejected, counted and change nothing (docs/navigation.md)."""
import math

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.node import Node  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from auv_fsmc.apps.mission_runner import Mission  # noqa: E402
from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402
from auv_fsmc.wire.messages import ns_to_stamp, odometry_bytes_to_nav  # noqa: E402

pytestmark = pytest.mark.ros
PARAMS = config_dir() / "paper_nav.yaml"


def _run(ros, overrides=None, extra=None):
    m = Mission(PARAMS, overrides, context=ros.context)
    try:
        if extra is not None:
            node = extra(m)
            m.executor.add_node(node)
            m.foreign_publishers = lambda: {}      # the injector is a second publisher on purpose
        res = m.run(wall_limit=120.0)
        return res, dict(m.plant.stats), dict(m.sensors.stats), dict(m.filter.stats)
    finally:
        m.destroy()


def test_the_paper_route_on_the_filter_through_the_nodes_is_the_cores_run(ros):
    res, plant, sensors, filt = _run(ros)
    core = simulate(Scenario.from_params_file(PARAMS))
    assert res.complete and res.nav.shape == core.nav.shape and plant["timeouts"] == 0
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)          # the filter's estimate
    np.testing.assert_allclose(res.nav_true, core.nav_true, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.tau, core.tau, rtol=0, atol=1e-7)
    m = res.metrics()
    assert m["judged_on"] == "true state" and not m.get("waypoint_misses")
    assert all(s["margin"] > 0.0 for s in m["spheres"])
    assert filt["incomplete_steps"] == 0 and filt["published"] == len(res.t)
    assert all(v == 0 for k, v in filt.items() if k.startswith("rejected_"))
    # the counts of the core's filter: every DVL reading of the run used, the USBL's too
    assert filt["dvl_accepted"] == core.nav_counts["dvl"][0] and filt["usbl_accepted"] == core.nav_counts["usbl"][0]
    assert sensors["steps"] == len(res.t) and sensors["rejected"] == 0


class Injector(Node):
    """At every true state it hears, one hostile message on each sensor topic, stamped like the step's real
    readings: an IMU with a NaN rate, a DVL twist in another frame, a depth stamped an hour ahead, a GPS pose
    with a negative variance; and a true state with a NaN into nav_sensors."""

    def __init__(self, context):
        super().__init__("injector", context=context)
        self.pubs = {"imu": self.create_publisher(Imu, "imu/data", qos.DATA),
                     "dvl": self.create_publisher(TwistWithCovarianceStamped, "dvl/twist", qos.DATA),
                     "depth": self.create_publisher(PoseWithCovarianceStamped, "depth/pose", qos.DATA),
                     "gps": self.create_publisher(PoseWithCovarianceStamped, "gps/pose", qos.DATA)}
        self.truth = self.create_publisher(Odometry, "pose_gt", qos.DATA)
        self.create_subscription(Odometry, "pose_gt", self._on_truth, qos.DATA, raw=True)
        self.sent = dict.fromkeys(self.pubs, 0)
        self.sent["truth"] = 0
        self.last = None

    def _on_truth(self, data):
        try:
            ns, _ = odometry_bytes_to_nav(data)
        except Exception:
            return                      # our own NaN truth
        if ns == self.last:
            return
        self.last = ns
        imu = Imu()
        imu.header.frame_id = "base_link"
        imu.orientation.w = 1.0
        imu.angular_velocity.z = math.nan
        dvl = TwistWithCovarianceStamped()
        dvl.header.frame_id = "odom_ned"
        depth = PoseWithCovarianceStamped()
        depth.header.frame_id = "world"
        depth.pose.pose.orientation.w = 1.0
        gps = PoseWithCovarianceStamped()
        gps.header.frame_id = "world"
        gps.pose.pose.orientation.w = 1.0
        gps.pose.covariance[0] = -4.0
        for name, msg, stamp in (("imu", imu, ns), ("dvl", dvl, ns), ("depth", depth, ns + 3600 * 10**9),
                                 ("gps", gps, ns)):
            ns_to_stamp(stamp, msg.header.stamp)
            self.pubs[name].publish(msg)
            self.sent[name] += 1
        bad = Odometry()
        ns_to_stamp(ns + 50_000_000, bad.header.stamp)
        bad.header.frame_id, bad.child_frame_id = "world", "base_link"
        bad.pose.pose.position.x = math.nan
        bad.pose.pose.orientation.w = 1.0
        self.truth.publish(bad)
        self.sent["truth"] += 1


def test_hostile_sensor_messages_are_rejected_counted_and_change_nothing(ros):
    ov = {"plant_sim": {"t_max": 20.0}}
    inj = []

    def make(m):
        inj.append(Injector(m.context))
        return inj[0]
    res, plant, sensors, filt = _run(ros, ov, make)
    try:
        core = simulate(Scenario.from_params_file(PARAMS, ov))
        np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.tau, core.tau, rtol=0, atol=1e-7)
        assert np.all(np.isfinite(res.nav)) and plant["timeouts"] == 0
        sent = inj[0].sent
        assert sent["imu"] > 100
        for key, name in (("imu0", "imu"), ("twist0", "dvl"), ("pose0", "depth"), ("pose1", "gps")):
            assert filt[f"rejected_{key}"] == sent[name], (key, filt, sent)
        assert sensors["rejected"] == sent["truth"]
    finally:
        inj[0].destroy_node()


def test_a_recorded_navigation_run_reports_its_navigation_error(ros, tmp_path):
    """The bag of a nav run holds the filter's odom and the truth; mission_report plots the error over time
    and states the core's navigation metrics of the same run; rosbags reads the sensor topics."""
    from rosbags.highlevel import AnyReader

    from auv_fsmc.core.metrics import navigation_metrics
    from auv_fsmc.recording.report import load_runs, write_report
    ov = {"plant_sim": {"t_max": 30.0}}
    bag = tmp_path / "bag" / "bag_0.mcap"
    m = Mission(PARAMS, ov, context=ros.context, record=bag)
    try:
        m.run(wall_limit=120.0)
    finally:
        m.destroy()
    core = simulate(Scenario.from_params_file(PARAMS, ov))
    run = load_runs([bag])[0]
    got = navigation_metrics(run.result.t, run.result.nav, run.result.truth)
    want = navigation_metrics(core.t, core.nav, core.nav_true)
    assert got == pytest.approx(want, abs=1e-9)
    files = write_report([bag], tmp_path / "report")
    assert files["navigation_error"].stat().st_size > 10_000
    assert "navigation (odometry - true state): horizontal error RMS" in files["markdown"].read_text()
    # every step's reading recorded: one stamp per reading the core made; a loaded machine's lock-step re-sends
    # (the plant re-sends an unanswered step, nav_sensors its cached readings) record that stamp again, unchanged
    topics = ("/imu/data", "/dvl/twist", "/nav_sensors/step", "/usbl/pose")
    first, resent = {t: {} for t in topics}, []
    with AnyReader([bag.parent]) as reader:
        for con, _, raw in reader.messages(connections=[c for c in reader.connections if c.topic in topics]):
            h = reader.deserialize(raw, con.msgtype)
            stamp = (h.stamp if con.topic == "/nav_sensors/step" else h.header.stamp)
            key = (stamp.sec, stamp.nanosec)
            if key in first[con.topic]:
                resent.append(first[con.topic][key] == raw)
            else:
                first[con.topic][key] = raw
    assert all(resent), f"{resent.count(False)} re-sent readings differ from the first"
    assert len(first["/imu/data"]) == len(core.t) and len(first["/dvl/twist"]) == core.nav_counts["sensor dvl"][0]
    assert len(first["/nav_sensors/step"]) == len(core.t)
    assert len(first["/usbl/pose"]) == core.nav_counts["sensor usbl"][0]


def test_the_remus_on_its_navigation_through_six_nodes_is_the_cores_run(ros):
    """config/remus_survey_nav.yaml's first 60 s (from the surface, GPS, the dive on the DVL) through plant_sim,
    nav_sensors, nav_filter, guidance, the controller and thruster_allocator (which reads the filter's speed for
    its fins): the core's run to 1e-9."""
    params = config_dir() / "remus_survey_nav.yaml"
    ov = {"plant_sim": {"t_max": 60.0}}
    m = Mission(params, ov, context=ros.context)
    try:
        res = m.run(wall_limit=120.0)
        plant, filt = dict(m.plant.stats), dict(m.filter.stats)
    finally:
        m.destroy()
    core = simulate(Scenario.from_params_file(params, ov))
    assert res.nav.shape == core.nav.shape and plant["timeouts"] == 0 and plant["missing_fin_cmd"] == 0
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.nav_true, core.nav_true, rtol=0, atol=1e-9)
    assert filt["gps_accepted"] == core.nav_counts["gps"][0] > 0 and filt["incomplete_steps"] == 0


def test_in_realtime_the_filter_fuses_as_readings_come_and_publishes_at_its_frequency(ros):
    """plant_sim and nav_filter in realtime (robot_localization's way: no lock-step barrier): the filter
    publishes odom on its timer of sim time; the estimate stays within the sensors' errors of the truth.
    Only what load cannot change is asserted (a busy machine may delay a step; the plant then holds the last
    command)."""
    ov = {"plant_sim": {"t_max": 10.0, "time_mode": "realtime", "real_time_factor": 5.0},
          "nav_filter": {"time_mode": "realtime", "frequency": 10.0}}
    m = Mission(PARAMS, ov, context=ros.context)
    try:
        res = m.run(wall_limit=60.0)
        filt = dict(m.filter.stats)
    finally:
        m.destroy()
    assert filt["published"] >= 50 and filt["imu_accepted"] >= 50            # 100 at 10 Hz over 10 s
    assert filt["imu_out_of_time"] <= 0.1 * filt["imu_accepted"]              # the output's prediction keeps none out
    assert all(v == 0 for k, v in filt.items() if k.startswith("rejected_"))
    assert np.all(np.isfinite(res.nav)) and res.nav_true is not None
    assert np.abs(res.nav[:, 1:4] - res.nav_true[:, 1:4]).max() < 0.5


def _messages(ns, sensors):
    """The nav_sensors messages of one step at stamp ns: {sensor: message} and the step's Header."""
    import numpy as np
    from std_msgs.msg import Header

    from auv_fsmc.core.sensors import N_STATE, Reading
    from auv_fsmc.nodes.nav_sensors import OUTPUTS
    out = {}
    for s in sensors:
        _, cls, fill, frame = OUTPUTS[s]
        z, var = np.full(N_STATE, np.nan), np.full(N_STATE, np.nan)
        slots = {"imu": (3, 4, 5, 9, 10, 11), "dvl": (6, 7, 8), "depth": (2,)}[s]
        z[list(slots)], var[list(slots)] = 0.01, 1e-4
        out[s] = fill(cls(), Reading(ns * 1e-9, s, z, var), ns, "world" if frame == "world_frame" else "base_link")
    step = Header(frame_id=",".join(sensors))
    ns_to_stamp(ns, step.stamp)
    return out, step


def test_the_lockstep_filter_waits_for_every_listed_reading_in_any_order_and_answers_a_resent_step(ros):
    from auv_fsmc.nodes.nav_filter import NavFilterNode
    node = NavFilterNode(context=ros.context)
    sent = []
    node._publish = lambda ns, msg: sent.append((ns, msg))
    try:
        msgs, step = _messages(100_000_000, ("imu", "dvl", "depth"))
        node._on_step(step)                                   # the list first, then the readings, shuffled
        node._on_reading("depth", "pose0", msgs["depth"])
        node._on_reading("imu", "imu0", msgs["imu"])
        assert sent == []                                     # the DVL's reading is still missing
        node._on_reading("dvl", "twist0", msgs["dvl"])
        assert [ns for ns, _ in sent] == [100_000_000]
        first = sent[0][1]
        node._on_step(step)                                   # a re-sent step: the same odom again
        node._on_reading("dvl", "twist0", msgs["dvl"])        # and its re-sent reading: nothing new
        assert len(sent) == 2 and sent[1][1] is first and node.stats["resends"] == 1
        msgs2, step2 = _messages(200_000_000, ("imu", "dvl"))
        node._on_reading("imu", "imu0", msgs2["imu"])         # readings before their list
        node._on_reading("dvl", "twist0", msgs2["dvl"])
        node._on_step(step2)
        assert [ns for ns, _ in sent] == [100_000_000, 100_000_000, 200_000_000]
        assert node.ekf.inputs["imu"].accepted == 2 and node.ekf.inputs["depth"].accepted == 1
    finally:
        node.destroy_node()
