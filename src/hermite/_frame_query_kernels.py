"""Numba kernels for a frame table's whole query: distances in, quaternions (and frames) out.

:mod:`hermite._frames_reference` holds their NumPy twins (``orient``, ``orient_one``). One call
does what :meth:`hermite.FrameTable.orientation_by_distance` did in five kernel calls and a
few NumPy passes: each distance wrapped (closed curves) or clamped, its parameter through the
arc-length table's helpers (:mod:`hermite._arclength_kernels`), the unit tangent there (and
the point and curvature vector for the node modes), the roll and the holonomy's share, then
the mode's normal (:func:`hermite._rmf_kernels.rmf_normal`,
:func:`hermite._frames_kernels.node_normal`) and the body quaternion. The operations and
their order are those of the separate calls, so the results are theirs bit for bit; the roll
is scipy's PCHIP evaluation (a power sum from the interval's start) done the same way.

A batch runs in blocks of :data:`BLOCK` distances, one tight loop per step over each block
(parameters, curve values, frames), with the table kind and the frame mode chosen outside the
loops: short loop bodies let the processor overlap the dependent Clenshaw and Horner chains
of consecutive distances, and the block's scratch stays in the first-level cache. The node
modes, and rotation-minimizing frames asked for with their frames, end each block with the
frame step's own kernel (:func:`hermite._rmf_kernels.query_rmf`,
:func:`hermite._frames_kernels.query_frames`); rotation-minimizing quaternions alone (the
game loop's query) take each piece's angle in one pass, searching only the pieces of the
distance's segment (:func:`hermite._frame_math.piece_ranges`), then the frames in another.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from hermite._arclength_kernels import (
    _evaluate_by_distance,
    _param_chebyshev,
    _param_linear,
    _unpack,
    _wrap,
)
from hermite._frame_math import (
    FRAME_CLOSED,
    FRAME_HOLONOMY,
    FRAME_LENGTH,
    FRAME_MODE,
    FRAME_NODES,
    FRAME_OFFSETS,
    FRAME_PIECES,
    FRAME_ROLL,
    FRAME_ROLL_HIGH,
    FRAME_ROLL_LOW,
    FRAME_ROLL_PIECES,
    FRAME_THRESHOLD,
    NODE_WIDTH,
    ROLL_HELD,
    ROLL_NONE,
    ROTATION_MINIMIZING,
    STEP_WIDTH,
)
from hermite._frames_kernels import node_normal, query_frames, rotate_in_place, store_frame
from hermite._interval_kernels import block_parameters
from hermite._jit import kernel, readonly_array
from hermite._quadrature import INVERSE_ORDER
from hermite._rmf_kernels import query_rmf, rmf_angle, rmf_normal
from hermite._table_layout import BUCKET_SCALE, ORDER
from hermite._validation import FloatArray

__all__ = ["BLOCK", "orient", "orient_one"]

BLOCK = 64  # distances per block of a batch
_WIDE = 13  # an output row with the frame: the quaternion, then rows T, N, B

FrameSections = tuple[
    FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray,
    FloatArray, FloatArray, FloatArray, FloatArray,
]  # fmt: skip


@kernel(nogil=True)
def _unpack_frames(buffer: FloatArray) -> FrameSections:
    """The sections of :class:`hermite._frame_math.FrameViews`, as a tuple of views."""
    pieces, nodes = int(buffer[FRAME_PIECES]), int(buffer[FRAME_NODES])
    rolls = int(buffer[FRAME_ROLL_PIECES])
    steps = max(nodes - 1, 0)
    o = FRAME_OFFSETS  # each section's start, read where it is used (a list would allocate)
    body = buffer[int(buffer[o]) : int(buffer[o]) + 9].reshape((3, 3))
    up = buffer[int(buffer[o + 1]) : int(buffer[o + 1]) + 3]
    start = int(buffer[o + 2])
    bounds = buffer[start : start + 2 * pieces].reshape((pieces, 2))
    start = int(buffer[o + 3])
    helpers = buffer[start : start + 3 * pieces].reshape((pieces, 3))
    series = buffer[int(buffer[o + 4]) : int(buffer[o + 5])]
    offsets = buffer[int(buffer[o + 5]) : int(buffer[o + 5]) + pieces + 1]
    start = int(buffer[o + 6])
    node_rows = buffer[start : start + nodes * NODE_WIDTH].reshape((nodes, NODE_WIDTH))
    start = int(buffer[o + 7])
    step_rows = buffer[start : start + steps * STEP_WIDTH].reshape((steps, STEP_WIDTH))
    breakpoints = buffer[int(buffer[o + 8]) : int(buffer[o + 9])]
    start = int(buffer[o + 9])
    coefficients = buffer[start : start + 4 * rolls].reshape((rolls, 4))
    ranges = buffer[int(buffer[o + 10]) :]
    return (body, up, bounds, helpers, series, offsets, node_rows, step_rows, breakpoints,
            coefficients, ranges)  # fmt: skip


@kernel(nogil=True, inline="always")
def _place(d: float, length: float, closed: bool, clamp: bool) -> tuple[float, float]:
    """The distance a query answers for, and the one its parameter is taken at.

    The first is ``d`` wrapped into [0, length] (closed curves), clamped (open ones) or NaN
    (outside an open curve without ``clamp``, or not finite); the roll and the holonomy's
    share are taken there. The second is that wrapped again, as the table's queries wrap it:
    the same, except that a loop's end is its start. Within [0, length) a closed curve's
    wrap is ``d`` itself (``+ 0.0`` for the sign of a zero, as ``%`` gives), without the
    division.
    """
    x = d + 0.0 if closed and 0.0 <= d < length else _wrap(d, length, closed, clamp)
    return x, (0.0 if closed and x == length else x)


@kernel(nogil=True, inline="always")
def _roll(kind: int, low: float, high: float, breakpoints: FloatArray,
          coefficients: FloatArray, x: float) -> float:  # fmt: skip
    """The roll angle at distance ``x`` (see :class:`hermite._frame_math.RollCurve`).

    As scipy's ``PPoly`` evaluates it: the last breakpoint at or before the held (or
    wrapped) distance, then ``c3 + c2 s + c1 s**2 + c0 s**3`` summed in that order, with the
    powers of ``s`` multiplied up one at a time.
    """
    v = min(max(x, low), high) if kind == ROLL_HELD else low + (x - low) % high
    lo, hi = 0, coefficients.shape[0] - 1
    while lo < hi:
        middle = (lo + hi + 1) >> 1
        if breakpoints[middle] <= v:
            lo = middle
        else:
            hi = middle - 1
    s = v - breakpoints[lo]
    total = 0.0
    power = 1.0
    for k in range(4):
        total = total + coefficients[lo, 3 - k] * power
        if k < 3:
            power *= s
    return total


@kernel(nogil=True, inline="always")
def _angle(frame: FloatArray, breakpoints: FloatArray, coefficients: FloatArray,
           x: float) -> float:  # fmt: skip
    """Roll plus the holonomy's share at distance ``x``, summed from 0 as the layer did."""
    angle = 0.0
    if frame[FRAME_CLOSED] != 0.0:
        angle += frame[FRAME_HOLONOMY] * x / frame[FRAME_LENGTH]
    kind = int(frame[FRAME_ROLL])
    if kind != ROLL_NONE:
        angle += _roll(kind, frame[FRAME_ROLL_LOW], frame[FRAME_ROLL_HIGH], breakpoints,
                       coefficients, x)  # fmt: skip
    return angle


