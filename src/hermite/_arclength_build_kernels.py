"""Numba kernels that build arc-length tables: chord nodes, certified intervals, buckets.

Their NumPy twins are in :mod:`hermite._arclength_reference`; the queries on the tables they
build are in :mod:`hermite._arclength_kernels`. A certified table is a sequence of ``m``
intervals of the spline parameter, ``[u_nodes[j], u_nodes[j+1]]``, each inside one segment, with
the distance ``s_nodes[j]`` at its start and a Chebyshev series ``inverse[j]`` of degree 16
taking the normalised distance ``2 sigma - 1`` to the normalised parameter
``2 (u - u_j) / (u_{j+1} - u_j) - 1``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hermite._jit import kernel, readonly_array
from hermite._kernel_tools import chebyshev_tail, grow, grow_rows, push_halves, speed
from hermite._quadrature import (
    CC_CUMULATIVE,
    CC_NODES,
    CHEB_FROM_VALUES,
    INTEGRAL_FROM_VALUES,
    MAX_DEPTH,
    ROUGH_CHORDS,
)
from hermite._validation import FloatArray

__all__ = ["bucket_starts", "build_certified", "chord_nodes"]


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
            slope = half * speed(coefficients, segment, a + half * (x + 1.0))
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
    for k in range(1, ROUGH_CHORDS + 1):
        t0, t1 = (k - 1) / ROUGH_CHORDS, k / ROUGH_CHORDS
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
                speeds[k] = speed(coefficients, i, a + half * (CC_NODES[k] + 1.0))
            tail = chebyshev_tail(speeds)
            fine = 0.0
            for q in range(n):
                fine += CC_CUMULATIVE[n - 1, q] * speeds[q]
            fine *= half
            estimate = 2.0 * half * tail
            can_split = depth < MAX_DEPTH
            # relative to the interval's length, with a floor that sums to budget / 4
            allowed = 0.25 * max(tolerance * fine, budget * (b - a))
            if can_split and estimate > allowed:
                top = push_halves(stack_a, stack_b, stack_depth, top, a, b, depth)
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
                    mid_speeds[k] = speed(coefficients, i, a + half * (midpoints[k] + 1.0))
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
                top = push_halves(stack_a, stack_b, stack_depth, top, a, b, depth)
                continue
            if not can_split:
                stats[i, 2] += 1.0
            if m == capacity:
                capacity *= 2
                u_nodes = grow(u_nodes, capacity + 1)
                s_nodes = grow(s_nodes, capacity + 1)
                inverse = grow_rows(inverse, capacity)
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
