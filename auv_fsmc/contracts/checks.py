"""Black-box checks of the wire contract (README, "Topics") for one role.

Each check drives the node under test through its topics only, with a probe node, and
reports (name, passed, detail). Sign checks use REP-103: FLU body, ENU world; the frame names
are the node's (`--world-frame`, `--body-frame`: REP-105 drivers use odom / base_link). The
probe listens best effort, so it hears a sensor-data (best-effort) publisher as well as a
reliable one.

The plant check commands a force on whatever vehicle is running: it says what it will command
and for how long before it starts, and `--force` / `--steps` bound it (`--force 0`: no force).
"""
import math
import time

from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data

from ..core.guidance import Reference
from ..core.nav import NavState
from ..wire import qos
from ..wire.messages import (
    BadMessage,
    accel_from_msg,
    fill_accel,
    fill_odometry,
    fill_reference,
    fill_wrench,
    odometry_to_nav,
    stamp_to_ns,
    wrench_to_tau,
)

ROLES = ("plant", "guidance", "controller")


class Probe(Node):
    def __init__(self, context, namespace=""):
        super().__init__("contract_probe", context=context, namespace=namespace)
        self.inbox = {}

    def listen(self, topic, typ):
        self.inbox[topic] = []
        self.create_subscription(typ, topic, self.inbox[topic].append, qos_profile_sensor_data)
        return self.create_publisher  # (for symmetry)

    def wait_for(self, executor, pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)
            got = pred()
            if got:
                return got
        return None


def _finite_odom(msg):
    try:
        odometry_to_nav(msg)
        return True, ""
    except BadMessage as exc:
        return False, str(exc)


def _nav(t, **kw):
    base = dict(x=0.0, y=0.0, z=2.0, phi=0.0, theta=0.0, psi=0.0, u=0.5, v=0.0, w=0.0, p=0.0, q=0.0, r=0.0)
    base.update(kw)
    return NavState(t, **base)


def plant_plan(force, steps):
    """What check_plant will command, said before it commands anything."""
    if force <= 0 or steps <= 0:
        return "the plant check commands no force (--force 0): only odometry is checked"
    return (f"the plant check will command {force:g} N forward (FLU +x, nothing else) for {steps} steps of the "
            f"running vehicle, each answering one odometry message, then stop commanding "
            f"(limit it with --force N and --steps K; --force 0 commands nothing)")


def check_plant(probe, ex, timeout, world="world", body="base_link", force=200.0, steps=10):
    res = []
    probe.listen("odom", Odometry)
    cmd = probe.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
    first = probe.wait_for(ex, lambda: probe.inbox["odom"][:1], timeout)
    res.append(("plant publishes odom", bool(first), "" if first else f"nothing on odom in {timeout} s"))
    if not first:
        return res
    m = first[0]
    ok, why = _finite_odom(m)
    res.append(("odom is finite with a unit quaternion", ok, why))
    res.append((f"odom frames are {world}/{body}", (m.header.frame_id, m.child_frame_id) == (world, body),
                f"{m.header.frame_id!r} -> {m.child_frame_id!r}"))
    if force <= 0 or steps <= 0:
        return res
    if probe.count_subscribers(probe.resolve_topic_name("cmd_wrench")) == 0 and \
            probe.count_subscribers(probe.resolve_topic_name("thruster_cmd")) > 0:
        res.append(("the plant steps on thruster_cmd (actuation: thrusters): no force commanded", True,
                    "start thruster_allocator beside it to check its force response through cmd_wrench"))
        return res
    # answer each odom with `force` forward (FLU +x) for a few steps: stamps must advance, u must grow
    w, seen, u0 = WrenchStamped(), [], odometry_to_nav(m).u if ok else 0.0
    last = m
    for _ in range(steps):
        fill_wrench(w, (float(force), 0, 0, 0, 0, 0), stamp_to_ns(last.header.stamp), body)
        cmd.publish(w)
        ns0 = stamp_to_ns(last.header.stamp)
        nxt = probe.wait_for(ex, lambda: [o for o in probe.inbox["odom"] if stamp_to_ns(o.header.stamp) > ns0],
                             timeout)
        if not nxt:
            break
        last = nxt[0]
        seen.append(stamp_to_ns(last.header.stamp))
    res.append(("odom stamps advance as commands are answered", len(seen) == steps and seen == sorted(seen),
                f"{len(seen)} of {steps} steps"))
    if seen:
        u1 = odometry_to_nav(last).u
        res.append(("forward force (FLU +x) accelerates the vehicle forward", u1 > u0, f"u {u0:.3f} -> {u1:.3f}"))
    return res


