"""The thread pool that large builds and query batches share (the kernels release the GIL).

``HERMITE_NUM_THREADS`` sets the number of threads (``1`` keeps all work on the calling
thread); by default there is one per core, at most 8.
"""

from __future__ import annotations

import itertools
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from hermite._validation import FloatArray

__all__ = ["in_parallel", "pool", "workers"]

_POOL: list[ThreadPoolExecutor] = []
_POOL_LOCK = threading.Lock()


def workers() -> int:
    """Threads for large builds and batches: ``HERMITE_NUM_THREADS``, else one per core."""
    setting = os.environ.get("HERMITE_NUM_THREADS", "")
    count = int(setting) if setting.isdigit() else (os.cpu_count() or 1)
    return max(1, min(count, 8))


def pool() -> ThreadPoolExecutor:
    """The shared pool, made on first use."""
    with _POOL_LOCK:
        if not _POOL:
            _POOL.append(ThreadPoolExecutor(max_workers=workers(), thread_name_prefix="hermite"))
        return _POOL[0]


def in_parallel(
    kernel: Callable[[FloatArray, FloatArray], int],
    queries: FloatArray,
    out: FloatArray,
    min_chunk: int,
) -> int:
    """Run a query kernel over chunks of at least ``min_chunk`` rows of ``queries`` in threads.

    ``kernel(queries_chunk, out_chunk)`` returns the index of its first bad query or -1; so does
    this, over all chunks.
    """
    chunks = min(workers(), queries.shape[0] // min_chunk)
    if chunks <= 1:
        return kernel(queries, out)
    bounds = np.linspace(0, queries.shape[0], chunks + 1).astype(int)
    results = list(
        pool().map(lambda lo_hi: kernel(queries[slice(*lo_hi)], out[slice(*lo_hi)]),
                   itertools.pairwise(bounds))
    )  # fmt: skip
    bad = [int(lo) + r for lo, r in zip(bounds[:-1], results, strict=True) if r >= 0]
    return bad[0] if bad else -1
