"""The queries of :class:`hermite.ArcLengthTable`: by distance, by parameter, nearest points.

:class:`DistanceQueries` is the base class that holds them, on the table's buffer (laid out as
:mod:`hermite._table_layout` says); :mod:`hermite.arclength` builds the table. Queries locate
the interval through a bucket index (constant time, whatever the curve's size) and run in the
kernels of :mod:`hermite._arclength_kernels`. Batches of more than 65536 distances are split
over threads, one per core (the kernels release the GIL); ``HERMITE_NUM_THREADS=1`` keeps them
on the calling thread.
"""

from __future__ import annotations

import math
from typing import overload

import numpy as np
import numpy.typing as npt

from hermite import _arclength_kernels as _kernels
from hermite import _closest_near_kernels as _near_kernels
from hermite import _threads
from hermite._jit import compiled_entry
from hermite._knots import in_domain, u_from_x, x_from_u
from hermite._table_layout import unpack
from hermite._validation import (
    OUT_OF_RANGE,
    FloatArray,
    OutOfRange,
    SplineOutOfRange,
    as_float_array,
    as_real,
    check_choice,
    check_derivative_order,
)
from hermite.closest import closest_parameter, closest_parameter_unchecked, search_arguments
from hermite.spline import HermiteSpline

__all__ = ["OUT_OF_RANGE", "DistanceQueries", "OutOfRange"]

_MAX_POINTS = 100_000_000  # evenly_spaced refuses to allocate more than this
_CHUNK_QUERIES = 65536  # below this a batch of queries is too quick to be worth threads
# The one-distance kernel, replaced by its compiled entry after its first call.
_SAMPLE_ONE = _kernels.sample_one
_sample_one = [_SAMPLE_ONE]
_CLOSEST_CHUNK = 512  # closest points per thread at least, as hermite.closest splits them


def _real(value: object, name: str) -> float:
    """:func:`as_real`, with a fast path for a finite float (a follower's every frame)."""
    if (type(value) is float or type(value) is np.float64) and math.isfinite(value):
        return value
    return as_real(value, name)


def _broadcasts(shape: tuple[int, ...], target: tuple[int, ...]) -> bool:
    """Whether an array of ``shape`` broadcasts to ``target`` without growing it."""
    try:
        return np.broadcast_shapes(shape, target) == target
    except ValueError:
        return False


