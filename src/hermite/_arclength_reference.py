"""Plain NumPy reference for the arc-length kernels, with the same signatures.

It mirrors :mod:`hermite._arclength_kernels` (queries) and :mod:`hermite._arclength_build_kernels`
(builds), on the buffer layout of :mod:`hermite._table_layout`; only the tests import it.

The query functions here are written independently of the kernels (``np.searchsorted`` instead
of the bucketed search, array expressions instead of loops) with exactly the same interface, so
the tests can run both on the same tables. The certified build follows the same algorithm as its
kernel, one interval at a time.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numpy.polynomial import chebyshev

from hermite import _table_layout as layout
from hermite._closest_reference import closest_in_ranges
from hermite._quadrature import (
    CC_CUMULATIVE,
    CC_NODES,
    CHEB_FROM_VALUES,
    GL_NODES,
    GL_WEIGHTS,
    INTEGRAL_FROM_VALUES,
    INVERSE_ORDER,
    MAX_DEPTH,
    ROUGH_CHORDS,
    ZERO_SPEED,
)
from hermite._spline_reference import locate_segments
from hermite._table_layout import unpack
from hermite._validation import FloatArray

_DEGREE = INVERSE_ORDER - 1  # of the Chebyshev interpolants

__all__ = [
    "bucket_starts",
    "build_certified",
    "chord_nodes",
    "closest_near",
    "closest_near_one",
    "distance_at",
    "param_at",
    "rough_lengths",
    "sample",
    "sample_one",
]


def bucket_starts(s_nodes: FloatArray, scale: float, out: FloatArray) -> None:
    """``out[b]``: last interval ``j`` with ``s_nodes[j] <= b / scale``, clipped to [0, m-1]."""
    edges = np.arange(out.size) / scale if scale > 0.0 else np.zeros(out.size)
    out[:] = np.clip(np.searchsorted(s_nodes, edges, side="right") - 1, 0, s_nodes.size - 2)


def _derivatives(
    coefficients: FloatArray,
    segment: npt.NDArray[np.intp],
    t: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """P, P' and P'' of the given segments at local parameters ``t``; each (m, dim)."""
    a = coefficients[segment]
    tt = t[:, np.newaxis]
    position = ((a[:, 3] * tt + a[:, 2]) * tt + a[:, 1]) * tt + a[:, 0]
    first = (3.0 * a[:, 3] * tt + 2.0 * a[:, 2]) * tt + a[:, 1]
    second = 6.0 * a[:, 3] * tt + 2.0 * a[:, 2]
    return position, first, second


