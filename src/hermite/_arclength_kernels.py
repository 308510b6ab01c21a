"""Numba kernels that query arc-length tables: parameter, point and distance by distance.

Their NumPy twins are in :mod:`hermite._arclength_reference`; the tables are built by
:mod:`hermite._arclength_build_kernels` and laid out as :mod:`hermite._table_layout` says.
Within interval ``j``, ``sigma = (s - s_j) / (s_{j+1} - s_j)`` in [0, 1] maps to the parameter
linearly (chord tables, ``inverse`` of width 0) or through the interval's Chebyshev series
(certified tables).

Small helpers that take arrays are inlined (``inline="always"``): a call between jitted
functions that passes arrays costs reference-count updates, which dominate a short query.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hermite._closest_kernels import range_search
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
    "closest_near",
    "closest_near_one",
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
    high = int(buckets[bucket + 1])
    while low > 0 and s_nodes[low] > d:  # rounding in the bucket index
        low -= 1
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


# The parameter loops come in pairs, one per kind of table: a loop whose body holds both
# kinds, even behind a loop-invariant branch, measured about twice as slow as either.


@kernel(nogil=True)
def _param_at_linear(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    _, u_nodes, s_nodes, _, buckets, _ = _unpack(buffer)
    scale, length, closed = buffer[BUCKET_SCALE], buffer[LENGTH], buffer[CLOSED] != 0.0
    for q in range(d.shape[0]):
        x = _wrap(d[q], length, closed, clamp)
        if math.isnan(x):
            return q
        out[q] = _param_linear(buckets, scale, u_nodes, s_nodes, x)
    return -1


@kernel(nogil=True)
def _param_at_chebyshev(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    _, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale, length, closed = buffer[BUCKET_SCALE], buffer[LENGTH], buffer[CLOSED] != 0.0
    for q in range(d.shape[0]):
        x = _wrap(d[q], length, closed, clamp)
        if math.isnan(x):
            return q
        out[q] = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, x)
    return -1


@kernel(nb.int64(readonly_array(1), readonly_array(1), nb.boolean, nb.float64[::1]), nogil=True)
def param_at(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    """Spline parameter at each distance; the index of the first bad distance, or -1.

    A distance is bad when it is not finite or, without ``clamp``, outside an open curve.
    """
    if buffer[ORDER] == 0:
        return _param_at_linear(buffer, d, clamp, out)
    return _param_at_chebyshev(buffer, d, clamp, out)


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
    # Two passes, parameters then points: measured faster than one loop doing both.
    u = np.empty(d.shape[0])
    bad = param_at(buffer, d, clamp, u)
    if bad >= 0:
        return bad
    coefficients = _unpack(buffer)[0]
    if nu == 0:
        _positions(coefficients, u, buffer[CLOSED] != 0.0, out)
    else:
        _derivatives_by_distance(coefficients, u, nu, buffer[CLOSED] != 0.0, out)
    return -1


@kernel(nb.void(readonly_array(1), nb.float64, nb.int64, nb.float64[::1]), nogil=True)
def sample_one(buffer: FloatArray, d: float, nu: int, out: FloatArray) -> None:
    """One already validated distance in [0, length]: the scalar fast path of :func:`sample`."""
    coefficients, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale = buffer[BUCKET_SCALE]
    if buffer[ORDER] == 0:
        u = _param_linear(buckets, scale, u_nodes, s_nodes, d)
    else:
        u = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, d)
    dim = coefficients.shape[2]
    row = out.reshape((1, dim))
    closed = buffer[CLOSED] != 0.0
    if nu == 0:  # no scratch needed
        _evaluate_by_distance(coefficients, u, 0, closed, row, 0, out, out)
    else:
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


@kernel(nogil=True, inline="always")
def _window(start: float, reach: float, length: float, closed: bool) -> tuple[float, float]:
    """The window's ends ``start -+ reach`` as distances on the curve.

    On a loop they are taken from the start's first lap (so they cannot overflow) and wrapped;
    on an open curve both are clamped to it, as :func:`param_at` clamps.
    """
    if closed:
        start = start % length
        return _wrap(start - reach, length, True, True), _wrap(start + reach, length, True, True)
    return min(max(start - reach, 0.0), length), min(max(start + reach, 0.0), length)


@kernel(nogil=True, inline="always")
def _search_scratch(
    level_starts: np.ndarray,
) -> tuple[FloatArray, FloatArray, np.ndarray, np.ndarray, FloatArray]:
    """Scratch of :func:`hermite._closest_kernels.range_search`: chain, roots, descent stacks.

    Two allocations, not five: they count on a follower's one point.
    """
    depth = 2 * level_starts.shape[0]  # 2 levels + 2 entries at most
    floats = np.empty(48 + depth)
    stacks = np.empty((2, depth), dtype=np.int64)
    chain, roots = floats[:36].reshape((6, 6)), floats[36:48].reshape((2, 6))
    return chain, roots, stacks[0], stacks[1], floats[48:]


@kernel(
    nb.int64(readonly_array(1), readonly_array(3), nb.int64[::1], nb.float64, nb.float64,
             readonly_array(2), nb.float64, nb.float64[:, ::1]),
    nogil=True,
)  # fmt: skip
def closest_near(buffer: FloatArray, boxes: FloatArray, level_starts: np.ndarray,
                 slack: float, factor: float, points: FloatArray, reach: float,
                 out: FloatArray) -> int:  # fmt: skip
    """Nearest point within ``reach`` along the curve of a distance: parameter and distance; -1.

    A follower's frame in one call. ``out`` (2, m) holds each point's window start on entry
    (a distance: ``near``), and its parameter (row 0) and distance (row 1) on return. Each
    window ``start -+ reach`` is clipped to an open curve or, on a closed one (``2 reach``
    less than the length), taken from the start's first lap and wrapped across the seam; its
    ends become parameters as :func:`param_at` makes them, the window is searched as
    :func:`hermite._closest_kernels.closest_in_ranges` searches it, and the parameter found
    becomes a distance as :func:`distance_at` makes it: the answers of the three kernels in
    turn. ``boxes``, ``slack`` and ``points`` are the search's, all scaled by ``factor`` (a
    power of two, 1 unless the coordinates are extreme), by which the table's coefficients
    are scaled for the search too.
    """
    own, u_nodes, s_nodes, inverse, buckets, segment_first = _unpack(buffer)
    coefficients = own if factor == 1.0 else own * factor  # the search's; distances use own
    scale, length = buffer[BUCKET_SCALE], buffer[LENGTH]
    closed, certified, chord = buffer[CLOSED] != 0.0, buffer[CERTIFIED] != 0.0, buffer[ORDER] == 0
    n_segments = coefficients.shape[0]
    m = points.shape[0]
    # three passes, each a tight loop over the queries (measured faster than one loop doing all)
    ranges = np.empty((m, 2))
    for q in range(m):
        ranges[q, 0], ranges[q, 1] = _window(out[0, q], reach, length, closed)
    ends = ranges.reshape(-1)
    if chord:
        for k in range(2 * m):
            ends[k] = _param_linear(buckets, scale, u_nodes, s_nodes, ends[k])
    else:
        for k in range(2 * m):
            ends[k] = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, ends[k])
    chain, roots, stack_level, stack_node, stack_gap = _search_scratch(level_starts)
    for q in range(m):
        u_low, u_high = ranges[q, 0], ranges[q, 1]
        if closed and u_high < u_low:  # a window across the seam: its high end one lap on
            u_high += n_segments
        out[0, q] = range_search(coefficients, boxes, level_starts, slack, points[q], u_low,
                                 u_high, closed, chain, roots, stack_level, stack_node,
                                 stack_gap)  # fmt: skip
    for q in range(m):
        out[1, q] = _distance(own, u_nodes, s_nodes, segment_first, closed, certified, out[0, q])
    return -1


@kernel(
    nb.types.UniTuple(nb.float64, 2)(readonly_array(1), readonly_array(3), nb.int64[::1],
                                     nb.float64, nb.float64, readonly_array(1), nb.float64,
                                     nb.float64),
    nogil=True,
)  # fmt: skip
def closest_near_one(buffer: FloatArray, boxes: FloatArray, level_starts: np.ndarray,
                     slack: float, factor: float, point: FloatArray, reach: float,
                     start: float) -> tuple[float, float]:  # fmt: skip
    """:func:`closest_near` for one point (dim,) and its window's start: (parameter, distance).

    A follower's every frame, with no arrays to make or read on the Python side.
    """
    own, u_nodes, s_nodes, inverse, buckets, segment_first = _unpack(buffer)
    coefficients = own if factor == 1.0 else own * factor  # the search's; distances use own
    scale, length = buffer[BUCKET_SCALE], buffer[LENGTH]
    closed, certified = buffer[CLOSED] != 0.0, buffer[CERTIFIED] != 0.0
    low, high = _window(start, reach, length, closed)
    if buffer[ORDER] == 0:
        u_low = _param_linear(buckets, scale, u_nodes, s_nodes, low)
        u_high = _param_linear(buckets, scale, u_nodes, s_nodes, high)
    else:
        u_low = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, low)
        u_high = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, high)
    if closed and u_high < u_low:  # a window across the seam: its high end one lap on
        u_high += coefficients.shape[0]
    chain, roots, stack_level, stack_node, stack_gap = _search_scratch(level_starts)
    u = range_search(coefficients, boxes, level_starts, slack, point, u_low, u_high, closed,
                     chain, roots, stack_level, stack_node, stack_gap)  # fmt: skip
    return u, _distance(own, u_nodes, s_nodes, segment_first, closed, certified, u)
