"""kernels/flat.py: named state in one float64 buffer, read and written by generated numba code exactly as the
Python side lays it out."""
from typing import NamedTuple

import numpy as np
import pytest

from auv_fsmc.core.kernels.flat import Layout, compiled_module, imports


class Inner(NamedTuple):
    on: bool
    gain: float


class Outer(NamedTuple):
    n: int
    x: float
    flags: np.ndarray       # bool (3,)
    rows: np.ndarray        # float (2, 3)
    pair: tuple
    inner: Inner
    empty: np.ndarray       # float (0,)


def _value(rng):
    return Outer(int(rng.integers(-5, 6)), float(rng.normal()), rng.random(3) > 0.5, rng.normal(size=(2, 3)),
                 (float(rng.normal()), (float(rng.normal()), bool(rng.random() > 0.5))),
                 Inner(bool(rng.random() > 0.5), float(rng.normal())), np.zeros(0))


def _equal(a, b):
    if isinstance(a, np.ndarray):
        return a.dtype == np.asarray(b).dtype and np.array_equal(a, b)
    if isinstance(a, tuple):
        return type(a) is type(b) and len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def test_a_value_flattened_and_rebuilt_is_the_value_with_its_types():
    rng = np.random.default_rng(1)
    lay = Layout(_value(rng))
    assert lay.size == 1 + 1 + 3 + 6 + 3 + 2 + 0
    for _ in range(50):
        v = _value(rng)
        assert _equal(lay.unflatten(lay.flatten(v)), v)


def test_the_generated_numba_code_unpacks_and_packs_the_layout_python_writes(tmp_path):
    """unpack (numba) then pack (numba) gives the buffer back; a field read inside numba is the Python side's."""
    rng = np.random.default_rng(2)
    lay = Layout(_value(rng))
    assert imports(lay) == "from test_flat import Inner\nfrom test_flat import Outer\n"
    src = lay.source("o") + '''

def roundtrip(b, out):
    v = unpack_o(b)
    pack_o(v, out)
    return v.rows[1, 2] + v.inner.gain + v.n
'''
    mod = compiled_module("test_flat", imports(lay) + src, ("unpack_o", "pack_o", "roundtrip"), tmp_path)
    for _ in range(20):
        v = _value(rng)
        b = lay.flatten(v)
        out = np.full(lay.size, np.nan)
        got = mod.roundtrip(b, out)
        assert np.array_equal(out, b)
        assert got == v.rows[1, 2] + v.inner.gain + v.n


def test_a_field_reader_gives_the_field_as_the_python_binding_holds_it():
    rng = np.random.default_rng(3)
    v = _value(rng)
    lay = Layout(v)
    vals = lay.flatten(v).tolist()
    assert lay.reader("flags")(vals) == v.flags.tolist() and lay.reader("rows")(vals) == v.rows.tolist()
    assert lay.reader("x")(vals) == v.x and lay.reader("inner")(vals) == v.inner
    assert lay.reader("pair")(vals) == v.pair


@pytest.mark.parametrize("bad", [np.zeros(3, dtype=np.int64), np.zeros((2, 2, 2)), [1.0, 2.0], "text"])
def test_what_a_flat_buffer_cannot_hold_is_refused(bad):
    """Integer arrays, arrays of three dimensions, lists (the python binding's containers: the numba form's
    arrays are laid out) and other objects."""
    with pytest.raises(TypeError):
        Layout(Inner(True, bad)).source("x")
