"""Line-of-sight guidance (eq. 4-7) and its reference model on explicit state: the one source
(core/guidance.py and core/refmodel.py hold the state, document the rules and call these).

nav is the odometry as a 13-tuple (t, x, y, z, phi, theta, psi, u, v, w, p, q, r), NED/FRD.
A leg is a row of 17 numbers (guidance.Leg's fields, in its order); `leg_at(legs, k)` picks
each vehicle's. Per-waypoint records (arrival times, miss and arrival distances) are
containers that the kernels write in place.

`guidance_step` is one update of the whole guidance, on named state (GuidanceParams, GuidanceState): the one
orchestration that core/guidance.py's LOSGuidance.update and kernels/loop.py's mission loop both call.
"""
from typing import NamedTuple

from .kin import psi_rate, z_rate
from .prims import (PI, any_, asin, atan, atan2, ceil, clip, cos, leg_at, maximum, minimum, not_, sin, sqrt,
                    where, wrap_pi)

EPS = 1e-9
INF = float("inf")


class GuidanceParams(NamedTuple):
    """A route and its guidance settings, fixed between updates (core/guidance.py builds them): legs (guidance.Leg
    rows; an array (legs, 17) under numba, (17, legs) for a batch), n_wp waypoints, R the acceptance radius [m]
    (eq. 7), delta the look-ahead [m] (eq. 5), capture, sigma (ILOS), min_speed and U [m/s], profile (on, decel,
    min_speed, hold_gain), the last waypoint's z_end, x_end, y_end [m, NED], the outlier filter's max_speed [m/s]
    and margin [m], circling_angle [rad], ref_on (the reference model, else the paper's raw LOS) with its
    filters' ref_gains ((k0, k1, k2, v_max, a_max) for heading, depth, speed), hysteresis [rad], h_max [s] and
    max_ref_sub."""
    legs: object
    n_wp: int
    R: float
    delta: float
    capture: bool
    sigma: float
    min_speed: float
    U: float
    profile: tuple
    z_end: float
    x_end: float
    y_end: float
    max_speed: float
    margin: float
    circling_angle: float
    ref_on: bool
    ref_gains: tuple
    hysteresis: float
    h_max: float
    max_ref_sub: int


class GuidanceState(NamedTuple):
    """The guidance between two updates (floats for one vehicle, arrays (N,) for a batch). started: a sample of
    this time base has been used (else the next one starts the outlier filter, the time step and the reference
    model); k the active leg (wps[k] -> wps[k+1]); complete; d_min, p3_prev: the closest approach and the progress
    on the leg (the missed-waypoint rule); e_int (ILOS); turn: the net heading change on the leg [rad];
    outliers (count); circling; miss_distance, arrival_distance [m]; repos (a vertical leg: steering back over the
    waypoint); last, t_last: the last plausible odometry (13-tuple) and its time; t_prev the last update's time
    [s]; filt: the reference model's (heading x, v, a, turn, depth x, v, a, speed x, v, a)."""
    started: bool
    k: int
    complete: bool
    d_min: float
    p3_prev: float
    e_int: float
    turn: float
    outliers: int
    circling: bool
    miss_distance: float
    arrival_distance: float
    repos: bool
    last: tuple
    t_last: float
    t_prev: float
    filt: tuple


