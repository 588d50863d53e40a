"""The kernels' primitives (prims.py) compiled by numba, for one vehicle in nopython mode."""
import math

import numba
import numpy as np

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


# the compiled kernels integrate the paper model: a state of 8 components, kept in a tuple (no allocation)
@numba.njit(cache=True)
def axpy(x, a, k):
    return (x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2], x[3] + a * k[3], x[4] + a * k[4], x[5] + a * k[5],
            x[6] + a * k[6], x[7] + a * k[7])


@numba.njit(cache=True)
def _comb(a, h6, b1, b2, b3, b4):
    return a + h6 * (b1 + 2.0 * (b2 + b3) + b4)


@numba.njit(cache=True)
def rk4_sum(x, h6, k1, k2, k3, k4):
    return (_comb(x[0], h6, k1[0], k2[0], k3[0], k4[0]), _comb(x[1], h6, k1[1], k2[1], k3[1], k4[1]),
            _comb(x[2], h6, k1[2], k2[2], k3[2], k4[2]), _comb(x[3], h6, k1[3], k2[3], k3[3], k4[3]),
            _comb(x[4], h6, k1[4], k2[4], k3[4], k4[4]), _comb(x[5], h6, k1[5], k2[5], k3[5], k4[5]),
            _comb(x[6], h6, k1[6], k2[6], k3[6], k4[6]), _comb(x[7], h6, k1[7], k2[7], k3[7], k4[7]))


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
def fresh(buf):
    """The buffer itself: compiled kernels write the fuzzy components in place."""
    return buf


@numba.njit(cache=True)
def ceil_each(x):
    return float(math.ceil(x))
