"""The paper's semi-decoupled model (eq. 8, Table 1; core/models/paper.py gives the derivation,
the current's terms and the frames) and its disturbances, on explicit state: the one source.

x = (x, y, z, psi, u, v, w, r) NED/FRD; tau, d: 6 generalized FRD forces; vc: the current in
NED [m/s]; still: no current (the relative-velocity terms are skipped, by identity);
p = (m_u, m_v, m_w, m_r, c_u, c_v, c_r, d_u, d_v, d_w, d_r) (vehicle.SemiDecoupled's order).
dist = (A, omega, phase, sinusoid): d(t) = A sin(omega t + phase) per DOF if sinusoid, else
d = A (a constant).
"""
from .prims import ceil_each, cos, exp, maximum, minimum, sin, sqrt, where, wrap_pi


def paper_rates(x, tau, d, vc, still, p):
    """The state derivative x' (eq. 1 and eq. 8)."""
    m_u, m_v, m_w, m_r, c_u, c_v, c_r, d_u, d_v, d_w, d_r = p
    psi, u, v, w, r = x[3], x[4], x[5], x[6], x[7]
    c, s = cos(psi), sin(psi)
    if still:
        return (u * c - v * s,
                u * s + v * c,
                w,
                r,
                (tau[0] + d[0] + c_u * v * r - d_u * u * abs(u)) / m_u,
                (tau[1] + d[1] - c_v * u * r - d_v * v * abs(v)) / m_v,
                (tau[2] + d[2] - d_w * w * abs(w)) / m_w,
                (tau[5] + d[5] - c_r * u * v - d_r * r * abs(r)) / m_r)
    uc = vc[0] * c + vc[1] * s            # nu_c = R^T V_c
    vcb = -vc[0] * s + vc[1] * c
    ur, vr, wr = u - uc, v - vcb, w - vc[2]
    return (u * c - v * s,
            u * s + v * c,
            w,
            r,
            (tau[0] + d[0] + c_u * vr * r - d_u * ur * abs(ur)) / m_u + r * vcb,
            (tau[1] + d[1] - c_v * ur * r - d_v * vr * abs(vr)) / m_v - r * uc,
            (tau[2] + d[2] - d_w * wr * abs(wr)) / m_w,
            (tau[5] + d[5] - c_r * ur * vr - d_r * r * abs(r)) / m_r)


def disturbance_at(dist, t):
    """d(t): the paper's sinusoids (section V), or a constant."""
    A, omega, phase, sinusoid = dist
    if sinusoid:
        s = sin(omega * t + phase)
        return (A[0] * s, A[1] * s, A[2] * s, A[3] * s, A[4] * s, A[5] * s)
    return A


def paper_deriv(t, x, args):
    """x' at t with the wrench held and the disturbance at t: args = (tau, dist, vc, still, p)."""
    tau, dist, vc, still, p = args
    return paper_rates(x, tau, disturbance_at(dist, t), vc, still, p)


def reach(speed, force, d_quad, d_lin):
    """The larger of |speed| and the terminal speed that a held |force| drives a DOF to against its
    drag: sqrt(|force| / d_quad), or |force| / d_lin without quadratic drag."""
    a = abs(speed)
    if d_quad > 0.0:
        t = sqrt(abs(force) / d_quad)     # not ** 0.5: numba's pow and CPython's differ in the last bit
    elif d_lin > 0.0:
        t = abs(force) / d_lin
    else:
        return a
    return maximum(a, t)


def paper_stiffness(x, vc, force, p):
    """A bound of the largest rate of the velocity dynamics over a step [1/s] (Gershgorin; see
    core/models/paper.py's stiffness): force = |tau| + |d| per DOF."""
    m_u, m_v, m_w, m_r, c_u, c_v, c_r, d_u, d_v, d_w, d_r = p
    u, v, w, r = x[4], x[5], x[6], x[7]
    c = abs(vc[0]) + abs(vc[1]) + abs(vc[2])
    au, av, ar = abs(u), abs(v), abs(r)
    return maximum(maximum(2.0 * d_u / m_u * (reach(u, force[0], d_u, 0.0) + c) + c_u / m_u * (ar + av + c) + c,
                           2.0 * d_v / m_v * (reach(v, force[1], d_v, 0.0) + c) + c_v / m_v * (ar + au + c) + c),
                   maximum(2.0 * d_w / m_w * (reach(w, force[2], d_w, 0.0) + c),
                           2.0 * d_r / m_r * reach(r, force[5], d_r, 0.0) + c_r / m_r * (au + av + 2.0 * c)))


def substeps_for(lam_dt, max_substeps):
    """RK4 sub-steps for a step whose stiffness bound times dt is lam_dt (core/plant.py): none
    while lam_dt <= 2.75 (RK4 is stable to 2.78 on the real axis, 2.83 on the imaginary), else
    equal sub-steps with h lam <= 2.5, at most max_substeps (a float count; NaN: 1)."""
    return where(lam_dt > 2.75, ceil_each(minimum(lam_dt / 2.5, max_substeps * 1.0)), 1.0)


def current_step(v, mean, mu, sigma, dt, on, n0, n1):
    """The horizontal Gauss-Markov current, discretised exactly (core/disturbances.py's
    Current): V_{k+1} - V_mean = e^{-mu dt} (V_k - V_mean) + sigma sqrt(1 - e^{-2 mu dt}) n_k,
    where `on`; the vertical component is held."""
    a = exp(-mu * dt)
    b = where(on, sigma * sqrt(1.0 - a * a), 0.0)
    return (mean[0] + a * (v[0] - mean[0]) + b * n0, mean[1] + a * (v[1] - mean[1]) + b * n1, mean[2])


def noisy_odometry(nav, sd, g):
    """The odometry 13-tuple with zero-mean Gaussian noise sd * g added to every field but t
    (core/disturbances.py's OdometryNoise), the heading wrapped."""
    return (nav[0], nav[1] + sd[0] * g[0], nav[2] + sd[1] * g[1], nav[3] + sd[2] * g[2],
            nav[4] + sd[3] * g[3], nav[5] + sd[4] * g[4], wrap_pi(nav[6] + sd[5] * g[5]),
            nav[7] + sd[6] * g[6], nav[8] + sd[7] * g[7], nav[9] + sd[8] * g[8],
            nav[10] + sd[9] * g[9], nav[11] + sd[10] * g[10], nav[12] + sd[11] * g[11])


def paper_surface_angles(p, half_fin, delta):
    """p itself: the paper model has no lifting surfaces (six.py's six_surface_angles)."""
    return p


def paper_odometry(t, x):
    """The odometry 13-tuple of the paper model's state (roll and pitch zero, heading wrapped)."""
    return (t, x[0], x[1], x[2], 0.0, 0.0, wrap_pi(x[3]), x[4], x[5], x[6], 0.0, 0.0, x[7])
