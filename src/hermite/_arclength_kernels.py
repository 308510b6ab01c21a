"""Numba kernels for arc-length tables; :mod:`hermite._arclength_reference` is their NumPy twin.

A table is a sequence of ``m`` intervals of the spline parameter, ``[u_nodes[j], u_nodes[j+1]]``,
each inside one segment, with the distance ``s_nodes[j]`` at its start. Within interval ``j``,
``sigma = (s - s_j) / (s_{j+1} - s_j)`` in [0, 1] maps to the parameter linearly (chord tables,
``inverse`` of width 0) or through a Chebyshev series ``inverse[j]`` of degree 16 taking
``2 sigma - 1`` to ``2 (u - u_j) / (u_{j+1} - u_j) - 1`` (certified tables).

Small helpers that take arrays are inlined (``inline="always"``): a call between jitted
functions that passes arrays costs reference-count updates, which dominate a short query.

For one cheap call from Python, everything a query needs lives in one float64 buffer (see
:func:`hermite._arclength_reference.pack`): passing one array to a jitted function costs far
less than passing seven.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from hermite._arclength_reference import (
    CC_CUMULATIVE,
    CC_NODES,
    CHEB_FROM_VALUES,
    GL_NODES,
    GL_WEIGHTS,
    INTEGRAL_FROM_VALUES,
    MAX_DEPTH,
    ZERO_SPEED,
)
from hermite._arclength_reference import INVERSE_ORDER as _INVERSE_ORDER
from hermite._arclength_reference import ROUGH_CHORDS as _ROUGH_CHORDS
from hermite._jit import kernel, readonly_array
from hermite._spline_kernels import locate_segment
from hermite._validation import FloatArray

__all__ = [
    "bucket_starts",
    "build_certified",
    "chord_nodes",
    "distance_at",
    "locate_interval",
    "param_at",
    "sample",
    "sample_one",
]

# Positions in the buffer's header (see the reference's ``pack``).
_N_SEGMENTS, _DIM, _N_INTERVALS, _ORDER, _N_BUCKETS, _BUCKET_SCALE, _LENGTH, _CLOSED = range(8)
_CERTIFIED, _OFF_COEF, _OFF_U, _OFF_S, _OFF_INV, _OFF_BUCKET, _OFF_SEGFIRST = range(8, 15)


@kernel(nogil=True)
def _unpack(buffer: FloatArray) -> tuple:  # type: ignore[type-arg]
    n_segments, dim, m = int(buffer[_N_SEGMENTS]), int(buffer[_DIM]), int(buffer[_N_INTERVALS])
    order, n_buckets = int(buffer[_ORDER]), int(buffer[_N_BUCKETS])
    o = int(buffer[_OFF_COEF])
    coefficients = buffer[o : o + n_segments * 4 * dim].reshape((n_segments, 4, dim))
    o = int(buffer[_OFF_U])
    u_nodes = buffer[o : o + m + 1]
    o = int(buffer[_OFF_S])
    s_nodes = buffer[o : o + m + 1]
    o = int(buffer[_OFF_INV])
    inverse = buffer[o : o + m * order].reshape((m, order))
    o = int(buffer[_OFF_BUCKET])
    buckets = buffer[o : o + n_buckets + 1]
    o = int(buffer[_OFF_SEGFIRST])
    segment_first = buffer[o : o + n_segments + 1]
    return coefficients, u_nodes, s_nodes, inverse, buckets, segment_first


@kernel(nogil=True, inline="always")
def _speed(coefficients: FloatArray, segment: int, t: float) -> float:
    """|P'(t)| on one segment, by Horner on the derivative."""
    total = 0.0
    for j in range(coefficients.shape[2]):
        d = (3.0 * coefficients[segment, 3, j] * t + 2.0 * coefficients[segment, 2, j]) * t
        d += coefficients[segment, 1, j]
        total += d * d
    return math.sqrt(total)


