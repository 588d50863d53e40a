"""Sliding mode control with the adaptive fuzzy disturbance estimate (section IV, eq. 8-23).

Per DOF the plant is read as eq. 8 in the paper's sign convention,
    m x'' + c(nu) + X |x'| x' + g = tau - d_p,
and the law is eq. 13 with the switching term of eq. 12 or 14:
    tau = c_hat(nu) + X_hat |x'| x' + g_hat + d_hat + m_hat (x_d'' - lam x~') - k sw(s),
    s = x~' + lam x~ (eq. 9),  x~ = x - x_d.
Heave controls depth z (x' = z'), yaw controls heading psi (x~ wrapped to [-pi, pi)),
surge controls speed with s = u - u_d (a first-order DOF has no position error). Depth and
heading are laws in eta (a force along NED z, a moment on psi) and surge a law in the body;
eq. 3 (tau_eta = J^-T tau) maps them to the body wrench, tau = J^T tau_eta
(core/kinematics.py), the identity in level flight.
Modes: `smc_sign` (sw = sgn, eq. 12, d_hat = 0), `smc_tanh` (sw = tanh(s/phi), eq. 14,
d_hat = 0) and `fsmc` (eq. 14 plus d_hat from the adaptive fuzzy system, eq. 15-18); and the
baseline `pid`, not in the paper: the same model feed-forward (c_hat, X_hat, m_hat x_d'') with
a PID on the error whose gains are designed, not ruled: they put its closed-loop poles where
fsmc's linearised loop with the same lam, k, phi, theta has them (kernels/law.py's pid_gains;
docs/control.md, "The PID baseline"); its integral is frozen while saturated and bounded by
|K_i int x~| <= d_max, and is reported as d_hat.
With the exact model and a constant disturbance force d on the vehicle (d_p = -d),
smc_tanh settles at s = phi atanh(d/k), i.e. x~ = phi atanh(d/k) / lam; fsmc drives
d_hat -> -d and x~ -> 0.
Depth through pitch (`depth_control: pitch`, a vehicle with stern planes and no heave
actuator, such as the REMUS 100): heave gets no force; its depth error sets a pitch reference by
a vertical line of sight, theta_d = atan(z~ / Delta_z) - asin(z_d' / U) clipped to +-theta_max
(U = max(u, u_min); NED z down, so nose up, theta > 0, climbs), with theta_d' from z~' and z_d'';
and pitch gets the same law (eq. 9-18) on theta~ = theta - theta_d, with the restoring moment
(z_g W - z_b B) sin(theta) as its c_hat term. With `fin_moment` (moment_limits: fins) the pitch
and yaw limits are the fins' at the measured speed, min(tau_max, c u^2): the law saturates, and
freezes its adaptation, when the fins do (they lose authority as the vehicle slows). Roll is left
to the hull's restoring moment (the fins make none). docs/control.md, "Depth through pitch",
gives the cascade's stability argument.
`damping_feedforward: reference` evaluates eq. 13's X_hat |x'| x' on the reference's rate x_d' instead of
the measured x': the vehicle's own quadratic drag is then left to dissipate the tracking error's energy
instead of being cancelled by a term whose mismatch feeds it (docs/control.md, "Depth through pitch":
on the REMUS, Prestero's M_qq = -188 cancelled on the measured q at 1.2x becomes a negative damping).
Commands are clipped to +-tau_max and the adaptation is frozen while a DOF is saturated
(anti-windup); the adaptation law is eq. 18 with e-modification and projection onto the
disturbance bound d_max of each DOF (core/fuzzy.py, docs/control.md).
"""
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from . import kernels
from .current_observer import CurrentObserver
from .fuzzy import PAPER_CENTRES, PAPER_SIGMA, FuzzyEstimator
from .gains import sum_eps0_sq
from .kernels.controller import ControlParams, ControlState
from .kernels.observer import NO_OBSERVER
from .nav import level
from .ops import ScalarOps

MODES = ("pid", "smc_sign", "smc_tanh", "fsmc")
DOFS = ("surge", "heave", "yaw")
# the FRD wrench components that carry the surge, depth and heading laws, per depth_control: X, Z, N,
# or X, M, N when depth is flown through pitch (the effort and total-variation figures of core/metrics.py)
EFFORT_COLUMNS = {"heave": (0, 2, 5), "pitch": (0, 4, 5)}


