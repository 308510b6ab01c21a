"""Closest points on a spline: the parameter of the point of the curve nearest to given points.

This is the spline-level half of :meth:`hermite.ArcLengthTable.closest_distance`, which turns
the parameters into distances along the curve. Each segment's nearest point comes from all real
roots of a quintic (see :mod:`hermite._closest_kernels`), so it is exact to rounding, not to a
sampling step; a bounding-box hierarchy over the segments, built once per spline and kept with
it, keeps a batch on a long curve from solving every segment.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hermite import _closest_kernels as _kernels
from hermite import _threads
from hermite._deprecation import warn_renamed
from hermite._knots import u_from_x, x_from_u
from hermite._validation import FloatArray, as_float_array, read_only
from hermite.spline import HermiteSpline

__all__ = ["bounding_boxes", "closest_parameter", "closest_parameter_unchecked", "search_arguments"]

_CHUNK_QUERIES = 512  # queries per thread at least: each costs microseconds
_SAFE_SCALE = 1e150  # squared distances of coordinates beyond this could overflow float64
_FEW = 16  # coordinates; fewer are scanned in Python
_BOX_SLACK = 1e-12  # of the coefficients' magnitude: how far rounding may put a point off its box


def bounding_boxes(spline: HermiteSpline) -> tuple[FloatArray, np.ndarray]:
    """The box hierarchy over ``spline``'s segments, built on first use and kept with it.

    Returns
    -------
    boxes : ndarray, shape (nodes, 2, dim)
        Lower and upper corners. Rows ``level_starts[0]:level_starts[1]`` are the segments'
        boxes, each holding the segment's four Bezier control points (the segment lies in
        their convex hull); each further level boxes pairs of neighbours of the level below.
    level_starts : ndarray of int64, shape (levels + 1,)
        First row of each level, and the number of rows.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> boxes, starts = bounding_boxes(catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]]))
    >>> starts  # two segment boxes, then the root
    array([0, 2, 3])
    >>> boxes[2].round(4)  # the curve bulges above y = 2 between the last two points
    array([[0.    , 0.    ],
           [3.    , 2.3065]])
    """
    boxes, level_starts, _, _ = _search_data(spline)
    return boxes, level_starts


def _search_data(spline: HermiteSpline) -> tuple[FloatArray, np.ndarray, float, float]:
    """Boxes, level starts, the coefficients' largest magnitude and the pruning slack."""
    return spline.derived(("closest_search",), _build_search_data)


def _build_search_data(spline: HermiteSpline) -> tuple[FloatArray, np.ndarray, float, float]:
    control = spline.to_bezier()
    level = np.stack([control.min(axis=1), control.max(axis=1)], axis=1)
    levels = [level]
    while len(level) > 1:
        if len(level) % 2:  # the odd one out is boxed alone
            level = np.concatenate([level, level[-1:]])
        pairs = level.reshape(-1, 2, 2, level.shape[-1])
        level = np.stack([pairs[:, :, 0].min(axis=1), pairs[:, :, 1].max(axis=1)], axis=1)
        levels.append(level)
    starts = np.cumsum([0] + [len(rows) for rows in levels]).astype(np.int64)
    magnitude = np.abs(spline.coefficients)
    # rounding moves an evaluated point (Horner) and a control point (to_bezier) off the exact
    # curve by a few ulps of the segment's summed coefficients: far below this slack
    slack = _BOX_SLACK * float(magnitude.sum(axis=1).max())
    return read_only(np.concatenate(levels)), starts, float(magnitude.max()), slack


