"""Fixed-step Runge-Kutta 4 (the paper's solver, dt = 0.1 s); inputs are held over the step; and the exact
step of a rate-limited first-order lag (thrusters, fin servos).

The state is either a numpy array or a tuple of components (floats, or arrays of many
vehicles); the same four stages serve both.
"""
import numpy as np


def _axpy(x, h, k):
    return x + h * k


def rk4_step(f, t, x, h):
    """One classical RK4 step of x' = f(t, x) from t to t + h."""
    if not isinstance(x, np.ndarray):
        return _rk4_components(f, t, x, h)
    F = lambda t, x: np.asarray(f(t, x))  # noqa: E731
    k1 = F(t, x)
    k2 = F(t + 0.5 * h, _axpy(x, 0.5 * h, k1))
    k3 = F(t + 0.5 * h, _axpy(x, 0.5 * h, k2))
    k4 = F(t + h, _axpy(x, h, k3))
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _rk4_components(f, t, x, h):
    """The same four stages on a tuple of components, with comprehensions instead of array
    operations (for one vehicle in floats this is several times faster than small arrays)."""
    hh = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + hh, tuple([a + hh * b for a, b in zip(x, k1)]))
    k3 = f(t + hh, tuple([a + hh * b for a, b in zip(x, k2)]))
    k4 = f(t + h, tuple([a + h * b for a, b in zip(x, k3)]))
    h6 = h / 6.0
    return tuple([a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)])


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
