"""Numba kernel for frame propagation; :mod:`hermite._frames_reference` is its NumPy twin."""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from hermite._jit import kernel, readonly_array
from hermite._validation import FloatArray

__all__ = ["propagate_normals"]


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
            factor2 = 2.0 / c2 if c2 > 0.0 else 0.0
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
