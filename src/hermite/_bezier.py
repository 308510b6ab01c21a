"""Cubic Bezier segments as Hermite data: the checks and the conversion behind ``from_bezier``."""

from __future__ import annotations

import numpy as np

from hermite._validation import FloatArray

__all__ = ["hermite_from_bezier"]


def hermite_from_bezier(control: FloatArray, closed: bool) -> tuple[FloatArray, FloatArray]:
    """Knots ``(n, dim)`` and per-segment tangents ``(n_segments, 2, dim)`` of Bezier segments.

    ``control`` (n_segments, 4, dim) holds ``[P0, handle_out, handle_in, P1]`` per segment;
    consecutive segments must share their end points to 1e-12 of the extent (and, when
    ``closed``, the last must end where the first begins). The tangents are
    ``3 (handle_out - P0)`` and ``3 (P1 - handle_in)``.
    """
    if control.ndim != 3 or control.shape[1] != 4 or min(control.shape[0], control.shape[2]) < 1:
        raise ValueError(
            "`control_points` must have shape (n_segments, 4, dim) with n_segments >= 1 "
            f"and dim >= 1, got shape {control.shape}"
        )
    starts, ends = control[:, 0], control[:, 3]
    following = np.roll(starts, -1, axis=0) if closed else starts[1:]
    preceding = ends if closed else ends[:-1]
    extent = float(np.max(np.abs(control))) or 1.0
    with np.errstate(over="ignore", invalid="ignore"):  # huge values: checked below
        gap = np.abs(following - preceding).max(initial=0.0)
        handles = np.stack([3.0 * (control[:, 1] - starts), 3.0 * (ends - control[:, 2])], 1)
    if not np.isfinite(handles).all():
        raise ValueError(
            f"`control_points` are too large: the tangents overflow float64 "
            f"(largest magnitude {extent:.3g})"
        )
    if gap > 1e-12 * extent:
        raise ValueError(
            "`control_points` segments must join: a segment's last point must equal the "
            f"next segment's first point{' (and the last the first)' if closed else ''}, "
            f"largest gap {gap:.3g}"
        )
    points = starts if closed else np.concatenate([starts, ends[-1:]])
    if closed and points.shape[0] < 2:
        raise ValueError("`control_points` of a closed spline need at least 2 segments")
    return points, handles
