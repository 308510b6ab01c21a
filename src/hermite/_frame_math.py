"""Shared frame arithmetic in NumPy: perpendiculars, turns about a tangent, double reflection.

Used by the frames layer and by the frame kernels' NumPy references alike (the kernels have their
own scalar versions), together with the constants that the kernels, references and API share.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hermite._quadrature import EPS
from hermite._validation import FloatArray

__all__ = [
    "EPS",
    "FRAME_CLOSED",
    "FRAME_HEADER",
    "FRAME_HOLONOMY",
    "FRAME_LENGTH",
    "FRAME_MODE",
    "FRAME_NODES",
    "FRAME_OFFSETS",
    "FRAME_PIECES",
    "FRAME_ROLL",
    "FRAME_ROLL_HIGH",
    "FRAME_ROLL_LOW",
    "FRAME_ROLL_PIECES",
    "FRAME_THRESHOLD",
    "FRENET",
    "NODE_DISTANCE",
    "NODE_NORMAL",
    "NODE_POSITION",
    "NODE_TANGENT",
    "NODE_WIDTH",
    "PARALLEL",
    "RMF_HELPER_LIMIT",
    "RMF_MAX_DEPTH",
    "RMF_NOISE",
    "ROLL_HELD",
    "ROLL_NONE",
    "ROLL_PERIODIC",
    "ROTATION_MINIMIZING",
    "STEP_EXACT",
    "STEP_TWIST",
    "STEP_WIDTH",
    "UP_VECTOR",
    "FrameViews",
    "RollCurve",
    "any_perpendicular",
    "cross_rows",
    "double_reflection",
    "first_normal",
    "held_pchip",
    "matrix_quaternions",
    "node_table",
    "pack_frames",
    "periodic_pchip",
    "perpendicular",
    "piece_ranges",
    "rmf_rounding",
    "roll_angles",
    "rotate_about",
    "signed_angle",
    "unpack_frames",
]

# Rotation-minimizing pieces: the helper h keeps |h . T| at or below RMF_HELPER_LIMIT on its
# piece; pieces halve at most RMF_MAX_DEPTH times per segment; a piece whose Chebyshev tail is
# within RMF_NOISE eps of its largest rate is at the rounding floor (halving will not help).
RMF_HELPER_LIMIT = 0.9
RMF_MAX_DEPTH = 30
RMF_NOISE = 32.0

# The node table of Frenet and up-vector frames, one row per node: its distance, position,
# tangent and normal from these columns; and per step between nodes, the twist angle and
# whether the mode's rule holds at both ends (1.0) or the normal is carried (0.0).
NODE_DISTANCE, NODE_POSITION, NODE_TANGENT, NODE_NORMAL, NODE_WIDTH = 0, 1, 4, 7, 10
STEP_TWIST, STEP_EXACT, STEP_WIDTH = 0, 1, 2

# Frame modes as the query kernels number them.
ROTATION_MINIMIZING, FRENET, UP_VECTOR = 0, 1, 2
PARALLEL = 1e-9  # |T x up| below this counts as parallel


def node_table(
    distances: FloatArray,
    positions: FloatArray,
    tangents: FloatArray,
    normals: FloatArray,
    twist: FloatArray,
    exact: npt.NDArray[np.bool_],
) -> tuple[FloatArray, FloatArray]:
    """The node table (k, NODE_WIDTH) and step table (k - 1, STEP_WIDTH) of k frame nodes.

    ``distances`` (k,), ``positions``, ``tangents`` and ``normals`` (k, 3) per node; ``twist``
    and ``exact`` (k - 1,) per step, laid out in the columns named above.
    """
    nodes = np.empty((distances.size, NODE_WIDTH))
    nodes[:, NODE_DISTANCE] = distances
    for column, values in (
        (NODE_POSITION, positions),
        (NODE_TANGENT, tangents),
        (NODE_NORMAL, normals),
    ):
        nodes[:, column : column + 3] = values
    steps = np.empty((twist.size, STEP_WIDTH))
    steps[:, STEP_TWIST] = twist
    steps[:, STEP_EXACT] = exact
    return nodes, steps


def perpendicular(vector: FloatArray, tangent: FloatArray) -> FloatArray:
    """``vector`` made perpendicular to unit ``tangent`` and unit, rows of shape (..., 3)."""
    rest = vector - np.sum(vector * tangent, axis=-1, keepdims=True) * tangent
    # twice: when vector is nearly along the tangent, one pass leaves an error of
    # eps / |rest| along it; the second removes that
    rest = rest - np.sum(rest * tangent, axis=-1, keepdims=True) * tangent
    norm = np.sqrt(np.sum(rest * rest, axis=-1, keepdims=True))
    result: FloatArray = rest / np.where(norm > 0.0, norm, 1.0)
    return result


def rmf_rounding(pieces: int) -> float:
    """Allowance for the rounding of the rotation-minimizing angle over ``pieces`` pieces."""
    return 16.0 * EPS * (1.0 + float(np.sqrt(pieces)))


def cross_rows(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=-1,
    )


def rotate_about(normal: FloatArray, tangent: FloatArray, angle: FloatArray) -> FloatArray:
    """Rotate ``normal`` (perpendicular to unit ``tangent``) by ``angle`` about the tangent."""
    turn = angle[:, np.newaxis]
    result: FloatArray = np.cos(turn) * normal + np.sin(turn) * cross_rows(tangent, normal)
    return result


def matrix_quaternions(m: FloatArray) -> FloatArray:
    """Unit scalar-first quaternions of rotation matrices (m, 3, 3), ``w >= 0`` (Shepperd)."""
    trace = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    squares = np.stack(
        [
            1.0 + trace,
            1.0 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2],
            1.0 - m[:, 0, 0] + m[:, 1, 1] - m[:, 2, 2],
            1.0 - m[:, 0, 0] - m[:, 1, 1] + m[:, 2, 2],
        ],
        axis=-1,
    )
    pick = np.argmax(squares, axis=-1)
    a, b, c = m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]
    d, e, f = m[:, 0, 1] + m[:, 1, 0], m[:, 0, 2] + m[:, 2, 0], m[:, 1, 2] + m[:, 2, 1]
    rows = np.stack(
        [
            np.stack([squares[:, 0], a, b, c], -1),
            np.stack([a, squares[:, 1], d, e], -1),
            np.stack([b, d, squares[:, 2], f], -1),
            np.stack([c, e, f, squares[:, 3]], -1),
        ],
        axis=1,
    )
    chosen = rows[np.arange(m.shape[0]), pick]
    chosen = chosen / np.sqrt(np.sum(chosen * chosen, axis=-1, keepdims=True))
    # canonical sign: w > 0, or on a tie the first nonzero of x, y, z positive
    first = np.take_along_axis(chosen, np.argmax(chosen != 0.0, axis=-1)[:, np.newaxis], -1)
    result: FloatArray = np.where(first < 0.0, -chosen, chosen) + 0.0
    return result


def double_reflection(
    x0: FloatArray, t0: FloatArray, r0: FloatArray, x1: FloatArray, t1: FloatArray
) -> FloatArray:
    """Carry the normal ``r0`` at ``(x0, t0)`` to the point ``x1`` with unit tangent ``t1``.

    Wang, Juttler, Zheng and Liu (2008): reflect in the plane bisecting ``x0 x1``, then in the
    plane that takes the reflected tangent onto ``t1``. All arguments have shape ``(..., 3)``;
    a zero-length step skips both reflections (the tangents then differ by rounding only, and
    the second alone would mirror the normal), an exact tangent match the second.
    """
    v1 = x1 - x0
    c1 = np.sum(v1 * v1, axis=-1, keepdims=True)
    safe1 = np.where(c1 > 0.0, c1, 1.0)
    factor = np.where(c1 > 0.0, 2.0 / safe1, 0.0)
    r_left = r0 - factor * np.sum(v1 * r0, axis=-1, keepdims=True) * v1
    t_left = t0 - factor * np.sum(v1 * t0, axis=-1, keepdims=True) * v1
    v2 = t1 - t_left
    c2 = np.sum(v2 * v2, axis=-1, keepdims=True)
    safe2 = np.where(c2 > 0.0, c2, 1.0)
    factor2 = np.where((c2 > 0.0) & (c1 > 0.0), 2.0 / safe2, 0.0)
    result: FloatArray = r_left - factor2 * np.sum(v2 * r_left, axis=-1, keepdims=True) * v2
    return result


def any_perpendicular(tangent: FloatArray) -> FloatArray:
    """A unit vector perpendicular to the unit 3-vector ``tangent``."""
    helper = np.eye(3)[int(np.argmin(np.abs(tangent)))]
    return perpendicular(helper, tangent)


def first_normal(tangent: FloatArray, up: FloatArray) -> FloatArray:
    """World ``up`` made perpendicular to unit ``tangent`` (any perpendicular if parallel)."""
    if np.linalg.norm(np.cross(tangent, up)) <= PARALLEL:
        return any_perpendicular(tangent)
    return perpendicular(up, tangent)


def signed_angle(a: FloatArray, b: FloatArray, axis: FloatArray) -> FloatArray:
    """Angle (radians) turning ``a`` onto ``b`` about ``axis``, rows of shape (..., 3)."""
    result: FloatArray = np.arctan2(np.sum(np.cross(a, b) * axis, axis=-1), np.sum(a * b, axis=-1))
    return result


class RollCurve(NamedTuple):
    """Roll keys as PCHIP pieces: ``sum_k coefficients[i, k] (v - breakpoints[i])**(3 - k)``.

    ``v`` is the distance held within ``[low, high]`` (:data:`ROLL_HELD`) or wrapped into
    ``[low, low + high)`` (:data:`ROLL_PERIODIC`: ``low`` the first key, ``high`` the period);
    ``i`` the last breakpoint at or before ``v`` (of the intervals there are).
    """

    kind: int
    low: float
    high: float
    breakpoints: FloatArray
    coefficients: FloatArray


def held_pchip(keys: FloatArray, values: FloatArray) -> RollCurve:
    """Monotone cubic (PCHIP) through ``(keys, values)``, held at the end values outside them.

    ``keys`` strictly increase, at least two. On each interval between keys the curve is
    monotone, so it never leaves the range of that interval's two values; it is C1.
    """
    from scipy.interpolate import PchipInterpolator

    curve = PchipInterpolator(keys, values, extrapolate=False)
    return RollCurve(ROLL_HELD, float(keys[0]), float(keys[-1]), np.ascontiguousarray(curve.x),
                     np.ascontiguousarray(curve.c.T))  # fmt: skip


def periodic_pchip(keys: FloatArray, values: FloatArray, period: float) -> RollCurve:
    """PCHIP through ``(keys, values)`` repeated every ``period``: C1 and monotone per interval.

    ``keys`` (at least one) strictly increase and span less than ``period``. The keys are laid
    out over three periods so that every slope comes from the same two neighbouring secants
    (Fritsch-Carlson), the first key's a lap later included; a query wraps into
    ``[keys[0], keys[0] + period)``.
    """
    from scipy.interpolate import PchipInterpolator

    laid = np.concatenate([keys - period, keys, keys + period, keys[:1] + 2.0 * period])
    curve = PchipInterpolator(laid, np.concatenate([values, values, values, values[:1]]))
    return RollCurve(ROLL_PERIODIC, float(keys[0]), float(period), np.ascontiguousarray(curve.x),
                     np.ascontiguousarray(curve.c.T))  # fmt: skip


def roll_angles(roll: RollCurve, x: FloatArray) -> FloatArray:
    """The roll angle at distances ``x`` in [0, length], by scipy's piecewise polynomials."""
    from scipy.interpolate import PPoly

    curve = PPoly.construct_fast(roll.coefficients.T, roll.breakpoints)
    if roll.kind == ROLL_HELD:
        v = np.clip(x, roll.low, roll.high)
    else:
        v = roll.low + (x - roll.low) % roll.high
    return np.asarray(curve(v), dtype=np.float64)


