"""package.xml declares what the code imports, with keys rosdep can resolve (the resolution
itself against rosdistro's files: test/rosdep_keys.py, run by hand on a fetched rosdistro)."""
import ast
import sys
from pathlib import Path

import pytest

from rosdep_keys import package_keys, resolves

REPO = Path(__file__).resolve().parents[1]
# third-party Python modules the package imports -> the rosdep key that installs them
PYTHON_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml", "tqdm": "python3-tqdm",
               "matplotlib": "python3-matplotlib", "mcap": "mcap-ros2-support",
               "lz4": "mcap-ros2-support"}      # mcap's own dependency, as zstandard is
OPTIONAL = {"numba", "dask"}      # extras (`fast`, `dask`): imported only where present


def _imports():
    mods = set()
    for f in (REPO / "auv_fsmc").rglob("*.py"):
        if "__pycache__" in f.parts:        # generated (kernels/flat.py's compiled entries), not the package's source
            continue
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                mods.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods.add(node.module.split(".")[0])
    return mods - set(sys.stdlib_module_names) - {"auv_fsmc"}


def _is_ros_package(name):
    """A ROS package is installed with share/<name>/package.xml (the ament index's layout)."""
    return (Path(sys.prefix) / "share" / name / "package.xml").is_file()


def test_every_import_is_declared():
    declared = set(package_keys(REPO / "package.xml"))
    missing = []
    for mod in sorted(_imports() - OPTIONAL):
        if mod in PYTHON_KEYS:
            key = PYTHON_KEYS[mod]
        elif _is_ros_package(mod) or mod == "tf2_msgs":     # tf2_msgs: not in the pip wheels, a ROS package
            key = mod
        else:
            pytest.fail(f"auv_fsmc imports {mod!r}, which is neither a ROS package nor mapped to a rosdep key here")
        if key not in declared:
            missing.append(f"{mod} ({key})")
    assert not missing, f"imported but not in package.xml: {missing}"


def test_no_key_that_rosdistro_never_had():
    """python3-zstandard broke `rosdep install` (never a rosdep key; the mcap pip key brings it)."""
    assert "python3-zstandard" not in package_keys(REPO / "package.xml")


@pytest.mark.parametrize("entry, ok", [
    ({"ubuntu": ["python3-x"], "debian": ["python3-x"]}, True),
    ({"ubuntu": {"pip": {"packages": ["x"]}}, "debian": {"pip": {"packages": ["x"]}}}, True),
    ({"ubuntu": {"*": ["python3-x"], "focal": None}, "debian": {"bookworm": ["python3-x"]}}, True),
    ({"ubuntu": {"noble": None, "*": ["python3-x"]}, "debian": ["python3-x"]}, False),   # null on noble
    ({"ubuntu": {"jammy": ["python3-x"]}, "debian": ["python3-x"]}, False),              # no noble, no '*'
    ({"fedora": ["python3-x"]}, False),
    (None, False),
])
def test_the_resolver_follows_rosdeps_rules(entry, ok):
    assert (resolves(entry, "ubuntu", "noble") and resolves(entry, "debian", "bookworm")) is ok
