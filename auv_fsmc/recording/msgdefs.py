"""Message definitions and type hashes as rosbag2 stores them in MCAP schemas and channels.

The schema of a type is its `.msg` text followed by every dependency, each after a line of
80 '=' and `MSG: pkg/Type`, found depth-first over the field types in sorted order, each
type once: the layout rosbag2's message definition cache writes. The `.msg` and `.json`
files come from the installed share/<pkg>/msg/ directories (ament index, or the Python
prefix's share/ for the pip wheels).
"""
import functools
import json
import os
import re
import sys
from pathlib import Path

SEPARATOR = "=" * 80
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
              "uint32", "int64", "uint64", "string", "wstring"}
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_TYPE_NAME = re.compile(r"^([a-zA-Z][a-zA-Z0-9_]*)/(?:(msg|srv)/)?([a-zA-Z][a-zA-Z0-9_]*)$")


class DefinitionNotFound(LookupError):
    pass


def _share_dirs():
    dirs = [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    dirs.append(Path(sys.prefix) / "share")
    return dirs


@functools.lru_cache(maxsize=None)
def _find(package, sub, name, ext):
    for share in _share_dirs():
        f = share / package / sub / f"{name}{ext}"
        if f.is_file():
            return f
    raise DefinitionNotFound(f"{package}/{sub}/{name}{ext} is not installed (searched {[str(d) for d in _share_dirs()]})")


def split_type(type_name):
    m = _TYPE_NAME.match(type_name)
    if not m:
        raise DefinitionNotFound(f"type name {type_name!r} is not of the form pkg/msg/Type")
    return m.group(1), m.group(2) or "msg", m.group(3)


def msg_text(type_name):
    pkg, sub, name = split_type(type_name)
    return _find(pkg, sub, name, ".msg").read_text()


def dependencies(text, package):
    deps = set()
    for t in _FIELD_TYPE.findall(text):
        if t in PRIMITIVES:
            continue
        deps.add(t if "/" in t else f"{package}/{t}")
    return sorted(deps)


@functools.lru_cache(maxsize=None)
def full_definition(type_name):
    """The ros2msg schema text of `type_name` (e.g. 'nav_msgs/msg/Odometry')."""
    seen = set()

    def rec(name, depth):
        if depth > 50:
            raise DefinitionNotFound(f"definition of {type_name} nests too deep")
        pkg = split_type(name)[0]
        text = msg_text(name)
        out = text
        for dep in dependencies(text, pkg):
            if dep not in seen:
                seen.add(dep)
                out += "\n" + SEPARATOR + "\nMSG: " + dep + "\n" + rec(dep, depth + 1)
        return out

    return rec(type_name, 0)


@functools.lru_cache(maxsize=None)
def type_hash(type_name):
    """RIHS01 type description hash from the installed `.json`, or '' when there is none."""
    pkg, sub, name = split_type(type_name)
    try:
        doc = json.loads(_find(pkg, sub, name, ".json").read_text())
    except (DefinitionNotFound, ValueError):
        return ""
    for h in doc.get("type_hashes", []):
        if h.get("type_name") == f"{pkg}/{sub}/{name}":
            return h.get("hash_string", "")
    return ""


def message_class(type_name):
    """The Python class of a ROS message type name."""
    import importlib
    pkg, sub, name = split_type(type_name)
    try:
        return getattr(importlib.import_module(f"{pkg}.{sub}"), name)
    except (ImportError, AttributeError):
        raise DefinitionNotFound(f"message type {type_name} is not importable") from None
