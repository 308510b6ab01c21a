"""Numba kernels for frames at nodes (Frenet and up-vector modes), and the frame arithmetic.

:mod:`hermite._frames_reference` holds their NumPy twins; the rotation-minimizing pieces are in
:mod:`hermite._rmf_kernels`, which shares the inlined helpers here.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from hermite._frame_math import (
    NODE_DISTANCE,
    NODE_NORMAL,
    NODE_POSITION,
    NODE_TANGENT,
    PARALLEL,
    STEP_EXACT,
    STEP_TWIST,
)
from hermite._jit import kernel, readonly_array
from hermite._kernel_tools import last_row_at_or_before
from hermite._validation import FloatArray

__all__ = [
    "matrix_quaternion",
    "node_normal",
    "propagate_normals",
    "query_frames",
    "rotate_in_place",
    "store_frame",
    "unit_perpendicular",
]

_PARALLEL = PARALLEL


@kernel(nogil=True)
def _make_perpendicular(normal: FloatArray, tangent: FloatArray) -> float:
    """Remove ``normal``'s component along unit ``tangent`` in place; return what is left."""
    along = 0.0
    for j in range(3):
        along += normal[j] * tangent[j]
    norm = 0.0
    for j in range(3):
        normal[j] -= along * tangent[j]
        norm += normal[j] * normal[j]
    return math.sqrt(norm)


@kernel(
    nb.void(
        readonly_array(2),
        readonly_array(2),
        readonly_array(2),
        nb.types.Array(nb.boolean, 1, "C", readonly=True),
        nb.boolean,
        nb.float64[:, ::1],
    ),
    nogil=True,
)
def propagate_normals(
    positions: FloatArray,
    tangents: FloatArray,
    candidates: FloatArray,
    valid: npt.NDArray[np.bool_],
    align: bool,
    out: FloatArray,
) -> None:
    """Normals at a sequence of nodes (see the reference for the rule), into ``out``."""
    normal = np.empty(3)
    for k in range(positions.shape[0]):
        if k == 0 or valid[k]:
            for j in range(3):
                normal[j] = candidates[k, j]
            if k > 0 and align:
                dot = 0.0
                for j in range(3):
                    dot += normal[j] * out[k - 1, j]
                if dot < 0.0:
                    for j in range(3):
                        normal[j] = -normal[j]
        else:  # double reflection of the previous normal (Wang et al. 2008)
            c1 = 0.0
            vr = 0.0
            vt = 0.0
            for j in range(3):
                v = positions[k, j] - positions[k - 1, j]
                c1 += v * v
                vr += v * out[k - 1, j]
                vt += v * tangents[k - 1, j]
            factor = 2.0 / c1 if c1 > 0.0 else 0.0
            c2 = 0.0
            for j in range(3):
                v = positions[k, j] - positions[k - 1, j]
                normal[j] = out[k - 1, j] - factor * vr * v
                left_tangent = tangents[k - 1, j] - factor * vt * v
                c2 += (tangents[k, j] - left_tangent) ** 2
            factor2 = 2.0 / c2 if c2 > 0.0 and c1 > 0.0 else 0.0
            projection = 0.0
            for j in range(3):
                v = positions[k, j] - positions[k - 1, j]
                left_tangent = tangents[k - 1, j] - factor * vt * v
                projection += (tangents[k, j] - left_tangent) * normal[j]
            for j in range(3):
                v = positions[k, j] - positions[k - 1, j]
                left_tangent = tangents[k - 1, j] - factor * vt * v
                normal[j] -= factor2 * projection * (tangents[k, j] - left_tangent)
        norm = _make_perpendicular(normal, tangents[k])
        if not norm > 1e-150:  # nothing usable left (the tangent reversed): any perpendicular
            smallest = 0
            for j in range(1, 3):
                if abs(tangents[k, j]) < abs(tangents[k, smallest]):
                    smallest = j
            for j in range(3):
                normal[j] = 1.0 if j == smallest else 0.0
            norm = _make_perpendicular(normal, tangents[k])
        for j in range(3):
            out[k, j] = normal[j] / norm