def guidance_step(gp, gs, nav, level, arrival_t, miss_d, arrival_d):
    """One update for the odometry nav (13-tuple; level: its roll and pitch are exactly zero): the outlier filter,
    eq. 7 and the missed-waypoint rule (writing arrival_t, miss_d, arrival_d), circling, eq. 4-6 and the reference
    model (third order, started at the vehicle's own state), the aim point. Returns (the new GuidanceState,
    (psi_d, r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d, x_aim, y_aim, target, cross_track,
    along_track))."""
    t = nav[0]
    started, complete, outliers = gs.started, gs.complete, gs.outliers
    dt = maximum(t - gs.t_prev, 0.0) if started else 0.0
    if started:
        nav_g, t_last, outliers = los_plausible(nav, gs.last, gs.t_last, gp.max_speed, gp.margin, complete, outliers)
    else:
        nav_g, t_last = nav, t
    k, complete, d_min, p3_prev, e_int, turn, miss_distance, arrival_distance = los_advance(
        nav_g, gs.k, complete, gs.d_min, gs.p3_prev, gs.e_int, gs.turn, gs.miss_distance, gs.arrival_distance,
        arrival_t, miss_d, arrival_d, gp.legs, gp.R, gp.n_wp)
    circling = gs.circling
    if started:             # circling: the net heading change on this leg
        turn, circling = los_turn(turn, circling, complete, nav_g[6], gs.last[6], gp.circling_angle)
    leg = leg_at(gp.legs, k)
    psi_set, chi_d_dot, z_set, z_dot_set, u_set, u_dot_set, e, s, beyond, e_int, repos = los_setpoints(
        nav_g, leg, e_int, gs.repos, complete, dt, gp.delta, gp.capture, gp.sigma, gp.min_speed, gp.R, gp.U,
        gp.profile, gp.z_end)
    filt = gs.filt
    if gp.ref_on:
        if not started:     # at the vehicle's own state: it starts on its sliding surfaces
            filt = refmodel_start(nav_g, level, gp.ref_gains[0][3], gp.ref_gains[1][3])
        filt, ff = refmodel_step(filt, psi_set, z_set, u_set, dt, chi_d_dot, z_dot_set, u_dot_set, gp.ref_gains[0],
                                 gp.ref_gains[1], gp.ref_gains[2], gp.hysteresis, gp.h_max, gp.max_ref_sub)
        psi_d, r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d = ff
    else:                   # the paper's raw LOS
        psi_d, r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d = (psi_set, chi_d_dot, 0.0, z_set, z_dot_set, 0.0,
                                                                     u_set, 0.0)
    x_aim, y_aim, target, cross, along = los_aim(leg, s, e, beyond, complete, gp.delta, gp.capture, gp.R, k, gp.n_wp,
                                                 gp.x_end, gp.y_end)
    gs = GuidanceState(True, k, complete, d_min, p3_prev, e_int, turn, outliers, circling, miss_distance,
                       arrival_distance, repos, nav_g, t_last, t, filt)
    return gs, (psi_d, r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d, x_aim, y_aim, target, cross, along)


def los_plausible(nav, last, t_last, max_speed, margin, complete, outliers):
    """nav, or for an outlier (a jump beyond max_speed dt + margin from `last`, the last plausible
    sample at t_last) that sample at nav's time. Returns (the sample used, its time, outliers)."""
    t = nav[0]
    dx, dy, dz = nav[1] - last[1], nav[2] - last[2], nav[3] - last[3]
    jump = sqrt(dx * dx + dy * dy + dz * dz)
    bad = jump > max_speed * maximum(t - t_last, 0.0) + margin
    if not any_(bad):
        return nav, t, outliers
    outliers = outliers + where(bad & not_(complete), 1, 0)
    kept = (t, where(bad, last[1], nav[1]), where(bad, last[2], nav[2]), where(bad, last[3], nav[3]),
            where(bad, last[4], nav[4]), where(bad, last[5], nav[5]), where(bad, last[6], nav[6]),
            where(bad, last[7], nav[7]), where(bad, last[8], nav[8]), where(bad, last[9], nav[9]),
            where(bad, last[10], nav[10]), where(bad, last[11], nav[11]), where(bad, last[12], nav[12]))
    return kept, where(bad, t_last, t), outliers


