"""The closed loop of one vehicle as one kernel call (kernels/loop.py): what
`simulate` runs when it can, in the binding of kernels.scalar_name() (numba when installed:
about 1 us a step; else the same kernels in CPython).

It applies to a fresh Plant (the paper model or the 6-DOF model without lifting surfaces, driven
by the wrench, disturbance a sinusoid or a constant, noise and current streams not yet drawn from), a
fresh one-vehicle LOSGuidance and a fresh SlidingModeController (`applies`);
anything else, or a run whose state or law goes non-finite, runs the objects (core/simulator.py's
closed_loop), which give the same numbers (test/test_fastloop.py) and raise the errors. The loop steps the
guidance's and the controller's own named parameters and state (kernels/los.py, kernels/controller.py) and
hands their states back whole; the plant's (kernels/loop.py's PlantParams, PlantState) are built here from
the Plant, and its state, time and counters and the route's record written back as the objects' loop would
leave them.
"""
import math

import numpy as np

from . import kernels
from .control import SlidingModeController
from .disturbances import STILL_WATER, ConstantDisturbance, SinusoidDisturbance
from .guidance import LOSGuidance
from .kernels.loop import PlantParams, PlantState
from .models.fossen6dof import Fossen6DOFModel
from .models.paper import PaperModel
from .plant import Plant


def _model(model):
    """The loop's model name for a plant model, or None: the paper model, or the 6-DOF model
    without lifting surfaces (the mission loop passes no fin angles and is not tested with surfaces;
    a lifting hull runs as objects, whose plant step is the same kernel, plant_advance)."""
    if type(model) is PaperModel:
        return "paper"
    if type(model) is Fossen6DOFModel and not model.surfaces:
        return "six"
    return None


def _fresh(stream):
    return stream._i >= len(stream._rows) and not stream._rows


def applies(plant, guidance, controller):
    """Whether kernels/loop.py flies this triple exactly as the objects would."""
    return (type(plant) is Plant and type(guidance) is LOSGuidance and type(controller) is SlidingModeController
            and not ({"measure", "step", "true_nav"} & set(vars(plant)))
            and not ({"update"} & set(vars(guidance))) and not ({"step"} & set(vars(controller)))
            and _model(plant.model) is not None and plant.bank is None and plant.fin_bank is None
            and plant.k == 0 and plant._delta is None
            and type(plant.disturbance) in (SinusoidDisturbance, ConstantDisturbance)
            and guidance.n is None and not guidance.started and guidance.k == 0
            and not controller.state.started
            and _fresh(plant.current._normals) and _fresh(plant.noise._normals)
            and all(isinstance(v, float) for v in plant.x))


MAX_DOFS = 5


def numba_args(cp, cs):
    """ControlParams and ControlState for the numba binding: the per-DOF settings as tuples of five DOFs (one
    compiled signature for three, four or five; the step reads the first n_dof: tuples, not arrays, as the
    compiled paper step was 3-4 % faster so), every list of the state as an array, a copy (compiled steps
    write it in place); a field added to either tuple needs nothing here."""
    pad = MAX_DOFS - cp.n_dof
    filler = {"gains": (1.0,) * 5, "model": (1.0, 0.0, 0.0), "tau_max": 1.0, "fin_c": 0.0, "scheduled": False}
    cp = cp._replace(**{f: getattr(cp, f) + (v,) * pad for f, v in filler.items()})
    return cp, cs._replace(**{f: np.array(v) for f, v in zip(cs._fields, cs) if isinstance(v, list)})


def _lists(cs):
    """A compiled run's ControlState as the objects hold it: its arrays as lists of Python floats and bools."""
    return cs._replace(**{f: v.tolist() for f, v in zip(cs._fields, cs) if isinstance(v, np.ndarray)})


def log_buffers(n, nsets=5):
    """Logs for `run` (numba binding) of up to n steps, to be reused run after run: on this VM
    the first write to a fresh page costs microseconds, as much as a step (docs/benchmarks.md)."""
    return (np.zeros((n, 13)), np.zeros((n, 13)), np.zeros((n, 13)), np.zeros((n, 6)), np.zeros((n, 12)),
            np.zeros((n, 3, nsets)))


