"""The numba decorator shared by the kernel modules: compile with an on-disk cache when possible.

numba raises ``RuntimeError("cannot cache function ...")`` at decoration time, that is when the
package is imported, if no cache directory is writable: ``NUMBA_CACHE_DIR`` unset or unwritable,
the ``__pycache__`` beside an installed (read-only) source unwritable, and no writable user cache
directory. A library must not fail to import there, so :func:`kernel` falls back to compiling
without a cache; the only cost is compiling again in every process (see :func:`hermite.warm_up`).
The same holds for a cache that is there but unreadable: an index file (``.nbi``) holding
garbage, truncated, or written by something else makes numba's loader raise whatever its
unpickling meets (``UnpicklingError``, ``ValueError``, ``EOFError``...). Such a kernel is
compiled without the cache too, with one ``RuntimeWarning`` per process that names the file
to delete.
"""

from __future__ import annotations

import traceback
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba as nb

__all__ = ["cache_fallbacks", "kernel", "readonly_array"]

_Function = TypeVar("_Function", bound=Callable[..., Any])

# numba's overloads for njit do not accept a signature spread as *args; the options are checked
# by numba itself when the decorator is applied.
_njit: Any = nb.njit

# Names of the kernels compiled without a cache in this process, for tests and diagnostics.
cache_fallbacks: list[str] = []


# Every kernel made here, so that an unreadable cache can switch caching off for all of them.
_dispatchers: list[Any] = []
_cache_readable = True


def kernel(*signature: Any, **options: Any) -> Callable[[_Function], _Function]:
    """``numba.njit(*signature, cache=True, **options)``, or uncached if the cache is unusable."""

    def decorate(function: _Function) -> _Function:
        if _cache_readable:
            try:
                dispatcher = _njit(*signature, cache=True, **options)(function)
            except Exception as error:
                unwritable = isinstance(error, RuntimeError) and "cannot cache" in str(error)
                if not (unwritable or _raised_by_the_cache(error)):
                    raise
                if not unwritable:
                    _stop_caching(function, error)
            else:
                _dispatchers.append(dispatcher)
                return cast(_Function, dispatcher)
        cache_fallbacks.append(function.__qualname__)
        dispatcher = _njit(*signature, cache=False, **options)(function)
        _dispatchers.append(dispatcher)
        return cast(_Function, dispatcher)

    return decorate


def _raised_by_the_cache(error: BaseException) -> bool:
    """Whether ``error`` came out of numba's cache loader (not out of compiling the kernel)."""
    return any(
        Path(frame.filename).parts[-3:] == ("numba", "core", "caching.py")
        for frame in traceback.extract_tb(error.__traceback__)
    )


def _stop_caching(function: Callable[..., Any], error: Exception) -> None:
    """An unreadable cache file: compile every kernel of this process without the cache.

    The broken index may belong to a kernel that another one calls, which numba compiles (and
    looks up in the cache) while compiling the caller, so the cache is switched off for the
    kernels made so far as well as for those to come. Said once, as a RuntimeWarning.
    """
    global _cache_readable
    from numba.core.caching import NullCache  # what numba itself gives an uncached dispatcher

    _cache_readable = False
    for dispatcher in _dispatchers:
        dispatcher._cache = NullCache()
    where = Path(function.__code__.co_filename).parent / "__pycache__"
    warnings.warn(
        f"hermite: numba's cache is unreadable ({type(error).__name__}: {error}); compiling "
        f"without it in this process. Delete hermite's .nbi and .nbc files in {where} (or in "
        "NUMBA_CACHE_DIR) to cache again.",
        RuntimeWarning,
        stacklevel=3,
    )


def readonly_array(ndim: int) -> nb.types.Array:
    """Numba type of a C-contiguous float64 input array; writable arrays match it too."""
    return nb.types.Array(nb.float64, ndim, "C", readonly=True)
