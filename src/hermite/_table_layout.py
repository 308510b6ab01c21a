"""The one layout of an arc-length table's buffer, shared by its kernels, references and API.

Everything a query needs lives in one float64 buffer, so a query from Python passes one array to
a jitted function (passing one costs far less than passing seven). The buffer is a header of
:data:`HEADER` slots, then six sections in this order:

==================  ==========================  ===============================================
section             shape                       contents
==================  ==========================  ===============================================
``coefficients``    ``(n_segments, 4, dim)``    the spline's power-basis coefficients
``u_nodes``         ``(m + 1,)``                parameter at the interval boundaries
``s_nodes``         ``(m + 1,)``                distance at the interval boundaries
``inverse``         ``(m, order)``              per-interval Chebyshev series of the inverse
                                                (``order`` 0: linear, a chord table)
``buckets``         ``(n_buckets + 1,)``        first interval that can hold distances in
                                                ``[b, b + 1) / bucket_scale``
``segment_first``   ``(n_segments + 1,)``       first interval of each segment, then ``m``
==================  ==========================  ===============================================

The header holds the fields named below (counts and scalars at the positions ``N_SEGMENTS`` to
``CERTIFIED``, the sections' offsets at ``OFFSETS``); counts are stored as exact float64 integers.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from hermite._validation import FloatArray

__all__ = [
    "BUCKET_SCALE",
    "CERTIFIED",
    "CLOSED",
    "DIM",
    "HEADER",
    "LENGTH",
    "N_BUCKETS",
    "N_INTERVALS",
    "N_SEGMENTS",
    "OFFSETS",
    "ORDER",
    "TableViews",
    "allocate",
    "pack",
    "unpack",
]

# Header fields, by position.
N_SEGMENTS, DIM, N_INTERVALS, ORDER, N_BUCKETS, BUCKET_SCALE, LENGTH, CLOSED, CERTIFIED = range(9)
OFFSETS = 9  # six slots: where each section starts, in the order of TableViews
HEADER = 16


class TableViews(NamedTuple):
    """Views of a table buffer's sections (writable while the buffer is)."""

    coefficients: FloatArray
    u_nodes: FloatArray
    s_nodes: FloatArray
    inverse: FloatArray
    buckets: FloatArray
    segment_first: FloatArray


def _sizes(n_segments: int, dim: int, m: int, order: int, n_buckets: int) -> list[int]:
    return [n_segments * 4 * dim, m + 1, m + 1, m * order, n_buckets + 1, n_segments + 1]


def _views(buffer: FloatArray, offsets: list[int], n_segments: int, dim: int, m: int,
           order: int, n_buckets: int) -> TableViews:  # fmt: skip
    sizes = _sizes(n_segments, dim, m, order, n_buckets)
    flat = [buffer[o : o + size] for o, size in zip(offsets, sizes, strict=True)]
    return TableViews(
        flat[0].reshape(n_segments, 4, dim),
        flat[1],
        flat[2],
        flat[3].reshape(m, order),
        flat[4],
        flat[5],
    )


def allocate(
    n_segments: int, dim: int, m: int, order: int, length: float, closed: bool, certified: bool
) -> tuple[FloatArray, TableViews]:
    """An unfilled table buffer with its header written, and views of its sections.

    Filling the views in place spares a copy of a large table. There are ``m`` buckets, so the
    bucket scale in the header is ``m / length`` (0 for a curve of length 0).
    """
    n_buckets = m
    scale = n_buckets / length if length > 0.0 else 0.0
    sizes = _sizes(n_segments, dim, m, order, n_buckets)
    offsets = [int(x) for x in HEADER + np.concatenate([[0], np.cumsum(sizes)])]
    buffer = np.empty(offsets[-1])
    buffer[:HEADER] = 0.0
    fields = [n_segments, dim, m, order, n_buckets, scale, length, closed, certified]
    buffer[N_SEGMENTS : CERTIFIED + 1] = fields
    buffer[OFFSETS : OFFSETS + len(sizes)] = offsets[:-1]
    assert all(a <= b for a, b in itertools.pairwise(offsets))
    return buffer, _views(buffer, offsets[:-1], n_segments, dim, m, order, n_buckets)


def unpack(buffer: FloatArray) -> TableViews:
    """Views of the sections of a table buffer."""
    n_segments, dim, m, order, n_buckets = (
        int(buffer[field]) for field in (N_SEGMENTS, DIM, N_INTERVALS, ORDER, N_BUCKETS)
    )
    offsets = [int(x) for x in buffer[OFFSETS : OFFSETS + 6]]
    return _views(buffer, offsets, n_segments, dim, m, order, n_buckets)


def pack(
    coefficients: FloatArray,
    u_nodes: FloatArray,
    s_nodes: FloatArray,
    inverse: FloatArray,
    segment_first: FloatArray,
    closed: bool,
    certified: bool,
    bucket_starts: Callable[[FloatArray, float, FloatArray], None],
) -> FloatArray:
    """A table buffer holding these sections, its buckets filled by ``bucket_starts``.

    ``bucket_starts(s_nodes, bucket_scale, out)`` is the kernel or its reference, so tests can
    build the same table both ways.
    """
    n_segments, _, dim = coefficients.shape
    m, order = inverse.shape
    buffer, views = allocate(n_segments, dim, m, order, float(s_nodes[-1]), closed, certified)
    views.coefficients[:] = coefficients
    views.u_nodes[:] = u_nodes
    views.s_nodes[:] = s_nodes
    views.inverse[:] = inverse
    views.segment_first[:] = segment_first
    bucket_starts(views.s_nodes, float(buffer[BUCKET_SCALE]), views.buckets)
    return buffer
