"""Chunked storage of an editable path: runs of segments shared between a path and its edits.

:class:`Chunks` holds a curve as a tuple of :class:`Chunk`, each a run of a few hundred
consecutive segments with its own arc-length table buffer (an open curve of those segments,
laid out as :mod:`hermite._table_layout` says, with parameters and distances from 0). Each
segment's intervals depend on that segment alone (:func:`hermite._arclength_build.build_segments`),
so a chunk's intervals are the whole curve's, shifted by the chunk's first segment and its
starting distance. Beside the chunks, two cumulative arrays: the first segment of every chunk
and its starting distance (``np.cumsum`` over the chunks' segment counts and lengths).

An edit (:meth:`Chunks.replaced`) measures only the new segments, rebuilds the one or two
chunks they fall in (their other segments' intervals are copied, not measured again) and
shares every other chunk with the curve before, by reference. Its cost is that of the touched
chunks, O(chunk), plus O(n / chunk) for the new tuple of references and the two cumulative
arrays (about 15 us at 400 chunks, 0.4 ms at 40,000); the cumulative sums before the edited
chunk are the same sums of the same numbers, so distances before an edit do not change, bit
for bit.

Queries group their distances (or parameters) by chunk with NumPy and run the table kernels
of :mod:`hermite._arclength_kernels` on each chunk's buffer; nothing here is jitted, so there is
no kernel without a NumPy twin. Nothing here validates its arguments: :mod:`hermite.edit` does.
Every array a chunk holds is read-only.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hermite import _arclength_build as _build
from hermite import _arclength_kernels as _kernels
from hermite import _table_layout as layout
from hermite import _threads
from hermite._bezier import power_coefficients
from hermite._validation import FloatArray, read_only
from hermite.arclength import ArcLengthTable
from hermite.spline import HermiteSpline
from hermite.tangents import catmull_rom_segment_tangents, distinct_reach

__all__ = ["CHUNK_SEGMENTS", "Chunk", "Chunks", "Getter", "Piece", "tangent_span", "tangent_window"]

CHUNK_SEGMENTS = 256  # segments per chunk: an edit copies one chunk's intervals (~250 kB)


Getter = Callable[[int], FloatArray]  # a point of a path by its index


def tangent_span(get: Getter, n: int, closed: bool, low: int, high: int) -> tuple[int, int, bool]:
    """The segments whose tangents change when points ``low .. high`` get new ones.

    Returns ``(first, stop, whole)``. On a loop the range may run past either end (its
    segments are ``first .. stop - 1`` modulo ``n``); ``whole`` when it covers all of it.
    """
    n_segments = n if closed else n - 1
    # a tangent depends on its knot's nearest distinct neighbours: widen over repeats (round
    # the seam of a loop)
    while (low > 0 or closed) and high - low < n and np.all(get((low - 1) % n) == get(low % n)):
        low -= 1
    while (
        (high < n - 1 or closed) and high - low < n and np.all(get((high + 1) % n) == get(high % n))
    ):
        high += 1
    # segments low - 1 .. high use those tangents (a natural end's tangent, which depends on
    # its neighbour's, lies in that range whenever the neighbour's does)
    if closed:
        first, stop = low - 1, high + 1
        if stop - first >= n_segments:  # all of the loop
            return 0, n_segments, True
        return first, stop, False
    return max(low - 1, 0), min(high + 1, n_segments), False


def tangent_window(get: Getter, n: int, closed: bool, first: int, stop: int) -> tuple[int, int]:
    """Knots ``low .. high`` (modulo ``n`` on a loop) enough for the tangents of ``[first, stop)``.

    The walk of :func:`~hermite.tangents.catmull_rom_segment_tangents` (two distinct
    neighbours past each end, plus a knot) with one more knot each side, so that its own window
    lies strictly inside this one and the window's ends never reach the segments.
    """
    low, high = distinct_reach(get, n, closed, first, stop)
    low, high = low - 2, high + 2
    return (low, high) if closed else (max(low, 0), min(high, n - 1))


class Piece(NamedTuple):
    """The segments of a run, with their intervals from ``u = 0`` and ``s = 0`` (not packed)."""

    coefficients: FloatArray  # (c, 4, dim)
    points: FloatArray  # (c, dim): each segment's first point
    tangents: FloatArray  # (c, 2, dim)
    u_nodes: FloatArray  # (m + 1,)
    s_nodes: FloatArray  # (m + 1,)
    inverse: FloatArray  # (m, order)
    stats: FloatArray | None  # (c, 2) for a certified table

    @property
    def n_segments(self) -> int:
        return int(self.points.shape[0])


class Chunk:
    """A run of segments: its table buffer (an open curve), first points, tangents, stats."""

    __slots__ = ("buffer", "length", "n_segments", "points", "stats", "tangents")

    def __init__(self, piece: Piece, certified: bool) -> None:
        buffer, _ = _build.pack(
            piece.coefficients, [piece.u_nodes], [piece.s_nodes], [piece.inverse], False,
            certified,
        )  # fmt: skip
        self.buffer = read_only(buffer)
        self.points = read_only(np.ascontiguousarray(piece.points))
        self.tangents = read_only(np.ascontiguousarray(piece.tangents))
        self.stats = None if piece.stats is None else read_only(np.ascontiguousarray(piece.stats))
        self.length = float(buffer[layout.LENGTH])
        self.n_segments = int(piece.points.shape[0])

    @classmethod
    def restored(
        cls, buffer: FloatArray, points: FloatArray, tangents: FloatArray, stats: FloatArray | None
    ) -> Chunk:
        """A chunk from the arrays a pickle kept (read-only again)."""
        chunk = object.__new__(cls)
        chunk.buffer, chunk.points, chunk.tangents = (
            read_only(a) for a in (buffer, points, tangents)
        )
        chunk.stats = None if stats is None else read_only(stats)
        chunk.length = float(buffer[layout.LENGTH])
        chunk.n_segments = int(points.shape[0])
        return chunk

    def __reduce__(self) -> tuple[object, tuple[object, ...]]:
        # slots and no __dict__: spelled out, for every pickle protocol
        return (Chunk.restored, (self.buffer, self.points, self.tangents, self.stats))

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays this chunk holds."""
        arrays = (self.buffer, self.points, self.tangents, self.stats)
        return sum(a.nbytes for a in arrays if a is not None)

    def piece(self, first: int, stop: int) -> Piece:
        """Segments ``[first, stop)`` of this chunk as a piece (intervals copied, not measured)."""
        views = layout.unpack(self.buffer)
        head, tail = int(views.segment_first[first]), int(views.segment_first[stop])
        s_nodes = views.s_nodes[head : tail + 1]
        return Piece(
            views.coefficients[first:stop],
            self.points[first:stop],
            self.tangents[first:stop],
            views.u_nodes[head : tail + 1] - first,  # exact: integers off numbers above them
            s_nodes - s_nodes[0] if first else s_nodes,
            views.inverse[head:tail],
            None if self.stats is None else self.stats[first:stop],
        )


