"""Unit tangents and frames where the speed vanishes: zero tangents at the start, end and inside.

Where P'(t0) = 0 the unit tangent P'/|P'| has one-sided limits only. With P'' the first
derivative that does not vanish, P'(t0 + h) is about P''(t0) h, so the limit is +P''/|P''|
leaving the point (h > 0) and -P''/|P''| arriving at it (h < 0). The references here are those
limits from the spline's own second derivatives (``spline(u, nu=2)``), independent of the
arc-length kernels.

Tolerances. At the point the tangent is the limit up to rounding: 1e-9 rad. A distance ``e`` of
the arc length away from such a point the direction has turned by about
``sqrt(e * L / |P''|) * |P'''| / |P''|`` (the parameter runs like the square root of the
distance), which is below 1e-4 rad at ``e = 1e-9`` on these curves: the bound 1e-3 rad leaves
a factor of ten, and today's 180-degree flip (3.1 rad) or the rounding-zero jump (1.6 rad)
break it at once.
"""

from __future__ import annotations

import numpy as np
import pytest

from hermite import ArcLengthTable, FrameTable, HermiteSpline, catmull_rom
from hermite import _arclength_kernels as kernels
from hermite import _arclength_reference as reference

AT_POINT = 1e-9  # rad, at the zero-speed point itself
NEARBY = 1e-3  # rad, 1e-9 of the length away
OFFSET = 1e-9  # of the length


def angle(a, b):
    """Angle between two vectors (2D or 3D), stable at 0 and at pi."""
    a3, b3 = (np.pad(v, (0, 3 - v.size)) for v in (np.asarray(a), np.asarray(b)))
    return float(np.arctan2(np.linalg.norm(np.cross(a3, b3)), np.dot(a3, b3)))


def unit(v):
    return v / np.linalg.norm(v)


def hermite_end(points, zero):
    """Catmull-Rom-like tangents with the ones at ``zero`` (indices) exactly zero."""
    points = np.asarray(points, dtype=float)
    tangents = np.gradient(points, axis=0)
    tangents[list(zero)] = 0.0
    return HermiteSpline(points, tangents)


CURVES = {
    # the curve: the end tangent is exactly zero
    "end-3d": lambda: HermiteSpline(
        [[0, 0, 0], [1, 0, 0], [2, 1, 0]], [[1, 0, 0], [1, 0, 0], [0, 0, 0]]
    ),
    # clamped Catmull-Rom with zero end tangents: P'(end) is about -4e-16 from rounding
    "clamped-3d": lambda: catmull_rom(
        [[0, 0, 0], [1, 0.5, 0], [2, 2, 1], [3, 1, 0.5], [4, 3, 0.2]],
        end="clamped",
        end_tangents=(np.zeros(3), np.zeros(3)),
    ),
    "clamped-2d": lambda: catmull_rom(
        [[0, 0], [3, 1], [4, 5], [1, 6], [-2, 4]],
        end="clamped",
        end_tangents=(np.zeros(2), np.zeros(2)),
    ),
    "inside-3d": lambda: hermite_end(
        [[0, 0, 0], [1, 1, 0.5], [2, 0, 1], [3.5, 1, 0], [4, 3, 2]], zero=[2]
    ),
    "start-inside-end-2d": lambda: hermite_end(
        [[0, 0], [2, 1], [3, 3], [1, 4], [0, 2.5], [-1, 5]], zero=[0, 2, 5]
    ),
    "everywhere-3d": lambda: hermite_end(
        [[0, 0, 0], [1, 0.3, 0.1], [1.8, 1.2, 0.5], [1.5, 2.5, 1.5]], zero=[0, 1, 2, 3]
    ),
    # far from the origin: rounding scales with the coordinates
    "clamped-far-3d": lambda: catmull_rom(
        np.array([[0, 0, 0], [1, 0.5, 0], [2, 2, 1], [3, 1, 0.5]]) + 1e4,
        end="clamped",
        end_tangents=(np.zeros(3), np.zeros(3)),
    ),
    "closed-3d": lambda: HermiteSpline(
        [[0, 0, 0], [2, 0, 0.5], [2, 2, 1], [0, 2, 0.5]],
        [[0, 0, 0], [0, 1, 0.2], [-1, 0, 0], [0, 0, 0]],
        closed=True,
    ),
}


def zero_knots(spline):
    """Indices of the knots whose tangent (outgoing or incoming) is exactly zero."""
    out, incoming = spline.segment_tangents[:, 0], spline.segment_tangents[:, 1]
    n = spline.n_segments
    knots = {i for i in range(n) if not np.any(out[i])}
    knots |= {(i + 1) % n if spline.closed else i + 1 for i in range(n) if not np.any(incoming[i])}
    return sorted(knots)


