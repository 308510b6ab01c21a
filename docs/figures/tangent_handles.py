"""One Hermite segment with its tangents, and a Catmull-Rom curve with its Bezier handles."""

import matplotlib.pyplot as plt
import numpy as np
from _common import draw_curve, example_curve

import hermite

figure, (left, right) = plt.subplots(1, 2, figsize=(8.4, 3.6))

# Left: one segment, P0 -> P1, and the same ends with tangents of three lengths.
points = np.array([[0.0, 0.0], [4.0, 0.0]])
direction = np.array([[1.0, 2.0], [1.0, -2.0]]) / np.sqrt(5.0)
for scale, style in [(3.0, ":"), (6.0, "-"), (12.0, "--")]:
    segment = hermite.HermiteSpline(points, scale * direction)
    curve = segment(np.linspace(0.0, 1.0, 101))
    left.plot(*curve.T, style, color="0.25", lw=1.6, label=f"$|T| = {scale:g}$")
segment = hermite.HermiteSpline(points, 6.0 * direction)
control = segment.to_bezier()[0]  # [P0, P0 + T0/3, P1 - T1/3, P1]
# Each label sits on the outer side of its arrow's tip (left of T0/3, right of -T1/3): the
# curves bend inwards from the arrows, so nothing is drawn there.
for start, tip, name, side in [(0, 1, "$T_0/3$", -1), (3, 2, "$-T_1/3$", 1)]:
    left.annotate(
        "", control[tip], control[start],
        arrowprops={"arrowstyle": "-|>", "color": "tab:green", "lw": 1.5},
    )  # fmt: skip
    left.annotate(
        name, control[tip], textcoords="offset points", xytext=(6 * side, 0), color="tab:green",
        ha="left" if side > 0 else "right", va="center",
    )  # fmt: skip
left.plot(*points.T, "o", color="black", ms=5)
left.annotate("$P_0$", points[0], textcoords="offset points", xytext=(-14, -10))
left.annotate("$P_1$", points[1], textcoords="offset points", xytext=(4, -10))
left.set_aspect("equal")
left.set_title("same ends, longer tangents")
left.set_ylim(-0.3, 3.4)
left.set_xlim(-0.5, 4.5)
left.legend(fontsize=7, loc="upper right", ncols=1)

# Right: a Catmull-Rom curve; every segment's handles sit at P0 + T0/3 and P1 - T1/3.
spline = example_curve()
draw_curve(right, spline)
for p0, out_handle, in_handle, p1 in spline.to_bezier():
    for knot, handle in [(p0, out_handle), (p1, in_handle)]:
        right.plot(*np.stack([knot, handle]).T, color="tab:green", lw=1.0)
        right.plot(*handle, "s", color="tab:green", ms=3.5)
right.set_title("Catmull-Rom tangents as Bezier handles")
