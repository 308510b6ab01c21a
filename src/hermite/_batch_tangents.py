"""Catmull-Rom tangents and power coefficients of many paths at once, in shared ragged buffers.

Layer: batches of paths (above tangents; :mod:`hermite.batch` builds on it).

Path ``i`` of a batch is ``points[offsets[i]:offsets[i + 1]]``. :func:`batch_coefficients`
gives every path's segment tangents and power-basis coefficients, equal bit for bit to the
concatenation of ``catmull_rom(path_i, ...).segment_tangents`` and ``.coefficients``, with
NumPy operations over the whole batch and no Python loop over the paths.

How it stays bitwise equal
--------------------------
Every formula below mirrors one of :mod:`hermite.tangents` (``_neighbour_chords``,
``_barry_goldman``, ``_apply_end_condition``, ``_segment_tangents``; the knot-spacing check is
``check_knot_spacing`` itself) or :mod:`hermite._bezier` (``power_coefficients``), written here
over the concatenated arrays with the same elementwise operations in the same order;
``tests/test_batch_tangents.py`` proves them equal bit for bit against the one-path code. A
NumPy ufunc gives each element the same result whatever the array's length, so gathering a
path's rows out of the batch changes no bit. The repeated points an alpha > 0 path drops are
dropped per path, by a mask over the whole batch: each path's kept points lie consecutively in
one buffer (``kept``), and each kept point knows its neighbours there (the previous and next
kept point of its own path, wrapping on a loop), so the open ends' phantom chords and a loop's
wrap are index arrays, not per-path code.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hermite._validation import FloatArray, IntArray, scaled_norm
from hermite.basis import HERMITE_MATRIX
from hermite.tangents import check_knot_spacing

__all__ = ["batch_coefficients"]

_Index = npt.NDArray[np.intp]

_END_CONDITIONS = ("extrapolate", "natural", "clamped")


def batch_coefficients(
    points: FloatArray,
    offsets: IntArray,
    alpha: float,
    tension: float,
    closed: bool,
    end: str,
    end_tangents: FloatArray | None,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Catmull-Rom segment tangents and power coefficients of every path of a batch.

    Parameters
    ----------
    points : ndarray of float64, shape (N, dim)
        All paths' points, path after path; finite (not checked here).
    offsets : ndarray of int64, shape (n_paths + 1,)
        Path ``i`` is ``points[offsets[i]:offsets[i + 1]]``; ``offsets[0] == 0``,
        ``offsets[-1] == N`` and every path has at least 2 points (not checked here).
    alpha : float
        Knot-spacing exponent in [0, 1], as for :func:`hermite.catmull_rom`.
    tension : float
        Cardinal tension: every generated tangent is scaled by ``1 - tension``.
    closed : bool
        Every path is a loop (``n_i`` segments) or none is (``n_i - 1`` segments).
    end : {"extrapolate", "natural", "clamped"}
        End condition of open paths, as for :func:`hermite.catmull_rom`. Not used when
        ``closed`` (pass ``"closed"``, the name ``catmull_rom`` gives a loop's ends).
    end_tangents : ndarray of float64, shape (n_paths, 2, dim), or None
        Each path's start and end tangent for ``end="clamped"``, else None (not used when
        ``closed``).

    Returns
    -------
    segment_tangents : ndarray of float64, shape (S, 2, dim)
        Each segment's outgoing and incoming tangent, path after path.
    coefficients : ndarray of float64, shape (S, 4, dim)
        Each segment's power-basis coefficients (of ``1, t, t^2, t^3``).
    segment_offsets : ndarray of int64, shape (n_paths + 1,)
        Path ``i``'s segments are ``segment_offsets[i]:segment_offsets[i + 1]``.

    Raises
    ------
    ValueError
        For an open path's ``end`` outside the three conditions or ``end_tangents`` given
        exactly when ``end`` is not ``"clamped"``; and for the first path whose tangents or
        coefficients overflow float64 (naming it: ``path 17``), where ``catmull_rom`` on that
        path alone would raise.

    Examples
    --------
    >>> points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    >>> tangents, coefficients, segments = batch_coefficients(
    ...     points, np.array([0, 2, 5]), 0.0, 0.0, False, "extrapolate", None
    ... )
    >>> segments  # one segment, then two
    array([0, 1, 3])
    >>> tangents[:, 0, 0]  # outgoing tangents: (P[1] - P[-1]) / 2 with phantom ends
    array([1., 2., 2.])
    """
    if not closed and (
        end not in _END_CONDITIONS or (end == "clamped") != (end_tangents is not None)
    ):
        raise ValueError(
            "`end` must be 'extrapolate', 'natural' or 'clamped' on open paths, and "
            f"`end_tangents` given exactly with 'clamped', got end={end!r} and "
            f"end_tangents={'None' if end_tangents is None else 'an array'}"
        )
    exponent, scale = float(alpha), 1.0 - float(tension)
    starts, ends, segment_offsets = _segment_ends(offsets, closed)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        tangents = _tangents(
            points, offsets, starts, ends, segment_offsets, exponent, scale, closed,
            end, end_tangents,
        )  # fmt: skip
        # power_coefficients: geometry [P0, T0, P1, T1] per segment, the same einsum
        geometry = np.stack([points[starts], tangents[:, 0], points[ends], tangents[:, 1]], 1)
        coefficients: FloatArray = np.einsum("kj,sjd->skd", HERMITE_MATRIX, geometry)
    if not (np.isfinite(tangents).all() and np.isfinite(coefficients).all()):
        _raise_first_failure(
            points, offsets, segment_offsets, tangents, coefficients, geometry, exponent
        )
    return tangents, coefficients, segment_offsets


