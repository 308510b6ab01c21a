"""The interactive explainer: an editable 2D Hermite spline in a matplotlib window.

``python -m hermite demo`` opens it; ``python -m hermite demo --save DIR`` (or any run on a
machine with no display) writes it to image files instead. Every number and curve on screen
comes from the library: the spline is a :class:`~hermite.HermiteSpline` through the points and
tangents being edited, the basis plot is :func:`~hermite.hermite_basis`, and the arc-length
readout compares a chord :class:`~hermite.ArcLengthTable` with a certified one.

Drag a control point (black) or a tangent handle (orange, at ``P + T / 3``, where a Bezier
handle would be); double-click to add a point on the nearest segment, right-click a point to
delete it. Check boxes toggle the points, handles, velocity vectors and table samples; the ``t``
slider reads out ``P(t)``, ``P'(t)`` and ``|P'(t)|`` and marks the local ``t`` on the basis plot;
the samples slider sets the chord table and reads out its errors against a certified one; two
markers race, by equal steps of ``t`` and of distance.

Needs matplotlib (``pip install 'hermite[demo]'``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib as mpl
import numpy as np

from hermite.arclength import ArcLengthTable
from hermite.basis import hermite_basis
from hermite.closest import closest_parameter
from hermite.spline import HermiteSpline

if TYPE_CHECKING:
    from matplotlib.backend_bases import Event
    from matplotlib.figure import Figure

    from hermite._validation import FloatArray

__all__ = [
    "DEFAULT_POINTS",
    "SAVED_FILES",
    "TOGGLES",
    "Explainer",
    "distance_error",
    "has_display",
]

# The opening curve: a hook and a long straight run, so that uniform t visibly changes speed.
DEFAULT_POINTS = np.array([[0.0, 0.0], [1.5, 2.5], [3.5, 2.8], [4.0, 0.8], [8.0, 1.5]])
DEFAULT_POINTS.flags.writeable = False

# Check-box labels, in the order they are drawn.
TOGGLES = ("control points", "tangent handles", "velocity vectors", "table samples")

# The files Explainer.save writes into its directory, in the order it writes them.
SAVED_FILES = ("explainer.png", "explainer-toggled.png", "race.gif")

PICK_RADIUS = 10.0  # pixels: how close a press must be to grab a point or a handle
RACE_FRAMES = 120  # frames per lap of the race between uniform t and uniform distance
_CURVE_SAMPLES = 100  # points drawn per segment
_ARROWS_PER_SEGMENT = 4
_TRAIL = 6  # earlier frames shown behind each racing marker
_ERROR_SAMPLES = 400  # distances per segment at which the distance error is measured
_REFERENCE_TOLERANCE = 1e-12


def central_difference_tangents(points: FloatArray) -> FloatArray:
    """Uniform Catmull-Rom tangents per point, one-sided at the ends: the demo's defaults."""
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


def has_display() -> bool:
    """Whether a matplotlib window can open here (a GUI backend and, on Linux, a display)."""
    if mpl.get_backend().lower() in {"agg", "pdf", "ps", "svg", "cairo", "template"}:
        return False
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


