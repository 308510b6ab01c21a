"""Batches of paths: many Catmull-Rom splines and their arc-length tables in shared buffers.

Resampling thousands of small paths (GPS or robot tracks, a crowd's paths, animation curves
baked at once) one :class:`~hermite.HermiteSpline` at a time is mostly Python overhead. A
:class:`SplineBatch` holds every path's points, tangents and coefficients in ragged buffers
(path ``i`` is ``points[offsets[i]:offsets[i + 1]]``), computed for the whole batch at once;
a :class:`BatchTable` builds all their arc-length tables in one kernel call and answers
queries given as ``(path_index, distance)`` pairs, or resamples every path at once
(:meth:`BatchTable.evenly_spaced`, a :class:`RaggedPoints` or :class:`PaddedPoints` result).

What equals what
----------------
Each path's spline and table are the one-path API's, bit for bit: ``batch.spline(i)`` equals
``catmull_rom(points_i, ...)`` and ``table.table(i)`` equals ``ArcLengthTable(batch.spline(i),
...)``; every query runs the one-path kernels on the path's own table, so its answer equals
the one-path call's bit for bit too. The one exception is :attr:`BatchTable.max_errors`, whose
per-segment error estimates are summed in another order than :attr:`ArcLengthTable.max_error`
sums them (equal to 1e-15 relative).

For more than one machine, :mod:`hermite.distributed` shards a batch over Dask workers: a
batch pickles as its points, offsets and options, a table as its batch and options (it is
rebuilt where it is unpickled).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from hermite import _batch_kernels as _kernels
from hermite import _table_layout as layout
from hermite import _threads
from hermite._arclength_queries import OUT_OF_RANGE, OutOfRange
from hermite._spline_batch import (
    PaddedPoints,
    RaggedPoints,
    SplineBatch,
    as_path_index,
    refuse_outside,
)
from hermite._validation import (
    FloatArray,
    IntArray,
    as_float_array,
    as_real,
    check_choice,
    check_derivative_order,
    check_samples,
    check_tolerance,
    read_only,
)
from hermite.arclength import DEFAULT_TOLERANCE, MIN_TOLERANCE, ArcLengthTable

__all__ = ["BatchTable", "PaddedPoints", "RaggedPoints", "SplineBatch"]

_MAX_POINTS = 100_000_000  # evenly_spaced refuses to allocate more points than this
# below these a build or a batch of queries is too quick to be worth threads (as for one path)
_CHUNK_SEGMENTS = 4096
_CHUNK_QUERIES = 65536


def _path_ranges(work_offsets: IntArray, min_chunk: int) -> list[tuple[int, int]]:
    """Consecutive ranges of paths of about equal work, one per thread (work in offsets)."""
    n_paths, total = work_offsets.shape[0] - 1, int(work_offsets[-1])
    chunks = min(_threads.workers(), total // min_chunk, n_paths)
    if chunks <= 1:
        return [(0, n_paths)]
    cuts = np.searchsorted(work_offsets, np.linspace(0, total, chunks + 1)[1:-1])
    bounds = sorted({0, n_paths, *(int(c) for c in cuts)})
    return list(itertools.pairwise(bounds))


def _in_threads(run: Callable[[int, int], int], ranges: list[tuple[int, int]]) -> int:
    """``run(first, stop)`` on each range of paths, in the shared pool; the first bad index."""
    if len(ranges) == 1:
        return run(*ranges[0])
    bad = [r for r in _threads.pool().map(lambda bounds: run(*bounds), ranges) if r >= 0]
    return min(bad, default=-1)


def _build(batch: SplineBatch, samples: int, tolerance: float) -> tuple[FloatArray, IntArray,
                                                                        FloatArray]:  # fmt: skip
    """Every path's table, built in threads over ranges of paths, joined end to end."""
    offsets = batch.segment_offsets

    def build(bounds: tuple[int, int]) -> tuple[FloatArray, IntArray, FloatArray]:
        first, stop = offsets[bounds[0]], offsets[bounds[1]]
        return _kernels.build_tables(batch.coefficients[first:stop],
                                     read_only(offsets[bounds[0] : bounds[1] + 1] - first),
                                     samples, tolerance, batch.closed)  # fmt: skip

    ranges = _path_ranges(offsets, _CHUNK_SEGMENTS)
    if len(ranges) == 1:
        return build(ranges[0])
    pieces = list(_threads.pool().map(build, ranges))
    shifts = np.cumsum([0] + [piece[0].shape[0] for piece in pieces])
    starts = [piece[1][:-1] + shift for piece, shift in zip(pieces, shifts, strict=False)]
    return (
        np.concatenate([piece[0] for piece in pieces]),
        np.concatenate([*starts, shifts[-1:]]).astype(np.int64),
        np.concatenate([piece[2] for piece in pieces]),
    )


