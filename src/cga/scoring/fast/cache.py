"""The kernels' compile cache, keyed by the source of everything compiled into them.

numba's own cache (``cache=True``) checks one file's stamp: the file that defines
the function it compiles.  The kernel (:mod:`cga.scoring.fast.kernel`) compiles in the
world's functions (:mod:`cga.scoring.fast.world`) and the constants of other modules, so
after an edit of :mod:`cga.world.motion` numba would load the old kernel and run
stale code without a word.  :func:`kernel_jit` compiles like ``numba.njit(cache=True)``
but stamps each cache index with :func:`source_digest`, a hash of every module the
kernels compile anything from (:data:`KERNEL_MODULES`): a change in any of them
makes every cached kernel stale, so it is compiled again (and the new one saved).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
from collections.abc import Callable
from typing import Any

from numba import njit
from numba.core.caching import FunctionCache

__all__ = ["KERNEL_MODULES", "source_digest", "kernel_jit"]

#: Every module whose functions or constants the kernels compile in.  A kernel
#: module that imports from a cga module not listed here, and not listed in
#: ``tests/scoring/fast/test_cache.py`` as used by Python code only, fails that test.
KERNEL_MODULES = (
    "cga.controllers.network",
    "cga.controllers.reactive",
    "cga.controllers.recurrent",
    "cga.scoring.fast.cache",
    "cga.scoring.fast.kernel",
    "cga.scoring.fast.world",
    "cga.randomness",
    "cga.world.light",
    "cga.world.motion",
    "cga.world.noise",
    "cga.world.robot",
    "cga.world.scene",
    "cga.world.walls",
)


@functools.cache
def source_digest() -> str:
    """SHA-256 (hex) of the source files of :data:`KERNEL_MODULES`, in that order."""
    h = hashlib.sha256()
    for name in KERNEL_MODULES:
        spec = importlib.util.find_spec(name)
        if spec is None or spec.origin is None:
            raise ImportError(f"cannot find the source of kernel module {name}")
        with open(spec.origin, "rb") as f:
            data = f.read()
        h.update(f"{name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


class SourceKeyedCache(FunctionCache):
    """numba's function cache, its index stamped with :func:`source_digest` too.

    numba drops a whole index (every signature of the function) whose stamp is not
    the one it expects, so a kernel compiled from other sources is never loaded.
    """

    def __init__(self, py_func: Callable[..., Any]) -> None:
        super().__init__(py_func)
        index = self._cache_file
        if not hasattr(index, "_source_stamp"):  # numba changed its cache's internals
            raise RuntimeError("numba's cache index has no source stamp; cga.scoring.fast.cache needs updating")
        index._source_stamp = (index._source_stamp, source_digest())


def kernel_jit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(error_model="numpy", **options)`` with the cache of :class:`SourceKeyedCache`.

    numba's default error model checks every division for a zero divisor, to raise
    Python's ZeroDivisionError; the kernels divide only by what is not zero (the
    reference, running the same source as Python, would raise first), and the numpy
    model leaves the checks out.
    """

    def wrap(f: Callable[..., Any]) -> Any:
        dispatcher = njit(cache=False, error_model="numpy", **options)(f)
        dispatcher._cache = SourceKeyedCache(dispatcher.py_func)
        return dispatcher

    return wrap
