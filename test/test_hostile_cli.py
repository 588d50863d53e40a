"""Hostile command lines and outputs: a kernel-binding typo, empty campaigns, two runs into one
folder, scenario names that are paths, a study that would delete files it did not write."""
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from auv_fsmc.core.errors import ConfigError
from auv_fsmc.nodes.isolation import claim_out_dir
from auv_fsmc.study.scenarios import load

BIN = Path(sys.executable).parent


def _run(exe, *args, env=None):
    return subprocess.run([str(BIN / exe), *map(str, args)], capture_output=True, text=True, timeout=300,
                          env={**os.environ, **(env or {})})


@pytest.mark.parametrize("exe", ["simulate", "campaign"])
def test_a_kernel_binding_typo_is_named(exe, tmp_path):
    p = _run(exe, *(["-n", "2", "--out", tmp_path / "c"] if exe == "campaign" else []),
             env={"AUV_FSMC_KERNELS": "numbaa"})
    assert p.returncode == 2 and "AUV_FSMC_KERNELS = 'numbaa' is not allowed" in p.stderr, p.stderr[-1500:]
    assert "Traceback" not in p.stderr


@pytest.mark.ros
def test_a_kernel_binding_typo_is_named_by_a_node_that_builds_the_6dof_model(tmp_path):
    """plant_sim (and mission_runner) on the 6-DOF model and fsmc_controller (its law) resolve the kernel binding
    at start-up: a typo exits 2 with its name."""
    from rosutil import fresh_domain_id
    p = _run("plant_sim", "--ros-args", "-p", "model:=fossen6dof", env={
        "AUV_FSMC_KERNELS": "numbaa", "ROS_DOMAIN_ID": str(fresh_domain_id()),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"})
    assert p.returncode == 2 and "AUV_FSMC_KERNELS = 'numbaa' is not allowed" in p.stderr, p.stderr[-1500:]
    assert "Traceback" not in p.stderr
    p = _run("fsmc_controller", env={      # its law's binding, whatever the model
        "AUV_FSMC_KERNELS": "numbaa", "ROS_DOMAIN_ID": str(fresh_domain_id()),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"})
    assert p.returncode == 2 and "AUV_FSMC_KERNELS = 'numbaa' is not allowed" in p.stderr, p.stderr[-1500:]
    assert "Traceback" not in p.stderr
    p = _run("mission_runner", "--model", "fossen6dof", "--no-record", "--out", tmp_path / "m",
             env={"AUV_FSMC_KERNELS": "numbaa"})
    assert p.returncode == 2 and "AUV_FSMC_KERNELS = 'numbaa' is not allowed" in p.stderr, p.stderr[-1500:]
    assert "Traceback" not in p.stderr


@pytest.mark.parametrize("args, needle", [(["-n", "0"], "-n 0"), (["-n", "-3"], "-n -3"),
                                          (["--batch", "0"], "--batch 0"), (["--workers", "0"], "--workers 0")])
def test_an_empty_campaign_is_refused(args, needle, tmp_path):
    p = _run("campaign", *args, "--out", tmp_path / "c")
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr, p.stderr[-1500:]
    assert not (tmp_path / "c").exists()


def test_two_campaigns_into_one_folder_the_second_is_refused(tmp_path):
    out = tmp_path / "c"
    first = _run("campaign", "-n", "2", "--modes", "fsmc", "--out", out)
    assert first.returncode == 0, first.stderr[-1500:]
    rows = json.loads((out / "campaign.json").read_text())["rows"]
    second = _run("campaign", "-n", "3", "--modes", "pid", "--out", out)
    assert second.returncode == 2 and "already holds files" in second.stderr
    assert json.loads((out / "campaign.json").read_text())["rows"] == rows        # the first is intact


def test_of_runs_claiming_one_empty_folder_at_once_exactly_one_gets_it(tmp_path):
    out, got, errors = tmp_path / "shared", [], []
    barrier = threading.Barrier(8)

    def claim():
        barrier.wait()
        try:
            got.append(claim_out_dir(out))
        except FileExistsError as exc:
            errors.append(str(exc))
    threads = [threading.Thread(target=claim) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(got) == 1 and len(errors) == 7


@pytest.mark.parametrize("name", ["a/b", "../up", "..", "with space", ""])
def test_a_scenario_name_that_is_not_a_file_name_is_refused(tmp_path, name):
    f = tmp_path / "s.yaml"
    f.write_text(json.dumps({"scenarios": [{"name": name, "title": "X", "params": "paper.yaml", "runner": "core"}]}))
    with pytest.raises(ConfigError, match="name"):
        load(f)


def test_a_malformed_study_file_is_named(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("scenarios: [ {name: x, title: }\n")
    with pytest.raises(ConfigError, match="study file .* malformed YAML"):
        load(f)


def test_the_study_removes_only_what_it_wrote(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(json.dumps({"seed": 1, "scenarios": [{"name": "tiny", "title": "Tiny", "params": "paper.yaml",
                                                          "runner": "core", "campaign": 2}]}))
    docs = tmp_path / "docs"
    mine = docs / "figures" / "mine.png"
    mine.parent.mkdir(parents=True)
    mine.write_bytes(b"a figure of mine")
    for k in range(2):
        p = _run("paper_study", "--scenarios", study, "--docs", docs, "--out", tmp_path / f"bags{k}")
        assert p.returncode == 0, p.stderr[-2000:]
        assert mine.read_bytes() == b"a figure of mine"
    listed = (docs / "figures" / ".paper_study_files").read_text().split()
    assert listed and "mine.png" not in listed and all((docs / "figures" / f).is_file() for f in listed)


def _params(tmp_path, text):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    return f


@pytest.mark.parametrize("text, needle", [
    ("plant_sim:\n  ros__parameters:\n    actuation: thrusters\n    vehicle_file: vehicles/remus100.yaml\n"
     "thruster_allocator:\n  ros__parameters:\n    vehicle_file: vehicles/paper.yaml\n",
     "plant_sim.vehicle_file = 'vehicles/remus100.yaml' and thruster_allocator.vehicle_file"),
    ("los_guidance:\n  ros__parameters:\n    max_stamp_jump: 0.05\n", "los_guidance.max_stamp_jump = 0.05"),
])
def test_parameters_that_only_fail_together_are_named_by_simulate_and_mission_runner(tmp_path, text, needle):
    f = _params(tmp_path, text)
    p = _run("simulate", "--params-file", f)
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr, p.stderr[-1500:]
    pytest.importorskip("rclpy", exc_type=ImportError)
    p = _run("mission_runner", "--params-file", f, "--quiet", "--no-record", "--out", tmp_path / "out")
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr, p.stderr[-1500:]


def test_repair_of_a_bag_with_nothing_readable_fails_and_writes_nothing(tmp_path):
    from auv_fsmc.recording.bag_writer import BagWriter
    w = BagWriter(tmp_path / "empty" / "empty_0.mcap")
    w.add_topic("/chatter", "std_msgs/msg/String")
    w.close()
    p = _run("mcap_repair", tmp_path / "empty", "--out", tmp_path / "fixed")
    assert p.returncode == 2 and "nothing to repair" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "fixed").exists()


@pytest.mark.parametrize("opt, needle", [(["--max-bag-duration", "-1"], "max_bag_duration = -1.0"),
                                         (["--max-bag-size", "100"], "max_bag_size = 100")])
def test_mission_runner_refuses_hostile_split_options(tmp_path, opt, needle):
    pytest.importorskip("rclpy", exc_type=ImportError)
    p = _run("mission_runner", *opt, "--quiet", "--out", tmp_path / "o")
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr, p.stderr[-1500:]
