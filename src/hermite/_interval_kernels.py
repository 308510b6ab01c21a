"""Numba kernels that find distances' intervals in an arc-length table and their parameters.

The search shared by every query on a table's buffer (:mod:`hermite._table_layout`): the
sections as views, one distance's interval (:func:`locate_interval`), and a block of distances'
parameters at a time (:func:`block_parameters`), which :mod:`hermite._arclength_kernels` builds
its queries on and whose NumPy twin is theirs, in :mod:`hermite._arclength_reference`.

Reference counts rule a short query: each call between jitted functions that passes arrays,
and each array taken by an inlined helper (``inline="always"``) that loops, costs two calls per
array (numba cannot prune them across loops): 24 ns a distance for locate_interval against 7 ns
written out. So the block loops write such bodies out and inline only helpers without loops.
"""

from __future__ import annotations

import math

import numpy as np

from hermite._jit import kernel
from hermite._quadrature import INVERSE_ORDER
from hermite._table_layout import DIM, N_BUCKETS, N_INTERVALS, N_SEGMENTS, OFFSETS, ORDER
from hermite._validation import FloatArray

__all__ = ["BLOCK", "LARGE", "Sections", "block_parameters", "locate_interval"]


Sections = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


@kernel(nogil=True)
def _unpack(buffer: FloatArray) -> Sections:
    """The sections of :class:`hermite._table_layout.TableViews`, as a tuple of views."""
    n_segments, dim, m = int(buffer[N_SEGMENTS]), int(buffer[DIM]), int(buffer[N_INTERVALS])
    order, n_buckets = int(buffer[ORDER]), int(buffer[N_BUCKETS])
    o = int(buffer[OFFSETS])
    coefficients = buffer[o : o + n_segments * 4 * dim].reshape((n_segments, 4, dim))
    o = int(buffer[OFFSETS + 1])
    u_nodes = buffer[o : o + m + 1]
    o = int(buffer[OFFSETS + 2])
    s_nodes = buffer[o : o + m + 1]
    o = int(buffer[OFFSETS + 3])
    inverse = buffer[o : o + m * order].reshape((m, order))
    o = int(buffer[OFFSETS + 4])
    buckets = buffer[o : o + n_buckets + 1]
    o = int(buffer[OFFSETS + 5])
    segment_first = buffer[o : o + n_segments + 1]
    return coefficients, u_nodes, s_nodes, inverse, buckets, segment_first


@kernel(nogil=True, inline="always")
def locate_interval(buckets: FloatArray, scale: float, s_nodes: FloatArray, d: float) -> int:
    """Last interval ``j`` with ``s_nodes[j] <= d`` (``d`` already in [0, length]).

    A zero-length interval (repeated points) gives way to the interval before it, which ends
    at the same distance and has a tangent there.
    """
    m = s_nodes.shape[0] - 1
    n_buckets = buckets.shape[0] - 1
    bucket = int(d * scale)
    bucket = min(max(bucket, 0), n_buckets - 1)
    low = int(buckets[bucket])
    while low > 0 and s_nodes[low] > d:  # rounding in the bucket index
        low -= 1
    # Most buckets hold at most one more interval start: one step as a select, not a branch
    # (random distances mispredict a branch here half the time), then search only if needed.
    step = min(low + 1, m - 1)
    low = step if s_nodes[step] <= d else low
    if low < m - 1 and s_nodes[low + 1] <= d:
        high = max(int(buckets[bucket + 1]), low + 1)
        while high < m - 1 and s_nodes[high + 1] <= d:
            high += 1
        while low < high:
            middle = (low + high + 1) >> 1
            if s_nodes[middle] <= d:
                low = middle
            else:
                high = middle - 1
    while low > 0 and s_nodes[low + 1] == s_nodes[low]:  # a point: use the interval before,
        low -= 1  # which ends here and has a tangent
    return low


@kernel(nogil=True, inline="always")
def _wrap(d: float, length: float, closed: bool, clamp: bool) -> float:
    """Wrap or clamp a distance into [0, length].

    Returns NaN when ``d`` is not finite, or outside an open curve that does not clamp.
    """
    if not math.isfinite(d):
        return math.nan
    if closed:
        if length == 0.0:
            return 0.0
        return min(d % length, length)  # float % is exact, even after many laps
    if d < 0.0:
        return 0.0 if clamp else math.nan
    if d > length:
        return length if clamp else math.nan
    return d


# Queries run in blocks of BLOCK distances, a pass at a time, so that the compiler overlaps and
# vectorises them. A sorted block is cut into runs within one interval, each located once, whose
# inverse row is then a constant of a vectorised loop.
# The results are those of the one-distance functions above, bit for bit.
BLOCK = 256
# Sections of more numbers than this (a mebibyte) are loaded ahead in their own pass, as they
# are unlikely to be in cache: on 1e5 segments that took 28 ms to 19 for 1e5 random points.
LARGE = 1 << 17


@kernel(nogil=True, inline="always")
def _bucket_start(buckets: FloatArray, scale: float, d: float) -> int:
    """The first interval of the bucket of distance ``d``: where :func:`locate_interval` starts."""
    return int(buckets[min(max(int(d * scale), 0), buckets.shape[0] - 2)])