def _segment_ends(offsets: IntArray, closed: bool) -> tuple[_Index, _Index, IntArray]:
    """Each segment's first and last point (indices into ``points``), and segment offsets.

    As ``_bezier.segment_end_points``: an open path's segments start at every point but its
    last; a loop's last segment ends at its first point.
    """
    counts = np.diff(offsets)
    n = int(offsets[-1])
    if closed:
        segment_offsets = offsets.astype(np.int64, copy=True)
        starts = np.arange(n, dtype=np.intp)
        ends = starts + 1
        ends[offsets[1:] - 1] = offsets[:-1]
        return starts, ends, segment_offsets
    segment_offsets = np.concatenate([[0], np.cumsum(counts - 1)]).astype(np.int64)
    not_last = np.ones(n, dtype=bool)
    not_last[offsets[1:] - 1] = False
    starts = np.flatnonzero(not_last)
    return starts, starts + 1, segment_offsets


def _tangents(
    points: FloatArray,
    offsets: IntArray,
    starts: _Index,
    ends: _Index,
    segment_offsets: IntArray,
    exponent: float,
    scale: float,
    closed: bool,
    end: str,
    end_tangents: FloatArray | None,
) -> FloatArray:
    """Segment tangents (S, 2, dim) of every path (``tangents._catmull_rom_tangents``).

    A path computes its tangents on its kept points: all of them with alpha 0, else one of
    each run of repeated consecutive points; its segments between repeated points keep zero
    tangents, and a path of one point repeated has zero tangents only.
    """
    tangents = np.zeros((starts.shape[0], 2, points.shape[1]))
    leaving = points[ends] - points[starts]
    kept_segment = (
        np.ones(starts.shape[0], dtype=bool) if exponent == 0.0 else np.any(leaving != 0.0, axis=1)
    )
    before = np.concatenate([[0], np.cumsum(kept_segment)])
    kept_per_path = before[segment_offsets[1:]] - before[segment_offsets[:-1]]
    computed = kept_per_path > 0  # a loop with one kept segment cannot be: it has two
    # kept points: the starts of the kept segments, and an open path's last point
    kept_point = np.zeros(points.shape[0], dtype=bool)
    kept_point[starts[kept_segment]] = True
    if not closed:
        kept_point[offsets[1:][computed] - 1] = True
    kept_index = np.flatnonzero(kept_point)
    kept = points[kept_index]
    per_path = kept_per_path if closed else kept_per_path + computed
    kept_offsets = np.concatenate([[0], np.cumsum(per_path)])
    first = kept_offsets[:-1][computed]
    last = kept_offsets[1:][computed] - 1
    outgoing, incoming, following = _knot_tangents(kept, first, last, exponent, closed)
    outgoing *= scale
    incoming *= scale
    if not closed:
        given = None if end_tangents is None else end_tangents[computed]
        _apply_end_condition(outgoing, incoming, kept, first, last, end, given)
        following = np.delete(following, last)  # an open path's last point starts nothing
        leaving_point = np.delete(np.arange(kept.shape[0]), last)
    else:
        leaving_point = np.arange(kept.shape[0])
    segments = np.flatnonzero(kept_segment)  # in the order of their kept start points
    tangents[segments, 0] = outgoing[leaving_point]
    tangents[segments, 1] = incoming[following]
    return tangents


