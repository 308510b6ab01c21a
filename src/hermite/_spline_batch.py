"""Many Catmull-Rom paths in shared ragged buffers: :class:`SplineBatch` (see :mod:`hermite.batch`).

Layer: batches of paths. Kept apart from :mod:`hermite.batch`, which adds the tables and
re-exports these names.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from hermite import _batch_kernels as _kernels
from hermite._batch_tangents import batch_coefficients
from hermite._validation import (
    FloatArray,
    IntArray,
    SplineOutOfRange,
    as_float_array,
    as_real,
    check_choice,
    check_derivative_order,
    check_flag,
    check_unit_interval,
    read_only,
)
from hermite.spline import HermiteSpline
from hermite.tangents import END_CONDITIONS

__all__ = ["PaddedPoints", "RaggedPoints", "SplineBatch", "as_path_index", "refuse_outside"]

_SPLINE_OUT_OF_RANGE = ("error", "clamp", "extrapolate")


class RaggedPoints(NamedTuple):
    """Values of many paths in one array: path ``i``'s are ``values[offsets[i]:offsets[i + 1]]``.

    Examples
    --------
    >>> import numpy as np
    >>> ragged = RaggedPoints(np.arange(6.0).reshape(3, 2), np.array([0, 1, 3]))
    >>> ragged.path(1)
    array([[2., 3.],
           [4., 5.]])
    >>> RaggedPoints.concatenate([ragged, ragged]).offsets
    array([0, 1, 3, 4, 6])
    """

    values: FloatArray
    offsets: IntArray

    def path(self, index: int) -> FloatArray:
        """The values of path ``index``, shape ``(k_index, ...)``."""
        return self.values[self.offsets[index] : self.offsets[index + 1]]

    @classmethod
    def concatenate(cls, parts: Sequence[RaggedPoints]) -> RaggedPoints:
        """The paths of ``parts``, one after another (the inverse of splitting a batch)."""
        if not parts:
            raise ValueError("`parts` must hold at least one RaggedPoints, got none")
        shifts = np.cumsum([0] + [int(part.offsets[-1]) for part in parts[:-1]])
        offsets = [parts[0].offsets[:1]] + [
            part.offsets[1:] + shift for part, shift in zip(parts, shifts, strict=True)
        ]
        values = np.concatenate([part.values for part in parts])
        return cls(values, np.concatenate(offsets).astype(np.int64))

    def padded(self) -> PaddedPoints:
        """The same values padded with NaN to the longest path's count, and their mask.

        Examples
        --------
        >>> import numpy as np
        >>> ragged = RaggedPoints(np.arange(3.0).reshape(3, 1), np.array([0, 1, 3]))
        >>> ragged.padded().mask
        array([[ True, False],
               [ True,  True]])
        """
        counts = np.diff(self.offsets)
        mask = np.arange(int(counts.max(initial=0)))[np.newaxis, :] < counts[:, np.newaxis]
        grid = np.full((counts.shape[0], mask.shape[1], *self.values.shape[1:]), np.nan)
        grid[mask] = self.values
        return PaddedPoints(grid, mask)


class PaddedPoints(NamedTuple):
    """Values of many paths padded to one length: ``values[i, mask[i]]`` are path ``i``'s.

    ``values`` has shape ``(n_paths, k_max, ...)``, NaN where ``mask`` is False.
    """

    values: FloatArray
    mask: npt.NDArray[np.bool_]


def _as_offsets(offsets: npt.ArrayLike, n_points: int) -> IntArray:
    array = np.asarray(offsets)
    if array.dtype.kind not in "iu" or array.ndim != 1:
        raise TypeError(
            f"`offsets` must be a 1-D array of integers, got dtype {array.dtype} and shape "
            f"{array.shape}"
        )
    if array.shape[0] < 2 or array[0] != 0 or array[-1] != n_points:
        raise ValueError(
            f"`offsets` must start at 0 and end at the number of points ({n_points}), with at "
            f"least one path, got {array.tolist() if array.size <= 8 else array}"
        )
    sizes = np.diff(array.astype(np.int64))
    if (sizes < 2).any():
        path = int(np.flatnonzero(sizes < 2)[0])
        order = "are out of order" if sizes[path] < 0 else "leave fewer than 2 points"
        raise ValueError(
            f"`offsets` {order} at path {path}: offsets[{path}:{path + 2}] = "
            f"{array[path : path + 2].tolist()}; every path needs at least 2 points"
        )
    return read_only(array.astype(np.int64))


def _real_array(value: object, name: str) -> FloatArray:
    """A float64 copy of ``value`` (finiteness is checked by the caller, naming the path)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as error:  # ragged nested sequences
        raise ValueError(f"`{name}` must be a rectangular numeric array: {error}") from None
    if raw.dtype.kind not in "biuf" or isinstance(value, np.ma.MaskedArray):
        raise TypeError(f"`{name}` must hold real numbers, got dtype {raw.dtype}")
    return np.array(raw, dtype=np.float64)


