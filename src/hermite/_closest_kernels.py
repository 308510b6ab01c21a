"""Numba kernels for the closest point on a spline; :mod:`hermite._closest_reference` is their twin.

On one segment, the squared distance ``|P(t) - X|^2`` is a sextic in ``t`` whose stationary points
are the roots of the quintic ``g(t) = (P(t) - X) . P'(t)``. All real roots of ``g`` in an interval
are found by isolation through its derivatives: the roots of ``g'''''`` (linear) split the
interval into pieces on which ``g''''`` is monotone, so each piece holds at most one root of
``g''''``, found by safeguarded Newton; those roots split the interval for ``g'''``, and so on up
to ``g``. The minimum over the roots and the interval's ends is the segment's nearest point.

A batch over the whole curve prunes segments with a bounding-box hierarchy: each segment's box
holds its Bezier control points (so the segment, their convex combination, lies inside), and
each level pairs up neighbouring boxes of the level below. Searching boxes nearest first and
skipping any box farther than the best point so far leaves a few segments per query to solve.
A search restricted to a range of the parameter (a follower's window) walks the same hierarchy,
entering only the nodes that overlap the range, so it solves only the segments of the range that
no box rules out; it prunes with a margin for rounding and breaks ties as the plain scan
:func:`closest_in_windows` does, so the two return the same parameters.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hermite._jit import kernel, readonly_array
from hermite._validation import FloatArray

__all__ = [
    "closest_in_ranges",
    "closest_in_windows",
    "closest_on_curve",
    "range_search",
    "segment_nearest",
]

_DEGREE = 5  # of g
_NEWTON_STEPS = 100  # a cap: safeguarded Newton converges in a handful, bisection in ~60
# Range search: a box is skipped only when farther than the best distance so far by this much
# relative to it, plus the caller's absolute slack, so rounding can never skip a tie.
_RELATIVE_SLACK = 1e-12


@kernel(nogil=True, inline="always")
def _polynomial(chain: FloatArray, order: int, t: float) -> float:
    """Value at ``t`` of row ``order`` of ``chain`` (coefficients of t^0..t^order), by Horner."""
    value = chain[order, order]
    for k in range(order - 1, -1, -1):
        value = value * t + chain[order, k]
    return value


@kernel(nogil=True, inline="always")
def _root_in(chain: FloatArray, order: int, low: float, high: float, f_low: float) -> float:
    """The one root of the monotone row ``order`` in ``[low, high]``, whose ends differ in sign."""
    t = 0.5 * (low + high)
    for _ in range(_NEWTON_STEPS):
        value = _polynomial(chain, order, t)
        if value == 0.0:
            return t
        if (value < 0.0) == (f_low < 0.0):
            low = t
            f_low = value
        else:
            high = t
        slope = _polynomial(chain, order - 1, t)  # row order - 1 is the derivative
        step = t - value / slope if slope != 0.0 else low - 1.0
        # Newton while it stays inside the bracket, bisection otherwise
        following = step if low < step < high else 0.5 * (low + high)
        if following == t or high - low <= 4e-16 * max(1.0, abs(t)):
            return following
        t = following
    return t


@kernel(nogil=True, inline="always")
def _squared_distance(coefficients: FloatArray, segment: int, point: FloatArray, t: float) -> float:
    c = coefficients[segment]
    total = 0.0
    for j in range(point.shape[0]):
        gap = ((c[3, j] * t + c[2, j]) * t + c[1, j]) * t + c[0, j] - point[j]
        total += gap * gap
    return total


@kernel(nogil=True)
def segment_nearest(coefficients: FloatArray, segment: int, point: FloatArray, low: float,
                    high: float, chain: FloatArray, roots: FloatArray
                    ) -> tuple[float, float]:  # fmt: skip
    """Squared distance and parameter of the nearest point of ``segment`` with t in [low, high].

    ``chain`` (6, 6) and ``roots`` (2, 6) are scratch space owned by the caller.
    """
    c = coefficients[segment]
    dim = point.shape[0]
    # g(t) = (P(t) - X) . P'(t): coefficient m sums d_i . (j + 1) c_{j+1} over i + j = m
    for m in range(_DEGREE + 1):
        total = 0.0
        for i in range(max(0, m - 2), min(3, m) + 1):
            j = m - i
            for axis in range(dim):
                d = c[i, axis] - point[axis] if i == 0 else c[i, axis]
                total += d * (j + 1) * c[j + 1, axis]
        chain[_DEGREE, m] = total
    # row k holds the (5 - k)-th derivative of g, of degree k
    for order in range(_DEGREE - 1, 0, -1):
        for k in range(order + 1):
            chain[order, k] = (k + 1) * chain[order + 1, k + 1]
    # roots of the linear row, then of each row above between the roots of the one below
    count = 0
    slope = chain[1, 1]
    if slope != 0.0:
        root = -chain[1, 0] / slope
        if low < root < high:
            roots[0, 0] = root
            count = 1
    current = 0
    for order in range(2, _DEGREE + 1):
        found = 0
        left = low
        f_left = _polynomial(chain, order, left)
        for piece in range(count + 1):
            right = roots[current, piece] if piece < count else high
            f_right = _polynomial(chain, order, right)
            if found == order:  # a row of degree `order` has no more roots
                break
            if f_left == 0.0:
                roots[1 - current, found] = left
                found += 1
            elif (f_left < 0.0) != (f_right < 0.0) and f_right != 0.0:
                roots[1 - current, found] = _root_in(chain, order, left, right, f_left)
                found += 1
            left = right
            f_left = f_right
        current = 1 - current
        count = found
    best_t = low
    best = _squared_distance(coefficients, segment, point, low)
    candidate = _squared_distance(coefficients, segment, point, high)
    if candidate < best:
        best, best_t = candidate, high
    for r in range(count):
        t = roots[current, r]
        candidate = _squared_distance(coefficients, segment, point, t)
        if candidate < best:
            best, best_t = candidate, t
    return best, best_t


@kernel(nogil=True, inline="always")
def _box_gap(boxes: FloatArray, node: int, point: FloatArray) -> float:
    """Squared distance from ``point`` to box ``node`` (zero inside it)."""
    total = 0.0
    for j in range(point.shape[0]):
        below = boxes[node, 0, j] - point[j]
        above = point[j] - boxes[node, 1, j]
        gap = below if below > 0.0 else (above if above > 0.0 else 0.0)
        total += gap * gap
    return total


@kernel(
    nb.int64(readonly_array(3), readonly_array(3), nb.int64[::1], readonly_array(2),
             nb.float64[::1]),
    nogil=True,
)  # fmt: skip
def closest_on_curve(coefficients: FloatArray, boxes: FloatArray, level_starts: np.ndarray,
                     points: FloatArray, out: FloatArray) -> int:  # fmt: skip
    """Parameter of the nearest point of the whole curve to each point into ``out``; -1.

    ``boxes`` (nodes, 2, dim) holds the hierarchy level by level from the segments up;
    level ``L`` starts at row ``level_starts[L]`` and its node ``i`` covers segments
    ``[i 2^L, (i + 1) 2^L)``. Ties go to the first segment found.
    """
    levels = level_starts.shape[0] - 1
    chain = np.empty((_DEGREE + 1, _DEGREE + 1))
    roots = np.empty((2, _DEGREE + 1))
    stack_level = np.empty(2 * levels + 2, dtype=np.int64)
    stack_node = np.empty(2 * levels + 2, dtype=np.int64)
    for q in range(points.shape[0]):
        point = points[q]
        best = math.inf
        best_u = 0.0
        stack_level[0] = levels - 1
        stack_node[0] = 0
        top = 1
        while top > 0:
            top -= 1
            level = stack_level[top]
            node = stack_node[top]
            if _box_gap(boxes, level_starts[level] + node, point) >= best:
                continue
            if level == 0:
                squared, t = segment_nearest(coefficients, node, point, 0.0, 1.0, chain, roots)
                if squared < best:
                    best = squared
                    best_u = node + t
                continue
            first = 2 * node
            second = first + 1
            below = level_starts[level - 1]
            if second < level_starts[level] - below:  # the pair's second member exists
                near, far = first, second
                if _box_gap(boxes, below + second, point) < _box_gap(boxes, below + first, point):
                    near, far = second, first
                stack_level[top] = level - 1
                stack_node[top] = far
                top += 1
            else:
                near = first
            stack_level[top] = level - 1
            stack_node[top] = near
            top += 1
        out[q] = best_u
    return -1


@kernel(
    nb.int64(readonly_array(3), readonly_array(2), readonly_array(2), nb.boolean,
             nb.float64[::1]),
    nogil=True,
)  # fmt: skip
def closest_in_windows(coefficients: FloatArray, points: FloatArray, windows: FloatArray,
                       periodic: bool, out: FloatArray) -> int:  # fmt: skip
    """Parameter of the nearest point with u in ``windows[q] = (low, high)`` for each point; -1.

    On a periodic curve ``high`` may exceed ``n_segments`` (the window wraps past the start);
    results lie in ``[0, n_segments]``. Ties go to the lowest parameter in the window. Every
    segment in the window is solved: :func:`closest_in_ranges` gives the same answers with
    pruning, and calls this for windows of one or two segments.
    """
    chain = np.empty((_DEGREE + 1, _DEGREE + 1))
    roots = np.empty((2, _DEGREE + 1))
    for q in range(points.shape[0]):
        out[q] = _scan_window(coefficients, points[q], windows[q, 0], windows[q, 1], periodic,
                              chain, roots)  # fmt: skip
    return -1


@kernel(nogil=True)
def _scan_window(coefficients: FloatArray, point: FloatArray, low: float, high: float,
                 periodic: bool, chain: FloatArray, roots: FloatArray) -> float:  # fmt: skip
    """The nearest point's parameter with u in ``[low, high]``, every segment there solved."""
    n_segments = coefficients.shape[0]
    best = math.inf
    best_u = low
    first = math.floor(low)
    last = math.ceil(high) - 1
    if last < first:
        last = first
    for lap_segment in range(first, last + 1):
        t_low = max(low - lap_segment, 0.0)
        t_high = min(high - lap_segment, 1.0)
        segment = lap_segment % n_segments if periodic else lap_segment
        if segment >= n_segments:  # an open curve's window ending at u = n_segments
            continue
        squared, t = segment_nearest(coefficients, segment, point, t_low, t_high, chain, roots)
        if squared < best:
            best = squared
            best_u = segment + t
    return best_u


