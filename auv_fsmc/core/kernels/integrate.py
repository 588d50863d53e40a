"""Classical RK4, written once for every binding (kernels/__init__.py): the four stages of
x' = deriv(t, x, args) from t to t + h, on a tuple of components (floats, or arrays of a batch)
or, under numba, an array.

`deriv` is the model's (kernels/model.py: the paper model's paper_deriv, or what a binding on another
model puts under that name, kernels/rebind.py), not an argument: numba cannot cache a kernel that takes a
function as a value. core/integrators.py binds the same code to any f(t, x).
"""
from .model import deriv
from .prims import axpy, rk4_sum


def rk4(t, x, h, args):
    """One RK4 step of x' = deriv(t, x, args); inputs in `args` are held over the step."""
    hh = 0.5 * h
    k1 = deriv(t, x, args)
    k2 = deriv(t + hh, axpy(x, hh, k1), args)
    k3 = deriv(t + hh, axpy(x, hh, k2), args)
    k4 = deriv(t + h, axpy(x, h, k3), args)
    return rk4_sum(x, h / 6.0, k1, k2, k3, k4)
