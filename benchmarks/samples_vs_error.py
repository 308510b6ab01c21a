"""The explainer's samples slider as a benchmark: chord tables of 2..1024 samples per segment and
certified tables on the benchmark curve, measured by ``hermite.accuracy.error_table`` (the
library's ``python -m hermite error``), with ``scipy.integrate.quad`` as an independent check.

Prints, per table, the library's row (length error, maximum distance error
|s(param_at(d)) - d| and maximum position error |P(param_at(d)) - P(u_true(d))| over 10001
evenly spread distances against a certified table at 1e-13, the table's own ``max_error``,
build time and per-query time), and beside it the maximum distance error over random distances
with ``s`` from quad; then the fitted decay order of the chord tables' errors (close to -2).
Saves ``samples_vs_error.png`` beside this file when matplotlib is installed.

Usage: ``python benchmarks/samples_vs_error.py [--queries 400]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import hermite
from _truth import TrueArcLength
from conftest import benchmark_curve
from hermite import accuracy


def quad_distance_error(row, truth, distances) -> float:
    """max |s(param_at(d)) - d| over ``distances``, with ``s`` by quad."""
    if row.samples_per_segment is not None:
        table = hermite.ArcLengthTable(truth.spline, samples_per_segment=row.samples_per_segment)
    else:
        table = hermite.ArcLengthTable(truth.spline, tolerance=row.tolerance)
    params = table.param_at(distances)
    return max(abs(truth.s(u) - d) for u, d in zip(params, distances, strict=True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=400, help="random distances for quad")
    args = parser.parse_args()
    curve = benchmark_curve()
    assert curve == accuracy.load_curve(accuracy.SAMPLE_FILE, alpha=0.0)  # the shipped points
    truth = TrueArcLength(curve)
    distances = np.random.default_rng(3).uniform(0.0, truth.length, args.queries)
    rows = accuracy.error_table(curve, tolerances=(1e-6, 1e-10, 1e-12))
    print(f"curve: {curve!r}, true length {truth.length:.10f} (quad)")
    print(
        "| table | length error | max distance error | max position error | reported max_error "
        f"| build | per query | max distance error, quad, {args.queries} random d |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for row in rows:
        print(
            f"| {row.label} | {row.length_error:.3e} | {row.max_distance_error:.3e} "
            f"| {row.max_position_error:.3e} | {row.max_error:.3e} "
            f"| {row.build_seconds * 1e3:.2f} ms | {row.query_seconds * 1e9:.1f} ns "
            f"| {quad_distance_error(row, truth, distances):.3e} |"
        )
    print(f"decay order of the chord tables' max distance error (8..1024): "
          f"{accuracy.decay_order(rows):.3f}")  # fmt: skip
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot")
        return
    figure, axes = plt.subplots(figsize=(6, 4))
    accuracy.draw_error_table(rows, axes)
    axes.set_title(f"Benchmark curve, length {truth.length:.4f}")
    figure.tight_layout()
    target = Path(__file__).with_name("samples_vs_error.png")
    figure.savefig(target, dpi=120)
    print(f"plot saved to {target}")


if __name__ == "__main__":
    main()
