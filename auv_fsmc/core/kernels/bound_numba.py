"""The kernels compiled by numba (kernels/rebind.py), cached on disk (kernels/__pycache__): a
cold compile takes several seconds, a start from the cache about half a second. Importing this
module needs numba (the `fast` extra).

numba checks a cached kernel against its own source file only, not against the kernels it
calls in other files, so a cached paper_loop would keep an edited los.py's old code. The cache
is therefore stamped with a hash of every kernel source and cleared when that changes.
"""
import hashlib
from pathlib import Path

import numba

from . import prims_numba
from .rebind import SOURCES, bind

_HERE = Path(__file__).resolve().parent


def _stamp_cache():
    files = sorted({Path(m.__file__).resolve() for m in SOURCES}      # and this file: the njit options
                   | {Path(prims_numba.__file__).resolve(), Path(__file__).resolve()})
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
        stamp.write_text(digest)
    except OSError:       # a read-only install: numba then caches elsewhere or compiles in memory
        pass


_stamp_cache()
bind(globals(), prims_numba, numba.njit(cache=True))
