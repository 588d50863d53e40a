"""The actuators' step kernels on named state: thrusters and fin servos (clip, dead band, first-order lag
with a rate limit), the banks' step together (actuators_step) and the allocation: the weighted
pseudo-inverse's solution with its bounds check, and the bounded least squares where it breaks a bound
(box_lsq.py) (the equations are core/thrusters.py's and core/fins.py's; their objects build the parameters
once and call these, and kernels/loop.py's mission loop calls the same).

Each component is a NamedTuple of parameters, built once from the vehicle file, its state an array, and one
function per step (issue #30's pattern), decorated with kernels/jit.py's `kernel`: compiled by numba where
installed, else the same code in CPython. Small loops rather than numpy calls: on three to five actuators a
numpy call costs more than its arithmetic. Each step is written once, into arrays its caller holds (the `_into`
kernels and actuators_step: the mission loop allocates them once a run); the forms that return new arrays
(lag_bank_step, wrench_of, made_by, allocate_unbounded, allocate) wrap them for the objects.
"""
import math
from typing import NamedTuple

import numpy as np

from .box_lsq import box_lsq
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
def lag_bank_into(lp, x, cmd, dt, mean):
    """A bank of actuators at x (n,) driven by the commands cmd held for dt, in place: x becomes x at t + dt and
    mean (n,) the mean over the step; each command clipped to [lo, hi], zero inside the dead band, then followed
    by lag_step."""
    for i in range(x.shape[0]):
        c = min(max(cmd[i], lp.lo[i]), lp.hi[i])
        if abs(c) < lp.dead_band[i]:        # too small a command turns nothing
            c = 0.0
        x[i], mean[i] = lag_step(x[i], c, lp.T[i], lp.rate[i], dt)


@kernel
def lag_bank_step(lp, x, cmd, dt):
    """(x at t + dt, mean over the step): lag_bank_into on new arrays (x is left as it is)."""
    x1 = x.copy()
    mean = np.empty(x.shape[0])
    lag_bank_into(lp, x1, cmd, dt, mean)
    return x1, mean


@kernel
def wrench_into(B, f, out):
    """out (6,) = B f: the wrench that actuator values f (m,) make through the configuration matrix B (6, m)."""
    for i in range(6):
        out[i] = 0.0
    for j in range(f.shape[0]):
        fj = f[j]
        for i in range(6):
            out[i] += B[i, j] * fj


@kernel
def wrench_of(B, f):
    """B f (6,), a new array (wrench_into)."""
    out = np.empty(6)
    wrench_into(B, f, out)
    return out


@kernel
def made_into(ap, f, g, made):
    """made (6,) = B(u) f: the wrench that thrusts and fin angles f (m + k,) make at g = |u| u [m^2/s^2] (the
    fins' columns scale with it)."""
    m = ap.B.shape[1]
    wrench_into(ap.B, f[:m], made)
    for j in range(ap.fin_cols.shape[1]):
        for i in range(6):
            made[i] += g * ap.fin_cols[i, j] * f[m + j]


@kernel
def made_by(ap, f, g):
    """B(u) f (6,), a new array (made_into)."""
    made = np.empty(6)
    made_into(ap, f, g, made)
    return made


class AllocParams(NamedTuple):
    """An Allocator's layout, fixed per vehicle: B (6, m) the thrusters' configuration matrix; fin_cols
    (6, k) the fins' columns per unit |u| u (k = 0: no fins); pinv_fixed (m, 6) the thrusters' weighted
    pseudo-inverse; pinv_scaled (m + k, 6) that of [B fin_cols] (rows of zeros without fins); lo, hi
    (m + k,) the bounds; sane [N] the wrench beyond which tau is scaled down first; q (6,) the square roots of
    the wrench's weights Q, w (m + k,) the actuators' weights W; redundant: the fins are redundant with other
    actuators, so pinv_scaled does not apply (core/thrusters.py then takes the pseudo-inverse of B(u) afresh and
    only allocate_bounded is this file's)."""
    B: np.ndarray
    fin_cols: np.ndarray
    pinv_fixed: np.ndarray
    pinv_scaled: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    sane: float
    q: np.ndarray
    w: np.ndarray
    redundant: bool


