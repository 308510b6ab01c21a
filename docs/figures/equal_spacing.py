"""The same loop with points at equal steps of u and at equal distances."""

import matplotlib.pyplot as plt
import numpy as np
from _common import DISTANCE_COLOR, PARAM_COLOR, draw_curve, example_loop

import hermite

loop = example_loop()
table = hermite.ArcLengthTable(loop)
n = 48
by_param = loop(np.arange(n) * loop.n_segments / n)  # equal steps of u
by_distance = table.evenly_spaced(n)  # equal steps of distance (no repeated start on a loop)

figure = plt.figure(figsize=(8.8, 4.3))
top = figure.add_gridspec(2, 2, height_ratios=[1.5, 1.0])
for column, (points, color, title) in enumerate(
    [(by_param, PARAM_COLOR, f"{n} points at equal $u$"),
     (by_distance, DISTANCE_COLOR, f"{n} points at equal distance")]
):  # fmt: skip
    axes = figure.add_subplot(top[0, column])
    draw_curve(axes, loop, knots=False, color="0.75", lw=3)
    axes.plot(*points.T, "o", color=color, ms=4)
    axes.set_title(title)
    axes.set_xticks([])
    axes.set_yticks([])

gaps = figure.add_subplot(top[1, :])
for points, color, label in [(by_param, PARAM_COLOR, "equal $u$"),
                             (by_distance, DISTANCE_COLOR, "equal distance")]:  # fmt: skip
    step = np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1)
    gaps.plot(np.arange(n), step, "o-", color=color, ms=3, label=label)
gaps.set_xlabel("point index")
gaps.set_ylabel("gap to the next point")
gaps.set_ylim(0.0, None)
gaps.legend(fontsize=8, loc="upper left")
