"""The kernels bound to plain Python floats (prims.py): one vehicle, no dependencies (kernels/rebind.py)."""
from . import prims
from .rebind import bind

bind(globals(), prims)
