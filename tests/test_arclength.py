"""Layer 3: arc-length tables against quadrature ground truth (tests/arclength_truth.py)."""

from __future__ import annotations

import gc
import math
import weakref
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import hermite
import hermite._arclength_queries
import hermite.arclength
import twins
from arclength_truth import EPS, Truth, speed_minima
from hermite import ArcLengthTable, HermiteSpline, catmull_rom, frame_table
from hermite._quadrature import INVERSE_ORDER
from strategies import cached_tables, separated_points

TOLERANCES = (1e-6, 1e-10, 1e-12)
alphas = st.sampled_from([0.0, 0.5])
plane_or_space = st.sampled_from([2, 3])


@st.composite
def curves(draw, closed=None, alpha=None):
    """A Catmull-Rom spline through 3-8 well separated random points in 2-D or 3-D."""
    closed = draw(st.booleans()) if closed is None else closed
    alpha = draw(alphas) if alpha is None else alpha
    points = draw(separated_points(min_points=3, closed=closed, dims=plane_or_space))
    return catmull_rom(points, alpha=alpha, closed=closed)


def scale_of(spline):
    """Magnitude of the curve's coordinates and tangents, for relative position tolerances."""
    return max(float(np.abs(spline.points).max()), float(np.abs(spline.segment_tangents).max()))


def loop_error(error, length, closed):
    """``error`` as a distance on the loop (distances L and 0 are the same point when closed)."""
    error = np.asarray(error, dtype=float)
    if closed and length > 0.0:
        return error - length * np.round(error / length)
    return error


def knot_distances(truth):
    return truth.starts if not truth.closed else truth.starts[:-1]


def inversion_errors(table, truth, d):
    """``s(param_at(d)) - d`` with ``s`` the quadrature arc length (as a loop distance)."""
    s = truth.s_many(table.param_at(d))
    return loop_error(s - d, truth.length, truth.closed)


def min_speed(truth):
    """Exact minimum of |P'| over the curve: at segment ends or at interior minima of |P'|^2."""
    return min(
        truth.speed(i, t) for i in range(truth.n_segments) for t in [0.0, 1.0, *truth.minima[i]]
    )


# Hand-made curves with sharp turns where the speed nearly (or exactly) vanishes.
def _exact_cusp():
    # P'(t) = (2 (t - 1/2), 3 (t - 1/2)^2): P(t) - P(0) = (t^2 - t, (t - 1/2)^3 + 1/8).
    return HermiteSpline([[0.0, 0.0], [0.0, 0.25]], [[-1.0, 0.75], [1.0, 0.75]])


SHARP = {
    "tiny-middle-chord": lambda: catmull_rom(
        [[0.0, 0.0], [2.0, 0.0], [2.0, 1e-4], [0.0, 1e-4]], alpha=0.0
    ),
    "tiny-middle-chord-3d": lambda: catmull_rom(
        [[0.0, 0.0, 0.0], [2.0, 0.0, 1.0], [2.0, 1e-5, 1.0], [0.0, 1e-5, 2.0]], alpha=0.0
    ),
    "tension-0.999": lambda: catmull_rom(
        [[0.0, 0.0], [1.0, 2.0], [3.0, -1.0], [4.0, 1.0]], alpha=0.5, tension=0.999
    ),
    "tension-0.9999-closed": lambda: catmull_rom(
        [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], alpha=0.0, tension=0.9999, closed=True
    ),
    "zigzag": lambda: catmull_rom(
        [[0.0, 0.0], [1.0, 0.0], [0.0, 0.01], [1.0, 0.02], [0.0, 0.03]], alpha=0.0
    ),
    "exact-cusp": _exact_cusp,
}


# -- the ground truth itself ---------------------------------------------------------------


def _mp_segment(truth, i, upper):
    a, b, c = (list(map(mpmath.mpf, v)) for v in (truth.a[i], truth.b[i], truth.c[i]))

    def speed(t):
        return mpmath.sqrt(sum((a[j] + (b[j] + c[j] * t) * t) ** 2 for j in range(len(a))))

    inside = [mpmath.mpf(t) for t in truth.minima[i] if 0.0 < t < upper]
    return mpmath.quad(speed, [0, *inside, mpmath.mpf(upper)])


@pytest.mark.parametrize("name", ["tiny-middle-chord", "tension-0.999", "exact-cusp", "zigzag"])
def test_quad_truth_matches_mpmath(name):
    spline = SHARP[name]()
    truth = Truth(spline)
    mpmath.mp.dps = 30
    try:
        for i in range(spline.n_segments):
            for upper in (0.3, 1.0):
                exact = _mp_segment(truth, i, upper)
                got = (
                    truth.segment_lengths[i]
                    if upper == 1.0
                    else truth.s(i + upper) - truth.starts[i]
                )
                assert abs(got - float(exact)) <= 1e-13 * max(float(exact), 1e-300) + 1e-15 * (
                    truth.length
                )
    finally:
        mpmath.mp.dps = 15


def test_truth_break_points_find_the_cusp():
    truth = Truth(_exact_cusp())
    assert truth.minima[0] == pytest.approx([0.5], abs=1e-12)
    # |P'|^2 = 4 (t - 1/2)^2 + 9 (t - 1/2)^4 has its only critical point at 1/2.
    a, b, c = truth.a[0], truth.b[0], truth.c[0]
    assert speed_minima(a, b, c) == pytest.approx([0.5], abs=1e-12)


# -- 1. lengths ------------------------------------------------------------------------------


@given(curves(), st.sampled_from([None, 1e-12]))
def test_certified_lengths_match_quadrature(spline, tolerance):
    truth = Truth(spline)
    table = ArcLengthTable(spline, tolerance=tolerance)
    tol = hermite.arclength.DEFAULT_TOLERANCE if tolerance is None else tolerance
    assert table.tolerance == tol
    assert table.samples_per_segment is None
    allowed = tol * truth.length + truth.uncertainty
    assert abs(table.length - truth.length) <= allowed
    assert table.segment_lengths.shape == (spline.n_segments,)
    np.testing.assert_allclose(table.segment_lengths, truth.segment_lengths, rtol=0, atol=allowed)
    assert table.max_error <= tol * table.length


@given(curves(), st.sampled_from([2, 8, 64]))
def test_chord_lengths_underestimate_within_max_error(spline, samples):
    truth = Truth(spline)
    table = ArcLengthTable(spline, samples_per_segment=samples)
    assert table.samples_per_segment == samples
    assert table.tolerance is None
    # Chords never exceed the arcs they span (up to rounding of the sums and of the truth).
    assert table.length <= truth.length + truth.uncertainty
    assert np.all(table.segment_lengths <= truth.segment_lengths + truth.uncertainty)
    assert truth.length - table.length <= table.max_error + truth.uncertainty


