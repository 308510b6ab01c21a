"""Speed |P'(u)| against u: the example curve, centripetal and uniform."""

import matplotlib.pyplot as plt
import numpy as np
from _common import PARAM_COLOR, WAYPOINTS

import hermite

figure, axes = plt.subplots(figsize=(7.0, 3.2))
for alpha, style, name in [(0.5, "-", "centripetal, alpha=0.5 (default)"),
                           (0.0, "--", "uniform, alpha=0")]:  # fmt: skip
    spline = hermite.catmull_rom(WAYPOINTS, alpha=alpha)
    u = np.linspace(0.0, spline.n_segments, 1001)
    speed = np.linalg.norm(spline(u, nu=1), axis=-1)
    axes.plot(u, speed, style, color=PARAM_COLOR, lw=2 if alpha else 1.2, label=name)
for knot in range(spline.n_segments + 1):
    axes.axvline(knot, color="0.6", lw=0.8, ls=":")
axes.set_xlabel("parameter $u$ (knots dotted)")
axes.set_ylabel(r"speed $|P'(u)|$")
axes.set_ylim(0.0, None)
axes.set_title("distance covered per unit of $u$")
axes.legend(fontsize=8, loc="lower right")
