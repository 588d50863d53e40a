"""Lifting surfaces: control fins (rudder, stern planes) and the hull's own lift (Prestero 2001).

Body frame FRD, origin at the CB. A surface at r [m] with unit normal n takes the water velocity
there, v_s = nu_r[0:3] + omega x r (nu_r relative to the water), and makes the lift force

    F = L |u_s| (u_s delta - v_n) n,   u_s = v_s[0] (the flow along the hull), v_n = n . v_s,

with the moment r x F, where L = rho c_L_alpha S [kg/m] is its lift slope and delta [rad] its
deflection (0 for the hull). Linearised about forward flight this is exactly Prestero's fin
terms: for the rudder (n = +y, x_fin = -0.638 m, L = 9.64) Y_uudr = L, Y_uvf = -L,
Y_urf = -L x_fin, N_uudr = x_fin L, N_uvf = -x_fin L, N_urf = -x_fin^2 L; for the stern planes
(n = -z) Z_uuds = -L, M_uuds = x_fin L and so on. Without deflection the power F . v_s =
-L |u_s| v_n^2 is never positive, so the surfaces only dissipate energy (tested), at any speed
and direction; in reverse flow (u_s < 0) a deflection pushes the other way, as it does on a
real fin. Linear in the angle of attack: no stall (small angles, |delta| <= angle_max).

A fin entry may be a pair moved as one (`span_offset` s): its halves, L/2 each, sit at +-s from
its position along x x n (the stern planes port and starboard, the rudder above and below), so
the pair's pitch and yaw terms are the lumped ones and a roll rate p meets the damping
-L s^2 |u| p of the halves' opposite flows.

The hull's lift (`hull_lift` in the vehicle file: lift slope and centre of pressure x_cp) is
the same form, in both planes, acting at (x_cp, 0, 0). Its flow is taken where `flow_at` says:
`cb` (the default, Prestero's eq. 4.27-4.36: the body lift is a function of the velocity at the CB,
v and w, so it adds Y_uvl, Z_uwl, M_uwl, N_uvl and nothing in r or q), or `x_cp` (the velocity at
the centre of pressure, v + x_cp r: a force at x_cp also adds Y_ur = -L x_cp and N_ur = -L x_cp^2).

Servo dynamics (`FinBank.step`): the command is clipped to +-angle_max and followed with time
constant T and |delta'| <= rate_max, exactly as a thruster (core/thrusters.py); the vehicle
sees the mean angle over the step.
"""
import functools
import math
from dataclasses import dataclass

import numpy as np

from . import kernels
from .errors import ConfigError, check_keys, named_entries, vector3
from .kernels.actuation import LagParams, lag_bank_step

_LIFT = kernels.load("python", "six").six_lift


@dataclass(frozen=True)
class Fin:
    name: str
    position: tuple       # r [m], body FRD, from the CB
    normal: tuple         # n, unit vector: the lift of a positive deflection at forward speed acts along it
    lift_slope: float     # L = rho c_L_alpha S [kg/m]
    angle_max: float = 0.0    # rad (the hull: 0, no deflection)
    rate_max: float = 1.0     # rad/s
    time_constant: float = 0.0  # s
    span_offset: float = 0.0  # m: a pair, its halves (L/2 each) at +-this from `position` along x x n
    flow_at_origin: bool = False   # the flow is the body origin's (CB) velocity, not the velocity at `position`

    def halves(self):
        """((r, n, L) of each lifting half): the pair's two halves, or the surface itself."""
        if not self.span_offset:
            return ((self.position, self.normal, self.lift_slope),)
        e = np.cross((1.0, 0.0, 0.0), self.normal)
        e = e / np.linalg.norm(e)
        return tuple((tuple(float(a) for a in np.add(self.position, k * self.span_offset * e)), self.normal,
                      0.5 * self.lift_slope) for k in (1.0, -1.0))