@kernel(
    nb.types.Tuple((nb.float64[::1], nb.float64[::1]))(readonly_array(3), nb.int64),
    nogil=True,
)
def chord_nodes(coefficients: FloatArray, samples: int) -> tuple[FloatArray, FloatArray]:
    """Parameters and cumulative chord lengths at ``samples`` equal steps of every segment."""
    n_segments, _, dim = coefficients.shape
    u_nodes = np.empty(n_segments * samples + 1)
    s_nodes = np.empty(n_segments * samples + 1)
    previous = np.empty(dim)
    u_nodes[0] = 0.0
    s_nodes[0] = 0.0
    total = 0.0
    for i in range(n_segments):
        for j in range(dim):  # each segment from its own exact start point
            previous[j] = coefficients[i, 0, j]
        for k in range(1, samples + 1):
            t = k / samples
            squared = 0.0
            for j in range(dim):
                c = coefficients[i, 3, j] * t + coefficients[i, 2, j]
                current = (c * t + coefficients[i, 1, j]) * t + coefficients[i, 0, j]
                squared += (current - previous[j]) ** 2
                previous[j] = current
            total += math.sqrt(squared)
            u_nodes[i * samples + k] = i + t
            s_nodes[i * samples + k] = total
    return u_nodes, s_nodes


@kernel(nogil=True)
def _push_halves(
    stack_a: FloatArray,
    stack_b: FloatArray,
    stack_depth: npt.NDArray[np.int64],
    top: int,
    a: float,
    b: float,
    depth: int,
) -> int:
    """Push the right half, then the left, so intervals are accepted left to right."""
    middle = 0.5 * (a + b)
    top += 1
    stack_a[top], stack_b[top], stack_depth[top] = middle, b, depth + 1
    top += 1
    stack_a[top], stack_b[top], stack_depth[top] = a, middle, depth + 1
    return top


@kernel(nogil=True)
def _grow(array: FloatArray, size: int) -> FloatArray:
    bigger = np.empty(size)
    bigger[: array.shape[0]] = array
    return bigger


@kernel(nogil=True)
def _grow_rows(array: FloatArray, rows: int) -> FloatArray:
    bigger = np.zeros((rows, array.shape[1]))
    bigger[: array.shape[0]] = array
    return bigger


@kernel(nogil=True, inline="always")
def _clenshaw_many(coefficients: FloatArray, x: FloatArray, upper: FloatArray,
                   lower: FloatArray, out: FloatArray) -> None:  # fmt: skip
    """Evaluate a Chebyshev series ``sum c_k T_k(x)`` at many points (Clenshaw), into ``out``.

    The inner loop runs across the points, so the compiler can vectorise it; ``upper`` and
    ``lower`` are scratch arrays of the size of ``x``.
    """
    n = x.shape[0]
    for p in range(n):
        upper[p] = 0.0
        lower[p] = 0.0
    for k in range(coefficients.shape[0] - 1, 0, -1):
        c = coefficients[k]
        for p in range(n):
            value = 2.0 * x[p] * upper[p] - lower[p] + c
            lower[p] = upper[p]
            upper[p] = value
    for p in range(n):
        out[p] = x[p] * upper[p] - lower[p] + coefficients[0]


