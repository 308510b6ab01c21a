"""Layer 2b: tangent generation, from points to a :class:`~hermite.spline.HermiteSpline`.

Catmull-Rom family
------------------
:func:`catmull_rom` places knots ``t_{i+1} = t_i + |P_{i+1} - P_i|^alpha`` (alpha 0: uniform,
0.5: centripetal, 1: chordal) and takes at each point the derivative of the Barry-Goldman
pyramid, which is the chord-weighted blend of the two neighbouring secant slopes::

    m_i = (dt_i v_{i-1} + dt_{i-1} v_i) / (dt_{i-1} + dt_i),   v_j = (P_{j+1} - P_j) / dt_j.

Each segment is then rescaled to the unit parameter of :class:`HermiteSpline`, so segment ``i``
gets the outgoing tangent ``m_i dt_i`` and the incoming tangent ``m_{i+1} dt_i``: the handles
on either side of a knot point the same way but differ in length when alpha > 0. The cardinal
tension ``c`` scales every generated tangent by ``1 - c``. With alpha 0 this is the classic
``(1 - c) (P_{i+1} - P_{i-1}) / 2``.

End conditions (open splines)
-----------------------------
``"extrapolate"`` (default)
    Phantom points ``P_{-1} = 2 P_0 - P_1`` and ``P_n = 2 P_{n-1} - P_{n-2}``, as three.js does.
``"natural"``
    Zero second derivative at both ends.
``"clamped"``
    The end tangents are given (``end_tangents``, derivatives with respect to ``u``).

Repeated points
---------------
A segment whose end points coincide is a single point: both of its tangents are zero. With
alpha > 0 the other tangents are computed as if the repeated points were one, which keeps the
knot spacing free of 0/0. (With alpha 0 the classic uniform formula is kept, repeated points
included.) All points equal give a constant curve.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from hermite._deprecation import DEFAULT_OUT_OF_RANGE, keyword_only_options, resolve_out_of_range
from hermite._knots import KNOT_SPACINGS, check_knots, spaced_knots
from hermite._validation import (
    FloatArray,
    SplineOutOfRange,
    as_float_array,
    as_points,
    as_real,
    check_choice,
    check_flag,
    check_unit_interval,
    scaled_norm,
)
from hermite.spline import HermiteSpline

__all__ = ["END_CONDITIONS", "catmull_rom", "keyframes", "kochanek_bartels"]

END_CONDITIONS = ("extrapolate", "natural", "clamped")


def _neighbour_chords(points: FloatArray, closed: bool) -> tuple[FloatArray, FloatArray]:
    """Chords arriving at and leaving every point; open ends use the phantom points."""
    if closed:
        leaving = np.roll(points, -1, axis=0) - points
        return np.roll(leaving, 1, axis=0), leaving
    chords = np.diff(points, axis=0)
    return np.concatenate([chords[:1], chords]), np.concatenate([chords, chords[-1:]])


def _validate_end(
    end: str | None, end_tangents: npt.ArrayLike | None, closed: bool, dim: int
) -> tuple[str, FloatArray | None]:
    if closed:
        if end is not None or end_tangents is not None:
            raise ValueError(
                f"`end` and `end_tangents` do not apply to closed splines, got end={end!r}"
            )
        return "closed", None
    condition = check_choice("extrapolate" if end is None else end, "end", END_CONDITIONS)
    if condition != "clamped":
        if end_tangents is not None:
            raise ValueError(f"`end_tangents` needs end='clamped', got end={condition!r}")
        return condition, None
    if end_tangents is None:
        raise ValueError("`end_tangents` is required with end='clamped': pass (start, end)")
    given = as_float_array(end_tangents, "end_tangents")
    if given.shape != (2, dim):
        raise ValueError(
            f"`end_tangents` must have shape (2, {dim}) (start and end tangent), "
            f"got shape {given.shape}"
        )
    return condition, given


def _apply_end_condition(
    outgoing: FloatArray,
    incoming: FloatArray,
    points: FloatArray,
    condition: str,
    end_tangents: FloatArray | None,
) -> None:
    """Overwrite the two end tangents of an open spline in place (per-knot arrays)."""
    if condition == "clamped":
        assert end_tangents is not None
        outgoing[0], incoming[-1] = end_tangents[0], end_tangents[1]
    elif condition == "natural":
        first, last = points[1] - points[0], points[-1] - points[-2]
        if points.shape[0] == 2:  # both ends free: the straight line
            outgoing[0], incoming[-1] = first, last
        else:  # P''(0) = 0 and P''(1) = 0 on the end segments' unit parameter
            outgoing[0] = 0.5 * (3.0 * first - incoming[1])
            incoming[-1] = 0.5 * (3.0 * last - outgoing[-2])


def _segment_tangents(outgoing: FloatArray, incoming: FloatArray, closed: bool) -> FloatArray:
    """Per-knot outgoing/incoming tangents to per-segment pairs, shape (n_segments, 2, dim)."""
    if closed:
        return np.stack([outgoing, np.roll(incoming, -1, axis=0)], axis=1)
    return np.stack([outgoing[:-1], incoming[1:]], axis=1)


def _catmull_rom_knot_tangents(
    points: FloatArray, alpha: float, closed: bool
) -> tuple[FloatArray, FloatArray]:
    """Unit-segment outgoing and incoming tangents at every point (no zero-length chords)."""
    arriving, leaving = _neighbour_chords(points, closed)
    dt_in = scaled_norm(arriving)[:, 0] ** alpha
    dt_out = scaled_norm(leaving)[:, 0] ** alpha
    return _barry_goldman(arriving, leaving, dt_in, dt_out)


def _barry_goldman(
    arriving: FloatArray, leaving: FloatArray, dt_in: FloatArray, dt_out: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The blended slope at every point as unit-segment tangents: ``m dt_out`` and ``m dt_in``."""
    # m = (dt_out v_in + dt_in v_out) / (dt_in + dt_out), with v = chord / dt.
    slope = (
        (dt_out / dt_in)[:, np.newaxis] * arriving + (dt_in / dt_out)[:, np.newaxis] * leaving
    ) / (dt_in + dt_out)[:, np.newaxis]
    return slope * dt_out[:, np.newaxis], slope * dt_in[:, np.newaxis]


