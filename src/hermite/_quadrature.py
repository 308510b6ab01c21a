"""Shared numeric constants: Chebyshev (Clenshaw-Curtis) tables, derivative factors, thresholds.

Used alike by the arc-length and frame kernels and by their NumPy references, so that a
reference never has to be imported by production code for a constant.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev, legendre

from hermite._validation import FloatArray

__all__ = [
    "CC_CUMULATIVE",
    "CC_NODES",
    "CHEB_FROM_VALUES",
    "EPS",
    "FALLING",
    "GL_NODES",
    "GL_WEIGHTS",
    "INTEGRAL_FROM_VALUES",
    "INVERSE_ORDER",
    "MAX_DEPTH",
    "ROUGH_CHORDS",
    "ZERO_SPEED",
    "chebyshev_tables",
]

EPS = float(np.finfo(np.float64).eps)
_DEGREE = 16


def chebyshev_tables(
    degree: int = _DEGREE,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Chebyshev points of [-1, 1] and the linear maps that use values at them.

    Degree 16 in hermite; others for the measurements of ``benchmarks/inverse_degree.py``.
    Returns the points (ascending) and the maps from values there to the cumulative integrals
    at the points, to the Chebyshev coefficients, and to the Chebyshev coefficients of the
    integral from -1.
    """
    nodes = -np.cos(np.pi * np.arange(degree + 1) / degree)
    from_values = np.linalg.inv(chebyshev.chebvander(nodes, degree))
    integral = np.empty((degree + 2, degree + 1))
    for j in range(degree + 1):
        unit = np.zeros(degree + 1)
        unit[j] = 1.0
        integral[:, j] = chebyshev.chebint(unit, lbnd=-1.0)
    integral_from_values = integral @ from_values
    cumulative = chebyshev.chebvander(nodes, degree + 1) @ integral_from_values
    return (
        nodes,
        np.ascontiguousarray(cumulative),
        np.ascontiguousarray(from_values),
        np.ascontiguousarray(integral_from_values),
    )


# CC_CUMULATIVE[k] integrates the degree-16 interpolant from -1 to node k (its last row is the
# Clenshaw-Curtis rule); CHEB_FROM_VALUES gives the interpolant's Chebyshev coefficients and
# INTEGRAL_FROM_VALUES those of its integral from -1.
CC_NODES, CC_CUMULATIVE, CHEB_FROM_VALUES, INTEGRAL_FROM_VALUES = chebyshev_tables()
GL_NODES, GL_WEIGHTS = legendre.leggauss(10)
INVERSE_ORDER = _DEGREE + 1  # Chebyshev coefficients of a certified interval's inverse
ROUGH_CHORDS = 16  # chords per segment for the rough length behind its error budget
MAX_DEPTH = 52  # intervals down to 2**-52 of a segment: below that t has no more digits
# A derivative is zero to rounding where every component is within this multiple of
# |c0| + |c1| + |c2| + |c3| of its segment: the rounding of the power-basis coefficients
# (c2 = 3 (P1 - P0) - 2 T0 - T1, ...) and of their Horner sums, a few eps of that each.
ZERO_SPEED = 64.0 * EPS

# FALLING[nu, k] = (k + nu)! / k!: the factor the coefficient of t^(k + nu) gains in the
# nu-th derivative, where it becomes the coefficient of t^k.
FALLING = np.array(
    [[1.0, 1.0, 1.0, 1.0], [1.0, 2.0, 3.0, 0.0], [2.0, 6.0, 0.0, 0.0], [6.0, 0.0, 0.0, 0.0]]
)
