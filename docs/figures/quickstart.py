"""The quick start's closed path: points at equal u and at equal distance."""

import matplotlib.pyplot as plt
import numpy as np

import hermite

path = hermite.catmull_rom([[0, 0], [4, 1], [5, 5], [1, 6]], alpha=0.5, closed=True)
u = np.linspace(0, path.n_segments, 400)
table = hermite.ArcLengthTable(path)
d = np.linspace(0, table.length, 24, endpoint=False)

figure, axes = plt.subplots(figsize=(4.8, 4.2))
axes.plot(*path(u).T, color="0.8", lw=4)
axes.plot(*path.points.T, "s", color="black", ms=5, label="points")
axes.quiver(*table.sample_by_distance(d).T, *table.sample_by_distance(d, nu=1).T,
            angles="xy", scale_units="xy", scale=1 / 0.7, width=0.009,
            color="tab:blue", label="unit tangents at equal distances")  # fmt: skip
axes.set_aspect("equal")
axes.legend(fontsize=8, loc="lower right")
