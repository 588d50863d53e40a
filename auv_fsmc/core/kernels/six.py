"""The vectorial 6-DOF model of eq. 1-2 (Fossen 2011; core/models/fossen6dof.py gives the
derivation, the frames and the current's terms) on explicit state, with the lifting surfaces'
wrench (core/fins.py gives their equations; six_lift): the one source of its per-step equations.

x = (x, y, z, phi, theta, psi, u, v, w, p, q, r) NED/FRD. p = (M_RB, M_A, M^-1 as 6x6 rows,
D_lin, D_quad, (W, B, x_g, y_g, z_g, x_b, y_b, z_b), the diagonal of M, the restoring
frequency of roll and pitch, the surfaces' rate per m/s (0 without surfaces), G, L J J^T, and for a step:
dt, the lifting surfaces' rows (core/fins.py's surface_table), their angles, whether there are any
(NO_SURFACES: none); Fossen6DOFModel.step_params builds it).
"""
from .paper import disturbance_at, reach
from .prims import copysign, cos, matrix6, maximum, minimum, rows, sin, wrap_pi

NO_SURFACES = (((0.0,) * 8,), (0.0,), False)     # p[12:15] of a hull without lifting surfaces


def cross3(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def matvec6(M, x):
    """M x for a 6x6 M (rows) and a 6-vector."""
    return (M[0][0] * x[0] + M[0][1] * x[1] + M[0][2] * x[2] + M[0][3] * x[3] + M[0][4] * x[4] + M[0][5] * x[5],
            M[1][0] * x[0] + M[1][1] * x[1] + M[1][2] * x[2] + M[1][3] * x[3] + M[1][4] * x[4] + M[1][5] * x[5],
            M[2][0] * x[0] + M[2][1] * x[1] + M[2][2] * x[2] + M[2][3] * x[3] + M[2][4] * x[4] + M[2][5] * x[5],
            M[3][0] * x[0] + M[3][1] * x[1] + M[3][2] * x[2] + M[3][3] * x[3] + M[3][4] * x[4] + M[3][5] * x[5],
            M[4][0] * x[0] + M[4][1] * x[1] + M[4][2] * x[2] + M[4][3] * x[3] + M[4][4] * x[4] + M[4][5] * x[5],
            M[5][0] * x[0] + M[5][1] * x[1] + M[5][2] * x[2] + M[5][3] * x[3] + M[5][4] * x[4] + M[5][5] * x[5])


def coriolis(M, nu):
    """C(nu) nu for the m2c parametrisation of M: [-a x nu2; -a x nu1 - b x nu2], [a; b] = M nu."""
    ab = matvec6(M, nu)
    a, b = (ab[0], ab[1], ab[2]), (ab[3], ab[4], ab[5])
    n1, n2 = (nu[0], nu[1], nu[2]), (nu[3], nu[4], nu[5])
    c1 = cross3(n2, a)                      # -a x nu2
    c2a, c2b = cross3(n1, a), cross3(n2, b)  # -a x nu1, -b x nu2
    return (c1[0], c1[1], c1[2], c2a[0] + c2b[0], c2a[1] + c2b[1], c2a[2] + c2b[2])


def six_rhs(x, tau, d, vc, p):
    """(eta' (eq. 1), the right-hand side of eq. 2 without the surfaces, nu_r)."""
    MRB, MA, Dl, Dq, gW = p[0], p[1], p[3], p[4], p[5]
    phi, th, psi, u, v, w, pr, q, r = x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11]
    cf, sf, ct, st, cp, sp = cos(phi), sin(phi), cos(th), sin(th), cos(psi), sin(psi)
    R00, R01, R02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    R10, R11, R12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    R20, R21, R22 = -st, ct * sf, ct * cf
    tt = st / ct
    eta_dot = (R00 * u + R01 * v + R02 * w,
               R10 * u + R11 * v + R12 * w,
               R20 * u + R21 * v + R22 * w,
               pr + sf * tt * q + cf * tt * r,
               cf * q - sf * r,
               (sf * q + cf * r) / ct)
    nu = (u, v, w, pr, q, r)
    vn, ve, vd = vc[0], vc[1], vc[2]
    if vn != 0.0 or ve != 0.0 or vd != 0.0:   # nu_c = R^T V_c; nu_c' = -omega x nu_c (current constant in NED)
        uc = R00 * vn + R10 * ve + R20 * vd
        vcb = R01 * vn + R11 * ve + R21 * vd
        wc = R02 * vn + R12 * ve + R22 * vd
        nur = (u - uc, v - vcb, w - wc, pr, q, r)
        ncd = cross3((pr, q, r), (uc, vcb, wc))
        MA_ncd = matvec6(MA, (-ncd[0], -ncd[1], -ncd[2], 0.0, 0.0, 0.0))
    else:
        nur, MA_ncd = nu, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    c_rb = coriolis(MRB, nu)
    c_a = coriolis(MA, nur)
    W, B, xg, yg, zg, xb, yb, zb = gW
    g = ((W - B) * st, -(W - B) * ct * sf, -(W - B) * ct * cf,
         -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,
         (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cf,
         -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st)
    rhs = (tau[0] + d[0] + MA_ncd[0] - c_rb[0] - c_a[0] - (Dl[0] + Dq[0] * abs(nur[0])) * nur[0] - g[0],
           tau[1] + d[1] + MA_ncd[1] - c_rb[1] - c_a[1] - (Dl[1] + Dq[1] * abs(nur[1])) * nur[1] - g[1],
           tau[2] + d[2] + MA_ncd[2] - c_rb[2] - c_a[2] - (Dl[2] + Dq[2] * abs(nur[2])) * nur[2] - g[2],
           tau[3] + d[3] + MA_ncd[3] - c_rb[3] - c_a[3] - (Dl[3] + Dq[3] * abs(nur[3])) * nur[3] - g[3],
           tau[4] + d[4] + MA_ncd[4] - c_rb[4] - c_a[4] - (Dl[4] + Dq[4] * abs(nur[4])) * nur[4] - g[4],
           tau[5] + d[5] + MA_ncd[5] - c_rb[5] - c_a[5] - (Dl[5] + Dq[5] * abs(nur[5])) * nur[5] - g[5])
    return eta_dot, rhs, nur


def six_rates(x, tau, d, vc, p):
    """x' of eq. 1-2 without lifting surfaces."""
    eta_dot, rhs, _ = six_rhs(x, tau, d, vc, p)
    nd = matvec6(p[2], rhs)
    return (eta_dot[0], eta_dot[1], eta_dot[2], eta_dot[3], eta_dot[4], eta_dot[5],
            nd[0], nd[1], nd[2], nd[3], nd[4], nd[5])


def six_lift(table, nur, delta):
    """The generalized FRD wrench (6) of the lifting surfaces (core/fins.py: F = L |u_s| (u_s delta - n . v_s) n
    at r, v_s = nu_r + omega x r, moment r x F) with rows `table` (x, y, z, nx, ny, nz, L, k; k = 0 where the
    flow is the CB's) at the relative velocity nur with deflections `delta` (one per row, 0 for the hull)."""
    u, v, w, p, q, r = nur[0], nur[1], nur[2], nur[3], nur[4], nur[5]
    X = Y = Z = K = M = N = 0.0
    for i in range(len(table)):
        row = table[i]
        x, y, z, nx, ny, nz, L, k = row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7]
        d = delta[i]
        us = u + k * (q * z - r * y)
        vs = v + k * (r * x - p * z)
        ws = w + k * (p * y - q * x)
        F = L * abs(us) * (us * d - (nx * us + ny * vs + nz * ws))
        fx, fy, fz = F * nx, F * ny, F * nz
        X += fx
        Y += fy
        Z += fz
        K += y * fz - z * fy
        M += z * fx - x * fz
        N += x * fy - y * fx
    return X, Y, Z, K, M, N


