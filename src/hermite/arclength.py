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
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from hermite import _arclength_build as _build
from hermite import _pictures
from hermite import _table_layout as layout
from hermite._arclength_queries import OUT_OF_RANGE, DistanceQueries, OutOfRange
from hermite._attributes import ReadOnly
from hermite._cache import DerivedCache, twin
from hermite._deprecation import keyword_only_options
from hermite._validation import (
    FloatArray,
    check_choice,
    check_samples,
    check_tolerance,
    read_only,
)
from hermite.spline import HermiteSpline

__all__ = ["DEFAULT_TOLERANCE", "ArcLengthTable", "sample_by_distance"]

DEFAULT_TOLERANCE = 1e-10
MIN_TOLERANCE = 1e-14  # below this, float64 rounding of the cumulative sums dominates
T = TypeVar("T")


class ArcLengthTable(DistanceQueries):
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
        "_open_length",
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
        self._clamp = check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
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
        self._open_length = -1.0 if spline.closed else self._length  # no d >= 0 is within -1
        self._dim = spline.dim
        starts = views.s_nodes[views.segment_first.astype(np.intp)]
        self._segment_lengths = read_only(np.diff(starts))

    @classmethod
    def _from_intervals(
        cls, spline: HermiteSpline, intervals: tuple[FloatArray, FloatArray, FloatArray],
        stats: FloatArray | None, samples_per_segment: int | None, tolerance: float | None,
        clamp: bool = True,
    ) -> ArcLengthTable:  # fmt: skip
        """The table of ``spline`` from its intervals measured already, none measured again.

        ``intervals`` are the nodes (from u = 0 and s = 0) and inverse rows of all its
        segments, as the build makes them (an :class:`~hermite.EditablePath`'s chunks, joined);
        ``clamp`` is its ``out_of_range == "clamp"``.
        """
        table = object.__new__(cls)
        table._spline, table._memo, table._clamp = spline, DerivedCache(), clamp
        table._samples, table._tolerance = samples_per_segment, tolerance
        u_nodes, s_nodes, inverse = intervals
        table._store(spline, [u_nodes], [s_nodes], [inverse], stats)
        return table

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
        return self._memo.get(key, lambda: build(twin(self)))

    # -- properties ----------------------------------------------------------------------------

    spline: ReadOnly[HermiteSpline] = ReadOnly("The curve this table measures.")

    length: ReadOnly[float] = ReadOnly("Total length of the curve according to the table.")

    segment_lengths: ReadOnly[FloatArray] = ReadOnly(
        "Read-only length of each segment, shape ``(n_segments,)``."
    )

    @property
    def n_intervals(self) -> int:
        """Number of intervals in the table."""
        return int(self._buffer[layout.N_INTERVALS])

    @property
    def interval_distances(self) -> FloatArray:
        """Read-only distances at the boundaries of the intervals, shape ``(n_intervals + 1,)``."""
        return layout.unpack(self._buffer).s_nodes

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays this table holds (not counting its spline's own arrays).

        Its one buffer (a copy of the spline's coefficients, the interval nodes, the inverse
        series, the buckets), the segment lengths and, for a certified table, the per-segment
        build statistics.

        Examples
        --------
        >>> from hermite import ArcLengthTable, catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 0.0]]), samples_per_segment=4)
        >>> # 8 bytes each: header 16, coefficients 8, nodes 2 x 5, buckets 5, first
        >>> # intervals 2, and one segment length
        >>> table.nbytes
        336
        """
        arrays = (self._buffer, self._segment_lengths, self._segment_stats)
        return sum(int(a.nbytes) for a in arrays if a is not None)

    samples_per_segment: ReadOnly[int | None] = ReadOnly(
        "Chords per segment of a chord table; ``None`` for a certified table.", slot="_samples"
    )

    tolerance: ReadOnly[float | None] = ReadOnly(
        "Relative tolerance of a certified table; ``None`` for a chord table."
    )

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
        exact = reference._distance_at_u(u_nodes)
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

    def __reduce__(self) -> tuple[object, tuple[HermiteSpline]]:
        # rebuilt from its options: the build is deterministic, so the copy is equal
        rebuild = functools.partial(
            ArcLengthTable,
            samples_per_segment=self._samples,
            tolerance=self._tolerance,
            out_of_range="clamp" if self._clamp else "error",
        )
        return (rebuild, (self._spline,))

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

    def _repr_svg_(self) -> str:
        """The picture a notebook shows: the curve, a dot every 1/12 of its length, numbers."""
        d = np.linspace(0.0, self._length, _pictures.SAMPLES + 1)
        kind = f"{self._samples} chords per segment"
        if self._tolerance is not None:
            kind = f"certified, tolerance {_pictures.number(self._tolerance)}"
        arrays = (self._buffer, self._segment_lengths, self._segment_stats)
        lines = [
            f"length {_pictures.number(self._length)}", kind, f"intervals {self.n_intervals}",
            f"bytes {sum(a.nbytes for a in arrays if a is not None)}",
        ]  # fmt: skip
        return _pictures.curve_picture(
            "ArcLengthTable", lines, self.sample_by_distance(d), d, parameter_name="distance",
            marks=_pictures.distance_marks(self._closed),
        )  # fmt: skip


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
        "clamp" if check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp" else "error"
    )
    key = ("ArcLengthTable", samples, tol, policy)
    table = spline.derived(
        key,
        lambda copy: ArcLengthTable(
            copy, samples_per_segment=samples, tolerance=tol, out_of_range=policy
        ),
    )
    return table.sample_by_distance(d, nu=nu)
