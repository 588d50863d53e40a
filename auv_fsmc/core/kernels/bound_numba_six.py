"""The kernels compiled by numba with the loop on the 6-DOF model (kernels/rebind.py); the same
cache as bound_numba.py."""
from . import prims_numba
from .bound_numba import wrap
from .rebind import bind

bind(globals(), prims_numba, wrap, model="six")
