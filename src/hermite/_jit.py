"""The numba decorator shared by the kernel modules: compiled on first use, cached on disk.

Importing hermite compiles nothing. A kernel with explicit signatures (the ones the Python layer
calls) compiles those signatures, or loads them from numba's on-disk cache, the first time it is
called, from Python or from another kernel being compiled; it then accepts exactly them, as an
eagerly compiled numba kernel would. Kernels without signatures (helpers called by kernels) are
compiled into their callers, as numba always does. :func:`compile_all` (behind
:func:`hermite.warm_up`) compiles every kernel ahead of time, for programs that want no pause
on a first call.

numba raises ``RuntimeError("cannot cache function ...")`` when the decorator is applied, that is
when the package is imported, if no cache directory is writable: ``NUMBA_CACHE_DIR`` unset or
unwritable, the ``__pycache__`` beside an installed (read-only) source unwritable, and no
writable user cache directory. A library must not fail to import there, so :func:`kernel` falls
back to compiling without a cache; the only cost is compiling again in every process. The same
holds for a cache that is there but unreadable: an index file (``.nbi``) holding garbage,
truncated, or written by something else makes numba's loader raise whatever its unpickling
meets (``UnpicklingError``, ``ValueError``, ``EOFError``...) when a kernel is first compiled.
Then every kernel is compiled without the cache, with one ``RuntimeWarning`` per process that
names the files to delete.
"""

from __future__ import annotations

import traceback
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba as nb
from numba.core.compiler_lock import global_compiler_lock
from numba.core.dispatcher import Dispatcher

__all__ = [
    "cache_fallbacks",
    "compile_all",
    "compiled_entry",
    "kernel",
    "pending",
    "readonly_array",
]

_Function = TypeVar("_Function", bound=Callable[..., Any])

# numba's overloads for njit do not accept a signature spread as *args; the options are checked
# by numba itself when the decorator is applied.
_njit: Any = nb.njit

# Names of the kernels compiled without a cache in this process, for tests and diagnostics.
cache_fallbacks: list[str] = []

# Every kernel made here, so that an unreadable cache can switch caching off for all of them.
_dispatchers: list[Any] = []
_cache_readable = True
# Kernels whose explicit signatures are not compiled yet: name -> the function that compiles them.
_deferred: dict[str, Callable[[], None]] = {}
# One first compile per kernel, whichever thread calls first. numba's own (re-entrant) compiler
# lock: a second lock taken in another order while numba compiles could deadlock.
_lock: Any = global_compiler_lock


def kernel(*signature: Any, **options: Any) -> Callable[[_Function], _Function]:
    """``numba.njit(cache=True, **options)``, compiling ``signature`` when first called.

    Without a writable cache directory the kernel is compiled without a cache; with
    ``NUMBA_DISABLE_JIT=1`` it is the plain Python function.
    """

    def decorate(function: _Function) -> _Function:
        try:
            dispatcher = _njit(cache=True, **options)(function)
        except RuntimeError as error:
            if "cannot cache" not in str(error):
                raise
            cache_fallbacks.append(function.__qualname__)
            dispatcher = _njit(cache=False, **options)(function)
        if not isinstance(dispatcher, Dispatcher):  # NUMBA_DISABLE_JIT=1: a plain function
            return cast(_Function, dispatcher)
        if not _cache_readable:
            _without_cache(dispatcher)
        _dispatchers.append(dispatcher)
        _compile_on_first_call(dispatcher, function, signature)
        return cast(_Function, dispatcher)

    return decorate


