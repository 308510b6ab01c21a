"""Plain NumPy reference for :mod:`hermite._frames_kernels`: the same recurrence, same interface."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numpy.polynomial import chebyshev

from hermite._validation import FloatArray

__all__ = [
    "FRENET",
    "PARALLEL",
    "ROTATION_MINIMIZING",
    "UP_VECTOR",
    "double_reflection",
    "matrix_quaternions",
    "perpendicular",
    "propagate_normals",
    "query_frames",
    "query_rmf",
    "rotate_about",
]


def double_reflection(
    x0: FloatArray, t0: FloatArray, r0: FloatArray, x1: FloatArray, t1: FloatArray
) -> FloatArray:
    """Carry the normal ``r0`` at ``(x0, t0)`` to the point ``x1`` with unit tangent ``t1``.

    Wang, Juttler, Zheng and Liu (2008): reflect in the plane bisecting ``x0 x1``, then in the
    plane that takes the reflected tangent onto ``t1``. All arguments have shape ``(..., 3)``;
    a zero-length step or an exact tangent match skips the corresponding reflection.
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
    factor2 = np.where(c2 > 0.0, 2.0 / safe2, 0.0)
    result: FloatArray = r_left - factor2 * np.sum(v2 * r_left, axis=-1, keepdims=True) * v2
    return result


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


EPS = float(np.finfo(np.float64).eps)
# Rotation-minimizing pieces: the helper h keeps |h . T| at or below RMF_HELPER_LIMIT on its
# piece; pieces halve at most RMF_MAX_DEPTH times per segment; a piece whose Chebyshev tail is
# within RMF_NOISE eps of its largest rate is at the rounding floor (halving will not help).
RMF_HELPER_LIMIT = 0.9
RMF_MAX_DEPTH = 30
RMF_NOISE = 32.0

# Frame modes as the query kernels number them.
ROTATION_MINIMIZING, FRENET, UP_VECTOR = 0, 1, 2
PARALLEL = 1e-9  # |T x up| below this counts as parallel


def perpendicular(vector: FloatArray, tangent: FloatArray) -> FloatArray:
    """``vector`` made perpendicular to unit ``tangent`` and unit, rows of shape (..., 3)."""
    rest = vector - np.sum(vector * tangent, axis=-1, keepdims=True) * tangent
    # twice: when vector is nearly along the tangent, one pass leaves an error of
    # eps / |rest| along it; the second removes that
    rest = rest - np.sum(rest * tangent, axis=-1, keepdims=True) * tangent
    norm = np.sqrt(np.sum(rest * rest, axis=-1, keepdims=True))
    result: FloatArray = rest / np.where(norm > 0.0, norm, 1.0)
    return result


def _cross_rows(a: FloatArray, b: FloatArray) -> FloatArray:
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
    result: FloatArray = np.cos(turn) * normal + np.sin(turn) * _cross_rows(tangent, normal)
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


def query_frames(
    nodes: FloatArray,
    node_positions: FloatArray,
    node_tangents: FloatArray,
    node_normals: FloatArray,
    twist: FloatArray,
    exact: npt.NDArray[np.bool_],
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

    ``positions``, ``tangents`` and (for Frenet frames) ``curvatures`` (m, 3) are the curve's at
    ``d``; ``angles`` (m,) the roll plus the share of the holonomy there. From the node before
    each distance: one double-reflection step to the exact tangent, the step's twist in
    proportion, the mode's own normal where its rule holds (``exact``), then the angles.
    ``frames[q]`` gets rows T, N, B; ``quaternions[q]`` the rotation taking the body's axes
    (the columns of ``body``: forward, up, side) onto them.
    """
    left = np.clip(np.searchsorted(nodes, d, side="right") - 1, 0, nodes.size - 2)
    fraction = (d - nodes[left]) / (nodes[left + 1] - nodes[left])  # nodes increase
    carried = double_reflection(
        node_positions[left], node_tangents[left], node_normals[left], positions, tangents
    )
    normals = rotate_about(perpendicular(carried, tangents), tangents, fraction * twist[left])
    if mode != ROTATION_MINIMIZING:
        if mode == FRENET:
            candidates = perpendicular(curvatures, tangents)
            valid = np.sqrt(np.sum(curvatures * curvatures, axis=-1)) > threshold
            flip = np.sum(candidates * normals, axis=-1) < 0.0  # on the carried normal's side
            candidates = np.where(flip[:, np.newaxis], -candidates, candidates)
        else:
            upward = np.broadcast_to(up, tangents.shape)
            candidates = perpendicular(upward, tangents)
            across = _cross_rows(tangents, upward)
            valid = np.sqrt(np.sum(across * across, axis=-1)) > PARALLEL
        normals = np.where((valid & exact[left])[:, np.newaxis], candidates, normals)
    normals = rotate_about(normals, tangents, angles)
    binormals = _cross_rows(tangents, normals)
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
    s = _cross_rows(tangents, r)
    normals = np.cos(phi)[:, np.newaxis] * r + np.sin(phi)[:, np.newaxis] * s
    normals = rotate_about(normals, tangents, angles)
    frames[:] = np.stack([tangents, normals, _cross_rows(tangents, normals)], axis=1)
    quaternions[:] = matrix_quaternions(np.swapaxes(frames, 1, 2) @ body.T)
