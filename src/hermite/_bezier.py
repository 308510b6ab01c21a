"""A spline's Hermite data and its other forms: Bezier control points and scipy's ``PPoly``.

The checks and conversions behind ``HermiteSpline.from_bezier``, ``to_bezier``,
``to_ppoly`` and ``to_svg_path``, and the segment helpers the spline builds its coefficients
with.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from hermite._validation import FloatArray, as_float_array, as_points, read_only
from hermite.basis import HERMITE_MATRIX

if TYPE_CHECKING:
    from scipy.interpolate import PPoly

__all__ = [
    "bezier_from_hermite",
    "hermite_from_bezier",
    "hermite_from_ppoly",
    "last_knot",
    "power_coefficients",
    "ppoly_from_coefficients",
    "replace_segments",
    "scipy_cubic",
    "segment_end_points",
    "svg_number",
    "svg_path_data",
]

_POSITIONAL_MAX = 24  # longest exponent-free spelling svg_number prefers to an exponent


def segment_end_points(points: FloatArray, closed: bool) -> tuple[FloatArray, FloatArray]:
    """First and last point of every segment, each of shape (n_segments, dim)."""
    if closed:
        return points, np.roll(points, -1, axis=0)
    return points[:-1], points[1:]


def last_knot(points: FloatArray, segment_tangents: FloatArray, closed: bool) -> FloatArray:
    """The point and incoming tangent (2, dim) at the end of the last segment.

    Evaluation returns them exactly there instead of the rounded power-basis sums, so a zero
    end tangent gives a zero derivative (the start of every segment is exact already).
    """
    end_point = points[0] if closed else points[-1]
    return read_only(np.stack([end_point, segment_tangents[-1, 1]]))


def bezier_from_hermite(
    points: FloatArray, segment_tangents: FloatArray, closed: bool
) -> FloatArray:
    """Control points ``[P0, P0 + T0 / 3, P1 - T1 / 3, P1]`` per segment, (n_segments, 4, dim)."""
    start, end = segment_end_points(points, closed)
    out, incoming = segment_tangents[:, 0], segment_tangents[:, 1]
    return np.stack([start, start + out / 3.0, end - incoming / 3.0, end], axis=1)


def ppoly_from_coefficients(
    coefficients: FloatArray,
    extrapolate: bool | Literal["periodic"],
    knots: FloatArray | None = None,
) -> PPoly:
    """A scipy ``PPoly`` of power-basis ``coefficients`` (in each segment's ``t``).

    Its breakpoints are the ``knots`` (the powers of ``t = (x - x_i) / h_i`` become powers of
    ``x - x_i`` divided by ``h_i^k``) or ``0..n_segments``. A 1-D curve gives a scalar-valued
    ``PPoly``, so that its ``roots()`` and ``solve()`` work.
    """
    from scipy.interpolate import PPoly  # scipy's interpolate module takes a while to import

    breakpoints = np.arange(coefficients.shape[0] + 1, dtype=np.float64)
    if knots is not None:
        breakpoints = np.asarray(knots, dtype=np.float64)
        widths = np.diff(breakpoints)[:, np.newaxis, np.newaxis]
        coefficients = coefficients / widths ** np.arange(4.0)[:, np.newaxis]
    descending = np.ascontiguousarray(coefficients[:, ::-1].transpose(1, 0, 2))
    if coefficients.shape[2] == 1:
        descending = np.ascontiguousarray(descending[..., 0])
    return PPoly(descending, breakpoints, extrapolate=extrapolate)


def hermite_from_bezier(control: FloatArray, closed: bool) -> tuple[FloatArray, FloatArray]:
    """Knots ``(n, dim)`` and per-segment tangents ``(n_segments, 2, dim)`` of Bezier segments.

    ``control`` (n_segments, 4, dim) holds ``[P0, handle_out, handle_in, P1]`` per segment;
    consecutive segments must share their end points to 1e-12 of the extent (and, when
    ``closed``, the last must end where the first begins). The tangents are
    ``3 (handle_out - P0)`` and ``3 (P1 - handle_in)``.
    """
    if control.ndim != 3 or control.shape[1] != 4 or min(control.shape[0], control.shape[2]) < 1:
        raise ValueError(
            "`control_points` must have shape (n_segments, 4, dim) with n_segments >= 1 "
            f"and dim >= 1, got shape {control.shape}"
        )
    starts, ends = control[:, 0], control[:, 3]
    following = np.roll(starts, -1, axis=0) if closed else starts[1:]
    preceding = ends if closed else ends[:-1]
    extent = float(np.max(np.abs(control))) or 1.0
    with np.errstate(over="ignore", invalid="ignore"):  # huge values: checked below
        gap = np.abs(following - preceding).max(initial=0.0)
        handles = np.stack([3.0 * (control[:, 1] - starts), 3.0 * (ends - control[:, 2])], 1)
    if not np.isfinite(handles).all():
        raise ValueError(
            f"`control_points` are too large: the tangents overflow float64 "
            f"(largest magnitude {extent:.3g})"
        )
    if gap > 1e-12 * extent:
        raise ValueError(
            "`control_points` segments must join: a segment's last point must equal the "
            f"next segment's first point{' (and the last the first)' if closed else ''}, "
            f"largest gap {gap:.3g}"
        )
    points = starts if closed else np.concatenate([starts, ends[-1:]])
    if closed and points.shape[0] < 2:
        raise ValueError("`control_points` of a closed spline need at least 2 segments")
    return points, handles


def svg_number(value: float) -> str:
    """The shortest decimal that parses back to ``value`` exactly, in SVG's number grammar.

    Python's ``repr`` gives the shortest round-tripping digits; an exponent (``1e-05``, which
    the SVG grammar allows) is spelled out positionally when that takes at most 24 characters,
    for the tools that read no exponents. A trailing ``.0`` is dropped.
    """
    text = repr(float(value))
    if "e" in text:
        positional = np.format_float_positional(value, unique=True, trim="-")
        text = positional if len(positional) <= _POSITIONAL_MAX else text
    return text[:-2] if text.endswith(".0") else text


def svg_path_data(control: FloatArray, closed: bool) -> str:
    """SVG path data ``M x0 y0 C x1 y1 x2 y2 x3 y3 ... [Z]`` of Bezier segments (n_segments, 4, 2).

    One ``M``, one absolute ``C`` per segment (consecutive segments share their end points),
    and a final ``Z`` when ``closed``: the last ``C`` already ends at the first point, so the
    ``Z`` draws nothing and only closes the outline. Every number is exact (:func:`svg_number`).
    """
    if control.shape[2] != 2:
        raise ValueError(
            f"`spline` must be 2-D for SVG path data (x, y), got a spline of dimension "
            f"{control.shape[2]}; keep two of its coordinates first"
        )
    words = ["M", svg_number(control[0, 0, 0]), svg_number(control[0, 0, 1])]
    for segment in control:
        words.append("C")
        words.extend(svg_number(x) for x in segment[1:].ravel())
    if closed:
        words.append("Z")
    return " ".join(words)


def power_coefficients(
    starts: FloatArray, segment_tangents: FloatArray, ends: FloatArray
) -> FloatArray:
    """Power-basis coefficients (n_segments, 4, dim) of segments from their Hermite data."""
    # Hermite geometry per segment: [P0, T0, P1, T1], shape (n_segments, 4, dim).
    geometry = np.stack([starts, segment_tangents[:, 0], ends, segment_tangents[:, 1]], 1)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is checked next
        coefficients: FloatArray = np.einsum("kj,sjd->skd", HERMITE_MATRIX, geometry)
    if not np.isfinite(coefficients).all():
        raise ValueError(
            "`points` and `tangents` are too large: the cubic coefficients overflow float64 "
            f"(largest magnitude {np.abs(geometry).max():.3g}); scale the curve down"
        )
    return coefficients


def replace_segments(
    coefficients: FloatArray,
    segment_tangents: FloatArray,
    closed: bool,
    points: object,
    first: int,
    stop: int,
    tangents: object,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The points, coefficients and segment tangents of ``HermiteSpline.with_segments``.

    Checks the arguments as that method documents them, and copies the kept segments.
    """
    knots_all = as_points(points, "points")
    slopes = as_float_array(tangents, "tangents")
    n, dim = knots_all.shape
    n_old, old_dim = coefficients.shape[0], coefficients.shape[2]
    if not (isinstance(first, int) and isinstance(stop, int) and 0 <= first <= stop <= n_old):
        raise ValueError(
            f"`first` and `stop` must satisfy 0 <= first <= stop <= {n_old}, "
            f"got {first!r} and {stop!r}"
        )
    k = slopes.shape[0] if slopes.ndim == 3 else -1
    n_segments = n if closed else n - 1
    fits = n_old - (stop - first) + k == n_segments
    if dim != old_dim or slopes.shape != (k, 2, dim) or not fits:
        raise ValueError(
            f"`tangents` must have shape (k, 2, {old_dim}) with k = "
            f"{n_segments - n_old + stop - first} for {n} points of dimension {old_dim}, "
            f"got shape {slopes.shape} and points of dimension {dim}"
        )
    knots = knots_all[np.arange(first, first + k + 1) % n]
    fresh = power_coefficients(knots[:-1], slopes, knots[1:])
    return (
        knots_all,
        np.concatenate([coefficients[:first], fresh, coefficients[stop:]]),
        np.concatenate([segment_tangents[:first], slopes, segment_tangents[stop:]]),
    )


