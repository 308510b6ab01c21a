"""Small numba helpers shared by the kernels of several layers (work stacks, growing arrays).

Each is a kernel of its own; the ones that take arrays and sit in hot loops are inlined.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hermite._jit import kernel
from hermite._quadrature import CHEB_FROM_VALUES
from hermite._validation import FloatArray

__all__ = [
    "chebyshev_tail",
    "grow",
    "grow_rows",
    "last_row_at_or_before",
    "push_halves",
    "speed",
]


@kernel(nogil=True, inline="always")
def speed(coefficients: FloatArray, segment: int, t: float) -> float:
    """|P'(t)| on one segment, by Horner on the derivative."""
    total = 0.0
    for j in range(coefficients.shape[2]):
        d = (3.0 * coefficients[segment, 3, j] * t + 2.0 * coefficients[segment, 2, j]) * t
        d += coefficients[segment, 1, j]
        total += d * d
    return math.sqrt(total)


@kernel(nogil=True)
def push_halves(
    stack_a: FloatArray,
    stack_b: FloatArray,
    stack_depth: npt.NDArray[np.int64],
    top: int,
    a: float,
    b: float,
    depth: int,
) -> int:
    """Push the right half, then the left, so intervals are accepted left to right."""
    middle = 0.5 * (a + b)
    top += 1
    stack_a[top], stack_b[top], stack_depth[top] = middle, b, depth + 1
    top += 1
    stack_a[top], stack_b[top], stack_depth[top] = a, middle, depth + 1
    return top


@kernel(nogil=True)
def grow(array: FloatArray, size: int) -> FloatArray:
    bigger = np.empty(size)
    bigger[: array.shape[0]] = array
    return bigger


@kernel(nogil=True)
def grow_rows(array: FloatArray, rows: int) -> FloatArray:
    bigger = np.zeros((rows, array.shape[1]))
    bigger[: array.shape[0]] = array
    return bigger


@kernel(nogil=True, inline="always")
def chebyshev_tail(values: FloatArray) -> float:
    """``|a15| + |a16|``: the last two Chebyshev coefficients of the degree-16 interpolant.

    ``values`` are at the Clenshaw-Curtis nodes; the tail bounds the interpolant's error.
    """
    n = values.shape[0]
    tail = 0.0
    for row in range(n - 2, n):
        term = 0.0
        for k in range(n):
            term += CHEB_FROM_VALUES[row, k] * values[k]
        tail += abs(term)
    return tail


@kernel(nogil=True, inline="always")
def last_row_at_or_before(rows: FloatArray, column: int, x: float, last: int) -> int:
    """The last ``k`` in ``[0, last]`` with ``rows[k, column] <= x`` (0 if none): binary search.

    ``rows[:, column]`` must be non-decreasing.
    """
    low, high = 0, last
    while low < high:
        middle = (low + high + 1) // 2
        if rows[middle, column] <= x:
            low = middle
        else:
            high = middle - 1
    return low
