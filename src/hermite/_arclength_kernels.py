"""Numba kernels that query arc-length tables: parameter, point and distance by distance.

Their NumPy twins are in :mod:`hermite._arclength_reference`; the tables are built by
:mod:`hermite._arclength_build_kernels` and laid out as :mod:`hermite._table_layout` says.
Within interval ``j``, ``sigma = (s - s_j) / (s_{j+1} - s_j)`` in [0, 1] maps to the parameter
linearly (chord tables, ``inverse`` of width 0) or through the interval's Chebyshev series
(certified tables).

Reference counts rule a short query (see :mod:`hermite._interval_kernels`), so the loops
here write bodies out rather than call helpers that loop.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hermite._interval_kernels import BLOCK as BLOCK
from hermite._interval_kernels import LARGE, block_parameters
from hermite._interval_kernels import _unpack as _unpack
from hermite._interval_kernels import _wrap as _wrap
from hermite._interval_kernels import locate_interval as locate_interval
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


@kernel(nb.int64(readonly_array(1), readonly_array(1), nb.boolean, nb.float64[::1]), nogil=True)
def param_at(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    """Spline parameter at each distance; the index of the first bad distance, or -1.

    A distance is bad when it is not finite or, without ``clamp``, outside an open curve.
    """
    _, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale, length, closed = buffer[BUCKET_SCALE], buffer[LENGTH], buffer[CLOSED] != 0.0
    intervals, sigmas = np.empty(BLOCK, dtype=np.int64), np.empty(BLOCK)
    rows = np.empty((INVERSE_ORDER, BLOCK))
    for first in range(0, d.shape[0], BLOCK):
        stop = min(first + BLOCK, d.shape[0])
        bad = block_parameters(u_nodes, s_nodes, inverse, buckets, scale, length, closed, clamp,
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
    intervals, sigmas, u = np.empty(BLOCK, dtype=np.int64), np.empty(BLOCK), np.empty(BLOCK)
    rows = np.empty((INVERSE_ORDER, BLOCK))
    first_scratch, second_scratch = np.empty(dim), np.empty(dim)
    for first in range(0, d.shape[0], BLOCK):
        count = min(BLOCK, d.shape[0] - first)
        bad = block_parameters(u_nodes, s_nodes, inverse, buckets, scale, length, closed,
                                clamp, d[first : first + count], intervals, sigmas, rows,
                                u)  # fmt: skip
        if bad >= 0:
            return first + bad
        if nu != 0:
            for p in range(count):
                _evaluate_by_distance(coefficients, u[p], nu, closed, out, first + p,
                                      first_scratch, second_scratch)  # fmt: skip
            continue
        for p in range(count if coefficients.size > LARGE else 0):  # as in block_parameters
            segment = locate_segment(u[p], n_segments, closed)[0]
            sigmas[p] = coefficients[segment, 0, 0] + coefficients[segment, 3, dim - 1]
        for p in range(count):
            segment, t = locate_segment(u[p], n_segments, closed)
            for j in range(dim):
                value = coefficients[segment, 3, j] * t + coefficients[segment, 2, j]
                value = value * t + coefficients[segment, 1, j]
                out[first + p, j] = value * t + coefficients[segment, 0, j]
    return -1


@kernel(nb.void(readonly_array(1), nb.float64, nb.int64, nb.float64[::1]))
def sample_one(buffer: FloatArray, d: float, nu: int, out: FloatArray) -> None:
    """One already validated distance in [0, length]: the scalar fast path of :func:`sample`.

    The operations of :func:`_param_linear` or :func:`_param_chebyshev`, then of the position,
    on the buffer indexed by offset and written out here: views of its sections, and arrays
    taken by an inlined helper that loops, cost reference-count calls, most of this query.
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
        u = start + (buffer[u_nodes + low + 1] - start) * sigma
    else:
        series = inverse + low * order  # Clenshaw as in _param_chebyshev
        y = 2.0 * sigma - 1.0
        upper = 0.0
        lower = 0.0
        for k in range(INVERSE_ORDER - 1, 0, -1):
            temp = 2.0 * y * upper - lower + buffer[series + k]
            lower = upper
            upper = temp
        x = y * upper - lower + buffer[series]
        x = -1.0 if (x < -1.0 or sigma <= 0.0) else (1.0 if (x > 1.0 or sigma >= 1.0) else x)
        u = start + 0.5 * (buffer[u_nodes + low + 1] - start) * (x + 1.0)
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
    the interval's start (the curve's end gets the length exactly). Returns the index of the
    first non-finite ``u``, or -1.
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
    if x >= u_nodes[low + 1]:  # the curve's end: its node's distance, exactly
        return s_nodes[low + 1]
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