@kernel(
    nb.int64(readonly_array(3), readonly_array(3), nb.int64[::1], nb.float64, readonly_array(2),
             readonly_array(2), nb.boolean, nb.float64[::1]),
    nogil=True,
)  # fmt: skip
def closest_in_ranges(coefficients: FloatArray, boxes: FloatArray, level_starts: np.ndarray,
                      slack: float, points: FloatArray, windows: FloatArray, periodic: bool,
                      out: FloatArray) -> int:  # fmt: skip
    """:func:`closest_in_windows`, pruned by the box hierarchy of :func:`closest_on_curve`; -1.

    The same answers as :func:`closest_in_windows` (ties go to the lowest parameter in the
    window) as long as ``slack`` bounds how far, by rounding, a segment's evaluated points may
    lie outside its box (the caller passes a small multiple of the coefficients' magnitude).
    A window is split into at most two runs of segment numbers (one on each lap of a periodic
    curve); one descent from the lowest node holding both, nearest box first, enters only the
    nodes whose segments overlap a run, and solves a segment once for each run holding it.
    """
    levels = level_starts.shape[0] - 1
    chain = np.empty((_DEGREE + 1, _DEGREE + 1))
    roots = np.empty((2, _DEGREE + 1))
    stack_level = np.empty(2 * levels + 2, dtype=np.int64)
    stack_node = np.empty(2 * levels + 2, dtype=np.int64)
    stack_gap = np.empty(2 * levels + 2)  # each node's box distance, computed once
    for q in range(points.shape[0]):
        out[q] = range_search(coefficients, boxes, level_starts, slack, points[q], windows[q, 0],
                              windows[q, 1], periodic, chain, roots, stack_level, stack_node,
                              stack_gap)  # fmt: skip
    return -1


