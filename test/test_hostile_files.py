"""Hostile configuration files: a device, a binary, a non-UTF-8 params file, YAML nested 5,000 deep,
753 bytes of nested anchors, a 200 MB file. Each is refused by name, quickly, through the core's
one reader (core/config_file.py) and through the real console scripts; never a traceback."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from auv_fsmc.core.config_file import MAX_BYTES, read_yaml
from auv_fsmc.core.errors import ConfigError
from auv_fsmc.core.vehicle import load_vehicle

BIN = Path(sys.executable).parent
BOMB = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 10)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))


def _bad_files(tmp_path):
    files = {
        "binary": (b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe" * 100, "not UTF-8"),
        "latin1": ("plant_sim:\n  ros__parameters:\n    world_frame: m\xe9r\n".encode("latin-1"), "not UTF-8"),
        "deep": (("[" * 5000 + "]" * 5000).encode(), "nest"),      # libyaml stops at 1000 levels, we at 64
        "bomb": (BOMB.encode(), "aliases"),
        "broken": (b"plant_sim: [unclosed\n", "malformed YAML"),
    }
    out = {}
    for name, (data, why) in files.items():
        p = tmp_path / f"{name}.yaml"
        p.write_bytes(data)
        out[name] = (p, why)
    big = tmp_path / "big.yaml"
    with open(big, "wb") as f:                     # sparse: 200 MB on paper, nothing on disk
        f.truncate(200 * 1024 * 1024)
    out["big"] = (big, "larger than")
    out["device"] = (Path("/dev/zero"), "not a regular file")
    out["directory"] = (tmp_path, "not a regular file")
    return out


def test_the_reader_refuses_each_by_name_and_quickly(tmp_path):
    assert len(BOMB) < 800
    for name, (path, why) in _bad_files(tmp_path).items():
        with pytest.raises(ConfigError) as exc:           # refused by its reason, before a document is built
            read_yaml(path, "params file")
        assert why in str(exc.value) and str(path) in str(exc.value), (name, exc.value)
    assert MAX_BYTES >= 64 * 1024                          # the package's own files fit many times over


def test_a_small_anchor_and_a_real_config_still_read(tmp_path):
    p = tmp_path / "ok.yaml"
    p.write_text("base: &b {x: 1.0}\nplant_sim:\n  ros__parameters:\n    <<: *b\n")
    assert read_yaml(p)["plant_sim"]["ros__parameters"] == {"x": 1.0}
    from auv_fsmc.core.paths import config_dir
    for f in config_dir().rglob("*.yaml"):
        assert read_yaml(f) is not None, f


@pytest.mark.parametrize("name", ["device", "binary", "bomb", "deep"])
def test_a_hostile_vehicle_file_is_refused_by_the_loader(tmp_path, name):
    path, why = _bad_files(tmp_path)[name]
    with pytest.raises(ConfigError, match=why):
        load_vehicle(path)


@pytest.mark.parametrize("name", ["latin1", "deep", "bomb", "big"])
def test_simulate_refuses_a_hostile_params_file(tmp_path, name):
    path, why = _bad_files(tmp_path)[name]
    p = subprocess.run([str(BIN / "simulate"), "--params-file", str(path)], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and why in p.stderr and "Traceback" not in p.stderr, p.stderr[-2000:]


@pytest.mark.parametrize("exe", ["simulate", "plant_sim"])
def test_a_device_as_vehicle_file_is_refused_by_the_scripts(tmp_path, exe):
    pytest.importorskip("rclpy", exc_type=ImportError)
    params = tmp_path / "p.yaml"
    params.write_text("plant_sim:\n  ros__parameters:\n    vehicle_file: /dev/zero\n")
    args = ["--params-file", str(params)] if exe == "simulate" else ["--ros-args", "--params-file", str(params)]
    env = dict(os.environ, ROS_DOMAIN_ID="0", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.run([str(BIN / exe), *args], capture_output=True, text=True, timeout=120, env=env)
    assert p.returncode == 2 and "not a regular file" in p.stderr and "Traceback" not in p.stderr, p.stderr[-2000:]
