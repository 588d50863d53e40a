"""The closed loop of one vehicle (core/simulator.py's closed_loop, with
plant, guidance and controller as the kernels they call), for a compiled run: the same per-step
order (odometry at t_k, reference, wrench, RK4 to t_{k+1}) and the same equations, held in
explicit state instead of objects. The model is kernels/model.py's names (`deriv`, `odometry`,
`stiffness_bound`, `surface_angles`) as the binding holds them (kernels/rebind.py's MODELS): the paper model,
or the 6-DOF model with its lifting surfaces, if any (its bound the cheap one, then the tight one where the
cheap one asks for sub-steps, as the plant does). core/fastloop.py builds the arguments from a Scenario's objects and turns the logs
into a SimResult (fastloop.applies says when).

The mission loop is a composition of the components' steps on named state: plant_measure and plant_step
(PlantParams, PlantState, below), los.py's guidance_step (GuidanceParams, GuidanceState, with the route's
record arrays arrival_t, miss_d, arrival_d written in place) and controller.py's control_step (ControlParams,
ControlState), the latter two the objects' own. Random streams (odometry noise, a Gauss-Markov current) come
in as the rows they would draw (normals_n (n, 12), normals_c (n, 2); one row when off). Behind actuators
(ActuationParams.on) the wrench is allocated (actuation.py's allocate) and the thrusters' and fins' banks step
(actuators_step) before the plant, as the thruster_allocator node and plant_sim's step_thrust do. Returns (steps,
status, PlantState, GuidanceState, ControlState, ActuationState); status 0, or 1 when the state or the law went
non-finite (the caller then re-runs the objects, which raise).
"""
from typing import NamedTuple

import numpy as np

from .actuation import AllocParams, LagParams, actuators_step, allocate_into
from .controller import control_step
from .integrate import rk4
from .los import guidance_step
from .model import odometry, stiffness_bound, surface_angles
from .paper import current_step, disturbance_at, noisy_odometry, substeps_for
from .prims import clip, cos, isfinite, put, put_rows, rows, sin

MAX_SUBSTEPS = 10_000


def plant_advance(t, x, dt, tc, dist, vc, still, p, max_substeps):
    """The model from t to t + dt with the wrench tc held (core/plant.py's step): RK4 in as many equal sub-steps
    as the model's stiffness bound asks at the held force |tc| + |d(t)| (_substeps). Returns (x, sub-steps)."""
    d0 = disturbance_at(dist, t)
    force = (abs(tc[0]) + abs(d0[0]), abs(tc[1]) + abs(d0[1]), abs(tc[2]) + abs(d0[2]),
             abs(tc[3]) + abs(d0[3]), abs(tc[4]) + abs(d0[4]), abs(tc[5]) + abs(d0[5]))
    nsub = int(substeps_for(stiffness_bound(x, vc, force, p) * dt, max_substeps))
    h = dt / nsub
    for j in range(nsub):
        x = rk4(t + j * h, x, h, (tc, dist, vc, still, p))
    return x, nsub


class PlantParams(NamedTuple):
    """A wrench-driven plant's settings (core/fastloop.py builds them from a Plant): dt [s]; p, the model's
    coefficients (the 6-DOF model's with its step's); tau_max (6,), the actuator limits [N, N m]; dist, the
    disturbance's kernel arguments; the Gauss-Markov current's gm_on, mu [1/s], sigma_c [m/s] and mean (3,)
    [m/s, NED]; the odometry noise's noise_on and sd (12,)."""
    dt: float
    p: object
    tau_max: tuple
    dist: tuple
    gm_on: bool
    mu: float
    sigma_c: float
    mean: tuple
    noise_on: bool
    sd: tuple


class PlantState(NamedTuple):
    """t0 and t = t0 + k dt [s] (from the step count k: no drift), x the model's state, vc the current (3,)
    [m/s, NED], still (the current is exactly still water), clipped (steps whose wrench was clipped) and
    substeps (the extra RK4 sub-steps taken)."""
    t0: float
    k: int
    t: float
    x: tuple
    vc: tuple
    still: bool
    clipped: int
    substeps: int


def plant_measure(pp, ps, normals):
    """(true, measured) odometry 13-tuples at ps.t (core/plant.py's true_nav and measure; normals: this step's
    12 draws of the noise, core/disturbances.py's OdometryNoise)."""
    true = odometry(ps.t, ps.x)
    if pp.noise_on:
        return true, noisy_odometry(true, pp.sd, normals)
    return true, true