def six_surface_rates(x, tau, d, vc, p, table, delta):
    """x' of eq. 1-2 with the lifting surfaces' wrench (six_lift) added to the right-hand side."""
    eta_dot, rhs, nur = six_rhs(x, tau, d, vc, p)
    lift = six_lift(table, nur, delta)
    nd = matvec6(p[2], (rhs[0] + lift[0], rhs[1] + lift[1], rhs[2] + lift[2], rhs[3] + lift[3], rhs[4] + lift[4],
                        rhs[5] + lift[5]))
    return (eta_dot[0], eta_dot[1], eta_dot[2], eta_dot[3], eta_dot[4], eta_dot[5],
            nd[0], nd[1], nd[2], nd[3], nd[4], nd[5])


def six_deriv(t, x, args):
    """x' at t with the wrench held and the disturbance at t: args = (tau, dist, vc, still, p); with the
    lifting surfaces of p[12:15] where p[14]."""
    tau, dist, vc, still, p = args
    if p[14]:
        return six_surface_rates(x, tau, disturbance_at(dist, t), vc, p, p[12], p[13])
    return six_rates(x, tau, disturbance_at(dist, t), vc, p)


def six_surface_angles(p, half_fin, delta):
    """p with the lifting halves' deflections of this step (p[13]): half i takes the fin angle delta[half_fin[i]]
    [rad], the hull's halves (half_fin -1) none (core/models/fossen6dof.py's surface_angles)."""
    angles = rows(half_fin.shape[0], 0.0)
    for i in range(half_fin.shape[0]):
        if half_fin[i] >= 0:
            angles[i] = float(delta[half_fin[i]])     # a float, not numpy's scalar (CPython)
    return (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], angles, p[14])


