"""Missions at run time: a route sent on guidance/route (nav_msgs/Path, ENU in world_frame) mid-mission
is flown to completion, by mission_runner's composed nodes and by hand-started processes; a malformed
one is refused with its reason and the old route goes on; an empty one stops the mission safely."""
import math

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from geometry_msgs.msg import PoseStamped  # noqa: E402
from nav_msgs.msg import Path  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auv_fsmc.apps.mission_runner import Mission  # noqa: E402
from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.core.runlog import STATUS_FIELDS  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.wire import qos  # noqa: E402
from rosutil import RosContext, fresh_domain_id, start_nodes, stop_nodes  # noqa: E402

pytestmark = pytest.mark.ros
NEW_ROUTE_NED = [(30.0, 12.0, 2.0), (48.0, 12.0, 1.0), (48.0, 26.0, 1.5)]
ST = {n: i for i, n in enumerate(STATUS_FIELDS)}


def path_msg(points_ned, frame="world", stamp_s=7):
    """A planner's Path: poses ENU (x east, y north, z up), written out by hand."""
    m = Path()
    m.header.frame_id = frame
    m.header.stamp.sec = stamp_s
    for x, y, z in points_ned:
        ps = PoseStamped()
        ps.header.frame_id = frame
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = y, x, -z
        ps.pose.orientation.w = 1.0
        m.poses.append(ps)
    return m


def _fly(msgs_at, t_stop=None):
    """The paper's mission through mission_runner's nodes; msgs_at: {sim time s: Path} sent on
    guidance/route by a planner node in the run. Returns (mission, its result, planner statuses)."""
    ctx = RosContext()
    m = Mission(config_dir() / "paper.yaml", None, context=ctx.context)
    planner = rclpy.create_node("planner", context=ctx.context)
    pub = planner.create_publisher(Path, "guidance/route", qos.DATA)
    m.executor.add_node(planner)
    pending = dict(sorted(msgs_at.items()))

    def progress(t, _reached):
        for at in [a for a in pending if t >= a]:
            pub.publish(pending.pop(at))
        if t_stop is not None and t >= t_stop:
            m.plant.finished = True
    try:
        res = m.run(wall_limit=300.0, progress=progress)
        return m, res
    finally:
        m.executor.remove_node(planner)
        planner.destroy_node()
        m.destroy()
        ctx.shutdown()


def test_a_route_sent_mid_mission_is_flown_to_completion():
    m, res = _fly({20.0: path_msg(NEW_ROUTE_NED)})
    g = m.guidance
    assert g.route.id == 1 and g.route.waypoints == 3 and g.route.stamp_ns == 7 * 10**9
    assert g.complete and g.g.outcome == "complete", g.g.outcome
    track = res.nav[:, 1:4]                                  # x, y, z NED of every step
    for wp in NEW_ROUTE_NED:                                 # the true track enters every new sphere
        assert np.min(np.linalg.norm(track - np.array(wp), axis=1)) <= g.g.R, wp
    metrics = m.log.metrics()
    assert metrics["complete"] and not metrics.get("waypoint_misses")
    assert res.t[-1] > 40.0 and track[:, 2].min() > -0.05
    assert max(abs(res.nav[:, 4]).max(), abs(res.nav[:, 5]).max()) < 0.2     # level flight


@pytest.mark.parametrize("bad, why", [
    (path_msg([(float("nan"), 0.0, 1.0)]), "finite"),
    (path_msg([(1e12, 0.0, 1.0)]), "within"),
    (path_msg(NEW_ROUTE_NED, frame="map"), "frame_id 'map'"),
    (path_msg([(30.0, 12.0, 2.0), (30.0, 12.2, 2.0)]), "acceptance_radius"),     # a leg shorter than R
])
def test_a_malformed_route_is_refused_and_the_old_one_goes_on(ros, bad, why):
    from diagnostic_msgs.msg import DiagnosticArray  # noqa: F401
    g = LosGuidanceNode(context=ros.context)
    try:
        before = list(g.g.wps)
        g._on_route(bad)
        assert g.route.id == 0 and g.g.wps == before and g.stats["routes_refused"] == 1
        assert why in g.health.message and g.health.message.startswith("route refused")
        assert not g.stopped
    finally:
        g.destroy_node()


def test_an_empty_route_stops_the_mission_with_the_safe_action():
    m, res = _fly({15.0: path_msg([])}, t_stop=40.0)
    assert m.guidance.stopped and m.guidance.stats["outcome"] == "stopped"
    assert m.controller.stats["safe_commands"] > 100 and m.controller.mode_state == "safe"
    assert not m.guidance.complete


