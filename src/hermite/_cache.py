"""A small, thread-safe, bounded cache of objects derived from one immutable owner.

Splines keep the arc-length tables that :func:`hermite.sample_by_distance` builds for them and
their closest-point boxes; tables keep the frame tables that :func:`hermite.frame_table` builds.
Owners expose it through one typed accessor, ``owner.derived(key, build)``. The
owner never changes, so a derived object stays valid for the owner's lifetime; the cache only
bounds how many are kept and makes sure that threads asking at once get one object.

Derived objects must not refer back to their owner, or owner and cache form a reference cycle
that only the cyclic garbage collector frees: ``derived`` hands ``build`` the owner's *twin*, an
equal copy that shares the owner's read-only arrays but not its cache.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterator
from typing import Any, TypeVar, cast

__all__ = ["MAX_DERIVED", "DerivedCache", "twin"]

MAX_DERIVED = 8  # objects kept per owner; the least recently used goes first

T = TypeVar("T")


class DerivedCache:
    """At most ``maxsize`` derived objects by key, least recently used evicted first.

    Examples
    --------
    >>> cache = DerivedCache(maxsize=2)
    >>> cache.get("a", lambda: [1]) is cache.get("a", lambda: [2])
    True
    >>> _ = cache.get("b", lambda: [3]), cache.get("c", lambda: [4])
    >>> sorted(key for key, _ in cache.items())  # "a" was the least recently used
    ['b', 'c']
    """

    __slots__ = ("_entries", "_lock", "_maxsize")

    def __init__(self, maxsize: int = MAX_DERIVED) -> None:
        self._entries: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = threading.RLock()
        self._maxsize = maxsize

    def get(self, key: Hashable, build: Callable[[], T]) -> T:
        """The object under ``key``, built by ``build()`` (once, under the lock) if missing."""
        entries = self._entries
        found = entries.get(key)
        if found is not None:  # the per-frame path: one dict lookup, no lock
            # a bare try: contextlib.suppress costs 0.3 us, a tenth of a follower's query
            try:  # noqa: SIM105
                entries.move_to_end(key)
            except KeyError:  # evicted just now by another thread
                pass
            return cast(T, found)
        with self._lock:  # threads asking at once wait for one build and share its result
            found = entries.get(key)
            if found is None:
                found = build()
                entries[key] = found
                while len(entries) > self._maxsize:
                    entries.popitem(last=False)
            else:
                entries.move_to_end(key)
        return cast(T, found)

    def items(self) -> Iterator[tuple[Hashable, object]]:
        """A snapshot of the cached (key, object) pairs, least recently used first."""
        with self._lock:
            return iter(list(self._entries.items()))

    def __len__(self) -> int:
        return len(self._entries)


def twin(owner: T) -> T:
    """An equal copy of ``owner`` sharing its slots' values, with an empty cache of its own.

    ``owner`` is an immutable object with ``__slots__`` and its cache in the slot ``_memo``;
    what is built on the twin and cached in the owner's memo does not refer back to the owner.
    """
    kind = type(owner)
    copy = object.__new__(kind)
    for klass in kind.__mro__:
        for name in getattr(klass, "__slots__", ()):
            if name not in ("__weakref__", "_memo"):
                object.__setattr__(copy, name, getattr(owner, name))
    object.__setattr__(copy, "_memo", DerivedCache())
    return copy
