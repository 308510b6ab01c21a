"""Chord tables against a certified table: measured error, reported max_error, and k**-2."""

import matplotlib.pyplot as plt
import numpy as np

import hermite

# The benchmark curve of benchmarks/RESULTS.md: uniform Catmull-Rom through 50 random points.
points = np.random.default_rng(12345).uniform(0.0, 10.0, (50, 3))
curve = hermite.catmull_rom(points, alpha=0.0, end="extrapolate")
certified = hermite.ArcLengthTable(curve, tolerance=1e-12)  # the reference
d = np.linspace(0.0, certified.length, 20001)

ks = 2 ** np.arange(1, 11)  # 2 .. 1024 samples per segment
measured, reported = [], []
for k in ks:
    chord = hermite.ArcLengthTable(curve, samples_per_segment=int(k))
    measured.append(np.max(np.abs(certified.distance_at(chord.param_at(d)) - d)))
    reported.append(chord.max_error)
measured, reported = np.array(measured), np.array(reported)
slope = np.polyfit(np.log(ks[2:]), np.log(measured[2:]), 1)[0]

default = hermite.ArcLengthTable(curve)  # certified, tolerance 1e-10
default_error = np.max(np.abs(certified.distance_at(default.param_at(d)) - d))

figure, axes = plt.subplots(figsize=(6.6, 4.2))
axes.loglog(ks, measured, "o-", label="chord table: measured max distance error")
axes.loglog(ks, reported, "x--", label="chord table: its own max_error")
axes.loglog(ks, measured[0] * (ks / ks[0]) ** -2.0, ":", color="0.4", label="slope $k^{-2}$")
axes.axhline(default_error, color="tab:green", lw=1)
axes.axhline(default.max_error, color="tab:green", lw=1, ls="--")
axes.annotate(
    "default certified table (tolerance 1e-10):\nmeasured (solid), max_error (dashed)",
    (2.2, default.max_error * 3),
    color="tab:green",
    fontsize=8,
)
axes.set_xlabel("samples per segment $k$")
axes.set_ylabel("max $|s(\\mathrm{param\\_at}(d)) - d|$")
axes.set_title(f"49 segments, length {certified.length:.2f}: fitted slope {slope:.2f}")
# upper right: the curves fall away from it, and the note on the green lines is at lower left
axes.legend(fontsize=8, loc="upper right")
axes.set_ylim(1e-10, 30)
