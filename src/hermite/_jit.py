"""The numba decorator shared by the kernel modules: compile with an on-disk cache when possible.

numba raises ``RuntimeError("cannot cache function ...")`` at decoration time, that is when the
package is imported, if no cache directory is writable: ``NUMBA_CACHE_DIR`` unset or unwritable,
the ``__pycache__`` beside an installed (read-only) source unwritable, and no writable user cache
directory. A library must not fail to import there, so :func:`kernel` falls back to compiling
without a cache; the only cost is compiling again in every process (see :func:`hermite.warm_up`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numba as nb

__all__ = ["cache_fallbacks", "kernel", "readonly_array"]

_Function = TypeVar("_Function", bound=Callable[..., Any])

# numba's overloads for njit do not accept a signature spread as *args; the options are checked
# by numba itself when the decorator is applied.
_njit: Any = nb.njit

# Names of the kernels compiled without a cache in this process, for tests and diagnostics.
cache_fallbacks: list[str] = []


def kernel(*signature: Any, **options: Any) -> Callable[[_Function], _Function]:
    """``numba.njit(*signature, cache=True, **options)``, or uncached if no cache is writable."""

    def decorate(function: _Function) -> _Function:
        try:
            return _njit(*signature, cache=True, **options)(function)  # type: ignore[no-any-return]
        except RuntimeError as error:
            if "cannot cache" not in str(error):
                raise
        cache_fallbacks.append(function.__qualname__)
        return _njit(*signature, cache=False, **options)(function)  # type: ignore[no-any-return]

    return decorate


def readonly_array(ndim: int) -> nb.types.Array:
    """Numba type of a C-contiguous float64 input array; writable arrays match it too."""
    return nb.types.Array(nb.float64, ndim, "C", readonly=True)