def measure(
    coefficients: FloatArray,
    points: FloatArray,
    tangents: FloatArray,
    samples: int | None,
    tolerance: float | None,
) -> Piece:
    """The piece of new segments: their intervals measured by the table's build."""
    coefficients = np.ascontiguousarray(coefficients)
    _build.check_rates(coefficients)
    u_nodes, s_nodes, inverse, stats = _build.build_segments(coefficients, samples, tolerance)
    return Piece(coefficients, points, tangents, u_nodes, s_nodes, inverse, stats)


def join(pieces: list[Piece]) -> Piece:
    """The pieces one after the other: parameters and distances shifted, as a splice does."""
    kept = [piece for piece in pieces if piece.n_segments] or pieces[:1]
    if len(kept) == 1:
        return kept[0]
    u_parts, s_parts = [kept[0].u_nodes], [kept[0].s_nodes]
    start, end = kept[0].n_segments, float(kept[0].s_nodes[-1])
    for piece in kept[1:]:
        u_parts.append(piece.u_nodes[1:] + start)
        s_parts.append(piece.s_nodes[1:] + end)
        start, end = start + piece.n_segments, float(s_parts[-1][-1])
    stats = [piece.stats for piece in kept]
    return Piece(
        np.concatenate([piece.coefficients for piece in kept]),
        np.concatenate([piece.points for piece in kept]),
        np.concatenate([piece.tangents for piece in kept]),
        np.concatenate(u_parts),
        np.concatenate(s_parts),
        np.concatenate([piece.inverse for piece in kept]),
        None if stats[0] is None else np.concatenate(stats),  # type: ignore[arg-type]
    )


