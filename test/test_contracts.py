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

    def frd_on_the_wire(tau, stamp_ns, body_frame, conv=None):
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
    monkeypatch.setattr(lg, "accel_bytes", lambda ref, ns, body, conv=None: real(ref, ns, "base_link_frd"))
    ok, why = run()[name]
    assert not ok and "base_link_frd" in why


@pytest.mark.parametrize("role,cls", [("plant", PlantSim), ("guidance", LosGuidanceNode),
                                      ("controller", FsmcControllerNode)])
def test_a_rep105_node_passes_with_its_frame_names(ros, role, cls):
    """odom -> base_link (REP-105): the checks take the frame names instead of failing the node."""
    from rclpy.parameter import Parameter
    node = cls(context=ros.context, parameter_overrides=[Parameter("world_frame", value="odom")])
    ex = make_executor(context=ros.context)
    ex.add_node(node)
    try:
        results = run_checks(role, ros.context, ex, timeout=5.0, world="odom", body="base_link")
        wrong = run_checks(role, ros.context, ex, timeout=2.0) if role == "plant" else []
    finally:
        ex.shutdown()
        node.destroy_node()
    assert not [r for r in results if not r[1]], results
    if role == "plant":      # told the wrong names, the check says which
        assert [n for n, ok, _ in wrong if not ok] == ["odom frames are world/base_link"]


def test_the_plant_check_says_what_it_commands_and_can_be_bounded(ros):
    from auv_fsmc.contracts.checks import plant_plan
    assert "200 N forward" in plant_plan(200.0, 10) and "10 steps" in plant_plan(200.0, 10)
    assert "no force" in plant_plan(0.0, 10)
    node = PlantSim(context=ros.context)
    ex = make_executor(context=ros.context)
    ex.add_node(node)
    try:
        results = run_checks("plant", ros.context, ex, timeout=5.0, force=0.0)
        steps_before = node.stats["steps"]
        bounded = run_checks("plant", ros.context, ex, timeout=5.0, force=50.0, steps=3)
    finally:
        ex.shutdown()
        node.destroy_node()
    assert [n for n, _, _ in results] == ["plant publishes odom", "odom is finite with a unit quaternion",
                                          "odom frames are world/base_link"]
    assert steps_before == 0                  # --force 0: the vehicle was never commanded
    assert dict((n, d) for n, _, d in bounded)["odom stamps advance as commands are answered"] == "3 of 3 steps"


def test_the_cli_announces_before_commanding_and_refuses_hostile_bounds():
    import subprocess
    import sys
    from pathlib import Path
    exe = str(Path(sys.executable).parent / "contract_check")
    bad = subprocess.run([exe, "plant", "--force", "nan"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--force nan" in bad.stderr
    bad = subprocess.run([exe, "plant", "--steps", "-1"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--steps -1" in bad.stderr


@pytest.mark.parametrize("role,cls", [("guidance", LosGuidanceNode), ("controller", FsmcControllerNode)])
def test_a_second_check_of_the_same_node_passes(ros, role, cls):
    """The node saw the first check's stamps: the second one's are later and adopted, never 'backwards'."""
    node = cls(context=ros.context)
    ex = make_executor(context=ros.context)
    ex.add_node(node)
    try:
        first = run_checks(role, ros.context, ex, timeout=5.0)
        second = run_checks(role, ros.context, ex, timeout=5.0)
    finally:
        ex.shutdown()
        node.destroy_node()
    assert not [r for r in first if not r[1]], first
    assert not [r for r in second if not r[1]], second


def test_a_thruster_plant_passes_and_says_why_no_force_was_commanded(ros):
    from rclpy.parameter import Parameter
    node = PlantSim(context=ros.context, parameter_overrides=[Parameter("actuation", value="thrusters")])
    ex = make_executor(context=ros.context)
    ex.add_node(node)
    try:
        results = run_checks("plant", ros.context, ex, timeout=5.0)
    finally:
        ex.shutdown()
        node.destroy_node()
    assert not [r for r in results if not r[1]], results
    assert any("thruster_cmd" in n and "thruster_allocator" in d for n, _, d in results)
    assert node.stats["steps"] == 0
