"""The controller's step on named state (ControlParams, ControlState): the one orchestration of a control
update, which core/control.py's SlidingModeController.step (the nodes, the objects' loop, the numpy batch)
and kernels/loop.py's mission loop both call. core/control.py documents the laws; law.py holds them.

Per step: the tracking errors (eq. 9, law.py), the current observer (observer.py) and with it the surge
error on the water's speed, the pitch reference of depth through pitch or the roll and pitch set-points,
then per DOF its limit (the fins' at the speed through the water), its scheduled switching gain and its law
(eq. 9-18 or the PID baseline), and eq. 3's body wrench.

The state's per-DOF containers (one entry per DOF in ControlParams.dofs' order) are lists in the python
and numpy bindings, written into copies (`writable`), so the input state is left as it was: a step whose
result is not finite is undone by keeping the old state. Under numba they are arrays written in place.
"""
from typing import NamedTuple

from .kin import body_wrench, theta_rate, z_rate
from .law import FSMC, PID, attitude_errors, pid_dof, smc_dof, track_errors
from .observer import ObserverParams, ObserverState, observer_step
from .prims import asin, atan, clip, fresh_matrix, maximum, minimum, out_row, sign, sin, sqrt, tanh, where, writable

# the share of the stern planes' moment the pitch reference may spend on holding the pitch against the
# restoring moment; the rest is left to the law (docs/control.md, "Depth through pitch")
HOLD_SHARE = 0.7
KNEE = 0.7      # the pitch reference follows the line of sight exactly up to KNEE theta_L
ZERO5 = (0.0, 0.0, 0.0, 0.0, 0.0)


class ControlParams(NamedTuple):
    """A controller's settings, fixed between steps (core/control.py builds them from a ControllerConfig). mode
    (law.py's PID, SMC_SIGN, SMC_TANH, FSMC); n_dof: surge, heave, yaw and then roll and pitch (attitude) or
    pitch (via_pitch, depth through pitch). Per DOF: gains (lam, k, phi, theta, d_max), model (m_hat, X_hat,
    c_hat), tau_max, fin_c (the fins' largest moment per u^2 [N m s^2/m^2] bounding the DOF, 0: none) and
    scheduled (its k scales with the speed through the water, gain_speed > 0). leakage (sigma_e), max_adapt_dt
    [s]; the fuzzy sets' exponent lines q, l and shift-free band (core/fuzzy.py); S_eps0 (the PID's theta S);
    attitude with its setpoint (phi_d, theta_d) [rad]; via_pitch with depth_lookahead [m], pitch_max [rad],
    depth_min_speed [m/s] and pitch_fin_c (the stern planes' moment per u^2, 0: no fin limit on the pitch
    reference); gain_speed [m/s]; drag_on_reference; observer (on) with op (observer.py's ObserverParams),
    surge_through_water and min_water_speed [m/s]."""
    mode: int
    n_dof: int
    gains: tuple
    model: tuple
    tau_max: tuple
    fin_c: tuple
    scheduled: tuple
    leakage: float
    max_adapt_dt: float
    q: tuple
    l: tuple
    band: float
    S_eps0: float
    attitude: bool
    setpoint: tuple
    via_pitch: bool
    depth_lookahead: float
    pitch_max: float
    depth_min_speed: float
    pitch_fin_c: float
    gain_speed: float
    drag_on_reference: bool
    observer: bool
    op: ObserverParams
    surge_through_water: bool
    min_water_speed: float


class ControlState(NamedTuple):
    """The controller between two steps. started: a step has been taken (t_last [s] is its time); per DOF: ran
    (the law ran on it: its outputs, sat and eps are the last period's, which the adaptation and the PID's
    integral use), sat (saturated; heave through pitch: pitch's, its actuator), eps (the fuzzy basis, n_sets
    each; fsmc), B (the fuzzy weights, n_sets each), integral (the PID's int x~ dt), out (the step's outputs
    x~, s, d_hat, tau_dof; x~ is the PID's held error, s the adaptation's); tau: the last body wrench (the
    observer's input); obs: observer.py's ObserverState."""
    started: bool
    t_last: float
    ran: object
    sat: object
    eps: object
    B: object
    integral: object
    out: object
    tau: tuple
    obs: ObserverState


