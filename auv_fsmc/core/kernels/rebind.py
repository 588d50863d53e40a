"""Bind the kernels' source to other primitives: the same code objects, with the primitive
names (and each other) resolved in the binding module's own globals.

A binding module calls `bind(globals(), prims_module, wrap, model)`: every public function of the source
modules (SOURCES) is re-created on its code object with that module's globals, after the primitives of
`prims_module` are put there, and passed through `wrap` (bound_numba.py's: numba.njit, some inlined into their
callers); the NamedTuple classes of named state go there as they are, and the model's functions under
kernels/model.py's names (MODELS). So an equation exists once, in its source module, and a kernel that calls
another finds the bound one. The python binding (bound_python.py) is made the same way with prims.py, so the
source modules are never called directly on a hot path. The globals are a real module's (numba caches only
those).

Why a re-binding and not a decorator (kernels/jit.py's `kernel`, which the actuators use): the numpy batch
binds the same kernels to arrays (prims_numpy.py), what keeps campaigns fast without numba (200 paper
missions: 98,760 vehicle-steps/s against 10,889 for the same kernels in CPython one vehicle after another,
2026-12-25), and the 6-DOF model's loop is the paper model's loop with other model functions, which numba can
cache only as globals, not as arguments.
"""
import types

from . import actuation, box_lsq, controller, integrate, kin, law, loop, los, observer, paper, six

SOURCES = (law, observer, controller, integrate, paper, six, los, kin, box_lsq, actuation, loop)
# what the loop integrates, per model: (deriv, odometry, the stiffness bound the plant splits steps by, the
# lifting surfaces' angles put into the model's coefficients)
MODELS = {"paper": ("paper_deriv", "paper_odometry", "paper_stiffness", "paper_surface_angles"),
          "six": ("six_deriv", "six_odometry", "six_stiffness_bound", "six_surface_angles")}


def _source(f):
    """The Python function of a kernel: itself, or what a numba dispatcher (kernels/jit.py's `kernel`) compiled."""
    return getattr(f, "py_func", f)


def kernel_names(module):
    """The functions defined in a source module (not the primitives it imports)."""
    return [n for n, f in vars(module).items() if isinstance(_source(f), types.FunctionType)
            and _source(f).__module__ == module.__name__ and not n.startswith("_")]


def bind(target, prims, wrap=None, model="paper"):
    """Fill the globals dict `target` with the primitives of `prims` and every kernel bound to them,
    the loop integrating `model` (MODELS)."""
    for name in dir(prims):
        if not name.startswith("_"):
            target[name] = getattr(prims, name)
    for module in SOURCES:
        for name, value in vars(module).items():     # constants (S_CLIP, mode numbers) and named state's classes
            if name.isupper() or (isinstance(value, type) and issubclass(value, tuple)
                                  and value.__module__ == module.__name__):
                target[name] = value
        for name, value in vars(module).items():     # the libraries a source imports (math, numpy), if not a prim
            if isinstance(value, types.ModuleType) and name not in target:
                target[name] = value
        for name in kernel_names(module):
            f = _source(getattr(module, name))
            g = types.FunctionType(f.__code__, target, name, f.__defaults__)
            g.__doc__, g.__qualname__ = f.__doc__, f.__qualname__
            target[name] = wrap(g) if wrap else g
    deriv, odometry, stiffness, angles = MODELS[model]
    target["deriv"] = target[deriv]               # what integrate.rk4 integrates
    target["odometry"], target["stiffness_bound"] = target[odometry], target[stiffness]
    target["surface_angles"] = target[angles]