def check_guidance(probe, ex, timeout, world="world", body="base_link"):
    res = []
    probe.listen("guidance/reference", Odometry)
    probe.listen("guidance/accel", AccelStamped)
    pub = probe.create_publisher(Odometry, "odom", qos.DATA)
    ok_all, detail = True, ""

    def odom_at(ns, k=0):
        return [(pub, fill_odometry(Odometry(), _nav(ns * 1e-9, x=0.3 * k, y=1.0), ns, world, body))]
    ns0, got = _first_answer(probe, ex, "guidance/reference", odom_at, base_stamp(), timeout)
    if ns0 is None:
        ok_all, detail = False, "no reference stamped like any odom sent"
    for k in range(1, 4) if ns0 is not None else ():
        ns = ns0 + k * DT_NS
        for p_, m_ in odom_at(ns, k):
            p_.publish(m_)
        got = probe.wait_for(ex, lambda: [r for r in probe.inbox["guidance/reference"]
                                          if stamp_to_ns(r.header.stamp) == ns], timeout)
        if not got:
            ok_all, detail = False, f"no reference stamped like odom {ns} ns"
            break
        fin, why = _finite_odom(got[0])
        if not fin:
            ok_all, detail = False, why
            break
    res.append(("each odom is answered by a reference with its stamp, finite, unit quaternion", ok_all, detail))
    probe.wait_for(ex, lambda: False, 0.1)          # the accelerations, if any, are out with the references
    acc = probe.inbox["guidance/accel"]
    refs = {stamp_to_ns(r.header.stamp) for r in probe.inbox["guidance/reference"]}
    if not acc:
        res.append((f"guidance/accel (optional) is stamped like the references, finite, in {body}", True,
                    "not published: a controller flies this guidance without feed-forward"))
    else:
        bad = []
        for a in acc:
            try:
                accel_from_msg(a)
            except BadMessage as exc:
                bad.append(str(exc))
            if stamp_to_ns(a.header.stamp) not in refs or a.header.frame_id != body:
                bad.append(f"stamp {stamp_to_ns(a.header.stamp)} ns, frame {a.header.frame_id!r}")
        res.append((f"guidance/accel (optional) is stamped like the references, finite, in {body}", not bad,
                    "; ".join(bad[:3])))
    return res


DT_NS = 100_000_000
RESYNC = 12        # > a node's stamp-gate re-sync count (10): a node that saw later stamps adopts ours


def base_stamp():
    """The checks' first stamp: now (wall time, whole tenths), later than anything an earlier
    check run sent."""
    return time.time_ns() // DT_NS * DT_NS


def _first_answer(probe, ex, inbox, make_sends, base, timeout):
    """Publish the messages make_sends(ns) for ns = base, base + dt, ... until one is answered on
    `inbox` with its stamp: a node that has seen other stamps (an earlier check, a plant) rejects
    ours until they form a consistent stream of its own. Returns (ns, the answers) or (None, None)."""
    for k in range(RESYNC + 1):
        ns = base + k * DT_NS
        for pub, msg in make_sends(ns):
            pub.publish(msg)
        wait = timeout if k == RESYNC else min(timeout, 0.5)
        got = probe.wait_for(ex, lambda: [c for c in probe.inbox[inbox] if stamp_to_ns(c.header.stamp) == ns], wait)
        if got:
            return ns, got
    return None, None


