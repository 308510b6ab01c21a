"""Numba kernels for batches of paths: every path's table built, and queried, in one call.

A batch's tables are the one-path tables of :mod:`hermite._table_layout`, laid end to end in
one buffer, path ``p`` at ``buffer[starts[p]:starts[p + 1]]``. The kernels run the one-path
build and query kernels on each path's slice, so each path's table, and each answer, is the
one-path API's bit for bit: only the Python overhead between paths is gone. Their NumPy twin is
:mod:`hermite._batch_reference`.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hermite._arclength_build_kernels import bucket_starts, build_certified, chord_nodes
from hermite._arclength_kernels import BLOCK, _evaluate_by_distance, _unpack, param_at, sample
from hermite._jit import kernel, readonly_array
from hermite._quadrature import FALLING, INVERSE_ORDER
from hermite._spline_kernels import locate_segment
from hermite._table_layout import (
    BUCKET_SCALE,
    CERTIFIED,
    CLOSED,
    DIM,
    HEADER,
    LENGTH,
    N_BUCKETS,
    N_INTERVALS,
    N_SEGMENTS,
    OFFSETS,
    ORDER,
)
from hermite._validation import FloatArray, IntArray

__all__ = [
    "build_tables",
    "evaluate",
    "group_by_path",
    "param_grouped",
    "sample_grouped",
    "sample_sorted",
]

_FALLING = np.ascontiguousarray(FALLING)
_int_array = nb.int64[::1]
_readonly_ints = nb.types.Array(nb.int64, 1, "C", readonly=True)


@kernel(nogil=True)
def _grow(buffer: FloatArray, needed: int) -> FloatArray:
    """``buffer`` with room for ``needed`` numbers (doubling), its contents kept."""
    if needed <= buffer.shape[0]:
        return buffer
    larger = np.empty(max(needed, 2 * buffer.shape[0]))
    larger[: buffer.shape[0]] = buffer
    return larger


@kernel(
    nb.types.Tuple((nb.float64[::1], _int_array, nb.float64[:, ::1]))(
        readonly_array(3), _readonly_ints, nb.int64, nb.float64, nb.boolean
    ),
    nogil=True,
)
def build_tables(
    coefficients: FloatArray, segment_offsets: IntArray, samples: int, tolerance: float,
    closed: bool,
) -> tuple[FloatArray, IntArray, FloatArray]:  # fmt: skip
    """The tables of every path, end to end: ``(buffer, starts, stats)``.

    Path ``p`` has segments ``segment_offsets[p]:segment_offsets[p + 1]`` of ``coefficients``;
    ``samples > 0`` builds chord tables, else certified ones to ``tolerance``. Each path's
    slice of ``buffer`` is what :func:`hermite._arclength_build.pack` makes of the same
    intervals; ``stats`` holds the certified build's per-segment stats (zeros for chords).
    """
    n_paths = segment_offsets.shape[0] - 1
    n_total, _, dim = coefficients.shape
    stats = np.zeros((n_total, 3))
    starts = np.empty(n_paths + 1, dtype=np.int64)
    # a chord table's size is known; a certified one's, guessed at 8 intervals a segment
    intervals = samples if samples > 0 else 8
    width = 0 if samples > 0 else INVERSE_ORDER
    per_segment = 4 * dim + 1 + intervals * (width + 3)
    buffer = np.empty(per_segment * n_total + (HEADER + 4) * n_paths + 64)
    end = 0
    for p in range(n_paths):
        first, stop = segment_offsets[p], segment_offsets[p + 1]
        part = coefficients[first:stop]
        n_segments = stop - first
        if samples > 0:
            u_nodes, s_nodes = chord_nodes(part, samples)
            inverse = np.zeros((u_nodes.shape[0] - 1, 0))
        else:
            u_nodes, s_nodes, inverse, part_stats = build_certified(part, tolerance)
            stats[first:stop] = part_stats
        m, order = inverse.shape
        length = s_nodes[m]
        sizes = (n_segments * 4 * dim, m + 1, m + 1, m * order, m + 1, n_segments + 1)
        total = HEADER
        for size in sizes:
            total += size
        buffer = _grow(buffer, end + total)
        starts[p] = end
        table = buffer[end : end + total]
        table[:HEADER] = 0.0
        scale = m / length if length > 0.0 else 0.0
        table[N_SEGMENTS], table[DIM], table[N_INTERVALS] = n_segments, dim, m
        table[ORDER], table[N_BUCKETS], table[BUCKET_SCALE] = order, m, scale
        table[LENGTH], table[CLOSED], table[CERTIFIED] = length, closed, samples <= 0
        offset = HEADER
        for k in range(6):
            table[OFFSETS + k] = offset
            offset += sizes[k]
        o = HEADER
        table[o : o + sizes[0]] = part.reshape(-1)
        o += sizes[0]
        table[o : o + m + 1] = u_nodes
        o += m + 1
        table[o : o + m + 1] = s_nodes
        o += m + 1
        table[o : o + m * order] = inverse.reshape(-1)
        o += m * order
        bucket_starts(s_nodes, scale, table[o : o + m + 1])
        o += m + 1
        table[o : o + n_segments + 1] = np.searchsorted(u_nodes[:-1], np.arange(n_segments + 1.0))
        end += total
    starts[n_paths] = end
    return buffer[:end].copy(), starts, stats


@kernel(
    nb.types.Tuple((_int_array, _int_array))(_readonly_ints, nb.int64),
    nogil=True,
)
def group_by_path(path_index: IntArray, n_paths: int) -> tuple[IntArray, IntArray]:
    """Query positions grouped by path (a counting sort, stable): ``(order, offsets)``.

    The queries of path ``p`` are ``order[offsets[p]:offsets[p + 1]]``, in their own order.
    ``path_index`` is already checked to lie in ``[0, n_paths)``.
    """
    offsets = np.zeros(n_paths + 1, dtype=np.int64)
    for q in range(path_index.shape[0]):
        offsets[path_index[q] + 1] += 1
    for p in range(n_paths):
        offsets[p + 1] += offsets[p]
    order = np.empty(path_index.shape[0], dtype=np.int64)
    fill = offsets[:-1].copy()
    for q in range(path_index.shape[0]):
        p = path_index[q]
        order[fill[p]] = q
        fill[p] += 1
    return order, offsets


@kernel(
    nb.int64(
        readonly_array(1),
        _readonly_ints,
        _readonly_ints,
        readonly_array(1),
        nb.int64,
        nb.boolean,
        nb.float64[:, ::1],
    ),
    nogil=True,
)
def sample_grouped(buffer: FloatArray, starts: IntArray, query_offsets: IntArray, d: FloatArray,
                   nu: int, clamp: bool, out: FloatArray) -> int:  # fmt: skip
    """:func:`hermite._arclength_kernels.sample` on each path's distances, grouped by path.

    Path ``p``'s distances are ``d[query_offsets[p]:query_offsets[p + 1]]``, answered into the
    same rows of ``out``. Returns the first bad distance's index, or -1.
    """
    for p in range(starts.shape[0] - 1):
        first, stop = query_offsets[p], query_offsets[p + 1]
        if first == stop:
            continue
        table = buffer[starts[p] : starts[p + 1]]
        bad = sample(table, d[first:stop], nu, clamp, out[first:stop])
        if bad >= 0:
            return first + bad
    return -1


@kernel(
    nb.int64(
        readonly_array(1),
        _readonly_ints,
        _readonly_ints,
        readonly_array(1),
        nb.boolean,
        nb.float64[::1],
    ),
    nogil=True,
)
def param_grouped(buffer: FloatArray, starts: IntArray, query_offsets: IntArray, d: FloatArray,
                  clamp: bool, out: FloatArray) -> int:  # fmt: skip
    """:func:`hermite._arclength_kernels.param_at` on each path's distances, grouped by path."""
    for p in range(starts.shape[0] - 1):
        first, stop = query_offsets[p], query_offsets[p + 1]
        if first == stop:
            continue
        table = buffer[starts[p] : starts[p + 1]]
        bad = param_at(table, d[first:stop], clamp, out[first:stop])
        if bad >= 0:
            return first + bad
    return -1


