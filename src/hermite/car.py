"""The car on a 3D path: a box with a nose driving at constant speed around a closed track.

This is the explainer's original demo rebuilt on the library: the track is a closed centripetal
Catmull-Rom spline through the points shipped in ``hermite/data/track.csv``, the car moves by
arc length (:class:`~hermite.ArcLengthTable`), and a :class:`~hermite.FrameTable` keeps it
aligned with the path. Drawing needs matplotlib (``pip install 'hermite[demo]'``); the geometry
(:func:`demo_track`, :func:`car_vertices`, :class:`CarRide`) does not.

Run it with ``python -m hermite car`` (a window) or ``python -m hermite car --out car.gif``.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from importlib import resources
from typing import TYPE_CHECKING, Any

import numpy as np

from hermite.arclength import ArcLengthTable
from hermite.frames import FrameMode, FrameTable
from hermite.quaternion import to_matrix
from hermite.spline import HermiteSpline
from hermite.tangents import catmull_rom

if TYPE_CHECKING:
    from matplotlib.animation import FuncAnimation
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from hermite._validation import FloatArray

__all__ = [
    "CAR_FACES",
    "CAR_SHAPE",
    "WINDOW_TITLE",
    "CarRide",
    "animate",
    "animation_problem",
    "animation_writer",
    "car_vertices",
    "demo_track",
    "draw_car",
    "has_display",
]

# The title of the car's window (``python -m hermite car`` with a display).
WINDOW_TITLE = "hermite: car on the 3D track"
_DRAFT_SIZE = (9.5, 7.0)  # inches: the figure is drawn once at this size, then fitted
_MARGIN = 0.1  # inches of white round the drawing of the fitted figure
_TITLE_ROOM = 0.4  # inches above it for the title

# The car in its own frame, in metres: +X forward, +Y left, +Z up, the origin on the path under
# the middle of the car. A box for the cabin end and a wedge for the nose, so the heading shows.
CAR_SHAPE = np.array(
    [
        [-2.0, -0.9, 0.0], [1.0, -0.9, 0.0], [1.0, 0.9, 0.0], [-2.0, 0.9, 0.0],  # floor, back
        [-2.0, -0.9, 1.3], [1.0, -0.9, 1.3], [1.0, 0.9, 1.3], [-2.0, 0.9, 1.3],  # roof
        [2.2, -0.9, 0.0], [2.2, 0.9, 0.0], [2.2, 0.9, 0.5], [2.2, -0.9, 0.5],  # nose tip
    ]
)  # fmt: skip
CAR_SHAPE.flags.writeable = False

# Faces as vertex indices into CAR_SHAPE, counter-clockwise seen from outside.
CAR_FACES: tuple[tuple[int, ...], ...] = (
    (0, 3, 2, 1),  # floor
    (4, 5, 6, 7),  # roof
    (0, 1, 5, 4),  # right side
    (3, 7, 6, 2),  # left side
    (0, 4, 7, 3),  # back
    (1, 8, 11, 5),  # nose, right
    (2, 6, 10, 9),  # nose, left
    (5, 11, 10, 6),  # bonnet
    (1, 2, 9, 8),  # nose floor
    (8, 9, 10, 11),  # nose front
)


def demo_track() -> HermiteSpline:
    """The closed 3D track shipped with the package.

    Returns
    -------
    HermiteSpline
        A closed centripetal Catmull-Rom spline through the ten points of
        ``hermite/data/track.csv`` (metres, z up), about 147 m long.

    Examples
    --------
    >>> track = demo_track()
    >>> track.closed, track.dim, track.n_segments
    (True, 3, 10)
    """
    source = resources.files("hermite") / "data" / "track.csv"
    with source.open("r", encoding="utf-8") as stream:
        points = np.loadtxt(stream, delimiter=",", comments="#")
    return catmull_rom(points, alpha=0.5, closed=True)


def car_vertices(position: Any, orientation: Any, scale: float = 1.0) -> FloatArray:
    """World coordinates of the car's vertices for poses of any shape.

    Parameters
    ----------
    position : array_like, shape (..., 3)
        Where the car's origin (on the path, under its middle) is.
    orientation : array_like, shape (..., 4)
        Scalar-first unit quaternions taking the car's frame (+X forward, +Z up) to the world,
        as :meth:`~hermite.FrameTable.orientation_by_distance` returns them.
    scale : float, optional
        Size of the car relative to :data:`CAR_SHAPE` (4.2 m long at 1).

    Returns
    -------
    ndarray, shape (..., 12, 3)
        The vertices of :data:`CAR_SHAPE`, rotated, scaled and moved.

    Examples
    --------
    >>> car_vertices([10.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])[8]  # the nose tip, right
    array([12.2, -0.9,  0. ])
    """
    rotation = to_matrix(orientation)
    moved = np.asarray(position, dtype=float)[..., np.newaxis, :]
    return np.asarray(moved + scale * np.einsum("...ij,vj->...vi", rotation, CAR_SHAPE))


@dataclass(frozen=True)
class CarRide:
    """A car going round a closed track at constant speed, oriented by a frame table.

    Parameters
    ----------
    track : HermiteSpline
        A closed 3D spline; :func:`demo_track` by default.
    speed : float
        Metres per second along the track.
    mode : str
        Frame mode for :class:`~hermite.FrameTable`: ``"rotation_minimizing"`` (default) or
        ``"up_vector"`` (keeps the car's roof towards +Z).

    Examples
    --------
    >>> ride = CarRide(speed=20.0)
    >>> position, orientation = ride.pose(0.5)  # half a second in: 10 m along the track
    >>> round(float(ride.distance(0.5)), 6)
    10.0
    """

    track: HermiteSpline = field(default_factory=demo_track)
    speed: float = 15.0
    mode: FrameMode = "rotation_minimizing"
    table: ArcLengthTable = field(init=False, repr=False)
    frames: FrameTable = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.track.closed:
            raise ValueError("`track` must be a closed spline: the car drives laps")
        if not (np.isfinite(self.speed) and self.speed > 0.0):
            raise ValueError(f"`speed` must be positive and finite, got {self.speed!r}")
        table = ArcLengthTable(self.track)
        object.__setattr__(self, "table", table)
        object.__setattr__(self, "frames", FrameTable(table, mode=self.mode))

    @property
    def lap_time(self) -> float:
        """Seconds per lap."""
        return self.table.length / self.speed

    def distance(self, time: Any) -> FloatArray:
        """Distance along the lap at ``time`` seconds, shape of ``time``, in ``[0, length)``."""
        return np.asarray(np.mod(self.speed * np.asarray(time, dtype=float), self.table.length))

    def pose(self, time: Any) -> tuple[FloatArray, FloatArray]:
        """Position ``(..., 3)`` and orientation ``(..., 4)`` of the car at ``time`` seconds."""
        return self.frames.transform_by_distance(self.distance(time))


def draw_car(
    ax: Axes3D, position: Any, orientation: Any, scale: float = 1.0, **style: Any
) -> Poly3DCollection:
    """Add the car at one pose to a 3D matplotlib axis and return its polygons.

    ``style`` goes to :class:`~mpl_toolkits.mplot3d.art3d.Poly3DCollection` (``facecolor``,
    ``edgecolor``, ...). Move the car later with ``collection.set_verts``.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    style = {"facecolor": "tab:red", "edgecolor": "black", "linewidth": 0.5} | style
    vertices = car_vertices(position, orientation, scale)
    collection = Poly3DCollection([vertices[list(face)] for face in CAR_FACES], **style)
    ax.add_collection3d(collection)
    return collection


def animate(ride: CarRide, n_frames: int = 120, scale: float = 2.0) -> FuncAnimation:
    """One lap of ``ride`` as a matplotlib animation of ``n_frames`` frames.

    The figure shows the track, the car, and the car's up axis as a short line above its roof,
    at equal scale on all three axes (metres), sized to fit the track with little margin; its
    window, where there is one, is titled :data:`WINDOW_TITLE`. Frame ``k`` shows the car at
    time ``k * ride.lap_time / n_frames``; its pose is computed when the frame is drawn, so
    neither memory nor the time to build the animation grows with ``n_frames``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation
    from matplotlib.ticker import MaxNLocator

    if n_frames < 1:
        raise ValueError(f"`n_frames` must be at least 1, got {n_frames!r}")
    figure = plt.figure(figsize=_DRAFT_SIZE)
    if figure.canvas.manager is not None:  # None for a figure made outside pyplot
        figure.canvas.manager.set_window_title(WINDOW_TITLE)
    ax: Axes3D = figure.add_axes((0.0, 0.0, 1.0, 1.0), projection="3d")
    track = ride.table.evenly_spaced(n=400)
    ax.plot(*track.T, color="0.4", linewidth=1.0)
    # room for the car (4.2 m long at scale 1) round the track and its up line (3 * scale) above
    lows = track.min(axis=0) - np.array([2 * scale, 2 * scale, 0.0])
    highs = track.max(axis=0) + np.array([2 * scale, 2 * scale, 3 * scale])
    ax.set_xlim(lows[0], highs[0])
    ax.set_ylim(lows[1], highs[1])
    ax.set_zlim(lows[2], highs[2])
    ax.set_box_aspect(highs - lows)  # equal scale: a metre is as long along z as along x
    ax.zaxis.set_major_locator(MaxNLocator(nbins=3, integer=True))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")

    # each frame's pose is computed when that frame is drawn: memory does not grow with n_frames
    step = ride.lap_time / n_frames
    position, orientation = ride.pose(0.0)
    car = draw_car(ax, position, orientation, scale)
    (up_line,) = ax.plot(*_up_segment(position, orientation, scale), color="tab:blue")
    _fit_figure(figure, ax)
    figure.suptitle(
        f"hermite: a car on a closed track ({ride.mode.replace('_', '-')} frames)",
        y=1.0 - 0.5 * _TITLE_ROOM / figure.get_figheight(),
        va="center",
    )

    def show(frame: int) -> tuple[Any, ...]:
        position, orientation = ride.pose(frame * step)
        vertices = car_vertices(position, orientation, scale)
        car.set_verts([vertices[list(face)] for face in CAR_FACES])
        up_line.set_data_3d(*_up_segment(position, orientation, scale))
        return car, up_line

    return FuncAnimation(
        figure, show, frames=n_frames, interval=1000 * step, cache_frame_data=False
    )


def _fit_figure(figure: Figure, ax: Axes3D) -> None:
    """Shrink ``figure`` round what ``ax`` draws, leaving :data:`_TITLE_ROOM` at the top.

    A 3D axes draws its box inside its rectangle at a size set by the rectangle's size, so the
    rectangle keeps its size in inches and only moves: the drawing is the same, less the empty
    margins. What counts is the three axes (panes, ticks, tick labels and labels).
    """
    from matplotlib.transforms import Bbox

    figure.canvas.draw()  # the 3D projection and the label places are set while drawing
    renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]
    axes = (ax.xaxis, ax.yaxis, ax.zaxis)
    drawn = Bbox.union(
        [axis.get_tightbbox(renderer) for axis in axes]
        + [axis.pane.get_window_extent(renderer) for axis in axes]
    )
    dpi = figure.dpi
    margin, top = _MARGIN * dpi, _TITLE_ROOM * dpi
    width, height = drawn.width + 2 * margin, drawn.height + 2 * margin + top
    place = ax.get_position().transformed(figure.transFigure)  # pixels
    left, bottom = place.x0 - drawn.x0 + margin, place.y0 - drawn.y0 + margin
    figure.set_size_inches(width / dpi, height / dpi)
    ax.set_position((left / width, bottom / height, place.width / width, place.height / height))


def _up_segment(position: FloatArray, orientation: FloatArray, scale: float) -> FloatArray:
    """The car's up axis as a line from its origin: x, y and z rows of the two ends."""
    up = position + 3 * scale * to_matrix(orientation)[..., 2]
    return np.stack([position, up], axis=1)


def has_display() -> bool:
    """Whether a matplotlib window can open here (a GUI backend and, on Linux, a display)."""
    import matplotlib as mpl

    if mpl.get_backend().lower() in {"agg", "pdf", "ps", "svg", "cairo", "template"}:
        return False
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def animation_problem(out: str) -> str | None:
    """Why no animation can be written to a file named ``out``, or ``None`` if one can.

    The checks of :func:`animation_writer`, made without a figure: the name must end in
    ``.gif`` or ``.mp4`` (any case), and an MP4 needs ffmpeg. The problem is a phrase such as
    ``"must end in .gif or .mp4, got 'car.png'"``; the file system is not consulted.
    """
    from matplotlib import animation as writers

    if not out:
        return "must not be empty: name a .gif or .mp4 file"
    if out.lower().endswith(".gif"):
        return None
    if out.lower().endswith(".mp4"):
        if writers.FFMpegWriter.isAvailable():
            return None
        return "asks for an MP4, but ffmpeg is not installed: use a .gif name"
    return f"must end in .gif or .mp4, got {out!r}"


def animation_writer(out: str, fps: int = 30) -> Any:
    """The matplotlib writer for ``out``: Pillow for a GIF, ffmpeg for an MP4.

    Raises ``ValueError`` for any other name, or an MP4 without ffmpeg, before any drawing
    (:func:`animation_problem` says why without raising).
    """
    from matplotlib import animation as writers

    problem = animation_problem(out)
    if problem is not None:
        raise ValueError(f"`out` cannot be written as an animation: {problem}")
    if out.lower().endswith(".gif"):
        return writers.PillowWriter(fps=fps)
    return writers.FFMpegWriter(fps=fps)
