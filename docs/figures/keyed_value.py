"""A keyframed 1-D value against time, next to scipy's CubicHermiteSpline of the same keys.

Top: the value (a lamp's brightness) from ``hermite.keyframes``, which holds the end keys
outside them, and scipy's ``CubicHermiteSpline`` through the same keys with the same slopes,
which extrapolates. Bottom: their rates of change between the keys. The titles give the
largest differences.
The keys are the ones of the guide "Curves keyed by time".
"""

import matplotlib.pyplot as plt
import numpy as np
from _common import DISTANCE_COLOR, KNOT_COLOR, PARAM_COLOR
from scipy.interpolate import CubicHermiteSpline

import hermite

times = np.array([0.0, 0.5, 2.0, 3.0, 4.5])
brightness = np.array([0.0, 1.0, 0.2, 0.9, 0.5])
lamp = hermite.keyframes(times, brightness[:, np.newaxis])
slopes = lamp(times, nu=1)[:, 0]
reference = CubicHermiteSpline(times, brightness, slopes)

t = np.linspace(-1.0, 5.5, 1301)
inside = np.linspace(times[0], times[-1], 2001)
value_gap = np.abs(lamp(inside)[:, 0] - reference(inside)).max()
velocity_gap = np.abs(lamp(inside, nu=1)[:, 0] - reference(inside, 1)).max()

figure, (top, bottom) = plt.subplots(
    2, 1, figsize=(7.0, 5.0), sharex=True, gridspec_kw={"height_ratios": [2.0, 1.2]}
)
for ax in (top, bottom):
    ax.axvspan(t[0], times[0], color="0.93", lw=0)
    ax.axvspan(times[-1], t[-1], color="0.93", lw=0)
top.plot(t, reference(t), "--", color=DISTANCE_COLOR, lw=1.4,
         label="scipy CubicHermiteSpline (extrapolates)")  # fmt: skip
top.plot(t, lamp(t)[:, 0], color=PARAM_COLOR, lw=2.0, zorder=2,
         label='hermite.keyframes (holds: out_of_range="clamp")')  # fmt: skip
top.plot(times, brightness, "o", color=KNOT_COLOR, ms=5, zorder=3, label="keys")
top.set_ylim(-0.6, 1.5)
top.set_ylabel("brightness")
top.legend(fontsize=7, loc="upper right")
top.set_title(f"same keys, same slopes: largest difference between the keys {value_gap:.0e}",
              fontsize=9)  # fmt: skip
bottom.plot(inside, reference(inside, 1), "--", color=DISTANCE_COLOR, lw=1.4)
bottom.plot(inside, lamp(inside, nu=1)[:, 0], color=PARAM_COLOR, lw=2.0, zorder=2)
bottom.plot(times, slopes, "o", color=KNOT_COLOR, ms=4, zorder=3)
bottom.set_xlabel("time t (s); shaded: before the first key and after the last")
bottom.set_ylabel("d brightness / dt")
bottom.set_title(f"rate of change between the keys (nu=1): largest difference {velocity_gap:.0e}",
                 fontsize=9)  # fmt: skip
