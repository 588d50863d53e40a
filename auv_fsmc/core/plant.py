"""The simulated vehicle: a model, its RK4 integration, disturbances and sensors."""
import math

from .disturbances import NO_DISTURBANCE, ConstantDisturbance, Current, OdometryNoise
from .integrators import rk4_step


class Plant:
    """Steps a vehicle model with a wrench held over each step of length dt [s].

    tau and d are generalized FRD forces (X, Y, Z [N], K, M, N [N m]).
    """

    def __init__(self, model, dt=0.1, x0=None, disturbance=NO_DISTURBANCE, current=None, noise=None, t0=0.0):
        self.model, self.dt = model, float(dt)
        self.disturbance = disturbance
        self.current = current if current is not None else Current()
        self.noise = noise if noise is not None else OdometryNoise()
        self.t0, self.k, self.t = float(t0), 0, float(t0)
        self.x = x0 if x0 is not None else model.initial_state((0.0,) * 6, (0.0,) * 6)
        self._tau = (0.0,) * 6

    def step(self, tau):
        """Integrate from t to t + dt with tau held; returns the new true NavState."""
        tau = tuple(tau)
        if len(tau) != 6 or not all(map(math.isfinite, tau)):
            raise ValueError(f"tau must be 6 finite numbers, got {tau!r}")
        self._tau = tau
        deriv, dist, vc = self.model.deriv, self.disturbance, self.current.velocity
        if isinstance(dist, ConstantDisturbance):   # the same d at every RK4 stage
            d = dist.value
            f = lambda t, x: deriv(t, x, tau, d, vc)  # noqa: E731
        else:
            f = lambda t, x: deriv(t, x, tau, dist(t), vc)  # noqa: E731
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
