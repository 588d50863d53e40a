"""The sliding mode law of one DOF with its adaptive fuzzy estimate (eq. 9-18), and the PID
baseline, as module-level functions on explicit state: the one source of these equations.

kernels/bound_python.py binds these code objects to plain floats (prims.py), bound_numpy.py to
numpy arrays (N,) for a batch, bound_numba.py compiles them with numba. controller.py's control_step calls
them per DOF on its named state (core/fuzzy.py's estimator for a lone estimate); core/control.py's and
core/fuzzy.py's docstrings give the derivations.

Containers of fuzzy components (B, eps) are lists of floats here, arrays (n_sets, N) for a
batch and arrays (n_sets,) under numba; `rows` makes a fresh one.
"""
from .kin import phi_rate, psi_rate, theta_rate, z_rate
from .prims import clip, every, exp, maximum, not_, sign, tanh, where, wrap_pi

S_CLIP = 1e6      # beyond this the basis is one-hot anyway; keeps (s - c)^2 finite

# the law's numbers, in core/control.py's MODES order (core/modes.py is the controller node's
# operating mode, waiting/tracking/..., not the law)
PID, SMC_SIGN, SMC_TANH, FSMC = 0, 1, 2, 3


def basis_into(s, q, l, band, eps):
    """eps(s) into `eps`, eq. 16-17: the normalised memberships exp(q_r + l_r s) / sum (a softmax,
    shifted by its largest exponent only when some |s| is beyond `band`, core/fuzzy.py)."""
    n = len(q)
    s = clip(s, -S_CLIP, S_CLIP)
    if every(abs(s) < band):
        tot = 0.0
        for r in range(n):
            w = exp(q[r] + l[r] * s)
            eps[r] = w
            tot = tot + w
    else:       # shift by the largest exponent (the softmax is shift-invariant)
        amax = q[0] + l[0] * s
        for r in range(1, n):
            amax = maximum(amax, q[r] + l[r] * s)
        tot = 0.0
        for r in range(n):
            w = exp(q[r] + l[r] * s - amax)
            eps[r] = w
            tot = tot + w
    inv = 1.0 / tot
    for r in range(n):
        eps[r] = eps[r] * inv
    return eps


def adapt_into(B, s, eps, theta, dt, d_max, leakage, active, out):
    """One explicit-Euler step of eq. 18 with e-modification, projected onto |B_r| <= d_max,
    frozen where `active` is false: B_r + g (s eps_r + sigma_e |s| B_r / d_max), g = -theta dt."""
    g = where(active, -theta * dt, 0.0)
    lk = leakage * abs(s) / d_max
    for r in range(len(B)):
        b = B[r]
        out[r] = clip(b + g * (s * eps[r] + lk * b), -d_max, d_max)
    return out


def estimate(B, eps):
    """d_hat = B^T eps (eq. 17)."""
    d = 0.0
    for r in range(len(B)):
        d = d + B[r] * eps[r]
    return d


def smc_dof(mode, first_order, err, err_dot, xd, acc_d, coupling, limit, lam, k, phi, theta, d_max,
            m, X, c, leakage, dt, has_prev, s_p, eps_p, sat_p, B, q, l, band, B_out, eps_out):
    """Eq. 9-18 for one DOF (smc_sign, smc_tanh, fsmc). err, err_dot: x~, x~' (first_order: surge,
    s = x~ and err_dot unused); xd: x'; acc_d: x_d''; coupling: the input of c_hat; limit: this
    step's actuator limit; (s_p, eps_p, sat_p): the last step's, valid where has_prev; B: the fuzzy
    weights; B_out, eps_out: where the adapted weights and the basis go (fsmc; they may be B and
    eps_p themselves: each component is read before it is written). Returns (s, d_hat, tau,
    saturated, eps, B after adaptation)."""
    if first_order:                 # surge: first order, s = u - u_d
        s = err
        ff = m * acc_d
    else:                           # eq. 9 and the m_hat term of eq. 13
        s = err_dot + lam * err
        ff = m * (acc_d - lam * err_dot)
    if mode == FSMC:                # eq. 18 over the last period, frozen where saturated; eq. 16-17
        B1 = adapt_into(B, s_p, eps_p, theta, dt, d_max, leakage, not_(sat_p), B_out) if has_prev else B
        eps = basis_into(s, q, l, band, eps_out)
        d_hat = estimate(B1, eps)
    else:
        B1, eps, d_hat = B, eps_p, 0.0
    if mode == SMC_SIGN:
        sw = sign(s)                # eq. 12
    else:
        sw = tanh(s / phi)          # eq. 14
    tau = c * coupling + X * abs(xd) * xd + d_hat + ff - k * sw     # eq. 13
    sat = abs(tau) > limit
    return s, d_hat, clip(tau, -limit, limit), sat, eps, B1