def plant_step(pp, ps, tau, normals_c, p):
    """The plant from t to t + dt with the wrench tau held (core/plant.py's step): clipped to tau_max (and
    counted), RK4 in sub-steps (plant_advance) on the model's coefficients p (pp.p, or pp.p with this step's fin
    angles), then the current's Gauss-Markov step with this step's two draws normals_c (core/disturbances.py's
    Current.advance). Returns (state, finite): a state that is not finite comes back as it is, for the caller to
    refuse."""
    tm = pp.tau_max
    tc = (clip(tau[0], -tm[0], tm[0]), clip(tau[1], -tm[1], tm[1]), clip(tau[2], -tm[2], tm[2]),
          clip(tau[3], -tm[3], tm[3]), clip(tau[4], -tm[4], tm[4]), clip(tau[5], -tm[5], tm[5]))
    clipped = ps.clipped
    if tc[0] != tau[0] or tc[1] != tau[1] or tc[2] != tau[2] or tc[3] != tau[3] or tc[4] != tau[4] \
            or tc[5] != tau[5]:
        clipped += 1
    x, nsub = plant_advance(ps.t, ps.x, pp.dt, tc, pp.dist, ps.vc, ps.still, p, MAX_SUBSTEPS)
    finite = (isfinite(x[0]) and isfinite(x[1]) and isfinite(x[2]) and isfinite(x[3]) and isfinite(x[4])
              and isfinite(x[5]) and isfinite(x[6]) and isfinite(x[7]))
    vc, still = ps.vc, ps.still
    if finite and pp.gm_on:
        vc = current_step(vc, pp.mean, pp.mu, pp.sigma_c, pp.dt, True, normals_c[0], normals_c[1])
        still = False
    k = ps.k + 1
    return PlantState(ps.t0, k, ps.t0 + k * pp.dt, x, vc, still, clipped, ps.substeps + nsub - 1), finite


class ActuationParams(NamedTuple):
    """The actuators between the controller and the plant (actuation: thrusters, thrusters_and_fins; the
    thruster_allocator node, core/thrusters.py, core/fins.py): on (False: the wrench drives the plant and the rest
    is not read); alloc, the allocation's layout (actuation.py's AllocParams, not redundant); thrusters and fins,
    their banks' LagParams (k = 0 fins: empty); half_fin (h,), per lifting half of the model the fin it belongs
    to (-1: the hull's)."""
    on: bool
    alloc: AllocParams
    thrusters: LagParams
    fins: LagParams
    half_fin: np.ndarray


class ActuationState(NamedTuple):
    """f (m,) the thrusts now [N], delta (k,) the fins' angles now [rad], delta_mean (k,) the fins' mean angles
    over the last step [rad] (the three stepped in place by the mission loop), saturated: the allocations that
    needed the bounded solver."""
    f: np.ndarray
    delta: np.ndarray
    delta_mean: np.ndarray
    saturated: int


