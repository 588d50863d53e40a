"""The kernels' primitives (prims.py) for a batch: every per-vehicle value an array (N,)."""
import numpy as np

tanh, exp, where, sign, maximum, not_, cos, sin = (np.tanh, np.exp, np.where, np.sign, np.maximum, np.logical_not,
                                                  np.cos, np.sin)
from .prims import axpy, rk4_sum  # noqa: E402,F401  (tuples of arrays: the same comprehensions)


def clip(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)    # several times faster than np.clip on (N,)


def every(c):
    return bool(np.all(c))


def rows(n, like):
    """n components of the shape of `like`: an array (n, N)."""
    return np.zeros((n,) + np.shape(like))