def _compile_on_first_call(dispatcher: Any, function: Callable[..., Any], signature: Any) -> None:
    """Hook ``dispatcher`` so that its first call compiles ``signature`` (or, if empty, the call).

    numba's dispatcher asks its ``_compile_for_args`` for a compiled entry whenever no compiled
    version matches a call from Python, and its ``get_call_template`` when a kernel that calls
    it is compiled; both are looked up on the instance, so these hooks take their place.
    """
    name = f"{function.__module__.rsplit('.', 1)[-1]}.{function.__qualname__}"
    compile_for_args = type(dispatcher)._compile_for_args
    if not signature:  # numba compiles each call's types; only the cache fallback is added
        dispatcher._compile_for_args = lambda *args, **kws: _compiling(
            function, lambda: compile_for_args(dispatcher, *args, **kws)
        )
        return

    def compile_signatures() -> None:
        with _lock:
            if name not in _deferred:  # another thread compiled it meanwhile
                return
            _compiling(function, lambda: [dispatcher.compile(sig) for sig in signature])
            dispatcher.disable_compile()  # as numba does for signatures given up front
            del dispatcher._compile_for_args, dispatcher.get_call_template
            del _deferred[name]

    def first_call(*args: Any, **kws: Any) -> Any:
        compile_signatures()
        return dispatcher  # numba calls what this returns: now the compiled signatures

    def first_typing(args: Any, kws: Any) -> Any:
        compile_signatures()
        return type(dispatcher).get_call_template(dispatcher, args, kws)

    dispatcher._compile_for_args = first_call
    dispatcher.get_call_template = first_typing
    _deferred[name] = compile_signatures


def _compiling(function: Callable[..., Any], compile_: Callable[[], Any]) -> Any:
    """Run ``compile_``; if numba's cache loader fails, switch the cache off and run it again."""
    try:
        return compile_()
    except Exception as error:
        if not (_cache_readable and _raised_by_the_cache(error)):
            raise
        _stop_caching(function, error)
        cache_fallbacks.append(function.__qualname__)
        return compile_()


def compiled_entry(function: _Function) -> _Function:
    """The compiled entry of a kernel of one explicit signature, once it is compiled.

    Calling it skips numba's dispatch (finding the overload for the arguments' types), about
    160 ns of a one-distance query; it takes exactly the signature's types. Returns ``function``
    itself while it has no compiled overload, and under ``NUMBA_DISABLE_JIT=1``.
    """
    overloads = getattr(function, "overloads", None)
    if not overloads or len(overloads) != 1:
        return function
    entry = getattr(next(iter(overloads.values())), "entry_point", None)
    return function if entry is None else cast(_Function, entry)


def pending() -> list[str]:
    """The kernels (``"module.name"``) whose signatures are not compiled yet in this process."""
    with _lock:
        return sorted(_deferred)


def compile_all(progress: Callable[[int, int, str], object] | None = None) -> None:
    """Compile (or load from the cache) every kernel's signatures now.

    ``progress(done, total, name)`` is called after each kernel.
    """
    names = pending()
    for done, name in enumerate(names, start=1):
        with _lock:
            compile_signatures = _deferred.get(name)
        if compile_signatures is not None:
            compile_signatures()
        if progress is not None:
            progress(done, len(names), name)


def _raised_by_the_cache(error: BaseException) -> bool:
    """Whether ``error`` came out of numba's cache loader (not out of compiling the kernel)."""
    return any(
        Path(frame.filename).parts[-3:] == ("numba", "core", "caching.py")
        for frame in traceback.extract_tb(error.__traceback__)
    )


def _without_cache(dispatcher: Any) -> None:
    from numba.core.caching import NullCache  # what numba itself gives an uncached dispatcher

    dispatcher._cache = NullCache()


def _stop_caching(function: Callable[..., Any], error: Exception) -> None:
    """An unreadable cache file: compile every kernel of this process without the cache.

    The broken index may belong to a kernel that another one calls, which numba compiles (and
    looks up in the cache) while compiling the caller, so the cache is switched off for every
    kernel. Said once, as a RuntimeWarning.
    """
    global _cache_readable
    _cache_readable = False
    for dispatcher in _dispatchers:
        _without_cache(dispatcher)
    where = Path(function.__code__.co_filename).parent / "__pycache__"
    warnings.warn(
        f"hermite: numba's cache is unreadable ({type(error).__name__}: {error}); compiling "
        f"without it in this process. Delete hermite's .nbi and .nbc files in {where} (or in "
        "NUMBA_CACHE_DIR) to cache again.",
        RuntimeWarning,
        stacklevel=4,
    )


def readonly_array(ndim: int) -> nb.types.Array:
    """Numba type of a C-contiguous float64 input array; writable arrays match it too."""
    return nb.types.Array(nb.float64, ndim, "C", readonly=True)