def _knot_tangents(
    kept: FloatArray, first: _Index, last: _Index, exponent: float, closed: bool
) -> tuple[FloatArray, FloatArray, _Index]:
    """Outgoing and incoming unit-segment tangents at every kept point, and each one's next.

    Mirrors ``tangents._catmull_rom_knot_tangents``, ``_neighbour_chords`` and
    ``_barry_goldman`` per path of ``kept`` (path ``j`` is rows ``first[j]..last[j]``).
    """
    m = kept.shape[0]
    tail = np.arange(m)  # the chord leaving point k is kept[head[k]] - kept[tail[k]]
    head = tail + 1
    previous = tail - 1  # the point whose leaving chord arrives at point k
    if closed:  # np.roll within each path
        head[last] = first
        previous[first] = last
        following = head.copy()
    else:  # phantom chords: the first chord arrives at the first point, the last leaves the last
        following = head.copy()
        tail[last] = last - 1
        head[last] = last
        previous[first] = first
    leaving = kept[head] - kept[tail]
    arriving = leaving[previous]
    dt_out = scaled_norm(leaving)[:, 0] ** exponent
    dt_in = dt_out[previous]
    # m = (dt_out v_in + dt_in v_out) / (dt_in + dt_out), with v = chord / dt
    slope = (
        (dt_out / dt_in)[:, np.newaxis] * arriving + (dt_in / dt_out)[:, np.newaxis] * leaving
    ) / (dt_in + dt_out)[:, np.newaxis]
    return slope * dt_out[:, np.newaxis], slope * dt_in[:, np.newaxis], following


def _apply_end_condition(
    outgoing: FloatArray,
    incoming: FloatArray,
    kept: FloatArray,
    first: _Index,
    last: _Index,
    end: str,
    given: FloatArray | None,
) -> None:
    """Overwrite each open path's two end tangents in place (``tangents._apply_end_condition``)."""
    if end == "clamped":
        assert given is not None
        outgoing[first], incoming[last] = given[:, 0], given[:, 1]
    elif end == "natural":
        line = last - first == 1  # two kept points: both ends free, the straight line
        start, stop = first[line], last[line]
        outgoing[start] = kept[start + 1] - kept[start]
        incoming[stop] = kept[stop] - kept[stop - 1]
        start, stop = first[~line], last[~line]  # P''(0) = 0 and P''(1) = 0
        outgoing[start] = 0.5 * (3.0 * (kept[start + 1] - kept[start]) - incoming[start + 1])
        incoming[stop] = 0.5 * (3.0 * (kept[stop] - kept[stop - 1]) - outgoing[stop - 1])


def _raise_first_failure(
    points: FloatArray,
    offsets: IntArray,
    segment_offsets: IntArray,
    tangents: FloatArray,
    coefficients: FloatArray,
    geometry: FloatArray,
    exponent: float,
) -> None:
    """Raise the error ``catmull_rom`` raises on the first path that fails, naming the path.

    Path by path, ``catmull_rom`` checks the tangents (the knot spacing first, with alpha > 0)
    and then ``HermiteSpline`` the coefficients.
    """
    bad_tangent = ~np.isfinite(tangents).all(axis=(1, 2))
    bad_coefficient = ~np.isfinite(coefficients).all(axis=(1, 2))
    n_paths = offsets.shape[0] - 1
    by_tangent, by_coefficient = n_paths, n_paths
    if bad_tangent.any():
        by_tangent = _path_of(segment_offsets, int(np.argmax(bad_tangent)))
    if bad_coefficient.any():
        by_coefficient = _path_of(segment_offsets, int(np.argmax(bad_coefficient)))
    if by_tangent <= by_coefficient:
        path = by_tangent
        if exponent > 0.0:
            check_knot_spacing(
                points[offsets[path] : offsets[path + 1]], exponent, f" of path {path}"
            )
        raise ValueError(
            f"`points` and `tension` of path {path} give tangents that overflow float64: "
            "scale the points down, or bring the shape parameters nearer 0"
        )
    path = by_coefficient
    low, high = segment_offsets[path], segment_offsets[path + 1]
    raise ValueError(
        f"`points` and the tangents of path {path} are too large: the cubic coefficients "
        f"overflow float64 (largest magnitude {np.abs(geometry[low:high]).max():.3g}); "
        "scale the curve down"
    )


def _path_of(segment_offsets: IntArray, segment: int) -> int:
    """The path segment ``segment`` belongs to."""
    return int(np.searchsorted(segment_offsets, segment, side="right")) - 1
