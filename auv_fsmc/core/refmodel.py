"""Reference models: the raw guidance set-point r, smoothed into a desired trajectory x_d with
its rate v_d and acceleration a_d that a vehicle can follow (Fossen, Handbook of Marine Craft
Hydrodynamics and Motion Control, 2nd ed., sec. 12.1: a third-order low-pass, a first-order
filter in cascade with a mass-damper-spring, with saturated rate and acceleration).

  x_d''' + (2 zeta + 1) omega x_d'' + (2 zeta + 1) omega^2 x_d' + omega^3 x_d = omega^3 r

For zeta = 1 the poles are all at -omega: (s + omega)^3. A set-point that moves at a known rate
r' (the LOS depth along a sloped leg, the LOS heading while converging on a leg) is fed forward
in the velocity term, so a ramp is followed without the lag 3 r' / omega of the plain filter
(the same poles; r' = 0 is the filter above). Discretised per step h, the jerk
j = omega^3 (r - x) + (2 zeta + 1) omega^2 (r' - v) - (2 zeta + 1) omega a is integrated
semi-implicitly with the limits applied as it goes:

  a+ = clip(a + h j, -a_max, a_max);  v+ = clip(v + h a+, -v_max, v_max);  a+ = (v+ - v) / h
  x+ = x + h v+

so |v_d| <= v_max and |a_d| <= a_max hold exactly at every step, and the outputs are
consistent with each other (x+ - x = h v+, v+ - v = h a+): the accelerations handed to the
controller as feed-forward are those of the trajectory it is asked to follow. (The limits
hold whatever the input; only where they bind does the trajectory leave the linear model.)

Heading works on the unwrapped angle: the set-point, given wrapped, is unwrapped next to the
filter's state by the shortest turn, except within `hysteresis` of a half turn, where the
direction already taken is kept (or, for a fresh reversal, a turn to starboard: positive yaw
rate in NED), so that a tiny cross-track error cannot flip the direction of a reversal.

The equations are kernels/los.py's (third_order_step, heading_target, refmodel_start, refmodel_step),
bound to floats for one vehicle and to numpy arrays for a batch. LOSGuidance keeps the three filters' state
in its GuidanceState (kernels/los.py's guidance_step); the classes here hold it for a reference model used
on its own.
"""
import math
from dataclasses import dataclass
from typing import NamedTuple

from . import kernels
from .nav import level
from .ops import ScalarOps


def _kernels(xp):
    return kernels.load("python" if xp is ScalarOps else "numpy")


class ThirdOrderReference:
    """One DOF: state x_d, v_d, a_d (floats, or arrays (N,) with xp = ArrayOps)."""

    def __init__(self, omega, zeta, v_max, a_max, x0=0.0, v0=0.0, a0=0.0, xp=ScalarOps):
        if not (omega > 0.0 and zeta > 0.0 and v_max > 0.0 and a_max > 0.0):
            raise ValueError(f"reference model needs omega, zeta, v_max, a_max > 0, got "
                             f"{omega}, {zeta}, {v_max}, {a_max}")
        self.omega, self.zeta, self.v_max, self.a_max, self.xp = omega, zeta, v_max, a_max, xp
        w = omega
        self._k0, self._k1, self._k2 = w ** 3, (2.0 * zeta + 1.0) * w * w, (2.0 * zeta + 1.0) * w
        self.x, self.v, self.a = x0, xp.clip(v0, -v_max, v_max), xp.clip(a0, -a_max, a_max)
        self._kern = _kernels(xp)

    @property
    def gains(self):
        """(k0, k1, k2, v_max, a_max): kernels/los.py's third_order_step parameters."""
        return (self._k0, self._k1, self._k2, self.v_max, self.a_max)

    def reset(self, x, v=0.0, a=0.0):
        xp = self.xp
        self.x, self.v, self.a = x, xp.clip(v, -self.v_max, self.v_max), xp.clip(a, -self.a_max, self.a_max)

    def step(self, r, h, r_dot=0.0):
        """Advance by h [s] towards the set-point r moving at r_dot; returns (x_d, v_d, a_d)
        (kernels/los.py's third_order_step)."""
        self.x, self.v, self.a = self._kern.third_order_step(self.x, self.v, self.a, r, h, r_dot, *self.gains)
        return self.x, self.v, self.a


