"""Numba kernels that query arc-length tables: parameter, point and distance by distance.

Their NumPy twins are in :mod:`hermite._arclength_reference`; the tables are built by
:mod:`hermite._arclength_build_kernels` and laid out as :mod:`hermite._table_layout` says.
Within interval ``j``, ``sigma = (s - s_j) / (s_{j+1} - s_j)`` in [0, 1] maps to the parameter
linearly (chord tables, ``inverse`` of width 0) or through the interval's Chebyshev series
(certified tables).

Reference counts rule a short query: each call between jitted functions that passes arrays,
and each array taken by an inlined helper (``inline="always"``) that loops, costs two calls per
array (numba cannot prune them across loops): 24 ns a distance for locate_interval against 7 ns
written out. So the query loops write such bodies out and inline only helpers without loops.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hermite._jit import kernel, readonly_array
from hermite._kernel_tools import speed
from hermite._quadrature import GL_NODES, GL_WEIGHTS, INVERSE_ORDER, ZERO_SPEED
from hermite._spline_kernels import locate_segment
from hermite._table_layout import (
    BUCKET_SCALE,
    CERTIFIED,
    CLOSED,
    DIM,
    LENGTH,
    N_BUCKETS,
    N_INTERVALS,
    N_SEGMENTS,
    OFFSETS,
    ORDER,
)
from hermite._validation import FloatArray

__all__ = [
    "distance_at",
    "locate_interval",
    "param_at",
    "sample",
    "sample_one",
]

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


@kernel(nogil=True, inline="always")
def _param_linear(buckets: FloatArray, scale: float, u_nodes: FloatArray, s_nodes: FloatArray,
                  d: float) -> float:  # fmt: skip
    """Parameter at distance ``d`` in a chord table: linear within the interval."""
    j = locate_interval(buckets, scale, s_nodes, d)
    start = u_nodes[j]
    span = s_nodes[j + 1] - s_nodes[j]
    sigma = (d - s_nodes[j]) / span if span > 0.0 else 0.0
    return start + (u_nodes[j + 1] - start) * sigma


@kernel(nogil=True, inline="always")
def _param_chebyshev(buckets: FloatArray, scale: float, u_nodes: FloatArray,
                     s_nodes: FloatArray, inverse: FloatArray, d: float) -> float:  # fmt: skip
    """Parameter at distance ``d`` in a certified table: the interval's Chebyshev inverse."""
    j = locate_interval(buckets, scale, s_nodes, d)
    start = u_nodes[j]
    span = s_nodes[j + 1] - s_nodes[j]
    sigma = (d - s_nodes[j]) / span if span > 0.0 else 0.0
    # Clenshaw on row j, of fixed degree and indexed in place: a row view costs more here
    y = 2.0 * sigma - 1.0
    upper = 0.0
    lower = 0.0
    for k in range(INVERSE_ORDER - 1, 0, -1):
        temp = 2.0 * y * upper - lower + inverse[j, k]
        lower = upper
        upper = temp
    x = y * upper - lower + inverse[j, 0]
    # clamped, and exact at the interval's ends: a node's distance gives the node's parameter
    # (a select, not an early return, which slows the query loops by a third)
    x = -1.0 if (x < -1.0 or sigma <= 0.0) else (1.0 if (x > 1.0 or sigma >= 1.0) else x)
    return start + 0.5 * (u_nodes[j + 1] - start) * (x + 1.0)


