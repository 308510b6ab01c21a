"""Arc length as the area under the speed, and s(u) against the uniform-speed line."""

import matplotlib.pyplot as plt
import numpy as np
from _common import DISTANCE_COLOR, PARAM_COLOR, example_curve

import hermite

spline = example_curve()
table = hermite.ArcLengthTable(spline)  # certified to 1e-10 of the length
n = spline.n_segments
u = np.linspace(0.0, n, 1001)
speed = np.linalg.norm(spline(u, nu=1), axis=-1)
s = table.distance_at(u)

figure, (left, right) = plt.subplots(1, 2, figsize=(8.6, 3.4))
u_star = 2.6
inside = u <= u_star
left.plot(u, speed, color=PARAM_COLOR, lw=2)
left.fill_between(u[inside], speed[inside], color=DISTANCE_COLOR, alpha=0.3)
left.annotate(
    f"area = $s({u_star}) = {float(table.distance_at(u_star)):.3f}$",
    (1.0, 0.6), color=DISTANCE_COLOR,
)  # fmt: skip
left.set_xlabel("$u$")
left.set_ylabel(r"$|P'(u)|$")
left.set_ylim(0.0, None)
left.set_title("arc length: the area under the speed")

right.plot(u, s, color=DISTANCE_COLOR, lw=2, label="$s(u)$ of the curve")
right.plot([0, n], [0, table.length], "--", color="0.4", label="uniform speed $L\\,u/n$")
right.plot(np.arange(n + 1), table.distance_at(np.arange(n + 1.0)), "o", color="black", ms=4)
right.set_xlabel("$u$")
right.set_ylabel("distance $s$")
right.set_title(f"$s(u)$, length $L = {table.length:.4f}$")
right.legend(fontsize=8)
