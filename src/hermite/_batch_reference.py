"""Plain NumPy reference for the batch kernels, with the same signatures.

It mirrors :mod:`hermite._batch_kernels` one path at a time, on the one-path references of
:mod:`hermite._arclength_reference` and :mod:`hermite._spline_reference` and the one-path
packing of :mod:`hermite._table_layout`; only the tests import it. The grouping is a stable
argsort instead of a counting sort.
"""

from __future__ import annotations

import itertools

import numpy as np

from hermite import _arclength_reference as one_path
from hermite import _table_layout as layout
from hermite._spline_reference import spline_evaluate
from hermite._validation import FloatArray, IntArray

__all__ = ["build_tables", "evaluate", "group_by_path", "param_grouped", "sample_grouped",
           "sample_sorted"]  # fmt: skip


def build_tables(
    coefficients: FloatArray, segment_offsets: IntArray, samples: int, tolerance: float,
    closed: bool,
) -> tuple[FloatArray, IntArray, FloatArray]:  # fmt: skip
    """Every path's table buffer end to end, their starts, and per-segment build stats."""
    buffers, stats = [], np.zeros((coefficients.shape[0], 3))
    for first, stop in itertools.pairwise(segment_offsets):
        part = coefficients[first:stop]
        if samples > 0:
            u_nodes, s_nodes = one_path.chord_nodes(part, samples)
            inverse = np.zeros((u_nodes.size - 1, 0))
        else:
            u_nodes, s_nodes, inverse, stats[first:stop] = one_path.build_certified(part, tolerance)
        segment_first = np.searchsorted(u_nodes[:-1], np.arange(stop - first + 1.0))
        buffers.append(layout.pack(part, u_nodes, s_nodes, inverse, segment_first.astype(float),
                                   closed, samples <= 0, one_path.bucket_starts))  # fmt: skip
    starts = np.concatenate([[0], np.cumsum([b.size for b in buffers])]).astype(np.int64)
    return np.concatenate(buffers), starts, stats


def group_by_path(path_index: IntArray, n_paths: int) -> tuple[IntArray, IntArray]:
    """Query positions grouped by path, stable, and where each path's group starts."""
    order = np.argsort(path_index, kind="stable").astype(np.int64)
    counts = np.bincount(path_index, minlength=n_paths)
    return order, np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)


def _tables(buffer: FloatArray, starts: IntArray, query_offsets: IntArray):  # type: ignore[no-untyped-def]
    for p in range(starts.size - 1):
        first, stop = int(query_offsets[p]), int(query_offsets[p + 1])
        if first < stop:
            yield buffer[starts[p] : starts[p + 1]], first, stop


def sample_grouped(buffer: FloatArray, starts: IntArray, query_offsets: IntArray, d: FloatArray,
                   nu: int, clamp: bool, out: FloatArray) -> int:  # fmt: skip
    """Each path's distances answered on its own table; the first bad index, or -1."""
    for table, first, stop in _tables(buffer, starts, query_offsets):
        bad = one_path.sample(table, d[first:stop], nu, clamp, out[first:stop])
        if bad >= 0:
            return int(first + bad)
    return -1


def param_grouped(buffer: FloatArray, starts: IntArray, query_offsets: IntArray, d: FloatArray,
                  clamp: bool, out: FloatArray) -> int:  # fmt: skip
    """Each path's distances' parameters on its own table; the first bad index, or -1."""
    for table, first, stop in _tables(buffer, starts, query_offsets):
        bad = one_path.param_at(table, d[first:stop], clamp, out[first:stop])
        if bad >= 0:
            return int(first + bad)
    return -1


def sample_sorted(buffer: FloatArray, starts: IntArray, query_offsets: IntArray, d: FloatArray,
                  nu: int, out: FloatArray) -> None:  # fmt: skip
    """:func:`sample_grouped` for distances already inside each path (the order is not used)."""
    sample_grouped(buffer, starts, query_offsets, d, nu, True, out)


def evaluate(coefficients: FloatArray, ends: FloatArray, segment_offsets: IntArray,
             path_index: IntArray, u: FloatArray, nu: int, closed: bool) -> FloatArray:  # fmt: skip
    """Each query's path evaluated at its parameter, path by path."""
    result = np.empty((u.size, coefficients.shape[2]))
    for p in np.unique(path_index):
        mine = path_index == p
        part = coefficients[segment_offsets[p] : segment_offsets[p + 1]]
        result[mine] = spline_evaluate(part, ends[p], u[mine], nu, closed)
    return result
