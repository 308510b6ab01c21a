"""Parameter convention: segment i of a spline covers u in [i, i + 1)."""

import matplotlib.pyplot as plt
import numpy as np
from _common import WAYPOINTS

import hermite

spline = hermite.catmull_rom(WAYPOINTS)
figure, axes = plt.subplots(figsize=(7.0, 3.0))
colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
for i in range(spline.n_segments):
    u = np.linspace(i, i + 1, 60)
    label = f"segment {i}: [{i}, {i + 1})"
    axes.plot(*spline(u).T, color=colors[i % len(colors)], lw=3, label=label)
for i, knot in enumerate(spline.points):
    axes.plot(*knot, "o", color="black", ms=4)
    axes.annotate(f"$u={i}$", knot, textcoords="offset points", xytext=(5, -12), fontsize=8)
half = spline(np.arange(spline.n_segments) + 0.5)
axes.plot(*half.T, "x", color="black", ms=6, label="$u = i + 0.5$")
axes.set_aspect("equal")
axes.margins(0.08)
axes.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
axes.set_title(f"{len(spline.points)} points, open: n_segments = {spline.n_segments}")
