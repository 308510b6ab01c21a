"""Layer 5: orientation by distance in one call, with the frame tables kept per arc-length table.

:func:`frame_table` builds a :class:`hermite.FrameTable` once per table and option set and keeps
it with the table (through :meth:`hermite.ArcLengthTable.derived`); :func:`orientation_by_distance`
and :func:`transform_by_distance` are the per-frame calls of game code on top of it. The
arc-length table itself knows nothing of frames.
"""

from __future__ import annotations

import functools
import inspect
from typing import Any

import numpy as np
import numpy.typing as npt

from hermite._validation import FloatArray
from hermite.arclength import ArcLengthTable
from hermite.frames import FrameTable

__all__ = ["frame_table", "orientation_by_distance", "transform_by_distance"]


def frame_table(table: ArcLengthTable, **options: Any) -> FrameTable:
    """The :class:`FrameTable` of ``table`` with ``options``, built once and kept with the table.

    Options as for :class:`FrameTable`; defaults are filled in, so ``frame_table(table)`` and
    ``frame_table(table, up=(0, 0, 1))`` share one frame table. Options with array values
    (``roll``) are not cached. The table keeps at most :data:`hermite._cache.MAX_DERIVED` (8)
    frame tables, the least recently used dropped first, and threads asking at once share one
    build. A kept frame table's ``table`` is an equal twin of ``table``
    (``frame_table(table).table == table``) that shares its buffer, so nothing forms a
    reference cycle.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]))
    >>> frame_table(table) is frame_table(table, mode="rotation_minimizing")
    True
    """
    if not isinstance(table, ArcLengthTable):
        raise TypeError(f"`table` must be an ArcLengthTable, got {type(table).__name__}")
    try:  # defaults filled in, so frame_table(t) and frame_table(t, up=(0, 0, 1)) share one
        bound = _frame_table_signature().bind(table, **options)
        bound.apply_defaults()
        key: tuple[object, ...] | None = (
            "FrameTable",
            *sorted((k, _hashable(v)) for k, v in bound.arguments.items() if k != "table"),
        )
        hash(key)
    except TypeError:  # an unknown option (FrameTable names it) or an unhashable value
        key = None
    if key is None:
        return FrameTable(table, **options)
    return table.derived(key, lambda twin: FrameTable(twin, **options))


def orientation_by_distance(table: ArcLengthTable, d: npt.ArrayLike, **options: Any) -> FloatArray:
    """Scalar-first quaternions ``(..., 4)`` of the path's frames at distances ``d``.

    One call for game code: ``frame_table(table, **options).orientation_by_distance(d)``.

    Parameters
    ----------
    table : ArcLengthTable
        The path, a 3D curve.
    d : array_like, shape (...)
        Distances along the curve.
    **options
        As for :class:`FrameTable` (``mode``, default ``"rotation_minimizing"``; ``up``,
        ``forward_axis``, ``up_axis``, ``roll``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions ``(w, x, y, z)`` taking the body's axes onto the frames.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> line = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [0.0, 5.0, 0.0]]))
    >>> orientation_by_distance(line, 2.0).round(12)  # +X forward turned onto +Y
    array([0.70710678, 0.        , 0.        , 0.70710678])
    """
    return frame_table(table, **options).orientation_by_distance(d)


def transform_by_distance(
    table: ArcLengthTable, d: npt.ArrayLike, **options: Any
) -> tuple[FloatArray, FloatArray]:
    """Positions ``(..., 3)`` and scalar-first quaternions ``(..., 4)`` at distances ``d``.

    The per-frame transform of an object moving along the path; ``options`` as for
    :func:`orientation_by_distance`.
    """
    return frame_table(table, **options).transform_by_distance(d)


@functools.cache
def _frame_table_signature() -> inspect.Signature:
    return inspect.signature(FrameTable)


def _hashable(value: object) -> object:
    """Tuples for small array-likes (axes, up vectors), so frame options can key a cache."""
    if isinstance(value, list | tuple | np.ndarray):
        try:
            array = np.asarray(value)
        except (TypeError, ValueError):  # ragged: left unhashable, so not cached
            return [value]
        if array.dtype.kind in "biuf" and array.ndim == 1:
            return tuple(float(x) for x in array)
    return value
