"""Knots: a spline's parameter as a value ``x`` of the user's (a time, scipy's breakpoints).

A spline with knots ``x_0 < x_1 < ... < x_n`` (an open spline's ``n`` points; a closed one has
one more knot, the end of its period) runs segment ``i`` over ``[x_i, x_{i+1})`` with local
parameter ``t = (x - x_i) / h_i``, ``h_i = x_{i+1} - x_i``; the last segment also owns
``x_n``. Its tangents are ``dP/dx``. Internally every layer works in hermite's unit parameter
``u = i + t``, on segment tangents ``h_i dP/dx``, so the cubics, the tables and the searches
are those of the same curve without knots; this module converts at the edges: ``x`` to
segment and ``t`` for evaluation (the ``nu``-th derivative is the segment's ``d^nu/dt^nu``
over ``h_i^nu``), ``u`` to ``x`` for what the tables return, ``x`` to ``u`` for what they take.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hermite._quadrature import FALLING
from hermite._validation import FloatArray, SplineOutOfRange, as_float_array, scaled_norm

__all__ = [
    "KNOT_SPACINGS",
    "check_knots",
    "evaluate_in_x",
    "in_domain",
    "spaced_knots",
    "u_from_x",
    "x_from_u",
]

KNOT_SPACINGS = ("uniform", "centripetal", "chordal")


def check_knots(knots: object, n_points: int, closed: bool) -> FloatArray:
    """Finite, strictly increasing knots: ``n_points`` of them, one more on a closed spline."""
    values = as_float_array(knots, "knots")
    count = n_points + 1 if closed else n_points
    if values.shape != (count,):
        raise ValueError(
            f"`knots` must have shape ({count},) for {n_points} points"
            f"{' on a closed spline (the last knot ends the period)' if closed else ''}, "
            f"got shape {values.shape}"
        )
    with np.errstate(over="ignore"):
        widths = np.diff(values)
    if not np.all(widths > 0.0):
        k = int(np.flatnonzero(~(widths > 0.0))[0])
        raise ValueError(
            f"`knots` must be strictly increasing, got knots[{k}] = {float(values[k])!r} and "
            f"knots[{k + 1}] = {float(values[k + 1])!r}"
        )
    if not np.isfinite(widths).all():
        raise ValueError("`knots` are too far apart: their differences overflow float64")
    values.flags.writeable = False
    return values


def _segments(
    knots: FloatArray, x: FloatArray, closed: bool
) -> tuple[npt.NDArray[np.intp], FloatArray]:
    """Segment index and local ``t`` of each ``x``, wrapped into a closed spline's period.

    Outside an open spline ``t`` runs past [0, 1] on the end segments (extrapolation).
    """
    first, last = knots[0], knots[-1]
    if closed:  # into [x_0, x_n): float % is exact; a value that rounds up to x_n is x_0
        x = first + np.mod(x - first, last - first)
        x = np.where(x >= last, first, x)
    n_segments = knots.shape[0] - 1
    segment = np.clip(np.searchsorted(knots, x, side="right") - 1, 0, n_segments - 1)
    start, width = knots[segment], knots[segment + 1] - knots[segment]
    return segment, (x - start) / width


def evaluate_in_x(
    coefficients: FloatArray,
    end: FloatArray,
    knots: FloatArray,
    x: FloatArray,
    nu: int,
    closed: bool,
    mode: SplineOutOfRange,
) -> FloatArray:
    """The ``nu``-th derivative with respect to ``x`` at each ``x`` (flat), shape (m, dim).

    ``coefficients`` (n_segments, 4, dim) are the segments' power-basis coefficients in ``t``
    and ``end`` the exact last point and incoming tangent (in ``u``). ``mode`` is applied to an
    open spline's values outside ``[x_0, x_n]`` ("error" raises naming ``u``, the argument).
    """
    if not closed:
        low, high = float(knots[0]), float(knots[-1])
        x = in_domain(x, low, high, mode, f"[{low!r}, {high!r}] (the knots)")
    segment, t = _segments(knots, x, closed)
    c = coefficients[segment]
    t = t[:, np.newaxis]
    values = np.zeros((x.shape[0], coefficients.shape[2]))
    for k in range(3 - nu, -1, -1):  # Horner on the derivative's coefficients, as the kernels
        values = values * t + FALLING[nu, k] * c[:, k + nu]
    if not closed and nu <= 1:  # the last knot exactly, as the kernels give it without knots
        at_end = x == knots[-1]
        values[at_end] = end[nu]
    width = (knots[segment + 1] - knots[segment])[:, np.newaxis]
    scaled: FloatArray = values / width**nu if nu else values
    return scaled


def in_domain(values: FloatArray, low: float, high: float, mode: SplineOutOfRange,
              domain: str) -> FloatArray:  # fmt: skip
    """An open spline's parameters ``values`` against its domain ``[low, high]``, by ``mode``.

    "error" raises naming ``u`` (the argument of a spline call) and ``domain`` (its text);
    "clamp"
    returns them clipped (a copy); "extrapolate" returns them as they are.
    """
    if mode == "extrapolate" or not values.size:
        return values
    least, most = float(values.min()), float(values.max())
    if least >= low and most <= high:
        return values
    if mode == "error":
        raise ValueError(
            f"`u` must lie in {domain} for this open spline with "
            "out_of_range='error' (pass out_of_range='clamp' or 'extrapolate' to accept it), "
            f"got {least if least < low else most!r}"
        )
    return np.clip(values, low, high)


def x_from_u(knots: FloatArray, u: FloatArray) -> FloatArray:
    """The knots' parameter ``x`` at hermite's ``u`` in ``[0, n_segments]`` (knots exactly)."""
    n_segments = knots.shape[0] - 1
    segment = np.clip(np.floor(u).astype(np.int64), 0, n_segments - 1)
    t = u - segment
    width = knots[segment + 1] - knots[segment]
    x: FloatArray = np.where(t >= 1.0, knots[segment + 1], knots[segment] + t * width)
    return x


def u_from_x(knots: FloatArray, x: FloatArray, closed: bool) -> FloatArray:
    """Hermite's ``u`` at each ``x``: wrapped on a loop, within the knots on an open spline."""
    segment, t = _segments(knots, x, closed)
    u: FloatArray = np.minimum(t, 1.0) + segment
    return u


def spaced_knots(points: FloatArray, spacing: str, closed: bool) -> FloatArray:
    """Knots from 0 spaced by the points: 1 apart, ``|chord| ** 0.5`` or ``|chord|``."""
    chords = np.diff(np.concatenate([points, points[:1]]) if closed else points, axis=0)
    exponent = {"uniform": 0.0, "centripetal": 0.5, "chordal": 1.0}[spacing]
    lengths = scaled_norm(chords)[:, 0]
    if exponent and not np.all(lengths > 0.0):
        k = int(np.flatnonzero(~(lengths > 0.0))[0])
        raise ValueError(
            f"`points` {k} and {(k + 1) % points.shape[0]} coincide: knots spaced "
            f"{spacing!r} need distinct neighbouring points"
        )
    steps = lengths**exponent
    return np.concatenate([[0.0], np.cumsum(steps)])
