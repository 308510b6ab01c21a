"""Shared curves and drawing helpers for the documentation figures.

Every figure script in this directory imports this module (matplotlib's plot directive puts
the script's directory on ``sys.path``). Nothing here is part of the library.
"""

from __future__ import annotations

from importlib.resources import files

import numpy as np

import hermite
from hermite import quaternion

#: The open example curve of the tutorial pages: its segments differ in length, so a uniform
#: step in ``u`` covers very different distances on each.
WAYPOINTS = np.array([[0.0, 0.0], [1.0, 2.4], [2.4, 2.9], [5.6, 1.0], [6.6, 3.4], [9.0, 3.2]])

#: A closed loop for the equal-distance page and its animation.
LOOP = np.array(
    [[0.0, 0.0], [3.0, -0.6], [7.5, 0.2], [8.4, 2.6],
     [6.0, 3.2], [4.2, 2.0], [1.2, 3.6], [-0.8, 2.0]]
)  # fmt: skip

#: Colours used consistently: parameter-based things orange, distance-based things blue.
PARAM_COLOR = "tab:orange"
DISTANCE_COLOR = "tab:blue"
CURVE_COLOR = "0.25"
KNOT_COLOR = "black"


def example_curve() -> hermite.HermiteSpline:
    """The tutorial's open centripetal Catmull-Rom curve."""
    return hermite.catmull_rom(WAYPOINTS)


def example_loop() -> hermite.HermiteSpline:
    """The closed centripetal Catmull-Rom loop of the equal-distance page."""
    return hermite.catmull_rom(LOOP, closed=True)


def dense(spline: hermite.HermiteSpline, per_segment: int = 200) -> np.ndarray:
    """Points along the whole spline for drawing it, shape (m, dim)."""
    u = np.linspace(0.0, spline.n_segments, per_segment * spline.n_segments + 1)
    return spline(u)


def draw_curve(ax, spline: hermite.HermiteSpline, knots: bool = True, **style) -> None:
    """Draw a 2D spline and, optionally, its knots."""
    points = dense(spline)
    options = {"color": CURVE_COLOR, "lw": 1.6, "zorder": 1}
    options.update(style)
    ax.plot(points[:, 0], points[:, 1], **options)
    if knots:
        ax.plot(*spline.points.T, "o", color=KNOT_COLOR, ms=4, zorder=3)
    ax.set_aspect("equal")


# -- the demo track and the car --------------------------------------------------------------


def _track_points() -> np.ndarray:
    """The control points of the package's demo track (``hermite/data/track.csv``)."""
    text = (files("hermite") / "data" / "track.csv").read_text()
    rows = [line.split("#", 1)[0].replace(",", " ").split() for line in text.splitlines()]
    return np.array([[float(x) for x in row] for row in rows if row])


try:  # the library's own demo, when it is there
    from hermite.car import demo_track as _demo_track
    from hermite.car import draw_car as _draw_car

    CAR_SOURCE = "hermite.car"
except ImportError:  # pragma: no cover - depends on the library version
    _demo_track = None
    _draw_car = None
    CAR_SOURCE = "docs fallback"


def demo_track() -> hermite.HermiteSpline:
    """The closed 3D demo track: ``hermite.car.demo_track()``, or the same curve rebuilt."""
    if _demo_track is not None:
        return _demo_track()
    return hermite.catmull_rom(_track_points(), closed=True)


def _box_faces(length: float, width: float, height: float) -> list[np.ndarray]:
    """Faces of a car-shaped solid in body coordinates: +X forward, +Z up, on the ground."""
    x0, x1 = -0.5 * length, 0.2 * length
    y0, y1 = -0.5 * width, 0.5 * width
    corners = np.array(
        [[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (0.0, height)]
    )  # index = 4 * ix + 2 * iy + iz
    box = [
        [0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5],
    ]  # fmt: skip
    faces = [corners[face] for face in box]
    nose = np.array([0.5 * length, 0.0, 0.3 * height])  # a pyramid in front: the nose
    front = corners[[4, 6, 7, 5]]
    faces += [np.array([front[i], front[(i + 1) % 4], nose]) for i in range(4)]
    return faces


def draw_car(ax, position, orientation, size: float = 5.0, color: str = "tab:red") -> None:
    """Draw the car at ``position`` turned by the scalar-first quaternion ``orientation``.

    Uses ``hermite.car.draw_car`` when the library provides it; otherwise a box with a nose,
    each corner turned into the world by :func:`hermite.quaternion.rotate`.
    """
    if _draw_car is not None:
        try:  # hermite.car's car is 4.2 m long at scale 1
            _draw_car(ax, position, orientation, scale=size / 4.2)
        except TypeError:  # a draw_car without the scale option
            _draw_car(ax, position, orientation)
        return
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = _box_faces(size, 0.5 * size, 0.3 * size)
    world = [quaternion.rotate(orientation, face) + np.asarray(position) for face in faces]
    colors = [color] * 6 + ["gold"] * (len(faces) - 6)  # the box, then the nose
    solid = Poly3DCollection(world, edgecolor="0.2", linewidth=0.4)
    solid.set_facecolor(colors)
    ax.add_collection3d(solid)


def set_equal_3d(ax, points: np.ndarray, pad: float = 0.05, zoom: float = 1.0) -> None:
    """Equal scale on all three axes of a 3D plot around ``points``."""
    low, high = points.min(axis=0), points.max(axis=0)
    ax.set_box_aspect(np.maximum(high - low, 1e-9 + 0.08 * np.ptp(points)), zoom=zoom)
    span = high - low
    ax.set_xlim(low[0] - pad * span[0], high[0] + pad * span[0])
    ax.set_ylim(low[1] - pad * span[1], high[1] + pad * span[1])
    ax.set_zlim(low[2] - pad * span[2], high[2] + pad * span[2])
