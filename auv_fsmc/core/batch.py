"""Many vehicles stepped together: the one-vehicle plant, guidance and controller code, with
every per-vehicle quantity an array (N,).

A campaign's missions share the route, the vehicle, dt and the controller mode, and differ in
disturbances, currents, model mismatch, initial offsets, noise and seeds; they run as one batch.
Each vehicle keeps its own random streams, so vehicle j of a batch flies the mission that
`simulate(scenarios[j])` flies (to rounding: numpy's and math's transcendental functions may
differ in the last bit, and the discontinuous sgn law can amplify that). Each vehicle's log ends
at the step where its mission completes, as in `simulate`; the batch runs until all are done.
With numba installed (core/kernels) the vehicles run one by one through the compiled loop
instead (core/fastloop.py, faster than the numpy batch), so vehicle j's run is exactly
`simulate(scenarios[j])`; `compiled=False` steps the numpy batch.
"""
import math
from dataclasses import dataclass, replace

import numpy as np

from . import fastloop, kernels
from .control import DOFS, EFFORT_COLUMNS, DofGains, DofModel, SlidingModeController
from .errors import ConfigError
from .metrics import T_SETTLE, T_TRANSIENT, run_metrics
from .ops import ArrayOps, stack
from .plant import Plant
from .scenario import make_guidance
from .simulator import NAV_FIELDS, REF_FIELDS, SimResult, closed_loop, route_of, simulate

_SHARED_PLANT = ("model", "vehicle_file", "dt", "t_max", "disturbance", "actuation")


_NODE = {"plant": "plant_sim", "guidance": "los_guidance", "controller": "fsmc_controller"}


def _same(scenarios, what, keys=None):
    first = getattr(scenarios[0], what)
    for i, sc in enumerate(scenarios[1:], 1):
        other = getattr(sc, what)
        for key in keys or first:
            if other[key] != first[key]:
                raise ConfigError(f"a batch needs the same {_NODE[what]}.{key} for all scenarios: scenario 0 has "
                                  f"{first[key]!r}, scenario {i} has {other[key]!r}")


def stack_configs(cfgs):
    """N controller configurations (same mode and fuzzy sets) as one, with per-vehicle arrays
    wherever the gains or model estimates differ."""
    c0 = cfgs[0]
    gains = {d: DofGains(*(stack([getattr(c.gains[d], f) for c in cfgs]) for f in ("lam", "k", "phi", "theta",
                                                                                      "tau_max", "d_max")))
             for d in c0.dofs}
    model = {d: DofModel(*(stack([getattr(c.model[d], f) for c in cfgs]) for f in ("m", "X", "c"))) for d in c0.dofs}
    return replace(c0, gains=gains, model=model)


def check_batch(scenarios):
    """ConfigError unless `scenarios` can run as one batch (the module docstring)."""
    _same(scenarios, "guidance")
    _same(scenarios, "plant", _SHARED_PLANT)
    if scenarios[0].plant["actuation"] != "wrench":
        raise ConfigError(f"plant_sim.actuation = {scenarios[0].plant['actuation']!r} is not allowed in a batch: the "
                          "batch engine applies the wrench (simulate() flies thrusters one vehicle at a time)")
    if scenarios[0].controller["depth_control"] != "heave":
        raise ConfigError("fsmc_controller.depth_control = 'pitch' is not allowed in a batch: the batch engine steps "
                          "the paper model, which does not pitch (simulate() flies it one vehicle at a time)")
    if scenarios[0].plant["model"] != "paper":
        raise ConfigError(f"plant_sim.model = {scenarios[0].plant['model']!r} is not allowed in a batch: "
                          "the batch engine steps the paper model")
    _same(scenarios, "controller", ("mode", "fuzzy.centres", "fuzzy.sigma", "fuzzy.leakage", "max_adapt_dt",
                                    "attitude_control", "roll.setpoint", "pitch.setpoint"))


def build_batch(scenarios):
    """(plant, guidance, controller) stepping all `scenarios` at once."""
    check_batch(scenarios)
    singles = [sc.build() for sc in scenarios]
    plant = Plant.stacked([p for p, _, _ in singles])
    g = scenarios[0].guidance
    guidance = make_guidance(g, n=len(scenarios))
    controller = SlidingModeController(stack_configs([c.cfg for _, _, c in singles]), xp=ArrayOps)
    return plant, guidance, controller


