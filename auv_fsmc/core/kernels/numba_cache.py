"""The compiled kernels' cache (kernels/__pycache__, and NUMBA_CACHE_DIR's directory for them where set), stamped
with the sources it was made from.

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


def _cache_dirs():
    """Where numba caches this package's kernels: kernels/__pycache__, and the directory NUMBA_CACHE_DIR gives
    it, if set (numba's own naming of it)."""
    dirs = [_HERE / "__pycache__"]
    if numba.config.CACHE_DIR:
        try:
            from numba.core.caching import UserProvidedCacheLocator
            dirs.append(Path(numba.config.CACHE_DIR) / UserProvidedCacheLocator.get_suitable_cache_subpath(__file__))
        except (ImportError, AttributeError):     # another numba: its own file checks only
            pass
    return dirs


def stamp_cache():
    """Clear the compiled kernels' cache unless it was made from these very files (once a process)."""
    global _done
    if _done:
        return
    _done = True
    files = sorted(_HERE.glob("*.py"))
    digest = hashlib.sha256(b"".join(f.read_bytes() for f in files) + numba.__version__.encode()).hexdigest()
    dirs = _cache_dirs()
    stale = False       # the package's own stamp differs: the kernels changed since its cache was made
    for cache in dirs:
        stamp = cache / "numba-sources.sha256"
        try:
            if stamp.read_text() == digest:
                continue
        except OSError:
            pass
        stale = stale or cache == dirs[0]
        try:
            cache.mkdir(parents=True, exist_ok=True)
            for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
                f.unlink(missing_ok=True)
            stamp.write_text(digest)
        except OSError:       # a read-only install: numba then caches elsewhere or compiles in memory
            pass
    if stale:
        clear_generated()       # kernels/flat.py's entries, which inline the kernels (regenerated: a new source)