def _as_ragged_points(points: object, offsets: npt.ArrayLike | None) -> tuple[FloatArray, IntArray]:
    """All paths' points, finite and path after path, and their offsets."""
    if offsets is None:
        if isinstance(points, np.ndarray) or not isinstance(points, Sequence):
            raise TypeError(
                "`points` must be a list of (n_i, dim) arrays, or one (N, dim) array with "
                f"`offsets`; got {type(points).__name__} without offsets"
            )
        arrays = [_real_array(path, "points") for path in points]
        if not arrays:
            raise ValueError("`points` must hold at least one path, got an empty list")
        for index, path in enumerate(arrays):
            if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] != arrays[0].shape[-1]:
                raise ValueError(
                    f"`points` path {index} must have shape (n, {arrays[0].shape[-1]}) with "
                    f"n >= 2 (the first path's dimension), got shape {path.shape}"
                )
        flat = np.concatenate(arrays)
        offsets = np.concatenate([[0], np.cumsum([path.shape[0] for path in arrays])])
    else:
        flat = _real_array(points, "points")
        if flat.ndim != 2 or flat.shape[1] < 1:
            raise ValueError(f"`points` must have shape (N, dim) with offsets, got {flat.shape}")
    checked = _as_offsets(offsets, flat.shape[0])
    finite = np.isfinite(flat).all(axis=1)
    if not finite.all():
        bad = int(np.flatnonzero(~finite)[0])
        owner = int(np.searchsorted(checked, bad, side="right") - 1)
        raise ValueError(
            f"`points` must be finite: path {owner} has {flat[bad].tolist()} at its point "
            f"{bad - int(checked[owner])}"
        )
    return read_only(np.ascontiguousarray(flat)), checked


def refuse_outside(d: FloatArray, path_index: IntArray, lengths: FloatArray,
                   shape: tuple[int, ...]) -> None:  # fmt: skip
    """Raise for the first distance ``d`` (flat) outside its open path, if there is one.

    ``path_index`` (flat) gives each distance's path, ``lengths`` the paths' lengths, and
    ``shape`` the caller's shape of the queries, to name the distance's index in it.
    """
    outside = (d < 0.0) | (d > lengths[path_index])
    if outside.any():
        first = int(np.argmax(outside))
        path, where = int(path_index[first]), tuple(int(i) for i in np.unravel_index(first, shape))
        raise ValueError(
            f"`d` must lie in [0, {float(lengths[path])!r}] on open path {path} with "
            f"out_of_range='error', got {float(d[first])!r} at index {where}"
        )


def as_path_index(path_index: npt.ArrayLike, n_paths: int) -> npt.NDArray[np.int64]:
    array = np.asarray(path_index)
    if array.dtype.kind not in "iu":
        raise TypeError(f"`path_index` must hold integers, got dtype {array.dtype}")
    if array.size and (array.min() < 0 or array.max() >= n_paths):
        bad = array.min() if array.min() < 0 else array.max()
        raise ValueError(f"`path_index` must lie in [0, {n_paths}) for this batch, got {bad}")
    return array.astype(np.int64)


