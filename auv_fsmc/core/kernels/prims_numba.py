"""The kernels' primitives (prims.py) compiled by numba, for one vehicle in nopython mode."""
import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

from . import prims

tanh, exp = math.tanh, math.exp


@numba.njit(cache=True)
def where(c, a, b):
    return a if c else b


@numba.njit(cache=True)
def sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@numba.njit(cache=True)
def clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@numba.njit(cache=True)
def maximum(a, b):
    return b if b > a else a


@numba.njit(cache=True)
def not_(c):
    return not c


@numba.njit(cache=True)
def every(c):
    return c


@numba.njit(cache=True)
def rows(n, like):
    return np.zeros(n)


cos, sin, tan = math.cos, math.sin, math.tan


# A state is a tuple (8 numbers for the paper model, 12 for the 6-DOF), kept on the stack: no
# allocation per RK4 stage. numba cannot build a tuple component by component in a loop, so these
# two are generated per tuple length (`overload`), each component the same expression as prims.py's.
def axpy(x, a, k):
    """x + a k, component by component."""
    return prims.axpy(x, a, k)


def rk4_sum(x, h6, k1, k2, k3, k4):
    """x + h/6 (k1 + 2 (k2 + k3) + k4), component by component."""
    return prims.rk4_sum(x, h6, k1, k2, k3, k4)


def _generated(name, params, component, n):
    body = ", ".join(component.format(i=i) for i in range(n))
    ns = {}
    exec(f"def {name}({params}):\n    return ({body},)\n", ns)      # noqa: S102  (generated from the lines above)
    return ns[name]


@overload(axpy)
def _axpy(x, a, k):
    if isinstance(x, types.UniTuple):
        return _generated("axpy_n", "x, a, k", "x[{i}] + a * k[{i}]", x.count)


@overload(rk4_sum)
def _rk4_sum(x, h6, k1, k2, k3, k4):
    if isinstance(x, types.UniTuple):
        return _generated("rk4_sum_n", "x, h6, k1, k2, k3, k4",
                          "x[{i}] + h6 * (k1[{i}] + 2.0 * (k2[{i}] + k3[{i}]) + k4[{i}])", x.count)


sqrt, atan, atan2, asin, hypot = math.sqrt, math.atan, math.atan2, math.asin, math.hypot
PI, TWO_PI = math.pi, 2.0 * math.pi


@numba.njit(cache=True)
def minimum(a, b):
    return b if b < a else a


@numba.njit(cache=True)
def any_(c):
    return c


@numba.njit(cache=True)
def wrap_pi(a):
    return (a + PI) % TWO_PI - PI


ceil = math.ceil


@numba.njit(cache=True)
def leg_at(legs, k):
    return legs[k]


isfinite = math.isfinite


@numba.njit(cache=True)
def put(log, k, row):
    for j in range(len(row)):
        log[k, j] = row[j]


@numba.njit(cache=True)
def put_rows(log, k, rows_, n):
    for i in range(n):
        for j in range(rows_.shape[1]):
            log[k, i, j] = rows_[i, j]


@numba.njit(cache=True)
def ceil_each(x):
    return float(math.ceil(x))


copysign = math.copysign


@numba.njit(cache=True)
def matrix6():
    return np.zeros((6, 6))


@numba.njit(cache=True)
def writable(c):
    """The container itself: compiled steps write their state in place."""
    return c


@numba.njit(cache=True)
def out_row(row, n, like):
    """The row itself (written in place)."""
    return row


@numba.njit(cache=True)
def fresh_matrix(buf):
    """The buffer itself: compiled steps write in place (no allocation per step)."""
    return buf
