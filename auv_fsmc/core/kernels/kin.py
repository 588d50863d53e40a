"""Eq. 1 and eq. 3 as the controller needs them, on explicit values: the one source
(core/nav.py's NavState rates and core/kinematics.py's body_wrench_from_eta call these).
`level`: roll and pitch exactly zero, where both simplify bit for bit."""
from .prims import cos, sin, tan


def z_rate(level, phi, theta, u, v, w):
    """Depth rate [m/s, down] (eq. 1, third row of R_b^n nu)."""
    if level:
        return w
    cf, sf, ct, st = cos(phi), sin(phi), cos(theta), sin(theta)
    return -st * u + ct * sf * v + ct * cf * w


def psi_rate(level, phi, theta, q, r):
    """Yaw rate [rad/s] (eq. 1, third row of T(Theta) omega)."""
    if level:
        return r
    cf, sf, ct = cos(phi), sin(phi), cos(theta)
    return (sf * q + cf * r) / ct


def phi_rate(level, phi, theta, p, q, r):
    """Roll rate [rad/s] (eq. 1, first row of T(Theta) omega)."""
    if level:
        return p
    sf, cf, tt = sin(phi), cos(phi), tan(theta)
    return p + sf * tt * q + cf * tt * r


def theta_rate(level, phi, q, r):
    """Pitch rate [rad/s] (eq. 1, second row of T(Theta) omega)."""
    if level:
        return q
    return cos(phi) * q - sin(phi) * r


def body_wrench(level, phi, theta, X, F_z, M_psi, M_phi, M_theta):
    """Eq. 3: tau = [X, 0, 0, 0, 0, 0] + J(eta)^T [0, 0, F_z, M_phi, M_theta, M_psi]
    (core/kinematics.py)."""
    if level:
        return (X, 0.0, F_z, M_phi, M_theta, M_psi)
    cf, sf, ct, st = cos(phi), sin(phi), cos(theta), sin(theta)
    tt = st / ct
    return (X - st * F_z, ct * sf * F_z, ct * cf * F_z, M_phi + 0.0 * F_z,
            sf * tt * M_phi + cf * M_theta + sf / ct * M_psi, cf * tt * M_phi - sf * M_theta + cf / ct * M_psi)