@pytest.mark.parametrize("name", sorted(SHARP))
@pytest.mark.parametrize("tolerance", TOLERANCES)
def test_sharp_curves_certified_against_quadrature(name, tolerance):
    spline = SHARP[name]()
    truth = Truth(spline)
    table = ArcLengthTable(spline, tolerance=tolerance)
    allowed = tolerance * truth.length + truth.uncertainty
    assert abs(table.length - truth.length) <= allowed
    np.testing.assert_allclose(table.segment_lengths, truth.segment_lengths, rtol=0, atol=allowed)
    rng = np.random.default_rng(7)
    d = np.concatenate([knot_distances(truth), rng.uniform(0, table.length, 150), [table.length]])
    errors = np.abs(inversion_errors(table, truth, d))
    assert errors.max() <= allowed
    # the inverse pair and the points, where the speed nearly vanishes
    grid = np.linspace(0.0, table.length, 2001)
    params = table.param_at(grid[:-1] if spline.closed else grid)
    assert np.all(np.diff(params) >= 0.0)
    back = table.distance_at(table.param_at(grid))
    assert np.abs(loop_error(back - grid, table.length, spline.closed)).max() <= (
        tolerance * table.length
    )
    np.testing.assert_allclose(
        table.sample_by_distance(d),
        spline(table.param_at(d)),
        rtol=0,
        atol=1e-12 * scale_of(spline),
    )


@pytest.mark.parametrize("name", sorted(SHARP))
@pytest.mark.parametrize("samples", [2, 8, 64])
def test_sharp_curves_chord_tables(name, samples):
    spline = SHARP[name]()
    truth = Truth(spline)
    table = ArcLengthTable(spline, samples_per_segment=samples)
    assert table.length <= truth.length + truth.uncertainty
    rng = np.random.default_rng(8)
    d = np.concatenate([[0.0, table.length], rng.uniform(0, table.length, 60)])
    errors = np.abs(inversion_errors(table, truth, d))
    assert errors.max() <= table.max_error + truth.uncertainty


# -- 2. the certified guarantee ----------------------------------------------------------------


def _query_distances(table, truth, rng, count=20):
    knots = table.distance_at(np.arange(truth.n_segments + 1.0))
    return np.concatenate([[0.0, table.length], knots, rng.uniform(0.0, table.length, count)])


@given(curves(), st.integers(0, 2**32 - 1))
def test_certified_inverse_within_tolerance(spline, seed):
    truth = Truth(spline)
    rng = np.random.default_rng(seed)
    for tolerance in TOLERANCES:
        table = ArcLengthTable(spline, tolerance=tolerance)
        d = _query_distances(table, truth, rng)
        errors = np.abs(inversion_errors(table, truth, d))
        assert errors.max() <= tolerance * truth.length + truth.uncertainty


@given(curves(), st.integers(0, 2**32 - 1))
def test_certified_inverse_within_max_error(spline, seed):
    truth = Truth(spline)
    rng = np.random.default_rng(seed)
    for tolerance in TOLERANCES:
        table = ArcLengthTable(spline, tolerance=tolerance)
        d = _query_distances(table, truth, rng)
        errors = np.abs(inversion_errors(table, truth, d))
        assert errors.max() <= table.max_error + truth.uncertainty


def test_certified_max_error_bounds_a_known_curve():
    # A uniform Catmull-Rom curve through fixed points; the error is probed on a fine grid of
    # distances (max_error is documented as a bound for every d, not only at check nodes).
    points = [[-4.0, 3.0], [1.5, -2.5], [4.0, 4.0], [-3.0, 1.0], [2.0, -4.0], [-1.0, -1.0]]
    spline = catmull_rom(points, alpha=0.0)
    truth = Truth(spline)
    for tolerance in TOLERANCES:
        table = ArcLengthTable(spline, tolerance=tolerance)
        d = np.linspace(0.0, table.length, 601)
        errors = np.abs(inversion_errors(table, truth, d))
        assert errors.max() <= tolerance * truth.length + truth.uncertainty
        assert errors.max() <= table.max_error + truth.uncertainty, (tolerance, errors.max())


# -- 3. chord tables -------------------------------------------------------------------------


@given(curves(), st.sampled_from([2, 8, 64]), st.integers(0, 2**32 - 1))
def test_chord_inverse_within_max_error(spline, samples, seed):
    truth = Truth(spline)
    table = ArcLengthTable(spline, samples_per_segment=samples)
    d = _query_distances(table, truth, np.random.default_rng(seed))
    errors = np.abs(inversion_errors(table, truth, d))
    assert errors.max() <= table.max_error + truth.uncertainty


@given(curves())
def test_chord_error_falls_like_inverse_square(spline):
    truth = Truth(spline)
    # Smooth curves only: the speed is bounded away from zero (no near-cusp).
    assume(min_speed(truth) >= 0.2 * truth.length / truth.n_segments)
    # Measured where the three tables share nodes, u = i + m/4: there the error is the chord
    # deficit accumulated so far, c h^2 (1 + O(h^2)) with one c for all three tables (between
    # nodes a term depending on the position within the interval joins it, which random
    # samples would catch for one table and miss for another).
    u = np.arange(4 * spline.n_segments + 1) / 4.0
    exact = truth.s_many(u)
    if spline.closed:
        exact[-1] = truth.length
    measured, bounds = [], []
    for samples in (4, 16, 64):
        table = ArcLengthTable(spline, samples_per_segment=samples)
        d = table.distance_at(u)
        if spline.closed:
            d[-1] = table.length
        np.testing.assert_allclose(table.param_at(d[:-1]), u[:-1], rtol=0, atol=1e-12)
        measured.append(np.abs(exact - d).max())
        bounds.append(table.max_error)
    # a curved path: even 64 chords per segment miss a measurable amount (straight lines are
    # exact for every table and tested separately)
    assume(measured[2] > 1e4 * truth.uncertainty)
    assert measured[0] > measured[1] > measured[2]
    assert bounds[0] > bounds[1] > bounds[2]
    assert measured[1] / measured[2] >= 8.0
    assert all(m <= b + truth.uncertainty for m, b in zip(measured, bounds, strict=True))


def test_chord_max_error_uses_each_interval_own_curvature():
    # A straight path with broken handle lengths (centripetal knots, chords 2 and 1): P'' jumps
    # at the middle knot, where the first segment ends with |P''| = 1.37 and the second starts
    # with 0.69. The interpolation term of the bound needs the larger, left-hand value.
    spline = catmull_rom([[0.0, 0.0], [2.0, 0.0], [3.0, 0.0]], alpha=0.5)
    truth = Truth(spline)
    table = ArcLengthTable(spline, samples_per_segment=2)
    d = np.linspace(0.0, table.length, 401)
    errors = np.abs(inversion_errors(table, truth, d))
    assert errors.max() <= table.max_error + truth.uncertainty


# -- 4. monotone tables and the inverse pair ---------------------------------------------------


def _tables(spline):
    return [ArcLengthTable(spline, tolerance=t) for t in TOLERANCES] + [
        ArcLengthTable(spline, samples_per_segment=k) for k in (2, 8, 64)
    ]


def _monotone_grid(spline):
    """A dense parameter grid plus every knot and the float just below it (where a segment's
    last table interval meets the next segment's first)."""
    n = spline.n_segments
    knots = np.arange(n + 1.0)
    u = np.concatenate([np.linspace(0.0, n, 4001), knots, np.nextafter(knots, -np.inf)[1:]])
    u = np.unique(u)
    return u[:-1] if spline.closed else u  # u = n wraps to 0 when closed


def _check_monotone(table):
    spline = table.spline
    s = table.distance_at(_monotone_grid(spline))
    assert np.all(np.diff(s) >= 0.0)
    assert s.min() >= 0.0
    assert s.max() <= table.length  # documented: distances in [0, length]
    d = np.linspace(0.0, table.length, 4001)
    params = table.param_at(d[:-1] if spline.closed else d)
    assert np.all(np.diff(params) >= 0.0)


