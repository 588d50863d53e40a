"""The simulated vehicle: a model, its RK4 integration, disturbances and sensors."""
import functools

import numpy as np

from .disturbances import NO_DISTURBANCE, ConstantDisturbance, Current, OdometryNoise, stack_disturbances
from .integrators import rk4_step
from .ops import ArrayOps, ScalarOps


class Plant:
    """Steps a vehicle model with a wrench held over each step of length dt [s].

    tau and d are generalized FRD forces (X, Y, Z [N], K, M, N [N m]). A batch of vehicles
    (`Plant.stacked`) holds each state component as an array (N,).
    """
    xp = ScalarOps

    def __init__(self, model, dt=0.1, x0=None, disturbance=NO_DISTURBANCE, current=None, noise=None, t0=0.0):
        self.model, self.dt = model, float(dt)
        self.disturbance = disturbance
        self.current = current if current is not None else Current()
        self.noise = noise if noise is not None else OdometryNoise()
        self.t0, self.k, self.t = float(t0), 0, float(t0)
        self.x = x0 if x0 is not None else model.initial_state((0.0,) * 6, (0.0,) * 6)
        self._tau = (0.0,) * 6
        self._deriv = model.deriv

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
                p0.t0)
        b.xp = ArrayOps
        b._deriv = functools.partial(p0.model.deriv, xp=ArrayOps)
        return b

    def step(self, tau):
        """Integrate from t to t + dt with tau held; returns the new true NavState."""
        tau = tuple(tau)
        if len(tau) != 6 or not self.xp.all_finite(tau):
            raise ValueError(f"tau must be 6 finite numbers, got {tau!r}")
        self._tau = tau
        deriv, dist, vc = self._deriv, self.disturbance, self.current.velocity
        if isinstance(dist, ConstantDisturbance):   # the same d at every RK4 stage
            d = dist.value
            f = lambda t, x: deriv(t, x, tau, d, vc)  # noqa: E731
        else:   # RK4 samples t, t + dt/2 (twice) and t + dt: three evaluations, not four
            t0, th, t1 = self.t, self.t + 0.5 * self.dt, self.t + self.dt
            d_at = {t0: dist(t0), th: dist(th), t1: dist(t1)}
            f = lambda t, x: deriv(t, x, tau, d_at[t], vc)  # noqa: E731
        self.x = rk4_step(f, self.t, self.x, self.dt)
        self.current.advance(self.dt)
        self.k += 1
        self.t = self.t0 + self.k * self.dt  # from the step count: no drift over long runs
        return self.true_nav()

    def true_nav(self):
        return self.model.nav(self.t, self.x)

    def measure(self):
        """The odometry that the plant reports: the true state plus sensor noise."""
        nav = self.model.nav(self.t, self.x)
        return self.noise.apply(nav) if self.noise.active else nav
