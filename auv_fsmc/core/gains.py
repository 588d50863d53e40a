"""Gains from the closed loop (docs/control.md, "Gains").

Per DOF, with the controller's model exact and tanh(s/phi) ~ s/phi in the boundary layer, the
law of eq. 13 leaves

    m s' = e - (k / phi) s,         e = d_hat - d_p (the estimation error; eq. 8's convention)
    e'   = -theta S s,              S = sum_r eps_r(0)^2 (eq. 18 at s = 0, a constant d_p)

(the e-modification's leakage sigma_e |s| B / d_max is second order at B = 0, where the loop is
linearised), and for depth and heading x~' = s - lam x~ (eq. 9). The closed-loop poles are the
roots of p^2 + a p + w^2 with a = k / (m phi), w^2 = theta S / m, and -lam. The design places the
(s, e) pair at natural frequency omega_n and damping zeta:

    phi = k / (2 zeta omega_n m_hat),   theta = m_hat omega_n^2 / S

(k is chosen first, above the disturbance bound). With a mismatched inertia m = m_hat / r the
damping becomes zeta sqrt(r). Without adaptation (smc_sign, smc_tanh) the (s) loop has the single
pole -a. Every function takes floats; `poles` returns complex numbers, sorted by real part.
"""
import cmath
import math

from .fuzzy import PAPER_CENTRES, PAPER_SIGMA, basis


def sum_eps0_sq(centres=PAPER_CENTRES, sigma=PAPER_SIGMA):
    """S = sum_r eps_r(0)^2 of the fuzzy sets."""
    return sum(e * e for e in basis(0.0, centres, sigma))


def design(m_hat, k, omega_n, zeta, S):
    """(phi, theta) that put the (s, e) poles at omega_n [rad/s] with damping zeta."""
    return k / (2.0 * zeta * omega_n * m_hat), m_hat * omega_n ** 2 / S


def phi_for_damping(m_hat, k, theta, zeta, S):
    """phi that gives the (s, e) pair damping zeta at the natural frequency theta sets."""
    return k / (2.0 * zeta * math.sqrt(theta * S / m_hat) * m_hat)


def poles(m, k, phi, theta, S, lam=None, adaptive=True):
    """The closed-loop poles [1/s] of one DOF for the true inertia m (see the module docstring)."""
    a = k / (m * phi)
    out = []
    if adaptive:
        w2 = theta * S / m
        disc = cmath.sqrt(a * a / 4.0 - w2)
        out += [-a / 2.0 + disc, -a / 2.0 - disc]
    else:
        out.append(complex(-a, 0.0))
    if lam is not None:
        out.append(complex(-lam, 0.0))
    return sorted(out, key=lambda p: (p.real, p.imag))


def pid_gains(k, phi, lam, first_order=False):
    """(K_p, K_i, K_d) of the pid mode: smc_tanh's boundary-layer slope k/phi on the integral
    surface s_I = x~' + 2 lam x~ + lam^2 int x~ (first order, surge: x~ + lam int x~)."""
    g = k / phi
    return (g, g * lam, 0.0) if first_order else (2.0 * lam * g, lam * lam * g, g)


def pid_poles(m, k, phi, lam, first_order=False):
    """Closed-loop poles of the pid mode with the exact model: the roots of
    m p^3 + (k/phi)(p + lam)^2 (surge: m p^2 + (k/phi)(p + lam)), sorted by real part."""
    import numpy as np
    g = k / phi
    coeffs = [m, g, g * lam] if first_order else [m, g, 2.0 * g * lam, g * lam * lam]
    return sorted((complex(p) for p in np.roots(coeffs)), key=lambda p: (p.real, p.imag))


def damping(p):
    """zeta of a pole (1 for a real one)."""
    return 1.0 if p.imag == 0.0 else -p.real / abs(p)


def natural_frequency(p):
    return abs(p)


def chatter_index(m, k, phi, dt):
    """k dt / (m phi): below 2 the held tanh law does not chatter (the discrete loop's gain)."""
    return k * dt / (m * phi)


def describe(p):
    """A pole as text: '-1.28 +- 0.79j (zeta 0.85)' or '-0.50'."""
    if abs(p.imag) < 1e-12:
        return f"{p.real:.3g}"
    return f"{p.real:.3g} ± {abs(p.imag):.3g}j (ζ {damping(p):.2f})"