@given(curves())
def test_tables_are_monotone(spline):
    for table in _tables(spline):
        _check_monotone(table)


@pytest.mark.parametrize("tolerance", TOLERANCES)
def test_certified_distance_at_is_monotone_across_intervals(tolerance):
    # Fixed random curve; the certified distance_at must not step back where two table
    # intervals meet, nor pass the length at the curve's end.
    rng = np.random.default_rng(6)
    spline = catmull_rom(rng.uniform(-5.0, 5.0, (5, 3)), alpha=0.0)
    _check_monotone(ArcLengthTable(spline, tolerance=tolerance))


@given(curves())
def test_distance_at_inverts_param_at(spline):
    for table in _tables(spline):
        d = np.linspace(0.0, table.length, 301)
        back = table.distance_at(table.param_at(d))
        error = np.abs(loop_error(back - d, table.length, spline.closed))
        if table.tolerance is not None:
            assert error.max() <= table.tolerance * table.length
        else:  # a chord table's distance_at is the exact inverse of its param_at
            assert error.max() <= 1e-12 * table.length


@given(curves(), st.integers(0, 2**32 - 1))
def test_param_at_inverts_distance_at_where_speed_is_positive(spline, seed):
    truth = Truth(spline)
    slowest = min_speed(truth)
    assume(slowest >= 0.05 * truth.length / truth.n_segments)
    rng = np.random.default_rng(seed)
    u = np.concatenate([np.arange(spline.n_segments + 0.0), rng.uniform(0, spline.n_segments, 12)])
    exact = truth.s_many(u)
    for tolerance in TOLERANCES:
        table = ArcLengthTable(spline, tolerance=tolerance)
        distances = table.distance_at(u)
        # distance_at is within 2 tol L of the truth: it inverts param_at to tol L (above) and
        # param_at lands within tol L of the true distance.
        drift = np.abs(loop_error(distances - exact, truth.length, spline.closed))
        budget = tolerance * truth.length + truth.uncertainty
        assert drift.max() <= 2.0 * budget
        # |s(u') - s(u)| <= tol L + drift, and s grows at least at the minimum speed.
        back = table.param_at(distances)
        gap = loop_error(back - u, spline.n_segments, spline.closed)
        assert np.all(np.abs(gap) <= (budget + drift) / slowest)


# -- 5. points, tangents and curvature -------------------------------------------------------