@kernel(nogil=True, inline="always")
def unit_perpendicular(vector: FloatArray, tangent: FloatArray, out: FloatArray) -> None:
    """``vector`` made perpendicular to unit ``tangent`` (two passes) and unit, into ``out``."""
    for j in range(3):
        out[j] = vector[j]
    for _ in range(2):  # one pass leaves eps / |rest| along the tangent; the second removes it
        along = 0.0
        for j in range(3):
            along += out[j] * tangent[j]
        for j in range(3):
            out[j] -= along * tangent[j]
    norm = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
    if norm > 0.0:
        for j in range(3):
            out[j] /= norm


@kernel(nogil=True, inline="always")
def rotate_in_place(normal: FloatArray, tangent: FloatArray, angle: float) -> None:
    """Rotate ``normal`` (perpendicular to unit ``tangent``) by ``angle`` about the tangent."""
    c, s = math.cos(angle), math.sin(angle)
    x = tangent[1] * normal[2] - tangent[2] * normal[1]
    y = tangent[2] * normal[0] - tangent[0] * normal[2]
    z = tangent[0] * normal[1] - tangent[1] * normal[0]
    normal[0] = c * normal[0] + s * x
    normal[1] = c * normal[1] + s * y
    normal[2] = c * normal[2] + s * z


@kernel(nogil=True, inline="always")
def matrix_quaternion(m: FloatArray, out: FloatArray) -> None:
    """Unit quaternion of rotation matrix ``m`` (3, 3), canonical sign, into ``out`` (Shepperd)."""
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    squares = (
        1.0 + trace,
        1.0 + m[0, 0] - m[1, 1] - m[2, 2],
        1.0 - m[0, 0] + m[1, 1] - m[2, 2],
        1.0 - m[0, 0] - m[1, 1] + m[2, 2],
    )
    pick = 0
    for k in range(1, 4):
        if squares[k] > squares[pick]:
            pick = k
    a, b, c = m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]
    d, e, f = m[0, 1] + m[1, 0], m[0, 2] + m[2, 0], m[1, 2] + m[2, 1]
    if pick == 0:
        out[0], out[1], out[2], out[3] = squares[0], a, b, c
    elif pick == 1:
        out[0], out[1], out[2], out[3] = a, squares[1], d, e
    elif pick == 2:
        out[0], out[1], out[2], out[3] = b, d, squares[2], f
    else:
        out[0], out[1], out[2], out[3] = c, e, f, squares[3]
    norm = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3])
    first = 0
    while first < 3 and out[first] == 0.0:
        first += 1
    sign = -1.0 if out[first] < 0.0 else 1.0
    for k in range(4):
        out[k] = sign * out[k] / norm + 0.0  # + 0.0 turns -0.0 into 0.0


@kernel(nogil=True, inline="always")
def store_frame(
    tangent: FloatArray,
    normal: FloatArray,
    body: FloatArray,
    world: FloatArray,
    frame: FloatArray,
    quaternion: FloatArray,
) -> None:
    """Rows T, N, B = T x N into ``frame`` (3, 3), and the body's quaternion into ``quaternion``.

    ``world`` (3, 3) is scratch: [T N B] (as columns) times ``body`` transposed.
    """
    for j in range(3):
        frame[0, j] = tangent[j]
        frame[1, j] = normal[j]
    frame[2, 0] = tangent[1] * normal[2] - tangent[2] * normal[1]
    frame[2, 1] = tangent[2] * normal[0] - tangent[0] * normal[2]
    frame[2, 2] = tangent[0] * normal[1] - tangent[1] * normal[0]
    for row in range(3):
        for col in range(3):
            total = 0.0
            for j in range(3):
                total += frame[j, row] * body[col, j]
            world[row, col] = total
    matrix_quaternion(world, quaternion)


