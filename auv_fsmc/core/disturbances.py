"""Environmental disturbances: the paper's sinusoids, ocean current, odometry noise.

All random processes take a numpy Generator so that a seed reproduces a run exactly.
"""
import math
from dataclasses import dataclass

import numpy as np

from . import kernels
from .nav import NavState
from .ops import ArrayOps, ScalarOps, stack

# Section V: d_u = 3 sin(0.1 t - pi/4) N, d_w = 10 sin(...) N, d_r = 0.2 sin(...) N m.
PAPER_AMPLITUDE = (3.0, 0.0, 10.0, 0.0, 0.0, 0.2)
PAPER_OMEGA = 0.1
PAPER_PHASE = -math.pi / 4.0
STILL_WATER = (0.0, 0.0, 0.0)
_PY, _NP = kernels.load("python"), kernels.load("numpy")   # no current; the models skip the relative-velocity terms for it (by identity)


@dataclass(frozen=True)
class SinusoidDisturbance:
    """d(t) = A sin(omega t + phase), per generalized FRD DOF (X, Y, Z, K, M, N)."""
    amplitude: tuple = PAPER_AMPLITUDE
    omega: float = PAPER_OMEGA
    phase: float = PAPER_PHASE

    def __call__(self, t):
        arg = self.omega * t + self.phase
        s = math.sin(arg) if isinstance(arg, float) else np.sin(arg)   # one vehicle, or a batch
        return tuple([a * s for a in self.amplitude])

    def kernel_args(self):
        """kernels/paper.py's disturbance_at parameters (A, omega, phase, sinusoid)."""
        return tuple(map(float, self.amplitude)), float(self.omega), float(self.phase), True


@dataclass(frozen=True)
class ConstantDisturbance:
    """d = const; a test device for the adaptation."""
    value: tuple = (0.0,) * 6

    def __call__(self, t):
        return self.value

    def kernel_args(self):
        """kernels/paper.py's disturbance_at parameters (A, omega, phase, sinusoid)."""
        return tuple(map(float, self.value)), 0.0, 0.0, False


NO_DISTURBANCE = ConstantDisturbance()


class _NormalStream:
    """Standard normal rows of width `width`, drawn from `rng` in blocks (one numpy call per
    block instead of per step; the same numbers in the same order)."""

    def __init__(self, rng, width, block=512):
        self.rng, self.width, self.block = rng, width, block
        self._rows, self._i = [], 0

    def next(self):
        if self._i >= len(self._rows):
            self._rows = self.rng.standard_normal((self.block, self.width)).tolist()
            self._i = 0
        row = self._rows[self._i]
        self._i += 1
        return row

    @property
    def drawn(self):
        """Whether a row has been drawn from the generator yet (False: it is where it was given)."""
        return bool(self._rows)


class _BatchNormalStream:
    """The rows of many _NormalStreams at once, as `width` arrays (N,): each vehicle's numbers
    are the ones its own stream would give, in the same order (a Generator's normals do not
    depend on how the draws are chunked). Blocks of 32 rows keep the transposition in cache."""

    def __init__(self, streams, block=32):
        self.rngs, self.width, self.block = [s.rng for s in streams], streams[0].width, block
        self._draw = np.empty((len(self.rngs), self.block, self.width))     # reused: no page faults
        self._rows, self._i = np.empty((self.block, self.width, len(self.rngs))), self.block
        self.drawn = False      # whether a block has been drawn from the generators yet

    def next(self):
        if self._i >= self.block:
            self.drawn = True
            for j, r in enumerate(self.rngs):
                r.standard_normal(out=self._draw[j])
            np.copyto(self._rows, self._draw.transpose(1, 2, 0))   # vehicle index fastest
            self._i = 0
        row = self._rows[self._i]
        self._i += 1
        return row


