"""Named state in one flat float64 buffer, for a compiled step called once per message.

numba unboxes a named tuple field by field on every call from Python: the controller's ControlParams and
ControlState (36 fields, tuples of tuples, eight arrays) cost 8 us to pass in and 4 to hand back, about four
times its law (docs/kernels.md). One float64 array costs a fraction of a microsecond. So a component that a
node steps per message keeps its parameters and its state each in one buffer, laid out once from a template
value (`Layout`), and its compiled entry unpacks them inside numba, steps and packs the new state back.

Leaves: float, int and bool (stored as floats: exact for the integers a state holds), float and bool arrays
(rows of the buffer; a float array is unpacked as a view, so a compiled step that writes its state in place
writes the buffer). Containers: tuples and named tuples, nested. The layout is the value's structure, so a field
added to a named tuple needs nothing here. `source` writes the functions that unpack and pack a layout, the
caller writes its entry around them (core/control.py's FlatControlStep), and `compiled_module` compiles the
whole with numba, cached on disk like the kernels.
"""
import os
from pathlib import Path

import numpy as np


def _named(v):
    return isinstance(v, tuple) and hasattr(type(v), "_fields")


class Layout:
    """Where each leaf of a value shaped like `template` lives in a flat float64 buffer of `size` entries."""

    def __init__(self, template):
        self.template = template
        self.classes = {}           # named tuple classes the generated code constructs, by name
        self.size = self._walk(template, 0)
        self.fields = {}            # a named tuple template's top-level fields: (offset, template)
        if _named(template):
            off = 0
            for name, v in zip(template._fields, template):
                self.fields[name] = (off, v)
                off = self._walk(v, off)

    def _walk(self, v, off):
        """The offset after v's leaves, starting at off."""
        if isinstance(v, (bool, np.bool_, int, np.integer, float, np.floating)):
            return off + 1
        if isinstance(v, np.ndarray):
            if v.dtype not in (np.float64, np.bool_):
                raise TypeError(f"a flat buffer holds float and bool arrays, not {v.dtype}")
            return off + v.size
        if isinstance(v, tuple):
            if _named(v):
                self.classes[type(v).__name__] = type(v)
            for x in v:
                off = self._walk(x, off)
            return off
        raise TypeError(f"a flat buffer holds floats, ints, bools, their arrays and tuples, not {type(v).__name__}")

    # -- Python side: once per set-up, or to read a state back --------------------------------------------------
    def flatten(self, value, out=None):
        """value's leaves in a float64 buffer (out, if given, is written)."""
        buf = np.empty(self.size) if out is None else out
        leaves = []
        _leaves(value, leaves)
        if len(leaves) != self.size:
            raise ValueError(f"a value of {len(leaves)} entries does not fit a layout of {self.size}")
        buf[:] = leaves
        return buf

    def unflatten(self, buf):
        """The value buf holds, shaped like the template (arrays as fresh arrays)."""
        vals = buf.tolist()
        return _rebuild(self.template, vals, [0])

    def reader(self, field):
        """A function of vals (buf.tolist()) giving the top-level field `field` of a named tuple template: a list
        (an array of one dimension), a list of rows (two), a tuple or a scalar; bools as bools. Made once: it
        reads by slices, for a value read every step."""
        off, t = self.fields[field]
        if isinstance(t, np.ndarray):
            rows, cols = (None, t.size) if t.ndim == 1 else t.shape
            conv = (lambda r: [v != 0.0 for v in r]) if t.dtype == np.bool_ else (lambda r: r)
            if rows is None:
                return lambda vals: conv(vals[off:off + cols])
            return lambda vals: [conv(vals[off + i * cols:off + (i + 1) * cols]) for i in range(rows)]
        if type(t) is tuple and all(type(v) is float for v in t):
            return lambda vals: tuple(vals[off:off + len(t)])
        return lambda vals: _rebuild(t, vals, [off], lists=True)

    # -- numba side: the unpack and pack functions' source ------------------------------------------------------
    def source(self, name):
        """Python source of `unpack_<name>(b)` (the value in b) and `pack_<name>(v, b)` (v's leaves into b)."""
        expr, _ = _unpack_expr(self.template, 0)
        lines = []
        _pack_lines(self.template, "v", 0, lines, "    ")
        return (f"def unpack_{name}(b):\n    return {expr}\n\n\n"
                f"def pack_{name}(v, b):\n" + "\n".join(lines or ["    pass"]) + "\n")


def _leaves(v, out):
    if isinstance(v, np.ndarray):
        out.extend(v.astype(float).ravel().tolist())
    elif isinstance(v, (tuple, list)):
        for x in v:
            _leaves(x, out)
    else:
        out.append(float(v))


