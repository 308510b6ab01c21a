"""Write the equal-distance animation of the docs: two markers going round one loop.

The orange marker advances the spline parameter ``u`` by the same step every frame; the blue
one advances the distance ``d`` by the same step, through an arc-length table. Both go round
once in the same number of frames, so the GIF loops seamlessly.

Run by ``docs/conf.py`` at the start of every build (``builder-inited``); by hand::

    python docs/scripts/equal_distance_gif.py docs/_generated/equal_distance.gif
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter

import hermite

# the loop of docs/figures/_common.py (LOOP), repeated so this script runs on its own
LOOP = np.array(
    [[0.0, 0.0], [3.0, -0.6], [7.5, 0.2], [8.4, 2.6],
     [6.0, 3.2], [4.2, 2.0], [1.2, 3.6], [-0.8, 2.0]]
)  # fmt: skip
FRAMES = 60
DPI = 100
TRAIL = 6  # earlier positions drawn fading behind each marker


def main(target: str | Path) -> Path:
    """Render the animation to ``target`` (a ``.gif``), creating its directory."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    loop = hermite.catmull_rom(LOOP, closed=True)
    table = hermite.ArcLengthTable(loop)

    frame = np.arange(FRAMES)
    u = frame * loop.n_segments / FRAMES  # naive: equal steps of the parameter
    d = frame * table.length / FRAMES  # equal steps of distance
    naive = loop(u)
    even = table.sample_by_distance(d)

    figure, axes = plt.subplots(figsize=(6.0, 3.2))
    curve = loop(np.linspace(0.0, loop.n_segments, 801))
    axes.plot(*curve.T, color="0.75", lw=3, zorder=1)
    axes.set_aspect("equal")
    axes.set_axis_off()
    axes.margins(0.04)
    trail_naive = axes.scatter([], [], s=14, color="tab:orange", alpha=0.35, zorder=2)
    trail_even = axes.scatter([], [], s=14, color="tab:blue", alpha=0.35, zorder=2)
    (marker_naive,) = axes.plot([], [], "o", ms=11, color="tab:orange", zorder=3,
                                label="equal steps of $u$")  # fmt: skip
    (marker_even,) = axes.plot([], [], "o", ms=11, color="tab:blue", zorder=3,
                               label="equal steps of distance")  # fmt: skip
    axes.legend(loc="upper center", ncols=2, fontsize=8, frameon=False,
                bbox_to_anchor=(0.5, 1.1))  # fmt: skip
    figure.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.9)

    def draw(i: int) -> tuple[object, ...]:
        behind = (i - np.arange(1, TRAIL + 1)) % FRAMES
        trail_naive.set_offsets(naive[behind])
        trail_even.set_offsets(even[behind])
        marker_naive.set_data(naive[i : i + 1, 0], naive[i : i + 1, 1])
        marker_even.set_data(even[i : i + 1, 0], even[i : i + 1, 1])
        return marker_naive, marker_even, trail_naive, trail_even

    animation = FuncAnimation(figure, draw, frames=FRAMES, blit=False)
    logging.getLogger("matplotlib.animation").setLevel(logging.WARNING)  # no "saving" chatter
    animation.save(target, writer=PillowWriter(fps=20), dpi=DPI)
    plt.close(figure)
    return target


if __name__ == "__main__":
    out = main(sys.argv[1] if len(sys.argv) > 1 else "equal_distance.gif")
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KiB)")