def los_advance(nav, k, complete, d_min, p3_prev, e_int, turn, miss_distance, arrival_distance,
                arrival_t, miss_d, arrival_d, legs, R, n_wp):
    """Eq. 7 and the missed-waypoint rule (core/guidance.py); may pass several waypoints in one
    call. Writes arrival_t, miss_d, arrival_d; returns (k, complete, d_min, p3_prev, e_int, turn,
    miss_distance, arrival_distance)."""
    t = nav[0]
    for _ in range(n_wp):
        leg = leg_at(legs, k)
        ex, ey, ez = leg[3] - nav[1], leg[4] - nav[2], leg[5] - nav[3]
        dist = sqrt(ex * ex + ey * ey + ez * ez)
        p3 = (nav[1] - leg[0]) * leg[11] + (nav[2] - leg[1]) * leg[12] + (nav[3] - leg[2]) * leg[13]
        active = not_(complete)
        d_min_new = minimum(d_min, dist)
        inside = active & (dist <= R)                                             # eq. 7
        passed = active & not_(inside) & (p3_prev < leg[14]) & (p3 >= leg[14])
        d_min, p3_prev = where(active, d_min_new, d_min), where(active, p3, p3_prev)
        hit = inside | passed
        if not any_(hit):
            break
        for i in range(1, n_wp):
            this = k + 1 == i
            arrival_t[i] = where(inside & this, t, arrival_t[i])
            miss_d[i] = where(passed & this, d_min_new, miss_d[i])
            arrival_d[i] = where(inside & this, dist, arrival_d[i])
        miss_distance = where(passed, d_min_new, miss_distance)
        arrival_distance = where(inside, dist, arrival_distance)
        last = k + 2 >= n_wp
        go = hit & not_(last)
        complete = complete | (hit & last)
        k = where(go, k + 1, k)
        e_int = where(go, 0.0, e_int)
        # a fresh leg: no crossing is counted until its progress has been seen once
        p3_prev, d_min = where(go, INF, p3_prev), where(go, INF, d_min)
        turn = where(go, 0.0, turn)
    return k, complete, d_min, p3_prev, e_int, turn, miss_distance, arrival_distance


def los_turn(turn, circling, complete, psi, psi_prev, circling_angle):
    """The net heading change on the leg, and whether it latched circling."""
    turn = where(complete, turn, turn + wrap_pi(psi - psi_prev))
    return turn, circling | (maximum(turn, -turn) > circling_angle)


def lookahead(s, s_dot, L, delta, capture, R):
    """Eq. 5's look-ahead and its rate: delta, or with waypoint capture what is left of the leg, L - s, clipped to
    [R, delta]: over the leg's last delta eq. 5 then aims at the waypoint itself (continuous where it starts),
    and within R of it along the leg the course stays that of a look-ahead R (bounded where pure pursuit would
    spin a vehicle passing over the waypoint off its depth)."""
    if capture:
        left = L - s
        return clip(left, R, delta), where((left > R) & (left < delta), -s_dot, 0.0)
    return delta + 0.0 * s, 0.0 * s


def braking(u_wp, d, d_dot, R, decel):
    """The braking curve towards a waypoint d [m] away (closing at -d_dot) and its rate
    (core/speed_profile.py)."""
    d_brake = maximum(d - 0.5 * R, 0.0)
    u = sqrt(u_wp * u_wp + 2.0 * decel * d_brake)
    return u, where(d_brake > 0.0, decel * d_dot / maximum(u, 1e-9), 0.0)


