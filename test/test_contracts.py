"""Our nodes pass the role contracts that a vehicle-driver author can run against theirs."""
import pytest

pytest.importorskip("rclpy", exc_type=ImportError)

from auv_fsmc.contracts import run_checks  # noqa: E402
from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode  # noqa: E402
from auv_fsmc.nodes.los_guidance import LosGuidanceNode  # noqa: E402
from auv_fsmc.nodes.plant_sim import PlantSim  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("role,cls", [("plant", PlantSim), ("guidance", LosGuidanceNode),
                                      ("controller", FsmcControllerNode)])
def test_role_contract(ros, role, cls):
    node = cls(context=ros.context, namespace="/auv7")
    ex = make_executor(context=ros.context)
    ex.add_node(node)
    try:
        results = run_checks(role, ros.context, ex, namespace="/auv7", timeout=5.0)
    finally:
        ex.shutdown()
        node.destroy_node()
    failed = [r for r in results if not r[1]]
    assert not failed, failed
    assert len(results) >= 1


def test_contract_catches_a_wrong_sign_controller(ros, monkeypatch):
    """A controller that publishes FRD numbers as if they were FLU fails the sign checks."""
    import auv_fsmc.nodes.fsmc_controller as fc

    from auv_fsmc.wire import cdr

    def frd_on_the_wire(tau, stamp_ns, body_frame):
        return cdr.pack_wrench(stamp_ns, body_frame, tau[:3], tau[3:])
    monkeypatch.setattr(fc, "wrench_bytes", frd_on_the_wire)
    node = FsmcControllerNode(context=ros.context)
    ex = make_executor(context=ros.context)
    ex.add_node(node)
    try:
        results = dict((n, ok) for n, ok, _ in run_checks("controller", ros.context, ex, timeout=5.0))
    finally:
        ex.shutdown()
        node.destroy_node()
    assert not results["too shallow: downward force (FLU force.z < 0)"]
    assert not results["desired heading to starboard: clockwise torque (FLU torque.z < 0)"]


def test_our_guidance_publishes_the_accelerations_and_a_wrong_frame_fails(ros, monkeypatch):
    import auv_fsmc.nodes.los_guidance as lg
    name = "guidance/accel (optional) is stamped like the references, finite, in base_link"

    def run():
        node = LosGuidanceNode(context=ros.context)
        ex = make_executor(context=ros.context)
        ex.add_node(node)
        try:
            return {n: (ok, why) for n, ok, why in run_checks("guidance", ros.context, ex, timeout=5.0)}
        finally:
            ex.shutdown()
            node.destroy_node()
    ok, why = run()[name]
    assert ok and "not published" not in why
    real = lg.accel_bytes
    monkeypatch.setattr(lg, "accel_bytes", lambda ref, ns, body: real(ref, ns, "base_link_frd"))
    ok, why = run()[name]
    assert not ok and "base_link_frd" in why