@dataclass
class BatchResult:
    """Logs of a batch, laid out (step, component, vehicle); vehicle j's run is its first steps[j] steps."""
    t: np.ndarray            # (K,) s
    steps: np.ndarray        # (N,) steps logged per vehicle
    error: np.ndarray        # (K, 3, N)
    tau: np.ndarray          # (K, 3, N) the body wrench's X, Z, N (FRD)
    saturated: np.ndarray    # (K, 3, N)
    cross_track: np.ndarray  # (K, N)
    target: np.ndarray       # (K, N) the waypoint approached
    arrivals: list           # per vehicle: [(t, waypoint index)]
    complete: np.ndarray     # (N,) bool
    misses: list = None      # per vehicle: [(waypoint index, miss distance)]
    outliers: np.ndarray = None   # (N,)
    circling: np.ndarray = None   # (N,) bool
    arrival_distances: list = None   # per vehicle: [(waypoint index, distance as reached)]
    nav: np.ndarray = None       # (K, 13, N) odometry (NAV_FIELDS)
    nav_true: np.ndarray = None  # (K, 13, N) the true state
    tau6: np.ndarray = None      # (K, 6, N) the body wrench (FRD)
    route: tuple = None          # (waypoints (n, 3), R): the route every vehicle flew
    full: dict | None = None  # with full=True also: ref, s, d_hat, B

    def __len__(self):
        return len(self.steps)

    def metrics(self, j, t_transient=T_TRANSIENT, t_settle=T_SETTLE):
        """The metrics of vehicle j, computed by the same function as a single run's."""
        K = self.steps[j]
        nav, true = self.nav[:K, :, j], self.nav_true[:K, :, j]
        return run_metrics(self.t[:K], self.error[:K, :, j], self.tau[:K, :, j], self.saturated[:K, :, j],
                           self.cross_track[:K, j], self.arrivals[j], bool(self.complete[j]), t_transient,
                           self.misses[j], int(self.outliers[j]), bool(self.circling[j]), nav[:, [4, 5, 3]],
                           self.target[:K, j], t_settle, self.arrival_distances[j], nav=nav,
                           truth=None if np.array_equal(nav, true) else true, wrench=self.tau6[:K, :, j],
                           route=self.route)

    def result(self, j):
        """Vehicle j's run as a SimResult (needs full=True)."""
        if self.full is None:
            raise ValueError("simulate_batch(..., full=True) keeps the logs that a SimResult needs")
        K, f = self.steps[j], self.full
        return SimResult(t=self.t[:K].copy(), nav=self.nav[:K, :, j], nav_true=self.nav_true[:K, :, j],
                         ref=f["ref"][:K, :, j], tau=self.tau6[:K, :, j], error=self.error[:K, :, j],
                         s=f["s"][:K, :, j], d_hat=f["d_hat"][:K, :, j], B=f["B"][:K, :, :, j],
                         saturated=self.saturated[:K, :, j], arrivals=self.arrivals[j],
                         complete=bool(self.complete[j]), misses=self.misses[j], outliers=int(self.outliers[j]),
                         circling=bool(self.circling[j]), arrival_distances=self.arrival_distances[j],
                         route=self.route)


def simulate_batch(scenarios, t_max=None, full=False, objects=None, compiled=None):
    """Run `scenarios` (a list of Scenario) as one batch; see the module docstring. compiled
    (default: when numba is the kernels' binding, core/kernels): each vehicle through the
    compiled loop of core/fastloop.py instead, so vehicle j is exactly simulate(scenarios[j]).
    Navigation in the loop (nav_sensors.enabled) is not batched: a ConfigError says so."""
    if any(s.navigation for s in scenarios):
        raise ConfigError("nav_sensors.enabled = true is not allowed in a batch: run each scenario through "
                          "core.simulator.simulate (the filter runs per vehicle)")
    if compiled is None:
        compiled = objects is None and kernels.scalar_name() == "numba"
    if compiled:
        res = _one_by_one(scenarios, t_max, full)
        if res is not None:
            return res
    plant, guidance, controller = objects or build_batch(scenarios)
    N = len(scenarios)
    t_max = scenarios[0].plant["t_max"] if t_max is None else t_max
    n = int(math.floor(t_max / plant.dt + 1e-9)) + 1
    # np.zeros, not np.empty: numpy advises huge pages for large np.empty arrays, and on this
    # machine the first write to such pages costs 4-7x more (measured in docs/benchmarks.md)
    t = np.zeros(n)
    error, tau, sat = np.zeros((n, 3, N)), np.zeros((n, 3, N)), np.zeros((n, 3, N), dtype=bool)
    cross, target = np.zeros((n, N)), np.zeros((n, N))
    logs = {"nav": np.zeros((n, 13, N)), "nav_true": np.zeros((n, 13, N)), "tau6": np.zeros((n, 6, N))}
    if full:
        logs.update({"ref": np.zeros((n, len(REF_FIELDS), N)), "s": np.zeros((n, 3, N)), "d_hat": np.zeros((n, 3, N)),
                     "B": np.zeros((n, 3, len(controller.cfg.centres), N))})
    steps = np.full(N, n)
    done = np.zeros(N, dtype=bool)

    def record(k, nav, ref, out):
        t[k] = nav.t
        for i, (d, c) in enumerate(zip(DOFS, (0, 2, 5))):      # the body wrench's X, Z, N (eq. 3)
            st = out.dofs[d]
            error[k, i], tau[k, i], sat[k, i] = st.error, out.tau[c], st.saturated
        cross[k], target[k] = ref.cross_track, ref.target
        _log(logs, k, nav, plant.true_nav() if plant.noise.active else nav, ref, out, full)
        newly = ref.complete & ~done
        steps[newly] = k + 1
        done[:] = done | newly
        return bool(done.all())
    K = closed_loop(plant, guidance, controller, n, record)
    steps = np.minimum(steps, K)
    return BatchResult(t=t[:K], steps=steps, error=error[:K], tau=tau[:K], saturated=sat[:K], cross_track=cross[:K],
                       target=target[:K],
                       arrivals=[guidance.arrivals_of(j) for j in range(N)], complete=done,
                       misses=[guidance.misses_of(j) for j in range(N)], outliers=np.array(guidance.outliers),
                       circling=np.array(guidance.circling),
                       arrival_distances=[guidance.arrival_distances_of(j) for j in range(N)],
                       nav=logs["nav"][:K], nav_true=logs["nav_true"][:K], tau6=logs["tau6"][:K],
                       route=route_of(guidance), full={key: v[:K] for key, v in logs.items()} if full else None)


