"""Small SVG pictures of curves for notebooks (``_repr_svg_``), drawn without matplotlib.

Pure functions from arrays and lines of text to an SVG document string; the ``_repr_svg_``
methods of :class:`~hermite.HermiteSpline`, :class:`~hermite.ArcLengthTable` and
:class:`~hermite.FrameTable` sample their curve in one vectorized call and hand the samples here.

The picture
    A fixed :data:`WIDTH` x :data:`HEIGHT` pixel document with the same ``viewBox``: the curve
    in a square panel on the left, a bold title and the key numbers as text on the right.
    The drawing is fitted into the panel with a margin, its aspect ratio kept, centred; the
    picture's y axis points up (SVG's points down, so it is flipped).
Dimensions
    2D curves are drawn as they are. 3D curves are drawn in the isometric view from the
    direction ``(1, -1, 1)`` with ``z`` up: on the picture ``x`` runs to the lower right and
    ``y`` to the upper right, both at 30 degrees, and ``z`` straight up (an orthographic view
    of a camera, so not mirrored). Curves of more than three dimensions show their first three
    coordinates that way. A 1D curve is drawn as a graph, its value (up) against its
    parameter (across: ``u`` for a spline, the distance for the tables), each axis fitted on
    its own, since the two have different units.
Robustness
    Coordinates are divided by their largest magnitude before anything else, so curves at
    1e-300 or 1e300 draw like curves at 1, and all-equal points (zero extent) sit at the
    panel's centre. Samples that are not finite are left out. Every coordinate written lies
    in the ``viewBox``, with two decimals; every text is XML-escaped.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Protocol
from xml.sax.saxutils import escape

import numpy as np
import numpy.typing as npt

from hermite._validation import FloatArray

__all__ = [
    "HEIGHT",
    "MARK_EVERY",
    "SAMPLES",
    "WIDTH",
    "SplineLike",
    "curve_picture",
    "distance_marks",
    "extent_text",
    "fit",
    "number",
    "parameter_grid",
    "project",
    "spline_picture",
]

WIDTH, HEIGHT = 420, 240
PANEL = (8.0, 8.0, 232.0, 232.0)  # the drawing's square: left, top, right, bottom
MARGIN = 12.0  # between the panel's edge and the drawing
ARROW = 16.0  # pixels drawn for a unit arrow seen face on; the margin grows by as much
TEXT_LEFT, TEXT_TOP, LINE_STEP, MAX_CHARS = 246.0, 30.0, 18.0, 27
SAMPLES, MARK_EVERY = 240, 20  # the tables' samples by distance, and a dot every 20th
PER_SEGMENT, MAX_SAMPLES, MAX_KNOTS = 32, 1024, 256  # a spline's samples, and knots drawn

_SQRT2, _SQRT6 = float(np.sqrt(2.0)), float(np.sqrt(6.0))
# characters XML 1.0 does not allow: replaced, so that the document always parses
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")
IntArray = npt.NDArray[np.intp]


def number(value: float) -> str:
    """A number written short: integers whole, others to 4 significant digits.

    Examples
    --------
    >>> number(3), number(3.14159), number(-0.0), number(1e300), number(0.000123456)
    ('3', '3.142', '0', '1e+300', '0.0001235')
    """
    if isinstance(value, int | np.integer):
        return str(int(value))
    return f"{float(value) + 0.0:.4g}"


def extent_text(points: FloatArray) -> str:
    """``"extent w x h"``: the widths of the bounding box of ``points`` (m, dim) per axis."""
    with np.errstate(over="ignore"):  # widths past float64 show as inf
        widths = np.max(points, axis=0) - np.min(points, axis=0)
    return "extent " + " x ".join(number(float(w)) for w in widths)


def parameter_grid(n_segments: int, n_knots: int) -> tuple[FloatArray, IntArray]:
    """Parameters ``u`` to sample a spline at, and the indices of its knots among them.

    ``PER_SEGMENT`` (32) samples per segment, fewer when there are many segments so that
    there are at most ``MAX_SAMPLES + 1`` (1025) in all, whole segments each while
    ``n_segments <= MAX_SAMPLES``. The knot indices (``u = 0 .. n_knots - 1``) are empty when
    the knots would be too many to draw (more than ``MAX_KNOTS``, 256) or do not fall on the
    grid.

    Examples
    --------
    >>> u, knots = parameter_grid(2, 3)
    >>> u.size, knots.tolist(), u[knots].tolist()
    (65, [0, 32, 64], [0.0, 1.0, 2.0])
    """
    per = min(PER_SEGMENT, MAX_SAMPLES // max(n_segments, 1))
    if per < 1:
        empty: IntArray = np.empty(0, np.intp)
        return np.linspace(0.0, float(n_segments), MAX_SAMPLES + 1), empty
    u = np.linspace(0.0, float(n_segments), per * n_segments + 1)
    knots = np.arange(n_knots if n_knots <= MAX_KNOTS else 0, dtype=np.intp) * per
    return u, knots


def distance_marks(closed: bool) -> IntArray:
    """Indices of every ``MARK_EVERY``-th of ``SAMPLES + 1`` samples (a loop's end not again)."""
    return np.arange(0, SAMPLES + (0 if closed else 1), MARK_EVERY, dtype=np.intp)


def project(points: FloatArray) -> FloatArray:
    """Picture coordinates (m, 2), y up, of points (m, dim) with ``dim >= 2``.

    2D points are returned as they are; 3D (and the first three coordinates of higher
    dimensions) in the isometric view from ``(1, -1, 1)``: ``x' = (x + y) / sqrt(2)``,
    ``y' = (2 z - x + y) / sqrt(6)``. Keep the coordinates near 1 (the picture divides them by
    their largest magnitude first): the sums would overflow near float64's limit.

    Examples
    --------
    >>> project(np.eye(3)).round(4)  # the x, y and z axes on the picture
    array([[ 0.7071, -0.4082],
           [ 0.7071,  0.4082],
           [ 0.    ,  0.8165]])
    """
    if points.shape[1] == 2:
        return np.array(points, dtype=np.float64)
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    return np.stack([(x + y) / _SQRT2, (2.0 * z - x + y) / _SQRT6], axis=1)


def fit(
    points: FloatArray, box: tuple[float, float, float, float], keep_aspect: bool = True
) -> FloatArray:
    """Pixel coordinates, y down, of finite picture points (m, 2), y up, fitted into ``box``.

    ``box`` is ``(left, top, right, bottom)`` in pixels. The points' bounding box is centred
    in ``box`` and scaled to fill it along one side with the aspect ratio kept
    (``keep_aspect``), or along both sides, each axis on its own; an axis of zero extent sits
    at the centre. Safe for any finite float64 coordinates (no overflow, no NaN).

    Examples
    --------
    >>> fit(np.array([[0.0, 0.0], [2.0, 1.0]]), (0.0, 0.0, 100.0, 100.0))
    array([[  0.,  75.],
           [100.,  25.]])
    """
    low, high = np.min(points, axis=0), np.max(points, axis=0)
    centre, half = low / 2.0 + high / 2.0, high / 2.0 - low / 2.0  # halves: no overflow
    room = np.array([box[2] - box[0], box[3] - box[1]]) / 2.0
    spread = np.where(half > 0.0, half, 1.0)
    if keep_aspect:
        largest = float(half.max())
        spread = np.full(2, largest if largest > 0.0 else 1.0)
        ratios = half / spread  # in [0, 1]: the longer side's is 1, unless all are 0
        with np.errstate(divide="ignore", over="ignore"):  # inf loses to the longer side
            room = np.full(2, np.min(room / ratios))
    offset = (points - centre) / spread * np.where(half > 0.0, room, 0.0)  # |.| <= room
    mid = np.array([box[0] + box[2], box[1] + box[3]]) / 2.0
    result: FloatArray = np.stack([mid[0] + offset[:, 0], mid[1] - offset[:, 1]], axis=1)
    return result


def _coordinates(pixels: FloatArray) -> list[list[float]]:
    """Pixel coordinates as lists, clipped into the ``viewBox`` (only rounding reaches past)."""
    clipped: FloatArray = np.clip(pixels, 0.0, float(max(WIDTH, HEIGHT)))
    clipped[:, 0::2] = np.minimum(clipped[:, 0::2], float(WIDTH))
    clipped[:, 1::2] = np.minimum(clipped[:, 1::2], float(HEIGHT))
    return clipped.tolist()  # type: ignore[no-any-return]


def _text(value: str, cut: bool = True) -> str:
    """``value`` as XML text: disallowed characters replaced, cut to ``MAX_CHARS``, escaped."""
    clean = _NOT_XML.sub("\ufffd", value)
    if cut and len(clean) > MAX_CHARS:
        clean = clean[: MAX_CHARS - 1] + "\u2026"
    return escape(clean)


def _caption(dim: int, parameter_name: str) -> str | None:
    """The grey line that says how the curve is drawn (none for 2D: as it is)."""
    if dim == 1:
        return f"value against {parameter_name}"
    if dim == 3:
        return "isometric view, z up"
    if dim > 3:
        return f"isometric: x, y, z of {dim}"
    return None


def _axes() -> str:
    """The x, y and z axes as the isometric view shows them, a key below the text."""
    origin = np.array([TEXT_LEFT + 14.0, HEIGHT - 22.0])
    tips = origin + 22.0 * project(np.eye(3)) * np.array([1.0, -1.0])
    lines = "".join(f"M{origin[0]:g},{origin[1]:g}L{x:.2f},{y:.2f}" for x, y in tips.tolist())
    labels = "".join(
        f'<text x="{x + 3.0 * dx:.2f}" y="{y + 4.0 * dy + 4.0:.2f}">{name}</text>'
        for (x, y), (dx, dy), name in zip(
            tips.tolist(), np.sign(tips - origin).tolist(), "xyz", strict=True
        )
    )
    return (
        f'<g class="axes" stroke="#6b7280" fill="#6b7280" font-size="10">'
        f'<path fill="none" d="{lines}"/><g stroke="none">{labels}</g></g>'
    )


def curve_picture(
    title: str,
    lines: Sequence[str],
    curve: FloatArray,
    parameters: FloatArray,
    *,
    parameter_name: str = "u",
    marks: IntArray | None = None,
    arrows: FloatArray | None = None,
) -> str:
    """An SVG document: ``curve`` drawn on the left, ``title`` and ``lines`` beside it.

    Parameters
    ----------
    title : str
        The first line of text, in bold (and, with ``lines``, the document's ``<title>``).
    lines : sequence of str
        The key numbers, one line each (cut to 27 characters).
    curve : ndarray, shape (m, dim)
        Samples of the curve, drawn in their order as one polyline (``class="curve"``).
    parameters : ndarray, shape (m,)
        The samples' parameters: the horizontal axis of a 1D curve (unused otherwise).
    parameter_name : str, default "u"
        What the parameters are, for the caption of a 1D picture.
    marks : ndarray of int, shape (k,), optional
        Indices of samples to mark with a dot (``class="marks"``): knots, equal distances.
    arrows : ndarray, shape (k, dim), optional
        Directions drawn as short lines from the marked samples (``class="arrows"``), for
        example the frames' normals; a unit vector seen face on is ``ARROW`` (16) pixels
        long. Not drawn for 1D curves.

    Returns
    -------
    str
        The SVG document (no XML declaration), ``WIDTH`` x ``HEIGHT`` pixels.

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> line = np.array([[0.0, 0.0], [1.0, 2.0]])
    >>> svg = curve_picture("Line <1>", ["length 2.236"], line, np.array([0.0, 1.0]))
    >>> root = ET.fromstring(svg)
    >>> root.tag, root.get("viewBox")
    ('{http://www.w3.org/2000/svg}svg', '0 0 420 240')
    >>> [t.text for t in root.iter("{http://www.w3.org/2000/svg}text")]
    ['Line <1>', 'length 2.236']
    """
    dim = curve.shape[1]
    marked: IntArray = np.empty(0, np.intp) if marks is None else np.asarray(marks, np.intp)
    finite = np.isfinite(curve).all(axis=1) & np.isfinite(parameters)
    keep = finite[marked]
    position = np.cumsum(finite) - 1  # where each kept sample lands among the kept ones
    values = curve[finite]
    if dim == 1:
        planar = np.stack([parameters[finite], values[:, 0]], axis=1)
    else:  # divided by the largest magnitude first: the projection's sums cannot overflow
        largest = float(np.abs(values).max()) if values.size else 0.0
        planar = project(values / largest if largest > 0.0 else values)
    draw_arrows = arrows is not None and dim > 1
    inset = MARGIN + (ARROW if draw_arrows else 0.0)
    box = (PANEL[0] + inset, PANEL[1] + inset, PANEL[2] - inset, PANEL[3] - inset)
    pixels = fit(planar, box, keep_aspect=dim > 1) if planar.shape[0] else planar
    dots = pixels[position[marked[keep]]]
    text = [title, *lines]
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" '
        f'viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">',
        f"<title>{_text(', '.join(text), cut=False)}</title>",
        f'<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>',
        f'<rect x="{PANEL[0]:g}" y="{PANEL[1]:g}" width="{PANEL[2] - PANEL[0]:g}" '
        f'height="{PANEL[3] - PANEL[1]:g}" fill="#f5f6f8" stroke="#d8dbe0"/>',
        '<polyline class="curve" fill="none" stroke="#1f5fa8" stroke-width="1.6" '
        'stroke-linejoin="round" points="'
        + " ".join(f"{x:.2f},{y:.2f}" for x, y in _coordinates(pixels))
        + '"/>',
    ]
    if draw_arrows and arrows is not None and dots.shape[0]:
        directions = np.asarray(arrows, np.float64)[keep]
        directions = np.where(np.isfinite(directions), directions, 0.0)
        tips = dots + ARROW * project(directions) * np.array([1.0, -1.0])
        path = "".join(
            f"M{a:.2f},{b:.2f}L{c:.2f},{d:.2f}"
            for a, b, c, d in _coordinates(np.concatenate([dots, tips], axis=1))
        )
        parts.append(f'<path class="arrows" fill="none" stroke="#e07b00" d="{path}"/>')
    if dots.shape[0]:
        circles = "".join(
            f'<circle cx="{x:.2f}" cy="{y:.2f}" r="2.4"/>' for x, y in _coordinates(dots)
        )
        parts.append(f'<g class="marks" fill="#c0392b">{circles}</g>')
    if dim >= 3:  # the view's axes, in the text column
        parts.append(_axes())
    caption = _caption(dim, parameter_name)
    parts.append('<g class="facts">')
    for k, line in enumerate([*text, *([] if caption is None else [caption])]):
        style = ' font-weight="bold" font-size="13"' if k == 0 else ""
        if caption is not None and k == len(text):
            style = ' fill="#6b7280"'
        y = TEXT_TOP + LINE_STEP * k + (6.0 if k else 0.0)
        parts.append(f'<text x="{TEXT_LEFT:g}" y="{y:.1f}"{style}>{_text(line)}</text>')
    parts.append("</g>\n</svg>")
    return "\n".join(parts)