def mission_loop(n, pp, ps, normals_c, normals_n, guid, ctrl, act, logs):
    gp, gs, arrival_t, miss_d, arrival_d = guid        # los.py's GuidanceParams and GuidanceState, the records
    cp, cs = ctrl                   # controller.py's ControlParams and ControlState
    pa, ast = act                   # ActuationParams and ActuationState (pa.on False: the wrench drives the plant)
    nav_log, true_log, ref_log, tau_log, dof_log, B_log, cmd_log, made_log, angle_log = logs
    ROW = rows(12, 0.0)
    # the actuators' work space, allocated once and written in place step after step (as ast.f, ast.delta and
    # ast.delta_mean are): no new array a step
    m, nf = ast.f.shape[0], ast.delta.shape[0]
    TAU, T6, cmd, made, w = np.zeros(6), np.zeros(6), np.zeros(m + nf), np.zeros(6), np.zeros(6)
    f_mean, d_mean = np.zeros(m), ast.delta_mean
    for k in range(n):
        # -- plant_sim: the odometry at t_k
        true, nav = plant_measure(pp, ps, normals_n[k] if pp.noise_on else normals_n[0])
        level = nav[4] == 0.0 and nav[5] == 0.0
        # -- los_guidance (core/guidance.py's update)
        gs, ref = guidance_step(gp, gs, nav, level, arrival_t, miss_d, arrival_d)
        psi_d, r_d, r_dot_d, z_d, z_dot_d, z_ddot_d, u_d, u_dot_d, x_aim, y_aim, target, cross, along = ref
        # -- fsmc_controller (core/control.py's step)
        cs, tau, out = control_step(cp, cs, nav, level, psi_d, r_d, z_d, z_dot_d, u_d, r_dot_d, z_ddot_d, u_dot_d)
        finite = True
        for i in range(cp.n_dof):
            finite = finite and isfinite(out[i][1]) and isfinite(out[i][2]) and isfinite(out[i][3])
        for i in range(3):                  # the logged DOFs: (x~, s, d_hat, saturated) each
            ROW[4 * i], ROW[4 * i + 1], ROW[4 * i + 2] = out[i][0], out[i][1], out[i][2]
            ROW[4 * i + 3] = 1.0 if cs.sat[i] else 0.0
        if not finite:
            return k, 1, ps, gs, cs, ast
        put(nav_log, k, nav)
        put(true_log, k, true)
        put(ref_log, k, (psi_d, r_d, z_d, z_dot_d, u_d, x_aim, y_aim, cross, along, target * 1.0, r_dot_d, z_ddot_d,
                         u_dot_d))
        put(tau_log, k, tau)
        put(dof_log, k, ROW)
        put_rows(B_log, k, cs.B, 3)
        if pa.on:
            # -- thruster_allocator: the wrench as thrusts and fin angles at the odometry's surge speed
            for i in range(6):
                TAU[i] = tau[i]
            if allocate_into(pa.alloc, TAU, nav[7], T6, cmd, made):
                ast = ActuationState(ast.f, ast.delta, ast.delta_mean, ast.saturated + 1)
            put(cmd_log, k, cmd)
            put(made_log, k, made)
            put(angle_log, k, ast.delta)
        if gs.complete or k + 1 == n:
            return k + 1, 0, ps, gs, cs, ast
        # -- plant_sim: RK4 to t_{k+1} with the wrench held (core/plant.py's step; step_thrust behind actuators)
        nc = normals_c[k] if pp.gm_on else normals_c[0]
        if pa.on:
            actuators_step(pa.thrusters, pa.fins, pa.alloc.B, ast.f, ast.delta, cmd, pp.dt, f_mean, w, d_mean)
            p = surface_angles(pp.p, pa.half_fin, d_mean) if nf > 0 else pp.p
            # floats, not numpy's scalars: the CPython binding's RK4 would run on those at a third of the speed
            ps, ok = plant_step(pp, ps, (float(w[0]), float(w[1]), float(w[2]), float(w[3]), float(w[4]),
                                         float(w[5])), nc, p)
        else:
            ps, ok = plant_step(pp, ps, tau, nc, pp.p)
        if not ok:
            return k + 1, 1, ps, gs, cs, ast
    return n, 0, ps, gs, cs, ast


def reference_loop(n, dt, gp, gs, start, records):
    """The guidance flown by a vehicle that follows its reference exactly (core/guidance_check.py): per step of
    dt the odometry of a level vehicle at (x, y, z) with heading psi, surge speed u, heave w and yaw rate r, the
    guidance's answer (guidance_step), and the vehicle given this step's reference (psi_d, u_d, z_d, z_dot_d,
    r_d) and moved over ground by u_d along psi_d for dt. start: (x, y, z, psi, u) [m, m, m, rad, m/s; NED];
    records: the route's (arrival_t, miss_d, arrival_d), written in place. Returns the GuidanceState at the end
    (the route complete, or n steps flown)."""
    arrival_t, miss_d, arrival_d = records
    x, y, z, psi, u = start
    w = 0.0
    r = 0.0
    for k in range(n):
        nav = (k * dt, x, y, z, 0.0, 0.0, psi, u, 0.0, w, 0.0, 0.0, r)
        gs, ref = guidance_step(gp, gs, nav, True, arrival_t, miss_d, arrival_d)
        if gs.complete:
            return gs
        psi, u, z, w, r = ref[0], ref[6], ref[3], ref[4], ref[1]
        x = x + dt * u * cos(psi)
        y = y + dt * u * sin(psi)
    return gs
