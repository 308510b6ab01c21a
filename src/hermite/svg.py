"""SVG path data in: a vector editor's ``<path d="...">`` as 2D Hermite splines (``hermite[svg]``).

:func:`from_svg_path` turns path data into one :class:`~hermite.HermiteSpline` per subpath,
:func:`read_svg` every ``<path>`` of an SVG file, with its transforms and units applied;
:meth:`HermiteSpline.to_svg_path <hermite.HermiteSpline.to_svg_path>` writes it back (that
direction needs no extra). Coordinates are SVG user units, with SVG's y axis pointing down:
flip y (``points * [1, -1]``) for a y-up world, nothing is flipped here.

How a ``d`` string is read
--------------------------
`svgelements <https://github.com/meerk40t/svgelements>`_ reads the geometry: absolute
coordinates of the relative commands, the endpoint-to-centre conversion of elliptical arcs and
their cubic pieces. It stops without a word at the first character it cannot read, though, and
accepts some strings the SVG grammar does not, so hermite first checks the whole string
against the SVG path grammar and reports the index of the first error. Two rules are
hermite's own, from the SVG specification, where svgelements differs: a smooth ``S`` (``T``)
reflects the previous control point only after a ``C`` or ``S`` (``Q`` or ``T``), otherwise
its first control point is the current point; and the arc parameter rules of the
specification's "out-of-range parameters" section (an arc to its own start point is left
out, a zero radius makes a straight line, negative radii count by their size, radii too
small to reach the end point are scaled up, the rotation is taken modulo 360 degrees).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from typing import IO, Any, NamedTuple, NoReturn

import numpy as np

try:
    import svgelements
except ImportError as error:  # the optional extra
    raise ImportError(
        "hermite.svg reads SVG path data with svgelements, which is not installed: "
        "pip install 'hermite[svg]'"
    ) from error

from hermite._bezier import svg_number
from hermite._validation import (
    SPLINE_OUT_OF_RANGE,
    FloatArray,
    SplineOutOfRange,
    as_real,
    check_choice,
)
from hermite.spline import HermiteSpline

__all__ = ["DEFAULT_ARC_TOLERANCE", "SvgPath", "from_svg_path", "read_svg", "to_svg_path"]

DEFAULT_ARC_TOLERANCE = 1e-6
"""The default ``arc_tolerance`` of :func:`from_svg_path`, in user units (pixels, usually)."""

# Each command's arguments: c a coordinate, n a number, f a flag (0 or 1).
_ARGUMENTS = {
    "M": "cc", "L": "cc", "H": "c", "V": "c", "C": "cccccc", "S": "cccc", "Q": "cccc",
    "T": "cc", "A": "nnnffcc", "Z": "",
}  # fmt: skip
_WSP = "\x20\x09\x0a\x0c\x0d"
_SPACE = re.compile(f"[{_WSP}]*")
_COMMA_SPACE = re.compile(f"[{_WSP}]*,?[{_WSP}]*")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_FLAG = re.compile("[01]")
_MAX_ARC_PIECES = 4096
_SAMPLES = np.linspace(0.0, 1.0, 65)  # where a cubic piece's distance to its arc is measured
_BERNSTEIN = np.stack(
    [(1 - _SAMPLES) ** 3, 3 * _SAMPLES * (1 - _SAMPLES) ** 2, 3 * _SAMPLES**2 * (1 - _SAMPLES),
     _SAMPLES**3], axis=1,
)  # fmt: skip

Command = tuple[int, str, list[float]]  # index in `d`, letter, arguments


def _fail(d: str, index: int, problem: str) -> NoReturn:
    shown = d[max(0, index - 12) : index + 12]
    raise ValueError(f"`d` is not valid SVG path data at index {index}: {problem} (near {shown!r})")


def _skip(pattern: re.Pattern[str], d: str, index: int) -> int:
    """The index after the separator (maybe empty) that ``pattern`` matches at ``index``."""
    match = pattern.match(d, index)
    return index if match is None else match.end()


def _commands(d: str) -> list[Command]:
    """The commands of ``d`` with their arguments, checked against the SVG path grammar.

    An implicit repetition (``L 1 2 3 4``) becomes one command per argument group; the pairs
    after a moveto are linetos (``L``, or ``l`` after ``m``).
    """
    found: list[Command] = []
    index = _skip(_SPACE, d, 0)
    while index < len(d):
        letter = d[index]
        kinds = _ARGUMENTS.get(letter.upper())
        if kinds is None:
            problem = f"expected a command letter (MLHVCSQTAZ, or lower case), got {letter!r}"
            _fail(d, index, problem)
        if not found and letter not in "Mm":
            _fail(d, index, f"path data must begin with a moveto (M or m), got {letter!r}")
        start, index = index, _skip(_SPACE, d, index + 1)
        while True:
            arguments: list[float] = []
            for k, kind in enumerate(kinds):
                if k:
                    index = _skip(_COMMA_SPACE, d, index)
                match = (_FLAG if kind == "f" else _NUMBER).match(d, index)
                if match is None:
                    wanted = "a flag (0 or 1)" if kind == "f" else "a number"
                    got = repr(d[index]) if index < len(d) else "the end"
                    _fail(d, index, f"expected {wanted} for {letter!r}, got {got}")
                value = float(match.group())
                if not math.isfinite(value):
                    _fail(d, index, f"{match.group()!r} is outside the float64 range")
                arguments.append(value)
                index = match.end()
            found.append((start, letter, arguments))
            if not kinds:
                index = _skip(_SPACE, d, index)
                break
            after = _skip(_COMMA_SPACE, d, index)
            if _NUMBER.match(d, after) is None:
                if "," in d[index:after]:
                    _fail(d, after, f"expected a number after ',' in {letter!r}")
                index = after
                break
            start, index = index, after  # the command repeats with a new argument group
            if letter in "Mm":
                letter = "l" if letter == "m" else "L"
    return found


def _canonical(commands: list[Command]) -> str:
    """The commands spelled for svgelements: one letter per group, exact numbers, arcs fixed."""
    words = []
    for _, letter, arguments in commands:
        if letter in "Aa":  # the specification's out-of-range rules for radii and rotation
            rx, ry, rotation, *rest = arguments
            arguments = [abs(rx), abs(ry), rotation % 360.0, *rest]
        words.append(letter)
        words.extend(svg_number(x) for x in arguments)
    return " ".join(words)


def _xy(point: Any) -> FloatArray:
    return np.array([point.x, point.y], dtype=np.float64)


def _line(start: FloatArray, end: FloatArray) -> FloatArray:
    return np.stack([start, (2.0 * start + end) / 3.0, (start + 2.0 * end) / 3.0, end])


def _quadratic(start: FloatArray, control: FloatArray, end: FloatArray) -> FloatArray:
    """The same curve as a cubic (degree elevation)."""
    return np.stack([start, start + 2.0 / 3.0 * (control - start),
                     end + 2.0 / 3.0 * (control - end), end])  # fmt: skip


def _arc_deviation(arc: Any, control: FloatArray) -> float:
    """Largest distance from cubic pieces (k, 4, 2) to the ellipse of ``arc``, at 65 points each.

    Each point's nearest point of the ellipse is found by Newton's method on the ellipse's
    parameter, in the ellipse's own axes.
    """
    a, b = float(arc.rx), float(arc.ry)
    rotation = float(arc.get_rotation())
    cos_r, sin_r = math.cos(rotation), math.sin(rotation)
    offset = np.einsum("sj,kjd->ksd", _BERNSTEIN, control) - _xy(arc.center)
    qx = cos_r * offset[..., 0] + sin_r * offset[..., 1]
    qy = -sin_r * offset[..., 0] + cos_r * offset[..., 1]
    t = np.arctan2(qy / b, qx / a)
    for _ in range(6):
        cos_t, sin_t = np.cos(t), np.sin(t)
        slope = (b * b - a * a) * sin_t * cos_t + a * qx * sin_t - b * qy * cos_t
        curvature = (b * b - a * a) * (cos_t**2 - sin_t**2) + a * qx * cos_t + b * qy * sin_t
        t = t - slope / curvature
    return float(np.hypot(a * np.cos(t) - qx, b * np.sin(t) - qy).max())


def _arc_pieces(arc: Any, n: int) -> FloatArray:
    pieces = arc.as_cubic_curves(n)
    return np.array([[_xy(c.start), _xy(c.control1), _xy(c.control2), _xy(c.end)]
                     for c in pieces])  # fmt: skip


def _arc(arc: Any, tolerance: float, d: str, index: int) -> FloatArray:
    """The fewest equal cubic pieces of ``arc`` within ``tolerance`` of it, (k, 4, 2)."""
    low, high = 0, max(1, math.ceil(abs(arc.sweep) / (math.pi / 2.0)))
    while (error := _arc_deviation(arc, pieces := _arc_pieces(arc, high))) > tolerance:
        if high >= _MAX_ARC_PIECES:
            raise ValueError(
                f"`arc_tolerance` {tolerance:g} is out of float64's reach for the arc at index "
                f"{index} of `d`: {_MAX_ARC_PIECES} cubics still deviate from it by "
                f"{error:.3g} (rounding at its size is about {1e-15 * max(arc.rx, arc.ry):.1g})"
            )
        low, high = high, 2 * high
    while high - low > 1:  # bisect for the fewest pieces
        middle = (low + high) // 2
        candidate = _arc_pieces(arc, middle)
        if _arc_deviation(arc, candidate) <= tolerance:
            high, pieces = middle, candidate
        else:
            low = middle
    return pieces


def _subpaths(d: str, tolerance: float) -> list[tuple[FloatArray, bool, int]]:
    """Bezier control points (k, 4, 2), closed flag and index in ``d`` of every subpath."""
    commands = _commands(d)
    segments = list(svgelements.Path(_canonical(commands))) if commands else []
    if len(segments) != len(commands):  # one segment per command group
        raise RuntimeError(f"svgelements read {len(segments)} segments for {len(commands)}")
    found: list[tuple[FloatArray, bool, int]] = []
    current: list[FloatArray] = []
    begin = 0
    previous = "M"
    reflected = np.zeros(2)  # the control point a following S or T reflects

    def finish(closed: bool) -> None:
        if current:
            control = np.stack(current)
            if closed and len(current) == 1:  # a closed spline needs two segments: halve it
                p0, p1, p2, p3 = control[0]
                p01, p12, p23 = (p0 + p1) / 2, (p1 + p2) / 2, (p2 + p3) / 2
                p012, p123 = (p01 + p12) / 2, (p12 + p23) / 2
                mid = (p012 + p123) / 2
                control = np.array([[p0, p01, p012, mid], [mid, p123, p23, p3]])
            found.append((control, closed, begin))
        current.clear()

    for (index, letter, arguments), segment in zip(commands, segments, strict=True):
        kind = letter.upper()
        if kind == "M":
            finish(closed=False)
            begin = index
        elif kind == "Z":
            start, end = _xy(segment.start), _xy(segment.end)
            if not np.array_equal(start, end):
                current.append(_line(start, end))
            finish(closed=True)
            begin = index
        else:
            start, end = _xy(segment.start), _xy(segment.end)
            if kind in "LHV":
                current.append(_line(start, end))
            elif kind in "CS":
                second = _xy(segment.control2)
                if kind == "C":
                    first = _xy(segment.control1)
                else:
                    first = 2.0 * start - reflected if previous in "CS" else start
                current.append(np.stack([start, first, second, end]))
                reflected = second
            elif kind in "QT":
                if kind == "Q":
                    control = _xy(segment.control)
                else:
                    control = 2.0 * start - reflected if previous in "QT" else start
                current.append(_quadratic(start, control, end))
                reflected = control
            elif not np.array_equal(start, end):  # an arc; one to its start point is omitted
                if arguments[0] == 0.0 or arguments[1] == 0.0:
                    current.append(_line(start, end))
                else:
                    current.extend(_arc(segment, tolerance, d, index))
        previous = kind
    finish(closed=False)
    return found


def from_svg_path(
    d: str,
    *,
    arc_tolerance: float = DEFAULT_ARC_TOLERANCE,
    out_of_range: SplineOutOfRange = "error",
) -> list[HermiteSpline]:
    """The splines of SVG path data: one 2-D :class:`~hermite.HermiteSpline` per subpath.

    Every command of the SVG path grammar is read, absolute and relative: ``M``, ``L``,
    ``H``, ``V``, ``C``, ``S``, ``Q``, ``T``, ``A`` and ``Z``. Each drawing command gives
    cubic segments: a cubic as it is, a line or a quadratic exactly (a line's handles at a
    third and two thirds of it, a quadratic by degree elevation), an elliptical arc as the
    fewest equal pieces (in its ellipse's parameter) within ``arc_tolerance`` of it. A
    subpath ends at the next moveto or at a ``Z``; one closed by ``Z`` becomes a closed
    spline, with a straight segment back to its first point unless it ends there already.
    Segment ``k`` of a subpath is the spline's parameter interval ``[k, k + 1]``.

    Parameters
    ----------
    d : str
        The ``d`` attribute of an SVG ``<path>``, in user units (pixels unless the document
        scales them). SVG's y axis points down: flip y for a y-up world.
    arc_tolerance : float, default 1e-6
        The largest distance, in the same user units, from a point of an arc's cubics to the
        true elliptical arc, measured at 65 points per cubic (each point's nearest point of
        the ellipse). It must be positive; below about 1e-14 times the arc's radius float64
        cannot meet it (``ValueError``). Lines, quadratics and cubics are exact whatever it is.
    out_of_range : {"error", "clamp", "extrapolate"}, default "error"
        Given to every spline, as for :class:`~hermite.HermiteSpline`.

    Returns
    -------
    list of HermiteSpline
        In the order of the subpaths; empty for an empty ``d``. A subpath without a segment (a
        lone ``M x y``, ``M x y Z``, or only arcs to their own start point) draws nothing and
        gives no spline. Zero-length segments (``M 0 0 L 0 0``) are kept, so a spline may
        repeat a point. A closed subpath of a single segment is split at its middle, since a
        closed spline has at least two.

    Raises
    ------
    ValueError
        If ``d`` breaks the SVG path grammar (naming the index of the first character in
        error; a number outside float64 counts), or an arc cannot meet ``arc_tolerance``.

    Examples
    --------
    >>> from hermite.svg import from_svg_path
    >>> (square,) = from_svg_path("M 0 0 h 10 v 10 h -10 z")
    >>> square.closed, square.n_segments
    (True, 4)
    >>> square.points.tolist()
    [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
    >>> (half,) = from_svg_path("M 0 0 A 5 5 0 0 1 10 0", arc_tolerance=1e-3)
    >>> half.n_segments, half(half.n_segments / 2).round(6).tolist()
    (3, [5.0, -5.0])
    >>> from_svg_path("M 0 0 L 1 2 x 3")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: `d` is not valid SVG path data at index 12: expected a command letter ...
    """
    if not isinstance(d, str):
        raise TypeError(f"`d` must be a str of SVG path data, got {type(d).__name__}")
    tolerance = as_real(arc_tolerance, "arc_tolerance")
    if not tolerance > 0.0:
        raise ValueError(f"`arc_tolerance` must be positive, got {tolerance!r}")
    choice = check_choice(out_of_range, "out_of_range", SPLINE_OUT_OF_RANGE)
    mode = SPLINE_OUT_OF_RANGE[SPLINE_OUT_OF_RANGE.index(choice)]  # a plain str, typed
    splines = []
    for control, closed, index in _subpaths(d, tolerance):
        try:
            splines.append(HermiteSpline.from_bezier(control, closed=closed, out_of_range=mode))
        except ValueError as error:
            raise ValueError(
                f"`d` has a subpath at index {index} that gives no spline: {error}"
            ) from None
    return splines


def to_svg_path(splines: Sequence[HermiteSpline]) -> str:
    """Path data of several 2-D splines in one ``d`` string, a subpath each.

    Parameters
    ----------
    splines : sequence of HermiteSpline
        2-D splines; each gives :meth:`HermiteSpline.to_svg_path`'s exact subpath.

    Returns
    -------
    str
        The subpaths joined by spaces; :func:`from_svg_path` reads the splines back.

    Examples
    --------
    >>> from hermite import HermiteSpline
    >>> from hermite.svg import to_svg_path
    >>> line = HermiteSpline([[0.0, 0.0], [3.0, 0.0]], [[3.0, 0.0], [3.0, 0.0]])
    >>> to_svg_path([line, line])
    'M 0 0 C 1 0 2 0 3 0 M 0 0 C 1 0 2 0 3 0'
    """
    return " ".join(spline.to_svg_path() for spline in splines)


class SvgPath(NamedTuple):
    """One ``<path>`` element of an SVG file, as :func:`read_svg` returns it."""

    id: str | None
    """The element's ``id`` attribute, None without one."""
    splines: list[HermiteSpline]
    """Its subpaths' splines, in the document's pixels (y down)."""


def read_svg(
    source: str | os.PathLike[str] | IO[str],
    *,
    arc_tolerance: float = DEFAULT_ARC_TOLERANCE,
    out_of_range: SplineOutOfRange = "error",
) -> list[SvgPath]:
    """The splines of every ``<path>`` element of an SVG file, transforms and units applied.

    svgelements reads the file and composes each path's transform: its own ``transform``
    attribute, those of the groups around it and the root's ``viewBox`` scaled to its
    ``width`` and ``height`` (``in``, ``pt``, ``mm``, ... as CSS pixels, 96 per inch;
    svgelements counts a millimetre as 0.0393701 inch, 5.4e-7 more than 1 / 25.4). Each path's
    ``d`` is read by :func:`from_svg_path` and its splines are mapped by that affine
    transform: the points, and the tangents by its linear part, which maps cubic curves
    exactly. Shapes other than ``<path>`` (``<rect>``, ``<circle>``, ...) and paths in
    ``<defs>`` are not read.

    Parameters
    ----------
    source : str, path-like or text file object
        The SVG file.
    arc_tolerance : float, default 1e-6
        As for :func:`from_svg_path`, in the document's pixels: each path's arcs are divided
        for it divided by the largest stretch of the path's transform.
    out_of_range : {"error", "clamp", "extrapolate"}, default "error"
        Given to every spline.

    Returns
    -------
    list of SvgPath
        One ``(id, splines)`` per ``<path>``, in document order.

    Raises
    ------
    ValueError
        If a path's ``d`` is malformed (naming the path's ``id`` and the index in its ``d``).

    Examples
    --------
    >>> import io
    >>> from hermite.svg import read_svg
    >>> text = (
    ...     '<svg xmlns="http://www.w3.org/2000/svg" width="20" height="10" viewBox="0 0 2 1">'
    ...     '<g transform="translate(0.5 0)"><path id="edge" d="M 0 0 L 1 0.5"/></g></svg>'
    ... )
    >>> (edge,) = read_svg(io.StringIO(text))
    >>> edge.id, edge.splines[0].points.tolist()
    ('edge', [[5.0, 0.0], [15.0, 5.0]])
    """
    tolerance = as_real(arc_tolerance, "arc_tolerance")
    found = []
    for element in svgelements.SVG.parse(source, reify=False).elements():
        if not isinstance(element, svgelements.Path):
            continue
        matrix = element.transform
        linear = np.array([[matrix.a, matrix.c], [matrix.b, matrix.d]], dtype=np.float64)
        shift = np.array([matrix.e, matrix.f], dtype=np.float64)
        stretch = float(np.linalg.norm(linear, 2)) or 1.0
        d = element.values.get("d") or ""
        local = tolerance / stretch if tolerance > 0.0 else tolerance  # refused there
        try:
            splines = from_svg_path(d, arc_tolerance=local, out_of_range=out_of_range)
        except ValueError as error:
            raise ValueError(
                f"`source` has a <path id={element.id!r}> that fails: {error}"
            ) from None
        mapped = [
            HermiteSpline(
                s.points @ linear.T + shift,
                s.segment_tangents @ linear.T,
                closed=s.closed,
                out_of_range=s.out_of_range,
            )
            for s in splines
        ]
        found.append(SvgPath(element.id, mapped))
    return found
