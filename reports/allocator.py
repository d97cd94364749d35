"""Process-level memory-allocator setting for the batched numerics (Linux/glibc only).

The fast reference (:mod:`refmodel.fast`) works on chunks of ~1000 samples, so most of its
temporaries are arrays of 100 kB to 1 MB. glibc serves allocations above its mmap
threshold (128 kB, raised dynamically) with fresh ``mmap`` pages and trims freed memory at
the top of the heap back to the kernel, so every such temporary is page-faulted in again:
on the machines measured this made the batched B and C 20-50 % slower and their timings
erratic. :func:`keep_freed_memory` raises both thresholds (``mallopt``) so that freed
blocks are reused; the peak resident memory is unchanged (only what the process already
used is kept). It is called by the application (``robocheck run`` and ``robocheck bench``),
never on import of a library module, and does nothing where glibc is absent.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: Blocks up to this size come from the heap; free memory up to twice it stays there.
THRESHOLD = 64 * 1024 * 1024

_done: bool | None = None


def keep_freed_memory() -> bool:
    """Raise glibc's mmap and trim thresholds once per process; True if the setting is active."""
    global _done
    if _done is not None:
        return _done
    _done = False
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    _done = bool(mallopt(M_MMAP_THRESHOLD, THRESHOLD)) and bool(mallopt(M_TRIM_THRESHOLD, 2 * THRESHOLD))
    return _done
