"""Thrusters: their configuration matrix, first-order dynamics with limits, and the allocation
of a body wrench to thrust commands (Fossen 2011, ch. 12.3).

Body frame FRD, origin at the CB as the vehicle file's. Thruster j at r_j [m] pushing along the
unit vector d_j with thrust f_j [N] gives the wrench (d_j, r_j × d_j + c_j d_j) f_j (c_j: the
propeller's reaction torque per newton, `torque_per_thrust`), so tau = B f with the thrust
configuration matrix B (6 × m), column j = [d_j; r_j × d_j + c_j d_j]. Fins (core/fins.py) add
columns that depend on the speed through the water u, L |u| u [n; r × n] per radian, so a
vehicle with fins is allocated afresh at each u; their bounds are the fins' angle limits.

Dynamics per thruster (`ThrusterBank.step`): the command is clipped to [f_min, f_max], a
command below the dead-band gives no thrust, and it is followed with time constant T,
f' = (f_c - f) / T, with |f'| <= rate_max; over one step of dt the exact first-order response
f(t) = f_c + (f_k - f_c) e^{-t/T} is taken (its change limited to rate_max dt), and the vehicle
sees the mean thrust over the step (the wrench is held over a step, as the plant holds every
command).

Allocation (`allocate`): the weighted pseudo-inverse f = W^-1/2 (Q^1/2 B W^-1/2)^+ Q^1/2 tau, the
least thrust (in the W-norm) among the best wrenches in the Q-norm (for Q = I and tau in the range
of B: W^-1 B^T (B W^-1 B^T)^+ tau, the least thrust that makes tau exactly); if it breaks a thruster's bounds, the
bounded least-squares problem min |Q^(1/2) (B f - tau)|^2 + eps |W^(1/2) f|^2, f_min <= f <= f_max,
is solved (kernels/box_lsq.py, BVLS): Q (`wrench_weight`, diagonal) says which wrench components are given up
last, and eps (1e-9 of the problem's scale) only picks the least thrust among the best wrenches.
Components of tau that no thruster can make (outside the range of B) are left out either way; the
achieved wrench B f says what was made.

The pseudo-inverse is computed once per layout. With fins, B(u) = B_0 S(u), S = diag(1 per thruster, |u| u per
fin), and when A_0 = Q^1/2 B_0 W^-1/2 has full column rank (every actuator makes a wrench no other combination
makes: the REMUS's propeller, rudder and stern planes) (A_0 S)^+ = S^-1 A_0^+, so a fin's angle is the fixed
solution over |u| u; at no flow the fins drop out and the thrusters' own pseudo-inverse answers. A layout whose
fins are redundant with other actuators takes the pseudo-inverse of B(u) afresh at each u (an SVD).
"""
import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError, named_entries, vector3
from .fins import effectiveness
from .kernels.actuation import AllocParams, LagParams, allocate, allocate_bounded, lag_bank_step, wrench_of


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
    torque_per_thrust: float = 0.0  # m: the propeller's reaction moment about d per newton of thrust

    def propeller_speed(self, f):
        """n [rad/s] with k_n n |n| = f (needs k_n > 0)."""
        return math.copysign(math.sqrt(abs(f) / self.k_n), f)


def parse_thrusters(items, where="thrusters"):
    """A vehicle file's `thrusters` list -> tuple of Thruster; ConfigError naming what is wrong."""
    keys = dict.fromkeys(("name", "position", "direction", "f_min", "f_max", "rate_max", "time_constant", "weight",
                          "dead_band", "k_n", "torque_per_thrust"))
    out = []
    for w, t, name in named_entries(items, where, keys, "thrusters"):
        position, direction = vector3(t.get("position"), w, "position"), vector3(t.get("direction"), w, "direction",
                                                                                unit=True)
        num = {}
        for k, lo in (("f_min", -1e5), ("f_max", -1e5), ("rate_max", 0.0), ("time_constant", 0.0), ("weight", 0.0),
                      ("dead_band", 0.0), ("k_n", 0.0), ("torque_per_thrust", -1e5)):
            v = t.get(k, {"weight": 1.0, "dead_band": 0.0, "k_n": 0.0, "torque_per_thrust": 0.0}.get(k))
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < lo or v > 1e5:
                raise ConfigError(f"{w}: {k} = {v!r} must be a finite number in [{lo:g}, 1e5]")
            num[k] = float(v)
        if not num["f_min"] < num["f_max"]:
            raise ConfigError(f"{w}: f_min = {num['f_min']} must be below f_max = {num['f_max']}")
        if num["rate_max"] <= 0.0 or num["weight"] <= 0.0:
            raise ConfigError(f"{w}: rate_max and weight must be positive")
        out.append(Thruster(name, position, direction, **num))
    return tuple(out)


def configuration_matrix(thrusters):
    """B (6 × m): column j = [d_j; r_j × d_j + c_j d_j] (FRD; c_j the propeller torque per thrust)."""
    cols = []
    for t in thrusters:
        d, r = np.array(t.direction), np.array(t.position)
        cols.append(np.concatenate((d, np.cross(r, d) + t.torque_per_thrust * d)))
    return np.array(cols).T