@given(curves(), st.sampled_from([None, 1e-12, 8]), st.integers(0, 2**32 - 1))
def test_samples_lie_on_the_spline(spline, option, seed):
    if isinstance(option, int):
        table = ArcLengthTable(spline, samples_per_segment=option)
    else:
        table = ArcLengthTable(spline, tolerance=option)
    rng = np.random.default_rng(seed)
    d = np.concatenate([[0.0, table.length], rng.uniform(0, table.length, 30)])
    u = table.param_at(d)
    scale = scale_of(spline)
    np.testing.assert_allclose(table.sample_by_distance(d), spline(u), rtol=0, atol=1e-12 * scale)
    # Where the speed (nearly) vanishes the unit tangent is a limit direction: compare the
    # rest (random points can make a knot tangent vanish, e.g. P[i+1] == P[i-1] when closed).
    moving = np.linalg.norm(spline(u, nu=1), axis=1) > 1e-6 * scale
    d, u = d[moving], u[moving]
    first, second = spline(u, nu=1), spline(u, nu=2)
    speed = np.linalg.norm(first, axis=1, keepdims=True)
    tangent = table.sample_by_distance(d, nu=1)
    np.testing.assert_allclose(np.linalg.norm(tangent, axis=1), 1.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(tangent, first / speed, rtol=0, atol=1e-12)
    unit = first / speed
    along = np.sum(second * unit, axis=1, keepdims=True)
    expected = (second - along * unit) / speed**2
    curvature = table.sample_by_distance(d, nu=2)
    magnitude = np.linalg.norm(second, axis=1, keepdims=True) / speed**2
    np.testing.assert_allclose(curvature, expected, rtol=0, atol=1e-12 * magnitude.max())
    assert np.all(np.abs(np.sum(curvature * tangent, axis=1)) <= 1e-12 * magnitude[:, 0])


def _third_derivative_by_distance(spline, u):
    """d^3 P / ds^3 at parameters ``u`` by the chain rule, from the spline's u-derivatives."""
    p1, p2, p3 = spline(u, nu=1), spline(u, nu=2), spline(u, nu=3)
    v = np.linalg.norm(p1, axis=1, keepdims=True)
    unit = p1 / v
    along = np.sum(p2 * unit, axis=1, keepdims=True)  # dv/du
    normal = p2 - along * unit  # N, with kappa = N / v^2
    unit_u = normal / v  # dT/du
    normal_u = (
        p3
        - (np.sum(p3 * unit, axis=1, keepdims=True) + np.sum(p2 * unit_u, axis=1, keepdims=True))
        * unit
        - along * unit_u
    )
    kappa_u = normal_u / v**2 - 2.0 * normal * along / v**3
    return kappa_u / v, np.linalg.norm(normal, axis=1) / v[:, 0] ** 2


@given(curves(), st.integers(0, 2**32 - 1))
def test_tangent_matches_finite_difference_of_positions(spline, seed):
    truth = Truth(spline)
    assume(min_speed(truth) >= 0.1 * truth.length / truth.n_segments)
    tolerance = 1e-12
    table = ArcLengthTable(spline, tolerance=tolerance)
    length = table.length
    h = 1e-4 * length
    knots = table.distance_at(np.arange(spline.n_segments + 1.0))
    rng = np.random.default_rng(seed)
    d = rng.uniform(2 * h, length - 2 * h, 40)
    # The spline is only C1 at knots: keep d +- h inside one segment for the Taylor bound.
    d = d[np.min(np.abs(d[:, None] - knots[None, :]), axis=1) > 2 * h][:10]
    assume(d.size > 0)
    estimate = (table.sample_by_distance(d + h) - table.sample_by_distance(d - h)) / (2 * h)
    # Truncation h^2/6 max|P_sss| on [d - h, d + h] (sampled at 5 points, with a factor 2 for
    # its variation over that short interval); each position is off by at most the arc to the
    # true point, tol L, giving tol L / h; the tangent at the table's u differs from the true
    # one by |kappa| tol L; coordinate rounding 4 eps scale / h.
    offsets = np.linspace(-h, h, 5)
    params = table.param_at(np.clip((d[:, None] + offsets).ravel(), 0.0, length))
    third, kappa = _third_derivative_by_distance(spline, params)
    m3 = np.linalg.norm(third, axis=1).reshape(d.size, 5).max(axis=1, keepdims=True)
    bend = kappa.reshape(d.size, 5).max(axis=1, keepdims=True)
    bound = (
        h**2 / 6.0 * 2.0 * m3
        + tolerance * length / h
        + bend * tolerance * length
        + 4 * EPS * scale_of(spline) / h
    )
    tangent = table.sample_by_distance(d, nu=1)
    assert np.all(np.abs(estimate - tangent) <= bound)


def test_cusp_gives_finite_unit_tangent_and_zero_curvature():
    spline = _exact_cusp()
    table = ArcLengthTable(spline, tolerance=1e-12)
    d = np.linspace(0.0, table.length, 1001)
    for nu in (0, 1, 2):
        assert np.all(np.isfinite(table.sample_by_distance(d, nu=nu)))
    tangent = table.sample_by_distance(d, nu=1)
    np.testing.assert_allclose(np.linalg.norm(tangent, axis=1), 1.0, atol=1e-14)


# -- 6. closed curves wrap -------------------------------------------------------------------


def _exact_wrap(x, length):
    """``x mod length`` in exact arithmetic (fmod's result is representable, so this is it)."""
    return float(Fraction(float(x)) % Fraction(float(length)))


def _loop_gap(a, b, length):
    """Exact distance between ``a`` and ``b`` on a loop of the given length."""
    r = (Fraction(float(a)) - Fraction(float(b))) % Fraction(float(length))
    return float(min(r, Fraction(float(length)) - r))


@given(curves(closed=True), st.sampled_from([None, 8]), st.integers(0, 2**32 - 1))
def test_closed_curves_wrap(spline, samples, seed):
    table = ArcLengthTable(spline, samples_per_segment=samples)
    length = table.length
    rng = np.random.default_rng(seed)
    d = np.concatenate([[0.0, length, 0.5 * length], rng.uniform(0.0, length, 8)])
    base = table.sample_by_distance(d)
    scale = scale_of(spline)
    # two points within distance g of each other on the curve are at most g + 2 e apart, e the
    # table's bound on |s(param_at(d)) - d| (tol L when certified, max_error for chords)
    error = table.tolerance * length if samples is None else table.max_error
    for k in [*range(-3, 4), 10**6, -(10**6)]:
        shifted = d + k * length
        got = table.sample_by_distance(shifted)
        # The wrap itself is exact: the answer is the one at the exact remainder ...
        wrapped = np.array([_exact_wrap(x, length) for x in shifted])
        np.testing.assert_allclose(
            got, table.sample_by_distance(wrapped), rtol=0, atol=4 * EPS * scale
        )
        # ... which is d up to the rounding of k L and of d + k L (half an ulp each).
        rounding = 0.5 * (np.spacing(abs(k * length)) + np.spacing(np.abs(shifted)))
        gaps = np.array([_loop_gap(w, x, length) for w, x in zip(wrapped, d, strict=True)])
        assert np.all(gaps <= rounding)
        assert np.all(np.abs(got - base) <= (gaps + 2 * error + 8 * EPS * scale)[:, None])
        scalar = table.sample_by_distance(float(shifted[3]))
        np.testing.assert_allclose(scalar, got[3], rtol=0, atol=4 * EPS * scale)
    # d = 0 and d = L are the same point of the loop, for every query.
    np.testing.assert_allclose(
        spline(table.param_at(length)), spline(table.param_at(0.0)), rtol=0, atol=8 * EPS * scale
    )
    np.testing.assert_allclose(
        table.sample_by_distance(length),
        table.sample_by_distance(0.0),
        rtol=0,
        atol=8 * EPS * scale,
    )
    np.testing.assert_allclose(
        table.sample_by_distance(0.0), spline.points[0], atol=8 * EPS * scale
    )


# -- 7. open curves: out of range ------------------------------------------------------------


@given(curves(closed=False), st.sampled_from([None, 8]))
def test_open_curves_clamp_or_raise(spline, samples):
    scale = scale_of(spline)
    table = ArcLengthTable(spline, samples_per_segment=samples)
    length = table.length
    start, end = spline.points[0], spline.points[-1]
    for d in (-1.0, -1e300, -(5 * length)):
        np.testing.assert_allclose(table.sample_by_distance(d), start, rtol=0, atol=1e-12 * scale)
        assert table.param_at(d) == table.param_at(0.0) == pytest.approx(0.0, abs=1e-14)
    for d in (length * (1 + 1e-9), 2 * length, 1e300):
        np.testing.assert_allclose(table.sample_by_distance(d), end, rtol=0, atol=1e-12 * scale)
        assert table.param_at(d) == table.param_at(length)
        assert table.param_at(d) == pytest.approx(spline.n_segments, abs=1e-14)
    batch = table.sample_by_distance([-1.0, 0.0, length, length + 1.0])
    np.testing.assert_allclose(batch, [start, start, end, end], rtol=0, atol=1e-12 * scale)

    strict = ArcLengthTable(spline, samples_per_segment=samples, out_of_range="error")
    for bad in (-1e-9, length + 1.0, -1, 10**9):
        with pytest.raises(ValueError, match="`d`"):
            strict.sample_by_distance(bad)
        with pytest.raises(ValueError, match="`d`"):
            strict.sample_by_distance(np.array([0.0, bad]))
        with pytest.raises(ValueError, match="`d`"):
            strict.param_at([bad])
        with pytest.raises(ValueError, match="`d`"):
            table.sample_by_distance(bad, out_of_range="error")  # per-call override
        with pytest.raises(ValueError, match="`d`"):
            table.param_at(np.array([bad]), out_of_range="error")
    # ... and the other way round: the strict table clamps when asked to.
    np.testing.assert_array_equal(
        strict.sample_by_distance(-1.0, out_of_range="clamp"), table.sample_by_distance(-1.0)
    )
    np.testing.assert_array_equal(
        strict.param_at([length + 1.0], out_of_range="clamp"), table.param_at([length])
    )
    # Inside the range the strict table answers as the default one.
    np.testing.assert_array_equal(
        strict.sample_by_distance([0.0, 0.5 * length, length]),
        table.sample_by_distance([0.0, 0.5 * length, length]),
    )


@given(curves(), st.sampled_from([None, 8]), st.integers(0, 2**32 - 1))
def test_scalar_fast_path_matches_array_path(spline, samples, seed):
    table = ArcLengthTable(spline, samples_per_segment=samples)
    rng = np.random.default_rng(seed)
    values = [0.0, table.length, *rng.uniform(-0.5, 1.5, 6) * table.length]
    ints = [0, 1, 2, -1, int(3 * table.length) + 1]
    scale = scale_of(spline)
    for value in [*values, *ints]:
        # The two paths may reach the same point differently (d = L on a loop is u = n or
        # u = 0): allow rounding, relative to each output's natural scale.
        u = float(table.param_at(float(value)))
        first, second = spline(u, nu=1), spline(u, nu=2)
        speed = float(np.linalg.norm(first))
        bend = float(np.linalg.norm(second)) / speed**2 if speed > 1e-6 * scale else math.inf
        for nu, size in ((0, scale), (1, 1.0), (2, bend)):
            one = table.sample_by_distance(value, nu=nu)
            assert one.shape == (spline.dim,)
            assert one.dtype == np.float64
            many = table.sample_by_distance(np.array([float(value)]), nu=nu)[0]
            zero_d = table.sample_by_distance(np.float64(value), nu=nu)
            if math.isfinite(size):
                np.testing.assert_allclose(one, many, rtol=0, atol=16 * EPS * size)
                np.testing.assert_allclose(zero_d, many, rtol=0, atol=16 * EPS * size)
            assert np.all(np.isfinite(one))


# -- 8. shapes and evenly spaced points ------------------------------------------------------


@given(curves(), st.sampled_from([None, 8]))
def test_query_shapes(spline, samples):
    table = ArcLengthTable(spline, samples_per_segment=samples)
    dim = spline.dim
    rng = np.random.default_rng(0)
    # (0-d arrays have their own test below)
    for shape in [(5,), (2, 3), (0,), (1, 1, 4)]:
        d = rng.uniform(0, table.length, shape)
        u = rng.uniform(0, spline.n_segments, shape)
        for nu in (0, 1, 2):
            out = table.sample_by_distance(d, nu=nu)
            assert out.shape == (*shape, dim)
            flat = table.sample_by_distance(np.ravel(d), nu=nu)
            np.testing.assert_array_equal(out.reshape(-1, dim), flat)
        assert table.param_at(d).shape == shape
        assert table.distance_at(u).shape == shape
        np.testing.assert_array_equal(table.param_at(d).ravel(), table.param_at(np.ravel(d)))
        np.testing.assert_array_equal(table.distance_at(u).ravel(), table.distance_at(np.ravel(u)))
    for scalar in (0.5, 1, np.float64(0.5), np.int64(1)):
        assert table.sample_by_distance(scalar).shape == (dim,)
        assert table.param_at(scalar).shape == ()
        assert table.distance_at(scalar).shape == ()
    assert table.sample_by_distance([[0.5]]).shape == (1, 1, dim)
    assert table.sample_by_distance([1, 2]).shape == (2, dim)  # integer lists are distances too


@pytest.mark.parametrize("dtype", [np.float64, np.float32, np.int64])
@pytest.mark.parametrize("closed", [False, True])
def test_zero_dimensional_array_distance_keeps_scalar_shape(dtype, closed):
    # like a Python or NumPy scalar (shape ()), a 0-d array gives (dim,) and ()
    spline = catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 2.0], [1.0, 1.0, 1.0]], closed=closed)
    for table in [ArcLengthTable(spline), ArcLengthTable(spline, samples_per_segment=4)]:
        d = np.array(1, dtype=dtype)  # a 0-d array is a scalar distance, like np.float64(1)
        assert table.sample_by_distance(d).shape == (3,)
        assert table.sample_by_distance(d, nu=1).shape == (3,)
        assert table.param_at(d).shape == ()
        np.testing.assert_array_equal(table.sample_by_distance(d), table.sample_by_distance(1.0))


