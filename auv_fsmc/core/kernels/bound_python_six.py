"""The kernels bound to plain Python floats with the loop on the 6-DOF model (kernels/rebind.py)."""
from . import prims
from .rebind import bind

bind(globals(), prims, model="six")
