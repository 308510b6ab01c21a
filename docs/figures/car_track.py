"""A car driving round the closed 3D demo track, oriented by rotation-minimizing frames."""

import matplotlib.pyplot as plt
import numpy as np
from _common import demo_track, draw_car, set_equal_3d

import hermite

track = demo_track()  # a closed centripetal Catmull-Rom loop through 10 points, z up
table = hermite.ArcLengthTable(track)
frames = hermite.FrameTable(table)  # rotation-minimizing; body +X forward, +Z up

lap = np.linspace(0.0, table.length, 600)
road = table.sample_by_distance(lap)
d = np.linspace(0.0, table.length, 90, endpoint=False)
_, up, _ = frames.frames_by_distance(d)
position = table.sample_by_distance(d)

figure = plt.figure(figsize=(8.0, 5.6))
axes = figure.add_subplot(projection="3d")
axes.plot(*road.T, color="0.3", lw=1.2)
for start, end in zip(position, position + 3.0 * up, strict=True):
    axes.plot(*np.stack([start, end]).T, color="tab:green", lw=0.7)
for distance in np.linspace(0.0, table.length, 7, endpoint=False):
    where, orientation = frames.transform_by_distance(distance)  # (3,), (4,) scalar-first
    draw_car(axes, where, orientation)
set_equal_3d(axes, np.concatenate([road, position + 3.0 * up]), zoom=1.15)
axes.view_init(elev=35, azim=-115)
axes.set_xlabel("x (m)")
axes.set_ylabel("y (m)")
axes.set_zlabel("z (m)")
axes.set_title(
    f"length {table.length:.1f} m; up axis (green) every {table.length / d.size:.1f} m; "
    f"holonomy {np.degrees(frames.holonomy):.1f} deg spread over the lap",
    fontsize=8,
)
figure.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.95)
