"""`make bench`: the benchmark suite. Medians over repeats, each figure beside the same work
done naively in the same run (so the ratio holds on a noisy machine); results as JSON and a
markdown table in docs/benchmarks.md. Speed is claimed from here only, never from tests."""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from auv_fsmc.core import kernels  # noqa: E402
from auv_fsmc.core.batch import build_batch, simulate_batch, workers_for  # noqa: E402
from auv_fsmc.core.scenario import Scenario  # noqa: E402
from auv_fsmc.core.simulator import simulate  # noqa: E402
from auv_fsmc.study import campaign  # noqa: E402

RESULTS = []

FINDINGS = """## Findings behind the figures

- The equations of the paper-model loop are written once, as module-level functions on explicit
  state in mask style (`core/kernels`), and bound three ways from the same code objects: plain
  floats, numpy arrays (the batch) and numba. The plant, guidance and controller objects call
  them; `core/fastloop.py` runs a whole mission as one kernel call (`kernels/loop.py`). The
  CPython and numba bindings give the same numbers bit for bit here (tested on every paper study
  scenario and random campaign draws), once `math.hypot` and `** 0.5` were replaced by `sqrt`
  (numba's differ from CPython's in the last bit in 0.5 % and 0.1 % of random inputs); numpy's
  own exp, tanh and atan2 differ from the C library's in the last bit, so the numpy batch agrees
  to rounding.
- A node imports numba only if it calls a compiled kernel (kernels/jit.py compiles at a kernel's first call;
  kernels.numba_available asks importlib without importing): measured as processes, the paper's plant_sim,
  los_guidance and fsmc_controller 76 MiB resident each, against 141-143 MiB when every module that defines
  kernels imported numba; the REMUS's plant_sim and thruster_allocator, which call compiled steps, about 200.
- A numba call from Python costs what it takes to pass its arguments: the controller's ControlParams and
  ControlState (36 fields, tuples of tuples, eight arrays) took 8 us to pass in and 4 to hand back, against
  3.5 us for the law itself, so a numba step called with them was slower than CPython's. The controller
  object's law is one compiled call on two float64 buffers instead (core/control.py's FlatControlStep,
  kernels/flat.py): about 2.4 us to enter and step; the step's outputs as objects and their checks in
  Python take most of the rest (the row above). The controller node stays on CPython unless
  AUV_FSMC_KERNELS=numba: compiled, its latency fell from 0.173 to 0.160 ms p50 (three alternating pairs,
  2026-12-25; the rest is the adapter's Python, rclpy and DDS) while its process grew from 76 to 268 MiB
  resident (numba and the loaded entry) and a start without the cache compiles for about 10 s.
- The compiled loop takes about 1.1 us a step on the paper's FSMC mission (the kernel alone; the
  row includes the call's set-up and the SimResult). About 40 transcendental functions a step
  (RK4's four cos/sin pairs, the disturbance, five exp and a tanh per DOF, the guidance's
  angles) are most of it.
- The 6-DOF model (without lifting surfaces: the paper hull) has its kernels too
  (`kernels/six.py`: eq. 1-2 and both stiffness bounds): its mission as one call takes about
  3.3 us a step with numba (set-up included) against about 125 us for the objects, bit-identical.
  Its tight stiffness bound, written out as loops, equals the numpy matrix form it replaced to
  1e-12 and gave bit-identical REMUS runs; in CPython it costs some 30 us where the cheap bound
  asks for it (every REMUS step). With the compiled loop the study's 6-DOF campaign grew from 20
  to 200 runs per mode (800 missions in 4.8 s; 80 took 19.1 s).
- The REMUS 100 (thrusters and fins) and the paper vehicle on its thrusters fly the compiled mission loop
  (kernels/loop.py behind the allocator: `allocate`, `actuators_step`, the fins' mean angles put into the
  model's coefficients, `plant_step`), bit for bit as the objects on both bindings. For it the allocation's
  bounded case became a kernel (kernels/box_lsq.py, BVLS on Householder QR with column pivoting, in place of
  numpy's SVD least squares; no number of the study's page moved). The objects' loop keeps its earlier
  profile (cProfile of one disturbed survey, numba kernels: the controller about a third, the plant's step
  with the lags about 30 %, the guidance a fifth, the allocation an eighth); one numba call of a component's
  step from Python costs 8-18 us of unboxing, which is why the mission is one call.
  The actuators' steps now write into arrays the loop allocates once a run (`allocate_into`, `actuators_step`)
  and numba inlines them into the loop (bound_numba.py's `_INLINED`). What they cost was less the arrays than
  the calls: each passed its named tuples of arrays by value, every array incref'd and decref'd; the paper
  vehicle's allocation and four lags took 0.65 us a step called, 0.32 inlined (a numba loop of 1e5 steps).
  By hand after the change, alternating trees (min of 15 runs, log buffers reused): the paper vehicle on
  thrusters 1.9-2.1 us a step against 2.7 before, the REMUS 4.8-5.2 against 5.4-5.9; in one process,
  alternating twelve times (medians): the REMUS's loop 5.0 us with the logs reused, 5.3 with fresh logs, 5.7
  through `simulate` (its allocator, set-up and SimResult included; what the row times). The rows of this run
  (REMUS 11.2 us, paper on thrusters 2.9) fell on a slow stretch: the allocation row beside them took 10.7 us a
  call against 6.1 yesterday, and three re-runs of the two rows minutes later gave 6.4-11.3 and 2.8-5.2 us.
  So the 6 us target holds in one process and not in this row; the 2 us target is not met either way (the
  paper vehicle's RK4, guidance and law are 1.4 us of its step; its four lags' exp and the allocation the
  rest). Inlining plant_advance, RK4 and the model's deriv as well, or the controller's smc_dof and pitch
  kernels, moved nothing measurable (the REMUS 0.3 us faster, the paper vehicle 0.2 slower; tried and left);
  inlining every kernel made the loop's cold compile take over ten minutes.
- The controller is one `control_step` on named state (kernels/controller.py). Measured by hand beside the
  code before it (2026-12-24, alternating processes, ten pairs): the compiled paper mission 1.34 against 1.27
  us a step (median ratio 1.066), the CPython controller step about unchanged (paper 33 against 30-33 us,
  REMUS 45-47 against 48-53 us). A numba call of `control_step` from Python costs about 18 us (unboxing its
  two named tuples; the step itself is 0.6 us), so the nodes stay on the CPython binding. Two numbers of two
  copies loaded in one process are not comparable: whichever copy ran second was about 1.6x slower, whichever
  it was.
- The REMUS campaign (the study's disturbed survey, cut to 20 draws per mode here) runs each mission through
  the compiled loop; the guidance geometry check that every campaign batch runs first flies each draw as one
  kernel call too (kernels/loop.py's reference_loop: 200 REMUS draws in 0.4 s against 2.2 s for the numpy
  batch of the guidance it replaced, the same misses). `make study` flew the 800 missions in 21.6 s (258.9 s
  as objects, the page before).
- Four nodes in lock-step on the REMUS (thruster_allocator between the controller and the plant, thruster
  and fin commands as JointState) run at about half the paper's rate. A profile of one survey (cProfile,
  2,082 steps): 23 `spin_once` a step against the paper's 14 (the allocator's hop and its two outputs), the
  nodes' callbacks about half of the loop (adapters and core alike: the plant, guidance, controller and
  allocator callbacks each about a tenth, the recorder another), the core's objects about a sixth, and
  rclpy and DDS the rest. The 300x target needs the core compiled per message and fewer hops per step.
- The REMUS survey's step in CPython (349 us in this run's row, target 150) is three quarters the plant's:
  a cProfile of 100 s of the disturbed survey (AUV_FSMC_KERNELS=python, 2026-12-25) has the stiffness bound
  ask for 2.7 RK4 sub-steps a step on average, each stage one 6-DOF rate evaluation with the fins' and hull's
  lift (10,824 for 1,000 steps: the rigid-body and added-mass products, Coriolis, the lift), then the tight
  stiffness bound itself; the controller, guidance and allocation together about a fifth. 150 us would need
  the 6-DOF rates in about 10 us each in CPython, or fewer sub-steps than the bound asks for.
- In CPython the same kernels as one call take about 45 us a step, against 70 for the objects
  calling them: the rest is function calls (about 25 a step) and masks (about 100 `where` and
  `clip` calls). 15 us would need the equations inlined by hand into one function.
- numba's on-disk cache refuses a kernel that takes a function as a value (RK4's derivative is therefore
  kernels/model.py's name, which a binding on another model fills, not an argument), and it does not notice
  that a kernel called from another file changed: a cached loop kept an edited guidance kernel's old code
  (found as a 1-ulp difference), a cached allocate an edited box_lsq.py's solver (in a process that never
  imported the bindings, so never ran the stamp). The cache is stamped with a hash of every kernel source and
  cleared when it changes, before a process's first compiled kernel, in kernels/__pycache__ and under
  NUMBA_CACHE_DIR. A cold compile of the loops on both
  models took about 16 s; with the REMUS's and the actuators' kernels in them about 60 s (58 s at 387b982,
  62 with the actuators' steps inlined, 2026-12-25, idle), a start from the cache 0.4 s; `make` warms it at
  install.
- The compiled batch runs each vehicle through the compiled loop: vehicle 0 in the calling process (so the
  loop is loaded before any fork), the rest shared among forked workers, one per CPU, that build their own
  objects and write into the batch's arrays in shared memory. The arrays are laid out vehicle by vehicle: in
  the step-major layout (n, 13, N) one vehicle's column touched every page of every array (the first vehicle
  alone took 0.3-0.8 s of page faults, and every process faulted them again) and the metrics read columns 8 kB
  apart; vehicle-major, 1,000 paper vehicles took 2.6-3.3 s on two processes against 3.9-4.2 s step-major
  (one process: 5.2-6.1 s), and a vehicle's metrics 1.8 against 3.7 ms (by hand, alternating, 2026-12-25).
  Fresh log pages cost as much as the steps on this VM (the first write to a page costs 2-9 us): one set of
  log buffers is reused from vehicle to vehicle in each process. 1.5 million vehicle-steps per second on two
  cores needs 1.3 us a vehicle-step all in; the loop alone takes 1.6 us a step on these missions (1,950
  steps), the objects' build about 0.5 ms a vehicle and the copy into the batch's arrays about as much.
- A campaign mission, by stage (one process, medians of three passes over 200 paper FSMC draws, 2026-12-25):
  0.5 ms to draw its Scenario (0.65 before Spec.check stopped formatting its error message for every value it
  accepted), 0.75 ms for the guidance geometry check, 0.6 ms to build the objects, about 4 ms of compiled loop
  (odometry noise turns the roll and pitch laws on: five DOFs, 2.1 us a step) with 0.9 ms of set-up around
  it (the run's random rows and arguments), and 2.9 ms of metrics and the row (5.8 before the metrics reduced
  along rows: numpy reduces down a column of a (2000, 3) array 5-30x slower). About 10 ms a mission, so 1,336
  missions on two processes take 7-10 s (alternating with the code of the morning: 9.3-9.9 s against
  12.0-14.3); 2.5 s would need the whole mission under 3.7 ms, less than its loop alone.
- A batch of 1,000 vehicles in numpy costs several hundred numpy calls per step, each about
  0.5-1.5 us whatever it computes: the call count, not the arithmetic, sets the rate. Per-vehicle
  random streams add about 0.2 us per vehicle-step in the campaign (14 normals, drawn in blocks
  of 32 rows and transposed so the vehicle index is fastest).
- The ROS lock-step: per step the rclpy/DDS hops, the node adapters and the core share the time. The
  skeleton row (bench/skeleton.py: the three nodes' topic graph with their names, types, QoS, /clock
  subscriptions and the same MCAP recorder, fixed messages, no computation), alternating with the nodes, is
  the floor on this machine: 277x, 361 us a step, against the nodes' 102x, 980 us (an earlier run on
  2026-12-25; 273x against 107x at 04:30); so the nodes' adapters and core take about 600 us of a step
  (63 %), and the 1,000x and 450x targets lie beyond the floor itself. Earlier runs gave 213-294x for the
  three nodes (2026-12-12/13) and 61-121x since 2026-12-20: the machine, not the code; the commit of the
  222x run (8954cc6), run beside today's code, alternating three times on 2026-12-25, gave 97, 74, 115x
  against 107, 89, 116x. Of the callbacks' time in a cProfile of one
  recorded run (which inflates Python): the three cores' steps (guidance update, control step, plant step) a
  quarter, the recorder's MCAP writes a fifth (the skeleton pays those too), the rest the adapters: the CDR
  packing and unpacking, the ENU/NED conversion, stamps, health and the publishes, no one of them over a
  tenth. The in-memory run recorder subscribes raw and decodes
  with the nodes' own translation, and a JointState whose frame and names repeat a recent one is read from its
  positions on (the 30-name controller/state in 2 us instead of 16). The `/clock` subscriptions that
  `use_sim_time` gives each node cost about 16 %: three runs alternating, without recording, median 197x with
  sim time and 228x with `use_sim_time: false` for the three nodes (their diagnostics would then be stamped in
  wall time, so the runs keep sim time). In the profiled loop each lock-step takes 14 `spin_once` calls of
  about 9 us inside rclpy.
- The controller's latency is measured with a probe that sends and takes bytes (from 2026-12-25; the typed
  probe before it put rclpy's serialization of the Odometry and deserialization of the wrench inside the
  timing: 0.25 against 0.19 ms p50 in this run). Its floor, a raw-byte node answering in the controller's
  place, is 0.043 ms p50 here, so the controller node adds about 0.15 ms: its CPython law (34 us a step
  through the object in this run's row above), the CDR of its three messages, the stamps' checks, its health and
  its state message. A numba call of `control_step` with its arguments already in numba's form takes 16 us
  (nearly all of it unboxing the two named tuples; the step 0.6-1 us); the object converts the state each way
  on top (the row above: 59 against 34 us). The 0.06 ms target needs the law compiled on state kept in numba's
  form between messages and the node's adapters at a few microseconds: not done.
- `np.clip` on (N,) arrays is several times slower than `np.minimum(np.maximum(...))`; numpy's
  float64 sine and cosine cost about 5 ns per element here, 10 times a multiplication.
- Real time: a step counts as missed when the reply to the previous odometry is late. Over
  earlier 5-minute runs: 1-2 missed of 15,000 under normal scheduling; 0, 0, 2, 1, 0 and 0 with
  the nodes under SCHED_FIFO (`chrt -f 10`), which the benchmark therefore uses where it may. In
  a run with one miss the slowest reply was 18.6 ms (inside the 20 ms period) while the longest
  odometry gap was 43 ms: the miss followed a stall of the plant process itself, not a slow
  chain. This machine's speed swings from one hour to the next: ratios within one run hold;
  absolute figures move.
- This run (2026-12-25, 07:15-07:28, nothing else running) found the machine slower than the run before it
  (04:26): the three nodes 98x against 107x and the skeleton 264x against 273x, the recorder 7,753 against
  10,651 messages a second, the campaign of the morning's code 12.0-14.3 s by hand an hour later against its
  row's 8.5. The REMUS's compiled step, 10.1 us in a run of 06:40 while tests ran beside it, is 5.9 here, and
  5.5-5.8 us for both this code and the morning's, alternating by hand. Ratios within a run hold; absolute
  figures move.
"""


