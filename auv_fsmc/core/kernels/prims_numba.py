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


@numba.njit(cache=True)
def axpy(x, a, k):
    return np.asarray(x) + a * np.asarray(k)


@numba.njit(cache=True)
def rk4_sum(x, h6, k1, k2, k3, k4):
    return np.asarray(x) + h6 * (np.asarray(k1) + 2.0 * (np.asarray(k2) + np.asarray(k3)) + np.asarray(k4))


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
