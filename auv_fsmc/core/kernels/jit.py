"""`kernel`: the one decorator of the step kernels on named state (kernels/actuation.py).

A function decorated with `kernel` is compiled by numba (``njit``, cached on disk) when numba is installed
(the `fast` extra) and AUV_FSMC_KERNELS is not ``python``; otherwise it is the function itself, the same
code run by CPython. Kernels written for it use plain Python: ``if``, ``min``, ``max``, loops over small
arrays, NamedTuples of parameters. A kernel that calls another finds the decorated one (the choice is made
once, at import), so the compiled one calls compiled code.

The compilation is deferred to a kernel's first call: numba is imported then, not when a module that defines
kernels is imported, so a process that never calls one (a guidance or controller node, the recorder) does not
carry numba (about 65 MiB resident). numba types a compiled caller's call to another kernel through the
kernel's `_numba_type_` (its dispatcher's type), as it does a dispatcher's.

An AUV_FSMC_KERNELS value that names no binding is reported where a run starts (kernels.scalar_name, with
its allowed values); here it falls back to CPython instead of failing an import.
"""
import functools

from . import KernelChoiceError, scalar_name

try:
    COMPILED = scalar_name() == "numba"
except KernelChoiceError:       # reported, with the allowed values, where a run starts
    COMPILED = False


class Kernel:
    """A function compiled by numba (njit, cache=True) at its first call, from Python or from compiled code."""

    def __init__(self, f):
        self.py_func = f
        functools.update_wrapper(self, f)

    @functools.cached_property
    def dispatcher(self):
        """The numba dispatcher of py_func (numba imported here, once; the cache checked against the sources)."""
        import numba

        from .numba_cache import stamp_cache
        stamp_cache()
        return numba.njit(cache=True)(self.py_func)

    @property
    def _numba_type_(self):     # what numba's typeof reads: a compiled caller calls the dispatcher
        return self.dispatcher._numba_type_

    def __call__(self, *args, **kwargs):
        return self.dispatcher(*args, **kwargs)


def kernel(f):
    """f compiled by numba at its first call where the binding is numba (COMPILED), else f."""
    return Kernel(f) if COMPILED else f