def los_setpoints(nav, leg, e_int, repos, complete, dt, delta, capture, sigma, min_speed, R, U, profile, z_end):
    """Eq. 4-6 with ILOS, pursuit of a waypoint behind, waypoint capture (the look-ahead bounded by
    the leg, `lookahead`), the vertical-leg hold, the speed profile and the finished route's hold
    (core/guidance.py). profile = (on, decel, min_speed, hold_gain).
    Returns (psi_set, chi_d_dot, z_set, z_dot_set, u_set, u_dot_set, e, s, beyond, e_int, repos)."""
    x0, y0, z0, x1, y1, z1 = leg[0], leg[1], leg[2], leg[3], leg[4], leg[5]
    a, ca, sa, L, L_inv = leg[6], leg[7], leg[8], leg[9], leg[10]
    psi, u, v = nav[6], nav[7], nav[8]
    dx, dy = nav[1] - x0, nav[2] - y0
    s = dx * ca + dy * sa          # along track
    e = -dx * sa + dy * ca         # cross track
    # NED velocity over ground (eq. 1, horizontal part)
    cp, sp = cos(psi), sin(psi)
    xd, yd = u * cp - v * sp, u * sp + v * cp
    e_dot = -xd * sa + yd * ca
    s_dot = xd * ca + yd * sa
    if sigma > 0.0:                # ILOS
        e_eff = e + sigma * e_int
        e_int = e_int + dt * delta * e / (e_eff * e_eff + delta * delta)
        e_eff = e + sigma * e_int
    else:
        e_eff = e
    horizontal = L >= EPS
    beyond = horizontal & (s >= L)              # the waypoint is behind: pursuit
    D, D_dot = lookahead(s, s_dot, L, delta, capture, R)
    gx, gy = x1 - nav[1], y1 - nav[2]           # to the waypoint, horizontally
    g2 = maximum(gx * gx + gy * gy, EPS)
    chi_d = where(beyond, atan2(gy, gx), where(horizontal, a + atan(-e_eff / D), a))     # eq. 5
    chi_d_dot = where(beyond, (gy * xd - gx * yd) / g2,
                      where(horizontal, -(D * e_dot - e_eff * D_dot) / (D * D + e_eff * e_eff), 0.0))
    Uh = sqrt(u * u + v * v)      # not hypot: numba's and CPython's differ in the last bit
    beta = where(Uh >= min_speed, asin(clip(v / maximum(Uh, EPS), -1.0, 1.0)), 0.0)    # eq. 6
    g_h = sqrt(gx * gx + gy * gy)               # vertical leg: drifted off the waypoint? (R/2 in, R/5 out)
    repos = not_(horizontal) & where(repos, g_h > 0.2 * R, g_h > 0.5 * R)
    psi_set = wrap_pi(where(horizontal, chi_d - beta, where(repos, atan2(gy, gx), a)))
    f = clip(s * L_inv, 0.0, 1.0)               # depth interpolated by progress
    z_set = where(horizontal, z0 + f * (z1 - z0), z1)
    z_dot_set = where(horizontal & (0.0 < f) & (f < 1.0), (z1 - z0) * L_inv * s_dot, 0.0)
    on, decel, u_min, hold_gain = profile
    if on:                                      # core/speed_profile.py
        d_dot = -(gx * xd + gy * yd) / maximum(g_h, EPS)
        u_brake, u_brake_dot = braking(leg[15], g_h, d_dot, R, decel)
        u_top = minimum(U, leg[16])
        braking_now = u_brake < u_top
        heading_ok = maximum(cos(psi_set - psi), 0.0)    # slow while pointing elsewhere
        u_h = minimum(maximum(u_min, minimum(u_top, u_brake) * heading_ok), U)
        u_dot_h = where(braking_now & (u_h > u_min), u_brake_dot * heading_ok, 0.0)
    else:
        u_h, u_dot_h = U + 0.0 * gx, 0.0
    # vertical leg: hold the position along the course, or along the heading while steering back
    s_go = where(repos, gx * cos(psi) + gy * sin(psi), gx * ca + gy * sa)
    u_set = where(horizontal, u_h, clip(hold_gain * s_go, -u_min, u_min))
    u_dot_set = where(horizontal, u_dot_h, 0.0)
    if any_(complete):   # finished: hold the last waypoint at zero speed
        psi_set, chi_d_dot = where(complete, wrap_pi(a), psi_set), where(complete, 0.0, chi_d_dot)
        z_set, z_dot_set = where(complete, z_end, z_set), where(complete, 0.0, z_dot_set)
        u_set, u_dot_set = where(complete, 0.0, u_set), where(complete, 0.0, u_dot_set)
    return psi_set, chi_d_dot, z_set, z_dot_set, u_set, u_dot_set, e, s, beyond, e_int, repos


def third_order_step(x, v, a, r, h, r_dot, k0, k1, k2, v_max, a_max):
    """One step h [s] of the third-order reference model towards r moving at r_dot
    (core/refmodel.py); returns (x_d, v_d, a_d)."""
    j = k0 * (r - x) + k1 * (r_dot - v) - k2 * a       # the third-order model
    a1 = clip(a + h * j, -a_max, a_max)
    v1 = clip(v + h * a1, -v_max, v_max)
    a1 = (v1 - v) / h                                   # consistent with v
    return x + h * v1, v1, a1