def check_knot_spacing(knots: FloatArray, exponent: float, which: str = "") -> None:
    """Name tiny chords whose knot spacing ``|chord| ** alpha`` no ratio of floats can reach.

    The tangents divide neighbouring spacings: a subnormal chord beside an ordinary one makes
    their ratio overflow. ``which`` follows "`points`" in the message (" of path 17").
    """
    with np.errstate(over="ignore", invalid="ignore"):  # an overflowing chord: not this check
        chords = scaled_norm(np.diff(knots, axis=0))[:, 0]
    spacings = chords[chords > 0.0] ** exponent
    if spacings.size < 2:
        return
    low, high = float(spacings.min()), float(spacings.max())
    if low == 0.0 or not np.isfinite(high / low):
        tiny = float(chords[chords > 0.0].min())
        raise ValueError(
            f"`points`{which} are too close together for alpha={exponent!r}: a chord of "
            f"{tiny!r} beside one of {float(chords.max())!r} gives knot spacings whose ratio "
            "overflows float64; merge the near-duplicate points or use a smaller alpha"
        )


def _check_finite_tangents(tangents: FloatArray, inputs: str) -> None:
    if not np.isfinite(tangents).all():
        raise ValueError(
            f"{inputs} give tangents that overflow float64: scale the points down, "
            "or bring the shape parameters nearer 0"
        )


