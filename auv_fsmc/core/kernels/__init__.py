"""Kernels: the equations of the closed loop's hot path written once as module-level functions on
explicit state (floats, or containers of them), in mask style, and bound three ways from the same
code objects (kernels/rebind.py):

- ``python``: plain floats (one vehicle, no dependencies);
- ``numpy``: arrays (N,), a batch of vehicles (core/batch.py);
- ``numba``: compiled by numba, one vehicle (the ``fast`` extra; cached on disk).

`scalar()` is the binding that a whole run in one call uses (core/fastloop.py): numba when it is
installed, else python, unless the environment variable AUV_FSMC_KERNELS says ``python`` or
``numba``. Objects stepped once per message (the nodes) use python unless AUV_FSMC_KERNELS says numba
(`message_name`): the controller's law then runs as one compiled call on flat buffers (core/control.py's
FlatControlStep, kernels/flat.py), which took its latency from 0.173 to 0.160 ms (p50) and its process from
76 to 268 MiB resident (docs/kernels.md). The bindings agree bit for bit on this machine, bar numpy's
transcendental functions (test/test_kernels.py states the bound per pair).
"""
import importlib
import importlib.util
import os

BINDINGS = ("python", "numpy", "numba")
_MODULES = {("python", "paper"): "bound_python", ("numpy", "paper"): "bound_numpy", ("numba", "paper"): "bound_numba",
            ("python", "six"): "bound_python_six", ("numba", "six"): "bound_numba_six"}
ENV = "AUV_FSMC_KERNELS"


def load(name, model="paper"):
    """The binding `name` (one of BINDINGS) as a module of kernel functions, its loop on `model`
    (paper, or six: the 6-DOF model; the per-step kernels are the same in both)."""
    if (name, model) not in _MODULES:
        raise ValueError(f"{ENV} = {name!r} is not a kernel binding for the {model} model: use one of 'auto', "
                         "'python', 'numba'")
    return importlib.import_module(f"{__name__}.{_MODULES[name, model]}")


def numba_available():
    """Whether numba is installed, found without importing it (an import costs about 65 MiB and a second: a node
    whose kernels all run on CPython never pays it)."""
    return importlib.util.find_spec("numba") is not None


class KernelChoiceError(ValueError):
    """AUV_FSMC_KERNELS names no binding this machine has; the message says which are allowed."""


def scalar_name():
    """The binding one vehicle uses: AUV_FSMC_KERNELS (auto, python, numba), auto meaning numba if installed."""
    want = os.environ.get(ENV, "auto").strip().lower() or "auto"
    if want == "auto":
        return "numba" if numba_available() else "python"
    if want not in ("python", "numba"):
        raise KernelChoiceError(f"{ENV} = {want!r} is not allowed: use 'auto', 'python' or 'numba'")
    if want == "numba" and not numba_available():
        raise KernelChoiceError(f"{ENV} = 'numba' needs numba, which is not installed: install the fast extra "
                         "(pip install -e '.[fast]'), or use 'auto' or 'python'")
    return want


def message_name():
    """The binding of an object a node steps once per message: numba only where AUV_FSMC_KERNELS says so (auto:
    python, the per-message gain being small against numba's memory and start-up); a value that names no
    binding is refused as by scalar_name."""
    return "numba" if scalar_name() == "numba" and os.environ.get(ENV, "").strip().lower() == "numba" else "python"


def scalar():
    """The kernels for one vehicle (see scalar_name)."""
    return load(scalar_name())


def container(binding, values):
    """Fuzzy components (B, eps) as `binding` holds them: an array under numba, else a list."""
    if ".bound_numba" in binding.__name__:
        import numpy as np
        return np.array(values, dtype=float)
    return list(values)