def limits(spline, knot):
    """(arriving, leaving) unit-tangent limits at a zero-speed knot; None where there is none."""
    n = spline.n_segments
    leaving = arriving = None
    if spline.closed or knot < n:
        leaving = unit(spline(float(knot % n), nu=2))
    if spline.closed or knot > 0:
        before = knot - 1 if knot > 0 else n - 1  # the segment arriving at the knot
        coefficients = spline.coefficients[before]
        arriving = -unit(6 * coefficients[3] + 2 * coefficients[2])  # P'' at its t = 1
    return arriving, leaving


@pytest.fixture(scope="module", params=sorted(CURVES))
def case(request):
    spline = CURVES[request.param]()
    table = ArcLengthTable(spline)
    return request.param, spline, table


def test_every_curve_has_zero_speed_knots(case):
    _, spline, _ = case
    assert zero_knots(spline)


def test_unit_tangent_is_the_one_sided_limit_at_and_near_every_zero_speed_knot(case):
    name, spline, table = case
    length = table.length
    for knot in zero_knots(spline):
        arriving, leaving = limits(spline, knot)
        at = float(table.distance_at(float(knot))) if knot < spline.n_segments else length
        # the point belongs to the segment leaving it; the end of an open curve to the last
        owner = leaving if leaving is not None and at < length else arriving
        for query in (at, np.array([at])):  # the scalar path and the array path
            got = np.asarray(table.sample_by_distance(query, nu=1)).reshape(-1)
            assert angle(got, owner) <= AT_POINT, (name, knot, got, owner)
        if arriving is not None:
            before = (at if at > 0.0 else length) - OFFSET * length
            got = table.sample_by_distance(before, nu=1)
            assert angle(got, arriving) <= NEARBY, (name, knot, "arriving")
        if leaving is not None:
            got = table.sample_by_distance(at + OFFSET * length, nu=1)
            assert angle(got, leaving) <= NEARBY, (name, knot, "leaving")


def test_curvature_is_zero_where_the_speed_is_zero_to_rounding(case):
    name, spline, table = case
    # exactly zero at a segment's start (P' = c1 = 0); at the end of an open curve P'(1) is a
    # rounded sum of coefficients, and zero to rounding must count as zero there too
    for knot in zero_knots(spline):
        at = float(table.distance_at(float(knot))) if knot < spline.n_segments else table.length
        assert np.all(table.sample_by_distance(at, nu=2) == 0.0), (name, knot)


def test_kernel_and_reference_agree_at_zero_speed_points(case):
    _, spline, table = case
    length = table.length
    marks = [float(table.distance_at(float(k))) for k in zero_knots(spline)]
    d = np.unique(np.clip(np.concatenate([marks, np.add(marks, OFFSET * length),
                                          np.subtract(marks, OFFSET * length), [length]]),
                          0.0, length))  # fmt: skip
    for nu in (1, 2):
        fast, slow = np.empty((d.size, spline.dim)), np.empty((d.size, spline.dim))
        assert kernels.sample(table._buffer, d, nu, True, fast) == -1
        assert reference.sample(table._buffer, d, nu, True, slow) == -1
        scale = 1.0 if nu == 1 else max(1.0, float(np.abs(slow).max()))
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12 * scale)


def rotation_angle(q, r):
    """Angle of the rotation between unit quaternions ``q`` and ``r``."""
    return 2.0 * float(np.arccos(min(1.0, abs(float(np.dot(q, r))))))


@pytest.mark.parametrize("mode", ["rotation_minimizing", "up_vector", "frenet"])
def test_frames_are_continuous_into_every_zero_speed_knot(case, mode):
    name, spline, table = case
    if spline.dim != 3:
        pytest.skip("frames are for 3D curves")
    frames = FrameTable(table, mode=mode)
    length = table.length
    for knot in zero_knots(spline):
        arriving, leaving = limits(spline, knot)
        at = float(table.distance_at(float(knot))) if knot < spline.n_segments else length
        here = frames.orientation_by_distance(at)
        tangent = frames.frames_by_distance(at)[0]
        owner = leaving if leaving is not None and at < length else arriving
        assert angle(tangent, owner) <= AT_POINT, (name, mode, knot)
        # the side the point belongs to: the frame there is the limit of the frames nearby
        side = OFFSET * length if owner is leaving else -OFFSET * length
        near = frames.orientation_by_distance(at + side)
        assert rotation_angle(here, near) <= NEARBY, (name, mode, knot)
        if mode == "rotation_minimizing" and arriving is not None and leaving is not None:
            # a corner: the frame turns by the tangent's turn there (rotation-minimally), not
            # by a flip
            before = frames.orientation_by_distance(at - OFFSET * length)
            turn = angle(arriving, leaving)
            assert rotation_angle(before, here) <= turn + 2 * NEARBY, (name, mode, knot)