@given(curves(), st.integers(1, 9))
def test_evenly_spaced_by_count(spline, n):
    truth = Truth(spline)
    tolerance = 1e-10
    table = ArcLengthTable(spline, tolerance=tolerance)
    points = table.evenly_spaced(n=n)
    assert points.shape == (n, spline.dim)
    closed = spline.closed
    steps = n if closed else n - 1
    d = table.length * np.arange(n) / max(steps, 1)
    scale = scale_of(spline)
    np.testing.assert_allclose(points, table.sample_by_distance(d), rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(points[0], spline.points[0], rtol=0, atol=1e-12 * scale)
    if n >= 2:
        s = truth.s_many(table.param_at(d))
        if closed:  # around the loop: the last gap closes back to the start
            s = np.append(s, truth.length)
        else:
            np.testing.assert_allclose(points[-1], spline.points[-1], rtol=0, atol=1e-12 * scale)
        gaps = np.diff(s)
        assert gaps.size == steps
        # every true distance is within tol L of its target, and L itself is within tol L
        budget = tolerance * truth.length + truth.uncertainty
        assert np.all(np.abs(gaps - truth.length / steps) <= 2 * budget + budget / steps)
    if closed and n >= 2:  # the start is not repeated
        assert np.linalg.norm(points[-1] - points[0]) > 0.0


@given(curves(), st.floats(0.03, 0.7), st.sampled_from([0, 1]))
def test_evenly_spaced_by_spacing(spline, fraction, nu):
    truth = Truth(spline)
    tolerance = 1e-10
    table = ArcLengthTable(spline, tolerance=tolerance)
    length = table.length
    spacing = fraction * length
    ratio = length / spacing
    assume(abs(ratio - round(ratio)) > 1e-6)  # the exact-multiple case is tested below
    count = math.floor(ratio) + 1  # the k with k * spacing <= length (< length when closed)
    out = table.evenly_spaced(spacing=spacing, nu=nu)
    assert out.shape == (count, spline.dim)
    d = np.arange(count) * spacing
    expected = table.sample_by_distance(d, nu=nu)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    s = truth.s_many(table.param_at(d))
    budget = tolerance * truth.length + truth.uncertainty
    assert np.all(np.abs(np.diff(s) - spacing) <= 2 * budget)


@pytest.mark.parametrize("closed", [False, True])
def test_evenly_spaced_exact_multiple(closed):
    spline = catmull_rom([[0.0, 0.0], [3.0, 1.0], [4.0, 4.0], [0.0, 5.0]], closed=closed)
    table = ArcLengthTable(spline)
    out = table.evenly_spaced(spacing=table.length / 4)  # k * L / 4 is exact in binary
    expected = table.sample_by_distance(np.arange(4 if closed else 5) * table.length / 4)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12 * scale_of(spline))
    # n=1 gives the start
    np.testing.assert_allclose(table.evenly_spaced(n=1), spline.points[:1], atol=1e-15)


def test_evenly_spaced_arguments():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    with pytest.raises(ValueError, match="`n`"):
        table.evenly_spaced()
    with pytest.raises(ValueError, match="`n`"):
        table.evenly_spaced(n=3, spacing=0.5)
    for bad in (0, -2):
        with pytest.raises(ValueError, match="`n` must be in"):
            table.evenly_spaced(n=bad)
    for bad in (2.5, True):
        with pytest.raises(TypeError, match="`n` must be an integer"):
            table.evenly_spaced(n=bad)
    for bad in (0.0, -1.0):
        with pytest.raises(ValueError, match="`spacing`"):
            table.evenly_spaced(spacing=bad)
    with pytest.raises(ValueError, match="`spacing`"):
        table.evenly_spaced(spacing=float("nan"))
    with pytest.raises(ValueError, match="`nu`"):
        table.evenly_spaced(n=3, nu=3)


# -- 9. the module-level function and its cache ----------------------------------------------


@given(curves(), st.integers(0, 2**32 - 1))
def test_module_function_matches_table_and_caches(spline, seed):
    rng = np.random.default_rng(seed)
    d = rng.uniform(-0.2, 1.2, 7) * 10.0
    for options in [{}, {"tolerance": 1e-12}, {"samples_per_segment": 8}]:
        table = ArcLengthTable(spline, **options)
        for nu in (0, 1, 2):
            np.testing.assert_array_equal(
                hermite.sample_by_distance(spline, d, nu=nu, **options),
                table.sample_by_distance(d, nu=nu),
            )
        key = (options.get("samples_per_segment"), options.get("tolerance"), "clamp")
        cached = cached_tables(spline)[key]
        assert isinstance(cached, ArcLengthTable)
        hermite.sample_by_distance(spline, 0.5, **options)
        assert cached_tables(spline)[key] is cached
    assert len(cached_tables(spline)) == 3


