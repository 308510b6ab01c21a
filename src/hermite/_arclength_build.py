"""Building arc-length tables: intervals from the build kernels, packed into one buffer.

The drivers behind :class:`hermite.ArcLengthTable`: chord or certified intervals per segment
(certified builds of many segments split over threads), the checks on the result, the packing
into the layout of :mod:`hermite._table_layout`, and the splice that re-measures only the
segments an edit changed.
"""

from __future__ import annotations

import itertools

import numpy as np

from hermite import _arclength_build_kernels as _kernels
from hermite import _table_layout as layout
from hermite import _threads
from hermite._validation import FloatArray

__all__ = ["build_certified", "build_segments", "check_rates", "max_error", "pack", "splice"]

_CHUNK_SEGMENTS = 4096  # below this a certified build is too quick to be worth threads

Intervals = tuple[FloatArray, FloatArray, FloatArray, "FloatArray | None"]


def check_rates(coefficients: FloatArray) -> None:
    """Refuse derivative coefficients whose squares would overflow or underflow float64."""
    rate = float(np.abs(coefficients[:, 1:]).max())
    if rate != 0.0 and not 1e-150 <= rate <= 1e150:
        raise ValueError(
            "`spline` is out of range for float64 arc lengths: its derivative "
            f"coefficients reach {rate:.3g}, outside [1e-150, 1e150]; rescale the curve"
        )


def max_error(stats: FloatArray) -> float:
    """A certified table's ``max_error`` from its per-segment build stats.

    Twice the worst inversion error seen at the check points (the peaks between them can be
    higher), plus the summed quadrature error estimates.
    """
    return float(2.0 * stats[:, 0].max(initial=0.0) + stats[:, 1].sum())


def build_certified(
    coefficients: FloatArray, tolerance: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Run the certified build kernel on chunks of segments in threads (:mod:`hermite._threads`).

    The kernel releases the GIL, so the chunks run in parallel; the pieces are then joined.
    """
    n_segments = coefficients.shape[0]
    workers = min(_threads.workers(), n_segments // _CHUNK_SEGMENTS)
    if workers <= 1:
        return _kernels.build_certified(coefficients, tolerance)
    bounds = np.linspace(0, n_segments, workers + 1).astype(int)
    pieces = list(
        _threads.pool().map(
            lambda lo_hi: _kernels.build_certified(coefficients[lo_hi[0] : lo_hi[1]], tolerance),
            itertools.pairwise(bounds),
        )
    )
    u_parts, s_parts = [np.zeros(1)], [np.zeros(1)]
    for start, (u_nodes, s_nodes, _, _) in zip(bounds[:-1], pieces, strict=True):
        u_parts.append(u_nodes[1:] + start)
        s_parts.append(s_nodes[1:] + s_parts[-1][-1])
    return (
        np.concatenate(u_parts),
        np.concatenate(s_parts),
        np.concatenate([piece[2] for piece in pieces]),
        np.concatenate([piece[3] for piece in pieces]),
    )


def build_segments(
    coefficients: FloatArray, samples: int | None, tolerance: float | None
) -> Intervals:
    """Intervals of these segments, from u = 0 and s = 0: nodes, inverse rows and stats.

    A chord table (``samples``) has no inverse rows and no stats. Each segment's intervals
    depend on that segment alone (for a certified table, its error budget is relative to its
    own rough length), so pieces built apart join up.
    """
    if samples is not None:
        u_nodes, s_nodes = _kernels.chord_nodes(coefficients, samples)
        return u_nodes, s_nodes, np.zeros((u_nodes.size - 1, 0)), None
    assert tolerance is not None
    return build_certified(coefficients, tolerance)


def pack(
    coefficients: FloatArray,
    u_parts: list[FloatArray],
    s_parts: list[FloatArray],
    inverse_parts: list[FloatArray],
    closed: bool,
    certified: bool,
) -> tuple[FloatArray, layout.TableViews]:
    """The table buffer of a curve's intervals, given in consecutive parts, and its views.

    The parts (one each for a new table, the pieces around an edit for an edited one) are
    written straight into the buffer, so a large table is never copied twice.
    """
    n_segments, _, dim = coefficients.shape
    length = next(float(part[-1]) for part in reversed(s_parts) if part.size)
    m = sum(part.shape[0] for part in inverse_parts)
    order = inverse_parts[0].shape[1]
    buffer, views = layout.allocate(n_segments, dim, m, order, length, closed, certified)
    views.coefficients[:] = coefficients
    np.concatenate(u_parts, out=views.u_nodes)
    np.concatenate(s_parts, out=views.s_nodes)
    np.concatenate(inverse_parts, out=views.inverse)
    _kernels.bucket_starts(views.s_nodes, float(buffer[layout.BUCKET_SCALE]), views.buckets)
    views.segment_first[:] = np.searchsorted(views.u_nodes[:-1], np.arange(n_segments + 1.0))
    return buffer, views


def splice(
    old: layout.TableViews,
    old_stats: FloatArray | None,
    coefficients: FloatArray,
    first: int,
    stop: int,
    samples: int | None,
    tolerance: float | None,
) -> tuple[list[FloatArray], list[FloatArray], list[FloatArray], FloatArray | None]:
    """The parts of an edited curve's intervals: old ones around the new segments' own.

    ``coefficients`` are the edited curve's; it has the old table's segments before ``first``
    and, shifted, after the old ``stop``. Only the segments in between are measured; the
    distances after them are shifted instead of summed again.
    """
    shift = coefficients.shape[0] - old.coefficients.shape[0]
    fresh = np.ascontiguousarray(coefficients[first : stop + shift])
    check_rates(coefficients if fresh.size == 0 else fresh)
    u_new, s_new, inverse_new, stats_new = build_segments(fresh, samples, tolerance)
    head, tail = int(old.segment_first[first]), int(old.segment_first[stop])
    start = old.s_nodes[head]
    end = start + s_new[-1]
    u_parts = [old.u_nodes[: head + 1], first + u_new[1:], old.u_nodes[tail + 1 :] + shift]
    s_parts = [
        old.s_nodes[: head + 1],
        start + s_new[1:],
        old.s_nodes[tail + 1 :] + (end - old.s_nodes[tail]),
    ]
    inverse_parts = [old.inverse[:head], inverse_new, old.inverse[tail:]]
    stats = None
    if old_stats is not None:
        assert stats_new is not None
        stats = np.concatenate([old_stats[:first], stats_new, old_stats[stop:]])
    return u_parts, s_parts, inverse_parts, stats
