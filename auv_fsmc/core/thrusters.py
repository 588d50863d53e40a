"""Thrusters: their configuration matrix, first-order dynamics with limits, and the allocation
of a body wrench to thrust commands (Fossen 2011, ch. 12.3).

Body frame FRD, origin at the CB as the vehicle file's. Thruster j at r_j [m] pushing along the
unit vector d_j with thrust f_j [N] gives the wrench (d_j, r_j × d_j) f_j, so tau = B f with
the thrust configuration matrix B (6 × m), column j = [d_j; r_j × d_j].

Dynamics per thruster (`ThrusterBank.step`): the command is clipped to [f_min, f_max], a
command below the dead-band gives no thrust, and it is followed with time constant T,
f' = (f_c - f) / T, with |f'| <= rate_max; over one step of dt the exact first-order response
f(t) = f_c + (f_k - f_c) e^{-t/T} is taken (its change limited to rate_max dt), and the vehicle
sees the mean thrust over the step (the wrench is held over a step, as the plant holds every
command).

Allocation (`allocate`): the weighted pseudo-inverse f = W^-1 B^T (B W^-1 B^T)^+ tau, the least
thrust (in the W-norm) that makes tau when it can be made; if it breaks a thruster's bounds, the
bounded least-squares problem min |Q^(1/2) (B f - tau)|^2 + eps |W^(1/2) f|^2, f_min <= f <= f_max,
is solved (scipy's BVLS): Q (`wrench_weight`, diagonal) says which wrench components are given up
last, and eps (1e-9 of the problem's scale) only picks the least thrust among the best wrenches.
Components of tau that no thruster can make (outside the range of B) are left out either way; the
achieved wrench B f says what was made.
"""
import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError, check_keys


@dataclass(frozen=True)
class Thruster:
    name: str
    position: tuple      # r [m], body FRD, from the body origin (CB)
    direction: tuple     # d, unit vector, body FRD
    f_min: float         # N (negative: reverse thrust)
    f_max: float         # N
    rate_max: float      # N/s
    time_constant: float  # s (0: follows the command at once)
    weight: float = 1.0  # W_jj of the allocation: a larger weight spares this thruster
    dead_band: float = 0.0  # N: a command of smaller magnitude gives no thrust
    k_n: float = 0.0     # N/(rad/s)^2: thrust = k_n n |n| for propeller speed n (0: not given)

    def propeller_speed(self, f):
        """n [rad/s] with k_n n |n| = f (needs k_n > 0)."""
        return math.copysign(math.sqrt(abs(f) / self.k_n), f)


def parse_thrusters(items, where="thrusters"):
    """A vehicle file's `thrusters` list -> tuple of Thruster; ConfigError naming what is wrong."""
    if not isinstance(items, list) or not items:
        raise ConfigError(f"{where} must be a non-empty list of thrusters")
    out, names = [], set()
    keys = dict.fromkeys(("name", "position", "direction", "f_min", "f_max", "rate_max", "time_constant", "weight",
                          "dead_band", "k_n"))
    for i, t in enumerate(items):
        w = f"{where}[{i}]"
        if not isinstance(t, dict):
            raise ConfigError(f"{w} must be a mapping")
        check_keys(t, keys, w)
        name = t.get("name")
        if not isinstance(name, str) or not name or name in names:
            raise ConfigError(f"{w}: name must be a non-empty string, unique (got {name!r})")
        names.add(name)
        vec = {}
        for k in ("position", "direction"):
            v = t.get(k)
            if not (isinstance(v, list) and len(v) == 3 and all(isinstance(a, (int, float)) and not isinstance(a, bool)
                                                               and math.isfinite(a) for a in v)):
                raise ConfigError(f"{w} ({name}): {k} = {v!r} must be 3 finite numbers")
            vec[k] = tuple(float(a) for a in v)
        n = math.sqrt(sum(a * a for a in vec["direction"]))
        if abs(n - 1.0) > 1e-6:
            raise ConfigError(f"{w} ({name}): direction {list(vec['direction'])} must be a unit vector (|d| = {n:.6g})")
        num = {}
        for k, lo in (("f_min", -1e5), ("f_max", -1e5), ("rate_max", 0.0), ("time_constant", 0.0), ("weight", 0.0),
                      ("dead_band", 0.0), ("k_n", 0.0)):
            v = t.get(k, {"weight": 1.0, "dead_band": 0.0, "k_n": 0.0}.get(k))
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < lo or v > 1e5:
                raise ConfigError(f"{w} ({name}): {k} = {v!r} must be a finite number in [{lo:g}, 1e5]")
            num[k] = float(v)
        if not num["f_min"] < num["f_max"]:
            raise ConfigError(f"{w} ({name}): f_min = {num['f_min']} must be below f_max = {num['f_max']}")
        if num["rate_max"] <= 0.0 or num["weight"] <= 0.0:
            raise ConfigError(f"{w} ({name}): rate_max and weight must be positive")
        out.append(Thruster(name, vec["position"], vec["direction"], **num))
    return tuple(out)


