"""The paper's semi-decoupled model (eq. 8, Table 1; core/models/paper.py gives the derivation,
the current's terms and the frames) and its disturbances, on explicit state: the one source.

x = (x, y, z, psi, u, v, w, r) NED/FRD; tau, d: 6 generalized FRD forces; vc: the current in
NED [m/s]; still: no current (the relative-velocity terms are skipped, by identity);
p = (m_u, m_v, m_w, m_r, c_u, c_v, c_r, d_u, d_v, d_w, d_r) (vehicle.SemiDecoupled's order).
dist = (A, omega, phase, sinusoid): d(t) = A sin(omega t + phase) per DOF if sinusoid, else
d = A (a constant).
"""
from .prims import cos, maximum, sin, sqrt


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


def paper_rk4(t, x, h, tau, dist, vc, still, p):
    """One RK4 step of the model from t to t + h (kernels/integrate.py, with deriv = paper_deriv)."""
    return rk4(t, x, h, (tau, dist, vc, still, p))  # noqa: F821  (the binding's)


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