@kernel(nogil=True, inline="always")
def _evaluate_by_distance(
    coefficients: FloatArray,
    u: float,
    nu: int,
    closed: bool,
    out: FloatArray,
    row: int,
    first: FloatArray,
    second: FloatArray,
) -> None:
    """Position, unit tangent (nu=1) or curvature vector (nu=2) at ``u``, into ``out[row]``."""
    n_segments, _, dim = coefficients.shape
    segment, t = locate_segment(u, n_segments, closed)
    if nu == 0:
        for j in range(dim):
            value = coefficients[segment, 3, j] * t + coefficients[segment, 2, j]
            value = value * t + coefficients[segment, 1, j]
            out[row, j] = value * t + coefficients[segment, 0, j]
        return
    if t == 0.0 and (segment > 0 or closed):  # at the start of a point segment, the
        moving = False  # derivatives are those of the segment arriving here
        for j in range(dim):
            for k in range(1, 4):
                moving = moving or coefficients[segment, k, j] != 0.0
        if not moving:
            segment = segment - 1 if segment > 0 else n_segments - 1
            t = 1.0
    squared = 0.0
    still = True  # P' is zero to rounding
    flat = True  # and so is P''
    for j in range(dim):
        c0, c1 = coefficients[segment, 0, j], coefficients[segment, 1, j]
        c2, c3 = coefficients[segment, 2, j], coefficients[segment, 3, j]
        first[j] = (3.0 * c3 * t + 2.0 * c2) * t + c1
        second[j] = 6.0 * c3 * t + 2.0 * c2
        squared += first[j] * first[j]
        rounding = ZERO_SPEED * (abs(c0) + abs(c1) + abs(c2) + abs(c3))
        still = still and abs(first[j]) <= rounding
        flat = flat and abs(second[j]) <= rounding
    if nu == 1:
        if still:  # the one-sided limit of P'/|P'| (the reference explains the rule)
            sign = -1.0 if (t > 0.5 and not flat) else 1.0
            squared = 0.0
            for j in range(dim):
                first[j] = sign * (second[j] if not flat else 6.0 * coefficients[segment, 3, j])
                squared += first[j] * first[j]
        norm = math.sqrt(squared)
        for j in range(dim):
            out[row, j] = first[j] / norm if norm > 0.0 else 0.0
        return
    # d2P/ds2 = (P'' - (P''.T) T) / |P'|^2 with T = P' / |P'|: zero where the speed vanishes
    if still:
        for j in range(dim):
            out[row, j] = 0.0
        return
    dot = 0.0
    for j in range(dim):
        dot += first[j] * second[j]
    for j in range(dim):
        out[row, j] = (second[j] - dot / squared * first[j]) / squared


# Queries run in blocks of _BLOCK distances, a pass at a time, so that the compiler overlaps and
# vectorises them. A sorted block is cut into runs within one interval, each located once, whose
# inverse row is then a constant of a vectorised loop.
# The results are those of the one-distance functions above, bit for bit.
_BLOCK = 256


@kernel(nogil=True, inline="always")
def _guess_interval(buckets: FloatArray, scale: float, s_nodes: FloatArray,
                    d: float) -> tuple[int, bool]:  # fmt: skip
    """:func:`locate_interval` in its usual case (selects: branches mispredict), and if it is.

    The usual case: the bucket holds at most one more interval start, and no point interval.
    """
    m = s_nodes.shape[0] - 1
    bucket = min(max(int(d * scale), 0), buckets.shape[0] - 2)
    low = int(buckets[bucket])
    low = low - 1 if (low > 0) & (s_nodes[low] > d) else low  # & and |: no short circuits
    step = min(low + 1, m - 1)
    low = step if s_nodes[step] <= d else low
    unsettled = ((low > 0) & ((s_nodes[low] > d) | (s_nodes[low + 1] == s_nodes[low]))) | (
        (low < m - 1) & (s_nodes[low + 1] <= d)
    )
    return low, not unsettled