@keyword_only_options("alpha", "tension", "closed", "end", "end_tangents", "extrapolate")
def catmull_rom(
    points: npt.ArrayLike,
    *,
    alpha: float = 0.5,
    tension: float = 0.0,
    closed: bool = False,
    end: str | None = None,
    end_tangents: npt.ArrayLike | None = None,
    knots: npt.ArrayLike | str | None = None,
    out_of_range: SplineOutOfRange = DEFAULT_OUT_OF_RANGE,
    extrapolate: bool | None = None,
) -> HermiteSpline:
    """A Catmull-Rom spline through ``points``: uniform, centripetal, chordal or in between.

    Parameters
    ----------
    points : array_like, shape (n, dim)
        The points the curve passes through, ``n >= 2``.
    alpha : float, default 0.5
        Knot-spacing exponent in [0, 1]: 0 uniform, 0.5 centripetal (the default: no cusps or
        self-intersections within a segment), 1 chordal.
    tension : float, default 0.0
        Cardinal tension ``c``; every generated tangent is scaled by ``1 - c`` (0 is the classic
        Catmull-Rom spline, 1 gives zero tangents).
    closed : bool, default False
        Make a loop: the last point joins the first, with no end conditions.
    end : {"extrapolate", "natural", "clamped"}, optional
        End condition of an open spline (see the module notes); default ``"extrapolate"``.
    end_tangents : array_like, shape (2, dim), optional
        Start and end tangents (with respect to ``u``, or to ``x`` with ``knots``) for
        ``end="clamped"``, used as given.
    knots : array_like of shape (n,) or (n + 1,) when closed, or str, optional
        Key the spline by a parameter ``x`` of your own: strictly increasing values at the
        points (time stamps, say; a closed spline's last one ends the period), or the spacing
        ``"uniform"``, ``"centripetal"`` or ``"chordal"`` (knots from 0, 1 apart or
        ``|chord| ** 0.5`` or ``|chord|`` apart). The tangents are then the Barry-Goldman
        ones for these knots, ``dP/dx``, and the spline takes ``x`` (see
        :class:`HermiteSpline`); ``alpha`` is not used and must be left at its default.
    out_of_range : {"error", "clamp", "extrapolate"}, default "error"
        What the spline does with ``u`` outside its domain, as for :class:`HermiteSpline`
        (unrelated to ``end="extrapolate"``, which shapes the end segments).
    extrapolate : bool, optional
        Deprecated (removed in hermite 0.3): ``True`` is ``out_of_range="extrapolate"``,
        ``False`` is ``out_of_range="error"``.

    Returns
    -------
    HermiteSpline
        With ``n - 1`` segments (``n`` when closed) and per-segment tangents.

    Raises
    ------
    ValueError
        For fewer than 2 points, non-finite values, ``alpha`` outside [0, 1], an unknown ``end``,
        or ``end_tangents`` missing, misshapen or given without ``end="clamped"``.

    Examples
    --------
    >>> square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> spline = catmull_rom(square, alpha=0.0, closed=True)
    >>> spline.n_segments
    4
    >>> spline.segment_tangents[0, 0]  # (P[1] - P[-1]) / 2
    array([ 0.5, -0.5])
    >>> spline(0.5)
    array([ 0.5  , -0.125])
    """
    keys = knots
    knots = as_points(points)
    closed = check_flag(closed, "closed")
    # user -> keyword_only_options' wrapper -> here -> resolve -> warn_renamed
    mode = resolve_out_of_range(out_of_range, extrapolate, "catmull_rom", stacklevel=5)
    exponent = check_unit_interval(alpha, "alpha")
    scale = 1.0 - as_real(tension, "tension")
    condition, given = _validate_end(end, end_tangents, closed, knots.shape[1])
    if keys is not None:
        if exponent != 0.5:
            raise ValueError(f"`alpha` spaces knots: give `knots` or `alpha`, got alpha={alpha!r}")
        x = (
            spaced_knots(knots, check_choice(keys, "knots", KNOT_SPACINGS), closed)
            if isinstance(keys, str)
            else check_knots(keys, knots.shape[0], closed)
        )
        widths = np.diff(x)[:, np.newaxis, np.newaxis]
        tangents = _knotted_tangents(knots, np.diff(x), scale, closed, condition, given)
        _check_finite_tangents(tangents, "`points`, `knots` and `tension`")
        return HermiteSpline(knots, tangents / widths, knots=x, closed=closed, out_of_range=mode)

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        tangents = _catmull_rom_tangents(knots, exponent, scale, closed, condition, given)
    if exponent > 0.0 and not np.isfinite(tangents).all():
        check_knot_spacing(knots, exponent)
    _check_finite_tangents(tangents, "`points` and `tension`")
    return HermiteSpline(knots, tangents, closed=closed, out_of_range=mode)