def scheduled_k(k, u, gain_speed):
    """The fin DOFs' switching gain at the speed through the water u: kernels/controller.py's scheduled_gain,
    k max(u, 0.5) / gain_speed (gain_speed 0: k itself)."""
    return kernels.load("python").scheduled_gain(k, u, gain_speed) if gain_speed > 0.0 else k


def effort_components(columns):
    """The names (X, Z, N or X, M, N) of the wrench components `columns`."""
    return tuple("XYZKMN"[c] for c in columns)
ATTITUDE_DOFS = ("roll", "pitch")   # stabilised on a vehicle that rolls or pitches (attitude_control)


@dataclass
class DofGains:
    lam: float = 1.0        # 1/s, sliding-surface slope (surge: unused, its surface is s = u - u_d)
    k: float = 1.0          # N or N m, switching gain
    phi: float = 0.1        # boundary layer thickness, units of s
    theta: float = 1.0      # adaptation gain of eq. 18
    tau_max: float = 1e3    # actuator limit, N or N m
    d_max: float = 1e3      # the disturbance bound designed for: |d_hat| <= d_max, N or N m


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
    leakage: float = 0.1        # sigma_e of the e-modification (dimensionless)
    max_adapt_dt: float = 1.0   # s, longest gap integrated by one adaptation step
    attitude: bool = False      # also roll and pitch (gains and model have entries for ATTITUDE_DOFS)
    attitude_setpoint: tuple = (0.0, 0.0)   # phi_d, theta_d [rad]
    depth_control: str = "heave"   # heave: a force on z; pitch: z through theta (gains and model have "pitch")
    depth_lookahead: float = 5.0   # Delta_z [m] of the vertical line of sight (depth_control: pitch)
    pitch_max: float = 0.35        # theta_max [rad]
    depth_min_speed: float = 0.5   # u_min [m/s] of the climb-rate feed-forward
    fin_moment: tuple | None = None   # (pitch, yaw) [N m / (m/s)^2]: the fins' largest moments per u|u|, which
    #                                   then bound pitch and yaw as min(tau_max, coefficient u^2) (None: fixed)
    observer: tuple | None = None   # CurrentObserver's arguments (semi, gain, sway_floor, sway_lift, thrust): the law's
    #                                 Coriolis terms, drag and fin limits on the estimated water-relative velocity
    surge_through_water: bool = False   # with the observer: u_d is a speed through the water, not over ground
    min_water_speed: float = 0.0   # with the observer: surge never slower than this through the water [m/s]
    gain_speed: float = 0.0   # > 0: yaw.k and pitch.k hold at this speed through the water [m/s] and scale with it,
    #                           k (max(u, 0.5) / gain_speed) (docs/control.md, "Depth through pitch"); 0: fixed k
    damping_feedforward: str = "measured"   # X_hat |x'| x' of eq. 13 on the measured rate x' (the paper), or on
    #                                         the reference's x_d' ("reference": the real drag is left to damp)

    @property
    def dofs(self):
        if self.depth_control == "pitch":
            return DOFS + ("pitch",)
        return DOFS + ATTITUDE_DOFS if self.attitude else DOFS


class DofState(NamedTuple):
    error: float       # x~ (surge: u - u_d)
    s: float
    d_hat: float
    B: tuple
    tau: float
    saturated: bool


class ControlOutput(NamedTuple):
    t: float
    tau: tuple          # generalized FRD wrench (X, Y, Z, K, M, N)
    dofs: dict          # dof -> DofState


class NonFiniteLaw(ArithmeticError):
    """The law gave a non-finite value for this input; the controller's state is as before it."""


MAX_DOFS = 5


def numba_args(cp, cs):
    """ControlParams and ControlState for the numba binding: the per-DOF settings as tuples of five DOFs (one
    compiled signature for three, four or five; the step reads the first n_dof: tuples, not arrays, as the
    compiled paper step was 3-4 % faster so), every list of the state as an array, a copy (compiled steps
    write it in place); a field added to either tuple needs nothing here."""
    pad = MAX_DOFS - cp.n_dof
    filler = {"gains": (1.0,) * 5, "model": (1.0, 0.0, 0.0), "tau_max": 1.0, "fin_c": 0.0, "scheduled": False}
    cp = cp._replace(**{f: getattr(cp, f) + (v,) * pad for f, v in filler.items()})
    return cp, cs._replace(**{f: np.array(v) for f, v in zip(cs._fields, cs) if isinstance(v, list)})