def closest_parameter(
    spline: HermiteSpline,
    points: npt.ArrayLike,
    ranges: npt.ArrayLike | None = None,
    *,
    windows: npt.ArrayLike | None = None,
) -> FloatArray:
    """Parameter ``u`` of the point of ``spline`` nearest to each of ``points``.

    Parameters
    ----------
    spline : HermiteSpline
        The curve.
    points : array_like, shape (..., dim)
        Points in the spline's space.
    ranges : array_like, shape (..., 2), optional
        Search only ``u`` in ``[low, high]`` for each point (broadcast against ``points``).
        On a closed spline ``high`` may run past ``n_segments`` (the range wraps round) as
        long as the range is at most one lap; on an open one it is clipped to the domain.
        Without ranges the whole curve is searched. (A ``window`` elsewhere in hermite is a
        half-width in distance, as in :meth:`hermite.ArcLengthTable.closest_distance`.)
    windows : array_like, shape (..., 2), optional
        Deprecated name of ``ranges`` (removed in hermite 0.3).

    Returns
    -------
    ndarray, shape (...)
        Parameters in ``[0, n_segments]``. Where two parts of the curve are equally near, either
        may be returned; their distances to the point agree to rounding.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> line = catmull_rom([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    >>> closest_parameter(line, [[1.0, 3.0], [3.5, -1.0], [9.0, 0.0]])
    array([0.5 , 1.75, 2.  ])
    >>> closest_parameter(line, [1.0, 3.0], ranges=[1.0, 2.0])  # only the second segment
    array(1.)
    """
    if windows is not None:
        if ranges is not None:
            raise TypeError(
                "closest_parameter() got `ranges` and the deprecated `windows`: give `ranges` only"
            )
        warn_renamed("closest_parameter(..., windows=...)", "closest_parameter(..., ranges=...)")
        ranges = windows
    if not isinstance(spline, HermiteSpline):
        raise TypeError(f"`spline` must be a HermiteSpline, got {type(spline).__name__}")
    queries = as_float_array(points, "points")
    if queries.ndim == 0 or queries.shape[-1] != spline.dim:
        raise ValueError(
            f"`points` must have shape (..., {spline.dim}) for this {spline.dim}D spline, "
            f"got shape {queries.shape}"
        )
    shape = queries.shape[:-1]
    flat = queries.reshape(-1, spline.dim)
    bounds = None if ranges is None else _check_ranges(ranges, shape, spline)
    u = closest_parameter_unchecked(spline, flat, bounds).reshape(shape)
    return u if spline.knots is None else x_from_u(spline.knots, u)


def closest_parameter_unchecked(
    spline: HermiteSpline, points: FloatArray, ranges: FloatArray | None
) -> FloatArray:
    """:func:`closest_parameter` on checked input: points ``(m, dim)``, ranges ``(m, 2)``.

    For callers that have checked their input already (the arc-length table's
    ``closest_distance`` builds its ranges from distances): finite float64 points in the spline's
    space, and ranges as :func:`closest_parameter` leaves them, ``0 <= low <= high``, at most
    one lap long on a closed spline and within ``[0, n_segments]`` on an open one. Returns the
    parameters, shape ``(m,)``.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> line = catmull_rom([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    >>> points, ranges = np.array([[1.0, 3.0], [3.5, -1.0]]), np.array([[0.0, 2.0], [0.0, 1.0]])
    >>> closest_parameter_unchecked(line, points, ranges)  # the second kept to u <= 1
    array([0.5, 1. ])
    """
    boxes, starts, slack, factor, points = search_arguments(spline, points)
    coefficients = spline.coefficients if factor == 1.0 else spline.coefficients * factor
    out = np.empty(points.shape[0])
    one_chunk = points.shape[0] < 2 * _CHUNK_QUERIES  # a follower's point: no thread pool
    if ranges is None and one_chunk:
        _kernels.closest_on_curve(coefficients, boxes, starts, points, out)
        return out
    if ranges is None:
        _threads.in_parallel(
            lambda q, o: _kernels.closest_on_curve(coefficients, boxes, starts, q, o),
            points, out, _CHUNK_QUERIES,
        )  # fmt: skip
        return out
    if one_chunk:
        _kernels.closest_in_ranges(
            coefficients, boxes, starts, slack, points, ranges, spline.closed, out
        )
        return out
    # each query row carries its point and its range, so the rows can be split among threads
    _threads.in_parallel(
        lambda q, o: _kernels.closest_in_ranges(
            coefficients, boxes, starts, slack,
            np.ascontiguousarray(q[:, :-2]), np.ascontiguousarray(q[:, -2:]),
            spline.closed, o,
        ),
        np.ascontiguousarray(np.concatenate([points, ranges], axis=1)), out, _CHUNK_QUERIES,
    )  # fmt: skip
    return out


