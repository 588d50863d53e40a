"""Fixed-step Runge-Kutta 4 (the paper's solver, dt = 0.1 s); inputs are held over the step; and the exact
step of a rate-limited first-order lag (thrusters, fin servos).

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


def first_order_step(x0, xc, T, rate, dt):
    """(x at t + dt, mean of x over the step) of x' = (x_c - x) / T with |x'| <= rate, x_c held
    (arrays; T = 0: x follows at once, within the rate limit)."""
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        a = np.where(T > 0.0, np.exp(-dt / np.where(T > 0.0, T, 1.0)), 0.0)
        # mean of x_c + (x0 - x_c) e^{-t/T} over [0, dt]: x_c + (x0 - x_c) (T/dt)(1 - e^{-dt/T})
        g = np.where(T > 0.0, T / dt * (1.0 - a), 0.0)
    x1 = xc + (x0 - xc) * a
    mean = xc + (x0 - xc) * g
    lim = rate * dt                            # rate limit: a ramp at rate_max where the lag is faster
    limited = np.abs(x1 - x0) > lim
    x1 = np.where(limited, x0 + np.sign(x1 - x0) * lim, x1)
    mean = np.where(limited, x0 + 0.5 * (x1 - x0), mean)
    return x1, mean