@kernel(nogil=True)
def _invert_nodes(
    integral: FloatArray,
    node_s: FloatArray,
    speeds: FloatArray,
    coefficients: FloatArray,
    segment: int,
    a: float,
    half: float,
    work: FloatArray,
    out: FloatArray,
) -> None:
    """Solve for ``x`` in [-1, 1] where ``half * integral(x)`` hits each Chebyshev fraction.

    The targets are the Chebyshev fractions of the interval's length; ``work`` is scratch of
    shape (7, n).

    The first guess is the cubic Hermite interpolant of ``x(s)`` between the two nearest nodes
    (slopes ``dx/ds = 1 / (half |P'|)``); Newton steps, taken for all points together and kept
    inside a bisection bracket, polish it.
    """
    n = CC_NODES.shape[0]
    length = node_s[n - 1]
    target, low, high, residual, upper, lower = work[0], work[1], work[2], work[3], work[4], work[5]
    j = 0
    for k in range(n):
        target[k] = 0.5 * (CC_NODES[k] + 1.0) * length
        while j < n - 2 and node_s[j + 1] <= target[k]:
            j += 1
        low[k], high[k] = CC_NODES[j], CC_NODES[j + 1]
        span = node_s[j + 1] - node_s[j]
        theta = (target[k] - node_s[j]) / span if span > 0.0 else 0.5
        x = low[k] + (high[k] - low[k]) * theta
        if speeds[j] > 0.0 and speeds[j + 1] > 0.0:
            guess = (
                low[k] * (1.0 + 2.0 * theta) * (1.0 - theta) ** 2
                + high[k] * theta * theta * (3.0 - 2.0 * theta)
                + span / (half * speeds[j]) * theta * (1.0 - theta) ** 2
                + span / (half * speeds[j + 1]) * theta * theta * (theta - 1.0)
            )
            if low[k] <= guess <= high[k]:
                x = guess
        out[k] = x
    for _ in range(60):
        _clenshaw_many(integral, out, upper, lower, residual)
        largest = 0.0
        for k in range(1, n - 1):
            x = out[k]
            excess = half * residual[k] - target[k]
            if excess > 0.0:
                high[k] = x
            else:
                low[k] = x
            slope = half * _speed(coefficients, segment, a + half * (x + 1.0))
            step = excess / slope if slope > 0.0 else math.inf
            candidate = x - step
            if abs(step) > 1e-9 and not low[k] <= candidate <= high[k]:
                candidate = 0.5 * (low[k] + high[k])
                step = math.inf if high[k] - low[k] > 1e-15 else 0.0
            out[k] = candidate
            largest = max(largest, abs(step))
        if largest <= 1e-9:  # one more Newton step from here would change x by ~1e-17
            break
    out[0], out[n - 1] = -1.0, 1.0


@kernel(nogil=True, inline="always")
def _rough_length(coefficients: FloatArray, segment: int) -> float:
    """Sum of 16 equal-parameter chords of one segment: a lower bound of its length."""
    total = 0.0
    for k in range(1, _ROUGH_CHORDS + 1):
        t0, t1 = (k - 1) / _ROUGH_CHORDS, k / _ROUGH_CHORDS
        squared = 0.0
        for j in range(coefficients.shape[2]):
            c = coefficients[segment, :, j]
            gap = ((c[3] * t1 + c[2]) * t1 + c[1]) * t1 - ((c[3] * t0 + c[2]) * t0 + c[1]) * t0
            squared += gap * gap
        total += math.sqrt(squared)
    return total


