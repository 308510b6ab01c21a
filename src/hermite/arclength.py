"""Layer 3: arc-length tables, to move along a spline by distance instead of by parameter.

Two kinds of table, one interface:

Chord table (``samples_per_segment=k``)
    The explainer's method: sample every segment at ``k`` equal parameter steps, sum the chord
    lengths, and answer "where is the curve at distance d" by searching the table and
    interpolating the parameter linearly. Its error (it underestimates every length) falls
    like ``k**-2``; :attr:`ArcLengthTable.max_error` states it, from an accurate table.
Certified table (``tolerance=tol``, the default)
    Adaptive subdivision of every segment with Clenshaw-Curtis quadrature of ``|P'(u)|`` and a
    quintic Hermite inverse ``u(s)`` per interval (matching ``du/ds = 1/|P'|`` and its
    derivative), refined until ``|s(param_at(d)) - d| <= tol * length`` at every check node.

Queries locate the interval through a bucket index (constant time, whatever the curve's size)
and run in numba kernels; each kernel has a NumPy reference in
:mod:`hermite._arclength_reference`. Builds of more than 4096 segments and batches of more than
65536 distances are split over threads, one per core (the kernels release the GIL); set
``HERMITE_NUM_THREADS=1`` to keep them on the calling thread.

Distances
---------
Distances run over ``[0, length]``. Closed curves wrap any distance around the loop. On open
curves, distances outside are clamped to the ends (``out_of_range="clamp"``, the default) or
raise ``ValueError`` (``out_of_range="error"``). NaN and infinite distances always raise.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Hashable
from typing import Literal, TypeVar

import numpy as np
import numpy.typing as npt

from hermite import _arclength_build as _build
from hermite import _arclength_kernels as _kernels
from hermite import _table_layout as layout
from hermite import _threads
from hermite._cache import DerivedCache
from hermite._deprecation import keyword_only_options
from hermite._validation import (
    FloatArray,
    as_float_array,
    as_real,
    check_choice,
    check_derivative_order,
    check_samples,
    check_tolerance,
    read_only,
)
from hermite.closest import closest_parameter
from hermite.spline import HermiteSpline

__all__ = ["DEFAULT_TOLERANCE", "ArcLengthTable", "sample_by_distance"]

DEFAULT_TOLERANCE = 1e-10
MIN_TOLERANCE = 1e-14  # below this, float64 rounding of the cumulative sums dominates
OutOfRange = Literal["clamp", "error"]
_OUT_OF_RANGE = ("clamp", "error")
T = TypeVar("T")


class ArcLengthTable:
    """Distance along a spline and the inverse map, for motion at constant speed.

    Parameters
    ----------
    spline : HermiteSpline
        The curve.
    samples_per_segment : int, optional
        Build the explainer's chord table with this many chords per segment (at least 1).
    tolerance : float, optional
        Build a certified table with ``|s(param_at(d)) - d| <= tolerance * length`` (relative
        tolerance in ``[1e-14, 0.1]``). The default when neither option is given is
        ``1e-10``. Give one of the two, not both.
    out_of_range : {"clamp", "error"}, default "clamp"
        What distances outside ``[0, length]`` do on an open curve (closed curves wrap).

    Attributes
    ----------
    spline : HermiteSpline
        The curve the table measures.
    length : float
        Total length (the chord sum for chord tables).
    segment_lengths : ndarray, shape (n_segments,)
        Length of each segment, read-only.
    max_error : float
        Bound on ``|s(param_at(d)) - d|`` over all ``d``, in distance units, where ``s`` is the
        true arc length (see :attr:`max_error`).
    n_intervals : int
        Number of table intervals.

    Examples
    --------
    >>> import numpy as np
    >>> from hermite import catmull_rom
    >>> line = catmull_rom([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]], alpha=0.0)
    >>> table = ArcLengthTable(line)
    >>> round(table.length, 12)
    3.0
    >>> table.sample_by_distance([0.5, 2.0])
    array([[0.5, 0. ],
           [2. , 0. ]])
    >>> table.sample_by_distance(2.0, nu=1)  # unit tangent
    array([1., 0.])
    """

    __slots__ = (
        "__weakref__",
        "_buffer",
        "_clamp",
        "_closed",
        "_dim",
        "_length",
        "_max_error",
        "_memo",
        "_samples",
        "_segment_lengths",
        "_segment_stats",
        "_spline",
        "_tolerance",
    )

    @keyword_only_options("samples_per_segment", "tolerance", "out_of_range")
    def __init__(
        self,
        spline: HermiteSpline,
        *,
        samples_per_segment: int | None = None,
        tolerance: float | None = None,
        out_of_range: OutOfRange = "clamp",
    ) -> None:
        if not isinstance(spline, HermiteSpline):
            raise TypeError(
                f"`spline` must be a HermiteSpline, got {type(spline).__name__} "
                "(build one with hermite.catmull_rom or hermite.HermiteSpline)"
            )
        self._spline = spline
        self._memo = DerivedCache()  # derived objects: frame tables
        self._clamp = check_choice(out_of_range, "out_of_range", _OUT_OF_RANGE) == "clamp"
        if samples_per_segment is not None and tolerance is not None:
            raise ValueError(
                "give `samples_per_segment` (chord table) or `tolerance` (certified table), "
                f"not both: got {samples_per_segment!r} and {tolerance!r}"
            )
        coefficients = spline.coefficients
        _build.check_rates(coefficients)
        if samples_per_segment is not None:
            self._samples: int | None = check_samples(samples_per_segment)
            self._tolerance: float | None = None
        else:
            self._samples = None
            self._tolerance = check_tolerance(
                DEFAULT_TOLERANCE if tolerance is None else tolerance, MIN_TOLERANCE, 0.1
            )
        u_nodes, s_nodes, inverse, stats = _build.build_segments(
            coefficients, self._samples, self._tolerance
        )
        self._store(spline, [u_nodes], [s_nodes], [inverse], stats)

    def _store(
        self,
        spline: HermiteSpline,
        u_parts: list[FloatArray],
        s_parts: list[FloatArray],
        inverse_parts: list[FloatArray],
        stats: FloatArray | None,
    ) -> None:
        """Pack the intervals of ``spline``'s whole curve, given in parts, into the buffer."""
        self._max_error: float | None = None
        self._segment_stats: FloatArray | None = None
        if stats is not None:
            self._segment_stats = read_only(stats)
            self._max_error = _build.max_error(stats)
        length = next(float(part[-1]) for part in reversed(s_parts) if part.size)
        if not (math.isfinite(length) and math.isfinite(self._max_error or 0.0)):
            raise ValueError(
                "`spline` is too large for float64 arc lengths (squared speeds overflow; "
                f"largest coefficient {np.abs(spline.coefficients).max():.3g}): scale the curve "
                "down"
            )
        buffer, views = _build.pack(
            spline.coefficients, u_parts, s_parts, inverse_parts, spline.closed,
            self._tolerance is not None,
        )  # fmt: skip
        self._buffer = read_only(buffer)
        # plain Python copies of header values, for the scalar fast path
        self._length = float(buffer[layout.LENGTH])
        self._closed = spline.closed
        self._dim = spline.dim
        starts = views.s_nodes[views.segment_first.astype(np.intp)]
        self._segment_lengths = read_only(np.diff(starts))

    def with_segments(self, spline: HermiteSpline, first: int, stop: int) -> ArcLengthTable:
        """The table of ``spline``, which differs from this table's in segments ``[first, stop)``.

        ``spline`` must have this one's segments before ``first`` and, shifted by the change
        in the number of segments, after ``stop`` (as :meth:`HermiteSpline.with_segments`
        makes it); only the segments in between are measured, the rest of the table is
        reused. The result equals a table built from scratch, up to rounding in the distances
        after the edit (they are shifted instead of summed again). This is how
        :class:`hermite.EditablePath` re-measures an edit.

        Parameters
        ----------
        spline : HermiteSpline
            The edited curve, open or closed as this table's.
        first, stop : int
            The replaced segments of this table's spline, ``0 <= first <= stop <= n_segments``.

        Returns
        -------
        ArcLengthTable
            A new table with this one's options.
        """
        n_old = self._spline.n_segments
        if not isinstance(spline, HermiteSpline) or spline.closed != self._closed:
            raise TypeError("`spline` must be a HermiteSpline, open or closed as the table's")
        if not (isinstance(first, int) and isinstance(stop, int) and 0 <= first <= stop <= n_old):
            raise ValueError(
                f"`first` and `stop` must satisfy 0 <= first <= stop <= {n_old}, "
                f"got {first!r} and {stop!r}"
            )
        if spline.dim != self._dim or stop + spline.n_segments - n_old < first:
            raise ValueError("`spline` does not fit the replaced segments of this table")
        table = object.__new__(ArcLengthTable)
        table._spline = spline
        table._memo = DerivedCache()
        table._clamp = self._clamp
        table._samples = self._samples
        table._tolerance = self._tolerance
        parts = _build.splice(
            layout.unpack(self._buffer), self._segment_stats, spline.coefficients, first, stop,
            self._samples, self._tolerance,
        )  # fmt: skip
        table._store(spline, *parts)
        return table

    def derived(self, key: Hashable, build: Callable[[ArcLengthTable], T]) -> T:
        """A value derived from this table, built once per ``key`` and kept with the table.

        The accessor the layers above use for what they compute from a table (frame tables,
        keyed by their options). ``build`` receives an equal twin of this table that shares its
        buffer but not its cache, so the value kept does not refer back to this table. At most
        :data:`hermite._cache.MAX_DERIVED` (8) values are kept, the least recently used
        dropped first; threads asking at once share one build.
        """
        return self._memo.get(key, lambda: build(self._twin()))

    # -- properties ----------------------------------------------------------------------------

    @property
    def spline(self) -> HermiteSpline:
        """The curve this table measures."""
        return self._spline

    @property
    def length(self) -> float:
        """Total length of the curve according to the table."""
        return self._length

    @property
    def segment_lengths(self) -> FloatArray:
        """Read-only length of each segment, shape ``(n_segments,)``."""
        return self._segment_lengths

    @property
    def n_intervals(self) -> int:
        """Number of intervals in the table."""
        return int(self._buffer[layout.N_INTERVALS])

    @property
    def interval_distances(self) -> FloatArray:
        """Read-only distances at the boundaries of the intervals, shape ``(n_intervals + 1,)``."""
        return layout.unpack(self._buffer).s_nodes

    @property
    def samples_per_segment(self) -> int | None:
        """Chords per segment of a chord table; ``None`` for a certified table."""
        return self._samples

    @property
    def tolerance(self) -> float | None:
        """Relative tolerance of a certified table; ``None`` for a chord table."""
        return self._tolerance

    @property
    def max_error(self) -> float:
        """Bound on ``|s(param_at(d)) - d|`` for every ``d``, in distance units.

        For a certified table, an a-posteriori estimate: twice the largest inversion error found
        at the 31 check points of any interval (a margin for peaks between them), plus the
        summed quadrature error estimates; the build keeps it below ``tolerance * length``.

        For a chord table (computed on first access), over its intervals,
        ``max(|e_j|, |e_{j+1}|) + h**2 / 8 * max |P''|``: ``e_j`` is the table's error at node
        ``j`` against a certified table at tolerance 1e-13, ``h`` the parameter step, and the
        second term bounds linear interpolation of the parameter within an interval (``P''``
        is linear in ``u`` there, so its largest norm is at an end).
        """
        if self._max_error is None:
            self._max_error = self._chord_error_bound()
        return self._max_error

    def _chord_error_bound(self) -> float:
        reference = ArcLengthTable(self._spline, tolerance=1e-13)
        views = layout.unpack(self._buffer)
        u_nodes, s_nodes = views.u_nodes, views.s_nodes
        exact = reference.distance_at(u_nodes)
        if self._spline.closed:  # distance_at wraps the loop's end back to 0
            exact[-1] = reference.length
        node_error = np.abs(exact - s_nodes)
        # |P''| at both ends of each interval, on the interval's own segment (P'' jumps at knots)
        samples = self._samples or 1
        step = 1.0 / samples
        segment = np.repeat(np.arange(self._spline.n_segments), samples)
        t_start = np.tile(np.arange(samples) * step, self._spline.n_segments)
        a = self._spline.coefficients[segment]
        bends = [
            np.linalg.norm(6.0 * a[:, 3] * t[:, np.newaxis] + 2.0 * a[:, 2], axis=1)
            for t in (t_start, t_start + step)
        ]
        per_interval = np.maximum(node_error[:-1], node_error[1:]) + step**2 / 8.0 * np.maximum(
            *bends
        )
        return float(per_interval.max() + reference.max_error)

    # -- queries -------------------------------------------------------------------------------

    def _clamp_for(self, out_of_range: OutOfRange | None) -> bool:
        if out_of_range is None:
            return self._clamp
        return check_choice(out_of_range, "out_of_range", _OUT_OF_RANGE) == "clamp"

    @staticmethod
    def _distances(d: npt.ArrayLike) -> FloatArray:
        """Float64 distances without a copy where possible; the kernels check finiteness."""
        if type(d) is np.ndarray and d.dtype == np.float64:  # not subclasses (masked arrays)
            return d if d.flags.c_contiguous else d.copy(order="C")  # keeps 0-d shapes
        return as_float_array(d, "d")

    def _raise_bad_distance(self, distances: FloatArray, index: int, clamp: bool) -> None:
        value = float(distances.reshape(-1)[index])  # a Python float: its repr is the number
        where = tuple(int(i) for i in np.unravel_index(index, distances.shape))
        if not math.isfinite(value):
            raise ValueError(f"`d` must be finite, got {value!r} at index {where}")
        raise ValueError(
            f"`d` must lie in [0, {self.length!r}] on this open curve with "
            f"out_of_range='error', got {value!r} at index {where}"
        )

    def param_at(self, d: npt.ArrayLike, out_of_range: OutOfRange | None = None) -> FloatArray:
        """Spline parameter ``u`` at each distance ``d``.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve.
        out_of_range : {"clamp", "error"}, optional
            Override the table's policy for distances outside an open curve.

        Returns
        -------
        ndarray, shape (...)
            Parameters in ``[0, n_segments]``.

        Examples
        --------
        >>> from hermite import catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0], [1.0], [3.0]], alpha=0.0), tolerance=1e-12)
        >>> round(float(table.param_at(1.0)), 10)
        1.0
        """
        clamp = self._clamp_for(out_of_range)
        distances = self._distances(d)
        out = np.empty(distances.shape)
        bad = _threads.in_parallel(
            lambda d, o: _kernels.param_at(self._buffer, d, clamp, o),
            distances.reshape(-1),
            out.reshape(-1),
            _CHUNK_QUERIES,
        )
        if bad >= 0:
            self._raise_bad_distance(distances, bad, clamp)
        return out

    def distance_at(self, u: npt.ArrayLike) -> FloatArray:
        """Distance along the curve at each spline parameter ``u``: the inverse of :meth:`param_at`.

        Parameters
        ----------
        u : array_like, shape (...)
            Parameters in ``[0, n_segments]`` (any real value on a closed curve, wrapped).

        Returns
        -------
        ndarray, shape (...)
            Distances in ``[0, length]``: chord tables interpolate between their nodes,
            certified tables integrate the speed from the nearest node.

        Examples
        --------
        >>> from hermite import catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0], [1.0], [3.0]], alpha=0.0), tolerance=1e-12)
        >>> round(float(table.distance_at(2.0)), 10)
        3.0
        """
        params = as_float_array(u, "u")
        n_segments = self._spline.n_segments
        if not self._spline.closed and params.size:
            low, high = float(params.min()), float(params.max())
            if low < 0.0 or high > n_segments:
                raise ValueError(
                    f"`u` must lie in [0, {n_segments}] for this open spline, "
                    f"got {low if low < 0.0 else high!r}"
                )
        out = np.empty(params.shape)
        _kernels.distance_at(self._buffer, params.reshape(-1), out.reshape(-1))
        return out

    def closest_distance(
        self, points: npt.ArrayLike, near: npt.ArrayLike | None = None, window: float | None = None
    ) -> FloatArray:
        """Distance along the curve of its point nearest to each of ``points``.

        Each segment's nearest point is a root of a quintic, found with all the others, so the
        answer is exact to rounding in the parameter and to the table's accuracy in distance.
        A bounding-box hierarchy (built once per spline) skips the segments that cannot be
        nearest, so a batch on a long curve solves only a few segments per point.

        Parameters
        ----------
        points : array_like, shape (..., dim)
            Points in the curve's space.
        near : array_like, shape (...), optional
            Distances to search around, such as a follower's distance in the previous frame.
            Only the stretch of curve within ``window`` of ``near`` is searched (wrapping round
            a closed curve), so a point where the curve crosses itself, or passes close to
            itself, keeps to the part of the curve the follower is on instead of jumping to
            another. Broadcasts against ``points`` without its last axis.
        window : float, optional
            How far along the curve from ``near`` to search, either way; only with ``near``.
            By default a tenth of the length. A window of half the loop or more on a closed
            curve searches all of it.

        Returns
        -------
        ndarray, shape (...)
            Distances in ``[0, length]``. Where parts of the curve are equally near a point,
            either may be returned: their distances to the point agree to rounding.

        Examples
        --------
        >>> from hermite import catmull_rom
        >>> line = ArcLengthTable(catmull_rom([[0.0, 0.0], [4.0, 0.0]]))
        >>> line.closest_distance([[1.0, 3.0], [3.5, -1.0], [9.0, 0.0]])
        array([1. , 3.5, 4. ])

        A hairpin: the point is a little nearer the outward leg, but a follower coming back
        along the return leg stays on it.

        >>> hairpin = ArcLengthTable(catmull_rom([[0, 0], [4, 0], [4, 1], [0, 1]]))
        >>> round(float(hairpin.closest_distance([1.0, 0.45])), 6)
        0.960895
        >>> round(float(hairpin.closest_distance([1.0, 0.45], near=hairpin.length)), 6)
        8.256277
        """
        return self.distance_at(self._closest_parameter(points, near, window))

    def closest_point(
        self, points: npt.ArrayLike, near: npt.ArrayLike | None = None, window: float | None = None
    ) -> FloatArray:
        """The point of the curve nearest to each of ``points``, shape ``(..., dim)``.

        Arguments as for :meth:`closest_distance`.

        Examples
        --------
        >>> from hermite import catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0], [2.0, 0.0]]))
        >>> table.closest_point([[0.5, 3.0], [-1.0, 1.0]])
        array([[0.5, 0. ],
               [0. , 0. ]])
        """
        return self._spline(self._closest_parameter(points, near, window))

    def _closest_parameter(
        self, points: npt.ArrayLike, near: npt.ArrayLike | None, window: float | None
    ) -> FloatArray:
        if near is None:
            if window is not None:
                raise ValueError("`window` needs `near`: the distance to search around")
            return closest_parameter(self._spline, points)
        start = as_float_array(near, "near")
        queries = as_float_array(points, "points")
        lead = queries.shape[:-1]
        try:
            fits = np.broadcast_shapes(start.shape, lead) == lead
        except ValueError:
            fits = False
        if not fits:
            raise ValueError(
                f"`near` of shape {start.shape} must broadcast against the points' shape {lead}"
            )
        reach = 0.1 * self._length if window is None else as_real(window, "window")
        if not reach > 0.0:
            raise ValueError(f"`window` must be positive, got {reach!r}")
        length, n_segments = self._length, self._spline.n_segments
        if self._closed:
            if 2.0 * reach >= length:
                return closest_parameter(self._spline, queries)
            low = self.param_at(np.mod(start - reach, length))
            high = self.param_at(np.mod(start + reach, length))
            high = np.where(high < low, high + n_segments, high)  # the window wraps the seam
        else:
            low = self.param_at(np.clip(start - reach, 0.0, length))
            high = self.param_at(np.clip(start + reach, 0.0, length))
        return closest_parameter(self._spline, queries, np.stack([low, high], axis=-1))

    def sample_by_distance(
        self, d: npt.ArrayLike, nu: int = 0, out_of_range: OutOfRange | None = None
    ) -> FloatArray:
        """Points on the curve at distances ``d``, or their derivatives with respect to distance.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve.
        nu : int, default 0
            0 for positions, 1 for the unit tangent ``dP/ds``, 2 for the curvature vector
            ``d2P/ds2``. Where the speed is zero (to rounding: a zero tangent, a cusp, a
            zero-length segment) the curvature vector is zero and the unit tangent is its
            one-sided limit from the segment that owns the distance: ``-P''/|P''|`` arriving
            at the end of a segment (the end of an open curve), ``+P''/|P''|`` leaving the
            start of one (every other knot), ``P'''/|P'''|`` where ``P''`` vanishes too. So
            the direction never flips at a zero-speed point.
        out_of_range : {"clamp", "error"}, optional
            Override the table's policy for distances outside an open curve.

        Returns
        -------
        ndarray, shape (..., dim)
            A scalar ``d`` gives shape ``(dim,)``.

        Raises
        ------
        ValueError
            If ``d`` is NaN or infinite, or outside ``[0, length]`` on an open curve with
            ``out_of_range="error"``; if ``nu`` is not 0, 1 or 2.
        """
        if type(nu) is not int or not 0 <= nu <= 2:
            nu = check_derivative_order(nu, max_order=2)
        clamp = self._clamp if out_of_range is None else self._clamp_for(out_of_range)
        buffer = self._buffer
        if type(d) is float or type(d) is int or type(d) is np.float64:  # per-frame scalar call
            try:
                x = float(d)
            except OverflowError:  # an int beyond float64
                raise ValueError(
                    f"`d` must be finite, got an integer of {len(str(d))} digits"
                ) from None
            length = self._length
            if self._closed:  # as the kernels do: the loop's end is its start
                if not math.isfinite(x):
                    self._raise_bad_distance(np.array(x), 0, clamp)
                x = min(x % length, length) if length > 0.0 else 0.0
            elif not 0.0 <= x <= length:  # also NaN
                if not math.isfinite(x) or not clamp:
                    self._raise_bad_distance(np.array(x), 0, clamp)
                x = 0.0 if x < 0.0 else length
            point = np.empty(self._dim)
            _kernels.sample_one(buffer, x, nu, point)
            return point
        distances = self._distances(d)
        out = np.empty((*distances.shape, self._dim))
        bad = _threads.in_parallel(
            lambda d, o: _kernels.sample(buffer, d, nu, clamp, o),
            distances.reshape(-1),
            out.reshape(-1, out.shape[-1]),
            _CHUNK_QUERIES,
        )
        if bad >= 0:
            self._raise_bad_distance(distances, bad, clamp)
        return out

    def evenly_spaced(
        self, n: int | None = None, spacing: float | None = None, nu: int = 0
    ) -> FloatArray:
        """Points (or derivatives) at equal distances along the curve.

        Parameters
        ----------
        n : int, optional
            Number of points: from one end to the other on an open curve, around the loop
            without repeating the start on a closed one.
        spacing : float, optional
            Distance between consecutive points, starting at 0 (the last point is at most
            ``length``). Give ``n`` or ``spacing``, not both.
        nu : int, default 0
            As in :meth:`sample_by_distance`.

        Returns
        -------
        ndarray, shape (k, dim)

        Examples
        --------
        >>> from hermite import catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0], [4.0, 0.0]]))
        >>> table.evenly_spaced(n=3)
        array([[0., 0.],
               [2., 0.],
               [4., 0.]])
        """
        if (n is None) == (spacing is None):
            raise ValueError(f"give exactly one of `n` and `spacing`, got n={n!r}, {spacing=!r}")
        length = self.length
        if n is not None:
            if isinstance(n, bool) or not isinstance(n, int | np.integer):
                raise TypeError(f"`n` must be an integer, got {n!r}")
            if not 1 <= n <= _MAX_POINTS:
                raise ValueError(f"`n` must be in [1, {_MAX_POINTS}], got {n!r}")
            distances = np.linspace(0.0, length, int(n), endpoint=not self._spline.closed)
        else:
            step = as_real(spacing, "spacing")
            if step <= 0.0:
                raise ValueError(f"`spacing` must be positive, got {step!r}")
            estimate = length / step * (1.0 + 1e-15)  # may be inf for a subnormal step
            if not estimate < _MAX_POINTS:
                raise ValueError(
                    f"`spacing` {step!r} gives more than {_MAX_POINTS} points; use a larger one"
                )
            count = math.floor(estimate) + 1
            if self._spline.closed and (count - 1) * step >= length:
                count -= 1
            distances = np.minimum(np.arange(max(count, 1)) * step, length)
        return self.sample_by_distance(distances, nu=nu, out_of_range="clamp")

    def _twin(self) -> ArcLengthTable:
        """An equal table sharing this one's spline and buffer, with a cache of its own."""
        twin = object.__new__(ArcLengthTable)
        for name in ArcLengthTable.__slots__:
            if name not in ("__weakref__", "_memo"):
                object.__setattr__(twin, name, getattr(self, name))
        twin._memo = DerivedCache()
        return twin

    def __reduce__(self) -> tuple[object, tuple[HermiteSpline]]:
        # rebuilt from its options: the build is deterministic, so the copy is equal
        options = {
            "samples_per_segment": self._samples,
            "tolerance": self._tolerance,
            "out_of_range": "clamp" if self._clamp else "error",
        }
        return (functools.partial(ArcLengthTable, **options), (self._spline,))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ArcLengthTable):
            return NotImplemented
        return (
            self._samples == other._samples
            and self._tolerance == other._tolerance
            and self._clamp == other._clamp
            and self._spline == other._spline
        )

    def __hash__(self) -> int:
        return hash((self._spline, self._samples, self._tolerance, self._clamp))

    def __repr__(self) -> str:
        kind = (
            f"samples_per_segment={self._samples}"
            if self._samples is not None
            else f"tolerance={self._tolerance!r}"
        )
        return (
            f"ArcLengthTable({self._spline!r}, {kind}, length={self.length!r}, "
            f"n_intervals={self.n_intervals})"
        )