def keyframes(
    times: npt.ArrayLike,
    positions: npt.ArrayLike,
    *,
    tension: float = 0.0,
    closed: bool = False,
    end: str | None = None,
    end_tangents: npt.ArrayLike | None = None,
    out_of_range: SplineOutOfRange = "clamp",
) -> HermiteSpline:
    """A path keyed by time: ``path(t)`` is where an animated object is at time ``t``.

    The Catmull-Rom spline through ``positions`` with ``knots=times`` (see
    :func:`catmull_rom`): it passes through each key at its time, and its derivatives are
    with respect to time (``path(t, nu=1)`` is the velocity). Outside the keys it holds the
    first and last position by default (``out_of_range="clamp"``, whose derivatives are those
    at the nearest key, as everywhere in hermite: an object held there is at rest, so take its
    velocity as zero outside ``[times[0], times[-1]]``); a looping animation is
    ``closed=True`` with one more time than positions, the loop's period end.

    Parameters
    ----------
    times : array_like, shape (n,) or (n + 1,) when closed
        Strictly increasing key times.
    positions : array_like, shape (n, dim)
        Where the object is at each key.
    tension, closed, end, end_tangents
        As for :func:`catmull_rom` (``end_tangents`` are velocities).
    out_of_range : {"clamp", "error", "extrapolate"}, default "clamp"
        What the path gives before the first key and after the last.

    Returns
    -------
    HermiteSpline
        With ``knots = times``.

    Examples
    --------
    >>> path = keyframes([0.0, 1.0, 3.0], [[0.0, 0.0], [2.0, 0.0], [2.0, 4.0]])
    >>> path(1.0)  # at the second key's time, at the second key
    array([2., 0.])
    >>> path(5.0)  # after the last key: held there
    array([2., 4.])
    """
    return catmull_rom(
        positions, tension=tension, closed=closed, end=end, end_tangents=end_tangents,
        knots=times, out_of_range=out_of_range,
    )  # fmt: skip


def _knotted_tangents(
    points: FloatArray,
    widths: FloatArray,
    scale: float,
    closed: bool,
    condition: str,
    given: FloatArray | None,
) -> FloatArray:
    """Per-segment tangents in ``u`` (``h_i dP/dx``) of Catmull-Rom on knots ``widths`` apart.

    The Barry-Goldman blend of the module notes with ``dt`` the knot widths; an open spline's
    phantom intervals repeat its end widths.
    """
    arriving, leaving = _neighbour_chords(points, closed)
    dt_out = widths if closed else np.concatenate([widths, widths[-1:]])
    dt_in = np.roll(dt_out, 1) if closed else np.concatenate([widths[:1], widths])
    outgoing, incoming = _barry_goldman(arriving, leaving, dt_in, dt_out)
    outgoing *= scale
    incoming *= scale
    if not closed:
        if given is not None:  # clamped ends are given in x
            given = given * np.array([[widths[0]], [widths[-1]]])
        _apply_end_condition(outgoing, incoming, points, condition, given)
    return _segment_tangents(outgoing, incoming, closed)