@kernel(
    nb.types.Tuple((nb.float64[::1], nb.float64[::1], nb.float64[:, ::1], nb.float64[:, ::1]))(
        readonly_array(3), nb.float64
    ),
    nogil=True,
)
def build_certified(
    coefficients: FloatArray, tolerance: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Adaptive arc-length table with a spectral inverse ``u(s)`` on every interval.

    Each segment gets an error budget of ``tolerance`` times its rough length (16 chords, a
    lower bound of its length), and is bisected until, on every interval, (a) the tail of the
    degree-16 Chebyshev interpolant of the speed ``|P'|`` bounds the length's quadrature error
    by ``tolerance / 4`` of the interval's length (or by the interval's share of a quarter of
    the budget, whichever is larger), and (b) the degree-16 Chebyshev interpolant of ``u`` in
    the normalised distance misses the distance by at most a quarter of the budget at each of
    the 15 interior quadrature nodes and the 16 points halfway between nodes. A segment's
    intervals so depend on that segment alone: tables built in chunks, or edited a few
    segments at a time, equal the table built in one go.

    Returns ``u_nodes``, ``s_nodes``, ``inverse`` (m, 17: Chebyshev coefficients of the
    interval's normalised parameter as a function of its normalised distance, both on
    [-1, 1]) and per-segment ``stats`` (n_segments, 3): the largest inversion error, the summed
    quadrature error estimates and the number of intervals left at the depth limit.
    """
    n_segments = coefficients.shape[0]
    n = CC_NODES.shape[0]
    capacity = 8 * n_segments + 16
    u_nodes = np.empty(capacity + 1)
    s_nodes = np.empty(capacity + 1)
    inverse = np.zeros((capacity, n))
    u_nodes[0] = 0.0
    s_nodes[0] = 0.0
    m = 0
    total = 0.0
    stats = np.zeros((n_segments, 3))
    speeds = np.empty(n)
    node_s = np.empty(n)
    integral = np.empty(n + 1)
    targets = np.empty(n)
    trial = np.empty(n)
    scaled = np.empty(n)
    midpoints = np.empty(n - 1)
    mid_speeds = np.empty(n - 1)
    mid_s = np.empty(n - 1)
    work = np.empty((7, n))
    stack_a = np.empty(MAX_DEPTH + 2)
    stack_b = np.empty(MAX_DEPTH + 2)
    stack_depth = np.empty(MAX_DEPTH + 2, dtype=np.int64)
    for i in range(n_segments):
        budget = tolerance * _rough_length(coefficients, i)
        top = 0
        stack_a[0], stack_b[0], stack_depth[0] = 0.0, 1.0, 0
        while top >= 0:
            a, b, depth = stack_a[top], stack_b[top], stack_depth[top]
            top -= 1
            half = 0.5 * (b - a)
            for k in range(n):
                speeds[k] = _speed(coefficients, i, a + half * (CC_NODES[k] + 1.0))
            tail = 0.0
            for row in range(n - 2, n):
                term = 0.0
                for k in range(n):
                    term += CHEB_FROM_VALUES[row, k] * speeds[k]
                tail += abs(term)
            fine = 0.0
            for q in range(n):
                fine += CC_CUMULATIVE[n - 1, q] * speeds[q]
            fine *= half
            estimate = 2.0 * half * tail
            can_split = depth < MAX_DEPTH
            # relative to the interval's length, with a floor that sums to budget / 4
            allowed = 0.25 * max(tolerance * fine, budget * (b - a))
            if can_split and estimate > allowed:
                top = _push_halves(stack_a, stack_b, stack_depth, top, a, b, depth)
                continue
            for k in range(n - 1):
                cumulative = 0.0
                for q in range(n):
                    cumulative += CC_CUMULATIVE[k, q] * speeds[q]
                node_s[k] = half * cumulative
            node_s[n - 1] = fine
            error = 0.0
            trial[:] = 0.0
            trial[1] = 1.0  # a point (zero length): any parameter in it will do
            if fine > 0.0:
                for row in range(n + 1):
                    term = 0.0
                    for k in range(n):
                        term += INTEGRAL_FROM_VALUES[row, k] * speeds[k]
                    integral[row] = term
                _invert_nodes(integral, node_s, speeds, coefficients, i, a, half, work, targets)
                for row in range(n):
                    term = 0.0
                    for k in range(n):
                        term += CHEB_FROM_VALUES[row, k] * targets[k]
                    trial[row] = term
                # check the inverse at the nodes and halfway between them (distances there
                # from the integral's series): 31 points, none of them interpolation points
                for k in range(n - 1):
                    midpoints[k] = 0.5 * (CC_NODES[k] + CC_NODES[k + 1])
                    mid_speeds[k] = _speed(coefficients, i, a + half * (midpoints[k] + 1.0))
                _clenshaw_many(integral, midpoints, work[4, :-1], work[5, :-1], mid_s)
                for k in range(n):
                    scaled[k] = 2.0 * node_s[k] / fine - 1.0
                _clenshaw_many(trial, scaled, work[4], work[5], work[6])
                for k in range(1, n - 1):
                    x = min(max(work[6, k], -1.0), 1.0)
                    error = max(error, abs(x - CC_NODES[k]) * half * speeds[k])
                for k in range(n - 1):
                    scaled[k] = 2.0 * half * mid_s[k] / fine - 1.0
                _clenshaw_many(trial, scaled[:-1], work[4, :-1], work[5, :-1], work[6, :-1])
                for k in range(n - 1):
                    x = min(max(work[6, k], -1.0), 1.0)
                    error = max(error, abs(x - midpoints[k]) * half * mid_speeds[k])
                if not math.isfinite(error):
                    error = math.inf
            if can_split and error > 0.25 * budget:
                top = _push_halves(stack_a, stack_b, stack_depth, top, a, b, depth)
                continue
            if not can_split:
                stats[i, 2] += 1.0
            if m == capacity:
                capacity *= 2
                u_nodes = _grow(u_nodes, capacity + 1)
                s_nodes = _grow(s_nodes, capacity + 1)
                inverse = _grow_rows(inverse, capacity)
            inverse[m] = trial
            total += fine
            stats[i, 0] = max(stats[i, 0], error)
            stats[i, 1] += estimate
            m += 1
            u_nodes[m] = i + b
            s_nodes[m] = total
    return u_nodes[: m + 1], s_nodes[: m + 1], inverse[:m], stats


@kernel(nb.void(readonly_array(1), nb.float64, nb.float64[::1]), nogil=True)
def bucket_starts(s_nodes: FloatArray, scale: float, out: FloatArray) -> None:
    """Fill ``out[b]`` with the last interval ``j`` where ``s_nodes[j] <= b / scale``.

    One merge pass over the sorted nodes; results are clipped to [0, m - 1].
    """
    m = s_nodes.shape[0] - 1
    j = 0
    for b in range(out.shape[0]):
        edge = b / scale if scale > 0.0 else 0.0
        while j < m - 1 and s_nodes[j + 1] <= edge:
            j += 1
        out[b] = j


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
    for k in range(_INVERSE_ORDER - 1, 0, -1):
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
    scale, length, closed = buffer[_BUCKET_SCALE], buffer[_LENGTH], buffer[_CLOSED] != 0.0
    for q in range(d.shape[0]):
        x = _wrap(d[q], length, closed, clamp)
        if math.isnan(x):
            return q
        out[q] = _param_linear(buckets, scale, u_nodes, s_nodes, x)
    return -1


@kernel(nogil=True)
def _param_at_chebyshev(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    _, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale, length, closed = buffer[_BUCKET_SCALE], buffer[_LENGTH], buffer[_CLOSED] != 0.0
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
    if buffer[_ORDER] == 0:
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
        _positions(coefficients, u, buffer[_CLOSED] != 0.0, out)
    else:
        _derivatives_by_distance(coefficients, u, nu, buffer[_CLOSED] != 0.0, out)
    return -1


@kernel(nb.void(readonly_array(1), nb.float64, nb.int64, nb.float64[::1]), nogil=True)
def sample_one(buffer: FloatArray, d: float, nu: int, out: FloatArray) -> None:
    """One already validated distance in [0, length]: the scalar fast path of :func:`sample`."""
    coefficients, u_nodes, s_nodes, inverse, buckets, _ = _unpack(buffer)
    scale = buffer[_BUCKET_SCALE]
    if buffer[_ORDER] == 0:
        u = _param_linear(buckets, scale, u_nodes, s_nodes, d)
    else:
        u = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, d)
    dim = coefficients.shape[2]
    row = out.reshape((1, dim))
    closed = buffer[_CLOSED] != 0.0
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
    n_segments = coefficients.shape[0]
    closed = buffer[_CLOSED] != 0.0
    certified = buffer[_CERTIFIED] != 0.0
    for q in range(u.shape[0]):
        x = u[q]
        if not math.isfinite(x):
            return q
        segment, t = locate_segment(x, n_segments, closed)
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
                total += GL_WEIGHTS[k] * _speed(
                    coefficients, segment, start - segment + half * (GL_NODES[k] + 1.0)
                )
            # within the interval's own distances, so the map stays monotone across nodes
            out[q] = min(max(s_nodes[low] + half * total, s_nodes[low]), s_nodes[low + 1])
        else:
            span = u_nodes[low + 1] - start
            fraction = (x - start) / span if span > 0.0 else 0.0
            out[q] = s_nodes[low] + fraction * (s_nodes[low + 1] - s_nodes[low])
    return -1