def _one_by_one(scenarios, t_max, full):
    """The batch's logs from each vehicle's compiled run (core/fastloop.py), written into the
    batch's arrays through one reused set of log buffers (None where a vehicle's objects do not
    fit the compiled loop: then the numpy batch runs)."""
    check_batch(scenarios)
    objs = [sc.build() for sc in scenarios]
    if not all(fastloop.applies(*o) for o in objs):
        return None
    N = len(scenarios)
    t_max = scenarios[0].plant["t_max"] if t_max is None else t_max
    n = int(math.floor(t_max / objs[0][0].dt + 1e-9)) + 1
    nsets = len(objs[0][2].cfg.centres)
    buffers = fastloop.log_buffers(n, nsets)
    t = np.zeros(n)
    error, tau, sat = np.zeros((n, 3, N)), np.zeros((n, 3, N)), np.zeros((n, 3, N), dtype=bool)
    cross, target = np.zeros((n, N)), np.zeros((n, N))
    fl = {"nav": np.zeros((n, 13, N)), "nav_true": np.zeros((n, 13, N)), "tau6": np.zeros((n, 6, N))}
    if full:
        fl.update({"ref": np.zeros((n, len(REF_FIELDS), N)), "s": np.zeros((n, 3, N)), "d_hat": np.zeros((n, 3, N)),
                   "B": np.zeros((n, 3, nsets, N))})
    steps, records, longest = np.zeros(N, dtype=int), [], 0
    cols = list(EFFORT_COLUMNS["heave"])
    for j, (sc, (plant, guidance, controller)) in enumerate(zip(scenarios, objs)):
        logs = fastloop.run(plant, guidance, controller, n, "numba", buffers)
        if logs is None:            # non-finite: the objects' run raises what it always raised
            simulate(sc, t_max, objects=sc.build(), fast=False)
            raise ArithmeticError(f"scenario {j}: the compiled run went non-finite, the objects' did not")
        nav, nav_true, ref, tau6, dof, B = logs[:6]
        K = steps[j] = len(nav)
        if K > longest:                 # every vehicle's clock is the same: the longest run's is the batch's
            t[:K], longest = nav[:, 0], K
        error[:K, :, j], tau[:K, :, j] = dof[:, 0::4], tau6[:, cols]
        sat[:K, :, j] = dof[:, 3::4] > 0.5
        cross[:K, j], target[:K, j] = ref[:, 7], ref[:, 9]
        kept = (("nav", nav), ("nav_true", nav_true), ("tau6", tau6)) + ((("ref", ref), ("B", B)) if full else ())
        for key, v in kept:
            fl[key][:K, ..., j] = v
        if full:
            fl["s"][:K, :, j], fl["d_hat"][:K, :, j] = dof[:, 1::4], dof[:, 2::4]
        records.append((guidance.arrivals, guidance.misses, guidance.arrival_distances, guidance.complete,
                        guidance.outliers, guidance.circling))
    Kmax = longest
    return BatchResult(t=t[:Kmax].copy(), steps=steps, error=error[:Kmax], tau=tau[:Kmax], saturated=sat[:Kmax],
                       cross_track=cross[:Kmax], target=target[:Kmax], arrivals=[r[0] for r in records],
                       complete=np.array([r[3] for r in records]), misses=[r[1] for r in records],
                       outliers=np.array([r[4] for r in records]), circling=np.array([r[5] for r in records]),
                       arrival_distances=[r[2] for r in records], nav=fl["nav"][:Kmax], nav_true=fl["nav_true"][:Kmax],
                       tau6=fl["tau6"][:Kmax], route=route_of(objs[0][1]),
                       full={key: v[:Kmax] for key, v in fl.items()} if full else None)


def _log(logs, k, nav, nav_true, ref, out, full):
    for row, src in ((logs["nav"][k], nav), (logs["nav_true"][k], nav_true)):
        for i, name in enumerate(NAV_FIELDS):
            row[i] = getattr(src, name)
    for i, v in enumerate(out.tau):
        logs["tau6"][k, i] = v
    if not full:
        return
    for i, name in enumerate(REF_FIELDS):
        logs["ref"][k, i] = getattr(ref, name)
    for i, d in enumerate(DOFS):
        st = out.dofs[d]
        logs["s"][k, i], logs["d_hat"][k, i] = st.s, st.d_hat
        for r, b in enumerate(st.B):
            logs["B"][k, i, r] = b