class Explainer:
    """The explainer's figure, its widgets and the spline being edited.

    Parameters
    ----------
    points : array_like, shape (n, 2), optional
        Starting control points, at least 2; :data:`DEFAULT_POINTS` by default.
    tangents : array_like, shape (n, 2), optional
        Starting tangents, one per point; uniform Catmull-Rom tangents by default.
    samples_per_segment : int
        Starting value of the chord table's samples slider (1 to 64).

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure; its canvas delivers the mouse events that edit the curve.
    spline : HermiteSpline
        The curve as currently edited (rebuilt after every edit).
    chord : ArcLengthTable
        The chord table with the slider's samples per segment.
    reference : ArcLengthTable
        A certified table (tolerance ``1e-12``) that the readout measures the chord table
        against.

    Examples
    --------
    >>> explainer = Explainer()
    >>> explainer.spline.n_segments, explainer.chord.samples_per_segment
    (4, 10)
    >>> explainer.set_samples(64)  # what dragging the samples slider does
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
    ) -> None:
        import matplotlib.pyplot as plt
        from matplotlib.widgets import CheckButtons, Slider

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
        self.visible = dict.fromkeys(TOGGLES, True)
        self.race_frame = 0
        self._drag: tuple[str, int] | None = None

        self.figure: Figure = plt.figure(figsize=(13.0, 8.0))
        if self.figure.canvas.manager is not None:  # None on non-interactive backends
            self.figure.canvas.manager.set_window_title("hermite: Hermite splines, interactively")
        self.ax = self.figure.add_axes((0.04, 0.30, 0.56, 0.64))
        self.ax_basis = self.figure.add_axes((0.67, 0.68, 0.30, 0.26))
        self.ax_naive = self.figure.add_axes((0.65, 0.31, 0.16, 0.27))
        self.ax_arc = self.figure.add_axes((0.82, 0.31, 0.16, 0.27))
        checks_ax = self.figure.add_axes((0.04, 0.03, 0.16, 0.20))
        t_ax = self.figure.add_axes((0.30, 0.17, 0.30, 0.03))
        samples_ax = self.figure.add_axes((0.30, 0.11, 0.30, 0.03))

        self._build_curve_artists()
        self._build_basis_plot()
        self.race_markers = self._build_race(self.ax_naive, self.ax_arc)
        self.checks = CheckButtons(checks_ax, list(TOGGLES), [True] * len(TOGGLES))
        self.checks.on_clicked(self._toggle)
        self.t_slider = Slider(t_ax, "t", 0.0, 1.0, valinit=0.5)
        self.t_slider.on_changed(lambda _: self._redraw(self._update_marker))
        self.samples_slider = Slider(
            samples_ax, "samples / segment", 1, 64, valinit=samples_per_segment, valstep=1
        )
        self.samples_slider.on_changed(lambda _: self._redraw(self._update_table))
        self.readout = self.figure.text(0.65, 0.03, "", family="monospace", fontsize=9, va="bottom")
        self.ax.set_xlabel(
            "drag points and handles; double-click adds a point, right-click deletes one"
        )
        canvas = self.figure.canvas
        canvas.mpl_connect("button_press_event", self._on_press)
        canvas.mpl_connect("motion_notify_event", self._on_motion)
        canvas.mpl_connect("button_release_event", self._on_release)
        self.refresh()

    # ----------------------------------------------------------------------------- drawing
    def _build_curve_artists(self) -> None:
        ax = self.ax
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title("P(t) = h1(t) P0 + h2(t) T0 + h3(t) P1 + h4(t) T1 on each segment")
        (self.curve_line,) = ax.plot([], [], color="tab:blue", linewidth=2.0, zorder=2)
        (self.handle_lines,) = ax.plot([], [], color="tab:orange", linewidth=1.0, zorder=3)
        (self.handle_dots,) = ax.plot(
            [], [], "o", color="tab:orange", markersize=7, zorder=5, label="tangent handles P + T/3"
        )
        (self.point_dots,) = ax.plot(
            [], [], "o", color="black", markersize=8, zorder=6, label="control points"
        )
        (self.sample_dots,) = ax.plot(
            [], [], "|", color="tab:green", markersize=8, zorder=4, label="table samples"
        )
        self.velocity_arrows = self._draw_arrows(np.zeros((1, 2)), np.zeros((1, 2)))
        (self.marker,) = ax.plot([], [], "D", color="tab:red", markersize=9, zorder=7)
        ax.legend(loc="upper left", fontsize=8)

    def _draw_arrows(self, where: FloatArray, velocity: FloatArray) -> Any:
        # a quiver's arrow count is fixed when it is made, so each redraw makes a new one
        return self.ax.quiver(
            where[:, 0], where[:, 1], velocity[:, 0], velocity[:, 1],
            angles="xy", scale_units="xy", scale=4.0, color="tab:purple", width=0.003, zorder=3,
            label="velocity P'(t) / 4",
        )  # fmt: skip

    def _build_basis_plot(self) -> None:
        ax = self.ax_basis
        t = np.linspace(0.0, 1.0, 201)
        for j, values in enumerate(hermite_basis(t).T):
            ax.plot(t, values, label=f"h{j + 1}")
        self.basis_cursor = ax.axvline(0.5, color="tab:red", linewidth=1.0)
        (self.basis_dots,) = ax.plot([], [], "o", color="tab:red", markersize=4)
        ax.set_title("Hermite basis on one segment", fontsize=10)
        ax.set_xlabel("local t", fontsize=8)
        ax.legend(fontsize=7, ncol=4, loc="upper center")
        ax.set_ylim(-0.25, 1.25)
        ax.tick_params(labelsize=7)

    @staticmethod
    def _build_race(ax_naive: Any, ax_arc: Any) -> dict[str, tuple[Any, Any, Any]]:
        """The two race panels: the curve (drawn by refresh), a marker and its trail each."""
        markers = {}
        for ax, name, title in (
            (ax_naive, "naive", "equal steps of t"),
            (ax_arc, "arc", "equal steps of distance"),
        ):
            ax.set_title(title, fontsize=9)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xticks([])
            ax.set_yticks([])
            (line,) = ax.plot([], [], color="0.6")
            (trail,) = ax.plot([], [], ".", color="tab:red", alpha=0.35, markersize=5)
            (dot,) = ax.plot([], [], "o", color="tab:red", markersize=7)
            markers[name] = (line, dot, trail)
        return markers

    # ------------------------------------------------------------------------------ state
    @property
    def n_segments(self) -> int:
        """Number of segments of the curve being edited."""
        return len(self.points) - 1

    @property
    def handles(self) -> FloatArray:
        """Tangent handle positions ``P + T / 3``, shape ``(n, 2)``."""
        return self.points + self.tangents / 3.0

    @property
    def t(self) -> float:
        """The ``t`` slider's value, a global parameter in ``[0, n_segments]``."""
        return float(self.t_slider.val)

    @property
    def samples_per_segment(self) -> int:
        """The samples slider's value."""
        return int(self.samples_slider.val)

    def set_samples(self, samples_per_segment: int) -> None:
        """Move the samples slider (its callback rebuilds the chord table and the readout)."""
        self.samples_slider.set_val(samples_per_segment)

    def _redraw(self, update: Any) -> None:
        # one draw per user action: on a non-interactive canvas draw_idle draws at once
        update()
        self.figure.canvas.draw_idle()

    def refresh(self, rescale: bool = True) -> None:
        """Rebuild the spline and tables from the edited points and redraw everything.

        ``rescale=False`` keeps the main view's limits, so a point being dragged stays under
        the mouse.
        """
        self._redraw(lambda: self._rebuild(rescale))

    def _rebuild(self, rescale: bool) -> None:
        view = self.ax.get_xlim(), self.ax.get_ylim()
        self.spline = HermiteSpline(self.points, self.tangents)
        self.reference = ArcLengthTable(self.spline, tolerance=_REFERENCE_TOLERANCE)
        u = np.linspace(0.0, self.n_segments, _CURVE_SAMPLES * self.n_segments + 1)
        curve = self.spline(u)
        self.curve_line.set_data(*curve.T)
        self.point_dots.set_data(*self.points.T)
        handles = self.handles
        self.handle_dots.set_data(*handles.T)
        pairs = np.stack([self.points, handles, np.full_like(handles, np.nan)], axis=1)
        self.handle_lines.set_data(*pairs.reshape(-1, 2).T)
        arrow_u = np.linspace(0.0, self.n_segments, _ARROWS_PER_SEGMENT * self.n_segments + 1)
        self.velocity_arrows.remove()
        self.velocity_arrows = self._draw_arrows(self.spline(arrow_u), self.spline(arrow_u, nu=1))
        for line, *_ in self.race_markers.values():
            line.set_data(*curve.T)
        for ax in (self.ax, self.ax_naive, self.ax_arc):
            ax.relim()
            ax.autoscale()
        if not rescale:  # new artists would widen the view on the next draw
            self.ax.set_xlim(view[0])
            self.ax.set_ylim(view[1])
        self.t_slider.valmax = float(self.n_segments)
        self.t_slider.ax.set_xlim(0.0, self.n_segments)
        if self.t > self.n_segments:
            self.t_slider.set_val(float(self.n_segments))
        self._apply_visibility()
        self._update_table()
        self._update_marker()
        self.show_race_frame()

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

    def _apply_visibility(self) -> None:
        show = self.visible
        self.point_dots.set_visible(show["control points"])
        for artist in (self.handle_dots, self.handle_lines):
            artist.set_visible(show["tangent handles"])
        self.velocity_arrows.set_visible(show["velocity vectors"])
        self.sample_dots.set_visible(show["table samples"])

    def _toggle(self, label: str | None) -> None:
        if label is not None:
            self.visible[label] = not self.visible[label]
            self._redraw(self._apply_visibility)

    # ------------------------------------------------------------------------------- race
    def race_parameters(self, frame: int | None = None) -> tuple[float, float]:
        """Parameters ``(u_naive, u_arc)`` of the two racing markers at ``frame``.

        The naive marker is at ``t = frame / RACE_FRAMES * n_segments``; the other is at the
        parameter of distance ``frame / RACE_FRAMES * length`` (certified table).
        """
        naive, arc = self._race_parameters(np.array(self.race_frame if frame is None else frame))
        return float(naive), float(arc)

    def _race_parameters(self, frames: Any) -> tuple[FloatArray, FloatArray]:
        phase = (np.asarray(frames, dtype=float) % RACE_FRAMES) / RACE_FRAMES
        return phase * self.n_segments, self.reference.param_at(phase * self.reference.length)

    def show_race_frame(self, markers: dict[str, tuple[Any, Any, Any]] | None = None) -> None:
        """Draw the two markers (of the main figure, or of ``markers``) at the race frame.

        Each trails dots at its last few frames' places, so its speed shows in a still image.
        """
        frames = np.arange(max(0, self.race_frame - _TRAIL), self.race_frame + 1)
        for name, u in zip(("naive", "arc"), self._race_parameters(frames), strict=True):
            places = self.spline(u)
            _, dot, trail = (self.race_markers if markers is None else markers)[name]
            dot.set_data(places[-1:, 0], places[-1:, 1])
            trail.set_data(places[:-1, 0], places[:-1, 1])

    def advance(self) -> None:
        """Move the race on one frame (the animation timer calls this)."""
        self.race_frame = (self.race_frame + 1) % RACE_FRAMES
        self._redraw(self.show_race_frame)

    # ----------------------------------------------------------------------------- events
    def _nearest(self, kind: str, event: Any) -> int | None:
        """Index of the point or handle within PICK_RADIUS pixels of the event, if any."""
        if not self.visible["control points" if kind == "point" else "tangent handles"]:
            return None
        where = self.points if kind == "point" else self.handles
        pixels = self.ax.transData.transform(where)
        gaps = np.hypot(pixels[:, 0] - event.x, pixels[:, 1] - event.y)
        index = int(np.argmin(gaps))
        return index if gaps[index] <= PICK_RADIUS else None

    def _on_press(self, event: Event) -> None:
        mouse: Any = event
        if mouse.inaxes is not self.ax or mouse.xdata is None:
            return
        if mouse.dblclick:
            self.insert_point(np.array([mouse.xdata, mouse.ydata]))
            return
        point = self._nearest("point", mouse)
        if mouse.button == 3:
            if point is not None:
                self.delete_point(point)
            return
        if mouse.button == 1:
            handle = self._nearest("handle", mouse)
            # handles win ties: a zero tangent puts its handle on its point
            if handle is not None:
                self._drag = ("handle", handle)
            elif point is not None:
                self._drag = ("point", point)

    def _on_motion(self, event: Event) -> None:
        mouse: Any = event
        if self._drag is None or mouse.inaxes is not self.ax or mouse.xdata is None:
            return
        kind, index = self._drag
        where = np.array([mouse.xdata, mouse.ydata])
        if kind == "point":
            self.points[index] = where
        else:
            self.tangents[index] = 3.0 * (where - self.points[index])
        self.refresh(rescale=False)

    def _on_release(self, event: Event) -> None:
        self._drag = None

    def insert_point(self, where: FloatArray) -> int:
        """Add a point at ``where``, between the ends of the segment nearest to it.

        Its tangent is the uniform Catmull-Rom one, half the chord between its new neighbours
        (one-sided at an end). Returns the new point's index.
        """
        nearest = float(closest_parameter(self.spline, where))
        segment = min(int(nearest), self.n_segments - 1)
        index = segment + 1
        self.points = np.insert(self.points, index, where, axis=0)
        tangent = (self.points[index + 1] - self.points[index - 1]) / 2
        self.tangents = np.insert(self.tangents, index, tangent, axis=0)
        self.refresh()
        return index

    def delete_point(self, index: int) -> None:
        """Remove point ``index``; a curve keeps at least two points."""
        if len(self.points) > 2:
            self.points = np.delete(self.points, index, axis=0)
            self.tangents = np.delete(self.tangents, index, axis=0)
            self.refresh()

    # ------------------------------------------------------------------------------ output
    def start_animation(self, interval_ms: int = 40) -> Any:
        """Start a timer that advances the race (keep the returned timer referenced)."""
        timer = self.figure.canvas.new_timer(interval=interval_ms)
        timer.add_callback(self.advance)
        timer.start()
        return timer

    def save(self, directory: str | Path, race_frames: int = RACE_FRAMES) -> list[Path]:
        """Write the explainer to ``directory`` (created with its parents if missing).

        The files are ``SAVED_FILES``, two PNGs and the race as a GIF:
        ``explainer.png`` is the figure as it opens; ``explainer-toggled.png`` has the handles
        and velocity vectors hidden and the table at 4 samples per segment; ``race.gif`` plays
        ``race_frames`` frames of the two markers. Returns the paths written.
        """
        import matplotlib.pyplot as plt
        from matplotlib.animation import FuncAnimation, PillowWriter

        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written = [out / name for name in SAVED_FILES]
        self.figure.savefig(written[0], dpi=90)
        visible, samples = dict(self.visible), self.samples_per_segment
        for label in ("tangent handles", "velocity vectors"):
            if self.visible[label]:
                self.checks.set_active(TOGGLES.index(label))
        self.set_samples(4)
        self.figure.savefig(written[1], dpi=90)
        for label, shown in visible.items():
            if self.visible[label] != shown:
                self.checks.set_active(TOGGLES.index(label))
        self.set_samples(samples)

        # the race alone, in a small figure of its own: a GIF of the whole window is slow to write
        race_figure, (ax_naive, ax_arc) = plt.subplots(1, 2, figsize=(6.0, 3.0))
        markers = self._build_race(ax_naive, ax_arc)
        for line, *_ in markers.values():
            line.set_data(*self.curve_line.get_data())
        for ax in (ax_naive, ax_arc):
            ax.relim()
            ax.autoscale_view()
        start = self.race_frame

        def frame(number: int) -> tuple[Any, ...]:
            self.race_frame = number * RACE_FRAMES // race_frames
            self.show_race_frame(markers)
            return ()

        animation = FuncAnimation(race_figure, frame, frames=race_frames)
        animation.save(written[2], writer=PillowWriter(fps=25), dpi=80)
        plt.close(race_figure)
        self.race_frame = start
        self.show_race_frame()
        return written
