"""The closed loop of one vehicle as one kernel call (kernels/loop.py): what
`simulate` runs when it can, in the binding of kernels.scalar_name() (numba when installed:
about 1 us a step on the paper model, 4-8 on the REMUS; else the same kernels in CPython).

It applies to a fresh Plant (the paper model or the 6-DOF model, lifting surfaces included, driven by the
wrench or by thrusters and fins behind an Allocator of theirs, disturbance a sinusoid or a constant, noise and
current streams not yet drawn from), a fresh one-vehicle LOSGuidance and a fresh SlidingModeController
(`applies`); anything else, or a run whose state or law goes non-finite, runs the objects (core/simulator.py's
closed_loop), which give the same numbers (test/test_fastloop.py) and raise the errors. The loop steps the
guidance's, the controller's, the plant's and its actuators' own named parameters and state (kernels/los.py,
kernels/controller.py; the Plant's kernel_params and state, actuation_params and actuation: kernels/loop.py's
PlantParams, PlantState, ActuationParams and ActuationState) and hands their states back whole, and the
route's record and the allocator's count as the objects' loop would leave them. Not the random streams: the
run draws all the rows it may need at its start, so after it a stream's generator is further on than the
objects' would be (the objects' loop draws per step).
"""
import math

import numpy as np

from . import kernels
from .control import SlidingModeController, numba_args, state_lists
from .disturbances import ConstantDisturbance, SinusoidDisturbance
from .guidance import LOSGuidance
from .kernels.actuation import AllocParams, LagParams
from .kernels.loop import ActuationParams, ActuationState
from .models.fossen6dof import Fossen6DOFModel
from .models.paper import PaperModel
from .plant import Plant
from .thrusters import Allocator


def _model(model):
    """The loop's model name for a plant model, or None: the paper model, or the 6-DOF model (with its lifting
    surfaces, if any: the hull's lift and the fins at the angles their servos hold)."""
    if type(model) is PaperModel:
        return "paper"
    if type(model) is Fossen6DOFModel:
        return "six"
    return None


def _overridden(obj, *methods):
    """Whether one of obj's methods was replaced on the object itself (a test's or a benchmark's stand-in): the
    loop would not call it."""
    return any(m in vars(obj) for m in methods)


def _actuated(plant, alloc):
    """Whether the plant's actuators and the allocator (None: the wrench drives the plant) are a pair the loop
    flies: none of either, or thrusters (and fins) and a layout that is not redundant, for the same actuators."""
    if alloc is None:
        return plant.bank is None
    fins = plant.fin_bank.fins if plant.fin_bank is not None else ()
    return (type(alloc) is Allocator and plant.bank is not None and not alloc.params.redundant
            and alloc.thrusters == plant.bank.thrusters and alloc.fins == fins
            and tuple(plant.model.fins if _model(plant.model) == "six" else ()) == fins
            and not _overridden(plant, "step_thrust"))


def applies(plant, guidance, controller, alloc=None):
    """Whether kernels/loop.py flies this triple (behind the allocator alloc, if the plant has thrusters) exactly
    as the objects would."""
    return (type(plant) is Plant and type(guidance) is LOSGuidance and type(controller) is SlidingModeController
            and not _overridden(plant, "measure", "step", "true_nav") and not _overridden(guidance, "update")
            and not _overridden(controller, "step")
            and _model(plant.model) is not None and _actuated(plant, alloc) and plant.fresh
            and type(plant.disturbance) in (SinusoidDisturbance, ConstantDisturbance)
            and guidance.n is None and not guidance.started and guidance.k == 0
            and not controller.state.started
            and all(isinstance(v, float) for v in plant.x))


def log_buffers(n, nsets=5, n_cmd=0, n_fins=0):
    """Logs for `run` (numba binding) of up to n steps, to be reused run after run: on this VM
    the first write to a fresh page costs microseconds, as much as a step (docs/benchmarks.md). n_cmd, n_fins:
    the actuators' commands and the fins (none: the wrench drives the plant)."""
    return (np.zeros((n, 13)), np.zeros((n, 13)), np.zeros((n, 13)), np.zeros((n, 6)), np.zeros((n, 12)),
            np.zeros((n, 3, nsets)), np.zeros((n if n_cmd else 1, n_cmd)), np.zeros((n if n_cmd else 1, 6)),
            np.zeros((n if n_cmd else 1, n_fins)))


def actuation_args(plant, alloc):
    """kernels/loop.py's ActuationParams and ActuationState of a plant's thruster and fin banks behind alloc (the
    Plant's own, with the allocator's saturated count), or the loop's 'off' pair (empty arrays, so that one
    compiled signature serves both) without one."""
    if alloc is not None:
        return plant.actuation_params(alloc.params), plant.actuation._replace(saturated=int(alloc.saturated))
    none = np.zeros(0)
    lag = LagParams(none, none, none, none, none)
    ap = AllocParams(np.zeros((6, 0)), np.zeros((6, 0)), np.zeros((0, 6)), np.zeros((0, 6)), none, none, 1.0,
                     np.ones(6), none, False)
    return ActuationParams(False, ap, lag, lag, np.zeros(0, dtype=np.int64)), ActuationState(none, none, none, 0)


