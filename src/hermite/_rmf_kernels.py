"""Numba kernels for rotation-minimizing frames: the twist angle integrated per piece.

:mod:`hermite._frames_reference` holds their NumPy twins (``build_rmf``, ``query_rmf``); the
method is in :mod:`hermite.frames`.

Rotation-minimizing frames (the build works to ``0.9 tolerance``, leaving the rest for the
rounding below): a piece is halved until the tail of the degree-16 interpolant of
its rate, ``2 half (|a15| + |a16|)``, is within its share of a quarter of the tolerance (shared
out over the segments by parameter), or the tail is at the rounding floor of the rate, or the
piece is 30 halvings deep (a cusp); these errors carry along the curve and are summed. Each
piece's series is then cut after the fewest terms whose dropped magnitudes, doubled, stay
within half the tolerance (and whose derivative, a twist rate, within 8 tolerance per unit
parameter), corrected to keep its end values, so its error stays inside the piece: the largest
is added. Rounding: an ulp of a coordinate tilts the cubic's derivatives, so the tangent, by
about ``eps |P| / |P'|``; ``max_error`` adds that times the tangent's turn over each piece (the
angle's rate; summed over a segment's pieces, and in quadrature over the segments, whose
coefficients are rounded independently), plus the largest of them (the frame's tilt at a
query), plus
``16 eps (1 + sqrt(pieces))`` for the arithmetic. Since signs are ignored it bounds the
accumulated error at every distance, also after a closed curve's holonomy is spread. It
exceeds ``tolerance`` only where rounding dominates (curves far from the origin for their size)
or at a cusp. ``max_turn`` does not apply: there are no nodes.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from hermite._frame_math import EPS, RMF_HELPER_LIMIT, RMF_MAX_DEPTH, RMF_NOISE
from hermite._frames_kernels import rotate_in_place, store_frame, unit_perpendicular
from hermite._jit import kernel, readonly_array
from hermite._kernel_tools import (
    chebyshev_tail,
    grow,
    grow_rows,
    push_halves,
)
from hermite._quadrature import CC_NODES, INTEGRAL_FROM_VALUES, ZERO_SPEED
from hermite._validation import FloatArray

__all__ = ["build_rmf", "query_rmf", "rmf_angle", "rmf_normal"]

_N_CC = CC_NODES.shape[0]  # Clenshaw-Curtis points of a piece (degree 16)
_SERIES = INTEGRAL_FROM_VALUES.shape[0]  # Chebyshev coefficients of a piece's angle
_HELPER_LIMIT = RMF_HELPER_LIMIT


@kernel(nogil=True, inline="always")
def _tangent_rate(c: FloatArray, t: float, tangent: FloatArray, rate: FloatArray) -> float:
    """Unit tangent and its derivative in ``t`` of the cubic ``c`` (4, 3) at ``t``.

    Returns the derivative's size before its part along the tangent is removed (the scale of
    its rounding). Where ``P'`` is zero to rounding (the table's rule), the one-sided limits:
    with ``P'(t) = (t - t0) g(t)``, ``g = 2 c2 + 3 c3 (t + t0)``, the tangent is
    ``sign * g / |g|`` (``-`` arriving, ``t > 1/2``; ``+`` leaving) and its rate
    ``sign * (g' - (g'.T) T) / |g|`` with ``g' = 3 c3``, both finite.
    """
    still = True
    for j in range(3):
        rounding = ZERO_SPEED * (abs(c[0, j]) + abs(c[1, j]) + abs(c[2, j]) + abs(c[3, j]))
        first = (3.0 * c[3, j] * t + 2.0 * c[2, j]) * t + c[1, j]
        if abs(first) > rounding:
            still = False
    speed = 0.0
    sign = 1.0
    if not still:
        for j in range(3):
            tangent[j] = (3.0 * c[3, j] * t + 2.0 * c[2, j]) * t + c[1, j]
            rate[j] = 6.0 * c[3, j] * t + 2.0 * c[2, j]
    else:
        if t > 0.5:
            sign = -1.0
        for j in range(3):
            tangent[j] = 6.0 * c[3, j] * t + 2.0 * c[2, j]
            rate[j] = 3.0 * c[3, j]
    for j in range(3):
        speed += tangent[j] * tangent[j]
    speed = math.sqrt(speed)
    if not speed > 0.0:  # P'' zero too: a straight stop; the tangent P''' does not turn there
        speed = 0.0
        for j in range(3):
            tangent[j] = c[3, j]
            speed += c[3, j] * c[3, j]
            rate[j] = 0.0
        speed = math.sqrt(speed)
        if not speed > 0.0:
            speed = 1.0
    along = 0.0
    raw = 0.0
    for j in range(3):
        tangent[j] /= speed
        along += rate[j] * tangent[j]
        raw += rate[j] * rate[j]
    for j in range(3):
        rate[j] = sign * (rate[j] - along * tangent[j]) / speed
        tangent[j] *= sign
    return math.sqrt(raw) / speed


@kernel(nogil=True, inline="always")
def _reference_frame(helper: FloatArray, tangent: FloatArray, r: FloatArray,
                     s: FloatArray) -> float:  # fmt: skip
    """R = unit(h - (h.T) T) and S = T x R into ``r`` and ``s``; returns |h - (h.T) T|."""
    unit_perpendicular(helper, tangent, r)
    along = helper[0] * tangent[0] + helper[1] * tangent[1] + helper[2] * tangent[2]
    s[0] = tangent[1] * r[2] - tangent[2] * r[1]
    s[1] = tangent[2] * r[0] - tangent[0] * r[2]
    s[2] = tangent[0] * r[1] - tangent[1] * r[0]
    return math.sqrt(max(0.0, 1.0 - along * along))


@kernel(nogil=True, inline="always")
def _minimal_rotation(normal: FloatArray, before: FloatArray, after: FloatArray) -> None:
    """Turn ``normal`` by the smallest rotation taking unit ``before`` onto unit ``after``."""
    c = before[0] * after[0] + before[1] * after[1] + before[2] * after[2]
    if c <= -0.5:  # far from a small turn: leave it to the projection that follows
        return
    v0 = before[1] * after[2] - before[2] * after[1]
    v1 = before[2] * after[0] - before[0] * after[2]
    v2 = before[0] * after[1] - before[1] * after[0]
    x0 = v1 * normal[2] - v2 * normal[1]
    x1 = v2 * normal[0] - v0 * normal[2]
    x2 = v0 * normal[1] - v1 * normal[0]
    y0 = v1 * x2 - v2 * x1
    y1 = v2 * x0 - v0 * x2
    y2 = v0 * x1 - v1 * x0
    normal[0] += x0 + y0 / (1.0 + c)
    normal[1] += x1 + y1 / (1.0 + c)
    normal[2] += x2 + y2 / (1.0 + c)


@kernel(
    nb.types.Tuple(
        (nb.float64[:, ::1], nb.float64[:, ::1], nb.float64[::1], nb.int64[::1], nb.float64[::1])
    )(readonly_array(3), readonly_array(1), nb.float64),
    nogil=True,
)
def build_rmf(
    coefficients: FloatArray, start: FloatArray, tolerance: float
) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.int64], FloatArray]:
    """Pieces of the rotation-minimizing angle: bounds, helpers, series, offsets, stats.

    Each segment (point segments skipped) is halved until, on each piece, the helper stays
    within RMF_HELPER_LIMIT of every sampled tangent and the tail of the degree-16 Chebyshev
    interpolant of the angle's rate, ``2 half (|a15| + |a16|)``, is within the piece's share
    ``tolerance (b - a) / (4 n_segments)`` (or at the rounding floor): these errors carry on
    along the curve and are summed. The integral's series (18 coefficients) is then cut after
    the fewest terms whose dropped magnitudes, doubled, stay within ``tolerance / 2`` and whose
    derivative stays within ``8 tolerance`` per unit parameter, and corrected to keep its end
    values: those errors stay inside their piece, and the largest is reported.
    ``series[offsets[p]:offsets[p + 1]]`` is piece ``p``'s angle; its first
    coefficient carries the angle from the piece's reference normal to the normal arriving
    (turned by the smallest rotation between the tangents where they differ).
    """
    n_segments = coefficients.shape[0]
    n = _N_CC
    capacity = 2 * n_segments + 16
    bounds = np.empty((capacity, 2))
    helpers = np.empty((capacity, 3))
    series = np.zeros(capacity * _SERIES)
    offsets = np.zeros(capacity + 1, dtype=np.int64)
    row_series = np.empty(_SERIES)
    # tail estimates summed, pieces, at the noise floor, at the depth limit, end normal (turned
    # onto the first tangent), largest cut error, rounding of the coordinates: the segments'
    # shares (the rate's), squared and summed, and the largest (the frame's tilt at a query)
    stats = np.zeros(10)
    first_tangent = np.empty(3)
    local = 0.5 * tolerance
    tangents = np.empty((n, 3))
    rates = np.empty((n, 3))
    values = np.empty(n)
    scales = np.empty(n)
    helper = np.empty(3)
    r = np.empty(3)
    s = np.empty(3)
    normal = np.empty(3)
    previous = np.empty(3)
    for j in range(3):
        normal[j] = start[j]
    first = True
    m = 0
    stack_a = np.empty(RMF_MAX_DEPTH + 2)
    stack_b = np.empty(RMF_MAX_DEPTH + 2)
    stack_depth = np.empty(RMF_MAX_DEPTH + 2, dtype=np.int64)
    density = 0.25 * tolerance / n_segments
    for i in range(n_segments):
        c = coefficients[i]
        point = True
        for k in range(1, 4):
            for j in range(3):
                if c[k, j] != 0.0:
                    point = False
        if point:
            continue
        top = 0
        stack_a[0], stack_b[0], stack_depth[0] = 0.0, 1.0, 0
        rounding = 0.0
        while top >= 0:
            a, b, depth = stack_a[top], stack_b[top], stack_depth[top]
            top -= 1
            half = 0.5 * (b - a)
            for k in range(n):
                t = a + half * (CC_NODES[k] + 1.0) if k < n - 1 else b
                scales[k] = _tangent_rate(c, t, tangents[k], rates[k])
            # the helper: across the first tangent and the one farthest from it (a planar
            # piece's plane normal, where the angle's rate is zero), else across the middle
            size = 0.0
            for k in range(1, n):
                h0 = tangents[0, 1] * tangents[k, 2] - tangents[0, 2] * tangents[k, 1]
                h1 = tangents[0, 2] * tangents[k, 0] - tangents[0, 0] * tangents[k, 2]
                h2 = tangents[0, 0] * tangents[k, 1] - tangents[0, 1] * tangents[k, 0]
                across = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
                if across > size:
                    size = across
                    helper[0], helper[1], helper[2] = h0, h1, h2
            if size > 1e-6:
                for j in range(3):
                    helper[j] /= size
            else:
                middle = tangents[n // 2]
                smallest = 0
                for j in range(1, 3):
                    if abs(middle[j]) < abs(middle[smallest]):
                        smallest = j
                for j in range(3):
                    r[j] = 1.0 if j == smallest else 0.0
                unit_perpendicular(r, middle, helper)
            can_split = depth < RMF_MAX_DEPTH
            worst = 0.0
            # the values' rounding scale: (h.T) has an absolute rounding of eps, T' one of eps
            # times the derivative's size before its part along T is removed
            floor = 0.0
            bending = 0.0
            for k in range(n):
                along = helper[0] * tangents[k, 0] + helper[1] * tangents[k, 1]
                along += helper[2] * tangents[k, 2]
                worst = max(worst, abs(along))
                width = _reference_frame(helper, tangents[k], r, s)
                turn = rates[k, 0] * s[0] + rates[k, 1] * s[1] + rates[k, 2] * s[2]
                values[k] = along * turn / width if width > 0.0 else 0.0
                if width > 0.0:
                    floor = max(floor, scales[k] / width)
                bending = max(bending, rates[k, 0] ** 2 + rates[k, 1] ** 2 + rates[k, 2] ** 2)
            if can_split and worst > _HELPER_LIMIT:
                top = push_halves(stack_a, stack_b, stack_depth, top, a, b, depth)
                continue
            tail = chebyshev_tail(values)
            estimate = 2.0 * half * tail
            noise = tail <= RMF_NOISE * EPS * floor
            allowed = density * (b - a)
            if can_split and not noise and estimate > allowed:
                top = push_halves(stack_a, stack_b, stack_depth, top, a, b, depth)
                continue
            if m == capacity:
                capacity *= 2
                bounds = grow_rows(bounds, capacity)
                helpers = grow_rows(helpers, capacity)
                series = grow(series, capacity * _SERIES)
                bigger = np.zeros(capacity + 1, dtype=np.int64)
                bigger[: m + 1] = offsets[: m + 1]
                offsets = bigger
            bounds[m, 0], bounds[m, 1] = i + a, i + b
            for j in range(3):
                helpers[m, j] = helper[j]
            for row in range(_SERIES):
                term = 0.0
                for k in range(n):
                    term += INTEGRAL_FROM_VALUES[row, k] * values[k]
                row_series[row] = half * term
            # cut the series after the fewest terms the allowance leaves room for
            # (and a twist rate, the dropped terms' derivative, of at most 8 tolerance per unit
            # parameter: |T_k'| <= k**2)
            kept = _SERIES
            dropped = 0.0
            twist = 0.0
            while kept > 2:
                size = abs(row_series[kept - 1])
                rate = ((kept - 1) ** 2 + 1) * size / half
                if 2.0 * (dropped + size) > local or twist + rate > 8.0 * tolerance:
                    break
                kept -= 1
                dropped += size
                twist += rate
            # the cut series keeps the full one's values at both ends (a linear correction),
            # so its error, at most twice the dropped magnitudes, stays inside the piece
            at_end, at_start = 0.0, 0.0
            for row in range(kept, _SERIES):
                at_end += row_series[row]
                at_start += row_series[row] * (1.0 if row % 2 == 0 else -1.0)
            row_series[0] += 0.5 * (at_end + at_start)
            row_series[1] += 0.5 * (at_end - at_start)
            stats[7] = max(stats[7], 2.0 * dropped)
            base = offsets[m]
            offsets[m + 1] = base + kept
            # the angle at the piece's start: the normal arriving, turned onto its tangent
            if not first:
                _minimal_rotation(normal, previous, tangents[0])
            else:
                for j in range(3):
                    first_tangent[j] = tangents[0, j]
            first = False
            _reference_frame(helper, tangents[0], r, s)
            unit_perpendicular(normal.copy(), tangents[0], normal)
            x = normal[0] * r[0] + normal[1] * r[1] + normal[2] * r[2]
            y = normal[0] * s[0] + normal[1] * s[1] + normal[2] * s[2]
            row_series[0] += math.atan2(y, x)
            angle = 0.0
            for row in range(kept):
                series[base + row] = row_series[row]
                angle += row_series[row]  # T_k(1) = 1
            _reference_frame(helper, tangents[n - 1], r, s)
            ca, sa = math.cos(angle), math.sin(angle)
            for j in range(3):
                normal[j] = ca * r[j] + sa * s[j]
                previous[j] = tangents[n - 1, j]
            # an ulp of a coordinate (the size of the segment's values, far from the origin)
            # tilts the coefficients' derivatives, so the tangent, by eps |P| / |P'| (|P'| as
            # the piece's chord over its parameter span): the frame by that at a query, the
            # angle's rate by that times the tangent's turn over the piece
            size = 0.0
            chord = 0.0
            for j in range(3):
                size += (abs(c[0, j]) + abs(c[1, j]) + abs(c[2, j]) + abs(c[3, j])) ** 2
                p_a = ((c[3, j] * a + c[2, j]) * a + c[1, j]) * a
                p_b = ((c[3, j] * b + c[2, j]) * b + c[1, j]) * b
                chord += (p_b - p_a) ** 2
            chord = math.sqrt(chord) / (b - a)
            tilt = 2.0 * EPS * math.sqrt(size) / chord if chord > 0.0 else 0.0
            rounding += tilt * (b - a) * math.sqrt(bending)
            stats[9] = max(stats[9], tilt)
            stats[0] += estimate
            stats[2] += 1.0 if noise else 0.0
            stats[3] += 0.0 if can_split else 1.0
            m += 1
        stats[8] += rounding * rounding
    stats[1] = m
    if m > 0:
        _minimal_rotation(normal, previous, first_tangent)
        unit_perpendicular(normal.copy(), first_tangent, normal)
    for j in range(3):
        stats[4 + j] = normal[j]
    return bounds[:m], helpers[:m], series[: offsets[m]], offsets[: m + 1], stats


@kernel(
    *(nb.void(
        readonly_array(2), readonly_array(2), readonly_array(1), offsets, readonly_array(1),
        readonly_array(2), readonly_array(1), readonly_array(2), nb.float64[:, :, ::1],
        nb.float64[:, ::1],
    ) for offsets in (nb.types.Array(nb.int64, 1, "C", readonly=True), readonly_array(1))),
    nogil=True,
)  # fmt: skip
def query_rmf(bounds: FloatArray, helpers: FloatArray, series: FloatArray,
              offsets: npt.NDArray[np.int64] | FloatArray, u: FloatArray,
              tangents: FloatArray, angles: FloatArray, body: FloatArray, frames: FloatArray,
              quaternions: FloatArray) -> None:  # fmt: skip
    """Rotation-minimizing frames and body quaternions (see the reference for the rule).

    ``offsets`` are int64 (the build's), or exact integers in float64 (a frame buffer's).
    """
    r = np.empty(3)
    s = np.empty(3)
    normal = np.empty(3)
    world = np.empty((3, 3))
    last = bounds.shape[0] - 1
    for q in range(u.shape[0]):
        t = tangents[q]
        p, angle = rmf_angle(bounds, series, offsets, u[q], 0, last)
        rmf_normal(helpers[p], t, angle, r, s, normal)
        rotate_in_place(normal, t, angles[q])
        store_frame(t, normal, body, world, frames[q], quaternions[q])


@kernel(nogil=True, inline="always")
def rmf_angle(bounds: FloatArray, series: FloatArray, offsets: npt.NDArray[np.int64] | FloatArray,
              u: float, low: int, high: int) -> tuple[int, float]:  # fmt: skip
    """The piece at parameter ``u`` and its angle series summed there (Clenshaw).

    The piece is the last one starting at or before ``u``, searched for in ``[low, high]``
    (which must hold it: all pieces, or those of ``u``'s segment by
    :func:`hermite._frame_math.piece_ranges`). ``offsets`` are
    int64, or exact integers in float64 (a frame buffer's).
    """
    while low < high:
        middle = (low + high + 1) // 2
        if bounds[middle, 0] <= u:
            low = middle
        else:
            high = middle - 1
    p = low
    span = bounds[p, 1] - bounds[p, 0]
    x = 2.0 * (u - bounds[p, 0]) / span - 1.0
    x = min(max(x, -1.0), 1.0)
    upper, lower = 0.0, 0.0
    base = int(offsets[p])
    for k in range(int(offsets[p + 1]) - 1, base, -1):
        upper, lower = 2.0 * x * upper - lower + series[k], upper
    return p, x * upper - lower + series[base]


@kernel(nogil=True, inline="always")
def rmf_normal(helper: FloatArray, t: FloatArray, angle: float, r: FloatArray, s: FloatArray,
               normal: FloatArray) -> None:  # fmt: skip
    """The normal ``cos(angle) R + sin(angle) S`` about the piece's ``helper`` and unit ``t``.

    :func:`query_rmf` before the roll (``r``, ``s``: scratch).
    """
    _reference_frame(helper, t, r, s)
    ca, sa = math.cos(angle), math.sin(angle)
    for j in range(3):
        normal[j] = ca * r[j] + sa * s[j]