@kernel(nogil=True)
def _block_places(d: FloatArray, first: int, count: int, length: float, closed: bool,
                  clamp: bool, x: FloatArray, at: FloatArray) -> int:  # fmt: skip
    """:func:`_place` for a block of distances; the first bad one's index, or -1."""
    for k in range(count):
        x[k], at[k] = _place(d[first + k], length, closed, clamp)
        if math.isnan(x[k]):
            return first + k
    return -1


@kernel(nogil=True)
def _block_angles(holonomy: float, length: float, closed: bool, kind: int, low: float,
                  high: float, breakpoints: FloatArray, coefficients: FloatArray, x: FloatArray,
                  count: int, angles: FloatArray) -> None:  # fmt: skip
    """Roll plus the holonomy's share at the distances ``x`` of a block, summed from 0."""
    for k in range(count):
        angles[k] = 0.0 + holonomy * x[k] / length if closed else 0.0
    if kind != ROLL_NONE:
        for k in range(count):
            angles[k] += _roll(kind, low, high, breakpoints, coefficients, x[k])


@kernel(nogil=True)
def _block_values(coefficients: FloatArray, u: FloatArray, count: int, nu: int, closed: bool,
                  out: FloatArray, first: FloatArray, second: FloatArray) -> None:  # fmt: skip
    """Points, unit tangents or curvature vectors (``nu``) at the parameters of a block."""
    for k in range(count):
        _evaluate_by_distance(coefficients, u[k], nu, closed, out, k, first, second)