# The frame buffer: everything a frame query reads, in one float64 array (one argument for a
# kernel, as an arc-length table's buffer is). A header of FRAME_HEADER slots (the fields below;
# counts as exact float64 integers; at FRAME_OFFSETS where each section starts), then the
# sections of FrameViews in order.
FRAME_MODE, FRAME_CLOSED, FRAME_LENGTH, FRAME_HOLONOMY, FRAME_THRESHOLD = range(5)
FRAME_ROLL, FRAME_ROLL_LOW, FRAME_ROLL_HIGH = 5, 6, 7
FRAME_PIECES, FRAME_NODES, FRAME_ROLL_PIECES = 8, 9, 10
FRAME_OFFSETS = 11  # eleven slots, in the order of FrameViews
FRAME_HEADER = 22
ROLL_NONE, ROLL_HELD, ROLL_PERIODIC = 0, 1, 2


class FrameViews(NamedTuple):
    """Views of a frame buffer's sections: ``p`` pieces, ``k`` nodes, ``r`` roll pieces."""

    body: FloatArray  # (3, 3): the body's forward, up and side axes as columns
    up: FloatArray  # (3,)
    bounds: FloatArray  # (p, 2)
    helpers: FloatArray  # (p, 3)
    series: FloatArray  # (offsets[p],)
    offsets: FloatArray  # (p + 1,), exact integers
    nodes: FloatArray  # (k, NODE_WIDTH)
    steps: FloatArray  # (k - 1, STEP_WIDTH), or (0, STEP_WIDTH) without nodes
    roll_breakpoints: FloatArray  # (r + 1,), or (0,) without roll
    roll_coefficients: FloatArray  # (r, 4)
    ranges: FloatArray  # (n_segments + 1,) with pieces (piece_ranges), else (0,)


