"""Certified tables: requested tolerance, reported max_error and measured error."""

import matplotlib.pyplot as plt
import numpy as np

import hermite

points = np.random.default_rng(12345).uniform(0.0, 10.0, (50, 3))
curve = hermite.catmull_rom(points, alpha=0.0, end="extrapolate")
reference = hermite.ArcLengthTable(curve, tolerance=1e-14)
d = np.linspace(0.0, reference.length, 20001)

tolerances = 10.0 ** -np.arange(2, 12)
measured, reported, intervals = [], [], []
for tolerance in tolerances:
    table = hermite.ArcLengthTable(curve, tolerance=tolerance)
    measured.append(np.max(np.abs(reference.distance_at(table.param_at(d)) - d)))
    reported.append(table.max_error)
    intervals.append(table.n_intervals)

figure, (left, right) = plt.subplots(1, 2, figsize=(8.6, 3.6))
left.loglog(tolerances, tolerances * reference.length, "-", color="0.4",
            label="guarantee: tolerance $\\times$ length")  # fmt: skip
left.loglog(tolerances, reported, "x--", label="reported max_error")
left.loglog(tolerances, measured, "o-", label="measured max distance error")
left.invert_xaxis()
left.set_xlabel("tolerance")
left.set_ylabel("distance error")
left.set_title("the build keeps max_error under the guarantee")
left.legend(fontsize=8)

right.semilogx(tolerances, intervals, "o-", color="tab:purple")
right.invert_xaxis()
right.set_xlabel("tolerance")
right.set_ylabel("table intervals (n_intervals)")
right.set_title(f"table size ({curve.n_segments} segments)")