def state_lists(cs):
    """A compiled run's ControlState as the objects hold it: its arrays as lists of Python floats and bools."""
    return cs._replace(**{f: v.tolist() for f, v in zip(cs._fields, cs) if isinstance(v, np.ndarray)})


_FLAT_ENTRY = '''
from auv_fsmc.core.kernels.bound_numba import control_step
from auv_fsmc.core.nav import NavState
{imports}

{params}

{state}

def step(pb, sb, s2, x):
    """s2: the state one control_step (kernels/controller.py) takes sb to, for the inputs x: the odometry's 13
    fields, level (1.0 or 0.0) and the reference's psi_d, r_d, z_d, z_dot_d, u_d, r_dot_d, z_ddot_d, u_dot_d."""
    s2[:] = sb
    cs, tau, out = control_step(unpack_p(pb), unpack_s(s2), NavState({nav}), x[13] != 0.0, {ref})
    pack_s(cs, s2)
'''


class FlatControlStep:
    """The numba binding's control_step as one compiled call on flat buffers (kernels/flat.py): the parameters
    (numba_args' padded ControlParams) in `pb`, the state in `sb`; a step writes the new state into a second
    buffer, which becomes the state only once the controller has found its output finite. Entering and stepping
    take about 2.4 us, where passing the named tuples alone took 12 (docs/kernels.md)."""

    def __init__(self, cp, cs):
        from .kernels import flat
        self.n = cp.n_dof
        cs = self.padded(cs)
        self.lp, self.ls = flat.Layout(cp), flat.Layout(cs)
        src = _FLAT_ENTRY.format(imports=flat.imports(self.lp, self.ls), params=self.lp.source("p"),
                                 state=self.ls.source("s"), nav=", ".join(f"x[{i}]" for i in range(13)),
                                 ref=", ".join(f"x[{i}]" for i in range(14, 22)))
        self.module = flat.compiled_module("control", src, ("unpack_p", "unpack_s", "pack_s", "step"))
        self.pb, self.sb = self.lp.flatten(cp), self.ls.flatten(cs)
        self.s2 = np.empty_like(self.sb)
        n, read = self.n, {f: self.ls.reader(f) for f in ("tau", "out", "B", "sat")}
        self.read = {"tau": read["tau"], **{f: (lambda vals, r=read[f]: r(vals)[:n]) for f in ("out", "B", "sat")}}
        x = np.zeros(22)
        x[7] = 1.0          # 1 m/s of surge: no division by a zero speed
        try:                # compiled (or loaded from the cache) now, not at the first message; s2 is discarded
            self.module.step(self.pb, self.sb, self.s2, x)
        except ArithmeticError:
            pass

    @staticmethod
    def padded(cs):
        """numba_args' ControlState with its per-DOF arrays padded to MAX_DOFS rows (zeros, False; the step reads
        the first n_dof): one layout, so one compiled entry, for three, four and five DOFs."""
        def pad(a):
            return np.concatenate([a, np.zeros((MAX_DOFS - len(a),) + a.shape[1:], dtype=a.dtype)])
        return cs._replace(**{f: pad(v) for f, v in zip(cs._fields, cs) if isinstance(v, np.ndarray)})

    def state(self):
        """The state in the buffer, its per-DOF arrays cut to the controller's DOFs (numba_args' form)."""
        cs = self.ls.unflatten(self.sb)
        return cs._replace(**{f: v[:self.n] for f, v in zip(cs._fields, cs) if isinstance(v, np.ndarray)})

    def set_state(self, cs):
        """numba_args' ControlState into the buffer."""
        self.ls.flatten(self.padded(cs), self.sb)

    def step(self, nav, lv, ref):
        """The new state's values (s2.tolist()) after a step; the state itself is unchanged until commit()."""
        self.module.step(self.pb, self.sb, self.s2, np.array((*nav, 1.0 if lv else 0.0, ref.psi_d, ref.r_d, ref.z_d,
                                                              ref.z_dot_d, ref.u_d, ref.r_dot_d, ref.z_ddot_d,
                                                              ref.u_dot_d)))
        return self.s2.tolist()

    def commit(self):
        """The last step's state becomes the state."""
        self.sb, self.s2 = self.s2, self.sb