def split(piece: Piece, size: int) -> list[Piece]:
    """``piece`` cut at segment boundaries into runs of about ``size`` segments (at least 1)."""
    count = max(1, round(piece.n_segments / size))
    if count == 1:
        return [piece]
    bounds = np.linspace(0, piece.n_segments, count + 1).astype(int)
    firsts = np.searchsorted(piece.u_nodes[:-1], bounds.astype(float))  # as pack finds them
    firsts[-1] = piece.inverse.shape[0]
    parts = []
    for (a, b), (head, tail) in zip(
        itertools.pairwise(bounds.tolist()), itertools.pairwise(firsts.tolist()), strict=True
    ):
        s_nodes = piece.s_nodes[head : tail + 1]
        stats = None if piece.stats is None else piece.stats[a:b]
        u_nodes, s_nodes = (
            piece.u_nodes[head : tail + 1] - a,
            s_nodes - s_nodes[0] if a else s_nodes,
        )
        parts.append(Piece(piece.coefficients[a:b], piece.points[a:b], piece.tangents[a:b],
                           u_nodes, s_nodes, piece.inverse[head:tail], stats))  # fmt: skip
    return parts


class Chunks:
    """A curve as chunks of segments, with the first segment and distance of every chunk."""

    __slots__ = (
        "_last", "certified", "chunks", "closed", "counts", "dim", "lengths", "live",
        "n_segments", "offsets", "samples", "size", "starts", "tail", "tolerance",
    )  # fmt: skip

    def __init__(
        self,
        chunks: tuple[Chunk, ...],
        tail: FloatArray | None,
        closed: bool,
        samples: int | None,
        tolerance: float | None,
        size: int,
        counts: npt.NDArray[np.int64] | None = None,
        lengths: FloatArray | None = None,
    ) -> None:
        self.chunks = chunks
        self.tail = None if tail is None else read_only(tail)  # an open curve's last point
        self.closed, self.samples, self.tolerance, self.size = closed, samples, tolerance, size
        self.certified = tolerance is not None
        self.dim = int(chunks[0].points.shape[1])
        if counts is None or lengths is None:
            counts = np.array([chunk.n_segments for chunk in chunks], dtype=np.int64)
            lengths = np.array([chunk.length for chunk in chunks])
        self.counts, self.lengths = read_only(counts), read_only(lengths)
        self.starts = read_only(np.concatenate([[0], np.cumsum(counts)]))
        self.offsets = read_only(np.concatenate([[0.0], np.cumsum(lengths)]))
        self.n_segments = int(self.starts[-1])
        self._last = (0, chunks[0].n_segments, chunks[0].points)  # the chunk point() last read
        live = len(chunks) - 1
        while live > 0 and lengths[live] == 0.0:
            live -= 1
        self.live = live  # the last chunk with a length

    @classmethod
    def build(
        cls,
        points: FloatArray,
        tangents: FloatArray,
        coefficients: FloatArray,
        closed: bool,
        samples: int | None,
        tolerance: float | None,
        size: int,
    ) -> Chunks:
        """The chunks of a whole curve (``points`` one more than segments when open)."""
        n_segments = coefficients.shape[0]
        _build.check_rates(coefficients)
        bounds = [*range(0, n_segments, size), n_segments]
        if len(bounds) > 2 and bounds[-1] - bounds[-2] < size // 2:
            del bounds[-2]  # no short last chunk

        def chunk(first_stop: tuple[int, int]) -> Chunk:
            a, b = first_stop
            piece = measure(coefficients[a:b], points[a:b], tangents[a:b], samples, tolerance)
            return Chunk(piece, tolerance is not None)

        pairs = list(itertools.pairwise(bounds))
        if _threads.workers() > 1 and len(pairs) > 1:  # the build kernels release the GIL
            chunks = tuple(_threads.pool().map(chunk, pairs))
        else:
            chunks = tuple(map(chunk, pairs))
        tail = None if closed else read_only(points[-1].copy())
        return cls(chunks, tail, closed, samples, tolerance, size)

    def __reduce__(self) -> tuple[object, tuple[object, ...]]:
        options = (self.closed, self.samples, self.tolerance, self.size)
        return (Chunks, (self.chunks, self.tail, *options))

    # -- the curve ---------------------------------------------------------------------------

    @property
    def length(self) -> float:
        return float(self.offsets[-1])

    def chunk_of(self, segment: int) -> int:
        """The chunk holding ``segment`` (the last chunk for ``n_segments``)."""
        found = int(np.searchsorted(self.starts, segment, side="right")) - 1
        return min(found, len(self.chunks) - 1)

    def point(self, index: int) -> FloatArray:
        """Point ``index`` (in ``[0, n_points)``)."""
        if self.tail is not None and index == self.n_segments:
            return self.tail
        start, stop, points = self._last  # an edit reads nearby points: mostly the same chunk
        if not start <= index < stop:
            c = self.chunk_of(index)
            start, points = int(self.starts[c]), self.chunks[c].points
            stop = start + points.shape[0]
            self._last = (start, stop, points)
        point: FloatArray = points[index - start]
        return point

    def points(self) -> FloatArray:
        """All points, ``(n, dim)``: O(n)."""
        parts = [chunk.points for chunk in self.chunks]
        return np.concatenate(parts + ([] if self.tail is None else [self.tail[np.newaxis]]))

    def tangents(self) -> FloatArray:
        """All segment tangents, ``(n_segments, 2, dim)``: O(n)."""
        return np.concatenate([chunk.tangents for chunk in self.chunks])

    def stats(self) -> FloatArray | None:
        """All segments' build stats (certified), ``(n_segments, 2)``: O(n)."""
        if not self.certified:
            return None
        stats: FloatArray = np.concatenate([chunk.stats for chunk in self.chunks])
        return stats

    def table(self, spline: HermiteSpline) -> ArcLengthTable:
        """The table of ``spline`` (this curve's) from the chunks' intervals: O(n) copies.

        Nothing is measured again: equal to a build up to rounding in the distances.
        """
        whole = join([chunk.piece(0, chunk.n_segments) for chunk in self.chunks])
        intervals = (whole.u_nodes, whole.s_nodes, whole.inverse)
        return ArcLengthTable._from_intervals(spline, intervals, whole.stats, self.samples,
                                              self.tolerance)  # fmt: skip

    def replaced(
        self,
        first: int,
        stop: int,
        coefficients: FloatArray,
        points: FloatArray,
        tangents: FloatArray,
        tail: FloatArray | None,
    ) -> Chunks:
        """The curve with segments ``[first, stop)`` replaced by new ones (measured here).

        The chunks holding the replaced segments are rebuilt around the new ones (joined with
        a neighbour when they get short, split when they get long); all others are shared.
        """
        ci = self.chunk_of(first)
        cj = self.chunk_of(stop - 1) if stop > first else ci
        starts = self.starts
        fresh = measure(coefficients, points, tangents, self.samples, self.tolerance)
        low, high = ci, cj + 1  # the chunks replaced
        pieces = [
            self.chunks[ci].piece(0, first - int(starts[ci])),
            fresh,
            self.chunks[cj].piece(stop - int(starts[cj]), self.chunks[cj].n_segments),
        ]
        total = sum(piece.n_segments for piece in pieces)
        if total < self.size // 2 and len(self.chunks) > high - low:  # short: take a neighbour
            if high < len(self.chunks):
                pieces.append(self.chunks[high].piece(0, self.chunks[high].n_segments))
                high += 1
            else:
                low -= 1
                pieces.insert(0, self.chunks[low].piece(0, self.chunks[low].n_segments))
        made = tuple(Chunk(part, self.certified) for part in split(join(pieces), self.size))
        counts = np.concatenate(
            [self.counts[:low], [chunk.n_segments for chunk in made], self.counts[high:]]
        ).astype(np.int64)
        lengths = np.concatenate(
            [self.lengths[:low], [chunk.length for chunk in made], self.lengths[high:]]
        )
        chunks = self.chunks[:low] + made + self.chunks[high:]
        return Chunks(chunks, tail, self.closed, self.samples, self.tolerance, self.size,
                      counts, lengths)  # fmt: skip

    def edited(
        self,
        get: Getter,
        first: int,
        stop: int,
        change: int,
        shape: tuple[float, float],
        ends: tuple[str | None, FloatArray | None],
    ) -> Chunks | None:
        """The curve on the points ``get(i)``, whose segments ``[first, stop)`` are new.

        ``change`` is the change in the number of points; ``shape`` is ``(alpha, tension)``
        and ``ends`` ``(end, end_tangents)`` of :func:`~hermite.catmull_rom`. The tangents come
        from a window of points around the segments (:func:`tangent_window`); None when that
        window is a whole loop (rebuild it whole).
        """
        closed = self.closed
        n = self.n_segments + (0 if closed else 1) + change
        low, high = tangent_window(get, n, closed, first, stop)
        if closed and high - low + 1 >= n:
            return None
        window = np.array([get(i % n) for i in range(low, high + 1)])
        end, end_tangents = (None, None) if closed else ends
        tangents = catmull_rom_segment_tangents(
            window, *shape, False, end, end_tangents, first - low, stop - low
        )
        starts = window[first - low : stop - low]
        coefficients = power_coefficients(
            starts, tangents, window[first - low + 1 : stop - low + 1]
        )
        if not closed:
            tail = np.array(get(n - 1))
            return self.replaced(first, stop - change, coefficients, starts, tangents, tail)
        # across a loop's seam: the part past it (whose count does not change) first
        n_old = n - change
        if first < 0:  # new segments n + first .. n - 1 are old n_old + first .. n_old - 1
            past, within, (old_first, old_stop) = slice(0, -first), slice(-first, None), (
                n_old + first, n_old)  # fmt: skip
        elif stop > n:  # new segments n .. stop - 1 are old 0 .. stop - n - 1
            past, within, (old_first, old_stop) = slice(n - first, None), slice(0, n - first), (
                0, stop - n)  # fmt: skip
        else:
            return self.replaced(first, stop - change, coefficients, starts, tangents, None)
        store = self.replaced(old_first, old_stop, coefficients[past], starts[past], tangents[past],
                              None)  # fmt: skip
        first, stop = max(first, 0), min(stop, n)
        return store.replaced(first, stop - change, coefficients[within], starts[within],
                              tangents[within], None)  # fmt: skip

    # -- queries: grouped by chunk, answered by the table kernels on each chunk's buffer ---------

    def _each_chunk(
        self,
        chunk: npt.NDArray[np.intp] | None,
        local: FloatArray,
        out: FloatArray,
        answer: Callable[[int, FloatArray, FloatArray], None],
    ) -> FloatArray:
        """``answer(c, queries, out)`` for the queries of each chunk ``c`` (None: all chunk 0).

        Queries in one chunk go straight through; others are grouped by a stable sort.
        """
        if chunk is None or chunk.size == 0 or bool((chunk == chunk[0]).all()):
            answer(0 if chunk is None or chunk.size == 0 else int(chunk[0]), local, out)
            return out
        order = np.argsort(chunk, kind="stable")
        ordered = chunk[order]
        cuts = np.flatnonzero(ordered[1:] != ordered[:-1]) + 1
        for a, b in itertools.pairwise([0, *cuts.tolist(), chunk.size]):
            rows = order[a:b]
            part = np.empty((b - a, *out.shape[1:]))
            answer(int(ordered[a]), local[rows], part)  # local[rows] is a contiguous copy
            out[rows] = part
        return out

    def _by_distance(self, d: FloatArray) -> tuple[npt.NDArray[np.intp] | None, FloatArray]:
        """Chunk and distance within it of each distance in ``[0, length]``."""
        if len(self.chunks) == 1:
            return None, d
        chunk = np.searchsorted(self.offsets, d, side="right") - 1  # d >= 0: chunk >= 0
        np.minimum(chunk, self.live, out=chunk)  # past the end: the last chunk with a length
        return chunk, d - self.offsets[chunk]

    def param_at(self, d: FloatArray) -> FloatArray:
        """Parameters at flat distances ``d`` already in ``[0, length]``."""

        def answer(c: int, local: FloatArray, out: FloatArray) -> None:
            _kernels.param_at(self.chunks[c].buffer, local, True, out)
            out += self.starts[c]

        return self._each_chunk(*self._by_distance(d), np.empty(d.shape[0]), answer)

    def sample(self, d: FloatArray, nu: int, dim: int) -> FloatArray:
        """Points (or unit tangents, curvature vectors) at flat distances in ``[0, length]``."""

        def answer(c: int, local: FloatArray, out: FloatArray) -> None:
            _kernels.sample(self.chunks[c].buffer, local, nu, True, out)

        return self._each_chunk(*self._by_distance(d), np.empty((d.shape[0], dim)), answer)

    def distance_at(self, u: FloatArray) -> FloatArray:
        """Distances at flat parameters ``u`` already in ``[0, n_segments]`` (``< n`` if closed)."""
        chunk = np.searchsorted(self.starts, u, side="right") - 1  # u >= 0: chunk >= 0
        np.minimum(chunk, len(self.chunks) - 1, out=chunk)

        def answer(c: int, local: FloatArray, out: FloatArray) -> None:
            _kernels.distance_at(self.chunks[c].buffer, local, out)
            out += self.offsets[c]

        return self._each_chunk(chunk, u - self.starts[chunk], np.empty(u.shape[0]), answer)