def _catmull_rom_tangents(
    knots: FloatArray,
    exponent: float,
    scale: float,
    closed: bool,
    condition: str,
    given: FloatArray | None,
) -> FloatArray:
    """Per-segment tangents of :func:`catmull_rom`, shape (n_segments, 2, dim)."""
    n = knots.shape[0]
    n_segments = n if closed else n - 1
    leaving = (np.roll(knots, -1, axis=0) - knots)[:n_segments]
    nondegenerate = np.any(leaving != 0.0, axis=1)
    tangents = np.zeros((n_segments, 2, knots.shape[1]))
    if exponent == 0.0 or nondegenerate.all():
        kept_points, kept_segments = knots, np.arange(n_segments)
    else:  # drop repeated points so no knot interval is zero
        kept_segments = np.flatnonzero(nondegenerate)
        kept_points = knots[kept_segments]
        if not closed:
            kept_points = np.concatenate([kept_points, knots[-1:]])
    if kept_segments.size and kept_points.shape[0] >= 2:
        outgoing, incoming = _catmull_rom_knot_tangents(kept_points, exponent, closed)
        outgoing *= scale
        incoming *= scale
        if not closed:
            _apply_end_condition(outgoing, incoming, kept_points, condition, given)
        tangents[kept_segments] = _segment_tangents(outgoing, incoming, closed)
    return tangents


def distinct_reach(get: Callable[[int], FloatArray], n: int, closed: bool, first: int,
                   stop: int) -> tuple[int, int]:  # fmt: skip
    """Knots two distinct neighbours before knot ``first`` and after knot ``stop``.

    ``get(i)`` is knot ``i`` of ``n``; modulo ``n`` on a loop, stopping at an open curve's ends.
    """
    reach = []
    for step, index in ((-1, first), (1, stop)):
        distinct = 0
        while distinct < 2 and (closed or 0 <= index + step < n) and abs(index - first) <= n:
            if np.any(get((index + step) % n) != get(index % n)):
                distinct += 1
            index += step
        reach.append(index)
    return reach[0], reach[1]


def catmull_rom_segment_tangents(
    knots: FloatArray,
    alpha: float,
    tension: float,
    closed: bool,
    end: str | None,
    end_tangents: FloatArray | None,
    first: int,
    stop: int,
) -> FloatArray:
    """Tangents of segments ``[first, stop)`` of ``catmull_rom(knots, ...)``, from nearby knots.

    A Catmull-Rom tangent depends on its knot's nearest distinct neighbours, so the segments
    are computed from a window of knots around them, wide enough that the window's own ends
    (where it applies end conditions of its own) are never used: the result equals the slice
    of the whole curve's tangents. Arguments are as for :func:`catmull_rom`, already
    validated; returns shape (stop - first, 2, dim).
    """
    n = knots.shape[0]
    condition, given = _validate_end(end, end_tangents, closed, knots.shape[1])
    low, high = distinct_reach(knots.__getitem__, n, closed, first, stop)
    low, high = low - 1, high + 1  # plus one knot
    if high - low + 1 >= n:  # the window is the whole curve
        window, offset, open_window = knots, 0, not closed
    elif closed:
        window, offset, open_window = knots[np.arange(low, high + 1) % n], low, True
    else:
        low, high = max(low, 0), min(high, n - 1)
        window, offset, open_window = knots[low : high + 1], low, True
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        tangents = _catmull_rom_tangents(
            window,
            alpha,
            1.0 - tension,
            not open_window,
            condition if open_window and not closed else "closed",
            given,
        )
    _check_finite_tangents(tangents, "`points` and `tension`")
    if not open_window:
        return tangents[first:stop]
    # a window's artificial ends get end conditions that the curve does not have; the
    # segments asked for lie at least two distinct knots inside them
    return tangents[first - offset : stop - offset]


