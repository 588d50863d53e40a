"""Fixed-step Runge-Kutta 4 (the paper's solver, dt = 0.1 s); inputs are held over the step (the exact step of
a rate-limited first-order lag, for thrusters and fin servos, is kernels/actuation.py's lag_step).

The state is either a numpy array or a tuple of components (floats, or arrays of many
vehicles); the same four stages serve both.
"""
import types

import numpy as np

from .kernels import integrate, prims


def _apply(t, x, f):
    return f(t, x)


# kernels/integrate.py's rk4, bound to plain Python with the derivative passed in: one RK4 for every model
_rk4 = types.FunctionType(integrate.rk4.__code__, {**vars(prims), "deriv": _apply}, "rk4")


def rk4_step(f, t, x, h):
    """One classical RK4 step of x' = f(t, x) from t to t + h (x: a tuple of components, or an array)."""
    if not isinstance(x, np.ndarray):
        return _rk4(t, x, h, f)
    return np.asarray(_rk4(t, x, h, lambda t, x: np.asarray(f(t, np.asarray(x)))))
