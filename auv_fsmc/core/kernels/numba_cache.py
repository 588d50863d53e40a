"""The compiled kernels' cache (kernels/__pycache__), stamped with the sources it was made from.

numba checks a cached kernel against its own source file only, not against the kernels it calls in other
files: a cached mission_loop kept an edited los.py's old code, a cached allocate an edited box_lsq.py's. So
the cache is stamped with a hash of every file of this package (the sources, the primitives, the bindings'
njit options) and numba's version, and cleared when that changes, before the first kernel of a process is
compiled or loaded (bound_numba.py, and kernels/jit.py's Kernel at its first call). Importing this module needs
numba.
"""
import hashlib
from pathlib import Path

import numba

from .flat import clear_generated

_HERE = Path(__file__).resolve().parent
_done = False


def stamp_cache():
    """Clear the compiled kernels' cache unless it was made from these very files (once a process)."""
    global _done
    if _done:
        return
    _done = True
    files = sorted(_HERE.glob("*.py"))
    digest = hashlib.sha256(b"".join(f.read_bytes() for f in files) + numba.__version__.encode()).hexdigest()
    cache = _HERE / "__pycache__"
    stamp = cache / "numba-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        cache.mkdir(exist_ok=True)
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink(missing_ok=True)
        clear_generated()       # kernels/flat.py's entries, which inline the kernels
        stamp.write_text(digest)
    except OSError:       # a read-only install: numba then caches elsewhere or compiles in memory
        pass
