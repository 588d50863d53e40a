"""Fixed-step Runge-Kutta 4 (the paper's solver, dt = 0.1 s); inputs are held over the step; and the exact
step of a rate-limited first-order lag (thrusters, fin servos).

The state is either a numpy array or a tuple of components (floats, or arrays of many
vehicles); the same four stages serve both.
"""
import math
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


def lag_step(x0, xc, T, rate, dt):
    """(x at t + dt, mean of x over the step) of x' = (x_c - x) / T with |x'| <= rate, x_c held (floats;
    T = 0: x follows at once, within the rate limit): the exact response x_c + (x0 - x_c) e^{-t/T}, its
    change limited to rate dt (a ramp where the lag would be faster)."""
    if T > 0.0:
        a = math.exp(-dt / T)
        x1 = xc + (x0 - xc) * a
        mean = xc + (x0 - xc) * (T / dt * (1.0 - a))    # the mean of the response over [0, dt]
    else:
        x1 = mean = xc
    lim = rate * dt
    if abs(x1 - x0) > lim:
        x1 = x0 + lim if x1 > x0 else x0 - lim
        mean = x0 + 0.5 * (x1 - x0)
    return x1, mean


def first_order_step(x0, xc, T, rate, dt):
    """lag_step for each element of the arrays x0, xc, T, rate (a vehicle's thrusters or fins): (x1, mean) arrays.
    A loop of floats: on a few elements it is several times faster than the same in numpy ufuncs."""
    out = [lag_step(a, c, t, r, dt) for a, c, t, r in zip(x0.tolist(), xc.tolist(), T.tolist(), rate.tolist())]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])
