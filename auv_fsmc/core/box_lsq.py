"""Bounded least squares for callers holding lists or arrays of any shape: kernels/box_lsq.py's kernel (its
method and tests are there) with its arguments made contiguous float arrays."""
import numpy as np

from .kernels.box_lsq import box_lsq as _box_lsq


def box_lsq(A, b, lo, hi, x0=None, max_iter=None):
    """x (m,) minimising |A x - b| within lo <= x <= hi (A: (n, m); lo < hi elementwise); x0: a start (clipped into
    the box; zeros if None). Returns (x, iterations)."""
    A = np.ascontiguousarray(A, dtype=float)
    if A.ndim != 2:
        raise ValueError(f"A must be a matrix, got shape {A.shape}")
    arr = lambda v: np.ascontiguousarray(v, dtype=float).reshape(-1)     # noqa: E731
    x0 = np.zeros(A.shape[1]) if x0 is None else arr(x0)
    x, it = _box_lsq(A, arr(b), arr(lo), arr(hi), x0, int(max_iter or 0))
    return x, int(it)
