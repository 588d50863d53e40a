"""Does every dependency key of package.xml resolve for ROS 2 Jazzy, as `rosdep install
--from-paths . --ignore-src` would resolve it on Ubuntu noble and Debian bookworm?

Checked against a checkout of ros/rosdistro (its `rosdep/*.yaml` system keys and
`jazzy/distribution.yaml` ROS packages), which this machine cannot download at test time:

    python test/rosdep_keys.py /path/to/rosdistro        # a work tree or a bare git directory

prints one line per key and exits 1 if any does not resolve. The resolver follows rosdep's
rules (rosdep2/lookup.py): a key names a ROS package of the distribution, or an entry of a
rosdep yaml whose OS entry is a package list, an installer mapping (`pip: packages: [...]`), or a
per-codename mapping with the codename or '*' not null.
"""
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

DEP_TAGS = ("depend", "build_depend", "buildtool_depend", "exec_depend", "test_depend", "build_export_depend")
TARGETS = (("ubuntu", "noble"), ("debian", "bookworm"))
INSTALLERS = ("apt", "pip", "packages", "source", "homebrew")


def package_keys(package_xml):
    root = ET.parse(package_xml).getroot()
    return sorted({el.text.strip() for tag in DEP_TAGS for el in root.iter(tag) if el.text})


def resolves(entry, os_name, codename):
    """Whether a rosdep yaml entry (the mapping under a key) installs something on this OS."""
    if not isinstance(entry, dict):
        return False
    e = entry.get(os_name)
    if e is None:
        return False
    if isinstance(e, list):
        return bool(e)
    if isinstance(e, dict):
        if any(k in e for k in INSTALLERS):
            return True
        if codename in e:
            v = e[codename]
        elif "*" in e:
            v = e["*"]
        else:
            return False
        return bool(v)
    return False


def _read(root, rel):
    root = Path(root)
    if (root / rel).is_file():
        return (root / rel).read_text()
    return subprocess.run(["git", "--git-dir", str(root), "show", f"HEAD:{rel}"], check=True, capture_output=True,
                          text=True).stdout


def load_rosdistro(root, distro="jazzy"):
    """(system keys: {key: entry}, ROS package names of the distribution)."""
    keys = {}
    for name in ("base.yaml", "python.yaml", "ruby.yaml"):
        keys.update(yaml.safe_load(_read(root, f"rosdep/{name}")) or {})
    dist = yaml.safe_load(_read(root, f"{distro}/distribution.yaml"))
    pkgs = set()
    for repo_name, repo in (dist.get("repositories") or {}).items():
        rel = repo.get("release") or {}
        pkgs.update(rel.get("packages") or ([repo_name] if rel else []))
    return keys, pkgs


def check(package_xml, root):
    """[(key, 'ros package' | 'resolves' | 'DOES NOT RESOLVE on ...')] for every key."""
    keys, pkgs = load_rosdistro(root)
    out = []
    for k in package_keys(package_xml):
        if k in pkgs:
            out.append((k, "ros package"))
            continue
        bad = [f"{o} {c}" for o, c in TARGETS if not resolves(keys.get(k), o, c)]
        out.append((k, f"DOES NOT RESOLVE on {', '.join(bad)}" if bad else "resolves"))
    return out


if __name__ == "__main__":
    rows = check(Path(__file__).resolve().parents[1] / "package.xml", sys.argv[1])
    for k, v in rows:
        print(f"{k:24s} {v}")
    sys.exit(1 if any(v.startswith("DOES") for _, v in rows) else 0)