def scheduled_gain(k, u, gain_speed):
    """A fin DOF's switching gain at the speed through the water u [m/s] (gain_speed > 0): k max(u, 0.5) /
    gain_speed, its design k at gain_speed (its plant's rates go with u; docs/control.md)."""
    return k * maximum(u, 0.5) / gain_speed


def pitch_limit(cp, u):
    """theta_L [rad], the largest pitch reference at the speed u [m/s] (core/control.py's pitch_limit)."""
    g = cp.gains[3]
    lim = cp.pitch_max - minimum(g[2] / g[0], 0.5 * cp.pitch_max)      # theta_max less phi / lam
    c_g = cp.model[3][2]
    if cp.pitch_fin_c > 0.0 and c_g > 0.0:     # what the stern planes hold against the restoring moment
        hold = asin(minimum(1.0, HOLD_SHARE * cp.pitch_fin_c * u * u / c_g))
        lim = maximum(minimum(lim, hold), 0.01)
    return lim


def pitch_errors(cp, nav, level, z_d, z_dot_d, z_ddot_d, u_w):
    """The pitch DOF's law inputs under depth through pitch (core/control.py's pitch reference): the vertical
    line of sight theta_c = atan(z~ / Delta_z) - asin(z_d' / U), shaped smoothly into +-theta_L
    (pitch_limit at the speed through the water u_w)."""
    D = cp.depth_lookahead
    U = maximum(nav[7], cp.depth_min_speed)         # the climb rate is over ground: U is the ground speed
    z_dot = z_rate(level, nav[4], nav[5], nav[7], nav[8], nav[9])
    z_err, z_err_dot = nav[3] - z_d, z_dot - z_dot_d
    ratio = clip(z_dot_d / U, -0.9, 0.9)
    theta_c = atan(z_err / D) - asin(ratio)                    # the vertical line of sight
    theta_c_dot = (D * z_err_dot / (D * D + z_err * z_err)
                   - where(abs(z_dot_d / U) < 0.9, z_ddot_d / (U * sqrt(1.0 - ratio * ratio)), 0.0))
    th_lim = pitch_limit(cp, u_w)
    knee = KNEE * th_lim                     # linear to the knee, then a tanh into +-theta_L
    over = maximum(abs(theta_c) - knee, 0.0)
    band = th_lim - knee
    th = tanh(over / band)
    theta_d = where(over > 0.0, sign(theta_c) * (knee + band * th), theta_c)
    theta_d_dot = where(over > 0.0, (1.0 - th * th) * theta_c_dot, theta_c_dot)
    theta_dot = theta_rate(level, nav[4], nav[11], nav[12])
    return (nav[5] - theta_d, theta_dot - theta_d_dot, theta_dot, 0.0, sin(nav[5]))


