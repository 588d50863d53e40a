"""The kernels bound to numpy arrays (N,): a batch of vehicles (kernels/rebind.py)."""
from . import prims_numpy
from .rebind import bind

bind(globals(), prims_numpy)
