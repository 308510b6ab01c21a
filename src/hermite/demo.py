"""The explainer's figures, written to image files with no window and no browser.

:func:`save` writes ``SAVED_FILES`` into a directory: a still of the explainer for the opening
curve, the same still with some layers hidden, and the race between equal steps of ``t`` and
equal steps of distance as a GIF. The documentation and CI use these files. Every number and
curve in them comes from the library: the spline is a :class:`~hermite.HermiteSpline` through
the points and tangents, the basis plot is :func:`~hermite.hermite_basis`, and the arc-length
readout compares a chord :class:`~hermite.ArcLengthTable` with a certified one.

Needs matplotlib (``pip install 'hermite[demo]'``); drawing uses whatever backend is selected,
and nothing is shown on screen.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hermite.arclength import ArcLengthTable
from hermite.basis import hermite_basis
from hermite.spline import HermiteSpline

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from hermite._validation import FloatArray

__all__ = [
    "DEFAULT_POINTS",
    "RACE_FRAMES",
    "SAVED_FILES",
    "TOGGLES",
    "Explainer",
    "distance_error",
    "save",
]

# The opening curve: a hook and a long straight run, so that uniform t visibly changes speed.
DEFAULT_POINTS = np.array([[0.0, 0.0], [1.5, 2.5], [3.5, 2.8], [4.0, 0.8], [8.0, 1.5]])
DEFAULT_POINTS.flags.writeable = False

# The layers that can be hidden, in the order the legend lists them.
TOGGLES = ("control points", "tangent handles", "velocity vectors", "table samples")

# The files save writes into its directory, in the order it writes them.
SAVED_FILES = ("explainer.png", "explainer-toggled.png", "race.gif")

RACE_FRAMES = 120  # frames per lap of the race between uniform t and uniform distance
_CURVE_SAMPLES = 100  # points drawn per segment
_ARROWS_PER_SEGMENT = 4
_TRAIL = 6  # earlier frames shown behind each racing marker
_ERROR_SAMPLES = 400  # distances per segment at which the distance error is measured
_REFERENCE_TOLERANCE = 1e-12
_STILL_DPI = 90  # explainer.png and explainer-toggled.png: 1170 x 720 pixels
_RACE_SIZE = (9.6, 4.2)  # inches: race.gif is 960 x 420 pixels at _RACE_DPI
_RACE_DPI = 100
_RACE_FPS = 25
# (name, legend label, colour, marker) of the two racers; orange for parameter-based and blue
# for distance-based, the colours of the documentation's figures
_RACERS = (
    ("naive", "equal steps of t", "tab:orange", "o"),
    ("arc", "equal steps of distance", "tab:blue", "s"),
)
_TOGGLED_OFF = ("tangent handles", "velocity vectors")  # hidden in explainer-toggled.png
_TOGGLED_SAMPLES = 4  # samples per segment in explainer-toggled.png


def central_difference_tangents(points: FloatArray) -> FloatArray:
    """Uniform Catmull-Rom tangents per point, one-sided at the ends: the explainer's defaults."""
    tangents = np.empty_like(points)
    tangents[1:-1] = (points[2:] - points[:-2]) / 2
    tangents[0] = points[1] - points[0]
    tangents[-1] = points[-1] - points[-2]
    return tangents


def distance_error(chord: ArcLengthTable, reference: ArcLengthTable) -> float:
    """Largest ``|s(chord.param_at(d)) - d|`` on a dense grid of ``d``, ``s`` from ``reference``.

    The grid has ``_ERROR_SAMPLES`` distances per segment, spread evenly over ``[0, length]``
    of the chord table: the error its users see when they ask for a point at distance ``d``.
    """
    d = np.linspace(0.0, chord.length, _ERROR_SAMPLES * chord.spline.n_segments + 1)
    return float(np.max(np.abs(reference.distance_at(chord.param_at(d)) - d)))