class SplineLike(Protocol):
    """What :func:`spline_picture` reads of a spline: public attributes only."""

    @property
    def points(self) -> FloatArray:
        """The points the curve passes through, (n, dim)."""

    @property
    def coefficients(self) -> FloatArray:
        """Ascending power-basis coefficients per segment, (n_segments, 4, dim)."""

    @property
    def closed(self) -> bool:
        """Whether the curve loops."""


def spline_picture(spline: SplineLike) -> str:
    """The picture of a :class:`~hermite.HermiteSpline`: its ``_repr_svg_``.

    The curve sampled on :func:`parameter_grid` from its power-basis coefficients (one
    vectorized Horner sum; the end sample is the last point, exactly), its points as dots,
    and the numbers: points, segments, dim, closed and the points' extent per axis. A 1D
    spline is drawn against its parameter: ``u``, or ``x`` on a spline with ``knots``.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> svg = spline_picture(catmull_rom([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]))
    >>> "segments 2" in svg and svg.count("<circle") == 3
    True
    """
    points, coefficients = spline.points, spline.coefficients
    n_segments, dim = coefficients.shape[0], points.shape[1]
    u, marks = parameter_grid(n_segments, points.shape[0])
    index = np.minimum(u.astype(np.intp), n_segments - 1)  # u >= 0: truncation is floor
    t = (u - index)[:, np.newaxis]
    a = coefficients[index]
    with np.errstate(over="ignore", invalid="ignore"):  # not finite: left out of the picture
        curve = ((a[:, 3] * t + a[:, 2]) * t + a[:, 1]) * t + a[:, 0]
    curve[-1] = points[0] if spline.closed else points[-1]
    knots = getattr(spline, "knots", None)  # a spline with knots takes x, not u
    parameters = u if knots is None else knots[index] + t[:, 0] * np.diff(knots)[index]
    lines = [
        f"points {points.shape[0]}",
        f"segments {n_segments}",
        f"dim {dim}",
        f"closed {spline.closed}",
        extent_text(points),
    ]
    name = "u" if knots is None else "x"
    return curve_picture(
        "HermiteSpline", lines, curve, parameters, parameter_name=name, marks=marks
    )
