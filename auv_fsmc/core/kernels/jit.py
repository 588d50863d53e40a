"""`kernel`: the one decorator of the step kernels on named state (kernels/actuation.py).

A function decorated with `kernel` is compiled by numba (``njit``, cached on disk) when numba is installed
(the `fast` extra) and AUV_FSMC_KERNELS is not ``python``; otherwise it is the function itself, the same
code run by CPython. Kernels written for it use plain Python: ``if``, ``min``, ``max``, loops over small
arrays, NamedTuples of parameters. A kernel that calls another finds the decorated one (the choice is made
once, at import), so the compiled one calls compiled code.

An AUV_FSMC_KERNELS value that names no binding is reported where a run starts (kernels.scalar_name, with
its allowed values); here it falls back to CPython instead of failing an import.
"""
from . import KernelChoiceError, scalar_name

try:
    COMPILED = scalar_name() == "numba"
except KernelChoiceError:       # reported, with the allowed values, where a run starts
    COMPILED = False


def kernel(f):
    """f compiled by numba (cache=True) where the binding is numba (COMPILED), else f."""
    if not COMPILED:
        return f
    import numba
    return numba.njit(cache=True)(f)
