"""The kernels' primitives (prims.py) for a batch: every per-vehicle value an array (N,)."""
import numpy as np

tanh, exp, where, sign, maximum, not_ = np.tanh, np.exp, np.where, np.sign, np.maximum, np.logical_not


def clip(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)    # several times faster than np.clip on (N,)


def every(c):
    return bool(np.all(c))


def rows(n, like):
    """n components of the shape of `like`: an array (n, N)."""
    return np.zeros((n,) + np.shape(like))