def search_arguments(
    spline: HermiteSpline, points: FloatArray
) -> tuple[FloatArray, np.ndarray, float, float, FloatArray]:
    """What the search kernels take for ``points`` (checked, shape ``(m, dim)``) on ``spline``.

    Returns the box hierarchy (boxes and level starts), the pruning slack, a scale factor and
    the points. Where coordinates are so large (or small) that squared distances could
    overflow (or underflow), the factor is a power of two that brings them near 1, and the
    boxes, slack and points come scaled by it (the spline's coefficients are to be scaled by
    it too); otherwise it is 1. Scaling by a power of two is exact, so the parameters found
    are the unscaled ones.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> line = catmull_rom([[0.0, 0.0], [1e200, 0.0]])
    >>> _, _, _, factor, points = search_arguments(line, np.array([[5e199, 1.0]]))
    >>> math.frexp(factor)[0], bool(0.1 < points[0, 0] < 1.0)  # a power of two; now near 1
    (0.5, True)
    >>> small = catmull_rom([[0.0, 0.0], [4.0, 0.0]])
    >>> search_arguments(small, np.array([[5.0, 1.0]]))[3]  # ordinary coordinates: no scaling
    1.0
    """
    boxes, level_starts, magnitude, slack = _search_data(spline)
    # power-of-two rescaling is exact, and keeps squared distances within float64
    if points.size <= _FEW:  # NumPy's reductions cost microseconds on a follower's one point
        extent = max([magnitude, *map(abs, points.ravel().tolist())])
    else:
        extent = max(magnitude, float(np.abs(points).max(initial=0.0)))
    if not (extent > _SAFE_SCALE or 0.0 < extent < 1.0 / _SAFE_SCALE):
        return boxes, level_starts, slack, 1.0, points
    # a power of two near 1 / extent; capped so a subnormal extent cannot overflow it
    factor = math.ldexp(1.0, min(max(-math.frexp(extent)[1], -1000), 1000))
    return boxes * factor, level_starts, slack * factor, factor, points * factor


def _check_ranges(
    ranges: npt.ArrayLike, shape: tuple[int, ...], spline: HermiteSpline
) -> FloatArray:
    """Ranges as (m, 2) rows matching the flattened points, clipped to the spline's domain."""
    bounds = as_float_array(ranges, "ranges")
    if bounds.ndim == 0 or bounds.shape[-1] != 2:
        raise ValueError(f"`ranges` must have shape (..., 2) (low, high), got {bounds.shape}")
    try:
        bounds = np.broadcast_to(bounds, (*shape, 2)).reshape(-1, 2)
    except ValueError:
        raise ValueError(
            f"`ranges` of shape {bounds.shape} must broadcast against points of shape {shape}"
        ) from None
    low, high = bounds[:, 0], bounds[:, 1]
    n = spline.n_segments
    if np.any(high < low):
        raise ValueError("`ranges` must have low <= high in every row")
    if spline.knots is not None:  # ranges of x: as ranges of u
        low, high = _knotted_ranges(spline.knots, low, high, spline.closed)
    if spline.closed:
        if np.any(high - low > n):
            raise ValueError(f"`ranges` must span at most one lap ({n}) of this closed spline")
        shift = np.floor(low / n) * n  # the range's start moved into [0, n)
        low, high = low - shift, high - shift
    else:
        low, high = np.clip(low, 0.0, n), np.clip(high, 0.0, n)
    return np.stack([low, high], axis=1)


def _knotted_ranges(
    knots: FloatArray, low: FloatArray, high: FloatArray, closed: bool
) -> tuple[FloatArray, FloatArray]:
    """Ranges of the knots' ``x`` as ranges of ``u`` (a closed spline's wrapped round)."""
    n = knots.shape[0] - 1
    if not closed:
        first, last = float(knots[0]), float(knots[-1])
        return (u_from_x(knots, np.clip(low, first, last), False),
                u_from_x(knots, np.clip(high, first, last), False))  # fmt: skip
    period = float(knots[-1] - knots[0])
    if np.any(high - low > period):
        raise ValueError(f"`ranges` must span at most one lap ({period!r}) of this closed spline")
    u_low, u_high = u_from_x(knots, low, True), u_from_x(knots, high, True)
    u_high = np.where(u_high < u_low, u_high + n, u_high)
    return u_low, np.where(high - low >= period, u_low + n, u_high)