def chord_nodes(coefficients: FloatArray, samples: int) -> tuple[FloatArray, FloatArray]:
    """Parameters and cumulative chord lengths at ``samples`` equal steps of every segment."""
    n_segments = coefficients.shape[0]
    u = np.arange(n_segments * samples + 1) / samples
    segment = np.minimum(np.arange(u.size) // samples, n_segments - 1)
    positions, _, _ = _derivatives(coefficients, segment, u - segment)
    chords = np.sqrt(np.sum(np.diff(positions, axis=0) ** 2, axis=1))
    return u, np.concatenate([[0.0], np.cumsum(chords)])


def _invert(
    integral: FloatArray, node_s: FloatArray, first_speed: object, half: float
) -> FloatArray:
    """``x`` where ``half * integral(x)`` reaches each Chebyshev fraction of the length."""
    length = node_s[-1]
    targets = 0.5 * (CC_NODES + 1.0) * length
    x = np.interp(targets, node_s, CC_NODES)
    low = CC_NODES[np.clip(np.searchsorted(node_s, targets, side="right") - 1, 0, _DEGREE - 1)]
    high = CC_NODES[np.clip(np.searchsorted(node_s, targets, side="right"), 1, _DEGREE)]
    assert callable(first_speed)
    done = np.zeros(x.shape, dtype=bool)
    for _ in range(60):
        residual = half * chebyshev.chebval(x, integral) - targets
        low = np.where(residual > 0.0, low, x)
        high = np.where(residual > 0.0, x, high)
        slope = half * first_speed(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = residual / slope
        converged = np.abs(step) <= 1e-15
        candidate = x - step
        inside = (low <= candidate) & (candidate <= high)
        candidate = np.where(inside | converged, candidate, 0.5 * (low + high))
        x = np.where(done, x, candidate)
        done = done | converged | (high - low <= 1e-15)
        if done.all():
            break
    x[0], x[-1] = -1.0, 1.0
    solution: FloatArray = x
    return solution


def rough_lengths(coefficients: FloatArray) -> FloatArray:
    """Per segment, the sum of ROUGH_CHORDS equal-parameter chords (a lower bound of its length).

    The chords skip the constant term, which cancels, as the kernel's do.
    """
    t = np.arange(ROUGH_CHORDS + 1) / ROUGH_CHORDS
    c = coefficients[:, :, np.newaxis, :]
    moved = ((c[:, 3] * t[:, None] + c[:, 2]) * t[:, None] + c[:, 1]) * t[:, None]
    chords = np.sqrt(np.sum(np.diff(moved, axis=1) ** 2, axis=2))
    return np.asarray(np.sum(chords, axis=1))


def build_certified(
    coefficients: FloatArray, tolerance: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Adaptive arc-length table; the same algorithm and outputs as the kernel."""
    u_nodes, s_nodes, inverse = [0.0], [0.0], []
    stats = np.zeros((coefficients.shape[0], 3))
    budgets = tolerance * rough_lengths(coefficients)
    for i in range(coefficients.shape[0]):
        budget = budgets[i]
        pending = [(0.0, 1.0, 0)]
        while pending:
            a, b, depth = pending.pop()
            half = 0.5 * (b - a)

            def speed(x: FloatArray, a: float = a, half: float = half, i: int = i) -> FloatArray:
                t = a + half * (x + 1.0)
                _, first, _ = _derivatives(coefficients, np.full(t.size, i), t)
                speeds: FloatArray = np.sqrt(np.sum(first**2, axis=1))
                return speeds

            speeds = speed(CC_NODES)
            estimate = 2.0 * half * float(np.sum(np.abs(CHEB_FROM_VALUES[-2:] @ speeds)))
            node_s = half * (CC_CUMULATIVE @ speeds)
            fine = node_s[-1]
            can_split = depth < MAX_DEPTH
            allowed = 0.25 * max(tolerance * fine, budget * (b - a))
            halves = [(0.5 * (a + b), b, depth + 1), (a, 0.5 * (a + b), depth + 1)]
            if can_split and estimate > allowed:
                pending += halves
                continue
            chosen = np.zeros(_DEGREE + 1)
            chosen[1] = 1.0
            error = 0.0
            if fine > 0.0:
                targets = _invert(INTEGRAL_FROM_VALUES @ speeds, node_s, speed, half)
                chosen = CHEB_FROM_VALUES @ targets
                x = np.clip(chebyshev.chebval(2.0 * node_s[1:-1] / fine - 1.0, chosen), -1, 1)
                error = float(np.max(np.abs(x - CC_NODES[1:-1]) * half * speeds[1:-1]))
                middle = 0.5 * (CC_NODES[:-1] + CC_NODES[1:])
                mid_s = half * chebyshev.chebval(middle, INTEGRAL_FROM_VALUES @ speeds)
                x = np.clip(chebyshev.chebval(2.0 * mid_s / fine - 1.0, chosen), -1, 1)
                error = max(error, float(np.max(np.abs(x - middle) * half * speed(middle))))
                if not np.isfinite(error):
                    error = np.inf
            if can_split and error > 0.25 * budget:
                pending += halves
                continue
            stats[i, 2] += 0.0 if can_split else 1.0
            inverse.append(chosen)
            stats[i, 0] = max(stats[i, 0], error)
            stats[i, 1] += estimate
            u_nodes.append(i + b)
            s_nodes.append(s_nodes[-1] + fine)
    return np.array(u_nodes), np.array(s_nodes), np.array(inverse), stats


def _wrap(d: FloatArray, length: float, closed: bool, clamp: bool) -> FloatArray:
    if closed:
        if length == 0.0:
            return np.zeros_like(d)
        wrapped = np.fmod(d, length)
        return np.minimum(np.where(wrapped < 0.0, wrapped + length, wrapped), length)
    inside = (d >= 0.0) & (d <= length)
    return np.clip(d, 0.0, length) if clamp else np.where(inside, d, np.nan)


def _first_bad(d: FloatArray, wrapped: FloatArray) -> int:
    bad = np.flatnonzero(~np.isfinite(d) | np.isnan(wrapped))
    return int(bad[0]) if bad.size else -1


def _params(buffer: FloatArray, d: FloatArray) -> FloatArray:
    _, u_nodes, s_nodes, inverse, _, _ = unpack(buffer)
    m = inverse.shape[0]
    j = np.clip(np.searchsorted(s_nodes, d, side="right") - 1, 0, m - 1)
    point = (j > 0) & (s_nodes[np.minimum(j + 1, m)] == s_nodes[j])
    while point.any():  # zero-length intervals give way to the one before
        j = np.where(point, j - 1, j)
        point = (j > 0) & (s_nodes[j + 1] == s_nodes[j])
    span = s_nodes[j + 1] - s_nodes[j]
    sigma = np.where(span > 0.0, (d - s_nodes[j]) / np.where(span > 0.0, span, 1.0), 0.0)
    if inverse.shape[1] == 0:  # chord table: linear
        x = 2.0 * sigma - 1.0
    else:
        x = np.clip(chebyshev.chebval(2.0 * sigma - 1.0, inverse[j].T, tensor=False), -1, 1)
        x = np.where(sigma <= 0.0, -1.0, np.where(sigma >= 1.0, 1.0, x))  # nodes exactly
    result: FloatArray = u_nodes[j] + 0.5 * (u_nodes[j + 1] - u_nodes[j]) * (x + 1.0)
    return result


def param_at(buffer: FloatArray, d: FloatArray, clamp: bool, out: FloatArray) -> int:
    """Spline parameter at each distance; index of the first bad distance, or -1."""
    with np.errstate(invalid="ignore"):
        wrapped = _wrap(d, float(buffer[layout.LENGTH]), bool(buffer[layout.CLOSED]), clamp)
    bad = _first_bad(d, wrapped)
    if bad >= 0:
        return bad
    out[:] = _params(buffer, wrapped)
    return -1


def _by_distance(buffer: FloatArray, u: FloatArray, nu: int) -> FloatArray:
    coefficients = unpack(buffer)[0]
    n_segments, closed = coefficients.shape[0], bool(buffer[layout.CLOSED])
    segment, t = locate_segments(u, n_segments, closed)
    if nu == 0:
        return _derivatives(coefficients, segment, t)[0]
    # at the start of a point segment, use the derivatives of the segment arriving there
    point = (t == 0.0) & ((segment > 0) | closed) & ~np.any(coefficients[segment, 1:], (1, 2))
    segment = np.where(point, (segment - 1) % n_segments, segment)
    t = np.where(point, 1.0, t)
    _, first, second = _derivatives(coefficients, segment, t)
    # zero-speed rule: where P' is zero to rounding, P'/|P'| takes its one-sided limit from
    # inside the segment. With P^(k) the first derivative that is not zero there, P'(t0 + h)
    # is about P^(k)(t0) h^(k-1) / (k-1)!, so the limit is the sign of h^(k-1) times P^(k):
    # -P'' arriving at a zero (taken where t > 1/2: the zeros that matter are a zero
    # tangent at the segment's end), +P'' leaving one (t <= 1/2), +P''' from either side.
    rounding = ZERO_SPEED * np.sum(np.abs(coefficients[segment]), axis=1)
    still = np.all(np.abs(first) <= rounding, axis=1, keepdims=True)
    if nu == 1:
        flat = np.all(np.abs(second) <= rounding, axis=1, keepdims=True)
        sign = np.where(t[:, np.newaxis] > 0.5, -1.0, 1.0)
        limit = np.where(flat, 6.0 * coefficients[segment, 3], sign * second)
        direction = np.where(still, limit, first)
        norm = np.sqrt(np.sum(direction**2, axis=1, keepdims=True))
        result: FloatArray = np.where(norm > 0.0, direction / np.where(norm > 0, norm, 1), 0.0)
        return result
    squared = np.sum(first**2, axis=1, keepdims=True)
    moving = ~still & (squared > 0.0)
    safe = np.where(moving, squared, 1.0)
    dot = np.sum(first * second, axis=1, keepdims=True)
    curvature: FloatArray = np.where(moving, (second - dot / safe * first) / safe, 0.0)
    return curvature


def sample(buffer: FloatArray, d: FloatArray, nu: int, clamp: bool, out: FloatArray) -> int:
    """Points, unit tangents or curvature vectors at each distance; first bad index or -1."""
    with np.errstate(invalid="ignore"):
        wrapped = _wrap(d, float(buffer[layout.LENGTH]), bool(buffer[layout.CLOSED]), clamp)
    bad = _first_bad(d, wrapped)
    if bad >= 0:
        return bad
    out[:] = _by_distance(buffer, _params(buffer, wrapped), nu)
    return -1


def sample_one(buffer: FloatArray, d: float, nu: int, out: FloatArray) -> None:
    """One validated distance in [0, length]."""
    out[:] = _by_distance(buffer, _params(buffer, np.array([d])), nu)[0]


def distance_at(buffer: FloatArray, u: FloatArray, out: FloatArray) -> int:
    """Distance at each parameter (see the kernel); index of the first non-finite ``u``, or -1."""
    bad = np.flatnonzero(~np.isfinite(u))
    if bad.size:
        return int(bad[0])
    coefficients, u_nodes, s_nodes, _, _, _ = unpack(buffer)
    segment, t = locate_segments(u, coefficients.shape[0], bool(buffer[layout.CLOSED]))
    x = segment + np.clip(t, 0.0, 1.0)
    j = np.clip(np.searchsorted(u_nodes, x, side="right") - 1, 0, s_nodes.size - 2)
    start = u_nodes[j]
    at_end = x >= u_nodes[j + 1]  # the curve's end: its node's distance, exactly
    if bool(buffer[layout.CERTIFIED]):
        half = 0.5 * (x - start)
        nodes = (
            start[:, np.newaxis] - segment[:, np.newaxis] + half[:, np.newaxis] * (GL_NODES + 1.0)
        )
        _, first, _ = _derivatives(coefficients, np.repeat(segment, GL_NODES.size), nodes.ravel())
        speeds = np.sqrt(np.sum(first**2, axis=1)).reshape(nodes.shape)
        out[:] = np.clip(s_nodes[j] + half * (speeds @ GL_WEIGHTS), s_nodes[j], s_nodes[j + 1])
    else:
        span = u_nodes[j + 1] - start
        fraction = np.where(span > 0.0, (x - start) / np.where(span > 0, span, 1.0), 0.0)
        out[:] = s_nodes[j] + fraction * (s_nodes[j + 1] - s_nodes[j])
    out[at_end] = s_nodes[j + 1][at_end]
    return -1


def closest_near(buffer: FloatArray, boxes: FloatArray, level_starts: npt.NDArray[np.int64],
                 slack: float, factor: float, points: FloatArray, reach: float,
                 out: FloatArray) -> int:  # fmt: skip
    """Nearest point within ``reach`` of each ``out[0]`` (see the kernel): ``out`` (2, m); -1."""
    length, closed = float(buffer[layout.LENGTH]), bool(buffer[layout.CLOSED])
    coefficients = unpack(buffer)[0] * factor
    start = np.mod(out[0], length) if closed else out[0]
    ranges = np.stack([start - reach, start + reach], axis=1)
    if not closed:
        np.clip(ranges, 0.0, length, out=ranges)
    ends = ranges.reshape(-1)
    param_at(buffer, ends.copy(), True, ends)
    if closed:
        seam = ranges[:, 1] < ranges[:, 0]
        ranges[seam, 1] += coefficients.shape[0]
    closest_in_ranges(coefficients, boxes, level_starts, slack, points, ranges, closed, out[0])
    return distance_at(buffer, out[0], out[1])


def closest_near_one(buffer: FloatArray, boxes: FloatArray,
                     level_starts: npt.NDArray[np.int64], slack: float, factor: float,
                     point: FloatArray, reach: float,
                     start: float) -> tuple[float, float]:  # fmt: skip
    """:func:`closest_near` for one point and its window's start: (parameter, distance)."""
    out = np.array([[start], [np.nan]])
    closest_near(buffer, boxes, level_starts, slack, factor, point[np.newaxis], reach, out)
    return float(out[0, 0]), float(out[1, 0])