def _rebuild(t, vals, pos, lists=False):
    i = pos[0]
    if isinstance(t, (bool, np.bool_)):
        pos[0] += 1
        return vals[i] != 0.0
    if isinstance(t, (int, np.integer)):
        pos[0] += 1
        return int(vals[i])
    if isinstance(t, (float, np.floating)):
        pos[0] += 1
        return vals[i]
    if isinstance(t, np.ndarray):
        pos[0] += t.size
        a = np.array(vals[i:i + t.size]).reshape(t.shape)
        a = a != 0.0 if t.dtype == np.bool_ else a
        return a.tolist() if lists else a
    items = [_rebuild(x, vals, pos, lists) for x in t]
    return type(t)(*items) if _named(t) else tuple(items)


def _unpack_expr(t, off):
    """(numba expression of the value shaped like t at b[off:], offset after it)."""
    if isinstance(t, (bool, np.bool_)):
        return f"(b[{off}] != 0.0)", off + 1
    if isinstance(t, (int, np.integer)):
        return f"int(b[{off}])", off + 1
    if isinstance(t, (float, np.floating)):
        return f"b[{off}]", off + 1
    if isinstance(t, np.ndarray):
        end = off + t.size
        view = f"b[{off}:{end}].reshape({tuple(t.shape)})" if t.ndim != 1 else f"b[{off}:{end}]"
        return (f"({view} != 0.0)" if t.dtype == np.bool_ else view), end
    parts = []
    for x in t:
        e, off = _unpack_expr(x, off)
        parts.append(e)
    if _named(t):
        return f"{type(t).__name__}({', '.join(parts)})", off
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")", off


def _pack_lines(t, expr, off, lines, ind):
    """Append the statements writing the value `expr` (shaped like t) into b[off:]; the offset after it."""
    if isinstance(t, (bool, np.bool_)):
        lines.append(f"{ind}b[{off}] = 1.0 if {expr} else 0.0")
        return off + 1
    if isinstance(t, (int, np.integer, float, np.floating)):
        lines.append(f"{ind}b[{off}] = {expr}")
        return off + 1
    if isinstance(t, np.ndarray):
        if t.ndim not in (1, 2):
            raise TypeError(f"a flat buffer holds arrays of one or two dimensions, not {t.ndim}")
        rows, cols = (1, t.shape[0]) if t.ndim == 1 else t.shape
        item = f"{expr}[j]" if t.ndim == 1 else f"{expr}[i, j]"
        val = f"(1.0 if {item} else 0.0)" if t.dtype == np.bool_ else item
        if t.size:
            lines.append(f"{ind}for i in range({rows}):")
            lines.append(f"{ind}    for j in range({cols}):")
            lines.append(f"{ind}        b[{off} + i * {cols} + j] = {val}")
        return off + t.size
    for k, x in enumerate(t):
        off = _pack_lines(x, f"{expr}[{k}]", off, lines, ind)
    return off


GENERATED = Path(__file__).resolve().parent / "__pycache__" / "flat"


def imports(*layouts):
    """The import lines of the named tuple classes the layouts' generated code constructs."""
    classes = {}
    for lay in layouts:
        classes.update(lay.classes)
    return "".join(f"from {c.__module__} import {n}\n" for n, c in sorted(classes.items()))


def compiled_module(name, source, jitted, directory=None):
    """The module of generated `source` with the functions `jitted` compiled by numba: written as
    <directory>/<name>_<hash of source>.py (default GENERATED) and imported, so numba caches it on disk like the
    kernels (a cold compile of the controller's step takes about 10 s, a start from the cache under one); where
    that directory cannot be written (a read-only install), compiled in memory at every start."""
    import hashlib
    import importlib.util
    import sys
    import types
    digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    mod_name = f"auv_fsmc_flat_{name}_{digest}"
    if mod_name in sys.modules:
        return sys.modules[mod_name]
    text = ("import numba\n" + source + "\n\n" +
            "".join(f"{f} = numba.njit(cache={{cache}})({f})\n" for f in jitted))
    directory = Path(directory) if directory is not None else GENERATED
    path = directory / f"{name}_{digest}.py"
    try:
        directory.mkdir(parents=True, exist_ok=True)
        if not path.exists():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text.replace("{cache}", "True"))
            os.replace(tmp, path)        # atomic: nodes starting together write the same file
        spec = importlib.util.spec_from_file_location(mod_name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = mod
        spec.loader.exec_module(mod)
    except OSError:
        mod = types.ModuleType(mod_name)
        exec(compile(text.replace("{cache}", "False"), f"<{mod_name}>", "exec"), vars(mod))
        sys.modules[mod_name] = mod
    return mod


def clear_generated():
    """Remove the generated modules and their compiled caches (kernels/numba_cache.py's stamp, when the kernels change:
    a cached entry holds the steps it inlined)."""
    import shutil
    shutil.rmtree(GENERATED, ignore_errors=True)