def stack_disturbances(ds):
    """The disturbances of N vehicles as one whose amplitudes and phases are arrays (N,)."""
    kind = type(ds[0])
    if any(type(d) is not kind for d in ds):
        raise ValueError("a batch needs one disturbance type for all vehicles")
    if kind is ConstantDisturbance:
        return ConstantDisturbance(tuple(stack(c) for c in zip(*(d.value for d in ds))))
    return SinusoidDisturbance(tuple(stack(c) for c in zip(*(d.amplitude for d in ds))),
                               stack([d.omega for d in ds]), stack([d.phase for d in ds]))


class Current:
    """Water current in NED [m/s], held over each plant step.

    Constant (sigma = 0), or first-order Gauss-Markov about a mean in each horizontal
    axis: V' = -mu (V - V_mean) + w, discretised exactly:
    V_{k+1} - V_mean = e^{-mu dt} (V_k - V_mean) + sigma sqrt(1 - e^{-2 mu dt}) n_k,
    so sigma is the stationary standard deviation.
    """

    def __init__(self, mean_ned=(0.0, 0.0, 0.0), mu=0.0, sigma=0.0, rng=None):
        self.mean = tuple(float(v) for v in mean_ned)
        self.mu, self.sigma = float(mu), float(sigma)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.velocity = STILL_WATER if self.mean == STILL_WATER else self.mean
        self._normals = _NormalStream(self.rng, 2)
        self.xp = ScalarOps

    @classmethod
    def stacked(cls, currents):
        """The currents of N vehicles as one, with arrays (N,); each keeps its own random stream."""
        c = cls.__new__(cls)
        c.mean = tuple(stack(col) for col in zip(*(x.mean for x in currents)))
        c.velocity = tuple(stack(col) for col in zip(*(x.velocity for x in currents)))
        if all(isinstance(v, float) and v == 0.0 for v in c.velocity):
            c.velocity = STILL_WATER
        c.mu, c.sigma = (np.array([getattr(x, f) for x in currents]) for f in ("mu", "sigma"))
        c.rng, c.xp = None, ArrayOps
        c._normals = _BatchNormalStream([x._normals for x in currents])
        return c

    def advance(self, dt):
        """One step dt [s] (kernels/paper.py's current_step)."""
        on = (self.sigma > 0.0) & (self.mu > 0.0)
        if not self.xp.any(on):
            return
        n0, n1 = self._normals.next()
        K = _PY if self.xp is ScalarOps else _NP
        self.velocity = K.current_step(self.velocity, self.mean, self.mu, self.sigma, dt, on, n0, n1)

    @property
    def drawn(self):
        """Whether the Gauss-Markov process has drawn from its generator yet."""
        return self._normals.drawn


@dataclass
class OdometryNoise:
    """Zero-mean Gaussian noise added to the reported state (not to the true one)."""
    position: float = 0.0   # m, per axis
    angle: float = 0.0      # rad
    velocity: float = 0.0   # m/s, per axis
    rate: float = 0.0       # rad/s
    rng: np.random.Generator | None = None

    def __post_init__(self):
        if self.rng is None:
            self.rng = np.random.default_rng(0)
        self._sd = [self.position] * 3 + [self.angle] * 3 + [self.velocity] * 3 + [self.rate] * 3
        self._normals = _NormalStream(self.rng, 12)
        self.active = any(bool(np.any(s > 0.0)) for s in (self.position, self.angle, self.velocity, self.rate))

    @classmethod
    def stacked(cls, noises):
        """The noise of N vehicles as one, with arrays (N,); each keeps its own random stream."""
        n = cls(*(np.array([getattr(x, f) for x in noises], dtype=float)
                  for f in ("position", "angle", "velocity", "rate")))
        n._normals = _BatchNormalStream([x._normals for x in noises])
        return n

    def apply(self, nav):
        """nav with this step's noise (kernels/paper.py's noisy_odometry)."""
        if not self.active:
            return nav
        K = _PY if isinstance(nav.x, float) else _NP
        return NavState(*K.noisy_odometry(nav, self._sd, self._normals.next()))

    @property
    def drawn(self):
        """Whether the noise has drawn from its generator yet."""
        return self._normals.drawn