def heading_target(x, turn, psi_wrapped, hysteresis):
    """The heading set-point unwrapped next to the filter's state x, and the turn sense kept."""
    d = wrap_pi(psi_wrapped - x)                        # the shortest turn, in [-pi, pi)
    ambiguous = maximum(d, -d) > PI - hysteresis
    sense = where(turn != 0.0, turn, 1.0)               # kept, or starboard for a fresh reversal
    d = where(ambiguous & (d * sense < 0.0), d + sense * 2.0 * PI, d)
    return x + d, where(ambiguous, sense, 0.0)


def refmodel_start(nav, level, heading_rate_max, depth_rate_max):
    """The reference model's state started at the vehicle's own (core/refmodel.py): x_d = x,
    v_d = x' within its limit, a_d = 0 (speed: v_d = 0), no turn sense yet."""
    psi_dot = psi_rate(level, nav[4], nav[5], nav[11], nav[12])
    z_dot = z_rate(level, nav[4], nav[5], nav[7], nav[8], nav[9])
    return (nav[6], clip(psi_dot, -heading_rate_max, heading_rate_max), 0.0, 0.0,
            nav[3], clip(z_dot, -depth_rate_max, depth_rate_max), 0.0, nav[7], 0.0, 0.0)


def refmodel_step(state, psi_set, z_set, u_set, h, r_psi, r_z, r_u, heading, depth, speed, hysteresis, h_max,
                  max_substeps):
    """Heading, depth and speed filtered together over h [s] in sub-steps of at most h_max
    (core/refmodel.py's ReferenceModel). state = (heading x, v, a, turn, depth x, v, a, speed x,
    v, a); heading, depth, speed = (k0, k1, k2, v_max, a_max). Returns (state, (psi_d wrapped,
    r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d))."""
    hx, hv, ha, turn, dx, dv, da, sx, sv, sa = state
    psi_t, turn = heading_target(hx, turn, psi_set, hysteresis)
    if h > 0.0:
        n = ceil(h / h_max - 1e-9)
        if n > max_substeps:      # a paused source: restart on the set-points
            hx, hv, ha = psi_t, 0.0, 0.0
            dx, dv, da = z_set, 0.0, 0.0
            sx, sv, sa = u_set, 0.0, 0.0
        else:
            hs = h / n
            for _ in range(n):
                hx, hv, ha = third_order_step(hx, hv, ha, psi_t, hs, r_psi, heading[0], heading[1], heading[2],
                                              heading[3], heading[4])
                dx, dv, da = third_order_step(dx, dv, da, z_set, hs, r_z, depth[0], depth[1], depth[2], depth[3],
                                              depth[4])
                sx, sv, sa = third_order_step(sx, sv, sa, u_set, hs, r_u, speed[0], speed[1], speed[2], speed[3],
                                              speed[4])
    return (hx, hv, ha, turn, dx, dv, da, sx, sv, sa), (wrap_pi(hx), hv, ha, dx, dv, da, sx, sv)


def los_aim(leg, s, e, beyond, complete, delta, capture, R, k, n_wp, x_end, y_end):
    """The LOS aim point, the waypoint approached, cross-track error and distance still to go
    on the leg (0 once the route is finished): (x_aim, y_aim, target, cross_track, along_track)."""
    s_aim = s + lookahead(s, 0.0 * s, leg[9], delta, capture, R)[0]
    x_aim = where(beyond, leg[3], leg[0] + s_aim * leg[7])
    y_aim = where(beyond, leg[4], leg[1] + s_aim * leg[8])
    return (where(complete, x_end, x_aim), where(complete, y_end, y_aim), where(complete, n_wp - 1, k + 1),
            where(complete, 0.0, e), where(complete, 0.0, maximum(leg[9] - s, 0.0)))


def recorded(values):
    """How many of the per-waypoint records are set (not NaN)."""
    n = 0
    for i in range(len(values)):
        n = n + where(values[i] == values[i], 1, 0)
    return n