class Allocator:
    """tau (6, FRD) -> thrust commands f (m,) and fin angles (k,) within bounds, and the wrench they make."""

    def __init__(self, thrusters, wrench_weight=(1.0,) * 6, fins=()):
        self.thrusters, self.fins = tuple(thrusters), tuple(fins)
        self.B = configuration_matrix(self.thrusters)
        self._q = np.sqrt(np.asarray(wrench_weight, dtype=float).reshape(6))
        self.lo = np.array([t.f_min for t in self.thrusters] + [-f.angle_max for f in self.fins])
        self.hi = np.array([t.f_max for t in self.thrusters] + [f.angle_max for f in self.fins])
        self._w = np.array([t.weight for t in self.thrusters] + [1.0] * len(self.fins))
        self._fixed = self._solver(self.B, self._w[:len(self.thrusters)])     # the thrusters alone (or no flow)
        self._fin_cols = None
        if self.fins:                  # d tau / d delta per unit |u| u: effectiveness at u = 1
            self._fin_cols = np.array([effectiveness(f, 1.0) for f in self.fins]).T
            B0 = np.hstack((self.B, self._fin_cols))
            A0 = self._q[:, None] * B0 / np.sqrt(self._w)[None, :]
            sv = np.linalg.svd(A0, compute_uv=False)
            self._scaled = self._solver(B0, self._w) if sv[-1] > 1e-9 * sv[0] else None   # full column rank
        self.saturated = 0          # allocations that needed the bounded solver
        self._sane = 1e3 * max(float(np.abs(np.concatenate((self.lo, self.hi))).max()), 1.0)   # see allocate
        # the layout for kernels/actuation.py's allocate (redundant: fins redundant with other actuators, whose
        # pseudo-inverse is taken afresh at each u here, the bounded case still the kernel's)
        redundant = bool(self.fins) and self._scaled is None
        k = len(self.fins)
        self.params = AllocParams(
            self.B, self._fin_cols if self.fins else np.zeros((6, 0)), self._fixed[1],
            self._scaled[1] if self.fins and not redundant else np.zeros((len(self.thrusters) + k, 6)), self.lo,
            self.hi, self._sane, self._q.copy(), self._w.copy(), redundant)
        # compiled (or loaded from numba's cache) now, not inside the first message
        allocate_bounded(self.params, np.zeros(6), np.zeros(len(self.lo)), 1.0)
        if not redundant:
            allocate(self.params, np.zeros(6), 1.0)

    def _solver(self, B, w):
        """(B, weighted pseudo-inverse) of a configuration matrix B with the actuator weights w."""
        q = self._q
        wih = 1.0 / np.sqrt(w)
        return B, (wih[:, None] * np.linalg.pinv((q[:, None] * B) * wih[None, :])) * q[None, :]

    def matrix(self, u=0.0):
        """The configuration matrix at surge speed u through the water [m/s]: thrusters, then fins."""
        if not self.fins:
            return self.B
        return np.hstack((self.B, abs(u) * u * self._fin_cols))

    def _unbounded(self, tau, u):
        """(B(u), the weighted pseudo-inverse's f) for tau at u, on a layout whose fins are redundant with other
        actuators (params.redundant; every other layout is kernels/actuation.py's allocate): the pseudo-inverse of
        B(u) taken afresh; at no flow the fins make nothing, are held at zero, and the thrusters' own
        pseudo-inverse answers."""
        B = self.matrix(u)
        if abs(u) * u == 0.0:
            return B, np.concatenate((self._fixed[1] @ tau, np.zeros(len(self.fins))))
        return B, self._solver(B, self._w)[1] @ tau

    def allocate(self, tau, u=0.0):
        """(commands: thrusts [N] then fin angles [rad], achieved wrench B f); u [m/s] only matters with fins."""
        tau = np.ascontiguousarray(tau, dtype=float).reshape(6)
        if not self.params.redundant:                 # kernels/actuation.py's allocate: one call
            f, made, saturated = allocate(self.params, tau, float(u))
            self.saturated += bool(saturated)
            return f, made
        # a wrench far beyond what the actuators make (1e300 N) is allocated in its direction: scaled
        # into their range first, as the bounded solution of so large a wrench is all saturation and
        # least squares in 1e300 lose every digit (a vertical thruster gave -250 N for pure surge)
        big = float(np.abs(tau).max()) if tau.size else 0.0
        if big > self._sane:
            tau = tau * (self._sane / big)
        B, f = self._unbounded(tau, u)
        if np.all(f >= self.lo) and np.all(f <= self.hi):
            return f, B @ f
        self.saturated += 1
        return allocate_bounded(self.params, tau, np.ascontiguousarray(f), float(u))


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
        self.params = LagParams(self.f_min, self.f_max, self.dead_band, self.T, self.rate)
        # compiled (or loaded from numba's cache) now, not inside the first message
        wrench_of(self.B, lag_bank_step(self.params, self.f, np.zeros(len(self.f)), 0.1)[1])

    def step(self, f_cmd, dt):
        """Advance the thrust by dt towards the commands (clipped to [f_min, f_max], zero inside the dead band:
        kernels/actuation.py's lag_bank_step); returns the mean wrench over the step (6,)."""
        self.f, mean = lag_bank_step(self.params, self.f, np.ascontiguousarray(f_cmd, dtype=float), float(dt))
        return wrench_of(self.B, mean)