class HeadingReference(ThirdOrderReference):
    """Heading psi_d [rad] on the unwrapped angle, with the turn direction chosen once per
    reversal (see the module docstring). x_d is unwrapped; wrap it for display."""

    def __init__(self, omega, zeta, r_max, a_max, psi0=0.0, hysteresis=0.3, xp=ScalarOps):
        super().__init__(omega, zeta, r_max, a_max, psi0, xp=xp)
        if not 0.0 <= hysteresis < math.pi:
            raise ValueError(f"hysteresis = {hysteresis} rad: must be in [0, pi)")
        self.hysteresis = hysteresis
        self.turn = 0.0 * psi0     # +1 starboard, -1 port, 0 none: the sense of an ambiguous turn

    def target(self, psi_wrapped):
        """The set-point unwrapped next to the filter's state (kernels/los.py's heading_target)."""
        t, self.turn = self._kern.heading_target(self.x, self.turn, psi_wrapped, self.hysteresis)
        return t

    def step(self, psi_wrapped, h, r_dot=0.0):
        return super().step(self.target(psi_wrapped), h, r_dot)


class DofLimits(NamedTuple):
    """One DOF's reference model: natural frequency omega [rad/s], damping zeta, rate and
    acceleration limits (heading: rad/s, rad/s^2; depth: m/s, m/s^2; speed: m/s^2, m/s^3)."""
    omega: float
    zeta: float
    rate_max: float
    accel_max: float


@dataclass(frozen=True)
class ReferenceModelConfig:
    heading: DofLimits = DofLimits(0.5, 1.0, 0.2, 0.1)
    depth: DofLimits = DofLimits(0.5, 1.0, 0.5, 0.2)
    speed: DofLimits = DofLimits(0.5, 1.0, 0.2, 0.2)
    hysteresis: float = 0.3       # rad, see HeadingReference


# a sub-step is at most this many 1/omega: the semi-implicit scheme is then close to the
# continuous model (and far from its stability bound)
_SUBSTEP = 0.25
_MAX_SUBSTEPS = 1000


class ReferenceModel:
    """Heading, depth and speed filtered together (floats, or arrays (N,) with xp = ArrayOps).

    Started at the vehicle's own state (x_d = x, v_d = x', a_d = 0), so a mission starts on its
    sliding surfaces (s = 0) instead of with a step. `step(psi_set, z_set, u_set, h, rates)`
    advances by h [s] (rates: the set-points' own rates, fed forward; in sub-steps of at most
    0.25 / omega) and returns the Reference fields (psi_d wrapped, r_d, r_dot_d, z_d, z_dot_d,
    z_ddot_d, u_d, u_dot_d). A gap longer than 1000 sub-steps (a paused source) restarts the
    filters on the set-points."""

    def __init__(self, config, nav, xp=ScalarOps):
        c, self.xp = config, xp
        self.cfg = config
        h, d, s = c.heading, c.depth, c.speed
        self.heading = HeadingReference(h.omega, h.zeta, h.rate_max, h.accel_max, 0.0, c.hysteresis, xp)
        self.depth = ThirdOrderReference(d.omega, d.zeta, d.rate_max, d.accel_max, xp=xp)
        self.speed = ThirdOrderReference(s.omega, s.zeta, s.rate_max, s.accel_max, xp=xp)
        hf, df, sf = self.heading, self.depth, self.speed        # at the vehicle's own state (kernels/los.py)
        (hf.x, hf.v, hf.a, hf.turn, df.x, df.v, df.a, sf.x, sf.v, sf.a) = hf._kern.refmodel_start(
            nav, level(nav.phi, nav.theta), h.rate_max, d.rate_max)
        self.h_max = filter_parameters(config)[2]

    def step(self, psi_set, z_set, u_set, h, rates=(0.0, 0.0, 0.0)):
        """kernels/los.py's refmodel_step on the three filters' state."""
        hf, df, sf = self.heading, self.depth, self.speed
        state = (hf.x, hf.v, hf.a, hf.turn, df.x, df.v, df.a, sf.x, sf.v, sf.a)
        state, out = hf._kern.refmodel_step(state, psi_set, z_set, u_set, h, *rates, hf.gains, df.gains, sf.gains,
                                            hf.hysteresis, self.h_max, _MAX_SUBSTEPS)
        hf.x, hf.v, hf.a, hf.turn, df.x, df.v, df.a, sf.x, sf.v, sf.a = state
        return out


def filter_parameters(config):
    """(the heading, depth and speed filters' (k0, k1, k2, v_max, a_max), hysteresis, the longest
    sub-step h_max, the most sub-steps): kernels/los.py's refmodel_step parameters."""
    gains = tuple(ThirdOrderReference(d.omega, d.zeta, d.rate_max, d.accel_max).gains
                  for d in (config.heading, config.depth, config.speed))
    return (tuple(tuple(float(v) for v in g) for g in gains), float(config.hysteresis),
            _SUBSTEP / max(config.heading.omega, config.depth.omega, config.speed.omega), _MAX_SUBSTEPS)