@kernel(nogil=True, inline="always")
def _piece_angle(bounds: FloatArray, series: FloatArray, offsets: FloatArray,
                 ranges: FloatArray, u: float) -> tuple[int, float]:  # fmt: skip
    """:func:`hermite._rmf_kernels.rmf_angle`, searching only the pieces of ``u``'s segment."""
    segment = min(int(u), ranges.shape[0] - 2)  # u in [0, n_segments]
    low, high = int(ranges[segment]), int(ranges[segment + 1])
    return rmf_angle(bounds, series, offsets, u, low, high)


@kernel(nogil=True)
def _block_rmf(bounds: FloatArray, helpers: FloatArray, series: FloatArray,
               offsets: FloatArray, ranges: FloatArray, u: FloatArray, tangents: FloatArray,
               angles: FloatArray, body: FloatArray, count: int, out: FloatArray, first: int,
               pieces: npt.NDArray[np.int64], phi: FloatArray,
               scratch: FloatArray) -> None:  # fmt: skip
    """Rotation-minimizing rows of a block: the pieces' angles, then the frames.

    ``pieces`` and ``phi`` (the block's size) and ``scratch`` (3, 3, 3) are the caller's.
    """
    for k in range(count):
        pieces[k], phi[k] = _piece_angle(bounds, series, offsets, ranges, u[k])
    r, s, normal = scratch[0, 0], scratch[0, 1], scratch[0, 2]
    world, rows = scratch[1], scratch[2]
    for k in range(count):
        t = tangents[k]
        rmf_normal(helpers[pieces[k]], t, phi[k], r, s, normal)
        _finish(t, normal, angles[k], body, world, rows, out[first + k])


@kernel(nogil=True, inline="always")
def _finish(tangent: FloatArray, normal: FloatArray, angle: float, body: FloatArray,
            world: FloatArray, frame: FloatArray, row: FloatArray) -> None:  # fmt: skip
    """Roll ``normal`` about ``tangent`` by ``angle``; the quaternion into ``row[:4]``."""
    rotate_in_place(normal, tangent, angle)
    store_frame(tangent, normal, body, world, frame, row)


@kernel(nogil=True)
def _block_rows(frames: FloatArray, quaternions: FloatArray, count: int, out: FloatArray,
                first: int) -> None:  # fmt: skip
    """A block's quaternions into ``out[first:first + count, :4]`` (and frames, if wide)."""
    for k in range(count):
        for j in range(4):
            out[first + k, j] = quaternions[k, j]
        if out.shape[1] == _WIDE:
            for i in range(3):
                for j in range(3):
                    out[first + k, 4 + 3 * i + j] = frames[k, i, j]


@kernel(
    nb.int64(readonly_array(1), readonly_array(1), readonly_array(1), nb.boolean,
             nb.float64[:, ::1]),
    nogil=True,
)  # fmt: skip
def orient(table: FloatArray, frame: FloatArray, d: FloatArray, clamp: bool,
           out: FloatArray) -> int:  # fmt: skip
    """Body quaternions (and frames) of a frame table at distances ``d`` (m,), into ``out``.

    ``table`` is the arc-length table's buffer, ``frame`` the frame buffer
    (:func:`hermite._frame_math.pack_frames`). ``out`` is (m, 4): scalar-first quaternions; or
    (m, 13): each quaternion followed by the frame's rows T, N, B. Returns the index of the
    first distance that is not finite or (without ``clamp``) outside an open curve, or -1;
    the rows before it are answered.
    """
    (body, up, bounds, helpers, series, offsets, nodes, steps, breakpoints,
     coefficients, ranges) = _unpack_frames(frame)  # fmt: skip
    coefficients_3d, u_nodes, s_nodes, inverse, buckets, _ = _unpack(table)
    scale = table[BUCKET_SCALE]
    closed, length = frame[FRAME_CLOSED] != 0.0, frame[FRAME_LENGTH]
    holonomy, kind = frame[FRAME_HOLONOMY], int(frame[FRAME_ROLL])
    low, high = frame[FRAME_ROLL_LOW], frame[FRAME_ROLL_HIGH]
    mode, threshold = int(frame[FRAME_MODE]), frame[FRAME_THRESHOLD]
    x, at, u, angles = np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK)
    intervals, sigmas = np.empty(BLOCK, dtype=np.int64), np.empty(BLOCK)
    rows_scratch = np.empty((INVERSE_ORDER, BLOCK))
    tangents, points = np.empty((BLOCK, 3)), np.empty((BLOCK, 3))
    curvatures = np.empty((BLOCK, 3)) if mode == 1 else tangents
    frames_block, quaternions = np.empty((BLOCK, 3, 3)), np.empty((BLOCK, 4))
    phi, scratch = np.empty(BLOCK), np.empty((3, 3, 3))
    first_scratch, second_scratch = np.empty(3), np.empty(3)
    for first in range(0, d.shape[0], BLOCK):
        count = min(BLOCK, d.shape[0] - first)
        bad = _block_places(d, first, count, length, closed, clamp, x, at)
        if bad >= 0:
            return bad
        block_parameters(u_nodes, s_nodes, inverse, buckets, scale, length, closed, True,
                         at[:count], intervals, sigmas, rows_scratch, u)  # fmt: skip
        _block_angles(holonomy, length, closed, kind, low, high, breakpoints, coefficients, x,
                      count, angles)  # fmt: skip
        _block_values(coefficients_3d, u, count, 1, closed, tangents, first_scratch,
                      second_scratch)  # fmt: skip
        if mode == ROTATION_MINIMIZING and out.shape[1] != _WIDE:  # quaternions alone
            _block_rmf(bounds, helpers, series, offsets, ranges, u, tangents, angles, body, count,
                       out, first, intervals, phi, scratch)  # fmt: skip
            continue
        if mode == ROTATION_MINIMIZING:  # with the frames: the frame step's kernel
            query_rmf(bounds, helpers, series, offsets, u[:count], tangents[:count],
                      angles[:count], body, frames_block[:count], quaternions[:count])  # fmt: skip
        else:
            _block_values(coefficients_3d, u, count, 0, closed, points, first_scratch,
                          second_scratch)  # fmt: skip
            if mode == 1:
                _block_values(coefficients_3d, u, count, 2, closed, curvatures, first_scratch,
                              second_scratch)  # fmt: skip
            query_frames(nodes, steps, mode, up, threshold, x[:count], points[:count],
                         tangents[:count], curvatures[:count], angles[:count], body,
                         frames_block[:count], quaternions[:count])  # fmt: skip
        _block_rows(frames_block, quaternions, count, out, first)
    return -1


