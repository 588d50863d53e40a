"""Elementwise operations on one vehicle (plain floats) or on many at once (numpy arrays).

The per-step equations live in core/kernels (bound to floats, arrays and numba); these
namespaces serve what the objects compute around them (set-up, the pitch reference of
`depth_control: pitch`, clipping in the plant) for one vehicle or a batch, with masks (`where`)
instead of branches on values. `ops_of(x)` picks the namespace from a value. The scalar
versions are plain Python (for one vehicle, small numpy calls cost more than they give).
"""
import functools
import math

import numpy as np

from .angles import wrap_pi
from .kernels import prims, prims_numpy


class ScalarOps:
    """One vehicle: floats and Python bools."""
    sin, cos, tan, atan, atan2, asin = math.sin, math.cos, math.tan, math.atan, math.atan2, math.asin
    tanh, exp, sqrt, hypot = math.tanh, math.exp, math.sqrt, math.hypot
    maximum, minimum, maxn, minn = max, min, max, min
    # the kernels' own primitives (core/kernels/prims.py)
    where, sign, clip, not_ = (staticmethod(prims.where), staticmethod(prims.sign), staticmethod(prims.clip),
                               staticmethod(prims.not_))

    @staticmethod
    def any(c):
        return bool(c)

    @staticmethod
    def all(c):
        return bool(c)

    @staticmethod
    def all_finite(values):
        return all(map(math.isfinite, values))

    wrap_pi = staticmethod(wrap_pi)    # [-pi, pi)


class ArrayOps:
    """Many vehicles: numpy arrays of shape (N,), mixed freely with floats."""
    sin, cos, tan, atan, atan2, asin = np.sin, np.cos, np.tan, np.arctan, np.arctan2, np.arcsin
    tanh, exp, sqrt, hypot = np.tanh, np.exp, np.sqrt, np.hypot
    maximum, minimum, where, sign, not_ = np.maximum, np.minimum, np.where, np.sign, np.logical_not
    any, all = np.any, np.all

    clip = staticmethod(prims_numpy.clip)     # np.minimum(np.maximum(...)): several times faster than np.clip

    @staticmethod
    def maxn(seq):
        """Elementwise maximum of a sequence of arrays."""
        return functools.reduce(np.maximum, seq)

    @staticmethod
    def minn(seq):
        """Elementwise minimum of a sequence of arrays."""
        return functools.reduce(np.minimum, seq)

    @staticmethod
    def all_finite(values):
        return all(bool(np.isfinite(v).all()) for v in values)

    wrap_pi = staticmethod(wrap_pi)


def ops_of(x):
    """The namespace for a value: ScalarOps for a float or int, ArrayOps for an array."""
    return ScalarOps if isinstance(x, (float, int)) else ArrayOps


def stack(values):
    """Per-vehicle values as one batch value: the value itself if all are equal (then the batch
    arithmetic broadcasts a float), else an array (N,)."""
    first = values[0]
    return first if all(v == first for v in values) else np.array(values, dtype=float)