def six_odometry(t, x):
    """The odometry 13-tuple of the 6-DOF state (heading wrapped)."""
    return (t, x[0], x[1], x[2], x[3], x[4], wrap_pi(x[5]), x[6], x[7], x[8], x[9], x[10], x[11])


def six_stiffness(x, vc, force, p):
    """The cheap bound of the dynamics' largest rate [1/s] (core/models/fossen6dof.py's
    stiffness): per DOF the damping's rate at the larger of the speed now and the terminal speed
    the held force drives it to, plus the Coriolis couplings, the restoring frequency and the
    surfaces' rate."""
    Dl, Dq, Md, w_restoring, lift_rate = p[3], p[4], p[6], p[7], p[8]
    c = abs(vc[0]) + abs(vc[1]) + abs(vc[2])
    n0, n1, n2 = reach(x[6], force[0], Dq[0], Dl[0]), reach(x[7], force[1], Dq[1], Dl[1]), \
        reach(x[8], force[2], Dq[2], Dl[2])
    n3, n4, n5 = reach(x[9], force[3], Dq[3], Dl[3]), reach(x[10], force[4], Dq[4], Dl[4]), \
        reach(x[11], force[5], Dq[5], Dl[5])
    S = (0 + Md[0] * abs(x[6]) + Md[1] * abs(x[7]) + Md[2] * abs(x[8]) + Md[3] * abs(x[9]) + Md[4] * abs(x[10])
         + Md[5] * abs(x[11])) + c * (Md[0] + Md[1] + Md[2])
    rows = maximum(maximum(maximum((Dl[0] + 2.0 * Dq[0] * (n0 + c) + S) / Md[0],
                                   (Dl[1] + 2.0 * Dq[1] * (n1 + c) + S) / Md[1]),
                           maximum((Dl[2] + 2.0 * Dq[2] * (n2 + c) + S) / Md[2],
                                   (Dl[3] + 2.0 * Dq[3] * (n3 + 0.0) + S) / Md[3])),
                   maximum((Dl[4] + 2.0 * Dq[4] * (n4 + 0.0) + S) / Md[4],
                           (Dl[5] + 2.0 * Dq[5] * (n5 + 0.0) + S) / Md[5]))
    return rows + w_restoring + lift_rate * (maximum(maximum(abs(n0), abs(n1)), abs(n2)) + c)


def six_stiffness_tight(x, vc, force, p):
    """A tighter bound, for when six_stiffness asks for sub-steps (core/models/fossen6dof.py's
    stiffness_tight): |M^-1 (dC(nu)nu/dnu + D(nu) + lift)|_inf at the speeds of six_stiffness, the
    Coriolis Jacobian sum_k nu_k G_k exact (C(nu)nu is quadratic), plus the restoring frequency.
    p[9] = G (6x6x6), p[10] = the surfaces' sum L J J^T (6x6)."""
    Minv, Dl, Dq, w_restoring, G, JJ = p[2], p[3], p[4], p[7], p[9], p[10]
    c = abs(vc[0]) + abs(vc[1]) + abs(vc[2])
    nu = (copysign(reach(x[6], force[0], Dq[0], Dl[0]), x[6]), copysign(reach(x[7], force[1], Dq[1], Dl[1]), x[7]),
          copysign(reach(x[8], force[2], Dq[2], Dl[2]), x[8]), copysign(reach(x[9], force[3], Dq[3], Dl[3]), x[9]),
          copysign(reach(x[10], force[4], Dq[4], Dl[4]), x[10]),
          copysign(reach(x[11], force[5], Dq[5], Dl[5]), x[11]))
    speeds = (abs(nu[0]) + c, abs(nu[1]) + c, abs(nu[2]) + c, abs(nu[3]), abs(nu[4]), abs(nu[5]))
    s_max = maximum(maximum(speeds[0], speeds[1]), speeds[2])
    J = matrix6()
    for m in range(6):
        for j in range(6):
            jc = 0.0
            for k in range(6):
                jc = jc + nu[k] * G[k][m][j]
            J[m][j] = jc + (Dl[m] + 2.0 * Dq[m] * speeds[m] if m == j else 0.0) + s_max * JJ[m][j]
    worst = 0.0
    for i in range(6):
        row = 0.0
        for j in range(6):
            a = 0.0
            for m in range(6):
                a = a + Minv[i][m] * J[m][j]
            row = row + abs(a)
        worst = maximum(worst, row)
    return worst + w_restoring


def six_stiffness_bound(x, vc, force, p):
    """The bound the plant splits steps by: six_stiffness, and where that asks for sub-steps at the
    step p[11] the tighter one (core/plant.py's _substeps)."""
    lam = six_stiffness(x, vc, force, p)
    if lam * p[11] > 2.75:
        lam = minimum(lam, six_stiffness_tight(x, vc, force, p))
    return lam