@kernel(
    nb.boolean(readonly_array(1), readonly_array(1), nb.float64, nb.boolean, nb.float64[::1]),
    nogil=True,
)  # fmt: skip
def orient_one(table: FloatArray, frame: FloatArray, d: float, clamp: bool,
               out: FloatArray) -> bool:  # fmt: skip
    """:func:`orient` for one distance: its quaternion into ``out`` (4,); False if it is bad.

    A game's per-object, per-frame call: one distance in, no arrays to make on the Python side
    but ``out``.
    """
    (body, up, bounds, helpers, series, offsets, nodes, steps, breakpoints,
     coefficients, ranges) = _unpack_frames(frame)  # fmt: skip
    coefficients_3d, u_nodes, s_nodes, inverse, buckets, _ = _unpack(table)
    closed = frame[FRAME_CLOSED] != 0.0
    x, at = _place(d, frame[FRAME_LENGTH], closed, clamp)
    if math.isnan(x):
        return False
    scale = table[BUCKET_SCALE]
    if table[ORDER] == 0:
        u = _param_linear(buckets, scale, u_nodes, s_nodes, at)
    else:
        u = _param_chebyshev(buckets, scale, u_nodes, s_nodes, inverse, at)
    angle = _angle(frame, breakpoints, coefficients, x)
    # one allocation: tangent, point, curvature, r, s, normal, two (3, 3) matrices, the
    # evaluation's two rows of scratch
    scratch = np.empty((14, 3))
    values = scratch[:3]
    first_scratch, second_scratch = scratch[12], scratch[13]
    _evaluate_by_distance(coefficients_3d, u, 1, closed, values, 0, first_scratch,
                          second_scratch)  # fmt: skip
    t, r, s, normal = scratch[0], scratch[3], scratch[4], scratch[5]
    mode = int(frame[FRAME_MODE])
    if mode == ROTATION_MINIMIZING:
        p, phi = _piece_angle(bounds, series, offsets, ranges, u)
        rmf_normal(helpers[p], t, phi, r, s, normal)
    else:
        _evaluate_by_distance(coefficients_3d, u, 0, closed, values, 1, first_scratch,
                              second_scratch)  # fmt: skip
        if mode == 1:
            _evaluate_by_distance(coefficients_3d, u, 2, closed, values, 2, first_scratch,
                                  second_scratch)  # fmt: skip
        node_normal(nodes, steps, mode, up, frame[FRAME_THRESHOLD], x, scratch[1], t,
                    scratch[2] if mode == 1 else t, r, s, normal)  # fmt: skip
    rotate_in_place(normal, t, angle)
    store_frame(t, normal, body, scratch[6:9], scratch[9:12], out)
    return True
