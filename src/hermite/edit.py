"""Editable paths: move, insert or remove a control point without rebuilding everything.

An :class:`EditablePath` is a Catmull-Rom spline (:func:`~hermite.catmull_rom`) measured by arc
length, kept in chunks of a few hundred segments (:mod:`hermite._chunks`), each with its own
arc-length intervals. An edit recomputes only the segments whose tangents change (the four
around the edit for most points: a tangent depends on its knot's two nearest distinct
neighbours), rebuilds the one or two chunks they fall in from them and the copied intervals of
the others, and shares every other chunk with the path before: it costs the same on any size
of path, plus a new list of references to the chunks and their cumulative lengths (O(n / 256),
microseconds). The path answers queries itself, chunk by chunk, as a full rebuild does to
rounding in the distances after the edit (those before it stay the same bit for bit).

What is immutable, and what costs O(n)
--------------------------------------
A path never changes, nor do its chunks, which paths share; every array handed out is
read-only. :attr:`~EditablePath.points`, :attr:`~EditablePath.spline` and
:attr:`~EditablePath.table` are built on first access and kept: O(n) once (the points joined,
the spline from them and the chunks' tangents, the table a full build). Paths with ``knots``
(explicit or a spacing such as ``"chordal"``) keep a spline and table and rebuild the spline
whole on each edit: O(n) per edit. An edit next to a loop's seam rebuilds the first and the
last chunk; a loop of a few points is rebuilt whole.
"""

from __future__ import annotations

from typing import NamedTuple, overload

import numpy as np
import numpy.typing as npt

from hermite import _chunks
from hermite._knots import in_domain
from hermite._validation import (
    OUT_OF_RANGE,
    FloatArray,
    OutOfRange,
    SplineOutOfRange,
    as_float_array,
    as_points,
    as_real,
    check_choice,
    check_derivative_order,
    check_samples,
    check_tolerance,
    read_only,
)
from hermite.arclength import DEFAULT_TOLERANCE, MIN_TOLERANCE, ArcLengthTable
from hermite.spline import HermiteSpline
from hermite.tangents import catmull_rom

__all__ = ["EditablePath"]


class _Recipe(NamedTuple):
    """How the path's spline is made from its points: catmull_rom's options."""

    alpha: float
    tension: float
    closed: bool
    end: str | None
    end_tangents: FloatArray | None
    knots: str | None  # a spacing; explicit knots are kept with the path's points


def _clamps(out_of_range: OutOfRange | None) -> bool:
    """Whether distances outside an open path are clamped (the path's default) or refused."""
    return (
        out_of_range is None or check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
    )


