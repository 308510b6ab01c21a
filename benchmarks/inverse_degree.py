"""The certified table's trade-off between its inverse's degree and its number of intervals.

hermite's certified tables invert the arc length on each interval with a Chebyshev series of
degree 16. Issue 14 asks how the degree trades against the intervals (memory, and the query's
work: Clenshaw takes ``degree`` steps). This builds the benchmark curve's table with the NumPy
reference build (``hermite._arclength_reference.build_certified``, the kernel's algorithm with
its certificate: inversion checked at every node and halfway between, quadrature bounded by the
series' tail) on Chebyshev tables of other degrees, and prints per segment the intervals, the
bytes a table of that degree would hold (laid out as today: two nodes, one bucket and
``degree + 1`` coefficients an interval, plus the spline's coefficients and the per-segment
arrays) and the Clenshaw steps a query takes, with the built table's worst inversion error.

The reference is patched for the run only (its module constants); hermite itself stays at 16.

Usage: ``python benchmarks/inverse_degree.py [--tolerance 1e-10] [--degrees 8 12 16 24 32]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

from conftest import benchmark_curve
from hermite import _arclength_reference as reference
from hermite._quadrature import chebyshev_tables

_CONSTANTS = ("CC_NODES", "CC_CUMULATIVE", "CHEB_FROM_VALUES", "INTEGRAL_FROM_VALUES", "_DEGREE")


def build(coefficients: np.ndarray, tolerance: float, degree: int) -> tuple:
    """The reference's certified build on degree-``degree`` Chebyshev tables."""
    saved = {name: getattr(reference, name) for name in _CONSTANTS}
    nodes, cumulative, from_values, integral = chebyshev_tables(degree)
    patched = dict(zip(_CONSTANTS, (nodes, cumulative, from_values, integral, degree), strict=True))
    try:
        for name, value in patched.items():
            setattr(reference, name, value)
        return reference.build_certified(coefficients, tolerance)
    finally:
        for name, value in saved.items():
            setattr(reference, name, value)


def rows(tolerance: float, degrees: list[int]) -> list[str]:
    spline = benchmark_curve()
    coefficients = np.ascontiguousarray(spline.coefficients)
    n, dim = spline.n_segments, spline.dim
    lines = [
        f"benchmark curve, {n} segments, tolerance {tolerance:g} (length relative)",
        "",
        "| degree | intervals/segment | bytes/segment | Clenshaw steps a query "
        "| worst inversion error / (tolerance x length) |",
        "|---:|---:|---:|---:|---:|",
    ]
    budget = tolerance * float(np.sum(reference.rough_lengths(coefficients)))
    for degree in degrees:
        _, _, inverse, stats = build(coefficients, tolerance, degree)
        m = inverse.shape[0]
        floats = 16 + n * 4 * dim + 3 * (m + 1) + m * (degree + 1) + (n + 1) + 4 * n
        lines.append(
            f"| {degree} | {m / n:.2f} | {8 * floats / n:.0f} | {degree} "
            f"| {stats[:, 0].max() / budget:.2g} |"
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, default=1e-10)
    parser.add_argument("--degrees", type=int, nargs="+", default=[8, 12, 16, 24, 32])
    arguments = parser.parse_args()
    print("\n".join(rows(arguments.tolerance, arguments.degrees)))


if __name__ == "__main__":
    main()