_MAX_POINTS = 100_000_000  # evenly_spaced refuses to allocate more than this
_CHUNK_QUERIES = 65536  # below this a batch of queries is too quick to be worth threads


def sample_by_distance(
    spline: HermiteSpline,
    d: npt.ArrayLike,
    nu: int = 0,
    samples_per_segment: int | None = None,
    tolerance: float | None = None,
    out_of_range: OutOfRange = "clamp",
) -> FloatArray:
    """Points at distances ``d`` along ``spline``, with its table built once and then reused.

    The table for each ``(samples_per_segment, tolerance, out_of_range)`` is kept in the
    spline's memo, so it lives as long as the spline and calling this every frame costs one
    lookup plus the query. At most :data:`hermite._cache.MAX_DERIVED` (8) tables are kept
    per spline, the least recently used dropped first; threads asking at once share one
    build.

    Parameters
    ----------
    spline : HermiteSpline
        The curve.
    d : array_like, shape (...)
        Distances along the curve.
    nu : int, default 0
        As in :meth:`ArcLengthTable.sample_by_distance`.
    samples_per_segment, tolerance, out_of_range
        As in :class:`ArcLengthTable`.

    Returns
    -------
    ndarray, shape (..., dim)

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> path = catmull_rom([[0.0, 0.0], [3.0, 4.0]])
    >>> sample_by_distance(path, 2.5)
    array([1.5, 2. ])
    """
    if not isinstance(spline, HermiteSpline):
        raise TypeError(f"`spline` must be a HermiteSpline, got {type(spline).__name__}")
    # validated first, so the cache key is made of plain, hashable values
    samples = None if samples_per_segment is None else check_samples(samples_per_segment)
    tol = None if tolerance is None else check_tolerance(tolerance, MIN_TOLERANCE, 0.1)
    policy: OutOfRange = (
        "clamp" if check_choice(out_of_range, "out_of_range", _OUT_OF_RANGE) == "clamp" else "error"
    )
    key = ("ArcLengthTable", samples, tol, policy)
    table = spline.derived(
        key,
        lambda twin: ArcLengthTable(
            twin, samples_per_segment=samples, tolerance=tol, out_of_range=policy
        ),
    )
    return table.sample_by_distance(d, nu=nu)