@kernel
def allocate_unbounded_into(ap, tau, u, t, f, made):
    """Whether the weighted pseudo-inverse's answer for the wrench tau (6,) at surge speed u through the water
    [m/s] is within bounds, written into t (6,: tau as allocated), f (m + k,) and made (6,: B(u) f): tau scaled
    into the actuators' range if it is beyond `sane` (its direction kept), then the pseudo-inverse's f
    (core/thrusters.py: with fins (A_0 S)^+ = S^-1 A_0^+, so a fin's angle is the fixed solution over |u| u; at
    no flow the fins give nothing and the thrusters' own pseudo-inverse answers)."""
    m = ap.B.shape[1]
    k = ap.fin_cols.shape[1]
    big = 0.0
    for i in range(6):
        big = max(big, abs(tau[i]))
    for i in range(6):
        t[i] = tau[i] * (ap.sane / big) if big > ap.sane else tau[i]
    g = abs(u) * u
    if k == 0 or g == 0.0:
        for j in range(m + k):
            s = 0.0
            if j < m:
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
    made_into(ap, f, g, made)
    return inside


@kernel
def allocate_unbounded(ap, tau, u):
    """(tau as allocated, f, B(u) f, within bounds): allocate_unbounded_into on new arrays."""
    t, f, made = np.empty(6), np.empty(ap.lo.shape[0]), np.empty(6)
    inside = allocate_unbounded_into(ap, tau, u, t, f, made)
    return t, f, made, inside


@kernel
def allocate_bounded(ap, t, f0, u):
    """(f, B(u) f) for a wrench t whose unbounded answer f0 breaks a bound (core/thrusters.py): the bounded least
    squares min |Q^1/2 (B(u) f - t)|^2 + eps |W^1/2 f|^2 within [lo, hi] (box_lsq from f0), eps = 1e-9 of the
    problem's scale squared, which only picks the least thrust among the best wrenches."""
    m = ap.B.shape[1]
    k = ap.fin_cols.shape[1]
    nv = m + k
    g = abs(u) * u
    A = np.zeros((6 + nv, nv))
    b = np.zeros(6 + nv)
    scale = 0.0
    for j in range(nv):
        for i in range(6):
            A[i, j] = ap.q[i] * (ap.B[i, j] if j < m else g * ap.fin_cols[i, j - m])
            scale = max(scale, abs(A[i, j]))
    eps = math.sqrt(1e-9) * max(scale, 1e-12)
    for j in range(nv):
        A[6 + j, j] = eps * math.sqrt(ap.w[j])
    for i in range(6):
        b[i] = ap.q[i] * t[i]
    f, _ = box_lsq(A, b, ap.lo, ap.hi, f0, 0)
    for j in range(nv):
        f[j] = min(max(f[j], ap.lo[j]), ap.hi[j])
    return f, made_by(ap, f, g)


@kernel
def allocate_into(ap, tau, u, t, f, made):
    """Whether the wrench tau (6,) at surge speed u through the water [m/s] saturated the actuators (a layout
    that is not redundant), its f (m + k,) and B(u) f (6,) written into f and made (t (6,): work space, tau as
    allocated): the weighted pseudo-inverse's f where it is within bounds (allocate_unbounded_into), else the
    bounded least squares (allocate_bounded)."""
    if allocate_unbounded_into(ap, tau, u, t, f, made):
        return False
    fb, mb = allocate_bounded(ap, t, f, u)
    for j in range(f.shape[0]):
        f[j] = fb[j]
    for i in range(6):
        made[i] = mb[i]
    return True


@kernel
def allocate(ap, tau, u):
    """(f, B(u) f, saturated): allocate_into on new arrays."""
    t, f, made = np.empty(6), np.empty(ap.lo.shape[0]), np.empty(6)
    saturated = allocate_into(ap, tau, u, t, f, made)
    return f, made, saturated


@kernel
def actuators_step(thrusters, fins, B, f, delta, cmd, dt, f_mean, w, d_mean):
    """The thruster and fin banks at f (m,) and delta (k,) driven for dt by cmd (m + k,: thrusts, then angles;
    core/plant.py's step_thrust: lag_bank_into on each bank), in place: f and delta become their values at
    t + dt, f_mean (m,) and d_mean (k,) their means over the step and w (6,) the thrusters' mean wrench
    B f_mean."""
    m = f.shape[0]
    lag_bank_into(thrusters, f, cmd[:m], dt, f_mean)
    lag_bank_into(fins, delta, cmd[m:], dt, d_mean)
    wrench_into(B, f_mean, w)