def test_hand_started_nodes_fly_a_route_sent_on_the_topic(tmp_path):
    """A route on guidance/route, sent by a planner in this process to the three nodes as processes, is flown to
    completion. Sent when a status says waypoint 3 is the target: in lock-step the nodes run at 100-300x real
    time while this process reads their statuses, so on a busy machine the status it acts on is seconds of
    simulated time old and the route can come after the first route's end; both must be flown, so the plant
    runs long enough for the route after any lag of this process (a t_max of 400 s ran out in CI with the route
    taken at 300 s). The route taken mid-mission at a set time is test_a_route_sent_mid_mission_is_flown_to_
    completion's, in one process."""
    domain = fresh_domain_id()
    longer = tmp_path / "longer.yaml"
    longer.write_text("plant_sim:\n  ros__parameters:\n    t_max: 5000.0\n")
    procs = start_nodes(("fsmc_controller", "los_guidance", "plant_sim"), domain, "--params-file",
                        config_dir() / "paper.yaml", "--params-file", longer)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("planner", context=ctx)
    pub = node.create_publisher(Path, "guidance/route", qos.DATA)
    seen, seen_at = [], []
    import time

    def on_status(s):
        seen.append(list(s.position))
        seen_at.append(time.monotonic())
    node.create_subscription(JointState, "guidance/status", on_status, qos.DATA)
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    start = time.monotonic()
    sent_at = None
    try:
        end = start + 180.0
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.1)
            assert all(p.poll() is None for p in procs.values()), {n: p.poll() for n, p in procs.items()}
            if sent_at is None and seen and (seen[-1][ST["target_waypoint"]] >= 3 or seen[-1][ST["complete"]] > 0.5):
                pub.publish(path_msg(NEW_ROUTE_NED))      # mid-mission, or after it where this process lags
                sent_at = time.monotonic() - start
            if seen and seen[-1][ST["route_id"]] == 1 and seen[-1][ST["complete"]] > 0.5:
                break
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        outs = stop_nodes(procs)
    last = seen[-1]
    # on a failure: whether the statuses stopped coming, and the nodes' own last words (their counts, the sim time)
    why = (f"last status {dict(zip(STATUS_FIELDS, last))}; {len(seen)} statuses, the last "
           f"{time.monotonic() - seen_at[-1]:.1f} s before the end; route sent {sent_at} s in\n"
           + "\n".join(f"--- {n}:\n{o[-2500:]}" for n, o in outs.items()))
    if not (sent_at is not None and last[ST["route_id"]] == 1 and last[ST["complete"]] > 0.5):
        pytest.fail(why)
    assert last[ST["reached"]] == 3 and last[ST["missed"]] == 0 and last[ST["route_waypoints"]] == 3, why
    assert math.isclose(last[ST["route_stamp"]], 7.0)


def test_a_guidance_started_with_start_waypoint_resumes_the_route_there():
    """los_guidance restarted mid-route with start_waypoint = the last target its status reported (3 here) flies
    the route on from there, through the nodes as in the core: waypoints 3-5 reached, the route complete, the
    earlier ones neither reached nor missed by this process; a start beyond the route is refused by name."""
    from auv_fsmc.core.errors import ConfigError
    from auv_fsmc.core.scenario import Scenario, make_guidance
    from auv_fsmc.core.simulator import simulate
    ov = {"los_guidance": {"start_waypoint": 3}, "plant_sim": {"initial_position_ned": [25.0, 0.0, 3.0]}}
    ctx = RosContext()
    try:
        m = Mission(config_dir() / "paper.yaml", ov, context=ctx.context)
        try:
            res = m.run(wall_limit=300.0)
            stats = dict(m.guidance.stats)
        finally:
            m.destroy()
    finally:
        ctx.shutdown()
    core = simulate(Scenario.from_params_file(config_dir() / "paper.yaml", ov))
    assert [i for _, i in core.arrivals] == [3, 4, 5] and core.complete and not core.misses
    assert res.complete and res.nav.shape == core.nav.shape
    np.testing.assert_allclose(res.nav, core.nav, rtol=0, atol=1e-9)
    assert stats["reached"] == 3 and stats["missed"] == 0 and stats["outcome"] == "complete"
    sc = Scenario.from_params_file(config_dir() / "paper.yaml")
    with pytest.raises(ConfigError, match="start_waypoint = 6 is not allowed: the route has waypoints 1-5"):
        make_guidance({**sc.guidance, "start_waypoint": 6})