@kernel(
    nb.float64[:, ::1](
        readonly_array(3),
        readonly_array(3),
        _readonly_ints,
        _readonly_ints,
        readonly_array(1),
        nb.int64,
        nb.boolean,
    ),
    nogil=True,
)
def evaluate(coefficients: FloatArray, ends: FloatArray, segment_offsets: IntArray,
             path_index: IntArray, u: FloatArray, nu: int, closed: bool) -> FloatArray:  # fmt: skip
    """The ``nu``-th derivative of path ``path_index[q]`` at its parameter ``u[q]``.

    The operations of :func:`hermite._spline_kernels.spline_evaluate` on the path's segments,
    ``ends[p]`` being its exact last point and incoming tangent.
    """
    dim = coefficients.shape[2]
    result = np.empty((u.shape[0], dim))
    for q in range(u.shape[0]):
        p = path_index[q]
        first = segment_offsets[p]
        index, t = locate_segment(u[q], segment_offsets[p + 1] - first, closed)
        if t == 1.0 and nu <= 1:  # the last knot: its own point and tangent
            for j in range(dim):
                result[q, j] = ends[p, nu, j]
            continue
        for j in range(dim):
            value = 0.0
            for k in range(3 - nu, -1, -1):
                value = value * t + _FALLING[nu, k] * coefficients[first + index, k + nu, j]
            result[q, j] = value
    return result