def test_module_function_out_of_range():
    spline = catmull_rom([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="`d`"):
        hermite.sample_by_distance(spline, -1.0, out_of_range="error")
    with pytest.raises(ValueError, match="`d`"):
        hermite.sample_by_distance(spline, [float("nan")])
    clamped = hermite.sample_by_distance(spline, -1.0)
    np.testing.assert_allclose(clamped, spline.points[0], rtol=0, atol=1e-12)
    table = cached_tables(spline)[(None, None, "error")]
    assert table is cached_tables(spline)[(None, None, "error")]
    np.testing.assert_array_equal(
        hermite.sample_by_distance(spline, [0.5], out_of_range="error"),
        table.sample_by_distance([0.5]),
    )


def test_module_cache_does_not_keep_the_spline_alive():
    # "The table ... is kept while the spline lives": once the caller drops the spline, the
    # cache must let it (and its tables) go.
    spline = catmull_rom([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    hermite.sample_by_distance(spline, 0.5)
    hermite.sample_by_distance(spline, 0.5, samples_per_segment=4)
    alive = weakref.ref(spline)
    del spline
    gc.collect()
    assert alive() is None


# -- 10. degenerate inputs and validation ----------------------------------------------------


REPEATED = [
    ([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0]], False),
    ([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [2.0, 0.0]], False),
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]], True),
]


def _repeated_point_splines():
    """Splines with zero-length segments: Catmull-Rom with alpha > 0 (a repeated point is a
    single point, both its tangents zero) and a hand-built C0 spline with a point segment."""
    cases = [
        pytest.param(catmull_rom(p, alpha=alpha, closed=closed), id=f"alpha{alpha}-{k}")
        for alpha in (0.5, 1.0)
        for k, (p, closed) in enumerate(REPEATED)
    ]
    tangents = [[[1.0, 1.0], [1.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]], [[0.0, 1.0], [2.0, 0.0]]]
    cases.append(
        pytest.param(
            HermiteSpline([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 2.0]], tangents),
            id="hand-built",
        )
    )
    return cases


@pytest.mark.parametrize("points", [p for p, _ in REPEATED])
def test_repeated_points_with_uniform_knots_are_finite(points):
    # alpha = 0 keeps the uniform formula: the repeated point's segment is a small loop
    spline = catmull_rom(points, alpha=0.0)
    truth = Truth(spline)
    for table in _tables(spline):
        d = np.linspace(-0.5, 1.5, 201) * table.length
        for nu in (0, 1, 2):
            assert np.all(np.isfinite(table.sample_by_distance(d, nu=nu)))
        if table.tolerance is not None:
            errors = np.abs(inversion_errors(table, truth, np.linspace(0, table.length, 41)))
            assert errors.max() <= table.tolerance * truth.length + truth.uncertainty


@pytest.mark.parametrize("spline", _repeated_point_splines())
def test_zero_length_segments(spline):
    truth = Truth(spline)
    zero = np.flatnonzero(np.all(spline.coefficients[:, 1:] == 0.0, axis=(1, 2)))
    assert zero.size >= 1
    np.testing.assert_array_equal(truth.segment_lengths[zero], 0.0)
    for table in _tables(spline):
        assert np.isfinite(table.length)
        assert np.isfinite(table.max_error)
        np.testing.assert_array_equal(table.segment_lengths[zero], 0.0)
        d = np.linspace(-0.5, 1.5, 401) * table.length
        for nu in (0, 1, 2):
            assert np.all(np.isfinite(table.sample_by_distance(d, nu=nu)))
            assert np.all(np.isfinite(table.sample_by_distance(float(d[200]), nu=nu)))
        assert np.all(np.isfinite(table.param_at(d)))
        u = np.linspace(0.0, spline.n_segments, 401)
        assert np.all(np.isfinite(table.distance_at(u)))
        # at the repeated point the distance stops: both ends of the segment are one distance
        np.testing.assert_allclose(
            table.distance_at(zero + 1.0), table.distance_at(zero + 0.0), atol=1e-15
        )
        if table.tolerance is not None:
            assert abs(table.length - truth.length) <= (
                table.tolerance * truth.length + truth.uncertainty
            )
            errors = np.abs(inversion_errors(table, truth, np.linspace(0, table.length, 41)))
            assert errors.max() <= table.tolerance * truth.length + truth.uncertainty


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_curve_of_zero_length(closed, dim):
    point = np.arange(1.0, dim + 1.0)
    spline = catmull_rom(np.tile(point, (4, 1)), closed=closed)
    for table in [ArcLengthTable(spline), ArcLengthTable(spline, samples_per_segment=4)]:
        assert table.length == 0.0
        np.testing.assert_array_equal(table.segment_lengths, 0.0)
        assert np.isfinite(table.max_error)
        d = np.array([0.0, 1.0, -2.0, 1e9])
        np.testing.assert_array_equal(table.sample_by_distance(d), np.tile(point, (4, 1)))
        np.testing.assert_array_equal(table.sample_by_distance(3.0), point)
        np.testing.assert_array_equal(table.sample_by_distance(3), point)
        for nu in (1, 2):
            assert np.all(np.isfinite(table.sample_by_distance(d, nu=nu)))
        assert np.all(np.isfinite(table.param_at(d)))
        np.testing.assert_array_equal(table.distance_at([0.0, 1.5, 3.0]), 0.0)
        np.testing.assert_array_equal(table.evenly_spaced(n=3), np.tile(point, (3, 1)))
    if not closed:
        strict = ArcLengthTable(spline, out_of_range="error")
        np.testing.assert_array_equal(strict.sample_by_distance(0.0), point)
        with pytest.raises(ValueError, match="`d`"):
            strict.sample_by_distance(1.0)


