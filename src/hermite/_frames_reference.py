"""NumPy reference for the frame kernels: `_frames_kernels`, `_rmf_kernels`, `_frame_query_kernels`.

The same recurrences with the same signatures; only the tests import it.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numpy.polynomial import chebyshev

from hermite import _arclength_reference
from hermite._frame_math import (
    EPS,
    FRAME_CLOSED,
    FRAME_HOLONOMY,
    FRAME_LENGTH,
    FRAME_MODE,
    FRAME_ROLL,
    FRAME_ROLL_HIGH,
    FRAME_ROLL_LOW,
    FRAME_THRESHOLD,
    FRENET,
    NODE_DISTANCE,
    NODE_NORMAL,
    NODE_POSITION,
    NODE_TANGENT,
    PARALLEL,
    RMF_HELPER_LIMIT,
    RMF_MAX_DEPTH,
    RMF_NOISE,
    ROTATION_MINIMIZING,
    STEP_EXACT,
    STEP_TWIST,
    RollCurve,
    cross_rows,
    double_reflection,
    matrix_quaternions,
    perpendicular,
    roll_angles,
    rotate_about,
    unpack_frames,
)
from hermite._quadrature import CC_NODES, CHEB_FROM_VALUES, INTEGRAL_FROM_VALUES, ZERO_SPEED
from hermite._validation import FloatArray

__all__ = [
    "build_rmf",
    "orient",
    "orient_one",
    "propagate_normals",
    "query_frames",
    "query_rmf",
]


def _orthonormal(r: FloatArray, t: FloatArray) -> FloatArray:
    r = r - np.dot(r, t) * t
    norm = float(np.linalg.norm(r))
    if not norm > 1e-150:  # nothing usable left (the tangent reversed): any perpendicular
        r = np.eye(3)[int(np.argmin(np.abs(t)))]
        r = r - np.dot(r, t) * t
        norm = float(np.linalg.norm(r))
    result: FloatArray = r / norm
    return result


def propagate_normals(
    positions: FloatArray,
    tangents: FloatArray,
    candidates: FloatArray,
    valid: npt.NDArray[np.bool_],
    align: bool,
    out: FloatArray,
) -> None:
    """Normals at a sequence of nodes, written into ``out`` (shape (K, 3)).

    Node ``k`` takes ``candidates[k]`` where ``valid[k]`` (flipped to face the previous normal
    when ``align``), and otherwise the double reflection of the previous normal. Node 0 must be
    valid. Every normal is made orthogonal to its tangent and unit.
    """
    out[0] = _orthonormal(candidates[0], tangents[0])
    for k in range(1, positions.shape[0]):
        if valid[k]:
            normal = candidates[k]
            if align and np.dot(normal, out[k - 1]) < 0.0:
                normal = -normal
        else:
            normal = double_reflection(
                positions[k - 1], tangents[k - 1], out[k - 1], positions[k], tangents[k]
            )
        out[k] = _orthonormal(normal, tangents[k])


def query_frames(
    nodes: FloatArray,
    steps: FloatArray,
    mode: int,
    up: FloatArray,
    threshold: float,
    d: FloatArray,
    positions: FloatArray,
    tangents: FloatArray,
    curvatures: FloatArray,
    angles: FloatArray,
    body: FloatArray,
    frames: FloatArray,
    quaternions: FloatArray,
) -> None:
    """Frames and body quaternions at distances ``d`` (m,), into ``frames`` and ``quaternions``.

    ``nodes`` (k, NODE_WIDTH) and ``steps`` (k - 1, STEP_WIDTH) are laid out as
    :mod:`hermite._frame_math` says. ``positions``, ``tangents`` and (for Frenet frames)
    ``curvatures`` (m, 3) are the curve's at ``d``; ``angles`` (m,) the roll plus the share of
    the holonomy there. From the node before each distance: one double-reflection step to the
    exact tangent, the step's twist in proportion, the mode's own normal where its rule holds,
    then the angles. ``frames[q]`` gets rows T, N, B; ``quaternions[q]`` the rotation taking
    the body's axes (the columns of ``body``: forward, up, side) onto them.
    """
    distances = nodes[:, NODE_DISTANCE]
    left = np.clip(np.searchsorted(distances, d, side="right") - 1, 0, distances.size - 2)
    fraction = (d - distances[left]) / (distances[left + 1] - distances[left])  # increasing
    rows = nodes[left]
    carried = double_reflection(
        rows[:, NODE_POSITION : NODE_POSITION + 3], rows[:, NODE_TANGENT : NODE_TANGENT + 3],
        rows[:, NODE_NORMAL : NODE_NORMAL + 3], positions, tangents,
    )  # fmt: skip
    twist, exact = steps[left, STEP_TWIST], steps[left, STEP_EXACT] != 0.0
    normals = rotate_about(perpendicular(carried, tangents), tangents, fraction * twist)
    if mode != ROTATION_MINIMIZING:
        if mode == FRENET:
            candidates = perpendicular(curvatures, tangents)
            valid = np.sqrt(np.sum(curvatures * curvatures, axis=-1)) > threshold
            flip = np.sum(candidates * normals, axis=-1) < 0.0  # on the carried normal's side
            candidates = np.where(flip[:, np.newaxis], -candidates, candidates)
        else:
            upward = np.broadcast_to(up, tangents.shape)
            candidates = perpendicular(upward, tangents)
            across = cross_rows(tangents, upward)
            valid = np.sqrt(np.sum(across * across, axis=-1)) > PARALLEL
        normals = np.where((valid & exact)[:, np.newaxis], candidates, normals)
    normals = rotate_about(normals, tangents, angles)
    binormals = cross_rows(tangents, normals)
    frames[:] = np.stack([tangents, normals, binormals], axis=1)
    quaternions[:] = matrix_quaternions(np.swapaxes(frames, 1, 2) @ body.T)


def query_rmf(
    bounds: FloatArray,
    helpers: FloatArray,
    series: FloatArray,
    offsets: npt.NDArray[np.int64],
    u: FloatArray,
    tangents: FloatArray,
    angles: FloatArray,
    body: FloatArray,
    frames: FloatArray,
    quaternions: FloatArray,
) -> None:
    """Rotation-minimizing frames and body quaternions at parameters ``u`` (m,).

    Piece ``p`` covers the parameters ``bounds[p]`` (increasing, in order); on it the normal is
    ``cos(phi) R + sin(phi) S`` with ``R`` the helper ``helpers[p]`` made perpendicular to the
    unit tangent (``tangents``, the table's at each query), ``S = T x R``, and ``phi`` the
    Chebyshev series ``series[offsets[p]:offsets[p + 1]]`` in the piece's
    variable ``x`` in [-1, 1]. Then the ``angles``
    (roll and holonomy) about ``T``, and the quaternions as :func:`query_frames`.
    """
    piece = np.clip(np.searchsorted(bounds[:, 0], u, side="right") - 1, 0, bounds.shape[0] - 1)
    a, b = bounds[piece, 0], bounds[piece, 1]
    x = np.clip(2.0 * (u - a) / (b - a) - 1.0, -1.0, 1.0)
    phi = np.array(
        [chebyshev.chebval(x[q], series[offsets[p] : offsets[p + 1]]) for q, p in enumerate(piece)]
    )
    h = helpers[piece]
    r = perpendicular(h, tangents)
    s = cross_rows(tangents, r)
    normals = np.cos(phi)[:, np.newaxis] * r + np.sin(phi)[:, np.newaxis] * s
    normals = rotate_about(normals, tangents, angles)
    frames[:] = np.stack([tangents, normals, cross_rows(tangents, normals)], axis=1)
    quaternions[:] = matrix_quaternions(np.swapaxes(frames, 1, 2) @ body.T)


def _tangent_rates(c: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Unit tangents and their derivatives in ``t`` of the cubic ``c`` (4, 3) at ``t`` (k,).

    Also the derivatives' sizes before their parts along the tangents are removed.
    Where ``P'`` is zero to rounding, the one-sided limits from ``g = P'(t) / (t - t0)``
    (``-`` arriving, ``t > 1/2``); where ``P''`` is zero too, ``P'''`` and no turn.
    """
    rounding = ZERO_SPEED * np.abs(c).sum(axis=0)
    t = t[:, np.newaxis]
    first = (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1]
    still = ~np.any(np.abs(first) > rounding, axis=1)[:, np.newaxis]
    tangent = np.where(still, 6.0 * c[3] * t + 2.0 * c[2], first)
    rate = np.where(still, 3.0 * c[3] + 0.0 * t, 6.0 * c[3] * t + 2.0 * c[2])
    sign = np.where(still & (t > 0.5), -1.0, 1.0)
    speed = np.linalg.norm(tangent, axis=1, keepdims=True)
    stop = ~(speed > 0.0)  # a straight stop: the tangent is P''' and does not turn
    tangent = np.where(stop, c[3], tangent)
    rate = np.where(stop, 0.0, rate)
    speed = np.linalg.norm(tangent, axis=1, keepdims=True)
    speed = np.where(speed > 0.0, speed, 1.0)
    tangent = tangent / speed
    scale = np.linalg.norm(rate, axis=1) / speed[:, 0]
    rate = (rate - np.sum(rate * tangent, axis=1, keepdims=True) * tangent) / speed
    return sign * tangent, sign * rate, scale


def _unit_perpendicular(vector: FloatArray, tangent: FloatArray) -> FloatArray:
    """``vector`` made perpendicular to unit ``tangent`` (two passes) and unit."""
    out = np.array(vector, dtype=float)
    for _ in range(2):
        out = out - np.sum(out * tangent, axis=-1, keepdims=True) * tangent
    norm = np.linalg.norm(out, axis=-1, keepdims=True)
    result: FloatArray = np.where(norm > 0.0, out / np.where(norm > 0.0, norm, 1.0), out)
    return result


def _minimal_rotation(normal: FloatArray, before: FloatArray, after: FloatArray) -> FloatArray:
    """``normal`` turned by the smallest rotation taking unit ``before`` onto unit ``after``."""
    c = float(np.dot(before, after))
    if c <= -0.5:  # far from a small turn: left to the projection that follows
        return normal
    v = np.cross(before, after)
    x = np.cross(v, normal)
    result: FloatArray = normal + x + np.cross(v, x) / (1.0 + c)
    return result


def _helper(tangents: FloatArray) -> FloatArray:
    """Across the first tangent and the one farthest from it, else across the middle one."""
    across = np.cross(tangents[0], tangents[1:])
    sizes = np.linalg.norm(across, axis=1)
    k = int(np.argmax(sizes))
    if sizes[k] > 1e-6:
        result: FloatArray = across[k] / sizes[k]
        return result
    middle = tangents[tangents.shape[0] // 2]
    return _unit_perpendicular(np.eye(3)[int(np.argmin(np.abs(middle)))], middle)


def build_rmf(
    coefficients: FloatArray, start: FloatArray, tolerance: float
) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.int64], FloatArray]:
    """Pieces of the rotation-minimizing angle: bounds, helpers, series, offsets, stats.

    ``coefficients`` (n_segments, 4, 3) are the cubics in the power basis, ``start`` the first
    normal. Each segment is halved (left to right) until the helper ``h`` stays within
    RMF_HELPER_LIMIT of the tangents at the piece's Clenshaw-Curtis points and the tail of the
    angle's rate ``(h.T)(T'.S) / |h - (h.T) T|`` is within the piece's share of ``tolerance``
    (or at the rounding floor, or RMF_MAX_DEPTH halvings deep); the integral's series is cut
    and corrected to keep its end values; the first coefficient carries the angle of the
    normal arriving. ``stats``: tail estimates summed, pieces, pieces at the noise floor, at
    the depth limit, the end normal (turned onto the first tangent), the largest cut error, the
    coordinates' rounding (the segments' shares squared and summed, and the largest tilt).
    """
    n_segments = coefficients.shape[0]
    n = CC_NODES.shape[0]
    n_series = INTEGRAL_FROM_VALUES.shape[0]
    local = 0.5 * tolerance
    density = 0.25 * tolerance / n_segments
    bounds: list[tuple[float, float]] = []
    helpers: list[FloatArray] = []
    pieces: list[FloatArray] = []
    offsets = [0]
    stats = np.zeros(10)
    normal = np.array(start, dtype=float)
    previous = first_tangent = np.zeros(3)
    for i in range(n_segments):
        c = coefficients[i]
        if not np.any(c[1:] != 0.0):  # a point segment
            continue
        stack = [(0.0, 1.0, 0)]
        rounding = 0.0  # one rounding per segment: its pieces' shares add
        while stack:
            a, b, depth = stack.pop()
            half = 0.5 * (b - a)
            t = np.append(a + half * (CC_NODES[:-1] + 1.0), b)
            tangents, rates, scales = _tangent_rates(c, t)
            helper = _helper(tangents)
            can_split = depth < RMF_MAX_DEPTH
            along = tangents @ helper
            width = np.sqrt(np.maximum(0.0, 1.0 - along * along))
            r = _unit_perpendicular(np.broadcast_to(helper, tangents.shape), tangents)
            turn = np.sum(rates * np.cross(tangents, r), axis=1)
            values = np.where(width > 0.0, along * turn / np.where(width > 0.0, width, 1.0), 0.0)
            middle = 0.5 * (a + b)
            if can_split and np.abs(along).max() > RMF_HELPER_LIMIT:
                stack += [(middle, b, depth + 1), (a, middle, depth + 1)]
                continue
            tail = float(np.abs(CHEB_FROM_VALUES[n - 2 :] @ values).sum())
            estimate = 2.0 * half * tail
            # the values' rounding scale: (h.T) rounds by eps, T' by eps times its size before
            # its part along T is removed
            floor = np.max(np.where(width > 0.0, scales / np.where(width > 0.0, width, 1.0), 0.0))
            noise = tail <= RMF_NOISE * EPS * floor
            if can_split and not noise and estimate > density * (b - a):
                stack += [(middle, b, depth + 1), (a, middle, depth + 1)]
                continue
            series = half * (INTEGRAL_FROM_VALUES @ values)
            # cut after the fewest terms the allowance and the twist rate leave room for
            kept, dropped, twist = n_series, 0.0, 0.0
            while kept > 2:
                size = abs(series[kept - 1])
                rate = ((kept - 1) ** 2 + 1) * size / half
                if 2.0 * (dropped + size) > local or twist + rate > 8.0 * tolerance:
                    break
                kept, dropped, twist = kept - 1, dropped + size, twist + rate
            at_end = series[kept:].sum()
            at_start = (series[kept:] * (-1.0) ** np.arange(kept, n_series)).sum()
            series = series[:kept].copy()
            series[0] += 0.5 * (at_end + at_start)
            series[1] += 0.5 * (at_end - at_start)
            stats[7] = max(stats[7], 2.0 * dropped)
            if bounds:
                normal = _minimal_rotation(normal, previous, tangents[0])
            else:
                first_tangent = tangents[0]
            normal = _unit_perpendicular(normal, tangents[0])
            series[0] += np.arctan2(normal @ np.cross(tangents[0], r[0]), normal @ r[0])
            angle = series.sum()  # T_k(1) = 1
            normal = np.cos(angle) * r[-1] + np.sin(angle) * np.cross(tangents[-1], r[-1])
            previous = tangents[-1]
            # an ulp of a coordinate tilts the tangent by eps |P| / |P'|
            size = float(np.linalg.norm(np.abs(c).sum(axis=0)))
            ends = np.array([a, b])[:, np.newaxis]
            moved = ((c[3] * ends + c[2]) * ends + c[1]) * ends
            chord = float(np.linalg.norm(moved[1] - moved[0])) / (b - a)
            tilt = 2.0 * EPS * size / chord if chord > 0.0 else 0.0
            rounding += tilt * (b - a) * float(np.sqrt(np.sum(rates * rates, axis=1).max()))
            stats[9] = max(stats[9], tilt)
            stats[0] += estimate
            stats[2] += 1.0 if noise else 0.0
            stats[3] += 0.0 if can_split else 1.0
            bounds.append((i + a, i + b))
            helpers.append(helper)
            pieces.append(series)
            offsets.append(offsets[-1] + kept)
        stats[8] += rounding * rounding  # the segments' add in quadrature
    stats[1] = len(bounds)
    if bounds:
        normal = _minimal_rotation(normal, previous, first_tangent)
        normal = _unit_perpendicular(normal, first_tangent)
    stats[4:7] = normal
    return (
        np.array(bounds, dtype=float).reshape(-1, 2),
        np.array(helpers, dtype=float).reshape(-1, 3),
        np.concatenate([np.empty(0), *pieces]),
        np.array(offsets, dtype=np.int64),
        stats,
    )