@kernel(
    nb.void(
        readonly_array(2), readonly_array(2), nb.int64, readonly_array(1), nb.float64,
        readonly_array(1), readonly_array(2), readonly_array(2), readonly_array(2),
        readonly_array(1), readonly_array(2), nb.float64[:, :, ::1], nb.float64[:, ::1],
    ),
    nogil=True,
)  # fmt: skip
def query_frames(nodes: FloatArray, steps: FloatArray, mode: int, up: FloatArray,
                 threshold: float, d: FloatArray, positions: FloatArray, tangents: FloatArray,
                 curvatures: FloatArray, angles: FloatArray, body: FloatArray,
                 frames: FloatArray, quaternions: FloatArray) -> None:  # fmt: skip
    """Frames and body quaternions at distances ``d`` (see the reference for the rule)."""
    carried = np.empty(3)
    normal = np.empty(3)
    candidate = np.empty(3)
    world = np.empty((3, 3))
    for q in range(d.shape[0]):
        node_normal(nodes, steps, mode, up, threshold, d[q], positions[q], tangents[q],
                    curvatures[q], carried, candidate, normal)  # fmt: skip
        rotate_in_place(normal, tangents[q], angles[q])
        store_frame(tangents[q], normal, body, world, frames[q], quaternions[q])


@kernel(nogil=True, inline="always")
def node_normal(nodes: FloatArray, steps: FloatArray, mode: int, up: FloatArray,
                threshold: float, d: float, position: FloatArray, tangent: FloatArray,
                curvature: FloatArray, carried: FloatArray, candidate: FloatArray,
                normal: FloatArray) -> None:  # fmt: skip
    """The normal of a node mode at distance ``d``, before the roll, into ``normal``.

    The body of :func:`query_frames` for one distance (``carried``, ``candidate``: scratch).
    """
    last = nodes.shape[0] - 2
    k = last_row_at_or_before(nodes, NODE_DISTANCE, d, last)  # the node at or before d
    start = nodes[k, NODE_DISTANCE]
    fraction = (d - start) / (nodes[k + 1, NODE_DISTANCE] - start)
    node_position = nodes[k, NODE_POSITION : NODE_POSITION + 3]
    node_tangent = nodes[k, NODE_TANGENT : NODE_TANGENT + 3]
    node_normal = nodes[k, NODE_NORMAL : NODE_NORMAL + 3]
    # double reflection from node k to the exact position and tangent (Wang et al. 2008)
    c1 = 0.0
    vr = 0.0
    vt = 0.0
    for j in range(3):
        v = position[j] - node_position[j]
        c1 += v * v
        vr += v * node_normal[j]
        vt += v * node_tangent[j]
    factor = 2.0 / c1 if c1 > 0.0 else 0.0
    c2 = 0.0
    projection = 0.0
    for j in range(3):
        v = position[j] - node_position[j]
        reflected = node_normal[j] - factor * vr * v
        gap = tangent[j] - (node_tangent[j] - factor * vt * v)
        carried[j] = reflected
        c2 += gap * gap
        projection += gap * reflected
    factor2 = 2.0 / c2 if c2 > 0.0 and c1 > 0.0 else 0.0
    for j in range(3):
        v = position[j] - node_position[j]
        gap = tangent[j] - (node_tangent[j] - factor * vt * v)
        carried[j] -= factor2 * projection * gap
    unit_perpendicular(carried, tangent, normal)
    rotate_in_place(normal, tangent, fraction * steps[k, STEP_TWIST])
    if mode != 0 and steps[k, STEP_EXACT] != 0.0:
        if mode == 1:  # Frenet: the curvature's direction, on the carried normal's side
            size = math.sqrt(curvature[0] ** 2 + curvature[1] ** 2 + curvature[2] ** 2)
            use = size > threshold
            if use:
                unit_perpendicular(curvature, tangent, candidate)
                side = candidate[0] * normal[0] + candidate[1] * normal[1]
                side += candidate[2] * normal[2]
                if side < 0.0:
                    for j in range(3):
                        candidate[j] = -candidate[j]
        else:  # up vector, unless the tangent is parallel to it
            x = tangent[1] * up[2] - tangent[2] * up[1]
            y = tangent[2] * up[0] - tangent[0] * up[2]
            z = tangent[0] * up[1] - tangent[1] * up[0]
            use = math.sqrt(x * x + y * y + z * z) > _PARALLEL
            if use:
                unit_perpendicular(up, tangent, candidate)
        if use:
            for j in range(3):
                normal[j] = candidate[j]
