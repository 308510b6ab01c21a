"""Numba kernels for the closest point near a previous one: a follower's frame in one call.

They chain the arc-length queries of :mod:`hermite._arclength_kernels` (a window's ends as
parameters, the closest point's distance) around the windowed search of
:mod:`hermite._closest_kernels`; their NumPy twins are in :mod:`hermite._arclength_reference`.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hermite._arclength_kernels import _distance, _param_chebyshev, _param_linear
from hermite._closest_kernels import range_search
from hermite._interval_kernels import _unpack, _wrap
from hermite._jit import kernel, readonly_array
from hermite._table_layout import BUCKET_SCALE, CERTIFIED, CLOSED, LENGTH, ORDER
from hermite._validation import FloatArray

__all__ = ["closest_near", "closest_near_one"]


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