def scipy_cubic(interpolant: object) -> tuple[FloatArray, FloatArray, bool, bool]:
    """Breakpoints, power coefficients ``(4, m, dim)``, periodic, extrapolate of a scipy cubic.

    ``interpolant`` is a ``PPoly`` or ``BPoly`` (or a subclass) of degree at most 3, scalar or
    vector valued, with increasing breakpoints.
    """
    from scipy.interpolate import BPoly, PPoly  # scipy's interpolate module takes a while

    if isinstance(interpolant, BPoly):
        interpolant = PPoly.from_bernstein_basis(interpolant)
    if not isinstance(interpolant, PPoly):
        raise TypeError(
            "`interpolant` must be a scipy.interpolate PPoly or BPoly (CubicHermiteSpline, "
            "CubicSpline, Akima1DInterpolator, PchipInterpolator), got "
            f"{type(interpolant).__name__}"
        )
    c, x = np.asarray(interpolant.c, dtype=np.float64), np.asarray(interpolant.x, np.float64)
    if c.shape[0] > 4:
        raise ValueError(
            f"`interpolant` has degree {c.shape[0] - 1}: hermite takes cubics (degree 3 or less)"
        )
    if c.ndim > 3 or interpolant.axis != 0:
        raise ValueError(
            "`interpolant` must be scalar or vector valued along axis 0, got values of shape "
            f"{c.shape[2:]} on axis {interpolant.axis}"
        )
    if not np.all(np.diff(x) >= 0.0):
        raise ValueError("`interpolant` must have increasing breakpoints")
    c = c.reshape(c.shape[0], c.shape[1], -1)
    kept = np.diff(x) > 0.0  # pieces of zero width (repeated breakpoints) are never used
    x, c = np.concatenate([x[:1], x[1:][kept]]), c[:, kept]
    c = np.concatenate([np.zeros((4 - c.shape[0], *c.shape[1:])), c])  # degree 3, descending
    extrapolate = interpolant.extrapolate
    return x, c, extrapolate == "periodic", bool(extrapolate)


