"""The kernels' primitives (prims.py) for a batch: every per-vehicle value an array (N,)."""
import math

import numpy as np

ceil = math.ceil

tanh, exp, where, sign, maximum, not_, cos, sin = (np.tanh, np.exp, np.where, np.sign, np.maximum, np.logical_not,
                                                  np.cos, np.sin)
tan = np.tan
from .prims import axpy, rk4_sum  # noqa: E402,F401  (tuples of arrays: the same comprehensions)


def clip(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)    # several times faster than np.clip on (N,)


sqrt, atan, atan2, asin, hypot, minimum = np.sqrt, np.arctan, np.arctan2, np.arcsin, np.hypot, np.minimum
PI, TWO_PI = np.pi, 2.0 * np.pi


def any_(c):
    return bool(np.any(c))


def wrap_pi(a):
    a = np.asarray(a)
    return a - TWO_PI * np.floor((a + np.pi) * (1.0 / TWO_PI))   # as %, 2.5x faster on arrays


def leg_at(legs, k):
    """Each vehicle's leg k[j]: legs is the table (17, legs), the result (17, N)."""
    return legs[:, k]


ceil_each = np.ceil


def every(c):
    return bool(np.all(c))


def rows(n, like):
    """n components of the shape of `like`: an array (n, N)."""
    return np.zeros((n,) + np.shape(like))


def writable(c):
    """A per-DOF container a step writes into: a copy of the list (its arrays are replaced, not written)."""
    return list(c)


def out_row(row, n, like):
    """Where a step writes the new value of `row`: a fresh array (n, N)."""
    return rows(n, like)


def fresh_matrix(buf):
    """New rows of zeros (lists, each entry then a float or an array (N,))."""
    return [[0.0] * len(r) for r in buf]