class SplineBatch:
    """Many Catmull-Rom splines of one dimension, in shared ragged buffers.

    Parameters
    ----------
    points : list of array_like of shape (n_i, dim), or array_like of shape (N, dim)
        Each path's points (``n_i >= 2``), or all of them path after path with ``offsets``.
    offsets : array_like of int, shape (n_paths + 1,), optional
        With one array of points: path ``i`` is ``points[offsets[i]:offsets[i + 1]]``.
    alpha, tension, closed, end
        As for :func:`hermite.catmull_rom`, the same for every path.
    end_tangents : array_like, shape (n_paths, 2, dim), optional
        Each path's start and end tangents, for ``end="clamped"``.

    Attributes
    ----------
    n_paths, dim : int
    points : ndarray, shape (N, dim)
    offsets, segment_offsets : ndarray of int64, shape (n_paths + 1,)
        Where each path's points and segments start, then the totals.
    segment_tangents : ndarray, shape (S, 2, dim)
    coefficients : ndarray, shape (S, 4, dim)
        Every path's segments, path after path (read-only).

    Examples
    --------
    >>> from hermite import SplineBatch, catmull_rom
    >>> paths = [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], [[0.0, 0.0], [2.0, 0.0]]]
    >>> batch = SplineBatch(paths, alpha=0.5)
    >>> len(batch), batch.segment_offsets
    (2, array([0, 2, 3]))
    >>> batch([0, 1], [1.0, 0.5])  # path 0 at u = 1, path 1 at u = 0.5
    array([[1., 0.],
           [1., 0.]])
    >>> batch.spline(0) == catmull_rom(paths[0], alpha=0.5)
    True
    """

    __slots__ = (
        "_alpha", "_closed", "_coefficients", "_end", "_end_tangents", "_ends", "_offsets",
        "_points", "_segment_offsets", "_segment_tangents", "_tension",
    )  # fmt: skip

    def __init__(
        self,
        points: object,
        offsets: npt.ArrayLike | None = None,
        *,
        alpha: float = 0.5,
        tension: float = 0.0,
        closed: bool = False,
        end: str | None = None,
        end_tangents: npt.ArrayLike | None = None,
    ) -> None:
        self._points, self._offsets = _as_ragged_points(points, offsets)
        self._alpha = check_unit_interval(alpha, "alpha")
        self._tension = as_real(tension, "tension")
        self._closed = check_flag(closed, "closed")
        n_paths, dim = self._offsets.shape[0] - 1, self._points.shape[1]
        if self._closed and (end is not None or end_tangents is not None):
            raise ValueError(
                f"`end` and `end_tangents` do not apply to closed splines, got end={end!r}"
            )
        self._end = check_choice("extrapolate" if end is None else end, "end", END_CONDITIONS)
        given = None
        if self._end == "clamped":
            if end_tangents is None:
                raise ValueError("`end_tangents` is required with end='clamped': (n_paths, 2, dim)")
            given = as_float_array(end_tangents, "end_tangents")
            if given.shape != (n_paths, 2, dim) or not np.isfinite(given).all():
                raise ValueError(
                    f"`end_tangents` must be finite with shape {(n_paths, 2, dim)} (each path's "
                    f"start and end tangent), got shape {given.shape}"
                )
            given = read_only(np.ascontiguousarray(given))
        elif end_tangents is not None:
            raise ValueError(f"`end_tangents` needs end='clamped', got end={self._end!r}")
        self._end_tangents = given
        tangents, coefficients, segment_offsets = batch_coefficients(
            self._points, self._offsets, self._alpha, self._tension, self._closed,
            "closed" if self._closed else self._end, given,
        )  # fmt: skip
        self._segment_tangents = read_only(tangents)
        self._coefficients = read_only(np.ascontiguousarray(coefficients))
        self._segment_offsets = read_only(segment_offsets.astype(np.int64))
        # each path's exact last point and incoming tangent, as HermiteSpline keeps them
        last_points = self._offsets[:-1] if self._closed else self._offsets[1:] - 1
        ends = np.stack([self._points[last_points], tangents[segment_offsets[1:] - 1, 1]], 1)
        self._ends = read_only(np.ascontiguousarray(ends))

    @property
    def n_paths(self) -> int:
        """Number of paths."""
        return int(self._offsets.shape[0] - 1)

    def __len__(self) -> int:
        return self.n_paths

    @property
    def dim(self) -> int:
        """Dimension of the points."""
        return int(self._points.shape[1])

    points = property(lambda self: self._points, doc="All points, shape (N, dim).")
    offsets = property(lambda self: self._offsets, doc="Where each path's points start.")
    segment_offsets = property(
        lambda self: self._segment_offsets, doc="Where each path's segments start."
    )
    segment_tangents = property(lambda self: self._segment_tangents, doc="Shape (S, 2, dim).")
    coefficients = property(lambda self: self._coefficients, doc="Shape (S, 4, dim).")
    closed = property(lambda self: self._closed, doc="Whether every path is a loop.")
    alpha = property(lambda self: self._alpha, doc="The knot-spacing exponent.")
    tension = property(lambda self: self._tension, doc="The cardinal tension.")
    end = property(lambda self: self._end, doc="The end condition of open paths.")
    end_tangents = property(lambda self: self._end_tangents, doc="Clamped end tangents, or None.")

    @property
    def nbytes(self) -> int:
        """Bytes of the batch's arrays."""
        arrays = (self._points, self._offsets, self._segment_offsets, self._segment_tangents,
                  self._coefficients, self._ends, self._end_tangents)  # fmt: skip
        return sum(int(a.nbytes) for a in arrays if a is not None)

    def __sizeof__(self) -> int:
        # the arrays too, so that memory accounting (sys.getsizeof, Dask's) sees their bytes
        return object.__sizeof__(self) + self.nbytes

    def path_points(self, index: int) -> FloatArray:
        """The points of path ``index``, shape ``(n_index, dim)``."""
        first, stop = self._bounds(index, self._offsets)
        return self._points[first:stop]

    def _bounds(self, index: int, offsets: IntArray) -> tuple[int, int]:
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"`index` must be an integer, got {index!r}")
        if not -self.n_paths <= index < self.n_paths:
            raise IndexError(f"`index` {index} is out of range for {self.n_paths} paths")
        index = int(index) % self.n_paths
        return int(offsets[index]), int(offsets[index + 1])

    def spline(self, index: int) -> HermiteSpline:
        """Path ``index`` as a :class:`~hermite.HermiteSpline`, equal to its ``catmull_rom``."""
        first, stop = self._bounds(index, self._segment_offsets)
        return HermiteSpline(
            self.path_points(index), self._segment_tangents[first:stop], closed=self._closed
        )

    def __call__(
        self, path_index: npt.ArrayLike, u: npt.ArrayLike, nu: int = 0,
        out_of_range: SplineOutOfRange = "error",
    ) -> FloatArray:  # fmt: skip
        """Evaluate path ``path_index`` (or its ``nu``-th derivative) at its parameter ``u``.

        Parameters
        ----------
        path_index : array_like of int, shape (...)
            Which path each query is on; broadcast against ``u``.
        u : array_like, shape (...)
            Each path's own parameter, in ``[0, n_segments_i]`` (any value on loops).
        nu : int, default 0
            Derivative order, 0 to 3.
        out_of_range : {"error", "clamp", "extrapolate"}, default "error"
            What an open path does with ``u`` outside its domain, as for
            :class:`~hermite.HermiteSpline`.

        Returns
        -------
        ndarray, shape (..., dim)
            Equal bit for bit to ``batch.spline(i)(u, nu)`` for each query.
        """
        order = check_derivative_order(nu)
        mode = check_choice(out_of_range, "out_of_range", _SPLINE_OUT_OF_RANGE)
        index, params = np.broadcast_arrays(
            as_path_index(path_index, self.n_paths), as_float_array(u, "u")
        )
        flat_index = np.ascontiguousarray(index.reshape(-1))
        flat_u = np.ascontiguousarray(params.reshape(-1))
        if not self._closed:
            ends = np.diff(self._segment_offsets)[flat_index].astype(np.float64)
            if mode == "clamp":
                flat_u = np.clip(flat_u, 0.0, ends)
            elif mode == "error" and ((flat_u < 0.0) | (flat_u > ends)).any():
                bad = int(np.flatnonzero((flat_u < 0.0) | (flat_u > ends))[0])
                where = tuple(int(i) for i in np.unravel_index(bad, params.shape))
                raise ValueError(
                    f"`u` must lie in [0, {int(ends[bad])}] on open path {flat_index[bad]} with "
                    "out_of_range='error' (pass out_of_range='clamp' or 'extrapolate' to "
                    f"accept it), got {float(flat_u[bad])!r} at index {where}"
                )
        with np.errstate(over="ignore", invalid="ignore"):  # JIT off: NumPy scalars warn
            values = _kernels.evaluate(self._coefficients, self._ends, self._segment_offsets,
                                       read_only(flat_index), read_only(flat_u), order,
                                       self._closed)  # fmt: skip
        if mode == "extrapolate" and not np.isfinite(values).all():
            raise ValueError(
                "`u` is too far outside the domain: the extrapolated cubic overflows float64"
            )
        return values.reshape((*params.shape, self.dim))

    def _options(self) -> dict[str, Any]:
        options: dict[str, Any] = {
            "alpha": self._alpha, "tension": self._tension, "closed": self._closed
        }  # fmt: skip
        if not self._closed:
            options["end"] = self._end
            options["end_tangents"] = self._end_tangents
        return options

    def split(self, parts: int) -> list[SplineBatch]:
        """``min(parts, n_paths)`` contiguous shards of about equal segment counts, in order.

        Each shard holds at least one path; :meth:`concatenate` of the shards is this batch.
        """
        if isinstance(parts, bool) or not isinstance(parts, int | np.integer) or parts < 1:
            raise ValueError(f"`parts` must be a positive integer, got {parts!r}")
        count = min(int(parts), self.n_paths)
        share = np.linspace(0, self._segment_offsets[-1], count + 1)[1:-1]
        bounds = [0]
        for k, cut in enumerate(np.searchsorted(self._segment_offsets, share), start=1):
            # at least one path in this shard and in each one after it
            bounds.append(min(max(int(cut), bounds[-1] + 1), self.n_paths - (count - k)))
        bounds.append(self.n_paths)
        return [self._paths(first, stop) for first, stop in itertools.pairwise(bounds)]

    def _paths(self, first: int, stop: int) -> SplineBatch:
        """Paths ``[first, stop)`` as a batch of their own, sharing this batch's arrays.

        Nothing is computed again: a path's tangents and coefficients are its own, so they
        equal the new batch's bit for bit.
        """
        low, high = int(self._offsets[first]), int(self._offsets[stop])
        segments = slice(int(self._segment_offsets[first]), int(self._segment_offsets[stop]))
        part = object.__new__(SplineBatch)
        part._alpha, part._tension, part._closed = self._alpha, self._tension, self._closed
        part._end = self._end
        part._end_tangents = None if self._end_tangents is None else self._end_tangents[first:stop]
        part._points = self._points[low:high]
        part._offsets = read_only(self._offsets[first : stop + 1] - low)
        part._segment_offsets = read_only(
            self._segment_offsets[first : stop + 1] - self._segment_offsets[first]
        )
        part._segment_tangents = self._segment_tangents[segments]
        part._coefficients = self._coefficients[segments]
        part._ends = self._ends[first:stop]
        return part

    @classmethod
    def concatenate(cls, batches: Sequence[SplineBatch]) -> SplineBatch:
        """One batch of the paths of ``batches``, in order; their options must agree."""
        if not batches or not all(isinstance(b, SplineBatch) for b in batches):
            raise TypeError("`batches` must be a non-empty sequence of SplineBatch")
        options = batches[0]._options()
        if any(b._options().keys() != options.keys() or any(
            k != "end_tangents" and b._options()[k] != options[k] for k in options
        ) for b in batches):  # fmt: skip
            raise ValueError("`batches` must share alpha, tension, closed and end")
        if options.get("end_tangents") is not None:
            options["end_tangents"] = np.concatenate([b._end_tangents for b in batches])
        points = RaggedPoints.concatenate([RaggedPoints(b._points, b._offsets) for b in batches])
        return cls(points.values, points.offsets, **options)

    def __reduce__(self) -> tuple[object, tuple[FloatArray, IntArray]]:
        # points, offsets and options: tangents and coefficients are recomputed, bit for bit
        return functools.partial(SplineBatch, **self._options()), (self._points, self._offsets)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SplineBatch):
            return NotImplemented
        mine, theirs = self._options(), other._options()
        tangents = mine.pop("end_tangents", None), theirs.pop("end_tangents", None)
        return (
            mine == theirs
            and np.array_equal(self._offsets, other._offsets)
            and np.array_equal(self._points, other._points)
            and (tangents[0] is None) == (tangents[1] is None)
            and (tangents[0] is None or np.array_equal(tangents[0], tangents[1]))
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"SplineBatch(n_paths={self.n_paths}, dim={self.dim}, "
            f"segments={int(self._segment_offsets[-1])}, alpha={self._alpha!r}, "
            f"closed={self._closed})"
        )
