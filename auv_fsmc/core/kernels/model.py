"""The model the closed loop integrates, by the names the loop calls it (kernels/integrate.py's rk4 and
kernels/loop.py's plant steps): here the paper model's functions (kernels/paper.py), which is what these
source files run as they are. A binding on another model puts that model's functions under the same names
in its own globals (kernels/rebind.py's MODELS: the 6-DOF model's, kernels/six.py), so one loop serves both;
numba cannot cache a kernel that takes a function as an argument, so the model is not one.
"""
from .paper import paper_deriv as deriv  # noqa: F401  (the names the loop calls)
from .paper import paper_odometry as odometry  # noqa: F401
from .paper import paper_stiffness as stiffness_bound  # noqa: F401
from .paper import paper_surface_angles as surface_angles  # noqa: F401