class DistanceQueries:
    """Queries on an arc-length table's buffer; :class:`hermite.ArcLengthTable` inherits them."""

    __slots__ = ()
    # set by the table that inherits these queries
    _buffer: FloatArray
    _spline: HermiteSpline
    _clamp: bool
    _closed: bool
    _dim: int
    _length: float
    _open_length: float  # the length of an open curve, -1 on a loop

    def _clamp_for(self, out_of_range: OutOfRange | None) -> bool:
        if out_of_range is None:
            return self._clamp
        return check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"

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
            f"`d` must lie in [0, {self._length!r}] on this open curve with "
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
            Parameters in ``[0, n_segments]``, or in the knots' ``[x_0, x_n]`` for a spline
            with knots.

        Examples
        --------
        A straight segment from 0 to 4 has speed 4 in ``u``, so distance 1 is a quarter of it:

        >>> from hermite import ArcLengthTable, HermiteSpline
        >>> line = HermiteSpline([[0.0], [4.0]], [[4.0], [4.0]])
        >>> float(ArcLengthTable(line).param_at(1.0))
        0.25
        """
        u = self._u_at(d, out_of_range)
        knots = self._spline.knots
        return u if knots is None else x_from_u(knots, u)

    def _u_at(self, d: npt.ArrayLike, out_of_range: OutOfRange | None = None) -> FloatArray:
        """:meth:`param_at` in hermite's ``u`` whatever the knots: for the layers above."""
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

    def distance_at(self, u: npt.ArrayLike, out_of_range: OutOfRange | None = None) -> FloatArray:
        """Distance along the curve at each spline parameter ``u``: the inverse of :meth:`param_at`.

        Parameters
        ----------
        u : array_like, shape (...)
            Parameters in ``[0, n_segments]``, or the knots' ``x`` for a spline with knots
            (any real value on a closed curve, wrapped).
        out_of_range : {"clamp", "error"}, optional
            Override the table's policy for parameters outside an open curve's domain.

        Returns
        -------
        ndarray, shape (...)
            Distances in ``[0, length]``: chord tables interpolate between their nodes,
            certified tables integrate the speed from the nearest node.

        Examples
        --------
        >>> from hermite import ArcLengthTable, catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0], [1.0], [3.0]], alpha=0.0), tolerance=1e-12)
        >>> round(float(table.distance_at(2.0)), 10)
        3.0
        >>> float(table.distance_at(2.5))  # clamped to the end, as the table's policy says
        3.0
        """
        mode: SplineOutOfRange = "clamp" if self._clamp_for(out_of_range) else "error"
        params = as_float_array(u, "u")
        knots, n = self._spline.knots, self._spline.n_segments
        if knots is None and not self._closed:
            params = in_domain(params, 0.0, float(n), mode, f"[0, {n}]")
        elif knots is not None:  # x: into the knots, then to u
            low, high = float(knots[0]), float(knots[-1])
            if not self._closed:
                params = in_domain(params, low, high, mode, f"[{low!r}, {high!r}] (the knots)")
            params = u_from_x(knots, params, self._closed)
        return self._distance_at_u(params)

    def _distance_at_u(self, u: FloatArray) -> FloatArray:
        """:meth:`distance_at` of finite ``u`` (in [0, n_segments] on an open curve), no knots."""
        out = np.empty(u.shape)
        _kernels.distance_at(self._buffer, u.reshape(-1), out.reshape(-1))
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
            either may be returned: their distances to the point agree to rounding. One point
            (shape ``(dim,)``) gives a 0-d array, as one distance does in :meth:`param_at` and
            one parameter in :meth:`distance_at` (NumPy's rule for a scalar in, as in
            ``scipy.interpolate.PPoly``); ``float()`` of it is the distance.

        Examples
        --------
        >>> from hermite import ArcLengthTable, catmull_rom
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
        u, distances, lead = self._closest(points, near, window)
        if distances is None:
            distances = np.empty(u.shape[0])
            _kernels.distance_at(self._buffer, u, distances)  # u is finite, in [0, n_segments]
        return distances.reshape(lead)

    def closest_point(
        self, points: npt.ArrayLike, near: npt.ArrayLike | None = None, window: float | None = None
    ) -> FloatArray:
        """The point of the curve nearest to each of ``points``, shape ``(..., dim)``.

        Arguments as for :meth:`closest_distance`.

        Examples
        --------
        >>> from hermite import ArcLengthTable, catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0], [2.0, 0.0]]))
        >>> table.closest_point([[0.5, 3.0], [-1.0, 1.0]])
        array([[0.5, 0. ],
               [0. , 0. ]])
        """
        u, _, lead = self._closest(points, near, window)
        return self._spline(u.reshape(lead))

    def _closest(
        self, points: npt.ArrayLike, near: npt.ArrayLike | None, window: float | None
    ) -> tuple[FloatArray, FloatArray | None, tuple[int, ...]]:
        """Parameters of the nearest points (flat), their distances or None, the points' shape.

        A search near a distance finds the distances in the same kernel call; the global
        search leaves them to the caller, which may not need them.
        """
        if near is None and window is not None:
            raise ValueError("`window` needs `near`: the distance to search around")
        queries = as_float_array(points, "points")
        dim, spline = self._dim, self._spline
        if queries.ndim == 0 or queries.shape[-1] != dim:
            closest_parameter(spline, queries)  # raises its error about the shape
        lead = queries.shape[:-1]
        flat = queries.reshape(-1, dim)
        if near is None:
            return closest_parameter_unchecked(spline, flat, None), None, lead
        # a follower's previous distance is a scalar: one window for all the points
        scalar = type(near) is float or type(near) is int or type(near) is np.float64
        start: FloatArray | float
        if scalar:
            start = one = _real(near, "near")
        else:
            start = as_float_array(near, "near")
            if not _broadcasts(start.shape, lead):
                raise ValueError(
                    f"`near` of shape {start.shape} must broadcast against the points' shape {lead}"
                )
            start = np.broadcast_to(start, lead).reshape(-1)
        reach = 0.1 * self._length if window is None else _real(window, "window")
        if not reach > 0.0:
            raise ValueError(f"`window` must be positive, got {reach!r}")
        if self._closed and 2.0 * reach >= self._length:  # the whole loop
            return closest_parameter_unchecked(spline, flat, None), None, lead
        if scalar and queries.ndim == 1:  # a follower's one point: no arrays in or out
            boxes, level_starts, slack, factor, point = search_arguments(spline, queries)
            u, d = _near_kernels.closest_near_one(self._buffer, boxes, level_starts, slack, factor,
                                                  point, reach, one)  # fmt: skip
            return np.array(u), np.array(d), lead  # 0-d, as lead is ()
        boxes, level_starts, slack, factor, scaled = search_arguments(spline, flat)
        found = np.empty((2, flat.shape[0]))  # the windows' starts in; parameters, distances out
        found[0] = start
        if flat.shape[0] < 2 * _CLOSEST_CHUNK:  # a follower's point: no thread pool
            _near_kernels.closest_near(self._buffer, boxes, level_starts, slack, factor, scaled,
                                       reach, found)  # fmt: skip
            return found[0], found[1], lead

        def search(rows: FloatArray, answers: FloatArray) -> int:
            """The nearest points for ``rows`` (a point, then its window's start)."""
            chunk = np.empty((2, rows.shape[0]))
            chunk[0] = rows[:, -1]
            points = np.ascontiguousarray(rows[:, :-1])
            _near_kernels.closest_near(self._buffer, boxes, level_starts, slack, factor, points,
                                       reach, chunk)  # fmt: skip
            answers[:] = chunk.T
            return -1

        # each row carries its point and its window's start, so rows can be split among threads
        rows = np.concatenate([scaled, found[0][:, np.newaxis]], axis=1)
        answers = np.empty((flat.shape[0], 2))
        _threads.in_parallel(search, rows, answers, _CLOSEST_CHUNK)
        return answers[:, 0].copy(), answers[:, 1].copy(), lead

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
        """Points on the curve at distances ``d``, or their derivatives with respect to distance.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve.
        nu : int or tuple of int, default 0
            0 for positions, 1 for the unit tangent ``dP/ds``, 2 for the curvature vector
            ``d2P/ds2``. Where the speed is zero (to rounding: a zero tangent, a cusp, a
            zero-length segment) the curvature vector is zero and the unit tangent is its
            one-sided limit from the segment that owns the distance: ``-P''/|P''|`` arriving
            at the end of a segment (the end of an open curve), ``+P''/|P''|`` leaving the
            start of one (every other knot), ``P'''/|P'''|`` where ``P''`` vanishes too. So
            the direction never flips at a zero-speed point. A tuple (or list) of orders, such
            as ``(0, 1)`` for positions and unit tangents, converts the distances to spline
            parameters once and returns one array per order, each equal to what the order
            alone returns.
        out_of_range : {"clamp", "error"}, optional
            Override the table's policy for distances outside an open curve.

        Returns
        -------
        ndarray, shape (..., dim), or a tuple of them
            One point (or derivative) per distance; a scalar ``d`` gives shape ``(dim,)``.
            With a tuple of orders, a tuple of such arrays, in the order of ``nu``.

        Raises
        ------
        ValueError
            If ``d`` is NaN or infinite, or outside ``[0, length]`` on an open curve with
            ``out_of_range="error"``; if ``nu`` (or an order in it) is not 0, 1 or 2.

        Examples
        --------
        Decorations along a path need their places and the way the path runs there:

        >>> from hermite import ArcLengthTable, catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 4.0]]))
        >>> places, tangents = table.sample_by_distance([0.0, 2.5, 5.0], nu=(0, 1))
        >>> places
        array([[0. , 0. ],
               [1.5, 2. ],
               [3. , 4. ]])
        >>> tangents[1]
        array([0.6, 0.8])
        """
        if (
            type(d) is float and 0.0 <= d <= self._open_length and type(nu) is int
            and 0 <= nu <= 2 and out_of_range is None
        ):  # fmt: skip
            # a game loop's call, a distance on an open curve: the fewest steps (the path
            # below gives the same answer)
            point = np.empty(self._dim)
            run = _sample_one[0]
            run(self._buffer, d, nu, point)
            if run is _SAMPLE_ONE:  # compiled by this call: skip dispatch from now on
                _sample_one[0] = compiled_entry(run)
            return point
        if type(nu) is tuple or type(nu) is list:
            return self._sample_orders(d, nu, out_of_range)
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
            _sample_one[0](buffer, x, nu, point)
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

    def _sample_orders(
        self, d: npt.ArrayLike, orders: tuple[int, ...] | list[int],
        out_of_range: OutOfRange | None,
    ) -> tuple[FloatArray, ...]:  # fmt: skip
        """:meth:`sample_by_distance` for several orders ``nu`` from one parameter per distance."""
        checked = [check_derivative_order(order, max_order=2) for order in orders]
        clamp = self._clamp_for(out_of_range)
        distances = self._distances(d)
        u = np.empty(distances.size)
        bad = _threads.in_parallel(
            lambda d, o: _kernels.param_at(self._buffer, d, clamp, o),
            distances.reshape(-1), u, _CHUNK_QUERIES,
        )  # fmt: skip
        if bad >= 0:
            self._raise_bad_distance(distances, bad, clamp)
        # the evaluations of `sample`, on the coefficients it reads: equal to it bit for bit
        coefficients = unpack(self._buffer).coefficients
        closed = self._closed
        results = []
        for order in checked:

            def evaluate(u: FloatArray, out: FloatArray, order: int = order) -> int:
                if order == 0:
                    _kernels._positions(coefficients, u, closed, out)
                else:
                    _kernels._derivatives_by_distance(coefficients, u, order, closed, out)
                return -1

            out = np.empty((u.shape[0], self._dim))
            _threads.in_parallel(evaluate, u, out, _CHUNK_QUERIES)
            results.append(out.reshape(*distances.shape, self._dim))
        return tuple(results)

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
        >>> from hermite import ArcLengthTable, catmull_rom
        >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0], [4.0, 0.0]]))
        >>> table.evenly_spaced(n=3)
        array([[0., 0.],
               [2., 0.],
               [4., 0.]])
        """
        if (n is None) == (spacing is None):
            raise ValueError(f"give exactly one of `n` and `spacing`, got n={n!r}, {spacing=!r}")
        length = self._length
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