@given(st.integers(2, 8), plane_or_space, st.floats(0.1, 5.0), st.data())
def test_straight_line_has_closed_form_length(n, dim, step, data):
    direction = np.array(data.draw(st.lists(st.floats(-1, 1), min_size=dim, max_size=dim)))
    assume(np.linalg.norm(direction) > 0.1)
    direction /= np.linalg.norm(direction)
    start = np.array(data.draw(st.lists(st.floats(-5, 5), min_size=dim, max_size=dim)))
    points = start + step * np.arange(n)[:, None] * direction
    spline = catmull_rom(points, alpha=0.0)
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    exact = float(np.sum(chords))
    for table in [
        ArcLengthTable(spline),
        ArcLengthTable(spline, tolerance=1e-12),
        ArcLengthTable(spline, samples_per_segment=1),
        ArcLengthTable(spline, samples_per_segment=8),
    ]:
        assert table.length == pytest.approx(exact, rel=1e-12)
        np.testing.assert_allclose(table.segment_lengths, chords, rtol=1e-12)
        # uniform speed |step|: the parameter is the distance over the step
        d = np.linspace(0.0, exact, 17)
        np.testing.assert_allclose(table.param_at(d), d / chords[0], rtol=0, atol=1e-12 * n)
        np.testing.assert_allclose(
            table.sample_by_distance(d), start + d[:, None] * direction, rtol=0, atol=1e-12 * 10
        )


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("samples", [None, 4])
def test_non_finite_distances_raise(closed, samples):
    spline = catmull_rom([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], closed=closed)
    tables = [
        ArcLengthTable(spline, samples_per_segment=samples),
        ArcLengthTable(spline, samples_per_segment=samples, out_of_range="error"),
    ]
    for table in tables:
        for bad in (math.nan, math.inf, -math.inf):
            with pytest.raises(ValueError, match="`d`"):
                table.sample_by_distance(bad)
            with pytest.raises(ValueError, match="`d`"):
                table.sample_by_distance(np.float64(bad))
            with pytest.raises(ValueError, match="`d`"):
                table.sample_by_distance(np.array([0.0, 0.5, bad]))
            with pytest.raises(ValueError, match="`d`"):
                table.sample_by_distance([[0.5], [bad]], nu=1)
            with pytest.raises(ValueError, match="`d`"):
                table.param_at(bad)
            with pytest.raises(ValueError, match="`d`"):
                table.param_at(np.array([bad, 0.0]))
            with pytest.raises(ValueError, match="`u`"):
                table.distance_at(np.array([0.5, bad]))
            with pytest.raises(ValueError, match="`d`"):
                hermite.sample_by_distance(spline, bad, samples_per_segment=samples)
    with pytest.raises(ValueError, match=r"`d` must be finite.*index"):
        tables[0].sample_by_distance(np.array([[0.0, 0.1], [math.nan, 0.2]]))


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("samples", [None, 8])
def test_large_batches_match_small_ones(closed, samples):
    # Large batches may be split across threads; the answers and the reported first bad
    # index must not depend on that.
    rng = np.random.default_rng(11)
    spline = catmull_rom(rng.uniform(-5.0, 5.0, (6, 3)), closed=closed)
    table = ArcLengthTable(spline, samples_per_segment=samples)
    n = 3 * 65536 + 17
    d = rng.uniform(-0.1, 1.1, n) * table.length
    for nu in (0, 1):
        whole = table.sample_by_distance(d, nu=nu)
        pieces = [table.sample_by_distance(d[i : i + 30000], nu=nu) for i in range(0, n, 30000)]
        np.testing.assert_array_equal(whole, np.concatenate(pieces))
        assert np.all(np.isfinite(whole))
    whole = table.param_at(d)
    np.testing.assert_array_equal(
        whole, np.concatenate([table.param_at(d[i : i + 30000]) for i in range(0, n, 30000)])
    )
    for first, later in [(150_000, 190_000), (40_000, 160_000), (n - 1, n - 1)]:
        bad = d.copy()
        bad[later] = math.inf
        bad[first] = math.nan
        with pytest.raises(ValueError, match=rf"`d` must be finite.*\b{first}\b"):
            table.sample_by_distance(bad)
        with pytest.raises(ValueError, match=rf"`d` must be finite.*\b{first}\b"):
            table.param_at(bad)
    if not closed:
        outside = np.clip(d, 0.0, table.length)
        outside[170_000] = -1.0
        outside[180_000] = math.nan
        with pytest.raises(ValueError, match=r"`d` must lie in .*\b170000\b"):
            table.sample_by_distance(outside, out_of_range="error")


def test_inputs_are_not_modified():
    points = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 1.0], [4.0, 3.0]])
    spline = catmull_rom(points.copy())
    coefficients = spline.coefficients.copy()
    d = np.linspace(-1.0, 8.0, 11)
    strided = np.linspace(0.0, 5.0, 22)[::2]
    u = np.linspace(0.0, 3.0, 9)
    originals = [d.copy(), strided.copy(), u.copy()]
    for table in [ArcLengthTable(spline), ArcLengthTable(spline, samples_per_segment=8)]:
        for array in (d, strided):
            for nu in (0, 1, 2):
                table.sample_by_distance(array, nu=nu)
            table.param_at(array)
            hermite.sample_by_distance(spline, array)
        table.distance_at(u)
    for before, after in zip(originals, [d, strided, u], strict=True):
        np.testing.assert_array_equal(after, before)
    assert d.flags.writeable
    np.testing.assert_array_equal(spline.coefficients, coefficients)
    np.testing.assert_array_equal(spline.points, points)


def test_read_only_results_are_protected():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    with pytest.raises(ValueError, match="read-only"):
        table.segment_lengths[0] = 1.0
    out = table.sample_by_distance([0.1, 0.2])
    out[0] = 5.0  # outputs are fresh, writable arrays
    np.testing.assert_array_equal(table.sample_by_distance([0.1, 0.2])[1], out[1])


def test_bad_arguments_name_the_argument():
    spline = catmull_rom([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="`samples_per_segment`"):
        ArcLengthTable(spline, samples_per_segment=8, tolerance=1e-8)
    for bad in (0, 1, 1.0, math.nan, -1, -1e-10, 1e-15):
        with pytest.raises(ValueError, match="`tolerance`"):
            ArcLengthTable(spline, tolerance=bad)
    for bad in (True, "1e-8"):
        with pytest.raises(TypeError, match="`tolerance`"):
            ArcLengthTable(spline, tolerance=bad)
    for bad in (0, -3, 10**7):
        with pytest.raises(ValueError, match="`samples_per_segment`"):
            ArcLengthTable(spline, samples_per_segment=bad)
    for bad in (1.5, True, 8.0, "8"):
        with pytest.raises(TypeError, match="`samples_per_segment`"):
            ArcLengthTable(spline, samples_per_segment=bad)
    for bad in ("wrap", None, "Clamp"):
        with pytest.raises(ValueError, match="`out_of_range`"):
            ArcLengthTable(spline, out_of_range=bad)
    for bad in (spline.points, None, ArcLengthTable(spline)):
        with pytest.raises(TypeError, match="`spline`"):
            ArcLengthTable(bad)
    with pytest.raises(TypeError, match="`spline`"):
        hermite.sample_by_distance(spline.points, 0.5)
    table = ArcLengthTable(spline)
    for bad in (3, -1):
        with pytest.raises(ValueError, match="`nu`"):
            table.sample_by_distance(0.5, nu=bad)
        with pytest.raises(ValueError, match="`nu`"):
            table.sample_by_distance([0.5], nu=bad)
        with pytest.raises(ValueError, match="`nu`"):
            hermite.sample_by_distance(spline, 0.5, nu=bad)
    for bad in (1.0, True):
        with pytest.raises(TypeError, match="`nu`"):
            table.sample_by_distance(0.5, nu=bad)
    with pytest.raises(ValueError, match="`out_of_range`"):
        table.sample_by_distance(0.5, out_of_range="wrap")
    with pytest.raises(ValueError, match="`out_of_range`"):
        table.param_at([0.5], out_of_range="wrap")
    with pytest.raises(TypeError, match="`d`"):
        table.sample_by_distance("0.5")
    with pytest.raises(TypeError, match="`d`"):
        table.param_at([1 + 2j])
    with pytest.raises(ValueError, match="`u`"):
        table.distance_at([-0.5], out_of_range="error")
    with pytest.raises(ValueError, match="`u`"):
        table.distance_at([2.5], out_of_range="error")
    with pytest.raises(ValueError, match="`u`"):
        ArcLengthTable(spline, out_of_range="error").distance_at([2.5])
    with pytest.raises(ValueError, match="`out_of_range`"):
        table.distance_at([0.5], out_of_range="wrap")


def test_default_table_and_repr():
    spline = catmull_rom([[0.0, 0.0], [3.0, 4.0]])
    table = ArcLengthTable(spline)
    assert table.tolerance == hermite.arclength.DEFAULT_TOLERANCE == 1e-10
    assert table.spline is spline
    assert table.n_intervals >= spline.n_segments
    assert table.length == pytest.approx(5.0, rel=1e-12)
    assert "tolerance=1e-10" in repr(table)
    chord = ArcLengthTable(spline, samples_per_segment=3)
    assert chord.n_intervals == 3
    assert "samples_per_segment=3" in repr(chord)


@pytest.mark.parametrize("options", [{}, {"samples_per_segment": 7}, {"tolerance": 1e-12}])
@pytest.mark.parametrize("closed", [False, True])
def test_node_distances_give_node_parameters_exactly(options, closed):
    points = [[0.0, 0.0], [4.0, 1.0], [5.0, 5.0], [1.0, 6.0]]
    table = ArcLengthTable(catmull_rom(points, closed=closed), **options)
    n = table.spline.n_segments
    assert table.param_at(0.0) == 0.0
    assert table.param_at(np.float64(0.0)) == 0.0
    np.testing.assert_array_equal(table.sample_by_distance(0.0), points[0])
    np.testing.assert_array_equal(table.evenly_spaced(n=5)[0], points[0])
    if not closed:
        assert table.param_at(table.length) == n
        assert table.param_at(-5.0) == 0.0  # clamped
        np.testing.assert_array_equal(table.sample_by_distance(table.length), points[-1])


def test_numpy_float_distances_match_python_floats():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [4.0, 1.0], [5.0, 5.0]]))
    for d in (0.0, 1.25, 3.5, table.length):
        for nu in (0, 1, 2):
            expected = table.sample_by_distance(d, nu=nu)
            np.testing.assert_array_equal(table.sample_by_distance(np.float64(d), nu=nu), expected)


