"""The chord lookup table: sample, sum the chords, search, interpolate."""

import matplotlib.pyplot as plt
import numpy as np
from _common import DISTANCE_COLOR, PARAM_COLOR, draw_curve, example_curve

import hermite

spline = example_curve()
k = 3  # chords per segment: deliberately coarse
chord = hermite.ArcLengthTable(spline, samples_per_segment=k)
exact = hermite.ArcLengthTable(spline)

u_nodes = np.arange(spline.n_segments * k + 1) / k  # the table's sample parameters
p_nodes = spline(u_nodes)
s_nodes = chord.distance_at(u_nodes)  # cumulative chord lengths
assert np.allclose(np.diff(s_nodes), np.linalg.norm(np.diff(p_nodes, axis=0), axis=1))

figure, (left, right) = plt.subplots(1, 2, figsize=(8.8, 3.6))
draw_curve(left, spline, knots=False, lw=3, color="0.8")
left.plot(*p_nodes.T, "-o", color=PARAM_COLOR, ms=3.5, lw=1.2, label=f"{k} chords per segment")
left.set_title(f"chord sum {chord.length:.3f} < true length {exact.length:.3f}")
left.legend(fontsize=8, loc="lower right")

d = 0.55 * chord.length  # the query: where is the point at this distance?
j = int(np.searchsorted(s_nodes, d)) - 1  # binary search: s_nodes[j] <= d < s_nodes[j + 1]
u_d = float(chord.param_at(d))
fine = np.linspace(0.0, spline.n_segments, 601)
right.plot(fine, exact.distance_at(fine), color="0.8", lw=3, label="true $s(u)$")
right.plot(u_nodes, s_nodes, "-o", color=PARAM_COLOR, ms=3.5, lw=1.2, label="table $(u_j, s_j)$")
right.axhline(d, color=DISTANCE_COLOR, lw=1, ls="--")
right.plot([u_d, u_d], [0.0, d], color=DISTANCE_COLOR, lw=1, ls="--")
right.plot(u_nodes[j : j + 2], s_nodes[j : j + 2], "o", color=DISTANCE_COLOR, ms=7, mfc="none")
right.annotate(f"$d = {d:.2f}$", (0.1, d), textcoords="offset points", xytext=(0, 4))
right.annotate(f"$u = {u_d:.3f}$", (u_d, 0.3), textcoords="offset points", xytext=(4, 0))
right.set_xlabel("$u$")
right.set_ylabel("distance")
right.set_title("search $d$ between $s_j$ and $s_{j+1}$, interpolate $u$")
right.legend(fontsize=8, loc="lower right")

zoom = right.inset_axes([0.06, 0.5, 0.36, 0.36])
window = (fine > u_nodes[j] - 0.15) & (fine < u_nodes[j + 1] + 0.15)
zoom.plot(fine[window], exact.distance_at(fine[window]), color="0.7", lw=2)
zoom.plot(u_nodes[j - 1 : j + 3], s_nodes[j - 1 : j + 3], "-o", color=PARAM_COLOR, ms=3, lw=1)
zoom.plot([u_d], [d], "o", color=DISTANCE_COLOR, ms=4)
zoom.set_xlim(u_nodes[j] - 0.1, u_nodes[j + 1] + 0.1)
zoom.set_ylim(s_nodes[j] - 0.4, s_nodes[j + 1] + 0.4)
zoom.set_xticks([])
zoom.set_yticks([])
zoom.set_title("zoomed in", fontsize=7)
right.indicate_inset_zoom(zoom, edgecolor="0.5")

left.plot(*spline(u_d), "*", color=DISTANCE_COLOR, ms=12, zorder=5)