def orient(table: FloatArray, frame: FloatArray, d: FloatArray, clamp: bool,
           out: FloatArray) -> int:  # fmt: skip
    """Body quaternions (and frames) at distances ``d`` (m,) into ``out`` (m, 4) or (m, 13).

    What :meth:`hermite.FrameTable.orientation_by_distance` did before one kernel did it all:
    the distances wrapped or clamped, the table's parameters and tangents there (points and
    curvature vectors for the node modes), the holonomy's share and the roll (scipy's PCHIP),
    then :func:`query_rmf` or :func:`query_frames`. A row of 13 holds the quaternion, then the
    frame's rows T, N, B. Returns the index of the first bad distance, or -1 (nothing written).
    """
    views = unpack_frames(frame)
    length, closed = float(frame[FRAME_LENGTH]), bool(frame[FRAME_CLOSED])
    with np.errstate(invalid="ignore"):
        inside = (d >= 0.0) & (d <= length)
        x = np.minimum(d % length, length) if closed else np.clip(d, 0.0, length)
    bad = np.flatnonzero(~np.isfinite(d) | ~(inside | clamp | closed))
    if bad.size:
        return int(bad[0])
    m = d.shape[0]
    u, tangents = np.empty(m), np.empty((m, 3))
    _arclength_reference.param_at(table, x, True, u)
    _arclength_reference.sample(table, x, 1, True, tangents)
    angles = np.zeros(m)
    if closed:
        angles += frame[FRAME_HOLONOMY] * x / length
    if frame[FRAME_ROLL] != 0.0:
        roll = RollCurve(int(frame[FRAME_ROLL]), float(frame[FRAME_ROLL_LOW]),
                         float(frame[FRAME_ROLL_HIGH]), views.roll_breakpoints,
                         views.roll_coefficients)  # fmt: skip
        angles += roll_angles(roll, x)
    frames, quaternions = np.empty((m, 3, 3)), np.empty((m, 4))
    mode = int(frame[FRAME_MODE])
    if mode == ROTATION_MINIMIZING:
        query_rmf(views.bounds, views.helpers, views.series, views.offsets.astype(np.int64), u,
                  tangents, angles, views.body, frames, quaternions)  # fmt: skip
    else:
        positions, curvatures = np.empty((m, 3)), tangents
        _arclength_reference.sample(table, x, 0, True, positions)
        if mode == FRENET:
            curvatures = np.empty((m, 3))
            _arclength_reference.sample(table, x, 2, True, curvatures)
        query_frames(views.nodes, views.steps, mode, views.up, float(frame[FRAME_THRESHOLD]), x,
                     positions, tangents, curvatures, angles, views.body, frames,
                     quaternions)  # fmt: skip
    out[:, :4] = quaternions
    if out.shape[1] == 13:
        out[:, 4:] = frames.reshape(m, 9)
    return -1


def orient_one(table: FloatArray, frame: FloatArray, d: float, clamp: bool,
               out: FloatArray) -> bool:  # fmt: skip
    """:func:`orient` for one distance, into ``out`` (4,); False (nothing written) if bad."""
    row = np.empty((1, 4))
    if orient(table, frame, np.array([d]), clamp, row) >= 0:
        return False
    out[:] = row[0]
    return True
