"""The adaptive fuzzy disturbance estimate of section IV.2 (eq. 15-18).

Five Gaussian sets on the sliding variable s, w_r(s) = exp(-(s - c_r)^2 / (2 sigma^2)),
centres [-1, -0.52, 0, 0.52, 1], deviation sigma = pi/12. The normalised basis
eps_r = w_r / sum(w) (eq. 17) is computed as a softmax of the exponents, so an input far
outside [-1, 1] (where every w_r underflows to 0 and the plain quotient is 0/0) still gives
a valid basis: the outermost set takes the weight 1.
"""
import math

from . import kernels
from .ops import ScalarOps

PAPER_CENTRES = (-1.0, -0.52, 0.0, 0.52, 1.0)
PAPER_SIGMA = math.pi / 12.0


def exponent_lines(centres=PAPER_CENTRES, sigma=PAPER_SIGMA):
    """Per set r, (q_r, l_r) with ln w_r(s) = q_r + l_r s + k s^2, k = -1/(2 sigma^2). The common
    k s^2 cancels in the normalisation of eq. 17, so eps is a softmax of q_r + l_r s."""
    k = -0.5 / (sigma * sigma)
    return tuple((k * c * c, -2.0 * k * c) for c in centres)


def shift_free_band(lines):
    """|s| below which every exponent q_r + l_r s lies within +-700, so exp neither overflows
    nor underflows and the softmax needs no shift by its maximum."""
    return min((700.0 - abs(q)) / max(abs(l), 1e-300) for q, l in lines)


def basis(s, centres=PAPER_CENTRES, sigma=PAPER_SIGMA, xp=ScalarOps, lines=None, band=None):
    """eps(s), eq. 16-17: normalised Gaussian memberships (they sum to 1), one component per set.
    s: a float, or an array of many vehicles (then xp = ArrayOps and each component is an array).
    The equation is kernels/law.py's basis_into."""
    lines = lines or exponent_lines(centres, sigma)
    band = shift_free_band(lines) if band is None else band
    K = kernels.load("python" if xp is ScalarOps else "numpy")
    return list(K.basis_into(s, [q for q, _ in lines], [l for _, l in lines], band, K.rows(len(lines), s)))


class FuzzyEstimator:
    """d_hat = B^T eps(s) (eq. 17), B adapted by eq. 18 made robust: e-modification (Narendra &
    Annaswamy 1987) and projection onto the disturbance bound the gains are designed for,

        B_r' = -theta (s eps_r(s) + sigma_e |s| B_r / d_max),   |B_r| <= d_max,

    so |d_hat| <= d_max always (the eps_r sum to 1). The sign follows from
    V = m s^2 / 2 + B~^T B~ / (2 theta) (eq. 20) for the closed loop m s' = d_hat - d_p - k tanh(s/phi),
    with d_p the disturbance on the left-hand side of eq. 8 (the paper's convention): d_hat tends to
    d_p, i.e. to minus the disturbance force acting on the vehicle, and the control law adds it.
    The leakage sigma_e |s| B / d_max vanishes with s, so a constant disturbance is still rejected
    exactly (s -> 0), while a large |s| (a reaching transient) leaks the weights instead of
    integrating the transient into them. The Lyapunov argument and the bound it gives are in
    docs/control.md.
    B holds one component per set: floats for one vehicle, arrays (N,) for a batch.
    """

    def __init__(self, centres=PAPER_CENTRES, sigma=PAPER_SIGMA, B0=None, xp=ScalarOps, binding=None):
        """binding: the kernels' binding (core/kernels): python for one vehicle unless given, numpy for a batch."""
        self.centres, self.sigma, self.xp = tuple(centres), float(sigma), xp
        self.kernels = kernels.load(binding or ("python" if xp is ScalarOps else "numpy"))
        lines = exponent_lines(self.centres, self.sigma)
        self.q, self.l = tuple(q for q, _ in lines), tuple(l for _, l in lines)
        self.band = shift_free_band(lines)
        self.B = kernels.container(self.kernels, B0 if B0 is not None else [0.0] * len(self.centres))

    def basis(self, s):
        K = self.kernels
        return K.basis_into(s, self.q, self.l, self.band, K.rows(len(self.q), s))

    def estimate(self, eps):
        return self.kernels.estimate(self.B, eps)

    def update(self, s, prev, theta, dt, d_max, leakage, active=True):
        """First adapt B over the last period from `prev` = (s_prev, eps_prev) where `active`
        (unless prev is None), then return (d_hat, eps) at the new s (eq. 16-17)."""
        if prev is not None:
            self.adapt(prev[0], prev[1], theta, dt, d_max, leakage, active)
        eps = self.basis(s)
        return self.estimate(eps), eps

    def adapt(self, s, eps, theta, dt, d_max, leakage=0.0, active=True):
        """One explicit-Euler step of the law above, with projection onto |B_r| <= d_max; frozen
        where `active` is false (a bool, or a mask over the batch)."""
        K = self.kernels
        self.B = K.adapt_into(self.B, s, eps, theta, dt, d_max, leakage, active, K.rows(len(self.B), s))
