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
`simulate(scenarios[j])`, shared among forked processes (`workers`: every CPU by default) that write
into the batch's arrays in shared memory; `compiled=False` steps the numpy batch.
"""
import math
import mmap
import multiprocessing
import os
import traceback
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


def simulate_batch(scenarios, t_max=None, full=False, objects=None, compiled=None, workers=None):
    """Run `scenarios` (a list of Scenario) as one batch; see the module docstring. compiled
    (default: when numba is the kernels' binding, core/kernels): each vehicle through the
    compiled loop of core/fastloop.py instead, so vehicle j is exactly simulate(scenarios[j]), on `workers`
    processes (workers_for: default every CPU; 1 in a process that is one of many already, as a campaign's).
    Navigation in the loop (nav_sensors.enabled) is not batched: a ConfigError says so."""
    workers_for(workers, max(len(scenarios), 1))        # a bad value is refused whichever engine runs
    if any(s.navigation for s in scenarios):
        raise ConfigError("nav_sensors.enabled = true is not allowed in a batch: run each scenario through "
                          "core.simulator.simulate (the filter runs per vehicle)")
    if compiled is None:
        compiled = objects is None and kernels.scalar_name() == "numba"
    if compiled:
        res = _one_by_one(scenarios, t_max, full, workers)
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


def workers_for(workers, n_vehicles):
    """The processes a compiled batch of n_vehicles runs on: `workers`, or (None) every CPU this process may
    use; at most one per vehicle; 1: this process alone, as in a daemonic process (a process pool's worker),
    which multiprocessing does not let have children."""
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ValueError(f"workers = {workers!r} is not allowed: must be an integer >= 1, or None (every CPU)")
    if multiprocessing.current_process().daemon:
        return 1
    return max(1, min(workers, n_vehicles))


def _shared_zeros(shape, dtype=float):
    """np.zeros(shape, dtype) in an anonymous shared mapping: what a forked worker writes, its parent reads."""
    dtype, count = np.dtype(dtype), int(np.prod(shape))
    return np.frombuffer(mmap.mmap(-1, max(count, 1) * dtype.itemsize), dtype=dtype, count=count).reshape(shape)


class _Unfit(Exception):
    """A vehicle whose objects the compiled loop does not fly (fastloop.applies): the numpy batch runs."""


class _NonFinite(Exception):
    def __init__(self, j):
        super().__init__(j)
        self.j = j


def _one_by_one(scenarios, t_max, full, workers=1):
    """The batch's logs from each vehicle's compiled run (core/fastloop.py), written into the
    batch's arrays through one reused set of log buffers per process (None where a vehicle's objects do not
    fit the compiled loop: then the numpy batch runs). With more than one worker (workers_for) the vehicles
    after the first are shared among forked processes, which write into the same arrays (shared memory):
    each vehicle's run is the same whichever process flies it."""
    check_batch(scenarios)
    first = scenarios[0].build()
    if not fastloop.applies(*first):
        return None
    N = len(scenarios)
    t_max = scenarios[0].plant["t_max"] if t_max is None else t_max
    n = int(math.floor(t_max / first[0].dt + 1e-9)) + 1
    nsets = len(first[2].cfg.centres)
    w = workers_for(workers, N)

    def zeros(shape, dtype=float):
        """Zeros of shape (..., N) laid out vehicle by vehicle (a view of (N, ...)): a vehicle's logs are one block
        of memory, which its process alone touches (shared memory where there are workers)."""
        store = (_shared_zeros if w > 1 else np.zeros)((shape[-1],) + tuple(shape[:-1]), dtype)
        return np.moveaxis(store, 0, -1)

    error, tau, sat = zeros((n, 3, N)), zeros((n, 3, N)), zeros((n, 3, N), dtype=bool)
    cross, target = zeros((n, N)), zeros((n, N))
    fl = {"nav": zeros((n, 13, N)), "nav_true": zeros((n, 13, N)), "tau6": zeros((n, 6, N))}
    if full:
        fl.update({"ref": zeros((n, len(REF_FIELDS), N)), "s": zeros((n, 3, N)), "d_hat": zeros((n, 3, N)),
                   "B": zeros((n, 3, nsets, N))})
    out = (error, tau, sat, cross, target, fl)
    done = {}
    try:
        # the first vehicle here: the compiled loop is loaded before any fork, and the workers inherit it
        done.update(_fly(scenarios, [0], n, nsets, full, out, first))
        rest = np.arange(1, N)
        if w == 1 or rest.size < 2:
            done.update(_fly(scenarios, rest, n, nsets, full, out))
        else:
            done.update(_fly_forked(scenarios, np.array_split(rest, min(w, rest.size)), n, nsets, full, out))
    except _Unfit:
        return None
    except _NonFinite as exc:       # the objects' run raises what it always raised
        simulate(scenarios[exc.j], t_max, objects=scenarios[exc.j].build(), fast=False)
        raise ArithmeticError(f"scenario {exc.j}: the compiled run went non-finite, the objects' did not") from None
    steps = np.array([done[j][0] for j in range(N)], dtype=int)
    records = [done[j][1] for j in range(N)]
    longest = int(np.argmax(steps))
    Kmax = int(steps[longest])
    t = fl["nav"][:Kmax, 0, longest].copy()     # every vehicle's clock is the same: the longest run's is the batch's
    return BatchResult(t=t, steps=steps, error=error[:Kmax], tau=tau[:Kmax], saturated=sat[:Kmax],
                       cross_track=cross[:Kmax], target=target[:Kmax], arrivals=[r[0] for r in records],
                       complete=np.array([r[3] for r in records]), misses=[r[1] for r in records],
                       outliers=np.array([r[4] for r in records]), circling=np.array([r[5] for r in records]),
                       arrival_distances=[r[2] for r in records], nav=fl["nav"][:Kmax], nav_true=fl["nav_true"][:Kmax],
                       tau6=fl["tau6"][:Kmax], route=route_of(first[1]),
                       full={key: v[:Kmax] for key, v in fl.items()} if full else None)


def _fly(scenarios, indices, n, nsets, full, out, objects=None):
    """Fly vehicles `indices` through the compiled loop into the batch's arrays `out`, each from its scenario's
    objects (built here, or `objects` for a single vehicle): {j: (steps, the route's record)}; _Unfit where a
    vehicle's objects do not fit the compiled loop, _NonFinite(j) where vehicle j's compiled run went
    non-finite."""
    error, tau, sat, cross, target, fl = out
    buffers = fastloop.log_buffers(n, nsets)
    cols = list(EFFORT_COLUMNS["heave"])
    done = {}
    for j in indices:
        j = int(j)
        plant, guidance, controller = objects or scenarios[j].build()
        if not fastloop.applies(plant, guidance, controller):
            raise _Unfit(j)
        logs = fastloop.run(plant, guidance, controller, n, "numba", buffers)
        if logs is None:
            raise _NonFinite(j)
        nav, nav_true, ref, tau6, dof, B = logs[:6]
        K = len(nav)
        error[:K, :, j], tau[:K, :, j] = dof[:, 0::4], tau6[:, cols]
        sat[:K, :, j] = dof[:, 3::4] > 0.5
        cross[:K, j], target[:K, j] = ref[:, 7], ref[:, 9]
        kept = (("nav", nav), ("nav_true", nav_true), ("tau6", tau6)) + ((("ref", ref), ("B", B)) if full else ())
        for key, v in kept:
            fl[key][:K, ..., j] = v
        if full:
            fl["s"][:K, :, j], fl["d_hat"][:K, :, j] = dof[:, 1::4], dof[:, 2::4]
        done[j] = (K, (guidance.arrivals, guidance.misses, guidance.arrival_distances, guidance.complete,
                       guidance.outliers, guidance.circling))
    return done


def _fly_forked(scenarios, chunks, n, nsets, full, out):
    """_fly on each chunk in a forked process (the scenarios and the shared arrays inherited, not pickled); the
    route's records come back through a pipe. A worker that fails raises here with its traceback."""
    ctx = multiprocessing.get_context("fork")
    procs = []
    for chunk in chunks:
        recv, send = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_worker, args=(send, scenarios, chunk, n, nsets, full, out), daemon=True)
        p.start()
        send.close()
        procs.append((p, recv))
    done, failed = {}, []
    for p, recv in procs:
        try:
            kind, value = recv.recv()
        except EOFError:
            kind, value = "error", "the worker died without a word"
        recv.close()
        p.join()
        if kind == "ok":
            done.update(value)
        else:
            failed.append((kind, value, p.exitcode))
    for kind, value, _ in failed:
        if kind == "unfit":
            raise _Unfit(value)
    for kind, value, _ in failed:
        if kind == "nonfinite":
            raise _NonFinite(value)
    if failed:
        _, value, code = failed[0]
        raise RuntimeError(f"a batch worker failed (exit code {code}):\n{value}")
    return done


def _worker(send, scenarios, chunk, n, nsets, full, out):
    try:
        send.send(("ok", _fly(scenarios, chunk, n, nsets, full, out)))
    except _Unfit as exc:
        send.send(("unfit", exc.args[0]))
    except _NonFinite as exc:
        send.send(("nonfinite", exc.j))
    except BaseException:
        send.send(("error", traceback.format_exc()))
    finally:
        send.close()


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