@kernel(nogil=True, inline="always")
def _guess_interval(low: int, s_nodes: FloatArray, d: float) -> tuple[int, bool]:
    """:func:`locate_interval` from its bucket's start, in its usual case, and if it is that.

    The usual case: the bucket holds at most one more interval start, and no point interval.
    Selects, without short circuits: branches mispredict here for random distances.
    """
    m = s_nodes.shape[0] - 1
    low = low - 1 if (low > 0) & (s_nodes[low] > d) else low
    step = min(low + 1, m - 1)
    low = step if s_nodes[step] <= d else low
    unsettled = ((low > 0) & ((s_nodes[low] > d) | (s_nodes[low + 1] == s_nodes[low]))) | (
        (low < m - 1) & (s_nodes[low + 1] <= d)
    )
    return low, not unsettled


@kernel(nogil=True)
def block_parameters(u_nodes: FloatArray, s_nodes: FloatArray, inverse: FloatArray,
                      buckets: FloatArray, scale: float, length: float, closed: bool,
                      clamp: bool, d: FloatArray, intervals: np.ndarray, sigmas: FloatArray,
                      rows: FloatArray, out: FloatArray) -> int:  # fmt: skip
    """Parameters at the distances ``d`` into ``out``: the index of the first bad one, or -1.

    ``intervals``, ``sigmas`` and ``rows`` (``(INVERSE_ORDER, n)``) are scratch for ``n >= d.size``.
    """
    count = d.shape[0]
    ordered = True
    for p in range(count):
        x = _wrap(d[p], length, closed, clamp)
        if math.isnan(x):
            return p
        sigmas[p] = x
        ordered = ordered and (p == 0 or sigmas[p - 1] <= x)
    first = 0
    while ordered and first < count:  # runs of sorted distances in one interval each
        j, settled = _guess_interval(_bucket_start(buckets, scale, sigmas[first]), s_nodes,
                                     sigmas[first])  # fmt: skip
        if not settled:
            j = locate_interval(buckets, scale, s_nodes, sigmas[first])
        s_start, end, start = s_nodes[j], s_nodes[j + 1], u_nodes[j]
        stop = first + 1
        while stop < count and sigmas[stop] < end:  # then its interval is j too
            stop += 1
        span = end - s_start  # the interval's nodes and inverse row: constants of the loops
        if inverse.shape[1] == 0:
            for p in range(first, stop):
                sigma = (sigmas[p] - s_start) / span if span > 0.0 else 0.0
                out[p] = start + (u_nodes[j + 1] - start) * sigma
        else:
            width = 0.5 * (u_nodes[j + 1] - start)
            for p in range(first, stop):  # Clenshaw as in _param_chebyshev
                sigma = (sigmas[p] - s_start) / span if span > 0.0 else 0.0
                y = 2.0 * sigma - 1.0
                upper = 0.0
                lower = 0.0
                for k in range(INVERSE_ORDER - 1, 0, -1):
                    temp = 2.0 * y * upper - lower + inverse[j, k]
                    lower = upper
                    upper = temp
                x = y * upper - lower + inverse[j, 0]
                x = -1.0 if (x < -1.0 or sigma <= 0.0) else (
                    1.0 if (x > 1.0 or sigma >= 1.0) else x)  # fmt: skip
                out[p] = start + width * (x + 1.0)
        first = stop
    if ordered:
        return -1
    for p in range(count):  # the buckets first: loads independent of each other
        intervals[p] = _bucket_start(buckets, scale, sigmas[p])
    for p in range(count):
        x = sigmas[p]
        j, settled = _guess_interval(intervals[p], s_nodes, x)
        if not settled:
            j = locate_interval(buckets, scale, s_nodes, x)
        intervals[p] = j
        span = s_nodes[j + 1] - s_nodes[j]
        sigmas[p] = (x - s_nodes[j]) / span if span > 0.0 else 0.0
    if inverse.shape[1] == 0:  # a chord table: linear
        for p in range(count):
            j = intervals[p]
            start = u_nodes[j]
            out[p] = start + (u_nodes[j + 1] - start) * sigmas[p]
        return -1
    for p in range(count if inverse.size > LARGE else 0):  # a large table's rows: first a load
        j = intervals[p]  # from each of a row's cache lines, independent of each other, so that
        rows[0, p] = inverse[j, 0] + inverse[j, 8] + inverse[j, 16]  # the misses overlap
    for p in range(count):  # the rows side by side, so that the loop below vectorises
        j = intervals[p]
        for k in range(INVERSE_ORDER):
            rows[k, p] = inverse[j, k]
    for p in range(count):  # Clenshaw as in _param_chebyshev
        sigma = sigmas[p]
        y = 2.0 * sigma - 1.0
        upper = 0.0
        lower = 0.0
        for k in range(INVERSE_ORDER - 1, 0, -1):
            temp = 2.0 * y * upper - lower + rows[k, p]
            lower = upper
            upper = temp
        x = y * upper - lower + rows[0, p]
        x = -1.0 if (x < -1.0 or sigma <= 0.0) else (1.0 if (x > 1.0 or sigma >= 1.0) else x)
        sigmas[p] = x
    for p in range(count):
        j = intervals[p]
        start = u_nodes[j]
        out[p] = start + 0.5 * (u_nodes[j + 1] - start) * (sigmas[p] + 1.0)
    return -1