def hermite_from_ppoly(
    x: FloatArray, c: FloatArray, periodic: bool
) -> tuple[FloatArray, FloatArray]:
    """Points and per-segment tangents ``dP/dx`` of a cubic ``PPoly``'s pieces (see above).

    A piece's value and slope at its start are its two lowest coefficients; at its end they
    are the piece evaluated at its width. The pieces must join (to 1e-12 of their extent),
    and a periodic one must end where it starts.
    """
    width = np.diff(x)[:, np.newaxis]
    c3, c2, c1, c0 = c
    ends = ((c3 * width + c2) * width + c1) * width + c0
    slopes_out, slopes_in = c1, (3.0 * c3 * width + 2.0 * c2) * width + c1
    following = np.concatenate([c0[1:], c0[:1]]) if periodic else c0[1:]
    gap = np.abs(following - (ends if periodic else ends[:-1])).max(initial=0.0)
    extent = max(float(np.abs(c0).max(initial=0.0)), float(np.abs(ends).max(initial=0.0)))
    if not gap <= 1e-12 * max(extent, 1.0):
        raise ValueError(
            f"`interpolant` must be continuous{' and periodic' if periodic else ''}: its "
            f"pieces meet {gap:.3g} apart"
        )
    points = c0 if periodic else np.concatenate([c0, ends[-1:]])
    return points, np.stack([slopes_out, slopes_in], axis=1)