def _number(t, k, w, lo, hi, default=None):
    v = t.get(k, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < lo or v > hi:
        raise ConfigError(f"{w}: {k} = {v!r} must be a finite number in [{lo:g}, {hi:g}]")
    return float(v)


def parse_fins(items, where="fins"):
    """A vehicle file's `fins` list -> tuple of Fin; ConfigError naming what is wrong."""
    keys = dict.fromkeys(("name", "position", "normal", "lift_slope", "angle_max", "rate_max", "time_constant",
                          "span_offset"))
    out = []
    for w, t, name in named_entries(items, where, keys, "fins"):
        pos, nrm = vector3(t.get("position"), w, "position"), vector3(t.get("normal"), w, "normal", unit=True)
        if abs(nrm[0]) > 1.0 - 1e-6 and t.get("span_offset"):
            raise ConfigError(f"{w}: a pair (span_offset) needs a normal across the hull, not along x")
        out.append(Fin(name, pos, nrm, _number(t, "lift_slope", w, 0.0, 1e5),
                       _number(t, "angle_max", w, 1e-6, 1.0), _number(t, "rate_max", w, 1e-6, 100.0),
                       _number(t, "time_constant", w, 0.0, 100.0, default=0.0),
                       _number(t, "span_offset", w, 0.0, 100.0, default=0.0)))
    return tuple(out)


FLOW_AT = ("cb", "x_cp")


def parse_hull_lift(doc, where="hull_lift"):
    """`hull_lift: {lift_slope, x_cp, flow_at}` -> two undeflected surfaces at (x_cp, 0, 0), normals y and z,
    whose flow is the CB's velocity (flow_at: cb, the default) or the velocity at x_cp."""
    if not isinstance(doc, dict):
        raise ConfigError(f"{where} must be a mapping of lift_slope, x_cp (and flow_at)")
    check_keys(doc, {"lift_slope": None, "x_cp": None, "flow_at": None}, where)
    L = _number(doc, "lift_slope", where, 0.0, 1e5)
    x = _number(doc, "x_cp", where, -1e3, 1e3)
    flow = doc.get("flow_at", "cb")
    if flow not in FLOW_AT:
        raise ConfigError(f"{where}: flow_at = {flow!r} must be one of {', '.join(FLOW_AT)}")
    return tuple(Fin(f"hull_{a}", (x, 0.0, 0.0), nrm, L, flow_at_origin=flow == "cb")
                 for a, nrm in (("y", (0.0, 1.0, 0.0)), ("z", (0.0, 0.0, 1.0))))


def surface_table(surfaces):
    """Plain-float rows (x, y, z, nx, ny, nz, L, k), one per lifting half, for the model's fast path (k: 1.0 where
    the flow is the velocity at r, 0.0 where it is the CB's); and the number of rows of each surface (a pair has
    two, deflected together)."""
    rows = [[(*r, *n, float(L), 0.0 if s.flow_at_origin else 1.0) for r, n, L in s.halves()] for s in surfaces]
    return tuple(r for rs in rows for r in rs), tuple(len(rs) for rs in rows)


def lift_wrench(table, nu_r, delta):
    """The generalized FRD wrench (6 floats) of the surfaces `table` (surface_table rows) at the
    relative velocity nu_r (6) with deflections delta (one per row, 0.0 for the hull): kernels/six.py's
    six_lift, the one source of these equations."""
    return _LIFT(table, nu_r, delta)


def flow_jacobian(surface, r):
    """[n; k r x n] (6,): d(n . v_s)/d nu_r of a half at r (k = 0 where the flow is the CB's)."""
    n = np.asarray(surface.normal, dtype=float)
    return np.concatenate((n, np.zeros(3) if surface.flow_at_origin else np.cross(r, n)))


def effectiveness(fin, u):
    """d tau / d delta of a fin at surge speed u through the water (6,): L |u| u [n; r x n], summed over its halves."""
    return sum(L * abs(u) * u * arm for L, arm in _lift_arms(fin))


@functools.lru_cache(maxsize=256)
def _lift_arms(fin):
    """((L, [n; r x n] (6,), read-only) of each half): a fin's geometry, computed once per Fin (np.cross on
    3-vectors was a fifth of a REMUS step)."""
    out = []
    for r, n, L in fin.halves():
        arm = np.concatenate((n, np.cross(r, n)))
        arm.flags.writeable = False
        out.append((L, arm))
    return tuple(out)


class FinBank:
    """The deflections of a vehicle's fins and their servo dynamics (clip, lag, rate limit)."""

    def __init__(self, fins):
        self.fins = tuple(fins)
        self.delta = np.zeros(len(self.fins))      # rad, now
        self.lim = np.array([f.angle_max for f in self.fins])
        self.rate = np.array([f.rate_max for f in self.fins])
        self.T = np.array([f.time_constant for f in self.fins])
        self.params = LagParams(-self.lim, self.lim, np.zeros(len(self.fins)), self.T, self.rate)
        lag_bank_step(self.params, self.delta, np.zeros(len(self.delta)), 0.1)   # compiled now, not inside a message

    def step(self, delta_cmd, dt):
        """Advance the angles by dt towards the commands (clipped to the angle limits: kernels/actuation.py's
        lag_bank_step); returns the mean angle over the step."""
        cmd = np.ascontiguousarray(delta_cmd, dtype=float)
        self.delta, mean = lag_bank_step(self.params, self.delta, cmd, float(dt))
        return mean
