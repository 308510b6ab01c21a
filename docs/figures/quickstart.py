"""The quick start's closed path, with unit tangents at equal distances."""

import matplotlib.pyplot as plt
import numpy as np

import hermite

path = hermite.catmull_rom([[0, 0], [4, 1], [5, 5], [1, 6]], alpha=0.5, closed=True)
table = hermite.ArcLengthTable(path)
d = np.linspace(0, table.length, 24, endpoint=False)  # 24 equal distances round the loop
points = table.sample_by_distance(d)  # (24, 2)
tangents = table.sample_by_distance(d, nu=1)  # unit tangents, (24, 2)

figure, axes = plt.subplots(figsize=(4.8, 4.2))
u = np.linspace(0, path.n_segments, 400)
axes.plot(*path(u).T, color="0.8", lw=4)
axes.plot(*path.points.T, "s", color="black", ms=5, label="points")
axes.quiver(
    *points.T,
    *tangents.T,
    angles="xy",
    scale_units="xy",
    scale=1 / 0.7,
    width=0.009,
    color="tab:blue",
    label="unit tangents at equal distances",
)
axes.set_aspect("equal")
axes.legend(fontsize=8, loc="lower right")