@kernel(nogil=True)
def _block_parameters(u_nodes: FloatArray, s_nodes: FloatArray, inverse: FloatArray,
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
        j, settled = _guess_interval(buckets, scale, s_nodes, sigmas[first])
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
    for p in range(count):
        x = sigmas[p]
        j, settled = _guess_interval(buckets, scale, s_nodes, x)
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


@kernel(nb.int64(readonly_array(1), readonly_array(1), nb.boolean, nb.float64[::1]), nogil=True)
def param_at(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    """Spline parameter at each distance; the index of the first bad distance, or -1.

    A distance is bad when it is not finite or, without ``clamp``, outside an open curve.
    """
    _, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale, length, closed = buffer[BUCKET_SCALE], buffer[LENGTH], buffer[CLOSED] != 0.0
    intervals, sigmas = np.empty(_BLOCK, dtype=np.int64), np.empty(_BLOCK)
    rows = np.empty((INVERSE_ORDER, _BLOCK))
    for first in range(0, d.shape[0], _BLOCK):
        stop = min(first + _BLOCK, d.shape[0])
        bad = _block_parameters(u_nodes, s_nodes, inverse, buckets, scale, length, closed, clamp,
                                d[first:stop], intervals, sigmas, rows,
                                out[first:stop])  # fmt: skip
        if bad >= 0:
            return first + bad
    return -1


@kernel(nogil=True)
def _positions(coefficients: FloatArray, u: FloatArray, closed: bool, out: FloatArray) -> None:
    n_segments, _, dim = coefficients.shape
    for q in range(u.shape[0]):
        segment, t = locate_segment(u[q], n_segments, closed)
        for j in range(dim):
            value = coefficients[segment, 3, j] * t + coefficients[segment, 2, j]
            value = value * t + coefficients[segment, 1, j]
            out[q, j] = value * t + coefficients[segment, 0, j]


@kernel(nogil=True)
def _derivatives_by_distance(
    coefficients: FloatArray, u: FloatArray, nu: int, closed: bool, out: FloatArray
) -> None:
    first, second = np.empty(coefficients.shape[2]), np.empty(coefficients.shape[2])
    for q in range(u.shape[0]):
        _evaluate_by_distance(coefficients, u[q], nu, closed, out, q, first, second)


@kernel(
    nb.int64(readonly_array(1), readonly_array(1), nb.int64, nb.boolean, nb.float64[:, ::1]),
    nogil=True,
)
def sample(buffer: FloatArray, d: FloatArray, nu: int, clamp: bool, out: FloatArray) -> int:
    """Points (nu=0), unit tangents (1) or curvature vectors (2) at each distance into ``out``.

    Returns the index of the first distance that is not finite (or, without ``clamp``, outside
    an open curve), or -1 when all were answered.
    """
    coefficients, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale, length, closed = buffer[BUCKET_SCALE], buffer[LENGTH], buffer[CLOSED] != 0.0
    n_segments, _, dim = coefficients.shape
    intervals, sigmas, u = np.empty(_BLOCK, dtype=np.int64), np.empty(_BLOCK), np.empty(_BLOCK)
    rows = np.empty((INVERSE_ORDER, _BLOCK))
    first_scratch, second_scratch = np.empty(dim), np.empty(dim)
    for first in range(0, d.shape[0], _BLOCK):
        count = min(_BLOCK, d.shape[0] - first)
        bad = _block_parameters(u_nodes, s_nodes, inverse, buckets, scale, length, closed,
                                clamp, d[first : first + count], intervals, sigmas, rows,
                                u)  # fmt: skip
        if bad >= 0:
            return first + bad
        if nu != 0:
            for p in range(count):
                _evaluate_by_distance(coefficients, u[p], nu, closed, out, first + p,
                                      first_scratch, second_scratch)  # fmt: skip
            continue
        for p in range(count):
            segment, t = locate_segment(u[p], n_segments, closed)
            for j in range(dim):
                value = coefficients[segment, 3, j] * t + coefficients[segment, 2, j]
                value = value * t + coefficients[segment, 1, j]
                out[first + p, j] = value * t + coefficients[segment, 0, j]
    return -1


@kernel(nogil=True, inline="always")
def _buffer_param(buffer: FloatArray, d: float) -> float:
    """:func:`_param_linear` or :func:`_param_chebyshev` at one distance, bit for bit.

    Indexed into the buffer by offset: views of its sections cost reference-count calls.
    """
    m, order = int(buffer[N_INTERVALS]), int(buffer[ORDER])
    u_nodes, s_nodes = int(buffer[OFFSETS + 1]), int(buffer[OFFSETS + 2])
    inverse, buckets = int(buffer[OFFSETS + 3]), int(buffer[OFFSETS + 4])
    bucket = min(max(int(d * buffer[BUCKET_SCALE]), 0), int(buffer[N_BUCKETS]) - 1)
    low, high = int(buffer[buckets + bucket]), int(buffer[buckets + bucket + 1])
    while low > 0 and buffer[s_nodes + low] > d:  # as in locate_interval
        low -= 1
    while high < m - 1 and buffer[s_nodes + high + 1] <= d:
        high += 1
    while low < high:
        middle = (low + high + 1) >> 1
        if buffer[s_nodes + middle] <= d:
            low = middle
        else:
            high = middle - 1
    while low > 0 and buffer[s_nodes + low + 1] == buffer[s_nodes + low]:
        low -= 1
    start = buffer[u_nodes + low]
    span = buffer[s_nodes + low + 1] - buffer[s_nodes + low]
    sigma = (d - buffer[s_nodes + low]) / span if span > 0.0 else 0.0
    if order == 0:
        return start + (buffer[u_nodes + low + 1] - start) * sigma
    row = inverse + low * order  # Clenshaw as in _param_chebyshev
    y = 2.0 * sigma - 1.0
    upper = 0.0
    lower = 0.0
    for k in range(INVERSE_ORDER - 1, 0, -1):
        temp = 2.0 * y * upper - lower + buffer[row + k]
        lower = upper
        upper = temp
    x = y * upper - lower + buffer[row]
    x = -1.0 if (x < -1.0 or sigma <= 0.0) else (1.0 if (x > 1.0 or sigma >= 1.0) else x)
    return start + 0.5 * (buffer[u_nodes + low + 1] - start) * (x + 1.0)


@kernel(nb.void(readonly_array(1), nb.float64, nb.int64, nb.float64[::1]), nogil=True)
def sample_one(buffer: FloatArray, d: float, nu: int, out: FloatArray) -> None:
    """One already validated distance in [0, length]: the scalar fast path of :func:`sample`."""
    u = _buffer_param(buffer, d)
    if nu == 0:  # the position: locate_segment and Horner, on the buffer's coefficients
        n_segments, dim = int(buffer[N_SEGMENTS]), int(buffer[DIM])
        if buffer[CLOSED] != 0.0:
            u = u % n_segments
        segment = 0 if u < 1.0 else (n_segments - 1 if u >= n_segments - 1 else int(u))
        t = u - segment
        base = int(buffer[OFFSETS]) + segment * 4 * dim
        for j in range(dim):
            value = buffer[base + 3 * dim + j] * t + buffer[base + 2 * dim + j]
            value = value * t + buffer[base + dim + j]
            out[j] = value * t + buffer[base + j]
        return
    coefficients = _unpack(buffer)[0]
    dim = coefficients.shape[2]
    row = out.reshape((1, dim))
    closed = buffer[CLOSED] != 0.0
    _evaluate_by_distance(coefficients, u, nu, closed, row, 0, np.empty(dim), np.empty(dim))


@kernel(nb.int64(readonly_array(1), readonly_array(1), nb.float64[::1]), nogil=True)
def distance_at(buffer: FloatArray, u: FloatArray, out: FloatArray) -> int:
    """Distance along the curve at each parameter ``u`` in [0, n_segments] (wrapped if closed).

    Chord tables interpolate linearly between their nodes (the exact inverse of
    :func:`param_at`); certified tables add a 10-point Gauss-Legendre integral of the speed from
    the interval's start. Returns the index of the first non-finite ``u``, or -1.
    """
    coefficients, u_nodes, s_nodes, _, _, segment_first = _unpack(buffer)
    closed = buffer[CLOSED] != 0.0
    certified = buffer[CERTIFIED] != 0.0
    for q in range(u.shape[0]):
        if not math.isfinite(u[q]):
            return q
        out[q] = _distance(coefficients, u_nodes, s_nodes, segment_first, closed, certified, u[q])
    return -1


@kernel(nogil=True, inline="always")
def _distance(coefficients: FloatArray, u_nodes: FloatArray, s_nodes: FloatArray,
              segment_first: FloatArray, closed: bool, certified: bool,
              u: float) -> float:  # fmt: skip
    """Distance at one finite parameter ``u``: the body of :func:`distance_at`."""
    segment, t = locate_segment(u, coefficients.shape[0], closed)
    t = min(max(t, 0.0), 1.0)
    x = segment + t
    low = int(segment_first[segment])
    high = int(segment_first[segment + 1]) - 1
    while low < high:  # last interval of the segment starting at or before x
        middle = (low + high + 1) >> 1
        if u_nodes[middle] <= x:
            low = middle
        else:
            high = middle - 1
    start = u_nodes[low]
    if certified:
        half = 0.5 * (x - start)
        total = 0.0
        for k in range(GL_NODES.shape[0]):
            total += GL_WEIGHTS[k] * speed(
                coefficients, segment, start - segment + half * (GL_NODES[k] + 1.0)
            )
        # within the interval's own distances, so the map stays monotone across nodes
        return min(max(s_nodes[low] + half * total, s_nodes[low]), s_nodes[low + 1])
    span = u_nodes[low + 1] - start
    fraction = (x - start) / span if span > 0.0 else 0.0
    return s_nodes[low] + fraction * (s_nodes[low + 1] - s_nodes[low])
