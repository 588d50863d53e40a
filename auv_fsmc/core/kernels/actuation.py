"""The actuators' step kernels on named state: thrusters and fin servos (clip, dead band, first-order lag
with a rate limit) and the allocation's unbounded solution with its bounds check (the equations are
core/thrusters.py's and core/fins.py's; their objects build the parameters once and call these).

Each component is a NamedTuple of parameters, built once from the vehicle file, its state an array, and one
function per step (issue #30's pattern), decorated with kernels/jit.py's `kernel`: compiled by numba where
installed, else the same code in CPython. Small loops rather than numpy calls: on three to five actuators a
numpy call costs more than its arithmetic.
"""
import math
from typing import NamedTuple

import numpy as np

from .jit import kernel


class LagParams(NamedTuple):
    """A bank of first-order actuators (thrusters or fin servos), per actuator: the command's bounds, the
    dead band below which a command gives nothing, the time constant T [s] and the rate limit [unit/s]."""
    lo: np.ndarray
    hi: np.ndarray
    dead_band: np.ndarray
    T: np.ndarray
    rate: np.ndarray


@kernel
def lag_step(x0, xc, T, rate, dt):
    """(x at t + dt, mean of x over the step) of x' = (x_c - x) / T with |x'| <= rate, x_c held (floats;
    T = 0: x follows at once, within the rate limit): the exact response x_c + (x0 - x_c) e^{-t/T}, its
    change limited to rate dt (a ramp where the lag would be faster)."""
    if T > 0.0:
        a = math.exp(-dt / T)
        x1 = xc + (x0 - xc) * a
        mean = xc + (x0 - xc) * (T / dt * (1.0 - a))    # the mean of the response over [0, dt]
    else:
        x1 = xc
        mean = xc
    lim = rate * dt
    if abs(x1 - x0) > lim:
        x1 = x0 + lim if x1 > x0 else x0 - lim
        mean = x0 + 0.5 * (x1 - x0)
    return x1, mean


@kernel
def lag_bank_step(lp, x, cmd, dt):
    """(x at t + dt, mean over the step) of a bank of actuators at x driven by the commands cmd held for dt:
    each command clipped to [lo, hi], zero inside the dead band, then followed by lag_step."""
    n = x.shape[0]
    x1 = np.empty(n)
    mean = np.empty(n)
    for i in range(n):
        c = min(max(cmd[i], lp.lo[i]), lp.hi[i])
        if abs(c) < lp.dead_band[i]:        # too small a command turns nothing
            c = 0.0
        x1[i], mean[i] = lag_step(x[i], c, lp.T[i], lp.rate[i], dt)
    return x1, mean


@kernel
def wrench_of(B, f):
    """B f: the wrench (6,) that actuator values f make through the configuration matrix B (6, m)."""
    out = np.zeros(6)
    for j in range(f.shape[0]):
        fj = f[j]
        for i in range(6):
            out[i] += B[i, j] * fj
    return out


class AllocParams(NamedTuple):
    """An Allocator's layout, fixed per vehicle: B (6, m) the thrusters' configuration matrix; fin_cols
    (6, k) the fins' columns per unit |u| u (k = 0: no fins); pinv_fixed (m, 6) the thrusters' weighted
    pseudo-inverse; pinv_scaled (m + k, 6) that of [B fin_cols] (rows of zeros without fins); lo, hi
    (m + k,) the bounds; sane [N] the wrench beyond which tau is scaled down first."""
    B: np.ndarray
    fin_cols: np.ndarray
    pinv_fixed: np.ndarray
    pinv_scaled: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    sane: float


@kernel
def allocate_unbounded(ap, tau, u):
    """(tau as allocated, f, B(u) f, within bounds) for the wrench tau (6,) at surge speed u through the water
    [m/s]: tau scaled into the actuators' range if it is beyond `sane` (its direction kept), then the weighted
    pseudo-inverse's f (core/thrusters.py: with fins (A_0 S)^+ = S^-1 A_0^+, so a fin's angle is the fixed
    solution over |u| u; at no flow the fins give nothing and the thrusters' own pseudo-inverse answers)."""
    m = ap.B.shape[1]
    k = ap.fin_cols.shape[1]
    big = 0.0
    for i in range(6):
        big = max(big, abs(tau[i]))
    t = tau.copy()
    if big > ap.sane:
        for i in range(6):
            t[i] = tau[i] * (ap.sane / big)
    g = abs(u) * u
    f = np.zeros(m + k)
    if k == 0 or g == 0.0:
        for j in range(m):
            s = 0.0
            for i in range(6):
                s += ap.pinv_fixed[j, i] * t[i]
            f[j] = s
    else:
        for j in range(m + k):
            s = 0.0
            for i in range(6):
                s += ap.pinv_scaled[j, i] * t[i]
            f[j] = s if j < m else s / g
    inside = True
    for j in range(m + k):
        if not (ap.lo[j] <= f[j] <= ap.hi[j]):
            inside = False
    made = wrench_of(ap.B, f[:m])
    for j in range(k):
        for i in range(6):
            made[i] += g * ap.fin_cols[i, j] * f[m + j]
    return t, f, made, inside
