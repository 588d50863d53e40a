"""Every import points down the package's floors (README, "Layout"), function-level imports
included, and the modules import each other without a cycle."""
import ast
from pathlib import Path

import auv_fsmc

ROOT = Path(auv_fsmc.__file__).parent
FLOORS = {"core": 0, "wire": 1, "nodes": 2, "recording": 3, "contracts": 3, "apps": 4, "study": 5}


def _sources(folder):
    """The package's source files under folder: not what is generated under __pycache__ (kernels/flat.py's
    compiled entries)."""
    return [p for p in folder.rglob("*.py") if "__pycache__" not in p.parts]


def _module(path):
    return ".".join(("auv_fsmc",) + path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


def _imports(path):
    """The auv_fsmc modules a file imports, anywhere in it (relative imports resolved)."""
    mod = _module(path)
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[:len(pkg.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("auv_fsmc"):
                out.add(target)
                out.update(f"{target}.{a.name}" for a in node.names)   # `from . import cdr`
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("auv_fsmc"))
    return out


def _floor(mod):
    parts = mod.split(".")
    return FLOORS.get(parts[1]) if len(parts) > 1 else None


def test_every_import_points_down_the_floors():
    up = []
    for path in _sources(ROOT):
        mod = _module(path)
        here = _floor(mod)
        if here is None:
            continue
        for target in _imports(path):
            there = _floor(target)
            if there is not None and there > here:
                up.append(f"{mod} -> {target}")
    assert not up, up
    assert set(FLOORS) == {p.name for p in ROOT.iterdir() if p.is_dir() and (p / "__init__.py").exists()}


def test_the_core_never_imports_rclpy_or_messages():
    for path in _sources(ROOT / "core"):
        src = path.read_text()
        for name in ("rclpy", "nav_msgs", "geometry_msgs", "sensor_msgs"):
            assert f"import {name}" not in src and f"from {name}" not in src, (path, name)


def test_no_import_cycles_between_modules():
    mods = {_module(p): p for p in _sources(ROOT)}
    graph = {m: {t for t in _imports(p) if t in mods and t != m} for m, p in mods.items()}
    state = {}

    def visit(m, stack):
        state[m] = 1
        for t in graph[m]:
            if state.get(t) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(t):] + [t]))
            if t not in state:
                visit(t, stack + [t])
        state[m] = 2
    for m in graph:
        if m not in state:
            visit(m, [m])
