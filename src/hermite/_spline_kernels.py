"""Numba kernels for spline evaluation; :mod:`hermite._spline_reference` is their NumPy twin.

Kernels take contiguous float64 arrays that the public layer has already validated, are compiled
for explicit signatures with an on-disk cache where one is writable (:func:`hermite._jit.kernel`),
and use no ``fastmath`` (it would break NaN checks).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hermite._jit import kernel, readonly_array
from hermite._quadrature import FALLING

__all__ = ["locate_segment", "spline_evaluate"]

_FALLING = np.ascontiguousarray(FALLING)


@kernel(nb.types.Tuple((nb.int64, nb.float64))(nb.float64, nb.int64, nb.boolean))
def locate_segment(u: float, n_segments: int, periodic: bool) -> tuple[int, float]:
    """Segment index and local parameter of one global parameter (see the reference)."""
    if periodic:  # float % is exact (fmod), so even u = 1e300 lands on the right point;
        u = u % n_segments  # -tiny % n rounds to n: the loop's end, which is its start
    if u < 1.0:  # compare before converting: floor of a huge u overflows int64
        index = 0
    elif u >= n_segments - 1:
        index = n_segments - 1
    else:
        index = int(u)
    return index, u - index


@kernel(
    nb.float64[:, ::1](
        readonly_array(3), readonly_array(2), readonly_array(1), nb.int64, nb.boolean
    ),
)
def spline_evaluate(
    coefficients: np.ndarray, end: np.ndarray, u: np.ndarray, nu: int, periodic: bool
) -> np.ndarray:
    """Evaluate the ``nu``-th derivative of a piecewise cubic at ``u`` (see the reference)."""
    n_segments = coefficients.shape[0]
    dim = coefficients.shape[2]
    result = np.empty((u.shape[0], dim))
    for q in range(u.shape[0]):
        index, t = locate_segment(u[q], n_segments, periodic)
        if t == 1.0 and nu <= 1:  # the last knot: its own point and tangent, not a rounded sum
            for j in range(dim):
                result[q, j] = end[nu, j]
            continue
        for j in range(dim):
            value = 0.0
            for k in range(3 - nu, -1, -1):
                value = value * t + _FALLING[nu, k] * coefficients[index, k + nu, j]
            result[q, j] = value
    return result