_LEASE = []


def bench_domain():
    """One DDS domain leased for the whole benchmark run (nodes/isolation.py): the benchmarks
    never hear a test suite, a `make run` or another benchmark on this machine."""
    if not _LEASE:
        from auv_fsmc.nodes.isolation import DomainLease
        _LEASE.append(DomainLease.take())
    return _LEASE[0].domain_id


def long_mission_memory(t_sim):
    """Peak RSS [MiB] of `mission_runner` recording and reporting a mission of t_sim simulated
    seconds (a lawn-mower survey of 400 m lanes, 20 m apart, at the paper's 1 m/s and 2-3 m
    depth), and the wall time, from the child's rusage."""
    import tempfile
    import yaml
    lanes, wps = int(t_sim // 420) + 2, []
    for i in range(lanes):
        x0, x1 = (0.0, 400.0) if i % 2 == 0 else (400.0, 0.0)
        wps += [x0, 20.0 * i, 2.0 + (i % 2), x1, 20.0 * i, 2.0 + (i % 2)]
    with tempfile.TemporaryDirectory() as tmp:
        params = Path(tmp) / "long.yaml"
        doc = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
        doc["plant_sim"]["ros__parameters"]["t_max"] = float(t_sim)
        doc["plant_sim"]["ros__parameters"]["vehicle_file"] = str(ROOT / "config" / "vehicles" / "paper.yaml")
        doc["fsmc_controller"]["ros__parameters"]["vehicle_file"] = str(ROOT / "config" / "vehicles" / "paper.yaml")
        doc["los_guidance"]["ros__parameters"]["waypoints"] = wps
        params.write_text(yaml.safe_dump(doc))
        exe = Path(sys.executable).parent / "mission_runner"
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        t0 = time.perf_counter()
        import subprocess
        # started from a small wrapper: a child forked from this (large) process would count the
        # parent's resident pages in its own peak until exec; the wrapper's are ~10 MiB
        wrap = ("import resource, subprocess, sys; subprocess.call(sys.argv[1:]); "
                "print('MAXRSS_KB', resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
        proc = subprocess.run([sys.executable, "-c", wrap, str(exe), "--params-file", str(params), "--quiet",
                               "--out", str(Path(tmp) / "run"), "--wall-limit", "3000"], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        out = proc.stdout.decode(errors="replace")
        wall = time.perf_counter() - t0
        maxrss_kb = float(out.rsplit("MAXRSS_KB", 1)[1].split()[0])
        done = (Path(tmp) / "run" / "report" / "report.md").is_file()
        steps = json.loads((Path(tmp) / "run" / "report" / "metrics.json").read_text())[0]["steps"] if done else 0
    return maxrss_kb / 1024.0, wall, steps, done, out[-400:]


def median_time(fn, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def _speedup(value, unit, naive):
    """naive / value for a time, value / naive for a rate ("per s")."""
    if not naive:
        return None
    return value / naive if unit.endswith("per s") else naive / value


def record(name, value, unit, target, ok, naive=None, note=""):
    RESULTS.append({"benchmark": name, "value": float(value), "unit": unit, "target": target,
                    "met": None if ok is None else bool(ok),
                    "naive": naive, "speedup": _speedup(value, unit, naive), "note": note})
    print(f"{name}: {value:.4g} {unit} (target {target}) {'' if ok is None else 'MET' if ok else 'not met'}"
          + (f"; naive {naive:.4g} {unit}" if naive else "") + (f"; {note}" if note else ""), flush=True)


class binding:
    """The kernels' binding for whole runs (core/kernels: AUV_FSMC_KERNELS) within a with-block."""

    def __init__(self, name):
        self.name = name

    def __enter__(self):
        self.old = os.environ.get(kernels.ENV)
        os.environ[kernels.ENV] = self.name

    def __exit__(self, *exc):
        if self.old is None:
            os.environ.pop(kernels.ENV, None)
        else:
            os.environ[kernels.ENV] = self.old


def core_step(model, repeats, mode="fsmc", fast=True, kernel="python"):
    """us per step of simulate(): the objects' loop (fast=False), or the mission as one kernel call
    (core/fastloop.py) in the binding `kernel`; objects are built outside the timing."""
    sc = Scenario.from_params_file(None, {"plant_sim": {"model": model}, "fsmc_controller": {"mode": mode}})
    objs = [sc.build() for _ in range(repeats + 1)]
    res = {}

    def loop():
        res["r"] = simulate(sc, objects=objs.pop(), fast=fast)
    with binding(kernel):
        loop()                  # numba: the cache is loaded by the first call, not timed
        t = median_time(loop, repeats)
    return t / len(res["r"].t) * 1e6, len(res["r"].t)


OBJECT_LOOPS = {       # vehicles that run as objects: (params file under config/, overrides)
    "remus": ("remus_survey.yaml", None),
    "paper_thrusters": (None, {"plant_sim": {"actuation": "thrusters"}}),
}


def objects_step(vehicle, repeats, kernel, previous=False, fast=False):
    """us per step of simulate() on a vehicle behind the thruster allocator (OBJECT_LOOPS: the REMUS 100 survey
    with thrusters and fins, the paper vehicle on its four thrusters): the objects' loop with the plant's step
    and the actuators' kernels in the binding `kernel`, or with `previous` the way before them (the objects' RK4
    on the model's deriv, and the allocation's pseudo-inverse by SVD at every step), or with `fast` the mission
    as one kernel call of that binding (core/fastloop.py; its set-up and the SimResult included)."""
    import auv_fsmc.core.simulator as simulator
    name, overrides = OBJECT_LOOPS[vehicle]
    sc = Scenario.from_params_file(ROOT / "config" / name if name else None, overrides)
    res, make = {}, simulator.make_allocator

    def svd_each_step(p):
        a = make(p)
        a.params = a.params._replace(redundant=True)    # the per-step pseudo-inverse every fin vehicle took before
        return a
    with binding(kernel):
        objs = [sc.build() for _ in range(repeats + 1)]
        if previous:
            for plant, _, _ in objs:
                plant._advance = None
            simulator.make_allocator = svd_each_step

        def loop():
            res["r"] = simulate(sc, objects=objs.pop(), fast=fast)
        try:
            loop()
            t = median_time(loop, repeats)
        finally:
            simulator.make_allocator = make
    return t / len(res["r"].t) * 1e6


def objects_step_in(vehicle, kernel, repeats, previous=False, fast=False):
    """objects_step in a fresh interpreter whose AUV_FSMC_KERNELS is `kernel`: the actuators' kernels
    (core/kernels/jit.py) take their binding at import, so a with-block cannot switch them."""
    code = (f"from bench.run import objects_step; "
            f"print(objects_step({vehicle!r}, {repeats}, {kernel!r}, {previous!r}, {fast!r}))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=900,
                       env=dict(os.environ, AUV_FSMC_KERNELS=kernel))
    if r.returncode != 0:
        raise RuntimeError(f"objects_step({vehicle}, {kernel}) failed: {r.stderr[-2000:]}")
    return float(r.stdout.split()[-1])


def remus_campaign(per_mode):
    """(wall seconds, missions) of the study's REMUS campaign (the disturbed survey, paired draws, every mode) cut
    to `per_mode` draws per mode, on every core."""
    t0 = time.perf_counter()
    rows = campaign.run_local(campaign.tasks(per_mode, params_file=ROOT / "config" / "remus_survey_disturbed.yaml"))
    return time.perf_counter() - t0, len(rows)


def allocation_call(repeats=5, calls=5000):
    """(us per allocation with the kernel, the same with the numpy path it replaced) on the REMUS's propeller,
    rudder and stern planes, a wrench inside the bounds at 1.5 m/s, alternating in one process."""
    from auv_fsmc.core.thrusters import Allocator
    from auv_fsmc.core.vehicle import load_vehicle
    remus = load_vehicle(ROOT / "config" / "vehicles" / "remus100.yaml")
    new, old = (Allocator(remus.thrusters, (1.0,) * 6, remus.fins) for _ in range(2))
    old.params = old.params._replace(redundant=True)      # the numpy pseudo-inverse of B(u) taken afresh
    tau = (3.0, 0.0, 0.0, 0.0, 0.4, -0.3)
    out = {"new": [], "old": []}
    for _ in range(repeats):
        for name, a in (("new", new), ("old", old)):
            t0 = time.perf_counter()
            for _ in range(calls):
                a.allocate(tau, 1.5)
            out[name].append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(out["new"]), statistics.median(out["old"])


def law_call(kernel, steps=2000):
    """us per controller step (three DOFs of FSMC) with the law in the binding `kernel`, called
    once per step from Python as the nodes call it; the odometry and references of a recorded run."""
    from auv_fsmc.core.control import SlidingModeController
    sc = Scenario.from_params_file()
    _, _, c0 = sc.build()
    r = simulate(sc, fast=False)
    from auv_fsmc.core.guidance import Reference
    from auv_fsmc.core.nav import NavState
    from auv_fsmc.core.simulator import REF_FIELDS
    navs = [NavState(*row) for row in r.nav.tolist()[:steps]]
    refs = [Reference(row[0], **dict(zip(REF_FIELDS, ref))) for row, ref in zip(r.nav.tolist(), r.ref.tolist())][:steps]
    refs = [x._replace(target=int(x.target)) for x in refs]
    ctrl = SlidingModeController(c0.cfg, binding=kernel)
    ctrl.step(navs[0], refs[0])
    t0 = time.perf_counter()
    for nav, ref in zip(navs, refs):
        ctrl.step(nav, ref)
    return (time.perf_counter() - t0) / len(navs) * 1e6


def naive_step(model, repeats):
    """The same closed loop with the plant's equation evaluated on small numpy arrays per step
    (paper: the array path of the same deriv; 6-DOF: the matrix form of eq. 2)."""
    sc = Scenario.from_params_file(None, {"plant_sim": {"model": model}})
    times = []
    for _ in range(repeats):
        plant, g, c = sc.build()
        m = plant.model
        if model == "paper":
            plant.model = type("NaivePaper", (), {"deriv": lambda self, t, x, tau, d, vc: m.deriv(
                t, x, tau, d, vc, xp=np), "nav": lambda self, t, x: m.nav(t, tuple(map(float, x)))})()
        else:
            plant.model = type("NaiveSix", (), {"deriv": lambda self, t, x, tau, d, vc: m.deriv_matrix(
                t, x, tau, d, vc), "nav": lambda self, t, x: m.nav(t, x)})()
        plant.x = np.asarray(plant.x, dtype=float)
        t0 = time.perf_counter()
        r = simulate(sc, objects=(plant, g, c))
        times.append((time.perf_counter() - t0) / len(r.t) * 1e6)
    return statistics.median(times)


def batch_scenarios(n, kind):
    """`paper`: the paper's disturbed mission, each vehicle with its own disturbance phase, model
    mismatch and start; `campaign`: the campaign's draws (plus current and odometry noise)."""
    if kind == "campaign":
        return [campaign.scenario(None, 1, i, "fsmc") for i in range(n)]
    rng = np.random.default_rng(0)
    return [Scenario.from_params_file(str(ROOT / "config/paper_disturbed.yaml"), {
        "plant_sim": {"disturbance_phase": float(rng.uniform(-np.pi, np.pi)),
                      "initial_position_ned": [float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.0]},
        "fsmc_controller": {"estimate_scale.inertia": float(rng.uniform(0.7, 1.3)),
                            "estimate_scale.damping": float(rng.uniform(0.7, 1.3))}}) for _ in range(n)]


def batch(n_vehicles, kind, repeats, compiled=False, workers=1):
    """The full closed loop (plant, guidance, FSMC, logs) of n vehicles stepped together by the
    batch engine (compiled: one by one on `workers` processes), beside the same missions run one by one by the
    single-vehicle simulator: vehicle-steps per second, each vehicle counted until its mission completes."""
    scs = batch_scenarios(n_vehicles, kind)
    objs = [build_batch(scs) for _ in range(repeats)] if not compiled else None
    res = {}

    def run():
        if compiled:
            with binding("numba"):
                res["r"] = simulate_batch(scs, compiled=True, workers=workers)
        else:
            res["r"] = simulate_batch(scs, objects=objs.pop(), compiled=False)
    t = median_time(run, repeats)
    one = scs[:20]
    t0 = time.perf_counter()
    steps_one = sum(len(simulate(sc, fast=False).t) for sc in one)
    return int(res["r"].steps.sum()) / t, steps_one / (time.perf_counter() - t0)


def ros_lockstep(repeats, executor, record=True, params_file=None):
    import tempfile

    import rclpy

    from auv_fsmc.apps.mission_runner import Mission
    rates = []
    for i in range(repeats):
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=bench_domain())
        with tempfile.TemporaryDirectory() as tmp:
            m = Mission(params_file, context=ctx, executor=executor,
                        record=Path(tmp) / "b" / "b_0.mcap" if record else None)
            try:
                r = m.run(wall_limit=300)
                wall = m.loop_wall
            finally:
                m.destroy()
                rclpy.try_shutdown(context=ctx)
        rates.append(r.t[-1] / wall)
    return statistics.median(rates)


def skeleton(repeats, steps=1944):
    """Median x real time of bench/skeleton.py's lock-step (recorded to MCAP), the paper mission's step count."""
    import tempfile

    import rclpy

    from bench.skeleton import skeleton_lockstep
    rates = []
    for _ in range(repeats):
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=bench_domain())
        try:
            with tempfile.TemporaryDirectory() as tmp:
                rates.append(skeleton_lockstep(ctx, steps, Path(tmp) / "s" / "s_0.mcap"))
        finally:
            rclpy.try_shutdown(context=ctx)
    return statistics.median(rates)


def controller_latency(n, raw=True, echo=False, kernel=None):
    """(p50, p99) [ms] of odom published -> cmd_wrench received, one process, the controller node only and a
    probe. raw: the probe publishes the odometry as bytes serialized before the clock starts and takes the wrench
    as bytes (else typed: rclpy's serialization of the Odometry and deserialization of the wrench inside the
    timing, as this row measured before 2026-12-25). echo: a raw-byte node that answers each odometry with a
    fixed wrench in the controller's place (the floor: rclpy and DDS for the two hops)."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message

    from auv_fsmc.core.guidance import Reference
    from auv_fsmc.core.nav import NavState
    from auv_fsmc.wire import qos
    from auv_fsmc.nodes.fsmc_controller import FsmcControllerNode
    from auv_fsmc.wire.messages import fill_odometry, fill_reference
    from auv_fsmc.nodes.runtime import make_executor
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=bench_domain())
    if echo:
        ctrl = rclpy.create_node("echo", context=ctx)
        answer = serialize_message(WrenchStamped())
        cmd = ctrl.create_publisher(WrenchStamped, "cmd_wrench", qos.DATA)
        ctrl.create_subscription(Odometry, "odom", lambda m: cmd.publish(answer), qos.DATA, raw=True)
        ctrl.create_subscription(Odometry, "guidance/reference", lambda m: None, qos.DATA, raw=True)
    else:
        saved = os.environ.get(kernels.ENV)
        os.environ[kernels.ENV] = kernel or saved or "auto"      # the binding the node's law takes
        try:
            ctrl = FsmcControllerNode(context=ctx)
        finally:
            if saved is None:
                del os.environ[kernels.ENV]
            else:
                os.environ[kernels.ENV] = saved
    probe = rclpy.create_node("probe", context=ctx)
    got = []
    probe.create_subscription(WrenchStamped, "cmd_wrench", lambda m: got.append(time.perf_counter()), qos.DATA,
                              raw=raw)
    po = probe.create_publisher(Odometry, "odom", qos.DATA)
    pr = probe.create_publisher(Odometry, "guidance/reference", qos.DATA)
    ex = make_executor(context=ctx)
    ex.add_node(ctrl)
    ex.add_node(probe)
    end = time.monotonic() + 5
    while (po.get_subscription_count() < 1 or pr.get_subscription_count() < 1) and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.01)
    lat = []
    o, rmsg = Odometry(), Odometry()
    for k in range(1, n + 1):
        ns = k * 100_000_000
        fill_reference(rmsg, Reference(ns * 1e-9, 0.2, 0.0, 2.0, 0.0, 1.0), ns, "world", "base_link")
        fill_odometry(o, NavState(ns * 1e-9, 0, 0, 1.5, 0, 0, 0.1, 0.8, 0, 0, 0, 0, 0), ns, "world", "base_link")
        pr.publish(rmsg)
        ex.spin_once(timeout_sec=0.01)
        msg = serialize_message(o) if raw else o
        before = len(got)
        t0 = time.perf_counter()
        po.publish(msg)
        while len(got) == before:
            ex.spin_once(timeout_sec=0.01)
        lat.append((got[-1] - t0) * 1e3)
    ex.shutdown()
    ctrl.destroy_node()
    probe.destroy_node()
    rclpy.try_shutdown(context=ctx)
    return float(np.percentile(lat, 50)), float(np.percentile(lat, 99))


def recorder_throughput(n):
    import tempfile

    import rclpy
    from nav_msgs.msg import Odometry

    from auv_fsmc.wire import qos
    from auv_fsmc.nodes.runtime import make_executor
    from auv_fsmc.recording.reader import read_bag
    from auv_fsmc.recording.recorder_node import McapRecorder
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=bench_domain())
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "t" / "t_0.mcap"
        rec = McapRecorder(output=out, topic_types={"/odom": ("nav_msgs/msg/Odometry", qos.DATA)},
                           message_info=False, context=ctx)
        node = rclpy.create_node("talker", context=ctx)
        pub = node.create_publisher(Odometry, "/odom", qos.DATA)
        ex = make_executor(context=ctx)
        ex.add_node(rec)
        ex.add_node(node)
        while pub.get_subscription_count() < 1:
            ex.spin_once(timeout_sec=0.01)
        msg = Odometry()
        t0 = time.perf_counter()
        for k in range(n):
            msg.header.stamp.sec = k
            pub.publish(msg)
            ex.spin_once(timeout_sec=0.0)
        while rec.writer.counts["/odom"] < n and time.perf_counter() - t0 < 60:
            ex.spin_once(timeout_sec=0.01)
        rec.close()
        wall = time.perf_counter() - t0
        got = read_bag(out).counts().get("/odom", 0)
        ex.shutdown()
        rec.destroy_node()
        node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    return n / wall, n - got


def naive_txt(r):
    return f"{r['naive']:.4g}" if r["naive"] else ""


def _realtime_prefix():
    """`chrt -f 10` (SCHED_FIFO, as a vehicle computer runs its control loop) where this user
    may use it, else nothing; $AUV_FSMC_BENCH_FIFO=0 turns it off."""
    import shutil
    import subprocess
    if os.environ.get("AUV_FSMC_BENCH_FIFO", "1") == "0" or not shutil.which("chrt"):
        return []
    ok = subprocess.run(["chrt", "-f", "10", "true"], capture_output=True).returncode == 0
    return ["chrt", "-f", "10"] if ok else []


def _steal_s():
    """CPU time the hypervisor took from this VM so far (/proc/stat `steal`), s; 0 elsewhere."""
    try:
        return int(Path("/proc/stat").read_text().split("\n")[0].split()[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def realtime_jitter(seconds):
    """Three console scripts as processes, real time at 50 Hz (dt 0.02 s): odom inter-arrival
    jitter seen by a subscriber, and the plant's missed-command count."""
    import signal
    import subprocess
    import tempfile

    import rclpy
    import yaml
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor

    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.wire import qos
    domain = bench_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    bindir = Path(sys.executable).parent
    with tempfile.TemporaryDirectory() as tmp:
        over = Path(tmp) / "rt.yaml"
        over.write_text(yaml.safe_dump({"plant_sim": {"ros__parameters": {
            "time_mode": "realtime", "dt": 0.02, "real_time_factor": 1.0, "t_max": 1e6, "command_timeout": 0.2}}}))
        base = ["--ros-args", "--params-file", str(config_dir() / "paper.yaml"), "--params-file", str(over)]
        prio = _realtime_prefix()
        procs = [subprocess.Popen([*prio, str(bindir / n), *base], env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL) for n in ("fsmc_controller", "los_guidance", "plant_sim")]
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain)
        node = rclpy.create_node("jitter", context=ctx)
        arrivals, diag = [], {}
        node.create_subscription(Odometry, "odom", lambda m: arrivals.append(time.perf_counter()), qos.DATA,
                                 raw=True)
        node.create_subscription(DiagnosticArray, "diagnostics", lambda m: diag.update(
            {st.name: {kv.key: kv.value for kv in st.values} for st in m.status}), 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        end = time.monotonic() + 3.0        # settle
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        arrivals.clear()
        missed0 = int(diag.get("/plant_sim", {}).get("missed", "0"))
        steal0 = _steal_s()
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        missed = int(diag.get("/plant_sim", {}).get("missed", "0")) - missed0
        steal = _steal_s() - steal0
        reply_max = float(diag.get("/plant_sim", {}).get("reply_ms_max", "nan"))
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        for p in procs:
            p.send_signal(signal.SIGINT)
        for p in procs:
            p.wait(timeout=30)
    iv = np.diff(arrivals) * 1e3
    jitter = np.abs(iv - 20.0)
    return (float(np.percentile(jitter, 99)), missed, len(arrivals), float(seconds), bool(prio),
            float(jitter.max()), reply_max, steal)


def machine():
    import subprocess
    cpu = ""
    try:
        cpu = [ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
               if ln.startswith("model name")][0]
    except (OSError, IndexError):
        pass
    try:
        mem = subprocess.run(["free", "-g"], capture_output=True, text=True).stdout.split("\n")[1].split()[1] + " GiB"
    except (OSError, IndexError):
        mem = "?"
    try:
        import numba
        nb = numba.__version__
    except ImportError:
        nb = "not installed"
    return {"cpu": cpu, "cores": os.cpu_count(), "memory": mem, "python": platform.python_version(),
            "numpy": np.__version__, "numba": nb, "load_average": os.getloadavg()}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="bench")
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--out", default=str(ROOT / "docs"))
    ap.add_argument("--long", action="store_true", help="the real-time run for the full 5 minutes (else 30 s)")
    ap.add_argument("--render", action="store_true", help="only rewrite benchmarks.md from benchmarks.json")
    a = ap.parse_args(argv)
    if a.render:
        return render(Path(a.out))
    R = 3 if a.quick else 7
    us_obj, n = core_step("paper", R, fast=False)
    naive = naive_step("paper", max(3, R // 2))
    record("core step, paper model + guidance + FSMC, one vehicle: the objects' loop (plant, guidance, controller "
           "objects calling the kernels)", us_obj, "us per step", "for information", None, naive,
           "naive: the plant on small numpy arrays; what nodes and non-paper models run")
    us, _ = core_step("paper", R, kernel="python")
    record("core step, paper model + guidance + FSMC, one vehicle: the mission as one kernel call, CPython binding",
           us, "us per step", "<= 15 (#16)", us <= 15, us_obj, f"naive: the objects' loop; {1e5 / us:.0f}x real "
           "time at dt 0.1 s")
    have_numba = kernels.numba_available()
    if have_numba:
        us_nb, _ = core_step("paper", R, kernel="numba")
        record("core step, paper model + guidance + FSMC, one vehicle: the same kernel call, numba binding", us_nb,
               "us per step", "<= 1 (#16)", us_nb <= 1, us, "naive: the CPython binding; set-up of the call and "
               "the SimResult included")
    pairs = [(core_step("paper", 3, fast=False)[0], core_step("paper", 3, mode="smc_tanh", fast=False)[0])
             for _ in range(max(3, R // 2))]       # alternating: this machine's speed moves within minutes
    us_f, us_t = (statistics.median(v) for v in zip(*pairs))
    record("core step, paper model + guidance + SMC tanh (no fuzzy estimate), one vehicle: the objects' loop", us_t,
           "us per step", "for information", None, us_f, f"naive: FSMC, the two alternating; so the fuzzy estimate "
           f"of the three DOFs costs {statistics.median(f - t for f, t in pairs):.0f} us of the objects' FSMC step "
           "(median of the paired differences)")
    if have_numba:
        lp, lnb = law_call("python"), law_call("numba")
        record("controller step (FSMC, three DOFs) called once per message as the controller node calls it: the law "
               "in the numba binding (AUV_FSMC_KERNELS=numba)", lnb, "us per step", "for information", None, lp,
               "naive: the CPython binding, the node's default; one compiled call on flat buffers "
               "(core/control.py's FlatControlStep, about 2.4 us), the outputs' objects and checks in Python the rest")
    us6_obj, _ = core_step("fossen6dof", R, fast=False)
    naive6 = naive_step("fossen6dof", max(3, R // 2))
    record("core step, 6-DOF model + guidance + FSMC: the objects' loop", us6_obj, "us per step", "for information",
           None, naive6, "naive: eq. 2 in matrix form (numpy)")
    us6, _ = core_step("fossen6dof", R, kernel="python")
    record("core step, 6-DOF model + guidance + FSMC: the mission as one kernel call, CPython binding", us6,
           "us per step", "<= 30 (#16)", us6 <= 30, us6_obj, "naive: the objects' loop")
    if have_numba:
        us6_nb, _ = core_step("fossen6dof", R, kernel="numba")
        record("core step, 6-DOF model + guidance + FSMC: the same kernel call, numba binding", us6_nb, "us per step",
               "<= 3 (#16)", us6_nb <= 3, us6, "naive: the CPython binding; set-up of the call and the SimResult "
               "included")
    R_remus = 3 if a.quick else 5
    prev = objects_step_in("remus", "python", R_remus, previous=True)
    us_r = objects_step_in("remus", "python", R_remus)
    record("REMUS 100 survey step (thrusters + fins, the objects' loop), the plant's step and the actuators' kernels "
           "in CPython", us_r, "us per step", "<= 150 (#30)", us_r <= 150, prev,
           "naive: the previous path, the objects' RK4, the numpy allocation and a pseudo-inverse by SVD every step")
    us_rf = objects_step_in("remus", "python", R_remus, fast=True)
    record("REMUS 100 survey step, the mission as one kernel call (core/fastloop.py), CPython binding", us_rf,
           "us per step", "for information", None, us_r, "naive: the objects' loop in CPython; the same kernels, "
           "bit for bit")
    if have_numba:
        us_rn = objects_step_in("remus", "numba", R_remus)
        record("REMUS 100 survey step, the objects' loop with the plant's step and the actuators' kernels in numba",
               us_rn, "us per step", "for information", None, prev, "naive: the previous path; the guidance and "
               "the controller run in CPython, called once per step from Python")
        us_rfn = objects_step_in("remus", "numba", R_remus, fast=True)
        record("REMUS 100 survey step, the mission as one kernel call, numba binding", us_rfn, "us per step",
               "<= 6 (#30)", us_rfn <= 6, us_rn, "naive: the objects' loop with numba kernels; set-up of the call "
               "and the SimResult included")
        al_new, al_old = allocation_call()
        record("allocation of one wrench, REMUS 100 (propeller, rudder, stern planes), the kernel in numba", al_new,
               "us per call", "for information", None, al_old, "naive: the numpy path it replaced (alternating in one "
               "process)")
    us_pt = objects_step_in("paper_thrusters", "python", R_remus)
    record("paper vehicle on its four thrusters (actuation: thrusters), the objects' loop in CPython", us_pt,
           "us per step", "for information", None)
    if have_numba:
        us_ptn = objects_step_in("paper_thrusters", "numba", R_remus)
        us_ptf = objects_step_in("paper_thrusters", "numba", R_remus, fast=True)
        record("paper vehicle on its four thrusters, the mission as one kernel call, numba binding", us_ptf,
               "us per step", "<= 2 (#30)", us_ptf <= 2, us_ptn, "naive: the objects' loop with the actuators' "
               "kernels in numba; set-up of the call and the SimResult included")
    per_mode = 5 if a.quick else 20
    wall_rc, n_rc = remus_campaign(per_mode)
    record(f"REMUS campaign, the disturbed survey, {per_mode} draws per mode ({n_rc} missions, 4 modes), 2 processes",
           wall_rc, "s", f"<= {60 * per_mode / 200:g} (the study's 200 per mode in <= 60 s, #30)",
           wall_rc <= 60 * per_mode / 200, note=f"{wall_rc / n_rc * 1e3:.0f} ms a mission, worker start-up "
           f"included; at this rate the study's 800 take about {wall_rc * 200 / per_mode:.0f} s")
    sc = Scenario.from_params_file()
    mission = median_time(lambda: simulate(sc), R) * 1e3
    record("core paper mission end to end (build + 161 s simulated)", mission, "ms", "<= 50", mission <= 50)
    vps, one = batch(1000, "paper", max(3, R // 2), compiled=False)
    record("batch core, 1,000 vehicles stepped together by the numpy batch: the paper's disturbed mission, full loop",
           vps, "vehicle-steps per s", ">= 1,200,000 (#16)", vps >= 1.2e6, one,
           note="naive: the same missions one by one through the objects' loop (20 of them)")
    if have_numba:
        vps_nb, _ = batch(1000, "paper", max(3, R // 2), compiled=True)
        record("batch core, the same 1,000 vehicles one by one through the compiled loop (numba), one process",
               vps_nb, "vehicle-steps per s", ">= 5,000,000 (#16)", vps_nb >= 5e6, vps, note="naive: the numpy batch; "
               "here each vehicle's objects are built inside the timing (about 0.5 ms a vehicle), the numpy batch's "
               "outside")
        cpus = workers_for(None, 1000)
        vps_par, _ = batch(1000, "paper", max(3, R // 2), compiled=True, workers=cpus)
        record(f"batch core, the same 1,000 vehicles through the compiled loop on {cpus} processes (forked, shared "
               "memory; simulate_batch's default)", vps_par, "vehicle-steps per s", ">= 1,500,000 on 2 cores (#30)",
               vps_par >= 1.5e6, vps_nb, note="naive: the same in one process")
    vps_c, one_c = batch(1000, "campaign", max(3, R // 2), compiled=False)
    record("batch core, 1,000 vehicles by the numpy batch: the campaign's draws (adds current and odometry noise)",
           vps_c, "vehicle-steps per s", "for information", None, one_c,
           note="each vehicle draws 14 normals per step from its own stream: ~0.2 us of the budget")
    if have_numba:
        vps_cn, _ = batch(1000, "campaign", max(3, R // 2), compiled=True)
        record("batch core, the campaign's 1,000 draws one by one through the compiled loop (numba)", vps_cn,
               "vehicle-steps per s", "for information", None, vps_c,
               note="naive: the numpy batch; noisy odometry turns the roll and pitch laws on (five DOFs)")
    walls = {}
    for kernel in ("python", "numba") if have_numba else ("python",):
        with binding(kernel):
            t0 = time.perf_counter()
            rows = campaign.run_local(campaign.tasks(334))
            walls[kernel] = time.perf_counter() - t0
    wall = walls.get("numba", walls["python"])
    record(f"campaign of {len(rows):,} paper missions (334 per mode, {len(rows) // 334} modes), 2 processes"
           + (", numba" if have_numba else ""), wall, "s", "<= 1 with numba (#16)", wall <= 1 and have_numba,
           walls["python"] if have_numba else None,
           note=f"{len(rows)} missions, from scenario draw to metrics, worker start-up included; naive: the numpy "
           "batch")
    try:
        pairs = [(ros_lockstep(1, "events"), skeleton(1)) for _ in range(3)]     # alternating: the machine moves
        ev, sk = (statistics.median(v) for v in zip(*pairs))
        st = ros_lockstep(1 if a.quick else 2, "single")
        record("three ROS nodes in one process, lock-step, MCAP recording (EventsExecutor)", ev, "x real time",
               ">= 1,000 (#16)", ev >= 1000, note=f"SingleThreadedExecutor: {st:.0f}x, ratio {ev / st:.1f}")
        record("the same topic graph without the nodes' computation (bench/skeleton.py: three raw-byte nodes with "
               "the nodes' topics, types, QoS and /clock, the same recorder), lock-step, 1,944 steps", sk,
               "x real time", "for information", None,
               note=f"the floor of the row above (rclpy, DDS, the recorder), alternating with it: the nodes' "
               f"adapters and core take {1 - ev / sk:.0%} of their lock-step ({(1 / ev - 1 / sk) * 1e5:.0f} of "
               f"{1e5 / ev:.0f} us a step)")
        rem = ros_lockstep(1 if a.quick else 3, "events", params_file=ROOT / "config" / "remus_survey.yaml")
        record("four ROS nodes in one process (thruster_allocator added), lock-step, MCAP recording: the REMUS 100 "
               "survey on thrusters and fins", rem, "x real time", ">= 300 (#30)", rem >= 300,
               note="the same nodes and recorder as the paper's row; the core's objects on the REMUS take about "
               "ten times the paper's step")
        nr = ros_lockstep(3, "events", record=False)
        record("the same with --no-record (the in-memory run recorder, raw subscriptions)", nr, "x real time",
               ">= the recording figure", nr >= ev, note=f"ratio to recording {nr / ev:.2f}")
        nl = 500 if a.quick else 2000
        p50, p99 = controller_latency(nl)
        t50, t99 = controller_latency(nl, raw=False)
        e50, e99 = controller_latency(nl, echo=True)
        floor = f"the floor, a raw-byte echo node in the controller's place: p50 {e50:.3f}, p99 {e99:.3f} ms"
        if have_numba:
            c50, c99 = controller_latency(nl, kernel="numba")
            floor += (f"; the law compiled (AUV_FSMC_KERNELS=numba, one call on flat buffers): p50 {c50:.3f}, p99 "
                      f"{c99:.3f} ms")
        record("controller latency odom -> cmd_wrench, p50", p50, "ms", "<= 0.06 (#16)", p50 <= 0.06, t50,
               note="the probe sends and takes bytes; naive: the probe typed (its rclpy serialization inside the "
               f"timing, as before 2026-12-25); {floor}")
        record("controller latency odom -> cmd_wrench, p99", p99, "ms", "<= 0.2 (#16)", p99 <= 0.2, t99,
               note="as the p50 row")
        t_long = 2000.0 if a.quick else 20000.0
        rss, wall_l, steps_l, done_l, tail = long_mission_memory(t_long)
        record(f"mission_runner: a {t_long:.0f} s simulated mission recorded and reported, peak RSS", rss, "MiB",
               "< 300", rss < 300 and done_l, note=f"{steps_l} steps in {wall_l:.0f} s wall"
               + ("" if done_l else f"; no report: {tail}"))
        rate, lost = recorder_throughput(5000 if a.quick else 20000)
        record("recorder throughput, Odometry messages, zero loss", rate, "messages per s", ">= 20,000 with 0 lost",
               rate >= 20000 and lost == 0, note=f"{lost} lost")
        secs = 300.0 if a.long else (10.0 if a.quick else 30.0)
        j99, missed, n, dur, fifo, jmax, reply_max, steal = realtime_jitter(secs)
        record("three nodes as processes, real time at 50 Hz: step jitter p99", j99, "ms",
               "<= 5, no missed steps over 5 min", j99 <= 5.0 and missed == 0 and a.long,
               note=f"{n} steps in {dur:.0f} s, {missed} missed; jitter max {jmax:.1f} ms; slowest answer "
               f"{reply_max:.1f} ms; CPU time stolen by the VM host {steal:.2f} s; "
               + ("nodes under SCHED_FIFO (chrt -f 10)" if fifo else "normal scheduling")
               + ("" if a.long else "; a 5-minute run: --long"))
    except ImportError as exc:
        print(f"ROS benchmarks skipped: {exc}")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    info = machine()
    (out / "benchmarks.json").write_text(json.dumps({"machine": info, "date": time.strftime("%Y-%m-%d"),
                                                     "results": RESULTS}, indent=2))
    render(out)


def render(out):
    """docs/benchmarks.md from docs/benchmarks.json (`--render`: again, without re-measuring)."""
    doc = json.loads((out / "benchmarks.json").read_text())
    info = doc["machine"]
    rows = ["# Benchmarks", "", f"Generated by `make bench` on {doc.get('date', '?')}: {info['cpu']}, "
            f"{info['cores']} cores, {info['memory']}, Python {info['python']}, numpy {info['numpy']}, "
            f"load average {info['load_average'][0]:.2f}, numba {info.get('numba', 'not installed')}. Medians over "
            "repeats; the naive column is the previous or plain way of the same work in the same run, as each row's note "
            "says.", "",
            "| benchmark | result | target | met | naive | speed-up | note |", "|---|---|---|---|---|---|---|"]
    for r in doc["results"]:
        sp = f"{r['speedup']:.1f}x" if r["speedup"] else ""
        met = "–" if r["met"] is None else ("yes" if r["met"] else "**no**")
        rows.append(f"| {r['benchmark']} | {r['value']:.4g} {r['unit']} | {r['target']} | "
                    f"{met} | {naive_txt(r)} | {sp} | {r['note']} |")
    (out / "benchmarks.md").write_text("\n".join(rows + ["", FINDINGS]) + "\n")
    print(f"\nwritten: {out / 'benchmarks.md'}, {out / 'benchmarks.json'}")

if __name__ == "__main__":
    main()