def check_controller(probe, ex, timeout, world="world", body="base_link"):
    """The command answers the odom's stamp and pushes towards the reference in every DOF."""
    res = []
    probe.listen("cmd_wrench", WrenchStamped)
    po = probe.create_publisher(Odometry, "odom", qos.DATA)
    pr = probe.create_publisher(Odometry, "guidance/reference", qos.DATA)
    # at rest at 2 m, heading north; desired: 5 m deep, heading 0.5 rad (to starboard), 1 m/s

    def sends(ns):
        return [(po, fill_odometry(Odometry(), _nav(ns * 1e-9, u=0.0), ns, world, body)),
                (pr, fill_reference(Odometry(), Reference(ns * 1e-9, 0.5, 0.0, 5.0, 0.0, 1.0, 10.0, 5.0), ns, world,
                                    body))]
    ns, got = _first_answer(probe, ex, "cmd_wrench", sends, base_stamp(), timeout)
    res.append(("odom + reference are answered by cmd_wrench with the odom's stamp", bool(got),
                "" if got else f"no cmd_wrench stamped like any odom sent in {timeout} s"))
    if not got:
        return res
    c = got[0]
    try:
        tau = wrench_to_tau(c)
        res.append(("cmd_wrench is finite", True, ""))
    except BadMessage as exc:
        res.append(("cmd_wrench is finite", False, str(exc)))
        return res
    f = c.wrench
    res.append((f"cmd_wrench frame is {body}", c.header.frame_id == body, repr(c.header.frame_id)))
    res.append(("too slow: forward force (FLU force.x > 0)", f.force.x > 0, f"force.x = {f.force.x:.3g}"))
    res.append(("too shallow: downward force (FLU force.z < 0)", f.force.z < 0, f"force.z = {f.force.z:.3g}"))
    res.append(("desired heading to starboard: clockwise torque (FLU torque.z < 0)", f.torque.z < 0,
                f"torque.z = {f.torque.z:.3g}"))
    assert all(math.isfinite(v) for v in tau)
    # with the reference's accelerations (guidance/accel, same stamp) the command still answers
    ns2 = ns + DT_NS
    pa = probe.create_publisher(AccelStamped, "guidance/accel", qos.DATA)
    t2 = ns2 * 1e-9
    r2 = Reference(t2, 0.5, 0.0, 5.0, 0.0, 1.0, 10.0, 5.0, 0.0, 0.0, 0.2)
    odom = fill_odometry(Odometry(), _nav(t2, u=0.0), ns2, world, body)
    ref, acc = fill_reference(Odometry(), r2, ns2, world, body), fill_accel(AccelStamped(), r2, ns2, body)
    got = None
    for _ in range(3):               # the accelerations' publisher may still be matching
        for p_, m_ in ((pa, acc), (po, odom), (pr, ref)):
            p_.publish(m_)
        got = probe.wait_for(ex, lambda: [c for c in probe.inbox["cmd_wrench"]
                                          if stamp_to_ns(c.header.stamp) == ns2], timeout)
        if got:
            break
    res.append(("odom + reference + guidance/accel are answered by cmd_wrench with the odom's stamp", bool(got),
                "" if got else f"no cmd_wrench stamped {ns2} ns in {timeout} s"))
    return res


CHECKS = {"plant": check_plant, "guidance": check_guidance, "controller": check_controller}


def run_checks(role, context, executor, namespace="", timeout=5.0, world="world", body="base_link", force=200.0,
               steps=10):
    probe = Probe(context, namespace)
    executor.add_node(probe)
    try:
        if role == "plant":
            return check_plant(probe, executor, timeout, world, body, force, steps)
        return CHECKS[role](probe, executor, timeout, world, body)
    finally:
        executor.remove_node(probe)
        probe.destroy_node()


def main(argv=None):
    import argparse

    import rclpy

    from ..nodes.runtime import make_executor
    ap = argparse.ArgumentParser(prog="contract_check", description="check a running node against the wire contract")
    ap.add_argument("role", choices=ROLES)
    ap.add_argument("--namespace", default="", help="namespace of the node under test, e.g. /auv1")
    ap.add_argument("--timeout", type=float, default=5.0)
    ap.add_argument("--world-frame", default="world", help="the node's world frame (a REP-105 driver: odom)")
    ap.add_argument("--body-frame", default="base_link", help="the node's body frame")
    ap.add_argument("--force", type=float, default=200.0,
                    help="plant: the forward force [N] commanded in its check (0: none)")
    ap.add_argument("--steps", type=int, default=10, help="plant: for how many steps it is commanded")
    a, ros_args = ap.parse_known_args(argv)
    if not (math.isfinite(a.force) and 0.0 <= a.force <= 1e4) or not 0 <= a.steps <= 1000:
        ap.error(f"--force {a.force} / --steps {a.steps}: must be 0-10000 N and 0-1000 steps")
    if a.role == "plant":
        print(f"contract_check: {plant_plan(a.force, a.steps)}", flush=True)
    ctx = rclpy.Context()
    rclpy.init(args=ros_args, context=ctx)
    try:
        ex = make_executor(context=ctx)
        results = run_checks(a.role, ctx, ex, a.namespace, a.timeout, a.world_frame, a.body_frame, a.force, a.steps)
        for name, ok, detail in results:
            print(f"{'PASS' if ok else 'FAIL'}  {name}{'  (' + detail + ')' if detail else ''}")
        failed = sum(not ok for _, ok, _ in results)
        print(f"{len(results) - failed} passed, {failed} failed")
        return 1 if failed else 0
    finally:
        rclpy.try_shutdown(context=ctx)


if __name__ == "__main__":
    raise SystemExit(main())
