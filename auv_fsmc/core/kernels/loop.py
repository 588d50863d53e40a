"""The closed loop of one vehicle (core/simulator.py's closed_loop, with
plant, guidance and controller as the kernels they call), for a compiled run: the same per-step
order (odometry at t_k, reference, wrench, RK4 to t_{k+1}) and the same equations, held in
explicit state instead of objects. The model is the binding's (kernels/rebind.py: `deriv`,
`odometry`, `stiffness_bound`): the paper model, or the 6-DOF model without lifting surfaces
(its bound the cheap one, then the tight one where the cheap one asks for sub-steps, as the
plant does). core/fastloop.py builds the arguments from a Scenario's objects and turns the logs
into a SimResult (fastloop.applies says when).

Random streams (odometry noise, a Gauss-Markov current) come in as the rows they would draw.
guid = (GuidanceParams, GuidanceState, arrival_t, miss_d, arrival_d): the guidance is los.py's guidance_step,
ctrl = (ControlParams, ControlState): the controller is controller.py's control_step, both the objects' own.
Returns (steps, status, the GuidanceState, the ControlState, clipped, substeps, x); status 0, or 1 when the
state or the law went non-finite (the caller then re-runs the objects, which raise).
"""
from .integrate import rk4
from .controller import control_step
from .los import guidance_step
from .paper import current_step, disturbance_at, noisy_odometry, substeps_for
from .prims import clip, isfinite, put, put_rows, rows

MAX_SUBSTEPS = 10_000


def plant_advance(t, x, dt, tc, dist, vc, still, p, max_substeps):
    """The model from t to t + dt with the wrench tc held (core/plant.py's step): RK4 in as many equal sub-steps
    as the model's stiffness bound asks at the held force |tc| + |d(t)| (_substeps). Returns (x, sub-steps)."""
    d0 = disturbance_at(dist, t)
    force = (abs(tc[0]) + abs(d0[0]), abs(tc[1]) + abs(d0[1]), abs(tc[2]) + abs(d0[2]),
             abs(tc[3]) + abs(d0[3]), abs(tc[4]) + abs(d0[4]), abs(tc[5]) + abs(d0[5]))
    nsub = int(substeps_for(stiffness_bound(x, vc, force, p) * dt, max_substeps))  # noqa: F821  (the model's)
    h = dt / nsub
    for j in range(nsub):
        x = rk4(t + j * h, x, h, (tc, dist, vc, still, p))
    return x, nsub


def mission_loop(n, plant, current, noise, guid, ctrl, logs):
    x, t0, dt, p, tau_max, dist, still0 = plant
    vc, gm_on, mu, sigma_c, mean, normals_c = current
    noise_on, sd, normals_n = noise
    gp, gs, arrival_t, miss_d, arrival_d = guid        # los.py's GuidanceParams and GuidanceState, the records
    cp, cs = ctrl                   # controller.py's ControlParams and ControlState
    nav_log, true_log, ref_log, tau_log, dof_log, B_log = logs
    clipped, substeps, t = 0, 0, t0
    still = still0
    ROW = rows(12, 0.0)
    for k in range(n):
        # -- plant_sim: the odometry at t_k (core/plant.py, core/disturbances.py's OdometryNoise)
        true = odometry(t, x)  # noqa: F821  (the binding's model)
        nav = noisy_odometry(true, sd, normals_n[k]) if noise_on else true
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
            return k, 1, gs, cs, clipped, substeps, x
        put(nav_log, k, nav)
        put(true_log, k, true)
        put(ref_log, k, (psi_d, r_d, z_d, z_dot_d, u_d, x_aim, y_aim, cross, along, target * 1.0, r_dot_d, z_ddot_d,
                         u_dot_d))
        put(tau_log, k, tau)
        put(dof_log, k, ROW)
        put_rows(B_log, k, cs.B, 3)
        if gs.complete or k + 1 == n:
            return k + 1, 0, gs, cs, clipped, substeps, x
        # -- plant_sim: RK4 to t_{k+1} with the wrench held (core/plant.py's step)
        tc = (clip(tau[0], -tau_max[0], tau_max[0]), clip(tau[1], -tau_max[1], tau_max[1]),
              clip(tau[2], -tau_max[2], tau_max[2]), clip(tau[3], -tau_max[3], tau_max[3]),
              clip(tau[4], -tau_max[4], tau_max[4]), clip(tau[5], -tau_max[5], tau_max[5]))
        if tc[0] != tau[0] or tc[1] != tau[1] or tc[2] != tau[2] or tc[3] != tau[3] or tc[4] != tau[4] \
                or tc[5] != tau[5]:
            clipped += 1
        x, nsub = plant_advance(t, x, dt, tc, dist, vc, still, p, MAX_SUBSTEPS)
        substeps += nsub - 1
        if not (isfinite(x[0]) and isfinite(x[1]) and isfinite(x[2]) and isfinite(x[3]) and isfinite(x[4])
                and isfinite(x[5]) and isfinite(x[6]) and isfinite(x[7])):
            return k + 1, 1, gs, cs, clipped, substeps, x
        if gm_on:           # the current's Gauss-Markov step (core/disturbances.py's Current.advance)
            gc = normals_c[k]
            vc = current_step(vc, mean, mu, sigma_c, dt, True, gc[0], gc[1])
            still = False
        t = t0 + (k + 1) * dt
    return n, 0, gs, cs, clipped, substeps, x
