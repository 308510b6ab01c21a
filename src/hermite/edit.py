"""Editable paths: move, insert or remove a control point without rebuilding everything.

An :class:`EditablePath` is a Catmull-Rom spline (:func:`~hermite.catmull_rom`) with its
arc-length table. An edit returns a new path whose spline and table recompute only the
segments whose tangents change, the four around the edit for most points (a tangent depends on
its knot's two nearest distinct neighbours), and copy the rest. The results equal a full
rebuild: the spline exactly, the table up to rounding in the distances after the edit, which
are shifted rather than summed again.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hermite._attributes import ReadOnly
from hermite._validation import FloatArray, as_float_array, as_points, as_real, read_only
from hermite.arclength import ArcLengthTable
from hermite.spline import HermiteSpline
from hermite.tangents import catmull_rom, catmull_rom_segment_tangents

__all__ = ["EditablePath"]


class _Recipe(NamedTuple):
    """How the path's spline is made from its points: catmull_rom's options."""

    alpha: float
    tension: float
    closed: bool
    end: str | None
    end_tangents: FloatArray | None
    knots: str | None  # a spacing; explicit knots are kept with the path's points


class EditablePath:
    """A Catmull-Rom path and its arc-length table that edits rebuild only locally.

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

    Examples
    --------
    >>> path = EditablePath([[0.0, 0.0], [2.0, 0.0], [4.0, 1.0], [6.0, 0.0]])
    >>> moved = path.move(1, [2.0, 1.0])
    >>> moved.points[1], path.points[1]  # a new path; the old one is unchanged
    (array([2., 1.]), array([2., 0.]))
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> rebuilt = catmull_rom(moved.points)  # what a full rebuild would give
    >>> bool(np.array_equal(moved.spline.coefficients, rebuilt.coefficients))
    True
    >>> bool(abs(moved.table.length - ArcLengthTable(rebuilt).length) < 1e-12)
    True
    """

    __slots__ = (
        "_changed", "_knots", "_options", "_points", "_spline", "_table", "_table_options"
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
        self._table_options = {"samples_per_segment": samples_per_segment, "tolerance": tolerance}
        self._points = spline.points
        self._spline = spline
        self._table = ArcLengthTable(
            spline, samples_per_segment=samples_per_segment, tolerance=tolerance
        )
        self._changed = range(spline.n_segments)

    points: ReadOnly[FloatArray] = ReadOnly("The control points, read-only ``(n, dim)``.")

    spline: ReadOnly[HermiteSpline] = ReadOnly("The Catmull-Rom spline through the points.")

    table: ReadOnly[ArcLengthTable] = ReadOnly("The spline's arc-length table.")

    @property
    def changed_segments(self) -> range:
        """The segments the edit that made this path recomputed (all of them for a new path).

        Everything else was copied from the path before: redraw or re-measure only these.
        """
        return self._changed

    def move(self, index: int, point: npt.ArrayLike) -> EditablePath:
        """A new path with point ``index`` moved to ``point`` (its knot, if any, kept)."""
        k = self._index(index, len(self._points))
        new = self._points.copy()
        new[k] = self._point(point)
        return self._edited(new, k - 1, k + 1, 0, self._knots)

    def insert(self, index: int, point: npt.ArrayLike, knot: float | None = None) -> EditablePath:
        """A new path with ``point`` inserted before point ``index`` (``len(points)`` appends).

        ``knot`` is the new point's knot, between its neighbours', on a path with explicit
        knots (and only there).
        """
        k = self._index(index, len(self._points) + 1)
        new = np.insert(self._points, k, self._point(point), axis=0)
        if (knot is None) != (self._knots is None):
            raise ValueError(
                "`knot` is the new point's knot on a path keyed by explicit knots, and only "
                f"there: this path has {'no explicit' if self._knots is None else 'explicit'} "
                f"knots, got knot={knot!r}"
            )
        knots = None
        if self._knots is not None and knot is not None:
            knots = np.insert(self._knots, k, as_real(knot, "knot"))
        return self._edited(new, k - 1, k + 1, 1, knots)

    def remove(self, index: int) -> EditablePath:
        """A new path without point ``index``."""
        n = len(self._points)
        k = self._index(index, n)
        if n - 1 < 2:
            raise ValueError(f"`index`: removing a point would leave too few ({n - 1})")
        knots = None if self._knots is None else np.delete(self._knots, k)
        return self._edited(np.delete(self._points, k, axis=0), k - 1, k, -1, knots)

    # -- internals -----------------------------------------------------------------------------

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
        dim = self._points.shape[1]
        if value.shape != (dim,):
            raise ValueError(f"`point` must have shape ({dim},), got {value.shape}")
        return value

    def _edited(
        self, points: FloatArray, low: int, high: int, change: int, knots: FloatArray | None
    ) -> EditablePath:
        """The path on ``points``, whose points ``low .. high`` have new tangents.

        ``change`` is the change in the number of points (and of segments); ``knots`` are the
        new explicit knots, if the path has them.
        """
        path = object.__new__(EditablePath)
        path._options = self._options
        path._knots = knots
        path._table_options = self._table_options
        path._points = read_only(as_points(points))
        recipe = self._options
        closed = recipe.closed
        n = len(points)
        n_segments = n if closed else n - 1
        # a tangent depends on its knot's nearest distinct neighbours: widen over repeats
        while low > 0 and np.all(points[low - 1] == points[low]):
            low -= 1
        while high < n - 1 and np.all(points[high + 1] == points[high]):
            high += 1
        # segments low - 1 .. high use those tangents (a natural end's tangent, which depends on
        # its neighbour's, lies in that range whenever the neighbour's does)
        first, stop = max(low - 1, 0), min(high + 1, n_segments)
        if closed and (low - 1 < 0 or high + 1 > n_segments or stop - first >= n_segments):
            first, stop = 0, n_segments  # near the seam of a loop: rebuild it whole
        culprit = "index" if change < 0 else "point"  # the edit's argument behind any overflow
        if knots is not None or recipe.knots is not None:
            return self._rebuilt(path, first, stop, change, culprit)
        try:
            tangents = catmull_rom_segment_tangents(
                points, recipe.alpha, recipe.tension, closed, recipe.end, recipe.end_tangents,
                first, stop,
            )  # fmt: skip
        except ValueError as error:
            raise ValueError(f"`{culprit}` makes a curve hermite cannot measure: {error}") from None
        old_stop = stop - change
        path._changed = range(first, stop)
        try:
            path._spline = self._spline.with_segments(path._points, first, old_stop, tangents)
            path._table = self._table.with_segments(path._spline, first, old_stop)
        except ValueError as error:
            raise ValueError(f"`{culprit}` makes a curve hermite cannot measure: {error}") from None
        return path

    def _rebuilt(
        self, path: EditablePath, first: int, stop: int, change: int, culprit: str
    ) -> EditablePath:
        """``path`` keyed by knots: its spline built whole, its table re-measured locally."""
        recipe = self._options
        keys = path._knots if path._knots is not None else recipe.knots
        try:
            path._spline = catmull_rom(
                path._points, tension=recipe.tension, closed=recipe.closed, end=recipe.end,
                end_tangents=recipe.end_tangents, knots=keys,
            )  # fmt: skip
        except ValueError as error:
            raise ValueError(f"`{culprit}` makes a path hermite cannot key: {error}") from None
        path._changed = range(first, stop)
        path._table = self._table.with_segments(path._spline, first, stop - change)
        return path

    def __getstate__(self) -> dict[str, object]:
        # slots and no __dict__: spelled out, so that every pickle protocol (0 and 1 too) works
        return {name: getattr(self, name) for name in EditablePath.__slots__}

    def __setstate__(self, state: dict[str, object]) -> None:
        for name, value in state.items():
            object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        return f"EditablePath({self._spline!r}, {self._table!r})"