def piece_ranges(bounds: FloatArray, n_segments: int) -> FloatArray:
    """For each whole parameter ``i`` in [0, n_segments], the last piece starting at or before it.

    Pieces start in order (``bounds[:, 0]``); 0 where none does. The piece at a parameter
    ``u`` of segment ``i`` (``i <= u <= i + 1``) lies between ``ranges[i]`` and
    ``ranges[i + 1]``, so a query searches only its segment's pieces.
    """
    found = np.searchsorted(bounds[:, 0], np.arange(n_segments + 1.0), side="right") - 1
    return np.maximum(found, 0).astype(np.float64)


def pack_frames(
    header: tuple[int, bool, float, float, float], views: FrameViews, roll: RollCurve | None
) -> FloatArray:
    """One frame buffer: ``header`` (mode, closed, length, holonomy, threshold), then ``views``.

    ``views`` gives each section's contents (its roll sections are taken from ``roll``).
    """
    sections = [np.ascontiguousarray(a, dtype=np.float64).reshape(-1) for a in views[:8]]
    if roll is not None:
        sections += [roll.breakpoints, roll.coefficients.reshape(-1)]
    else:
        sections += [np.empty(0), np.empty(0)]
    sections.append(np.ascontiguousarray(views.ranges, dtype=np.float64))
    buffer = np.empty(FRAME_HEADER + sum(a.size for a in sections))
    buffer[:FRAME_HEADER] = 0.0
    mode, closed, length, holonomy, threshold = header
    buffer[[FRAME_MODE, FRAME_CLOSED, FRAME_LENGTH, FRAME_HOLONOMY, FRAME_THRESHOLD]] = (
        mode, float(closed), length, holonomy, threshold,
    )  # fmt: skip
    if roll is not None:
        buffer[[FRAME_ROLL, FRAME_ROLL_LOW, FRAME_ROLL_HIGH]] = roll.kind, roll.low, roll.high
        buffer[FRAME_ROLL_PIECES] = roll.coefficients.shape[0]
    buffer[FRAME_PIECES] = views.bounds.shape[0]
    buffer[FRAME_NODES] = views.nodes.shape[0]
    start = FRAME_HEADER
    for k, section in enumerate(sections):
        buffer[FRAME_OFFSETS + k] = start
        buffer[start : start + section.size] = section
        start += section.size
    return buffer


def unpack_frames(buffer: FloatArray) -> FrameViews:
    """The sections of a frame buffer, as views (read-only if the buffer is)."""
    pieces, nodes = int(buffer[FRAME_PIECES]), int(buffer[FRAME_NODES])
    rolls = int(buffer[FRAME_ROLL_PIECES])
    steps = max(nodes - 1, 0)
    shapes = [(3, 3), (3,), (pieces, 2), (pieces, 3), (-1,), (pieces + 1,), (nodes, NODE_WIDTH),
              (steps, STEP_WIDTH), (rolls + 1 if rolls else 0,), (rolls, 4), (-1,)]  # fmt: skip
    ends = [*(int(o) for o in buffer[FRAME_OFFSETS + 1 : FRAME_HEADER]), buffer.size]
    starts = buffer[FRAME_OFFSETS:FRAME_HEADER].astype(int)
    return FrameViews(
        *(buffer[a:b].reshape(shape) for a, b, shape in zip(starts, ends, shapes, strict=True))
    )
