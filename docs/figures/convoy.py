"""A batch of objects on one loop: one array of distances, one call per frame."""

import matplotlib.pyplot as plt
import numpy as np
from _common import demo_track

import hermite

track = demo_track()
table = hermite.ArcLengthTable(track)
cars = 12
offsets = np.arange(cars) * table.length / cars  # evenly spread round the lap
figure, axes = plt.subplots(figsize=(6.0, 4.4))
road = table.evenly_spaced(n=500)
axes.plot(*road[:, :2].T, color="0.85", lw=6)
for time, alpha in [(0.0, 0.25), (1.0, 0.5), (2.0, 1.0)]:  # three frames, one second apart
    distance = (offsets + 12.0 * time) % table.length  # 12 m/s each
    position = table.sample_by_distance(distance)  # (12, 3) in one call
    heading = table.sample_by_distance(distance, nu=1)
    axes.quiver(*position[:, :2].T, *heading[:, :2].T, color="tab:blue", alpha=alpha,
                angles="xy", scale_units="xy", scale=1 / 5.0, width=0.008)  # fmt: skip
    axes.plot(*position[:, :2].T, "o", color="tab:blue", alpha=alpha, ms=4)
axes.set_aspect("equal")
axes.set_title("12 objects at 12 m/s, at t = 0, 1 and 2 s (top view)")
axes.set_xlabel("x (m)")
axes.set_ylabel("y (m)")
