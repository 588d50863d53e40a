"""The kernels compiled by numba (kernels/rebind.py), the loop on the paper model; cached on disk
(kernels/__pycache__, stamped with its sources: kernels/numba_cache.py): a cold compile takes several seconds,
a start from the cache about half a second. Importing this module needs numba (the `fast` extra).
"""
import numba

from . import prims_numba
from .numba_cache import stamp_cache
from .rebind import bind

JIT = numba.njit(cache=True)
# the components' steps on named state are inlined into their caller (the mission loop): called as functions
# they pass their named tuples by value every step. guidance_step so cost about 10 % of the compiled paper
# mission's step (1.53 against 1.39 us, alternating runs), inlined about 5 %; control_step 1.87x called against
# 1.67x inlined (before the skip of law-less DOFs was moved first); plant_step 13 % called, about nothing inlined.
# The actuators' steps take named tuples of arrays, whose every array a call increfs and decrefs: the paper
# vehicle's allocation and four lags took 0.65 us a step called, 0.32 inlined (a loop of 1e5, actuation.py's own)
_INLINED = ("guidance_step", "control_step", "plant_measure", "plant_step", "allocate_into",
            "allocate_unbounded_into", "made_into", "wrench_into", "lag_bank_into", "actuators_step")
_INLINE = numba.njit(cache=True, inline="always")


def wrap(f):
    """The numba binding of one kernel (kernels/rebind.py's `wrap`)."""
    return _INLINE(f) if f.__name__ in _INLINED else JIT(f)


stamp_cache()
bind(globals(), prims_numba, wrap)