def _per_point(value: npt.ArrayLike, name: str, n: int) -> FloatArray:
    """A scalar or one value per point, as a column of shape (n, 1)."""
    array = as_float_array(value, name)
    if array.ndim == 0:
        return np.full((n, 1), float(array))
    if array.shape != (n,):
        raise ValueError(
            f"`{name}` must be a scalar or have shape ({n},) (one per point), "
            f"got shape {array.shape}"
        )
    return array[:, np.newaxis]


@keyword_only_options(
    "tension", "continuity", "bias", "closed", "end", "end_tangents", "extrapolate"
)
def kochanek_bartels(
    points: npt.ArrayLike,
    *,
    tension: npt.ArrayLike = 0.0,
    continuity: npt.ArrayLike = 0.0,
    bias: npt.ArrayLike = 0.0,
    closed: bool = False,
    end: str | None = None,
    end_tangents: npt.ArrayLike | None = None,
    out_of_range: SplineOutOfRange = DEFAULT_OUT_OF_RANGE,
    extrapolate: bool | None = None,
) -> HermiteSpline:
    """A Kochanek-Bartels (TCB) spline through ``points`` on the uniform parameterisation.

    At point ``i`` with arriving chord ``a = P_i - P_{i-1}`` and leaving chord
    ``b = P_{i+1} - P_i``, the tangent leaving the point (start of segment ``i``) is
    ``(1-T)(1+B)(1+C)/2 a + (1-T)(1-B)(1-C)/2 b`` and the tangent arriving at it (end of segment
    ``i - 1``) is ``(1-T)(1+B)(1-C)/2 a + (1-T)(1-B)(1+C)/2 b``. All zero gives uniform
    Catmull-Rom; ``C = -1`` makes box corners (each side follows its own chord).

    Parameters
    ----------
    points : array_like, shape (n, dim)
        The points the curve passes through, ``n >= 2``.
    tension, continuity, bias : float or array_like of shape (n,), default 0.0
        The T, C and B parameters, one for all points or one per point.
    closed : bool, default False
        Make a loop.
    end : {"extrapolate", "natural", "clamped"}, optional
        End condition of an open spline, as in :func:`catmull_rom`.
    end_tangents : array_like, shape (2, dim), optional
        Start and end tangents for ``end="clamped"``.
    out_of_range : {"error", "clamp", "extrapolate"}, default "error"
        As for :func:`catmull_rom`.
    extrapolate : bool, optional
        Deprecated, as for :func:`catmull_rom`.

    Returns
    -------
    HermiteSpline
        With per-segment tangents (they differ across a knot when continuity is nonzero).

    Examples
    --------
    >>> points = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    >>> corner = kochanek_bartels(points, continuity=[0.0, -1.0, 0.0])
    >>> corner.segment_tangents[0, 1], corner.segment_tangents[1, 0]  # arriving, leaving P[1]
    (array([1., 1.]), array([ 1., -1.]))
    """
    knots = as_points(points)
    closed = check_flag(closed, "closed")
    mode = resolve_out_of_range(out_of_range, extrapolate, "kochanek_bartels", stacklevel=5)
    n = knots.shape[0]
    t = _per_point(tension, "tension", n)
    c = _per_point(continuity, "continuity", n)
    b = _per_point(bias, "bias", n)
    condition, given = _validate_end(end, end_tangents, closed, knots.shape[1])
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is checked below
        arriving, leaving = _neighbour_chords(knots, closed)
        outgoing = 0.5 * (1 - t) * ((1 + b) * (1 + c) * arriving + (1 - b) * (1 - c) * leaving)
        incoming = 0.5 * (1 - t) * ((1 + b) * (1 - c) * arriving + (1 - b) * (1 + c) * leaving)
        if not closed:
            _apply_end_condition(outgoing, incoming, knots, condition, given)
        tangents = _segment_tangents(outgoing, incoming, closed)
    _check_finite_tangents(tangents, "`points`, `tension`, `continuity` and `bias`")
    return HermiteSpline(knots, tangents, closed=closed, out_of_range=mode)