class SlidingModeController:
    """The law of eq. 13 for one vehicle (floats), or for a batch of vehicles stepped together:
    pass NavState and Reference fields as arrays (N,) and `xp=ArrayOps`; model estimates and
    gains may then be arrays too (one value per vehicle). Its settings and state are the named tuples of
    kernels/controller.py (`params`, `state`), and a step is that file's control_step, in the binding
    `binding` (default: python for one vehicle, numpy for a batch). core/fastloop.py runs whole missions
    compiled, with the same step."""

    def __init__(self, config: ControllerConfig, xp=ScalarOps, binding=None):
        self.xp = xp
        self.binding = binding or ("python" if xp is ScalarOps else "numpy")
        self._k = kernels.load(self.binding)
        self._compiled = ".bound_numba" in self._k.__name__      # numba: step on flat buffers (FlatControlStep)
        if xp is not ScalarOps and (config.observer is not None or config.fin_moment is not None):
            raise ValueError("the current observer and fin-limited moments run for one vehicle, not a batch")
        self._fuzzy = FuzzyEstimator(config.centres, config.sigma)      # the sets' exponent lines, band, B0
        self._observer = None if config.observer is None else CurrentObserver(*config.observer)
        self._flat = None
        self.cfg = config
        self.reset()
        if self._compiled:      # one compiled call per step on flat buffers (FlatControlStep)
            self._flat = FlatControlStep(*numba_args(self.params, self.state))

    def reset(self):
        """The state before the first step: weights zero (B0), no memory, the observer not started."""
        n, n_sets = len(self.dofs), len(self._fuzzy.q)
        self.state = ControlState(False, 0.0, [False] * n, [False] * n, [[0.0] * n_sets for _ in range(n)],
                                  [list(self._fuzzy.B) for _ in range(n)], [0.0] * n, [[0.0] * 4 for _ in range(n)],
                                  (0.0,) * 6, CurrentObserver.START)

    @property
    def state(self):
        """The controller's ControlState (kernels/controller.py), its per-DOF containers as lists. Set: the
        controller takes it as its own."""
        if self._state is None:         # the flat step's buffer, read back
            self._state = state_lists(self._flat.state())
        return self._state

    @state.setter
    def state(self, cs):
        self._state = cs
        if self._flat is not None:
            self._flat.set_state(numba_args(self.params, cs)[1])

    @property
    def cfg(self):
        return self._cfg

    @cfg.setter
    def cfg(self, config):
        """A new configuration (gains changed at run time); the state (fuzzy weights, memory) is kept."""
        if hasattr(self, "_cfg") and config.dofs != self._cfg.dofs:
            raise ValueError(f"a controller flying {self._cfg.dofs} cannot be given a configuration for {config.dofs}")
        self._cfg = config
        self.params = control_params(config, self._fuzzy, self._observer, self.xp is ScalarOps)
        if self._flat is not None:
            self._flat.lp.flatten(numba_args(self.params, self.state)[0], self._flat.pb)

    @property
    def dofs(self):
        return self._cfg.dofs

    @property
    def weights(self):
        """dof -> its fuzzy weights B (eq. 17) as a tuple."""
        return {d: tuple(B) for d, B in zip(self.dofs, self.state.B)}

    @property
    def integral(self):
        """The PID baseline's int x~ dt per DOF."""
        return list(self.state.integral)

    @property
    def observer(self):
        """The current observer (None without one), holding the state the controller's last step left."""
        if self._observer is not None:
            self._observer.state = self.state.obs
        return self._observer

    @property
    def water(self):
        """(u_r, v_r) [m/s]: the observer's water-relative velocity (None: no observer, or no step yet)."""
        obs = self.state.obs
        return (obs.u_r, obs.v_r) if self._observer is not None and obs.started else None

    def step(self, nav, ref):
        """Command for the odometry `nav` and reference `ref` (both at time nav.t): one control_step
        (kernels/controller.py), on the flat buffers under numba (FlatControlStep)."""
        lv, f = level(nav.phi, nav.theta), self._flat
        if f is not None:
            vals = f.step(nav, lv, ref)
            tau, out, B, sat = (f.read[k](vals) for k in ("tau", "out", "B", "sat"))
        else:
            cs, tau, out = self._k.control_step(self.params, self.state, nav, lv, ref.psi_d, ref.r_d, ref.z_d,
                                                ref.z_dot_d, ref.u_d, ref.r_dot_d, ref.z_ddot_d, ref.u_dot_d)
            B, sat = cs.B, cs.sat
        states = [DofState(o[0], o[1], o[2], tuple(b), o[3], s) for o, b, s in zip(out, B, sat)]
        if self.xp is ScalarOps and not self.xp.all_finite([v for st in states for v in (st.s, st.d_hat, st.tau,
                                                                                         *st.B)]):
            raise NonFiniteLaw(f"non-finite control law output at t = {nav.t}")   # the state is as before it
        if f is not None:
            f.commit()
            self._state = None
        else:
            self.state = cs
        return ControlOutput(nav.t, tau, dict(zip(self.dofs, states)))

    def pitch_limit(self, u):
        """theta_L [rad], the largest pitch reference at surge speed u: theta_max less the law's boundary-layer
        bound phi / lam (so the pitch itself stays inside theta_max), and with fin_moment no more than the
        stern planes can hold against the restoring moment with HOLD_SHARE of their moment (kernels/controller.py),
        c_g sin(theta_L) <= HOLD_SHARE c_fin u^2 (c_g = (z_g W - z_b B), the law's c_hat of pitch)."""
        return self._k.pitch_limit(self.params, u)

    def pitch_reference(self, nav, ref, u_w):
        """The depth loop of `depth_control: pitch` (module docstring): the pitch DOF's law inputs (theta~,
        theta~', theta', 0, sin theta). The line of sight's command theta_c is shaped smoothly into +-theta_L
        (pitch_limit, at the speed through the water u_w): theta_d = theta_c up to the knee a = KNEE theta_L,
        beyond it a + (theta_L - a) tanh((|theta_c| - a) / (theta_L - a)) with theta_c's sign, so theta_d' is
        continuous where a clip would jump."""
        return self._k.pitch_errors(self.params, nav, level(nav.phi, nav.theta), ref.z_d, ref.z_dot_d, ref.z_ddot_d,
                                    u_w)


