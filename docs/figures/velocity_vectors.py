"""Velocity vectors P'(u) along the example curve, at equal steps of u."""

import matplotlib.pyplot as plt
import numpy as np
from _common import PARAM_COLOR, draw_curve, example_curve

spline = example_curve()
u = np.linspace(0.0, spline.n_segments, 4 * spline.n_segments + 1)
position = spline(u)  # (21, 2)
velocity = spline(u, nu=1)  # dP/du, (21, 2)

figure, axes = plt.subplots(figsize=(7.0, 3.4))
draw_curve(axes, spline)
axes.quiver(
    *position.T, *velocity.T, angles="xy", scale_units="xy", scale=3.0, width=0.0035,
    color=PARAM_COLOR, zorder=2,
)  # fmt: skip
axes.plot(*position.T, ".", color=PARAM_COLOR, zorder=4)
axes.set_title(r"$P'(u)$ every $\Delta u = 1/4$ (arrows drawn at a third of their length)")
axes.set_xlim(-0.5, 10.4)
axes.set_ylim(-0.3, 4.2)
