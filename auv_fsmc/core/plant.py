"""The simulated vehicle: a model, its RK4 integration, disturbances and sensors.

Any finite command keeps the state finite: commands are clipped to the vehicle's actuator
limits (counted in `clipped`), and a step whose RK4 stability bound the state exceeds
(dt lam > 2.75, lam from the model's `stiffness`: quadratic drag at high speed, a large dt) is
split into equal sub-steps, so that a 10 s step or a 100 m/s start integrates instead of
overflowing. At the paper's dt and speeds this never happens (tested: the paper's mission
is unchanged bit for bit).
"""
import functools
import math

import numpy as np

from . import kernels
from .disturbances import (NO_DISTURBANCE, STILL_WATER, ConstantDisturbance, Current, OdometryNoise,
                           SinusoidDisturbance, stack_disturbances)
from .integrators import rk4_step
from .kernels.actuation import AllocParams, LagParams
from .kernels.loop import ActuationParams, ActuationState, PlantParams, PlantState
from .ops import ArrayOps, ScalarOps
from .fins import FinBank
from .thrusters import ThrusterBank


_PY, _NP = kernels.load("python"), kernels.load("numpy")


class PlantDiverged(ArithmeticError):
    """The integration gave a non-finite state; the plant's state is the last finite one."""


class Plant:
    """Steps a vehicle model with a wrench held over each step of length dt [s].

    tau and d are generalized FRD forces (X, Y, Z [N], K, M, N [N m]). A batch of vehicles
    (`Plant.stacked`) holds each state component as an array (N,).
    """
    xp = ScalarOps

    MAX_SUBSTEPS = 10_000

    def __init__(self, model, dt=0.1, x0=None, disturbance=NO_DISTURBANCE, current=None, noise=None, t0=0.0,
                 tau_max=None, thrusters=None, fins=None):
        """thrusters (and fins): the vehicle's Thruster (and Fin) lists for `step_thrust`
        (actuation: thrusters, thrusters_and_fins), else None."""
        self.model, self.dt = model, float(dt)
        self.bank = ThrusterBank(thrusters) if thrusters else None
        self.fin_bank = FinBank(fins) if fins else None
        self._delta = None      # the fins' mean angles over this step (None: no fins, or all at 0)
        self.tau_max = tuple(tau_max) if tau_max is not None else (math.inf,) * 6
        self.clipped = 0        # steps whose command was clipped to the actuator limits
        self.substeps = 0       # extra RK4 sub-steps taken for stability
        self.disturbance = disturbance
        self.current = current if current is not None else Current()
        self.noise = noise if noise is not None else OdometryNoise()
        self.t0, self.k, self.t = float(t0), 0, float(t0)
        self.x = x0 if x0 is not None else model.initial_state((0.0,) * 6, (0.0,) * 6)
        self._tau = (0.0,) * 6
        self._deriv = model.deriv
        # the 6-DOF model's step as one kernel call (kernels/loop.py's plant_advance, the mission loop's own),
        # numba where installed: its four RK4 stages in CPython were most of a REMUS step
        sc = getattr(model, "_sc", None) if hasattr(model, "step_params") else None
        self._advance = sc.plant_advance if sc is not None else None
        self._compiled = sc is not None and ".bound_numba" in sc.__name__
        self._advance_model = model       # a model put in its place later (a benchmark's) takes the objects' path

    @classmethod
    def stacked(cls, plants):
        """N plants (same model, dt and disturbance type) as one batch plant: each vehicle keeps
        its own state, disturbance parameters, current and noise streams. Paper model only."""
        p0 = plants[0]
        if any(p.model.name != "paper" or p.model.p != p0.model.p or p.dt != p0.dt or p.t != p0.t for p in plants):
            raise ValueError("a batch needs the paper model with the same vehicle, dt and start time for all")
        b = cls(p0.model, p0.dt, tuple(np.array(c, dtype=float) for c in zip(*(p.x for p in plants))),
                stack_disturbances([p.disturbance for p in plants]),
                Current.stacked([p.current for p in plants]), OdometryNoise.stacked([p.noise for p in plants]),
                p0.t0, p0.tau_max)
        b.xp = ArrayOps
        b._deriv = functools.partial(p0.model.deriv, xp=ArrayOps)
        return b

    @property
    def fresh(self):
        """Whether the plant is as made: no step taken, its fins' angles not set (Plant.actuation), its current's
        and its noise's generators not drawn from."""
        return self.k == 0 and self._delta is None and not self.current.drawn and not self.noise.drawn

    @property
    def state(self):
        """The plant's state as kernels/loop.py's PlantState (one vehicle): t0, step count k, t [s], x, the
        current's velocity [m/s, NED] and whether it is still water, the clipped steps and extra sub-steps.
        Set: the plant takes a PlantState as its own (what a compiled run leaves)."""
        vc = self.current.velocity
        return PlantState(self.t0, self.k, self.t, tuple(self.x), tuple(map(float, vc)), vc is STILL_WATER,
                          self.clipped, self.substeps)

    @state.setter
    def state(self, ps):
        self.t0, self.k, self.t = float(ps.t0), int(ps.k), float(ps.t)
        self.x = tuple(map(float, ps.x))
        self.current.velocity = STILL_WATER if ps.still else tuple(map(float, ps.vc))
        self.clipped, self.substeps = int(ps.clipped), int(ps.substeps)

    def kernel_params(self, compiled=False):
        """kernels/loop.py's PlantParams of this plant (one vehicle, a sinusoid or constant disturbance): dt, the
        model's coefficients (the 6-DOF model's with its step's; arrays for the numba binding, `compiled`), the
        wrench's limits (none behind thrusters: their own bound them, as in step_thrust), the disturbance's, the
        Gauss-Markov current's and the odometry noise's settings."""
        f = float
        cur, noise = self.current, self.noise
        p = self.model.coefficients
        if hasattr(self.model, "step_params"):     # the 6-DOF model: + the step (its tight stiffness bound), the fins
            p = self.model.step_params(self.dt, compiled=compiled)
        tau_max = (math.inf,) * 6 if self.bank is not None else tuple(map(f, self.tau_max))
        return PlantParams(f(self.dt), p, tau_max, self.disturbance.kernel_args(), cur.sigma > 0.0 and cur.mu > 0.0,
                           f(cur.mu), f(cur.sigma), tuple(map(f, cur.mean)), bool(noise.active),
                           tuple(map(f, noise._sd)))

    def actuation_params(self, alloc_params):
        """kernels/loop.py's ActuationParams of this plant's thruster (and fin) banks behind an allocation of the
        layout alloc_params (an Allocator's AllocParams, not redundant): the banks' LagParams and, per lifting
        half of the model, the fin it belongs to. Arrays contiguous floats, as numba compiles one signature."""
        c = lambda a: np.ascontiguousarray(a, dtype=float)        # noqa: E731
        ap = AllocParams(*(c(v) if isinstance(v, np.ndarray) else v for v in alloc_params))
        fins = self.fin_bank
        none = np.zeros(0)
        fin_lag = LagParams(*map(c, fins.params)) if fins is not None else LagParams(none, none, none, none, none)
        half_fin = np.array(self.model.surface_fins() if fins is not None else (), dtype=np.int64)
        return ActuationParams(True, ap, LagParams(*map(c, self.bank.params)), fin_lag, half_fin)

    @property
    def actuation(self):
        """The banks' state as kernels/loop.py's ActuationState (copies; saturated 0, the allocator's count): the
        thrusts [N], the fins' angles [rad] and their mean over the last step (zeros before one). Set: the banks
        take it as theirs, and the fins' mean is the one the next step's lift starts from."""
        k = len(self.fin_bank.delta) if self.fin_bank is not None else 0
        mean = np.zeros(k) if self._delta is None else np.array(self._delta, dtype=float)
        delta = self.fin_bank.delta.astype(float) if self.fin_bank is not None else np.zeros(0)
        return ActuationState(self.bank.f.astype(float), delta, mean, 0)

    @actuation.setter
    def actuation(self, ast):
        self.bank.f = np.array(ast.f, dtype=float)
        if self.fin_bank is not None:
            self.fin_bank.delta = np.array(ast.delta, dtype=float)
            self._delta = tuple(map(float, ast.delta_mean))

    @property
    def actuators(self):
        """Names of the commands `step_thrust` takes: the thrusters, then the fins."""
        return tuple(t.name for t in self.bank.thrusters) + (
            tuple(f.name for f in self.fin_bank.fins) if self.fin_bank else ())

    def step_thrust(self, cmd):
        """One step driven by actuator commands: thrust [N] per thruster, then (with fins) the angle
        [rad] per fin, in the vehicle file's order. The thrusters follow their commands
        (core/thrusters.py) and the vehicle integrates their mean wrench, which their own limits
        bound; the fins' servos follow theirs (core/fins.py) and their lift acts through the model
        at the mean angle. Returns the new true NavState."""
        cmd = tuple(float(a) for a in cmd)
        n = len(self.actuators) if self.bank else 0
        if self.bank is None or len(cmd) != n or not ScalarOps.all_finite(cmd):
            raise ValueError(f"actuator commands must be {n} finite numbers, got {cmd!r}")
        m = len(self.bank.thrusters)
        saved = self.bank.f.copy(), self.fin_bank.delta.copy() if self.fin_bank else None
        tau = tuple(float(a) for a in self.bank.step(cmd[:m], self.dt))
        if self.fin_bank:
            self._delta = tuple(float(a) for a in self.fin_bank.step(cmd[m:], self.dt))
        try:
            return self.step(tau, clip=False)
        except PlantDiverged:
            self.bank.f = saved[0]
            if self.fin_bank:
                self.fin_bank.delta = saved[1]
            raise

    def step(self, tau, clip=True):
        """Integrate from t to t + dt with tau held (clipped to the actuator limits unless clip is
        False); returns the new true NavState. Raises PlantDiverged, leaving the state as it was,
        if the result is not finite (which clipping and sub-steps prevent short of the Euler
        angles' singularity)."""
        tau = tuple(tau)
        xp = self.xp
        if len(tau) != 6 or not xp.all_finite(tau):
            raise ValueError(f"tau must be 6 finite numbers, got {tau!r}")
        lim = self.tau_max if clip else (math.inf,) * 6
        clipped = tuple([xp.clip(a, -m, m) for a, m in zip(tau, lim)])
        if xp is ScalarOps:
            beyond = clipped != tau
        else:   # a batch counts the steps in which any vehicle was clipped
            beyond = any(xp.any(a != b) for a, b in zip(clipped, tau))
        if beyond:
            self.clipped += 1
            tau = clipped
        self._tau = tau
        deriv, dist, vc = self._deriv, self.disturbance, self.current.velocity
        if (self._advance is not None and xp is ScalarOps and self.model is self._advance_model
                and type(dist) in (SinusoidDisturbance, ConstantDisturbance)):
            return self._step_kernel(tau, dist, vc)
        if self._delta is not None:
            deriv = functools.partial(deriv, delta=self._delta)
        constant = isinstance(dist, ConstantDisturbance)
        d0 = dist.value if constant else dist(self.t)
        n, n_each = self._substeps(tau, d0)
        if constant:   # the same d at every RK4 stage
            f = lambda t, x: deriv(t, x, tau, d0, vc)  # noqa: E731
        elif n == 1:   # RK4 samples t, t + dt/2 (twice) and t + dt: three evaluations, not four
            t0, th, t1 = self.t, self.t + 0.5 * self.dt, self.t + self.dt
            d_at = {t0: d0, th: dist(th), t1: dist(t1)}
            f = lambda t, x: deriv(t, x, tau, d_at[t], vc)  # noqa: E731
        else:
            f = lambda t, x: deriv(t, x, tau, dist(t), vc)  # noqa: E731
        x = self.x
        try:
            if n_each is None:     # one vehicle, or a batch that all takes the same n
                h = self.dt / n
                for i in range(n):
                    x = rk4_step(f, self.t + i * h, x, h)
            else:                  # a batch: vehicle j takes its own n_j sub-steps of dt / n_j
                h = self.dt / n_each
                for i in range(n):
                    xn = rk4_step(f, self.t + i * h, x, h)
                    x = tuple(np.where(i < n_each, a, b) for a, b in zip(xn, x))
        except (ValueError, OverflowError, ZeroDivisionError):   # math.cos(inf) and the like
            x = (math.nan,)
        return self._accept(x, tau, n - 1 if n_each is None else int(np.sum(n_each - 1)))

    def _accept(self, x, tau, extra_substeps):
        """The state x at t + dt made the plant's, or PlantDiverged (the state kept) if it is not finite."""
        if not self.xp.all_finite(x):     # x: a tuple of floats, or of arrays (N,) for a batch
            raise PlantDiverged(f"the {self.model.name} model's state is not finite after t = {self.t + self.dt:g} s "
                                f"(tau {tau}); the state is kept at t = {self.t:g} s")
        self.substeps += extra_substeps
        self.x = x
        self.current.advance(self.dt)
        self.k += 1
        self.t = self.t0 + self.k * self.dt  # from the step count: no drift over long runs
        return self.true_nav()

    def _step_kernel(self, tau, dist, vc):
        """`step` as one call of kernels/loop.py's plant_advance (the same equations, sub-steps and RK4)."""
        p = self.model.step_params(self.dt, self._delta, self._compiled)
        x0 = self.x if type(self.x) is tuple else tuple(map(float, self.x))
        try:
            x, n = self._advance(self.t, x0, self.dt, tau, dist.kernel_args(), tuple(vc), vc is STILL_WATER, p,
                                 self.MAX_SUBSTEPS)
        except (ValueError, OverflowError, ZeroDivisionError):   # math.cos(inf) and the like (CPython binding)
            x, n = (math.nan,), 1
        x = np.array(x) if isinstance(self.x, np.ndarray) else tuple(x)     # the state keeps the type it was given
        return self._accept(x, tau, int(n) - 1)

    def _substeps(self, tau, d):
        """(n, n_each): equal RK4 sub-steps for this step, none while dt lam <= 2.75 (RK4 is stable to 2.78 on the
        real axis, 2.83 on the imaginary, and lam is an upper bound), else h lam <= 2.5. A batch
        gives each vehicle its own count (n_each, an array; n its largest), so that a vehicle of a
        batch integrates exactly as it does alone."""
        stiffness = getattr(self.model, "stiffness", None)
        if stiffness is None:
            return 1, None
        force = tuple([abs(a) + abs(b) for a, b in zip(tau, d)])
        if self.xp is ScalarOps:
            lam = stiffness(self.x, self.current.velocity, force)
            if not lam * self.dt > 2.75:      # also when lam is NaN: the divergence check reports it
                return 1, None
            tight = getattr(self.model, "stiffness_tight", None)
            if tight is not None:
                lam = min(lam, tight(self.x, self.current.velocity, force))
                if not lam * self.dt > 2.75:
                    return 1, None
            return int(_PY.substeps_for(lam * self.dt, self.MAX_SUBSTEPS)), None
        lam = np.nan_to_num(stiffness(self.x, self.current.velocity, force) * self.dt)
        n_each = _NP.substeps_for(lam, self.MAX_SUBSTEPS)
        n = int(n_each.max())
        return (n, None) if n == 1 else (n, n_each)

    def true_nav(self):
        return self.model.nav(self.t, self.x)

    def measure(self):
        """The odometry that the plant reports: the true state plus sensor noise."""
        nav = self.model.nav(self.t, self.x)
        return self.noise.apply(nav) if self.noise.active else nav
