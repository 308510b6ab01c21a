"""Frames along an S-bend: the textbook Frenet normal flips at the inflection."""

import matplotlib.pyplot as plt
import numpy as np
from _common import set_equal_3d

import hermite

# One cubic S-bend that climbs gently: it bends left, then right. Its curvature vanishes
# once, at the middle (u = 0.5), where the bend changes side.
s_bend = hermite.HermiteSpline(
    [[0.0, 0.0, 0.0], [8.0, 0.0, 1.6]],  # points
    [[8.0, 16.0, 1.6], [8.0, 16.0, 1.6]],  # tangents dP/du at both ends
)
table = hermite.ArcLengthTable(s_bend)
d = np.linspace(0.0, table.length, 57)
position = table.sample_by_distance(d)
tangent = table.sample_by_distance(d, nu=1)
curvature = table.sample_by_distance(d, nu=2)  # d2P/ds2
textbook = curvature / np.linalg.norm(curvature, axis=-1, keepdims=True)  # principal normal
_, frenet, _ = hermite.FrameTable(table, mode="frenet").frames_by_distance(d)
_, minimal, _ = hermite.FrameTable(table).frames_by_distance(d)  # rotation-minimizing

panels = [
    (textbook, "tab:red", "principal normal $\\kappa/|\\kappa|$"),
    (frenet, "tab:purple", 'FrameTable(mode="frenet")'),
    (minimal, "tab:green", "FrameTable(), rotation-minimizing"),
]
curve = table.sample_by_distance(np.linspace(0.0, table.length, 400))
extent = np.concatenate([curve, position + textbook, position + minimal, position - textbook])
figure = plt.figure(figsize=(9.0, 5.0))
grid = figure.add_gridspec(2, 3, height_ratios=[0.9, 1.0])
for i, (normal, color, title) in enumerate(panels):
    axes = figure.add_subplot(grid[0, i], projection="3d")
    axes.plot(*curve.T, color="0.2", lw=1.5)
    for start, end in zip(position, position + normal, strict=True):
        axes.plot(*np.stack([start, end]).T, color=color, lw=1.0)
    set_equal_3d(axes, extent, zoom=1.6)
    axes.view_init(elev=28, azim=-62)
    axes.set_title(title, fontsize=9, color=color)
    axes.set_axis_off()


def angle_about_tangent(normal):
    """Angle (degrees) of each normal about the tangent, from world up made perpendicular."""
    up = np.array([0.0, 0.0, 1.0])
    reference = up - np.sum(up * tangent, axis=-1, keepdims=True) * tangent
    reference /= np.linalg.norm(reference, axis=-1, keepdims=True)
    sine = np.sum(np.cross(reference, normal) * tangent, axis=-1)
    return np.degrees(np.arctan2(sine, np.sum(reference * normal, axis=-1)))


plot = figure.add_subplot(grid[1, :])
for normal, color, title in panels:
    plot.plot(d, angle_about_tangent(normal), "o-", color=color, ms=2.5, lw=1.2, label=title)
plot.set_xlabel("distance $s$ along the bend")
plot.set_ylabel("normal's angle from up (deg)")
plot.set_yticks([-180, -90, 0, 90, 180])
plot.legend(fontsize=8, loc="lower left")
figure.subplots_adjust(left=0.08, right=0.98, bottom=0.08, top=0.95, hspace=0.0, wspace=0.02)
