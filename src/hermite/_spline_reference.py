"""Plain NumPy reference for the spline evaluation kernel in :mod:`hermite._spline_kernels`.

Same interface and results as the jitted kernel; the tests run both on the same inputs.
"""

from __future__ import annotations

import numpy as np

from hermite._quadrature import FALLING
from hermite._validation import FloatArray

__all__ = ["locate_segments", "spline_evaluate"]


def locate_segments(
    u: FloatArray, n_segments: int, periodic: bool
) -> tuple[np.ndarray[tuple[int], np.dtype[np.intp]], FloatArray]:
    """Segment index and local parameter for each global parameter ``u``.

    Segment ``i`` covers ``[i, i + 1)``; the last one is closed. Values outside
    ``[0, n_segments]`` use the end segments with ``t`` outside [0, 1] (extrapolation), unless
    ``periodic``, in which case ``u`` is first wrapped into ``[0, n_segments)``.
    """
    if periodic:  # fmod is exact, unlike u - n * floor(u / n) for huge u
        u = np.fmod(u, n_segments)
        u = np.where(u < 0.0, u + n_segments, u)
    index = np.clip(np.floor(u), 0, n_segments - 1).astype(np.intp)
    return index, u - index


def spline_evaluate(
    coefficients: FloatArray, end: FloatArray, u: FloatArray, nu: int, periodic: bool
) -> FloatArray:
    """Evaluate the ``nu``-th derivative of a piecewise cubic at the parameters ``u``.

    Parameters
    ----------
    coefficients : ndarray, shape (n_segments, 4, dim)
        Ascending power-basis coefficients of each segment in its local parameter.
    end : ndarray, shape (2, dim)
        The last knot's point and incoming tangent. Where ``t == 1`` (only at the end of the
        last segment) positions and first derivatives are these, exactly: the power-basis sums
        ``c0 + c1 + c2 + c3`` and ``c1 + 2 c2 + 3 c3`` are rounded, so a zero end tangent would
        come out as about 1e-16 instead of 0. (At ``t == 0`` the sums are ``c0`` and ``c1``,
        the knot's point and tangent exactly.)
    u : ndarray, shape (m,)
        Global parameters.
    nu : int
        Derivative order, 0 to 3.
    periodic : bool
        Wrap ``u`` into ``[0, n_segments)`` first.

    Returns
    -------
    ndarray, shape (m, dim)
    """
    index, t = locate_segments(u, coefficients.shape[0], periodic)
    a = coefficients[index]  # (m, 4, dim)
    at_end = (t == 1.0)[:, np.newaxis]
    t = t[:, np.newaxis]
    result = np.zeros((u.shape[0], coefficients.shape[2]))
    for k in range(3 - nu, -1, -1):
        result = result * t + FALLING[nu, k] * a[:, k + nu]
    if nu <= 1:
        result = np.where(at_end, end[nu], result)
    return result