def _check_rates(batch: SplineBatch) -> None:
    """Refuse paths whose squared derivative coefficients would leave float64's range."""
    rates = np.abs(batch.coefficients[:, 1:]).max(axis=(1, 2))
    per_path = np.maximum.reduceat(rates, batch.segment_offsets[:-1])
    bad = (per_path != 0.0) & ~((per_path >= 1e-150) & (per_path <= 1e150))
    if bad.any():
        path = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"`batch` path {path} is out of range for float64 arc lengths: its derivative "
            f"coefficients reach {per_path[path]:.3g}, outside [1e-150, 1e150]; rescale it"
        )


class BatchTable:
    """The arc-length tables of every path of a :class:`SplineBatch`, in one buffer.

    Parameters
    ----------
    batch : SplineBatch
        The paths.
    samples_per_segment : int, optional
        Chord tables with this many chords per segment, as for :class:`~hermite.ArcLengthTable`.
    tolerance : float, optional
        Certified tables to this relative tolerance (the default, ``1e-10``, when neither
        option is given). Give one of the two, not both.
    out_of_range : {"clamp", "error"}, default "clamp"
        What distances outside ``[0, length_i]`` do on open paths (closed ones wrap).

    Attributes
    ----------
    batch : SplineBatch
    lengths : ndarray, shape (n_paths,)
        Each path's length (read-only).

    Examples
    --------
    >>> from hermite import BatchTable, SplineBatch
    >>> batch = SplineBatch([[[0.0, 0.0], [3.0, 4.0]], [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]])
    >>> table = BatchTable(batch)
    >>> table.lengths
    array([5., 2.])
    >>> table.sample_by_distance([0, 1, 1], [2.5, 0.5, 9.0])  # 9.0 clamps to path 1's end
    array([[1.5, 2. ],
           [0.5, 0. ],
           [2. , 0. ]])
    >>> table.evenly_spaced(n=3).path(1)
    array([[0., 0.],
           [1., 0.],
           [2., 0.]])
    """

    __slots__ = (
        "_batch", "_buffer", "_clamp", "_lengths", "_max_errors", "_samples", "_starts",
        "_stats", "_tolerance",
    )  # fmt: skip

    def __init__(
        self,
        batch: SplineBatch,
        *,
        samples_per_segment: int | None = None,
        tolerance: float | None = None,
        out_of_range: OutOfRange = "clamp",
    ) -> None:
        if not isinstance(batch, SplineBatch):
            raise TypeError(f"`batch` must be a SplineBatch, got {type(batch).__name__}")
        self._batch = batch
        self._clamp = check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
        if samples_per_segment is not None and tolerance is not None:
            raise ValueError(
                "give `samples_per_segment` (chord tables) or `tolerance` (certified tables), "
                f"not both: got {samples_per_segment!r} and {tolerance!r}"
            )
        self._samples = None if samples_per_segment is None else check_samples(samples_per_segment)
        self._tolerance = None
        if self._samples is None:
            self._tolerance = check_tolerance(
                DEFAULT_TOLERANCE if tolerance is None else tolerance, MIN_TOLERANCE, 0.1
            )
        _check_rates(batch)
        buffer, starts, stats = _build(batch, self._samples or 0, self._tolerance or 0.0)
        self._buffer, self._starts = read_only(buffer), read_only(starts)
        self._lengths = read_only(buffer[starts[:-1] + layout.LENGTH])
        self._stats: FloatArray | None = None
        self._max_errors: FloatArray | None = None
        if self._samples is None:
            self._stats = read_only(stats)
            first = batch.segment_offsets[:-1]
            worst = np.maximum.reduceat(stats[:, 0], first)
            self._max_errors = read_only(2.0 * worst + np.add.reduceat(stats[:, 1], first))
        with np.errstate(invalid="ignore"):
            finite = np.isfinite(self._lengths) & np.isfinite(
                self._lengths if self._max_errors is None else self._max_errors
            )
        if not finite.all():
            path = int(np.flatnonzero(~finite)[0])
            raise ValueError(
                f"`batch` path {path} is too large for float64 arc lengths (squared speeds "
                "overflow): scale it down"
            )

    batch = property(lambda self: self._batch, doc="The paths.")
    lengths = property(lambda self: self._lengths, doc="Each path's length, shape (n_paths,).")
    samples_per_segment = property(lambda self: self._samples, doc="Chords per segment, or None.")
    tolerance = property(lambda self: self._tolerance, doc="Certified tolerance, or None.")

    def __len__(self) -> int:
        return len(self._batch)

    @property
    def max_errors(self) -> FloatArray:
        """Each certified table's :attr:`~hermite.ArcLengthTable.max_error`, shape (n_paths,).

        Summed in another order than the one-path table's (equal to 1e-15 relative). Chord
        tables have no such bound here: ``table(i).max_error`` computes one per path.
        """
        if self._max_errors is None:
            raise ValueError(
                "`max_errors` needs certified tables: chord tables have no built-in error "
                "bound (use table(i).max_error per path, or build with tolerance=...)"
            )
        return self._max_errors

    @property
    def nbytes(self) -> int:
        """Bytes of the tables (not counting the batch's own arrays, :attr:`SplineBatch.nbytes`)."""
        arrays = (self._buffer, self._starts, self._lengths, self._stats, self._max_errors)
        return sum(int(a.nbytes) for a in arrays if a is not None)

    def __sizeof__(self) -> int:
        # the tables and the batch, so that memory accounting (Dask's) sees what a table holds
        return object.__sizeof__(self) + self.nbytes + self._batch.__sizeof__()

    def table(self, index: int) -> ArcLengthTable:
        """Path ``index``'s table as an :class:`~hermite.ArcLengthTable` (nothing measured again).

        Equal bit for bit to ``ArcLengthTable(batch.spline(index), ...)`` with this table's
        options.
        """
        first, stop = self._batch._bounds(index, self._starts)
        views = layout.unpack(self._buffer[first:stop])
        stats = None
        if self._stats is not None:
            low, high = self._batch._bounds(index, self._batch.segment_offsets)
            stats = self._stats[low:high]
        return ArcLengthTable._from_intervals(
            self._batch.spline(index), (views.u_nodes, views.s_nodes, views.inverse), stats,
            self._samples, self._tolerance, self._clamp,
        )  # fmt: skip

    def _grouped(self, path_index: npt.ArrayLike, d: npt.ArrayLike, out_of_range: OutOfRange | None,
                 nu: int | None) -> FloatArray:  # fmt: skip
        """Answers to ``(path_index, d)`` queries: distances grouped by path, then the kernel."""
        clamp = self._clamp
        if out_of_range is not None:
            clamp = check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
        index, distances = np.broadcast_arrays(
            as_path_index(path_index, len(self)), as_float_array(d, "d")
        )
        flat_index = read_only(np.ascontiguousarray(index.reshape(-1)))
        order, offsets = _kernels.group_by_path(flat_index, len(self))
        offsets, grouped = read_only(offsets), read_only(distances.reshape(-1)[order])
        buffer, starts = self._buffer, self._starts  # for the threads' closures
        if nu is None:
            out = np.empty(grouped.shape[0])

            def run(first: int, stop: int) -> int:
                paths = slice(first, stop + 1)
                return _kernels.param_grouped(buffer, starts[paths], offsets[paths], grouped,
                                              clamp, out)  # fmt: skip
        else:
            out = np.empty((grouped.shape[0], self._batch.dim))

            def run(first: int, stop: int) -> int:
                paths = slice(first, stop + 1)
                return _kernels.sample_grouped(buffer, starts[paths], offsets[paths], grouped,
                                               nu, clamp, out)  # fmt: skip

        bad = _in_threads(run, _path_ranges(offsets, _CHUNK_QUERIES))
        if bad >= 0:  # outside an open path, without clamping: name the caller's first one
            refuse_outside(distances.reshape(-1), flat_index, self._lengths, distances.shape)
        result = np.empty_like(out)
        result[order] = out
        return result.reshape(distances.shape + out.shape[1:])

    def param_at(self, path_index: npt.ArrayLike, d: npt.ArrayLike,
                 out_of_range: OutOfRange | None = None) -> FloatArray:  # fmt: skip
        """Path ``path_index``'s spline parameter at its distance ``d``.

        Parameters
        ----------
        path_index : array_like of int, shape (...)
            Which path each distance is on; broadcast against ``d``.
        d : array_like, shape (...)
            Distances along each path.
        out_of_range : {"clamp", "error"}, optional
            Override the table's policy for distances outside an open path.

        Returns
        -------
        ndarray, shape (...)
            Equal bit for bit to ``table(i).param_at(d)`` for each query.
        """
        return self._grouped(path_index, d, out_of_range, None)

    def sample_by_distance(self, path_index: npt.ArrayLike, d: npt.ArrayLike, nu: int = 0,
                           out_of_range: OutOfRange | None = None) -> FloatArray:  # fmt: skip
        """Points (or unit tangents, ``nu=1``, or curvature vectors, ``nu=2``) by distance.

        Parameters
        ----------
        path_index : array_like of int, shape (...)
            Which path each distance is on; broadcast against ``d``.
        d : array_like, shape (...)
            Distances along each path.
        nu : int, default 0
            As for :meth:`hermite.ArcLengthTable.sample_by_distance`.
        out_of_range : {"clamp", "error"}, optional
            Override the table's policy for distances outside an open path.

        Returns
        -------
        ndarray, shape (..., dim)
            Equal bit for bit to ``table(i).sample_by_distance(d, nu)`` for each query.
        """
        return self._grouped(path_index, d, out_of_range, check_derivative_order(nu, 2))

    def _even_distances(self, n: int | None, spacing: float | None) -> tuple[FloatArray, IntArray]:
        """Every path's distances of ``evenly_spaced``, as the one-path method makes them."""
        if (n is None) == (spacing is None):
            raise ValueError(f"give exactly one of `n` and `spacing`, got n={n!r}, {spacing=!r}")
        lengths, closed = self._lengths, self._batch.closed
        if n is not None:
            if isinstance(n, bool) or not isinstance(n, int | np.integer):
                raise TypeError(f"`n` must be an integer, got {n!r}")
            if not 1 <= n <= _MAX_POINTS // len(self):  # a bound on the result's size
                raise ValueError(
                    f"`n` must be in [1, {_MAX_POINTS // len(self)}] for {len(self)} paths (at "
                    f"most {_MAX_POINTS} points in all), got {n!r}"
                )
            # np.linspace(0, length, n, endpoint=not closed) per path, operation for operation
            div = n if closed else n - 1
            k = np.tile(np.arange(float(n)), len(self)).reshape(len(self), n)
            column = lengths[:, np.newaxis]
            if div > 0:  # a step that underflows to 0 is applied as k / div * length
                step = column / div
                distances = np.where(step == 0.0, k / div * column, k * step)
            else:
                distances = k * column
            distances += 0.0
            if not closed and n > 1:
                distances[:, -1] = lengths
            return distances.reshape(-1), np.arange(len(self) + 1) * int(n)
        gap = as_real(spacing, "spacing")
        if gap <= 0.0:
            raise ValueError(f"`spacing` must be positive, got {gap!r}")
        with np.errstate(over="ignore"):
            estimate = lengths / gap * (1.0 + 1e-15)  # may be inf for a subnormal step
        if not (estimate.sum() < _MAX_POINTS):
            raise ValueError(
                f"`spacing` {gap!r} gives more than {_MAX_POINTS} points; use a larger one"
            )
        counts = np.floor(estimate).astype(np.int64) + 1
        if closed:
            counts -= (counts - 1) * gap >= lengths
        counts = np.maximum(counts, 1)
        offsets = np.concatenate([[0], np.cumsum(counts)])
        path = np.repeat(np.arange(len(self)), counts)
        k = np.arange(offsets[-1]) - offsets[path]
        return np.minimum(k * gap, lengths[path]), offsets

    def evenly_spaced(
        self, n: int | None = None, spacing: float | None = None, nu: int = 0, padded: bool = False
    ) -> RaggedPoints | PaddedPoints:
        """Every path's points (or derivatives) at equal distances, as one result.

        Parameters
        ----------
        n, spacing, nu
            As for :meth:`hermite.ArcLengthTable.evenly_spaced`, the same for every path.
        padded : bool, default False
            Return a :class:`PaddedPoints` (values padded with NaN to the longest path's
            count, and a mask) instead of a :class:`RaggedPoints`.

        Returns
        -------
        RaggedPoints or PaddedPoints
            Path ``i``'s values equal ``table(i).evenly_spaced(n, spacing, nu)`` bit for bit.
        """
        distances, offsets = self._even_distances(n, spacing)
        order = check_derivative_order(nu, 2)
        values = np.empty((distances.shape[0], self._batch.dim))
        buffer, starts = self._buffer, self._starts
        offsets, distances = read_only(offsets), read_only(distances)

        def run(first: int, stop: int) -> int:
            # sorted within each path and inside it: one walk along each table's intervals
            _kernels.sample_sorted(buffer, starts[first : stop + 1], offsets[first : stop + 1],
                                   distances, order, values)  # fmt: skip
            return -1

        _in_threads(run, _path_ranges(offsets, _CHUNK_QUERIES))
        ragged = RaggedPoints(values, offsets)
        return ragged.padded() if padded else ragged

    def __reduce__(self) -> tuple[object, tuple[SplineBatch]]:
        # rebuilt from the batch and options where it is unpickled: the build is deterministic
        rebuild = functools.partial(
            BatchTable, samples_per_segment=self._samples, tolerance=self._tolerance,
            out_of_range="clamp" if self._clamp else "error",
        )  # fmt: skip
        return rebuild, (self._batch,)

    def __repr__(self) -> str:
        kind = (
            f"samples_per_segment={self._samples}"
            if self._samples is not None
            else f"tolerance={self._tolerance!r}"
        )
        return f"BatchTable({self._batch!r}, {kind})"
