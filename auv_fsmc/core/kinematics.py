"""Rigid-body kinematics, eq. 1: eta_dot = J(eta) nu (Fossen 2011, sec. 2.2).

eta = [x, y, z, phi, theta, psi] (NED position, ZYX Euler angles),
nu = [u, v, w, p, q, r] (FRD body velocities).
"""
import math

import numpy as np


def skew(a):
    """S(a) with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def rotation_nb(phi, theta, psi):
    """R_b^n(Theta): body FRD -> world NED, zyx convention."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array([
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ])


def euler_rate_matrix(phi, theta):
    """T(Theta): Theta_dot = T [p, q, r]; singular at theta = +-pi/2."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


def jacobian(eta):
    """J(eta) = diag(R_b^n, T), eq. 1."""
    J = np.zeros((6, 6))
    J[:3, :3] = rotation_nb(eta[3], eta[4], eta[5])
    J[3:, 3:] = euler_rate_matrix(eta[3], eta[4])
    return J