def run(plant, guidance, controller, n, binding=None, buffers=None, alloc=None):
    """Fly n steps at most (until the route completes); returns the logs as arrays
    (nav, nav_true, ref, tau, dof, B, commands, achieved wrench, fin angles) cut to the steps taken, or None when
    the objects must run. alloc: the Allocator between the controller and a plant with thrusters (its count of
    saturated allocations and the banks' states are written back). buffers (numba binding): log_buffers of at
    least n steps, reused; the logs returned are then views into them, valid until the next run."""
    K = kernels.load(binding or kernels.scalar_name(), _model(plant.model))
    compiled = ".bound_numba" in K.__name__
    rows = (lambda a: a) if compiled else (lambda a: a.tolist())
    # plant: its own parameters and state (kernels/loop.py's PlantParams, PlantState), the random rows it would draw
    pp, ps = plant.kernel_params(compiled), plant.state
    cur, noise = plant.current, plant.noise
    saved = [r.bit_generator.state for r in (cur.rng, noise.rng)]     # restored if the objects must run
    normals_c = rows(cur.rng.standard_normal((n, 2)) if pp.gm_on else np.zeros((1, 2)))
    normals_n = rows(noise.rng.standard_normal((n, 12)) if pp.noise_on else np.zeros((1, 12)))
    # guidance: its own named parameters and state (kernels/los.py), the legs as an array under numba
    g = guidance
    gp, records = _guidance_args(g, compiled)
    guid_args = (gp, g.state) + records
    # controller: its own named parameters and state (kernels/controller.py), as arrays under numba
    c = controller
    nsets = len(c.params.q)
    ctrl_args = numba_args(c.params, c.state) if compiled else (c.params, c.state)
    # actuators: the thruster and fin banks' parameters and state, the allocation's layout
    act_args = actuation_args(plant, alloc)
    n_cmd, n_fins = act_args[1].f.shape[0] + act_args[1].delta.shape[0], act_args[1].delta.shape[0]
    if compiled:
        fits = (buffers is not None and len(buffers[0]) >= n and buffers[5].shape[2] == nsets
                and buffers[6].shape[1] == n_cmd and buffers[8].shape[1] == n_fins)
        logs = buffers if fits else log_buffers(n, nsets, n_cmd, n_fins)
    else:
        logs = tuple([None] * n for _ in range(9))
    try:
        steps, status, ps, gs, cs, ast = K.mission_loop(n, pp, ps, normals_c, normals_n, guid_args, ctrl_args,
                                                        act_args, logs)
    except (ArithmeticError, ValueError):     # math.cos(inf) and the like, in the python binding
        status = 1
    if status != 0:
        for r, st in zip((cur.rng, noise.rng), saved):
            r.bit_generator.state = st
        return None
    # what the objects would hold now (the run's record)
    plant.state = ps
    _guidance_back(g, gs, records)
    c.state = state_lists(cs) if compiled else cs
    if alloc is not None:
        alloc.saturated = int(ast.saturated)
        if steps >= 2:          # the banks stepped (the run ends on a sample: its last one has no step after it)
            plant.actuation = ast
    cut = (lambda lg: lg[:steps]) if compiled else (lambda lg: np.asarray(lg[:steps], dtype=float))  # noqa: E731
    out = tuple(cut(lg) for lg in logs[:6])
    if alloc is None:
        return out + (None, None, None)
    return out + (cut(logs[6]), cut(logs[7]), cut(logs[8]) if plant.fin_bank is not None else None)


def _guidance_args(g, compiled):
    """A fresh one-vehicle LOSGuidance's parameters for the loops (the legs as an array under numba) and its
    route's records (arrival_t, miss_d, arrival_d: NaN each, arrays under numba)."""
    gp = g.params._replace(legs=np.array(g.params.legs, dtype=float)) if compiled else g.params
    nan = [math.nan] * len(g.wps)
    return gp, tuple(np.array(nan) if compiled else list(nan) for _ in range(3))


def _guidance_back(g, gs, records):
    """The guidance's state and the route's records as the objects would hold them after the run."""
    g.arrival_t, g.miss_d, g.arrival_d = (list(map(float, a)) for a in records)
    g.state = gs


def fly_reference(guidance, start, dt, n, binding=None):
    """kernels/loop.py's reference_loop on a fresh one-vehicle LOSGuidance (core/guidance_check.py's ideal
    vehicle): at most n steps of dt [s] from start (x, y, z [m, NED], psi [rad], u [m/s]), in the binding of
    kernels.scalar_name() unless given; the guidance is left as the objects would leave it."""
    if guidance.n is not None or guidance.started or type(guidance) is not LOSGuidance:
        raise ValueError("fly_reference needs a fresh one-vehicle LOSGuidance")
    K = kernels.load(binding or kernels.scalar_name())
    gp, records = _guidance_args(guidance, ".bound_numba" in K.__name__)
    gs = K.reference_loop(int(n), float(dt), gp, guidance.state, tuple(map(float, start)), records)
    _guidance_back(guidance, gs, records)
    return guidance
