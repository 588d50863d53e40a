"""The closed loop in the core: plant + LOS guidance + controller at a fixed step, no ROS.

Per step k, in the order the ROS nodes follow in lock-step: the plant reports odometry at
t_k, guidance answers with the reference for t_k, the controller with the wrench for t_k,
and the plant integrates that wrench to t_{k+1} (`closed_loop`, the one loop of every run).
Logs are preallocated.
"""
import math
import operator
from dataclasses import dataclass, field

import numpy as np

from . import fastloop
from .control import DOFS, EFFORT_COLUMNS, effort_components
from .guidance import outcome_of
from .metrics import T_SETTLE, T_TRANSIENT, run_metrics
from .scenario import Scenario, make_allocator

NAV_FIELDS = ("t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
REF_FIELDS = ("psi_d", "r_d", "z_d", "z_dot_d", "u_d", "x_aim", "y_aim", "cross_track", "along_track", "target",
              "r_dot_d", "z_ddot_d", "u_dot_d")


@dataclass
class SimResult:
    t: np.ndarray                 # (K,) s
    nav: np.ndarray               # (K, 13) measured NavState rows (NAV_FIELDS)
    nav_true: np.ndarray          # (K, 13) true state
    ref: np.ndarray               # (K, 13) REF_FIELDS
    tau: np.ndarray               # (K, 6) FRD wrench
    error: np.ndarray             # (K, 3) x~ per DOF (surge, heave, yaw)
    s: np.ndarray                 # (K, 3)
    d_hat: np.ndarray             # (K, 3)
    B: np.ndarray                 # (K, 3, 5)
    saturated: np.ndarray         # (K, 3) bool
    arrivals: list = field(default_factory=list)    # [(t, waypoint index)] reached
    complete: bool = False                          # the route finished (every waypoint reached or missed)
    misses: list = field(default_factory=list)      # [(waypoint index, miss distance [m])]
    outliers: int = 0
    circling: bool = False
    arrival_distances: list = field(default_factory=list)   # [(waypoint index, distance as reached [m])]
    thrust_cmd: np.ndarray | None = None      # (K, m) thrust commands [N] (actuation: thrusters)
    fin_cmd: np.ndarray | None = None         # (K, k) fin angle commands [rad] (actuation: thrusters_and_fins)
    fin_angle: np.ndarray | None = None       # (K, k) the fins' angles at each sample [rad]
    tau_achieved: np.ndarray | None = None    # (K, 6) the wrench B f the allocation makes (FRD)
    effort_columns: tuple = EFFORT_COLUMNS["heave"]   # tau's columns of the surge, depth, heading commands
    route: tuple | None = None    # (waypoints (n, 3) NED, acceptance radius [m]) the run flew, for the judgement
    nav_cov: np.ndarray | None = None   # (K, 15, 15) the navigation filter's covariance (nav_filter.STATE), if used
    nav_counts: dict | None = None      # {input: (accepted, gated, non-finite, out of time)}, {"sensor <name>":
                                        # (readings, dropouts)}

    @property
    def nav_var(self):
        """(K, 15) the navigation filter's variances, or None."""
        return None if self.nav_cov is None else np.diagonal(self.nav_cov, axis1=1, axis2=2)

    @property
    def outcome(self):
        return outcome_of(self.complete, len(self.misses))

    @property
    def truth(self):
        """The true state where it differs from the odometry (noise), else None: then the odometry is the truth."""
        return None if self.nav_true is None or np.array_equal(self.nav_true, self.nav) else self.nav_true

    def metrics(self, t_transient=T_TRANSIENT, t_settle=T_SETTLE):
        """core/metrics.py's run_metrics: judged on the true state where it differs from the odometry."""
        return run_metrics(self.t, self.error, self.tau[:, list(self.effort_columns)], self.saturated, self.ref[:, 7],
                           self.arrivals, self.complete, t_transient, self.misses, self.outliers, self.circling,
                           self.nav[:, [4, 5, 3]], self.ref[:, 9], t_settle, self.arrival_distances,
                           effort_components(self.effort_columns), self.nav, self.truth, self.tau, self.route)


def closed_loop(plant, guidance, controller, n, record, drive=None, measure=None):
    """The loop of every run (simulate, simulate_hold, simulate_batch), in the order the ROS nodes
    follow in lock-step: per step k the plant reports odometry, the guidance answers with the
    reference, the controller with the wrench, `record(k, nav, ref, out)` logs them and returns
    True when the run is over, and the plant integrates the wrench to t_{k+1} (`drive(tau)`,
    default plant.step: with thrusters, the allocated thrust). measure: the odometry (default
    plant.measure; with navigation in the loop the filter's estimate). Returns the steps taken."""
    drive = drive or plant.step
    measure = measure or plant.measure
    for k in range(n):
        nav = measure()
        ref = guidance.update(nav)
        out = controller.step(nav, ref)
        if record(k, nav, ref, out) or k + 1 == n:
            return k + 1
        drive(out.tau)
    return n


def simulate(scenario: Scenario | None = None, t_max=None, objects=None, fast=True):
    """Run a scenario until the mission completes or t_max [s] (default: the plant's t_max).
    fast: one kernel call (core/fastloop.py) where it applies, the same numbers as the objects'
    loop (fast=False)."""
    scenario = scenario or Scenario.from_params_file()
    plant, guidance, controller = objects or scenario.build()
    t_max = scenario.plant["t_max"] if t_max is None else t_max
    n = int(math.floor(t_max / plant.dt + 1e-9)) + 1
    navigator = scenario.navigator(plant)
    alloc = make_allocator(scenario.allocator) if plant.bank is not None else None   # thruster_allocator's
    if fast and navigator is None and fastloop.applies(plant, guidance, controller, alloc):
        logs = fastloop.run(plant, guidance, controller, n, alloc=alloc)
        if logs is not None:         # else a non-finite state or law: the objects run and raise
            res = _fast_result(logs, guidance)
            res.effort_columns = EFFORT_COLUMNS[controller.cfg.depth_control]
            return res
    # preallocated row logs (plain lists: a row store is ~50 ns, a numpy row assignment ~1 us)
    navs, trues, refs, outs = [None] * n, [None] * n, [None] * n, [None] * n
    noisy = plant.noise.active
    variances = [None] * n
    allocs = [None] * n

    def record(k, nav, ref, out):
        navs[k], refs[k], outs[k] = nav, ref, out
        if navigator is not None:      # the truth its sensors sampled this step
            trues[k], variances[k] = navigator.truth, navigator.ekf.P.copy()
        else:
            trues[k] = plant.true_nav() if noisy else nav
        if alloc is not None:           # what thruster_allocator answers to this step's cmd_wrench
            allocs[k] = alloc.allocate(out.tau, nav.u)
            last[0] = allocs[k][0]
            if plant.fin_bank is not None:
                angles[k] = plant.fin_bank.delta.copy()
        return ref.complete
    angles = [None] * n
    last = [None]
    drive = None if alloc is None else (lambda tau: plant.step_thrust(last[0]))
    K = closed_loop(plant, guidance, controller, n, record, drive, navigator and navigator.measure)
    res = _result(navs[:K], trues[:K], refs[:K], outs[:K], guidance)
    res.effort_columns = EFFORT_COLUMNS[controller.cfg.depth_control]
    if navigator is not None:
        res.nav_cov = np.array(variances[:K])
        res.nav_counts = {**{i.name: (i.accepted, i.gated, i.non_finite, i.out_of_time)
                             for i in navigator.ekf.inputs.values()},
                          **{f"sensor {k}": v for k, v in navigator.suite.counts().items()}}
    if alloc is not None:
        m = len(alloc.thrusters)
        cmds = np.array([a[0] for a in allocs[:K]])
        res.thrust_cmd, res.tau_achieved = cmds[:, :m], np.array([a[1] for a in allocs[:K]])
        if plant.fin_bank is not None:
            res.fin_cmd, res.fin_angle = cmds[:, m:], np.array(angles[:K])
    return res


def _fast_result(logs, guidance):
    """A SimResult from core/fastloop.py's logs (with thrusters: the commands, the wrench they make, and with
    fins their angles, as the objects' loop records them)."""
    nav, nav_true, ref, tau, dof, B, cmd, made, angle = logs
    res = SimResult(t=nav[:, 0].copy(), nav=nav, nav_true=nav_true, ref=ref, tau=tau, error=dof[:, 0::4].copy(),
                    s=dof[:, 1::4].copy(), d_hat=dof[:, 2::4].copy(), B=B, saturated=dof[:, 3::4] > 0.5,
                    arrivals=list(guidance.arrivals), complete=guidance.complete, misses=list(guidance.misses),
                    outliers=int(guidance.outliers), circling=bool(guidance.circling),
                    arrival_distances=list(guidance.arrival_distances), route=route_of(guidance))
    if cmd is not None:
        m = cmd.shape[1] - (0 if angle is None else angle.shape[1])
        res.thrust_cmd, res.tau_achieved = cmd[:, :m].copy(), made
        if angle is not None:
            res.fin_cmd, res.fin_angle = cmd[:, m:].copy(), angle
    return res


def route_of(guidance):
    """(waypoints (n, 3), the sphere radius) of a guidance object, for the track's judgement."""
    return np.array(guidance.wps, dtype=float).reshape(-1, 3), float(getattr(guidance, "sphere_radius", guidance.R))


def _result(navs, trues, refs, outs, guidance):
    """The logged rows as arrays (one C-level conversion per array)."""
    K = len(navs)
    nav_arr = np.array(navs, dtype=float).reshape(K, 13)
    get_ref = operator.attrgetter(*REF_FIELDS)
    per_dof = [[o.dofs[name] for o in outs] for name in DOFS]          # 3 x K DofStates

    def field(i):
        return np.array([[row[i] for row in col] for col in per_dof], dtype=float).T.reshape(K, 3)
    return SimResult(
        t=nav_arr[:, 0].copy(), nav=nav_arr, nav_true=np.array(trues, dtype=float).reshape(K, 13),
        ref=np.array([get_ref(r) for r in refs], dtype=float).reshape(K, len(REF_FIELDS)),
        tau=np.array([o.tau for o in outs], dtype=float).reshape(K, 6),
        error=field(0), s=field(1), d_hat=field(2),
        B=np.array([[row.B for row in col] for col in per_dof], dtype=float).transpose(1, 0, 2).reshape(K, 3, -1),
        saturated=field(5) > 0.5,
        arrivals=list(guidance.arrivals), complete=guidance.complete, misses=list(guidance.misses),
        outliers=int(guidance.outliers), circling=bool(guidance.circling),
        arrival_distances=list(guidance.arrival_distances), route=route_of(guidance) if hasattr(guidance, "wps") else None)


def simulate_hold(scenario: Scenario, reference, t_end, objects=None):
    """Station keeping: the plant and controller of `scenario` holding a fixed `reference`
    (a guidance Reference) for t_end seconds, without guidance. Returns the SimResult."""
    plant, _, controller = objects or scenario.build()
    n = int(math.floor(t_end / plant.dt + 1e-9)) + 1
    navs, outs = [None] * n, [None] * n

    class _Hold:
        @staticmethod
        def update(nav):
            return reference

    def record(k, nav, ref, out):
        navs[k], outs[k] = nav, out
        return False
    closed_loop(plant, _Hold, controller, n, record)

    class _Still:    # the hold is complete when its time is up (its last sample, like a route's, ends it)
        arrivals, complete, misses, outliers, circling, arrival_distances = [], True, [], 0, False, []
    res = _result(navs, navs, [reference] * n, outs, _Still)
    res.effort_columns = EFFORT_COLUMNS[controller.cfg.depth_control]
    return res