class EditablePath:
    """A Catmull-Rom path, measured by arc length, that edits rebuild only locally.

    Parameters
    ----------
    points : array_like, shape (n, dim)
        Control points, at least 2, open or closed (a closed path of 2 points is a loop out
        and back); :meth:`remove` keeps at least 2.
    alpha, tension, closed, end, end_tangents, knots
        As for :func:`hermite.catmull_rom`. With explicit ``knots`` each point keeps its knot
        through moves, :meth:`insert` takes the new point's, :meth:`remove` drops the point's;
        with a spacing (``"chordal"``...) the knots follow the points. A path with knots is
        rebuilt whole on each edit (an array operation on the points) and its table still only
        re-measures the segments whose cubics change.
    samples_per_segment, tolerance
        As for :class:`hermite.ArcLengthTable` (a certified table by default).

    Notes
    -----
    Immutable: an edit returns a new path. Queries on the path never build anything O(n);
    :attr:`points`, :attr:`spline` and :attr:`table` are built on first access (O(n), the
    table a full build) and kept (see :mod:`hermite.edit`).

    Examples
    --------
    >>> path = EditablePath([[0.0, 0.0], [2.0, 0.0], [4.0, 1.0], [6.0, 0.0]])
    >>> moved = path.move(1, [2.0, 1.0])
    >>> moved.points[1], path.points[1]  # a new path; the old one is unchanged
    (array([2., 1.]), array([2., 0.]))
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> rebuilt = ArcLengthTable(catmull_rom(moved.points))  # what a full rebuild gives
    >>> bool(abs(moved.length - rebuilt.length) < 1e-12)
    True
    >>> bool(np.allclose(moved.sample_by_distance([0.0, 3.0]),
    ...                  rebuilt.sample_by_distance([0.0, 3.0]), rtol=0, atol=1e-12))
    True
    >>> bool(np.array_equal(moved.spline.coefficients, rebuilt.spline.coefficients))
    True
    """

    __slots__ = (
        "_changed", "_chunks", "_knots", "_options", "_points", "_samples", "_spline", "_table",
        "_tolerance",
    )  # fmt: skip

    def __init__(
        self,
        points: npt.ArrayLike,
        *,
        alpha: float = 0.5,
        tension: float = 0.0,
        closed: bool = False,
        end: str | None = None,
        end_tangents: npt.ArrayLike | None = None,
        knots: npt.ArrayLike | str | None = None,
        samples_per_segment: int | None = None,
        tolerance: float | None = None,
    ) -> None:
        spline = catmull_rom(
            points, alpha=alpha, tension=tension, closed=closed, end=end, end_tangents=end_tangents,
            knots=knots,
        )  # fmt: skip
        given = (
            None
            if end_tangents is None
            else read_only(as_float_array(end_tangents, "end_tangents"))
        )
        spacing = knots if isinstance(knots, str) else None
        self._options = _Recipe(float(alpha), float(tension), spline.closed, end, given, spacing)
        self._knots = None if spacing is not None else spline.knots
        if samples_per_segment is not None and tolerance is not None:
            raise ValueError(
                "give `samples_per_segment` (chord table) or `tolerance` (certified table), "
                f"not both: got {samples_per_segment!r} and {tolerance!r}"
            )
        self._samples = None if samples_per_segment is None else check_samples(samples_per_segment)
        tol = DEFAULT_TOLERANCE if tolerance is None else tolerance
        self._tolerance = (
            None if self._samples is not None else check_tolerance(tol, MIN_TOLERANCE, 0.1)
        )
        self._points: FloatArray | None = spline.points
        self._spline: HermiteSpline | None = spline
        self._table: ArcLengthTable | None = None
        self._chunks: _chunks.Chunks | None = None
        if knots is None:
            self._chunks = _chunks.Chunks.build(
                spline.points, spline.segment_tangents, spline.coefficients, spline.closed,
                self._samples, self._tolerance, _chunks.CHUNK_SEGMENTS,
            )  # fmt: skip
        else:
            self._table = self._measured(spline)
        self._changed = range(spline.n_segments)

    # -- the path ------------------------------------------------------------------------------

    @property
    def points(self) -> FloatArray:
        """The control points, read-only ``(n, dim)`` (joined from the chunks on first access)."""
        if self._points is None:
            assert self._chunks is not None
            self._points = read_only(self._chunks.points())
        return self._points

    @property
    def spline(self) -> HermiteSpline:
        """The Catmull-Rom spline through the points (built on first access: O(n), then kept)."""
        if self._spline is None:
            assert self._chunks is not None
            tangents = self._chunks.tangents()
            self._spline = HermiteSpline(self.points, tangents, closed=self._options.closed)
        return self._spline

    @property
    def table(self) -> ArcLengthTable:
        """The spline's arc-length table (joined from the chunks' intervals on first access).

        The path's own queries answer the same questions without it.
        """
        if self._table is None:
            chunks, spline = self._chunks, self.spline
            self._table = self._measured(spline) if chunks is None else chunks.table(spline)
        return self._table

    @property
    def n_points(self) -> int:
        """Number of control points."""
        if self._chunks is None:
            return int(self.points.shape[0])
        return self._chunks.n_segments + (0 if self._options.closed else 1)

    @property
    def n_segments(self) -> int:
        """Number of cubic segments: ``n_points - 1``, or ``n_points`` when closed."""
        return self.n_points - (0 if self._options.closed else 1)

    @property
    def closed(self) -> bool:
        """Whether the path is a loop."""
        return self._options.closed

    @property
    def length(self) -> float:
        """Total length (the chord sum for chord tables)."""
        return self.table.length if self._chunks is None else self._chunks.length

    @property
    def changed_segments(self) -> range:
        """The segments the edit that made this path recomputed (all of them for a new path).

        Everything else was copied from the path before: redraw or re-measure only these. On a
        closed path an edit at the seam gives a range past an end (``range(-2, 2)``): its
        segments are the values modulo :attr:`n_segments`.
        """
        return self._changed

    # -- queries -------------------------------------------------------------------------------

    def param_at(self, d: npt.ArrayLike, out_of_range: OutOfRange | None = None) -> FloatArray:
        """Spline parameter ``u`` at each distance ``d``, as :meth:`ArcLengthTable.param_at`.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the path.
        out_of_range : {"clamp", "error"}, optional
            What distances outside an open path do (default ``"clamp"``; closed paths wrap).

        Returns
        -------
        ndarray, shape (...)
            Parameters in ``[0, n_segments]`` (the knots' ``x`` on a path with knots).

        Examples
        --------
        >>> path = EditablePath([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]], alpha=0.0)
        >>> path.param_at([0.5, 3.0]).round(12)
        array([0.5, 2. ])
        """
        if self._chunks is None:
            return self.table.param_at(d, out_of_range)
        flat, shape = self._distances(d, out_of_range)
        return self._chunks.param_at(flat).reshape(shape)

    @overload
    def sample_by_distance(
        self, d: npt.ArrayLike, nu: int = 0, out_of_range: OutOfRange | None = None
    ) -> FloatArray: ...

    @overload
    def sample_by_distance(
        self, d: npt.ArrayLike, nu: tuple[int, ...] | list[int],
        out_of_range: OutOfRange | None = None,
    ) -> tuple[FloatArray, ...]: ...  # fmt: skip

    def sample_by_distance(
        self,
        d: npt.ArrayLike,
        nu: int | tuple[int, ...] | list[int] = 0,
        out_of_range: OutOfRange | None = None,
    ) -> FloatArray | tuple[FloatArray, ...]:
        """Points at distances ``d``, or unit tangents (``nu=1``), curvature vectors (``nu=2``).

        As :meth:`ArcLengthTable.sample_by_distance`, answered chunk by chunk: the distances
        are grouped by the chunk they fall in and each group goes to the table kernels on that
        chunk's intervals. A tuple of orders returns one array per order.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the path.
        nu : int or tuple of int, default 0
            0, 1 or 2, or a tuple (or list) of them.
        out_of_range : {"clamp", "error"}, optional
            What distances outside an open path do (default ``"clamp"``; closed paths wrap).

        Returns
        -------
        ndarray, shape (..., dim), or a tuple of them
            A scalar ``d`` gives shape ``(dim,)``.

        Examples
        --------
        >>> path = EditablePath([[0.0, 0.0], [3.0, 4.0]])
        >>> path.sample_by_distance([0.0, 2.5])
        array([[0. , 0. ],
               [1.5, 2. ]])
        >>> path.move(1, [6.0, 8.0]).sample_by_distance(5.0, nu=1)
        array([0.6, 0.8])
        """
        if type(nu) is tuple or type(nu) is list:
            orders = [check_derivative_order(order, max_order=2) for order in nu]
            return tuple(self.sample_by_distance(d, order, out_of_range) for order in orders)
        order = nu if type(nu) is int and 0 <= nu <= 2 else check_derivative_order(nu, 2)
        if self._chunks is None:
            return self.table.sample_by_distance(d, order, out_of_range)
        flat, shape = self._distances(d, out_of_range)
        dim = self._chunks.dim
        return self._chunks.sample(flat, order, dim).reshape((*shape, dim))

    def distance_at(self, u: npt.ArrayLike, out_of_range: OutOfRange | None = None) -> FloatArray:
        """Distance along the path at each spline parameter ``u``: the inverse of :meth:`param_at`.

        As :meth:`ArcLengthTable.distance_at` (``u`` in ``[0, n_segments]``, wrapped on a
        closed path, clamped by default on an open one).

        Examples
        --------
        >>> path = EditablePath([[0.0], [1.0], [3.0]], alpha=0.0, tolerance=1e-12)
        >>> round(float(path.distance_at(2.0)), 10)
        3.0
        """
        if self._chunks is None:
            return self.table.distance_at(u, out_of_range)
        params = as_float_array(u, "u")
        n = self._chunks.n_segments
        if self._options.closed:
            np.remainder(params, n, out=params)  # our own copy, 0-d arrays kept
            params[params >= n] = 0.0  # a tiny negative u wraps to n: the loop's start
        else:
            mode: SplineOutOfRange = "clamp" if _clamps(out_of_range) else "error"
            params = in_domain(params, 0.0, float(n), mode, f"[0, {n}]")
        return self._chunks.distance_at(params.reshape(-1)).reshape(params.shape)

    def _distances(self, d: npt.ArrayLike, out_of_range: OutOfRange | None) -> tuple[
        FloatArray, tuple[int, ...]
    ]:  # fmt: skip
        """Flat distances wrapped (closed) or clamped into ``[0, length]``, and their shape."""
        assert self._chunks is not None
        clamp = _clamps(out_of_range)
        distances = as_float_array(d, "d")  # finite, and a copy of our own: changed in place
        flat, length = distances.reshape(-1), self._chunks.length
        if self._options.closed:
            np.remainder(flat, length if length > 0.0 else np.inf, out=flat)
            return np.minimum(flat, length, out=flat), distances.shape
        if not clamp:
            outside = (flat < 0.0) | (flat > length)
            if outside.any():
                index = int(np.argmax(outside))
                where = tuple(int(i) for i in np.unravel_index(index, distances.shape))
                raise ValueError(
                    f"`d` must lie in [0, {length!r}] on this open curve with "
                    f"out_of_range='error', got {float(flat[index])!r} at index {where}"
                )
        return np.minimum(np.maximum(flat, 0.0, out=flat), length, out=flat), distances.shape

    # -- edits ---------------------------------------------------------------------------------

    def move(self, index: int, point: npt.ArrayLike) -> EditablePath:
        """A new path with point ``index`` moved to ``point`` (its knot, if any, kept)."""
        k = self._index(index, self.n_points)
        value = self._point(point)
        if self._chunks is None:
            new = self.points.copy()
            new[k] = value
            return self._edited(new, k - 1, k + 1, 0, self._knots)
        store = self._chunks
        return self._edited_chunks(lambda i: value if i == k else store.point(i), k, 0)

    def insert(self, index: int, point: npt.ArrayLike, knot: float | None = None) -> EditablePath:
        """A new path with ``point`` inserted before point ``index`` (``len(points)`` appends).

        ``knot`` is the new point's knot, between its neighbours', on a path with explicit
        knots (and only there).
        """
        k = self._index(index, self.n_points + 1)
        value = self._point(point)
        if (knot is None) != (self._knots is None):
            raise ValueError(
                "`knot` is the new point's knot on a path keyed by explicit knots, and only "
                f"there: this path has {'no explicit' if self._knots is None else 'explicit'} "
                f"knots, got knot={knot!r}"
            )
        if self._chunks is None:
            knots = None
            if self._knots is not None and knot is not None:
                knots = np.insert(self._knots, k, as_real(knot, "knot"))
            return self._edited(np.insert(self.points, k, value, axis=0), k - 1, k + 1, 1, knots)
        store = self._chunks

        def get(i: int) -> FloatArray:
            return store.point(i) if i < k else (value if i == k else store.point(i - 1))

        return self._edited_chunks(get, k, 1)

    def remove(self, index: int) -> EditablePath:
        """A new path without point ``index``."""
        n = self.n_points
        k = self._index(index, n)
        if n - 1 < 2:
            raise ValueError(f"`index`: removing a point would leave too few ({n - 1})")
        if self._chunks is None:
            knots = None if self._knots is None else np.delete(self._knots, k)
            return self._edited(np.delete(self.points, k, axis=0), k - 1, k, -1, knots)
        store = self._chunks
        return self._edited_chunks(lambda i: store.point(i if i < k else i + 1), k, -1)

    @staticmethod
    def _index(index: int, size: int) -> int:
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"`index` must be an integer, got {index!r}")
        k = int(index) + (size if index < 0 else 0)
        if not 0 <= k < size:
            raise ValueError(f"`index` must be in [{-size}, {size}), got {index}")
        return k

    def _point(self, point: npt.ArrayLike) -> FloatArray:
        value = as_float_array(point, "point")
        dim = self.points.shape[1] if self._chunks is None else self._chunks.dim
        if value.shape != (dim,):
            raise ValueError(f"`point` must have shape ({dim},), got {value.shape}")
        return read_only(value)

    def _measured(self, spline: HermiteSpline) -> ArcLengthTable:
        return ArcLengthTable(spline, samples_per_segment=self._samples, tolerance=self._tolerance)

    def _successor(self, changed: range) -> EditablePath:
        path = object.__new__(EditablePath)
        path._options, path._knots = self._options, self._knots
        path._samples, path._tolerance = self._samples, self._tolerance
        path._points = path._spline = path._table = path._chunks = None
        path._changed = changed
        return path

    def _edited_chunks(self, get: _chunks.Getter, k: int, change: int) -> EditablePath:
        """The path whose points are ``get(i)``: point ``k`` moved, inserted or removed."""
        assert self._chunks is not None
        recipe = self._options
        n = self.n_points + change
        low, high = (k - 1, k) if change < 0 else (k - 1, k + 1)
        first, stop, whole = _chunks.tangent_span(get, n, recipe.closed, low, high)
        culprit = "index" if change < 0 else "point"  # the edit's argument behind any overflow
        chunks = None
        try:
            if not whole:
                chunks = self._chunks.edited(
                    get, first, stop, change, (recipe.alpha, recipe.tension),
                    (recipe.end, recipe.end_tangents),
                )  # fmt: skip
        except ValueError as error:
            raise ValueError(f"`{culprit}` makes a curve hermite cannot measure: {error}") from None
        if chunks is None:
            return self._rebuilt_chunks(get, n, culprit)
        path = self._successor(range(first, stop))
        path._chunks = chunks
        return path

    def _rebuilt_chunks(self, get: _chunks.Getter, n: int, culprit: str) -> EditablePath:
        """The whole path on the points ``get(i)``, built afresh (a loop edited at its seam)."""
        assert self._chunks is not None
        recipe = self._options
        points = np.array([get(i) for i in range(n)])
        try:
            spline = catmull_rom(
                points, alpha=recipe.alpha, tension=recipe.tension, closed=recipe.closed,
                end=recipe.end, end_tangents=recipe.end_tangents,
            )  # fmt: skip
            chunks = _chunks.Chunks.build(
                spline.points, spline.segment_tangents, spline.coefficients, recipe.closed,
                self._samples, self._tolerance, self._chunks.size,
            )  # fmt: skip
        except ValueError as error:
            raise ValueError(f"`{culprit}` makes a curve hermite cannot measure: {error}") from None
        path = self._successor(range(spline.n_segments))
        path._points, path._spline, path._chunks = spline.points, spline, chunks
        return path

    def _edited(
        self, points: FloatArray, low: int, high: int, change: int, knots: FloatArray | None
    ) -> EditablePath:
        """The keyed path on ``points``, whose points ``low .. high`` have new tangents.

        Its spline is built whole, its table re-measured locally. ``change`` is the change in
        the number of points (and of segments); ``knots`` are the new explicit knots, if any.
        """
        recipe = self._options
        points = read_only(as_points(points))
        first, stop, _ = _chunks.tangent_span(
            lambda i: points[i], len(points), recipe.closed, low, high
        )
        culprit = "index" if change < 0 else "point"
        path = self._successor(range(first, stop))
        path._knots = knots
        keys = knots if knots is not None else recipe.knots
        try:
            path._spline = catmull_rom(
                points, tension=recipe.tension, closed=recipe.closed, end=recipe.end,
                end_tangents=recipe.end_tangents, knots=keys,
            )  # fmt: skip
        except ValueError as error:
            raise ValueError(f"`{culprit}` makes a path hermite cannot key: {error}") from None
        path._points = path._spline.points
        path._table = self.table.with_segments(path._spline, first, stop - change)
        return path

    def __getstate__(self) -> dict[str, object]:
        # slots and no __dict__: spelled out, so that every pickle protocol (0 and 1 too) works;
        # what a chunked path builds on first access is left out
        state = {name: getattr(self, name) for name in EditablePath.__slots__}
        if self._chunks is not None:
            state.update(_points=None, _spline=None, _table=None)
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        for name, value in state.items():
            object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        shape = f"n_points={self.n_points}, n_segments={self.n_segments}, closed={self.closed}"
        return f"EditablePath({shape}, length={self.length!r})"
