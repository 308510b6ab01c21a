"""The same six points keyed three ways: uniform, chordal and by time stamps, all over 6 s.

The dots are where each path is every 0.25 s: the route is the same shape, the motion is not.
The points and times are the ones of the guide "Curves keyed by time".
"""

import matplotlib.pyplot as plt
import numpy as np
from _common import CURVE_COLOR, KNOT_COLOR, PARAM_COLOR, WAYPOINTS

import hermite

DURATION = 6.0
TIMES = [0.0, 1.0, 2.0, 3.5, 5.0, 6.0]  # the animator's keys, in seconds


def scaled(spacing: str) -> np.ndarray:
    """Knots spaced ``spacing`` by the points, stretched to run from 0 to DURATION."""
    knots = hermite.catmull_rom(WAYPOINTS, knots=spacing).knots
    return DURATION * knots / knots[-1]


ways = [
    ("uniform knots", scaled("uniform")),
    ("chordal knots", scaled("chordal")),
    ("keyed by time stamps", np.array(TIMES)),
]
steps = np.linspace(0.0, DURATION, 25)  # every 0.25 s
figure, axes = plt.subplots(3, 1, figsize=(6.4, 8.2), sharex=True)
for ax, (name, knots) in zip(axes, ways, strict=True):
    path = hermite.keyframes(knots, WAYPOINTS)
    dense = path(np.linspace(0.0, DURATION, 1201))
    ax.plot(*dense.T, color=CURVE_COLOR, lw=1.4, zorder=1)
    ax.plot(*path(steps).T, "o", color=PARAM_COLOR, ms=3.5, zorder=2)
    ax.plot(*WAYPOINTS.T, "s", mfc="none", color=KNOT_COLOR, ms=7, zorder=3)
    for point, time in zip(WAYPOINTS, knots, strict=True):
        ax.annotate(f"{time:.2f} s", point, textcoords="offset points", xytext=(5, -11),
                    fontsize=7)  # fmt: skip
    ax.set_title(f"{name}: a dot every 0.25 s", fontsize=9)
    ax.set_aspect("equal")
    ax.set_ylim(-0.8, 4.4)
axes[-1].set_xlim(-0.6, 10.0)