def eps0_sq(q, l, band, eps):
    """S = sum_r eps_r(0)^2, the fuzzy basis at s = 0 (eq. 16-17): the linearised fsmc loop's adaptation gain is
    theta S (core/gains.py). eps: a scratch row."""
    basis_into(0.0, q, l, band, eps)
    S = 0.0
    for r in range(len(q)):
        S = S + eps[r] * eps[r]
    return S


def pid_gains(first_order, lam, k, phi, theta_S, m):
    """(K_p, K_i, K_d) that give the PID baseline the closed-loop poles of fsmc's linearised loop with the same
    gains (core/gains.py): m (p + lam)(p^2 + a p + w^2), a = k / (m phi), w^2 = theta S / m, so
    K_d = k/phi + m lam, K_p = theta S + lam k/phi, K_i = lam theta S; surge m (p^2 + a p + w^2): K_p = k/phi,
    K_i = theta S, K_d = 0. m: m_hat; theta_S: theta S."""
    g = k / phi
    if first_order:
        return g, theta_S, 0.0
    return theta_S + lam * g, lam * theta_S, g + m * lam


def pid_dof(first_order, err, err_dot, xd, acc_d, coupling, limit, lam, k, phi, theta_S, d_max, m, X, c, dt,
            has_prev, e_p, sat_p, I):
    """The PID baseline for one DOF (core/control.py): tau = c_hat + X_hat |x'| x' + m_hat x_d''
    - K_d s_I, s_I = x~' + (K_p x~ + K_i I) / K_d (surge: tau = ... - K_p s_I, s_I = x~ + K_i I / K_p), the
    gains pid_gains's, I = int x~ dt, the last period's error held, frozen while saturated, |K_i I| <= d_max.
    Returns (s_I, d_hat, tau, saturated, I)."""
    k_p, k_i, k_d = pid_gains(first_order, lam, k, phi, theta_S, m)
    if has_prev:
        I = where(sat_p, I, I + dt * e_p)
    I_max = d_max / maximum(k_i, 1e-12)     # the integral action never beyond the disturbance bound
    I = clip(I, -I_max, I_max)
    d_hat = -k_i * I
    if first_order:
        gain = k_p
        s = err + k_i / k_p * I
    else:
        gain = k_d
        s = err_dot + (k_p * err + k_i * I) / k_d
    tau = c * coupling + X * abs(xd) * xd + m * acc_d - gain * s
    sat = abs(tau) > limit
    return s, d_hat, clip(tau, -limit, limit), sat, I


def track_errors(nav, level, psi_d, r_d, z_d, z_dot_d, u_d, r_dot_d, z_ddot_d, u_dot_d):
    """Per DOF (surge, heave, yaw) the law's inputs (x~, x~', x', x_d'', the coupling input of
    c_hat), eq. 9: surge on u (first order: its x~' is unused, 0), heave on z, yaw on psi (x~
    wrapped); the rates from eq. 1 (kernels/kin.py). nav: the odometry 13-tuple."""
    u, v, r = nav[7], nav[8], nav[12]
    z_dot = z_rate(level, nav[4], nav[5], u, v, nav[9])
    psi_dot = psi_rate(level, nav[4], nav[5], nav[11], r)
    return ((u - u_d, 0.0, u, u_dot_d, -v * r),
            (nav[3] - z_d, z_dot - z_dot_d, z_dot, z_ddot_d, 0.0),
            (wrap_pi(nav[6] - psi_d), psi_dot - r_d, psi_dot, r_dot_d, u * v))


def attitude_errors(nav, level, phi_d, theta_d):
    """Roll and pitch towards their set-points in eta (the Euler rates of eq. 1): the law's
    inputs as track_errors gives them, without feed-forward or coupling."""
    phi_dot = phi_rate(level, nav[4], nav[5], nav[10], nav[11], nav[12])
    theta_dot = theta_rate(level, nav[4], nav[11], nav[12])
    return ((nav[4] - phi_d, phi_dot, phi_dot, 0.0, 0.0), (nav[5] - theta_d, theta_dot, theta_dot, 0.0, 0.0))