def configuration_matrix(thrusters):
    """B (6 × m): column j = [d_j; r_j × d_j] (FRD)."""
    cols = []
    for t in thrusters:
        d, r = np.array(t.direction), np.array(t.position)
        cols.append(np.concatenate((d, np.cross(r, d))))
    return np.array(cols).T


class Allocator:
    """tau (6, FRD) -> thrust commands f (m,) within bounds, and the wrench they make."""

    def __init__(self, thrusters, wrench_weight=(1.0,) * 6):
        self.thrusters = tuple(thrusters)
        self.B = configuration_matrix(self.thrusters)
        q = np.sqrt(np.asarray(wrench_weight, dtype=float).reshape(6))
        self.f_min = np.array([t.f_min for t in self.thrusters])
        self.f_max = np.array([t.f_max for t in self.thrusters])
        w = np.array([t.weight for t in self.thrusters])
        Wi = np.diag(1.0 / w)
        self.pinv = Wi @ self.B.T @ np.linalg.pinv(self.B @ Wi @ self.B.T)      # weighted pseudo-inverse
        self._q = q
        QB = q[:, None] * self.B
        scale = max(float(np.abs(QB).max()), 1e-12)
        self._A = np.vstack((QB, math.sqrt(1e-9) * scale * np.diag(np.sqrt(w))))
        self.saturated = 0          # allocations that needed the bounded solver

    def allocate(self, tau):
        """(f, achieved wrench B f)."""
        tau = np.asarray(tau, dtype=float).reshape(6)
        f = self.pinv @ tau
        if np.all(f >= self.f_min) and np.all(f <= self.f_max):
            return f, self.B @ f
        from scipy.optimize import lsq_linear
        self.saturated += 1
        b = np.concatenate((self._q * tau, np.zeros(len(self.thrusters))))
        res = lsq_linear(self._A, b, bounds=(self.f_min, self.f_max), method="bvls")
        f = np.clip(res.x, self.f_min, self.f_max)
        return f, self.B @ f


class ThrusterBank:
    """The thrust states of a vehicle's thrusters and their first-order, rate-limited dynamics."""

    def __init__(self, thrusters):
        self.thrusters = tuple(thrusters)
        self.B = configuration_matrix(self.thrusters)
        self.f = np.zeros(len(self.thrusters))      # thrust now [N]
        self.f_min = np.array([t.f_min for t in self.thrusters])
        self.f_max = np.array([t.f_max for t in self.thrusters])
        self.rate = np.array([t.rate_max for t in self.thrusters])
        self.T = np.array([t.time_constant for t in self.thrusters])
        self.dead_band = np.array([t.dead_band for t in self.thrusters])

    def step(self, f_cmd, dt):
        """Advance the thrust by dt towards the commands; returns the mean wrench over the step (6,)."""
        fc = np.clip(np.asarray(f_cmd, dtype=float), self.f_min, self.f_max)
        fc = np.where(np.abs(fc) < self.dead_band, 0.0, fc)      # too small a command turns nothing
        f0 = self.f
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            a = np.where(self.T > 0.0, np.exp(-dt / np.where(self.T > 0.0, self.T, 1.0)), 0.0)
            # mean of f_c + (f0 - f_c) e^{-t/T} over [0, dt]: f_c + (f0 - f_c) (T/dt)(1 - e^{-dt/T})
            g = np.where(self.T > 0.0, self.T / dt * (1.0 - a), 0.0)
        f1 = fc + (f0 - fc) * a
        mean = fc + (f0 - fc) * g
        lim = self.rate * dt                           # rate limit: a ramp at rate_max where the lag is faster
        limited = np.abs(f1 - f0) > lim
        f1 = np.where(limited, f0 + np.sign(f1 - f0) * lim, f1)
        mean = np.where(limited, f0 + 0.5 * (f1 - f0), mean)
        self.f = f1
        return self.B @ mean