@kernel(
    nb.void(
        readonly_array(1),
        _readonly_ints,
        _readonly_ints,
        readonly_array(1),
        nb.int64,
        nb.float64[:, ::1],
    ),
    nogil=True,
)
def sample_sorted(buffer: FloatArray, starts: IntArray, query_offsets: IntArray, d: FloatArray,
                  nu: int, out: FloatArray) -> None:  # fmt: skip
    """:func:`sample_grouped` for distances sorted within each path and inside ``[0, length]``.

    One walk along each path's intervals instead of a search per distance: the interval of a
    distance is the last one starting at or before it (a point gives way to the interval
    before it), as :func:`hermite._interval_kernels.locate_interval` finds. The parameters
    are then :func:`hermite._arclength_kernels.sample_one`'s operations, a block of distances
    side by side (the Clenshaw recurrence's latency hides behind its neighbours'), and so
    are the positions: the answers are :func:`sample_grouped`'s bit for bit. Evenly spaced
    points are such distances.
    """
    dim = out.shape[1]
    first_scratch, second_scratch = np.empty(dim), np.empty(dim)
    lows, sigmas, u = np.empty(BLOCK, dtype=np.int64), np.empty(BLOCK), np.empty(BLOCK)
    rows = np.empty((INVERSE_ORDER, BLOCK))
    ahead = np.empty(1)  # where the loads ahead go, so that they are not optimised away
    for p in range(starts.shape[0] - 1):
        base = starts[p]
        if p + 2 < starts.shape[0]:  # the next path's table, one load a cache line: loads
            touched = 0.0  # independent of each other, so their misses overlap (a third off)
            for i in range(starts[p + 1], starts[p + 2], 8):
                touched += buffer[i]
            ahead[0] = touched
        m, order = int(buffer[base + N_INTERVALS]), int(buffer[base + ORDER])
        n_segments, closed = int(buffer[base + N_SEGMENTS]), buffer[base + CLOSED] != 0.0
        u_nodes = base + int(buffer[base + OFFSETS + 1])
        s_nodes = base + int(buffer[base + OFFSETS + 2])
        inverse = base + int(buffer[base + OFFSETS + 3])
        coefficients = base + int(buffer[base + OFFSETS])
        walk = 0
        for first in range(query_offsets[p], query_offsets[p + 1], BLOCK):
            count = min(BLOCK, query_offsets[p + 1] - first)
            for k in range(count):
                x = d[first + k]
                while walk < m - 1 and buffer[s_nodes + walk + 1] <= x:
                    walk += 1
                low = walk
                while low > 0 and buffer[s_nodes + low + 1] == buffer[s_nodes + low]:
                    low -= 1
                span = buffer[s_nodes + low + 1] - buffer[s_nodes + low]
                lows[k] = low
                sigmas[k] = (x - buffer[s_nodes + low]) / span if span > 0.0 else 0.0
            if order == 0:
                for k in range(count):
                    start = buffer[u_nodes + lows[k]]
                    u[k] = start + (buffer[u_nodes + lows[k] + 1] - start) * sigmas[k]
            else:
                for k in range(count):  # the rows side by side: the loop below vectorises
                    series = inverse + lows[k] * order
                    for j in range(INVERSE_ORDER):
                        rows[j, k] = buffer[series + j]
                for k in range(count):  # Clenshaw as in sample_one
                    sigma = sigmas[k]
                    y = 2.0 * sigma - 1.0
                    upper = 0.0
                    lower = 0.0
                    for j in range(INVERSE_ORDER - 1, 0, -1):
                        temp = 2.0 * y * upper - lower + rows[j, k]
                        lower = upper
                        upper = temp
                    v = y * upper - lower + rows[0, k]
                    sigmas[k] = (
                        -1.0
                        if (v < -1.0 or sigma <= 0.0)
                        else (1.0 if (v > 1.0 or sigma >= 1.0) else v)
                    )
                for k in range(count):
                    start = buffer[u_nodes + lows[k]]
                    u[k] = start + 0.5 * (buffer[u_nodes + lows[k] + 1] - start) * (sigmas[k] + 1.0)
            if nu != 0:
                table = _unpack(buffer[base : starts[p + 1]])[0]
                for k in range(count):
                    _evaluate_by_distance(table, u[k], nu, closed, out, first + k,
                                          first_scratch, second_scratch)  # fmt: skip
                continue
            for k in range(count):
                w = u[k] % n_segments if closed else u[k]
                segment = 0 if w < 1.0 else (n_segments - 1 if w >= n_segments - 1 else int(w))
                t = w - segment
                row = coefficients + segment * 4 * dim
                for j in range(dim):
                    value = buffer[row + 3 * dim + j] * t + buffer[row + 2 * dim + j]
                    value = value * t + buffer[row + dim + j]
                    out[first + k, j] = value * t + buffer[row + j]
