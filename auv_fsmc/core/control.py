"""Sliding mode control with the adaptive fuzzy disturbance estimate (section IV, eq. 8-23).

Per DOF the plant is read as eq. 8 in the paper's sign convention,
    m x'' + c(nu) + X |x'| x' + g = tau - d_p,
and the law is eq. 13 with the switching term of eq. 12 or 14:
    tau = c_hat(nu) + X_hat |x'| x' + g_hat + d_hat + m_hat (x_d'' - lam x~') - k sw(s),
    s = x~' + lam x~ (eq. 9),  x~ = x - x_d.
Heave controls depth z (x' = z'), yaw controls heading psi (x~ wrapped to [-pi, pi)),
surge controls speed with s = u - u_d (a first-order DOF has no position error).
Modes: `smc_sign` (sw = sgn, eq. 12, d_hat = 0), `smc_tanh` (sw = tanh(s/phi), eq. 14,
d_hat = 0) and `fsmc` (eq. 14 plus d_hat from the adaptive fuzzy system, eq. 15-18).
With the exact model and a constant disturbance force d on the vehicle (d_p = -d),
smc_tanh settles at s = phi atanh(d/k), i.e. x~ = phi atanh(d/k) / lam; fsmc drives
d_hat -> -d and x~ -> 0.
Commands are clipped to +-tau_max; the adaptation is frozen while a DOF is saturated and
while |s| is outside the fuzzy sets' universe of discourse (|s| > adapt_band, default the
outermost centre, 1): there eps(s) is one-hot on an outer set and eq. 18 would integrate
the whole reaching transient into that one weight (wind-up), which is not a disturbance.
"""
import math
from dataclasses import dataclass, field

from .angles import wrap_pi
from .fuzzy import PAPER_CENTRES, PAPER_SIGMA, FuzzyEstimator

MODES = ("smc_sign", "smc_tanh", "fsmc")
DOFS = ("surge", "heave", "yaw")


@dataclass
class DofGains:
    lam: float = 1.0        # 1/s, sliding-surface slope (unused in surge)
    k: float = 1.0          # N or N m, switching gain
    phi: float = 0.1        # boundary layer thickness, units of s
    theta: float = 1.0      # adaptation gain of eq. 18
    tau_max: float = 1e3    # actuator limit, N or N m


@dataclass
class DofModel:
    """The controller's estimates for one DOF: m_hat, X_hat (quadratic drag), c_hat (Coriolis coefficient)."""
    m: float
    X: float
    c: float = 0.0


@dataclass
class ControllerConfig:
    mode: str = "fsmc"
    gains: dict = field(default_factory=lambda: {d: DofGains() for d in DOFS})
    model: dict = field(default_factory=dict)       # dof -> DofModel
    centres: tuple = PAPER_CENTRES
    sigma: float = PAPER_SIGMA
    b_max: float = 1e3
    max_adapt_dt: float = 1.0   # s, longest gap integrated by one adaptation step
    adapt_band: float = 1.0     # adapt only while |s| <= adapt_band (the sets' universe of discourse)


@dataclass(frozen=True)
class DofState:
    error: float       # x~ (surge: u - u_d)
    s: float
    d_hat: float
    B: tuple
    tau: float
    saturated: bool


@dataclass(frozen=True)
class ControlOutput:
    t: float
    tau: tuple          # generalized FRD wrench (X, Y, Z, K, M, N)
    dofs: dict          # dof -> DofState


class SlidingModeController:
    def __init__(self, config: ControllerConfig):
        self.cfg = config
        self.fuzzy = {d: FuzzyEstimator(config.centres, config.sigma, config.b_max) for d in DOFS}
        self._last = None  # (t, {dof: (s, eps, saturated)}) of the previous step

    def reset(self):
        for f in self.fuzzy.values():
            f.B = [0.0] * len(f.centres)
        self._last = None

    def _switch(self, s, g):
        if self.cfg.mode == "smc_sign":
            return (s > 0.0) - (s < 0.0)  # eq. 12
        return math.tanh(s / g.phi)        # eq. 14

    def _errors(self, nav, ref):
        """(x~, x~', x', x_d'' - lam x~', dof coupling inputs) per DOF."""
        u, v, r = nav.u, nav.v, nav.r
        z_dot, psi_dot = nav.z_dot, nav.psi_dot
        return {
            "surge": (nav.u - ref.u_d, None, u, ref.u_dot_d, -v * r),
            "heave": (nav.z - ref.z_d, z_dot - ref.z_dot_d, z_dot, ref.z_ddot_d, 0.0),
            "yaw": (wrap_pi(nav.psi - ref.psi_d), psi_dot - ref.r_d, psi_dot, ref.r_dot_d, u * v),
        }

    def step(self, nav, ref):
        """Command for the odometry `nav` and reference `ref` (both at time nav.t)."""
        cfg = self.cfg
        prev = self._last
        dt = 0.0
        if prev is not None:
            dt = min(max(nav.t - prev[0], 0.0), cfg.max_adapt_dt)
        out, memo = {}, {}
        for dof, (err, err_dot, xd, acc_d, coupling) in self._errors(nav, ref).items():
            g, mdl, fz = cfg.gains[dof], cfg.model[dof], self.fuzzy[dof]
            if cfg.mode == "fsmc" and prev is not None:
                s_p, eps_p, sat_p = prev[1][dof]
                if not sat_p and abs(s_p) <= cfg.adapt_band:
                    fz.adapt(s_p, eps_p, g.theta, dt)  # eq. 18, forward Euler over the last period
            if err_dot is None:       # surge: first order, s = u - u_d
                s = err
                ff = mdl.m * acc_d
            else:                     # eq. 9 and the m_hat term of eq. 13
                s = err_dot + g.lam * err
                ff = mdl.m * (acc_d - g.lam * err_dot)
            eps = fz.basis(s)
            d_hat = fz.estimate(eps) if cfg.mode == "fsmc" else 0.0
            tau = mdl.c * coupling + mdl.X * abs(xd) * xd + d_hat + ff - g.k * self._switch(s, g)  # eq. 13
            sat = abs(tau) > g.tau_max
            if sat:
                tau = math.copysign(g.tau_max, tau)
            out[dof] = DofState(err, s, d_hat, tuple(fz.B), tau, sat)
            memo[dof] = (s, eps, sat)
        self._last = (nav.t, memo)
        tau6 = (out["surge"].tau, 0.0, out["heave"].tau, 0.0, 0.0, out["yaw"].tau)
        return ControlOutput(nav.t, tau6, out)