def save(directory: str | Path, race_frames: int = RACE_FRAMES) -> list[Path]:
    """Write the explainer's figures for :data:`DEFAULT_POINTS` to ``directory``.

    Parameters
    ----------
    directory : str or pathlib.Path
        Where the files go; created with its parents if missing.
    race_frames : int, optional
        Frames in ``race.gif``, one lap of the race (:data:`RACE_FRAMES` by default).

    Returns
    -------
    list of pathlib.Path
        The files written, ``directory / name`` for each name of :data:`SAVED_FILES`, in that
        order (see :meth:`Explainer.save`).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     [path.name for path in save(folder, race_frames=2)]
    ['explainer.png', 'explainer-toggled.png', 'race.gif']
    """
    import matplotlib.pyplot as plt

    explainer = Explainer()
    try:
        return explainer.save(directory, race_frames=race_frames)
    finally:
        plt.close(explainer.figure)


class Explainer:
    """The explainer's figure for one curve, drawn off screen.

    Parameters
    ----------
    points : array_like, shape (n, 2), optional
        Control points, at least 2; :data:`DEFAULT_POINTS` by default.
    tangents : array_like, shape (n, 2), optional
        Tangents, one per point; uniform Catmull-Rom tangents by default.
    samples_per_segment : int, optional
        Samples per segment of the chord table that the readout measures.
    t : float, optional
        Global parameter in ``[0, n - 1]`` of the point the readout and the basis plot show.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure: the curve with its layers, the basis plot, the race and the readout.
    points, tangents : ndarray, shape (n, 2)
        Read-only copies of the points and tangents.
    spline : HermiteSpline
        The curve through ``points`` with ``tangents``.
    reference : ArcLengthTable
        A certified table (tolerance ``1e-12``) that the readout measures the chord table
        against.
    chord : ArcLengthTable
        The chord table with :attr:`samples_per_segment` samples per segment.
    t : float
        The global parameter the readout and the basis plot show (:meth:`set_t` changes it).
    samples_per_segment : int
        Samples per segment of :attr:`chord` (:meth:`set_samples` changes it).
    visible : dict of str to bool
        Whether each layer of :data:`TOGGLES` is shown (:meth:`set_visible` changes it).
    race_start : int
        The race frame at which the two markers are farthest apart along the curve: the
        figure and the first frame of ``race.gif`` show it, so a still image shows the
        difference (both markers start a lap at the same point and end it at the same point).

    Examples
    --------
    >>> explainer = Explainer()
    >>> explainer.spline.n_segments, explainer.chord.samples_per_segment
    (4, 10)
    >>> explainer.set_samples(64)
    >>> bool(explainer.length_error < explainer.distance_error < 1e-3)
    True
    >>> import matplotlib.pyplot as plt
    >>> plt.close(explainer.figure)
    """

    def __init__(
        self,
        points: Any = None,
        tangents: Any = None,
        samples_per_segment: int = 10,
        t: float = 0.5,
    ) -> None:
        import matplotlib.pyplot as plt

        start = DEFAULT_POINTS if points is None else points
        self.points = np.array(start, dtype=float)  # copies: the caller's arrays stay theirs
        if self.points.ndim != 2 or self.points.shape[1] != 2 or len(self.points) < 2:
            raise ValueError(
                f"`points` must have shape (n, 2) with n >= 2, got {self.points.shape}"
            )
        if tangents is None:
            self.tangents = central_difference_tangents(self.points)
        else:
            self.tangents = np.array(tangents, dtype=float)
        if self.tangents.shape != self.points.shape:
            raise ValueError(
                f"`tangents` must have the shape of `points`, {self.points.shape}, "
                f"got {self.tangents.shape}"
            )
        self.points.flags.writeable = False
        self.tangents.flags.writeable = False
        self.spline = HermiteSpline(self.points, self.tangents)
        self.reference = ArcLengthTable(self.spline, tolerance=_REFERENCE_TOLERANCE)
        self.visible = dict.fromkeys(TOGGLES, True)
        self.race_start = self._farthest_apart_frame()
        self.race_frame = self.race_start
        self.t = float(t)
        self.samples_per_segment = int(samples_per_segment)

        self.figure: Figure = plt.figure(figsize=(13.0, 8.0))
        self.ax = self.figure.add_axes((0.05, 0.27, 0.57, 0.66))
        self.ax_basis = self.figure.add_axes((0.68, 0.62, 0.30, 0.31))
        self.ax_race = self.figure.add_axes((0.68, 0.27, 0.30, 0.25))
        self.readout = self.figure.text(
            0.05, 0.03, "", family="monospace", fontsize=11, va="bottom"
        )
        self._draw_curve()
        self._draw_basis_plot()
        self.race_markers = self._draw_race(self.ax_race, fontsize=10)
        self._update_table()
        self._update_marker()
        self._apply_visibility()
        self.show_race_frame()

    # ----------------------------------------------------------------------------- drawing
    def _draw_curve(self) -> None:
        ax = self.ax
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title("P(t) = h1(t) P0 + h2(t) T0 + h3(t) P1 + h4(t) T1 on each segment")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        curve = self.spline(self._curve_parameters())
        ax.plot(*curve.T, color="tab:blue", linewidth=2.0, zorder=2)
        handles = self.handles
        pairs = np.stack([self.points, handles, np.full_like(handles, np.nan)], axis=1)
        (self.handle_lines,) = ax.plot(
            *pairs.reshape(-1, 2).T, color="tab:orange", linewidth=1.0, zorder=3
        )
        (self.handle_dots,) = ax.plot(
            *handles.T, "o", color="tab:orange", markersize=7, zorder=5,
            label="tangent handles P + T/3",
        )  # fmt: skip
        (self.point_dots,) = ax.plot(
            *self.points.T, "o", color="black", markersize=8, zorder=6, label="control points"
        )
        (self.sample_dots,) = ax.plot(
            [], [], "|", color="tab:green", markersize=8, zorder=4, label="table samples"
        )
        n = self.n_segments
        arrow_u = np.linspace(0.0, n, _ARROWS_PER_SEGMENT * n + 1)
        where, velocity = self.spline(arrow_u), self.spline(arrow_u, nu=1)
        self.velocity_arrows = ax.quiver(
            where[:, 0], where[:, 1], velocity[:, 0], velocity[:, 1],
            angles="xy", scale_units="xy", scale=4.0, color="tab:purple", width=0.003, zorder=3,
            label="velocity P'(t) / 4",
        )  # fmt: skip
        (self.marker,) = ax.plot([], [], "D", color="tab:red", markersize=9, zorder=7, label="P(t)")

    def _draw_basis_plot(self) -> None:
        ax = self.ax_basis
        t = np.linspace(0.0, 1.0, 201)
        for j, values in enumerate(hermite_basis(t).T):
            ax.plot(t, values, label=f"h{j + 1}")
        self.basis_cursor = ax.axvline(0.5, color="tab:red", linewidth=1.0)
        (self.basis_dots,) = ax.plot([], [], "o", color="tab:red", markersize=4)
        ax.set_title("Hermite basis on one segment", fontsize=11)
        ax.set_xlabel("local t", fontsize=9)
        ax.legend(fontsize=8, ncol=4, loc="upper center")
        ax.set_ylim(-0.25, 1.25)
        ax.tick_params(labelsize=8)

    def _draw_race(self, ax: Axes, fontsize: float) -> dict[str, tuple[Line2D, Line2D]]:
        """The race on ``ax``: the curve, and a marker and its trail per racer, by name."""
        ax.set_title("equal steps of t against equal steps of distance", fontsize=fontsize)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.plot(*self.spline(self._curve_parameters()).T, color="0.6", zorder=1)
        markers: dict[str, tuple[Line2D, Line2D]] = {}
        for name, label, color, shape in _RACERS:
            (trail,) = ax.plot([], [], shape, color=color, alpha=0.35, markersize=5, zorder=2)
            (dot,) = ax.plot(
                [], [], shape, color=color, markersize=9, zorder=3, label=label,
                markeredgecolor="black", markeredgewidth=0.5,
            )  # fmt: skip
            markers[name] = (dot, trail)
        ax.legend(loc="upper right", fontsize=0.85 * fontsize)
        return markers

    def _curve_parameters(self) -> FloatArray:
        n = self.n_segments
        return np.linspace(0.0, n, _CURVE_SAMPLES * n + 1)

    # ------------------------------------------------------------------------------ state
    @property
    def n_segments(self) -> int:
        """Number of segments of the curve."""
        return len(self.points) - 1

    @property
    def handles(self) -> FloatArray:
        """Tangent handle positions ``P + T / 3``, shape ``(n, 2)``."""
        return np.asarray(self.points + self.tangents / 3.0)

    def set_t(self, t: float) -> None:
        """Show ``P(t)``, ``P'(t)`` and the basis at global parameter ``t`` in the readout."""
        self.t = float(t)
        self._update_marker()

    def set_samples(self, samples_per_segment: int) -> None:
        """Rebuild the chord table with ``samples_per_segment`` and update the readout."""
        self.samples_per_segment = int(samples_per_segment)
        self._update_table()

    def set_visible(self, label: str, shown: bool) -> None:
        """Show or hide the layer ``label`` of :data:`TOGGLES`; the legend lists shown ones."""
        if label not in self.visible:
            raise ValueError(f"`label` must be one of {TOGGLES}, got {label!r}")
        self.visible[label] = bool(shown)
        self._apply_visibility()

    def _update_table(self) -> None:
        self.chord = ArcLengthTable(self.spline, samples_per_segment=self.samples_per_segment)
        self.length_error = abs(self.chord.length - self.reference.length)
        self.distance_error = distance_error(self.chord, self.reference)
        k = self.samples_per_segment
        self.sample_dots.set_data(*self.spline(np.arange(k * self.n_segments + 1) / k).T)
        self._write_readout()

    def _update_marker(self) -> None:
        t = self.t
        position, velocity = self.spline(t), self.spline(t, nu=1)
        self.marker.set_data([position[0]], [position[1]])
        local = t - min(int(t), self.n_segments - 1)
        self.basis_cursor.set_xdata([local, local])
        self.basis_dots.set_data(np.full(4, local), hermite_basis(local))
        self.position, self.velocity = position, velocity
        self._write_readout()

    def _write_readout(self) -> None:
        if not hasattr(self, "chord") or not hasattr(self, "position"):
            return  # still building
        (x, y), (vx, vy) = self.position, self.velocity
        self.readout.set_text(
            f"t = {self.t:.3f}   P(t) = ({x:.3f}, {y:.3f})\n"
            f"P'(t) = ({vx:.3f}, {vy:.3f})   speed |P'(t)| = {np.hypot(vx, vy):.3f}\n"
            f"chord table, {self.samples_per_segment} samples/segment:\n"
            f"  length {self.chord.length:.9f} (certified {self.reference.length:.9f})\n"
            f"  length error {self.length_error:.3e}\n"
            f"  max distance error {self.distance_error:.3e}"
        )

    def _layers(self) -> dict[str, tuple[Artist, ...]]:
        """The artists of each layer of :data:`TOGGLES`; the first one is in the legend."""
        return {
            "control points": (self.point_dots,),
            "tangent handles": (self.handle_dots, self.handle_lines),
            "velocity vectors": (self.velocity_arrows,),
            "table samples": (self.sample_dots,),
        }

    def _apply_visibility(self) -> None:
        shown: list[Artist] = []
        for label, artists in self._layers().items():
            for artist in artists:
                artist.set_visible(self.visible[label])
            if self.visible[label]:
                shown.append(artists[0])
        # a legend keeps entries for hidden artists, so it is rebuilt from the shown layers
        self.ax.legend(handles=[*shown, self.marker], loc="upper left", fontsize=9)

    # ------------------------------------------------------------------------------- race
    def race_parameters(self, frame: int | None = None) -> tuple[float, float]:
        """Parameters ``(u_naive, u_arc)`` of the two racing markers at ``frame``.

        The naive marker is at ``t = frame / RACE_FRAMES * n_segments``; the other is at the
        parameter of distance ``frame / RACE_FRAMES * length`` (certified table). ``frame``
        defaults to the frame on show; frames count modulo :data:`RACE_FRAMES`.
        """
        naive, arc = self._race_parameters(np.array(self.race_frame if frame is None else frame))
        return float(naive), float(arc)

    def _race_parameters(self, frames: Any) -> tuple[FloatArray, FloatArray]:
        phase = (np.asarray(frames, dtype=float) % RACE_FRAMES) / RACE_FRAMES
        return phase * self.n_segments, self.reference.param_at(phase * self.reference.length)

    def _farthest_apart_frame(self) -> int:
        """The frame at which the two markers are farthest apart, measured along the curve."""
        frames = np.arange(RACE_FRAMES)
        naive, arc = self._race_parameters(frames)
        gap = np.abs(self.reference.distance_at(naive) - self.reference.distance_at(arc))
        return int(frames[np.argmax(gap)])

    def show_race_frame(self, frame: int | None = None) -> None:
        """Draw the two markers at race ``frame`` (modulo :data:`RACE_FRAMES`), or where they are.

        Each trails dots at its last few frames' places, so its speed shows in a still image.
        """
        if frame is not None:
            self.race_frame = int(frame) % RACE_FRAMES
        self._draw_race_frame(self.race_markers)

    def _draw_race_frame(self, markers: dict[str, tuple[Line2D, Line2D]]) -> None:
        # no trail across the lap's end: the markers jump from the end back to the start there
        frames = np.arange(max(0, self.race_frame - _TRAIL), self.race_frame + 1)
        for (name, *_), u in zip(_RACERS, self._race_parameters(frames), strict=True):
            places = self.spline(u)
            dot, trail = markers[name]
            dot.set_data(places[-1:, 0], places[-1:, 1])
            trail.set_data(places[:-1, 0], places[:-1, 1])

    # ------------------------------------------------------------------------------ output
    def save(self, directory: str | Path, race_frames: int = RACE_FRAMES) -> list[Path]:
        """Write this explainer's figures to ``directory`` (created with its parents if missing).

        The files are :data:`SAVED_FILES`, two PNGs and the race as a GIF:
        ``explainer.png`` is the figure as it is; ``explainer-toggled.png`` has the tangent
        handles and velocity vectors hidden (and left out of the legend) and the table at 4
        samples per segment; ``race.gif`` plays one lap of the race in ``race_frames`` frames,
        960 x 420 pixels, starting at :attr:`race_start`. The figure is left as it was.
        Returns the paths written.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written = [out / name for name in SAVED_FILES]
        self.figure.savefig(written[0], dpi=_STILL_DPI)
        visible, samples = dict(self.visible), self.samples_per_segment
        for label in _TOGGLED_OFF:
            self.set_visible(label, False)
        self.set_samples(_TOGGLED_SAMPLES)
        self.figure.savefig(written[1], dpi=_STILL_DPI)
        for label, shown in visible.items():
            self.set_visible(label, shown)
        self.set_samples(samples)
        self._save_race(written[2], race_frames)
        return written

    def _save_race(self, path: Path, race_frames: int) -> None:
        """The race alone, in a figure of its own: a GIF of the whole figure is slow to write."""
        import matplotlib.pyplot as plt
        from matplotlib.animation import FuncAnimation, PillowWriter

        figure = plt.figure(figsize=_RACE_SIZE)
        ax = figure.add_axes((0.01, 0.01, 0.98, 0.88))
        markers = self._draw_race(ax, fontsize=15)
        shown = self.race_frame

        def frame(number: int) -> tuple[Any, ...]:
            # frame 0 is race_start, not the lap's start, where both markers are at P0
            self.race_frame = (self.race_start + number * RACE_FRAMES // race_frames) % RACE_FRAMES
            self._draw_race_frame(markers)
            return ()

        try:
            animation = FuncAnimation(figure, frame, frames=race_frames)
            animation.save(path, writer=PillowWriter(fps=_RACE_FPS), dpi=_RACE_DPI)
        finally:
            plt.close(figure)
            self.race_frame = shown