def run(plant, guidance, controller, n, binding=None, buffers=None):
    """Fly n steps at most (until the route completes); returns the logs as arrays
    (nav, nav_true, ref, tau, dof, B) cut to the steps taken, or None when the objects must run.
    buffers (numba binding): log_buffers of at least n steps, reused; the logs returned are then
    views into them, valid until the next run."""
    K = kernels.load(binding or kernels.scalar_name(), _model(plant.model))
    compiled = ".bound_numba" in K.__name__
    rows = (lambda a: a) if compiled else (lambda a: a.tolist())
    cont = (lambda v: np.array(v, dtype=float)) if compiled else list
    f = float
    # plant: its parameters and state (kernels/loop.py's PlantParams, PlantState), the random rows it would draw
    cur, noise = plant.current, plant.noise
    saved = [r.bit_generator.state for r in (cur.rng, noise.rng)]     # restored if the objects must run
    gm_on = cur.sigma > 0.0 and cur.mu > 0.0
    normals_c = rows(cur.rng.standard_normal((n, 2)) if gm_on else np.zeros((1, 2)))
    normals_n = rows(noise.rng.standard_normal((n, 12)) if noise.active else np.zeros((1, 12)))
    coefficients = plant.model.coefficients
    if _model(plant.model) == "six":     # + the step (its stiffness bound asks the tight one per step), no surfaces
        coefficients = plant.model.step_params(plant.dt, compiled=compiled)
    pp = PlantParams(f(plant.dt), coefficients, tuple(map(f, plant.tau_max)), plant.disturbance.kernel_args(),
                     gm_on, f(cur.mu), f(cur.sigma), tuple(map(f, cur.mean)), bool(noise.active),
                     tuple(map(f, noise._sd)))
    ps = PlantState(f(plant.t0), int(plant.k), f(plant.t), tuple(plant.x), tuple(map(f, cur.velocity)),
                    cur.velocity is STILL_WATER, int(plant.clipped), int(plant.substeps))
    # guidance: its own named parameters and state (kernels/los.py), the legs as an array under numba
    g = guidance
    gp = g.params._replace(legs=np.array(g.params.legs, dtype=float)) if compiled else g.params
    nw = len(g.wps)
    arrival_t, miss_d, arrival_d = cont([math.nan] * nw), cont([math.nan] * nw), cont([math.nan] * nw)
    guid_args = (gp, g.state, arrival_t, miss_d, arrival_d)
    # controller: its own named parameters and state (kernels/controller.py), as arrays under numba
    c = controller
    nsets = len(c.params.q)
    ctrl_args = numba_args(c.params, c.state) if compiled else (c.params, c.state)
    if compiled:
        fits = buffers is not None and len(buffers[0]) >= n and buffers[5].shape[2] == nsets
        logs = buffers if fits else log_buffers(n, nsets)
    else:
        logs = tuple([None] * n for _ in range(5)) + ([None] * n,)
    try:
        steps, status, ps, gs, cs = K.mission_loop(n, pp, ps, normals_c, normals_n, guid_args, ctrl_args, logs)
    except (ArithmeticError, ValueError):     # math.cos(inf) and the like, in the python binding
        status = 1
    if status != 0:
        for r, st in zip((cur.rng, noise.rng), saved):
            r.bit_generator.state = st
        return None
    # what the objects would hold now (the run's record)
    plant.x, plant.k, plant.t = tuple(map(f, ps.x)), int(ps.k), f(ps.t)
    plant.clipped, plant.substeps = int(ps.clipped), int(ps.substeps)
    g.arrival_t, g.miss_d, g.arrival_d = (list(map(f, a)) for a in (arrival_t, miss_d, arrival_d))
    g.state = gs
    c.state = _lists(cs) if compiled else cs
    if compiled:
        return tuple(lg[:steps] for lg in logs)
    return tuple(np.asarray(lg[:steps], dtype=float) for lg in logs)