@kernel(nogil=True, inline="always")
def range_search(coefficients: FloatArray, boxes: FloatArray, level_starts: np.ndarray,
                 slack: float, point: FloatArray, low: float, high: float, periodic: bool,
                 chain: FloatArray, roots: FloatArray, stack_level: np.ndarray,
                 stack_node: np.ndarray, stack_gap: FloatArray) -> float:  # fmt: skip
    """One query of :func:`closest_in_ranges`: the nearest point's parameter in ``[low, high]``.

    The rest is scratch, so that a caller looping over queries allocates it once: ``chain``
    (6, 6), ``roots`` (2, 6), and the descent's stack of levels, nodes (int64) and box
    distances, each of ``2 levels + 2``.
    """
    n_segments = coefficients.shape[0]
    levels = level_starts.shape[0] - 1
    first = math.floor(low)
    last = math.ceil(high) - 1
    if last < first:
        last = first
    if last - first < 2:  # one or two segments: nothing to prune, the plain scan
        return _scan_window(coefficients, point, low, high, periodic, chain, roots)
    lap_first, lap_last = (first // n_segments, last // n_segments) if periodic else (0, 0)
    if lap_last - lap_first > 1:  # more than one lap: outside the contract, but answered
        return _scan_window(coefficients, point, low, high, periodic, chain, roots)
    # the window as runs of segment numbers: one on each lap it touches
    base_0 = lap_first * n_segments
    first_0 = max(first - base_0, 0)
    last_0 = min(last - base_0, n_segments - 1)
    base_1 = base_0 + n_segments
    first_1 = 0
    last_1 = last - base_1 if lap_last > lap_first else -1
    if first_0 > last_0:  # an open curve's window at its very end
        first_0, last_0 = n_segments, -1
    span_first = min(first_0, first_1) if last_1 >= 0 else first_0
    span_last = max(last_0, last_1)
    if span_first > span_last:
        return low
    best = math.inf
    best_u = low
    best_lap = first - 1  # the window's position of the best segment: ties go to the lowest
    above = math.inf
    # start at the lowest node holding every segment of the runs
    level = 0
    while level < levels - 1 and (span_first >> level) != (span_last >> level):
        level += 1
    node = span_first >> level
    stack_level[0] = level
    stack_node[0] = node
    stack_gap[0] = _box_gap(boxes, level_starts[level] + node, point)
    top = 1
    while top > 0:
        top -= 1
        if stack_gap[top] > above:
            continue
        level = stack_level[top]
        node = stack_node[top]
        if level == 0:
            for run in range(2):
                if run == 0 and first_0 <= node <= last_0:
                    lap_segment = node + base_0
                elif run == 1 and first_1 <= node <= last_1:
                    lap_segment = node + base_1
                else:
                    continue
                t_low = max(low - lap_segment, 0.0)
                t_high = min(high - lap_segment, 1.0)
                squared, t = segment_nearest(coefficients, node, point, t_low, t_high,
                                             chain, roots)  # fmt: skip
                if squared < best or (squared == best and lap_segment < best_lap):
                    best = squared
                    best_u = node + t
                    best_lap = lap_segment
                    # boxes beyond this cannot hold a point as near, even by rounding
                    reach = math.sqrt(best) * (1.0 + _RELATIVE_SLACK) + slack
                    above = reach * reach
            continue
        below = level_starts[level - 1]
        width = level_starts[level] - below
        shift = level - 1
        # the children 2 node and 2 node + 1 that exist and overlap a run
        child = 2 * node
        lo, hi = child << shift, ((child + 1) << shift) - 1
        first_in = child < width and (
            (hi >= first_0 and lo <= last_0) or (hi >= first_1 and lo <= last_1)
        )
        lo, hi = (child + 1) << shift, ((child + 2) << shift) - 1
        second_in = child + 1 < width and (
            (hi >= first_0 and lo <= last_0) or (hi >= first_1 and lo <= last_1)
        )
        gap_first = _box_gap(boxes, below + child, point) if first_in else 0.0
        gap_second = _box_gap(boxes, below + child + 1, point) if second_in else 0.0
        # push the farther first, so that the nearer is searched first
        if first_in and second_in and gap_second < gap_first:
            stack_level[top], stack_node[top], stack_gap[top] = shift, child, gap_first
            top += 1
            first_in = False
        if second_in:
            stack_level[top], stack_node[top], stack_gap[top] = shift, child + 1, gap_second
            top += 1
        if first_in:
            stack_level[top], stack_node[top], stack_gap[top] = shift, child, gap_first
            top += 1
    return best_u