def control_step(cp, cs, nav, level, psi_d, r_d, z_d, z_dot_d, u_d, r_dot_d, z_ddot_d, u_dot_d):
    """One control update at the odometry `nav` (13-tuple, NED/FRD; `level`: roll and pitch exactly zero) for
    the reference (psi_d, r_d, z_d, z_dot_d, u_d and the accelerations r_dot_d, z_ddot_d, u_dot_d). Returns
    (state, tau, out): tau the body wrench (X, Y, Z, K, M, N, FRD; eq. 3), out per DOF (x~, s, d_hat, tau_dof)."""
    dt = 0.0
    if cs.started:
        dt = minimum(maximum(nav[0] - cs.t_last, 0.0), cp.max_adapt_dt)
    e_surge, e_heave, e_yaw = track_errors(nav, level, psi_d, r_d, z_d, z_dot_d, u_d, r_dot_d, z_ddot_d, u_dot_d)
    u, r = nav[7], nav[12]
    u_w = u                 # the speed through the water: the fins' flow, the Munk moment's u
    obs = cs.obs
    if cp.observer:         # c_hat's couplings and the drag on nu_r; a floor on the water's speed
        obs, u_w, v_w = observer_step(cp.op, obs, u, nav[8], r, nav[6], cs.tau[0], cs.tau[1], dt)
        if cp.surge_through_water:       # u_d is the speed through the water (a torpedo AUV's speed loop)
            e_surge = (u_w - u_d, 0.0, u_w, u_dot_d, -v_w * r)
        else:   # over ground, but never slower through the water than the floor (a start from rest still ramps)
            u_t = maximum(u_d, u - u_w + minimum(cp.min_water_speed, u_d))
            e_surge = (u - u_t, 0.0, u_w, u_dot_d, -v_w * r)
        e_yaw = (e_yaw[0], e_yaw[1], e_yaw[2], e_yaw[3], u_w * v_w)
    skip = False            # attitude, level, set-points zero: nothing to stabilise, the laws would give zero
    extra = (ZERO5, ZERO5)
    if cp.via_pitch:
        extra = (pitch_errors(cp, nav, level, z_d, z_dot_d, z_ddot_d, u_w), ZERO5)
    elif cp.attitude:
        skip = level and cp.setpoint[0] == 0.0 and cp.setpoint[1] == 0.0
        if not skip:
            extra = attitude_errors(nav, level, cp.setpoint[0], cp.setpoint[1])
    errs = (e_surge, e_heave, e_yaw, extra[0], extra[1])       # per DOF: the law's inputs
    ran, sat_, eps_ = writable(cs.ran), writable(cs.sat), writable(cs.eps)
    B_, I_ = writable(cs.B), writable(cs.integral)
    n_sets = len(cp.q)
    last = cs.out           # read row i before row i is written (under numba `out` is this very buffer)
    out = fresh_matrix(cs.out)
    for i in range(cp.n_dof):
        if (skip and i >= 3) or (cp.via_pitch and i == 1):    # no law: attitude with nothing to stabilise, or
            ran[i], sat_[i] = False, False                  # heave through pitch (no force; its error reported)
            out[i][0], out[i][1], out[i][2], out[i][3] = errs[1][0] if i == 1 else 0.0, 0.0, 0.0, 0.0
            continue
        e = errs[i]
        err, err_dot, xd, acc_d, coupling = e[0], e[1], e[2], e[3], e[4]
        g, mdl = cp.gains[i], cp.model[i]
        lam, k, phi, theta, d_max = g[0], g[1], g[2], g[3], g[4]
        m, X, c = mdl[0], mdl[1], mdl[2]
        limit = cp.tau_max[i]
        if cp.fin_c[i] > 0.0:        # what the fins make at the speed through the water
            limit = minimum(limit, cp.fin_c[i] * u_w * u_w)
        if cp.scheduled[i]:          # the fin DOFs' k with the speed
            k = scheduled_gain(k, u_w, cp.gain_speed)
        first = i == 0               # surge: first order, s = u - u_d
        if cp.drag_on_reference:     # the drag term on x_d' = x' - x~' (surge: u_d = u - u~)
            xd = xd - (err if first else err_dot)
        if cp.mode == PID:
            s, d_hat, tau_i, sat, I = pid_dof(first, err, err_dot, xd, acc_d, coupling, limit, lam, k, phi,
                                              theta * cp.S_eps0, d_max, m, X, c, dt, ran[i], last[i][0], sat_[i],
                                              I_[i])
            I_[i] = I
        else:
            has = ran[i] and cp.mode == FSMC
            s, d_hat, tau_i, sat, eps, Bi = smc_dof(cp.mode, first, err, err_dot, xd, acc_d, coupling, limit, lam, k,
                                                    phi, theta, d_max, m, X, c, cp.leakage, dt, has,
                                                    last[i][1] if has else 0.0, eps_[i] if has else B_[i],
                                                    sat_[i] if has else False, B_[i], cp.q, cp.l, cp.band,
                                                    out_row(B_[i], n_sets, err), out_row(eps_[i], n_sets, err))
            B_[i] = Bi
            if cp.mode == FSMC:      # the basis is only computed (and only read back) by the fuzzy estimate
                eps_[i] = eps
        ran[i], sat_[i] = True, sat
        out[i][0], out[i][1], out[i][2], out[i][3] = err, s, d_hat, tau_i
    M_phi, M_theta = 0.0, 0.0
    if cp.via_pitch:
        sat_[1] = sat_[3]
        M_theta = out[3][3]
    elif cp.attitude:
        M_phi, M_theta = out[3][3], out[4][3]
    tau = body_wrench(level, nav[4], nav[5], out[0][3], out[1][3], out[2][3], M_phi, M_theta)       # eq. 3
    return ControlState(True, nav[0], ran, sat_, eps_, B_, I_, out, tau, obs), tau, out