def test_frame_options_spelled_out_share_the_default_table():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [4.0, 1.0, 0.0], [5.0, 5.0, 1.0]]))
    assert frame_table(table) is frame_table(table, up=(0, 0, 1))
    assert frame_table(table) is frame_table(table, mode="rotation_minimizing", up=[0.0, 0.0, 1.0])
    assert frame_table(table) is not frame_table(table, mode="frenet")
    with pytest.raises(TypeError, match="wobble"):
        frame_table(table, wobble=1)


# -- several orders from one conversion (issue 17) --------------------------------------------


def _decoration_tables():
    """Chord and certified tables, open and closed, one with a zero-speed knot (a cusp)."""
    rng = np.random.default_rng(17)
    points = rng.uniform(0.0, 10.0, (9, 3))
    cusp = HermiteSpline(
        [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [[1.0, 1.0], [0.0, 0.0], [1.0, -1.0]]
    )
    return [
        ArcLengthTable(catmull_rom(points), samples_per_segment=16),
        ArcLengthTable(catmull_rom(points, closed=True), tolerance=1e-12),
        ArcLengthTable(cusp, tolerance=1e-10),
    ]


@pytest.mark.parametrize("table", _decoration_tables(), ids=["chord", "certified-loop", "cusp"])
def test_several_orders_equal_separate_calls_exactly(table):
    rng = np.random.default_rng(3)
    d = rng.uniform(-2.0, table.length + 2.0, (40, 5))
    d[0, :4] = [0.0, table.length, table.interval_distances[3], -0.0]
    scalars = [0.0, table.length, float(d[1, 1]), 1, np.float64(d[2, 2])]
    for nu in [(0, 1), (1, 0), (0, 1, 2), [2], (0, 0), ()]:
        together = table.sample_by_distance(d, nu=nu)
        assert isinstance(together, tuple)
        assert len(together) == len(nu)
        for order, array in zip(nu, together, strict=True):
            np.testing.assert_array_equal(array, table.sample_by_distance(d, nu=order))
            assert array.shape == (*d.shape, table.spline.dim)
        for x in scalars:
            for order, array in zip(nu, table.sample_by_distance(x, nu=nu), strict=True):
                np.testing.assert_array_equal(array, table.sample_by_distance(x, nu=order))
                assert array.shape == (table.spline.dim,)


def test_several_orders_give_unit_tangents_and_keep_the_policy():
    table = _decoration_tables()[0]
    d = np.linspace(0.0, table.length, 301)
    before = d.copy()
    places, tangents = table.sample_by_distance(d, nu=(0, 1))
    np.testing.assert_array_equal(d, before)
    np.testing.assert_allclose(np.linalg.norm(tangents, axis=-1), 1.0, rtol=0, atol=1e-14)
    # against the spline's own evaluation at the table's parameters
    u = table.param_at(d)
    velocity = table.spline(u, nu=1)
    np.testing.assert_allclose(places, table.spline(u), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        tangents, velocity / np.linalg.norm(velocity, axis=-1, keepdims=True), rtol=0, atol=1e-12
    )
    with pytest.raises(ValueError, match=r"`d` must lie in \[0, .*out_of_range='error'"):
        table.sample_by_distance([1.0, table.length + 1.0], nu=(0, 1), out_of_range="error")
    with pytest.raises(ValueError, match="`d` must be finite"):
        table.sample_by_distance([1.0, np.nan], nu=(0, 1))
    with pytest.raises(ValueError, match="`nu` must be between 0 and 2, got 3"):
        table.sample_by_distance(1.0, nu=(0, 3))
    with pytest.raises(TypeError, match="`nu` must be an integer"):
        table.sample_by_distance(1.0, nu=(0, 1.0))


def test_several_orders_split_over_threads_as_one_call(monkeypatch):
    monkeypatch.setenv("HERMITE_NUM_THREADS", "3")
    table = _decoration_tables()[1]
    d = np.random.default_rng(5).uniform(0.0, 3.0 * table.length, 3 * 65536 + 7)
    places, tangents = table.sample_by_distance(d, nu=(0, 1))
    np.testing.assert_array_equal(places, table.sample_by_distance(d))
    np.testing.assert_array_equal(tangents, table.sample_by_distance(d, nu=1))


@pytest.mark.parametrize("options", [{"samples_per_segment": 8}, {"tolerance": 1e-10}])
def test_nbytes_counts_every_array_the_table_holds(options):
    spline = catmull_rom(np.random.default_rng(3).uniform(0, 10, (9, 3)))
    table = ArcLengthTable(spline, **options)
    n, m, dim = spline.n_segments, table.n_intervals, spline.dim
    order = 0 if "samples_per_segment" in options else INVERSE_ORDER
    # header, coefficients, two node arrays, inverse rows, buckets, first intervals
    buffer = 16 + n * 4 * dim + 2 * (m + 1) + m * order + (m + 1) + (n + 1)
    stats = 3 * n if order else 0  # a certified table's build statistics per segment
    assert table.nbytes == 8 * (buffer + n + stats)


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("options", [{"samples_per_segment": 8}, {"tolerance": 1e-10}])
def test_one_distance_equals_the_batch_bit_for_bit(closed, options):
    """The per-frame scalar call (its fast path, and the path for ints, np.float64 and loops)
    answers as a batch of one does."""
    points = np.random.default_rng(4).uniform(0, 10, (7, 3))
    table = ArcLengthTable(catmull_rom(points, closed=closed), **options)
    length = table.length
    for d in (0.0, -0.0, 0.37 * length, length, np.float64(0.5 * length), 2):
        for nu in (0, 1, 2):
            batch = table.sample_by_distance(np.array([float(d)]), nu=nu)[0]
            assert np.array_equal(table.sample_by_distance(d, nu=nu), batch), (d, nu)
    if not twins.JIT_DISABLED:  # the fast path now calls the compiled entry, not dispatch
        kernel = hermite._arclength_queries._sample_one[0]
        assert kernel is not hermite._arclength_kernels.sample_one
