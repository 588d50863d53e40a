"""The primitives the kernels are written in, for one vehicle in plain Python floats (the
source's own binding). prims_numpy.py and prims_numba.py give the same names for numpy arrays
(N,) and for numba's nopython mode; kernels use only these and arithmetic, and branch only
on configuration (a mode, a flag), never on a value, except through `every` (a branch that
all vehicles of a batch take together)."""
import math

tanh, exp = math.tanh, math.exp


def where(c, a, b):
    return a if c else b


def sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


def maximum(a, b):
    return b if b > a else a    # as the builtin max, NaN included


def not_(c):
    return not c


def every(c):
    """c holds for every vehicle (one vehicle: c itself)."""
    return c


def rows(n, like):
    """A fresh container of n components shaped like `like` (a float: a list of floats)."""
    return [0.0] * n


cos, sin, tan = math.cos, math.sin, math.tan


def axpy(x, a, k):
    """x + a k, component by component (a state tuple)."""
    return tuple([xi + a * ki for xi, ki in zip(x, k)])


def rk4_sum(x, h6, k1, k2, k3, k4):
    """x + h/6 (k1 + 2 (k2 + k3) + k4), component by component."""
    return tuple([a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)])


sqrt, atan, atan2, asin, hypot = math.sqrt, math.atan, math.atan2, math.asin, math.hypot
PI, TWO_PI = math.pi, 2.0 * math.pi


def minimum(a, b):
    return b if b < a else a    # as the builtin min, NaN included


def any_(c):
    """c holds for some vehicle (one vehicle: c itself)."""
    return c


def wrap_pi(a):
    """An angle wrapped to [-pi, pi)."""
    return (a + PI) % TWO_PI - PI


ceil = math.ceil


def leg_at(legs, k):
    """The leg k (a row of 17 numbers; legs: a list of guidance.Leg)."""
    return legs[k]


isfinite = math.isfinite


def put(log, k, row):
    """Row k of a log (a list of rows here, each a tuple: a list row is copied; an array under numba)."""
    log[k] = tuple(row)


def put_rows(log, k, rows_, n):
    """The first n rows of a matrix as entry k of a log (a copy of the rows' list here)."""
    log[k] = rows_[:n]


def ceil_each(x):
    """The ceiling as a float (an array's elementwise)."""
    return float(math.ceil(x))


copysign = math.copysign


def matrix6():
    """A 6x6 container of zeros (rows of a list here)."""
    return [[0.0] * 6 for _ in range(6)]


def writable(c):
    """A per-DOF container a step writes its new state into: a copy here, so its input is left as it was."""
    return list(c)


def out_row(row, n, like):
    """Where a step writes the new value of `row` (n components, shaped like `like`): a fresh list here."""
    return [0.0] * n


def fresh_matrix(buf):
    """A new matrix of zeros shaped like `buf` (rows of lists here: the old one is left as it was)."""
    return [[0.0] * len(r) for r in buf]
