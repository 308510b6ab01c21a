"""The car's orientation quaternion (w, x, y, z) over one lap of the demo track."""

import matplotlib.pyplot as plt
import numpy as np
from _common import demo_track

import hermite
from hermite import quaternion

table = hermite.ArcLengthTable(demo_track())
d = np.linspace(0.0, table.length, 1200)
q = hermite.orientation_by_distance(table, d)  # (1200, 4), scalar-first, canonical sign (w >= 0)

# The same rotations with the sign chosen continuous from one sample to the next.
smooth = q.copy()
for i in range(1, len(smooth)):
    if np.dot(smooth[i], smooth[i - 1]) < 0.0:
        smooth[i] = -smooth[i]
heading = quaternion.rotate(q, [1.0, 0.0, 0.0])  # the body's forward axis in the world

figure, (left, right) = plt.subplots(1, 2, figsize=(9.0, 3.4), sharey=True)
for j, name in enumerate("wxyz"):
    left.plot(d, q[:, j], lw=1.5, label=name)
    right.plot(d, smooth[:, j], lw=1.5, label=name)
left.set_title("orientation_by_distance: canonical sign, $w \\geq 0$")
right.set_title("sign flipped where needed: continuous")
for axes in (left, right):
    axes.set_xlabel("distance along the track (m)")
left.legend(fontsize=8, ncols=4, loc="lower left")
assert np.allclose(quaternion.rotate(smooth, [1.0, 0.0, 0.0]), heading)
