"""The kernels compiled by numba (kernels/rebind.py), cached on disk: a cold compile takes
several seconds, a start from the cache about half a second. Importing this module needs numba
(the `fast` extra)."""
import numba

from . import prims_numba
from .rebind import bind

bind(globals(), prims_numba, numba.njit(cache=True))