def control_params(cfg, fuzzy, observer, scalar):
    """kernels/controller.py's ControlParams for `cfg`: per DOF in cfg.dofs' order, as floats for one vehicle
    (`scalar`: numba then compiles one signature), or as given (arrays for a batch). fuzzy: a FuzzyEstimator of
    cfg's sets; observer: cfg's CurrentObserver or None. The fins bound yaw and pitch (not roll), gain_speed
    schedules the same two."""
    num = float if scalar else (lambda v: v)
    dofs = cfg.dofs
    fin = {"pitch": 0.0, "yaw": 0.0} if cfg.fin_moment is None else {"pitch": cfg.fin_moment[0],
                                                                      "yaw": cfg.fin_moment[1]}
    op = observer.params if observer is not None else NO_OBSERVER
    return ControlParams(
        MODES.index(cfg.mode), len(dofs),
        tuple(tuple(num(getattr(cfg.gains[d], f)) for f in ("lam", "k", "phi", "theta", "d_max")) for d in dofs),
        tuple(tuple(num(getattr(cfg.model[d], f)) for f in ("m", "X", "c")) for d in dofs),
        tuple(num(cfg.gains[d].tau_max) for d in dofs), tuple(float(fin.get(d, 0.0)) for d in dofs),
        tuple(cfg.gain_speed > 0.0 and d in fin for d in dofs), float(cfg.leakage), float(cfg.max_adapt_dt),
        fuzzy.q, fuzzy.l, float(fuzzy.band), sum_eps0_sq(cfg.centres, cfg.sigma), bool(cfg.attitude),
        tuple(map(float, cfg.attitude_setpoint)), cfg.depth_control == "pitch", float(cfg.depth_lookahead),
        float(cfg.pitch_max), float(cfg.depth_min_speed), float(fin["pitch"]), float(cfg.gain_speed),
        cfg.damping_feedforward == "reference", observer is not None, op, bool(cfg.surge_through_water),
        float(cfg.min_water_speed))
