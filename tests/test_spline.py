"""Layer 2: HermiteSpline construction, evaluation, conversion and validation."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline

from hermite import HermiteSpline
from strategies import segment_polynomial, spline_data

EPS = np.finfo(np.float64).eps


def data_scale(points, tangents):
    """Largest input magnitude: every coefficient is a small integer combination of inputs."""
    return max(float(np.abs(points).max()), float(np.abs(tangents).max()))


def derivative_bounds(spline):
    """bound[k] = max over segments of sum_j j!/(j-k)! |c_j|, so |f^(k)| <= bound[k] on [0, 1]."""
    c = np.abs(spline.coefficients)
    falling = np.array([[1, 1, 1, 1], [0, 1, 2, 3], [0, 0, 2, 6], [0, 0, 0, 6]], dtype=float)
    return np.einsum("kj,sjd->skd", falling, c).max(axis=(0, 2))


def grid(n_segments, per_unit=8):
    """Dyadic parameters over the domain (exact in binary, so no rounding at the knots)."""
    return np.arange(n_segments * per_unit + 1) / per_unit


def per_segment(points, tangents, closed):
    """Independent per-segment [P0, T0, P1, T1] lists from the constructor's documented rules."""
    n = points.shape[0]
    n_segments = n if closed else n - 1
    rows = []
    for i in range(n_segments):
        j = (i + 1) % n
        if tangents.ndim == 2:
            rows.append((points[i], tangents[i], points[j], tangents[j]))
        else:
            rows.append((points[i], tangents[i, 0], points[j], tangents[i, 1]))
    return rows


def hand_evaluate(points, tangents, closed, u, nu=0):
    """Evaluate from the basis formulas, locating segments by hand (u in the domain)."""
    rows = per_segment(points, tangents, closed)
    u = np.asarray(u, dtype=np.float64)
    out = np.empty((*u.shape, points.shape[1]))
    for idx, value in np.ndenumerate(u):
        if closed:  # periodic: u = n_segments is u = 0
            value = value % len(rows)
        i = min(int(np.floor(value)), len(rows) - 1)
        out[idx] = segment_polynomial(*rows[i], value - i, nu)
    return out


# -- interpolation ---------------------------------------------------------------------------


@given(st.booleans(), st.booleans(), st.data())
def test_interpolates_points_and_tangents_at_knots(closed, broken, data):
    points, tangents = data.draw(spline_data(closed=closed, per_segment=broken))
    spline = HermiteSpline(points, tangents, closed=closed)
    rows = per_segment(points, tangents, closed)
    n_segments = len(rows)
    assert spline.n_segments == n_segments
    assert spline.dim == points.shape[1]
    tol = 1e-12 * data_scale(points, tangents)
    for i, (p0, t0, p1, t1) in enumerate(rows):
        # At a segment start the cubic is exactly P0 and its derivative exactly T0.
        np.testing.assert_array_equal(spline(float(i)), p0)
        np.testing.assert_array_equal(spline(float(i), nu=1), t0)
        # Incoming side: the segment's own polynomial at t = 1, from its coefficients.
        c = spline.coefficients[i]
        np.testing.assert_allclose(c.sum(axis=0), p1, rtol=0, atol=tol)
        np.testing.assert_allclose(c[1] + 2 * c[2] + 3 * c[3], t1, rtol=0, atol=tol)
    p0, t0, p1, t1 = rows[-1]
    np.testing.assert_allclose(spline(float(n_segments)), p1, rtol=0, atol=tol)
    if closed:  # periodic: u = n_segments is u = 0, the start of the first segment
        np.testing.assert_array_equal(spline(float(n_segments), nu=1), rows[0][1])
    else:  # the last segment owns u = n_segments
        np.testing.assert_allclose(spline(float(n_segments), nu=1), t1, rtol=0, atol=tol)


@given(st.data())
def test_matches_scipy_cubic_hermite_open(data):
    points, tangents = data.draw(spline_data())
    n = points.shape[0]
    spline = HermiteSpline(points, tangents)
    reference = CubicHermiteSpline(np.arange(n, dtype=float), points, tangents, axis=0)
    u = np.concatenate([grid(n - 1), data.draw(st.lists(st.floats(0, n - 1), max_size=5))])
    # Rounding of two different coefficient computations: a few eps times the data scale
    # times the falling factors (at most 36 for nu = 3); 1e-12 leaves a wide margin.
    tol = 1e-12 * data_scale(points, tangents)
    for nu in range(4):
        np.testing.assert_allclose(spline(u, nu=nu), reference(u, nu), rtol=0, atol=tol)


@given(st.data())
def test_matches_scipy_cubic_hermite_closed(data):
    points, tangents = data.draw(spline_data(closed=True))
    n = points.shape[0]
    spline = HermiteSpline(points, tangents, closed=True)
    # The closed spline is the open one through P0..P(n-1), P0 with the tangents wrapped.
    reference = CubicHermiteSpline(
        np.arange(n + 1, dtype=float), np.vstack([points, points[:1]]),
        np.vstack([tangents, tangents[:1]]), axis=0,
    )  # fmt: skip
    u = grid(n)[:-1]  # u = n is u = 0 (periodic); nu >= 2 may jump there
    tol = 1e-12 * data_scale(points, tangents)
    for nu in range(4):
        np.testing.assert_allclose(spline(u, nu=nu), reference(u, nu), rtol=0, atol=tol)
    for nu in (0, 1):  # ... but value and tangent are continuous at the seam
        np.testing.assert_allclose(spline(float(n), nu=nu), reference(n, nu), atol=tol)


@given(st.booleans(), st.booleans(), st.data())
def test_matches_hand_basis_evaluation(closed, broken, data):
    points, tangents = data.draw(spline_data(closed=closed, per_segment=broken))
    spline = HermiteSpline(points, tangents, closed=closed)
    u = grid(spline.n_segments, per_unit=4)
    tol = 1e-12 * data_scale(points, tangents)
    for nu in range(4):
        expected = hand_evaluate(points, tangents, closed, u, nu)
        np.testing.assert_allclose(spline(u, nu=nu), expected, rtol=0, atol=tol)


@given(st.booleans(), st.data())
def test_derivatives_match_central_differences(broken, data):
    points, tangents = data.draw(spline_data(per_segment=broken))
    spline = HermiteSpline(points, tangents)
    offsets = np.array(data.draw(st.lists(st.floats(0.05, 0.95), min_size=1, max_size=4)))
    u = (np.arange(spline.n_segments)[:, None] + offsets[None, :]).ravel()
    h = 1e-5  # u +- h stays inside the segment, so each side is one cubic
    up, down = u + h, u - h
    step = up - down  # exact (Sterbenz), so the step's own rounding does not enter
    bound = derivative_bounds(spline)
    for nu in (1, 2, 3):
        lower_up, lower_down = spline(up, nu=nu - 1), spline(down, nu=nu - 1)
        estimate = (lower_up - lower_down) / step[:, None]
        # Error of the central difference of a cubic: truncation h^2/6 |f'''| (only for nu = 1,
        # as f'''' = 0), Horner rounding <= 8 eps bound[nu-1] per side divided by the step 2h,
        # and the midpoint's offset from u, <= eps |u| |f^(nu+1)|. Safety factor 4.
        truncation = (h**2 / 6.0) * bound[3] if nu == 1 else 0.0
        rounding = 2 * 8 * EPS * bound[nu - 1] / (2 * h)
        asymmetry = EPS * (np.abs(u).max() + 1) * (bound[nu + 1] if nu < 3 else 0.0)
        tol = 4 * (truncation + rounding + asymmetry)
        np.testing.assert_allclose(estimate, spline(u, nu=nu), rtol=0, atol=tol)


@given(st.booleans(), st.data())
def test_c1_across_interior_knots_with_per_knot_tangents(closed, data):
    points, tangents = data.draw(spline_data(closed=closed, min_points=3))
    spline = HermiteSpline(points, tangents, closed=closed)
    c = spline.coefficients
    tol = 1e-12 * data_scale(points, tangents)
    knots = range(spline.n_segments) if closed else range(1, spline.n_segments)
    for k in knots:
        left = c[k - 1]  # the segment arriving at knot k (wraps for closed splines)
        np.testing.assert_allclose(left.sum(axis=0), spline(float(k)), rtol=0, atol=tol)
        np.testing.assert_allclose(
            left[1] + 2 * left[2] + 3 * left[3], spline(float(k), nu=1), rtol=0, atol=tol
        )
    # The same from the left limit through the public call.
    for k in knots:
        if k == 0:
            continue
        eps = 1e-9
        # |f'(k - eps) - f'(k)| <= eps max|f''| (mean value theorem on the left segment).
        bound = derivative_bounds(spline)[2]
        np.testing.assert_allclose(
            spline(k - eps, nu=1), spline(float(k), nu=1), rtol=0, atol=eps * bound + tol
        )


def test_broken_handles_are_kept_per_segment():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    tangents = np.array([[[1.0, 0.0], [1.0, 1.0]], [[0.0, 2.0], [1.0, 0.0]]])
    spline = HermiteSpline(points, tangents)
    assert spline.segment_tangents.shape == (2, 2, 2)
    np.testing.assert_array_equal(spline.segment_tangents, tangents)
    # At the middle knot the left derivative is the incoming [1, 1], the right is [0, 2].
    left = spline.coefficients[0]
    np.testing.assert_allclose(left[1] + 2 * left[2] + 3 * left[3], [1.0, 1.0], atol=1e-15)
    np.testing.assert_array_equal(spline(1.0, nu=1), [0.0, 2.0])
    np.testing.assert_allclose(spline(1.0 - 1e-12, nu=1), [1.0, 1.0], atol=1e-10)
    # C0 still holds: the position is the knot from both sides.
    np.testing.assert_allclose(spline(1.0 - 1e-12), [1.0, 0.0], atol=1e-11)


def test_per_knot_tangents_become_segment_pairs():
    points = np.array([[0.0], [1.0], [4.0]])
    tangents = np.array([[1.0], [2.0], [3.0]])
    open_spline = HermiteSpline(points, tangents)
    np.testing.assert_array_equal(open_spline.segment_tangents, [[[1.0], [2.0]], [[2.0], [3.0]]])
    closed_spline = HermiteSpline(points, tangents, closed=True)
    np.testing.assert_array_equal(
        closed_spline.segment_tangents, [[[1.0], [2.0]], [[2.0], [3.0]], [[3.0], [1.0]]]
    )
    assert closed_spline.n_segments == 3
    assert closed_spline.closed
    assert not open_spline.closed


@pytest.mark.parametrize("dim", [1, 2, 3, 4, 5])
def test_any_dimension(dim):
    rng = np.random.default_rng(dim)
    points = rng.uniform(-10, 10, size=(4, dim))
    tangents = rng.uniform(-10, 10, size=(4, dim))
    spline = HermiteSpline(points, tangents)
    assert spline.dim == dim
    u = np.linspace(0, 3, 13)
    assert spline(u).shape == (13, dim)
    # Each coordinate is an independent scalar Hermite spline.
    tol = 1e-12 * data_scale(points, tangents)
    for d in range(dim):
        scalar = HermiteSpline(points[:, d : d + 1], tangents[:, d : d + 1])
        np.testing.assert_allclose(spline(u)[:, d], scalar(u)[:, 0], rtol=0, atol=tol)
    expected = hand_evaluate(points, tangents, False, u)
    np.testing.assert_allclose(spline(u), expected, rtol=0, atol=tol)


@pytest.mark.parametrize(
    ("u", "shape"),
    [(0.5, (3,)), (np.float64(1.5), (3,)), ([0.5], (1, 3)), (np.linspace(0, 2, 7), (7, 3)),
     (np.full((2, 3), 0.25), (2, 3, 3)), (np.zeros((2, 0)), (2, 0, 3)), (np.zeros(0), (0, 3))],
)  # fmt: skip
def test_output_shapes(u, shape):
    rng = np.random.default_rng(0)
    spline = HermiteSpline(rng.normal(size=(3, 3)), rng.normal(size=(3, 3)))
    for nu in range(4):
        out = spline(u, nu=nu)
        assert out.shape == shape
        assert out.dtype == np.float64


def test_grid_of_parameters_matches_flat_evaluation():
    rng = np.random.default_rng(5)
    spline = HermiteSpline(rng.normal(size=(4, 2)), rng.normal(size=(4, 2)))
    u = rng.uniform(0, 3, size=(2, 3))
    grid_values = spline(u, nu=1)
    for idx in np.ndindex(2, 3):
        np.testing.assert_array_equal(grid_values[idx], spline(u[idx], nu=1))


# -- closed splines --------------------------------------------------------------------------


@given(st.booleans(), st.data())
def test_closed_is_periodic(broken, data):
    points, tangents = data.draw(spline_data(closed=True, per_segment=broken))
    spline = HermiteSpline(points, tangents, closed=True)
    n = spline.n_segments
    # Interior dyadic offsets (away from knots, where broken handles jump), shifted by periods.
    u = (np.arange(n)[:, None] + np.array([0.125, 0.5, 0.875])[None, :]).ravel()
    tol = 1e-12 * data_scale(points, tangents)
    for nu in range(4):
        base = spline(u, nu=nu)
        for shift in (-2 * n, -n, n, 3 * n):
            np.testing.assert_allclose(spline(u + shift, nu=nu), base, rtol=0, atol=tol)
    # Knots: u = 0, n, -n, 2n are the same point.
    for k in (-n, n, 2 * n):
        np.testing.assert_allclose(spline(float(k)), spline(0.0), rtol=0, atol=tol)


@given(st.data())
def test_closed_seam_continuity(data):
    points, tangents = data.draw(spline_data(closed=True))
    spline = HermiteSpline(points, tangents, closed=True)
    n = spline.n_segments
    tol = 1e-12 * data_scale(points, tangents)
    last = spline.coefficients[-1]
    # The last segment's end (t = 1) meets the start of the first: value and first derivative.
    np.testing.assert_allclose(last.sum(axis=0), points[0], rtol=0, atol=tol)
    np.testing.assert_allclose(last[1] + 2 * last[2] + 3 * last[3], tangents[0], atol=tol)
    np.testing.assert_array_equal(spline(0.0), points[0])
    np.testing.assert_allclose(spline(float(n)), spline(0.0), rtol=0, atol=tol)
    np.testing.assert_allclose(spline(float(n), nu=1), spline(0.0, nu=1), rtol=0, atol=tol)
    # Just before the seam (u -> n from below) the value approaches P0.
    eps = 1e-9
    bound = derivative_bounds(spline)[1]  # >= max |f'| on any segment
    np.testing.assert_allclose(spline(n - eps), points[0], rtol=0, atol=eps * bound + tol)
    np.testing.assert_allclose(spline(-eps), points[0], rtol=0, atol=eps * bound + tol)


def test_closed_two_points():
    points = np.array([[0.0, 0.0], [2.0, 0.0]])
    tangents = np.array([[0.0, 1.0], [0.0, -1.0]])
    spline = HermiteSpline(points, tangents, closed=True)
    assert spline.n_segments == 2
    np.testing.assert_array_equal(spline(0.0), [0.0, 0.0])
    np.testing.assert_array_equal(spline(1.0), [2.0, 0.0])
    np.testing.assert_allclose(spline(2.0), [0.0, 0.0], atol=1e-15)
    # Segment 1 runs from P1 back to P0 with tangents T1 -> T0: at t = 1/2 the basis gives
    # h1 P1 + h2 T1 + h3 P0 + h4 T0 = (1/2)(2, 0) + (1/8)(0, -1) + (-1/8)(0, 1) = (1, -1/4).
    np.testing.assert_allclose(spline(1.5), [1.0, -0.25], atol=1e-15)


# -- extrapolation ---------------------------------------------------------------------------


@pytest.mark.parametrize("u", [-1e-9, -1.0, 3.0 + 1e-9, 7.5, [0.5, 4.0], [[1.0], [-0.5]]])
def test_open_spline_rejects_parameters_outside_domain(u):
    rng = np.random.default_rng(1)
    spline = HermiteSpline(rng.normal(size=(4, 2)), rng.normal(size=(4, 2)))
    with pytest.raises(ValueError, match="`u`"):
        spline(u)
    with pytest.raises(ValueError, match="`u`"):
        spline(u, nu=2, out_of_range="error")


def test_domain_ends_are_accepted():
    rng = np.random.default_rng(1)
    spline = HermiteSpline(rng.normal(size=(4, 2)), rng.normal(size=(4, 2)))
    assert spline(0.0).shape == (2,)
    assert spline(3.0).shape == (2,)
    assert spline.out_of_range == "error"


@given(st.data())
def test_extrapolation_continues_end_cubics(data):
    points, tangents = data.draw(spline_data(min_points=3))
    spline = HermiteSpline(points, tangents, out_of_range="extrapolate")
    assert spline.out_of_range == "extrapolate"
    n_segments = spline.n_segments
    before = np.array([-2.0, -0.75, -0.125])
    after = n_segments + np.array([0.125, 1.0, 2.5])
    first = (points[0], tangents[0], points[1], tangents[1])
    last = (points[-2], tangents[-2], points[-1], tangents[-1])
    # |t| <= 3.5 outside, so the end cubics' values are within 4^3 * scale * 6.
    tol = 1e-12 * data_scale(points, tangents) * 64
    for nu in range(4):
        np.testing.assert_allclose(
            spline(before, nu=nu), segment_polynomial(*first, before, nu), rtol=0, atol=tol
        )
        expected = segment_polynomial(*last, after - (n_segments - 1), nu)
        np.testing.assert_allclose(spline(after, nu=nu), expected, rtol=0, atol=tol)
    # The per-call override works both ways.
    plain = HermiteSpline(points, tangents)
    np.testing.assert_array_equal(plain(after, out_of_range="extrapolate"), spline(after))
    with pytest.raises(ValueError, match="`u`"):
        spline(after, out_of_range="error")


@pytest.mark.parametrize("u", [1e6, 1e15, 1e19, 1e20, 1e300])
def test_extrapolation_far_beyond_the_ends(u):
    # Segment 0: P0 = 0, T0 = 1, P1 = 1, T1 = 1, so c = [0, 1, 0, 0]: x = t.
    # Segment 1: P0 = 1, T0 = 3, P1 = 2, T1 = 3, so c = M @ [1, 3, 2, 3] = [1, 3, -6, 4]:
    # x = 1 + 3t - 6t^2 + 4t^3 (check: x(1) = 2, x'(1) = 3 - 12 + 12 = 3), x''' = 24.
    # Far outside, the end cubics are still the ones continued ("any real value").
    points = np.array([[0.0], [1.0], [2.0]])
    tangents = np.array([[[1.0], [1.0]], [[3.0], [3.0]]])
    spline = HermiteSpline(points, tangents, out_of_range="extrapolate")
    np.testing.assert_allclose(spline(-u), [-u], rtol=1e-12)
    if u < 1e100:  # beyond that the last cubic overflows float64 (in the library and here)
        t = u - 1.0
        expected = 1 + 3 * t - 6 * t**2 + 4 * t**3
        np.testing.assert_allclose(spline(u), [expected], rtol=1e-12)
    np.testing.assert_allclose(spline(u, nu=3), [24.0], rtol=1e-12)
    np.testing.assert_allclose(spline(-u, nu=3), [0.0], atol=0)


@pytest.mark.parametrize("u", [1e6, -1e6, 1e19, -1e19, 1e20, 1e300])
def test_closed_spline_wraps_huge_parameters_onto_the_curve(u):
    # A closed spline is periodic for any real u, so every value lies on the curve, hence in
    # the bounding box of the Bezier control points (convex hull property).
    points = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0]])
    tangents = np.array([[1.0, -1.0], [1.0, 1.0], [-2.0, 1.0]])
    spline = HermiteSpline(points, tangents, closed=True)
    control = spline.to_bezier().reshape(-1, 2)
    value = spline(u)
    assert np.all(value >= control.min(axis=0) - 1e-12)
    assert np.all(value <= control.max(axis=0) + 1e-12)


# -- clamping and the out_of_range option ----------------------------------------------------


@given(st.booleans(), st.data())
def test_clamp_evaluates_at_the_nearest_end(broken, data):
    points, tangents = data.draw(spline_data(min_points=2, per_segment=broken))
    spline = HermiteSpline(points, tangents, out_of_range="clamp")
    n = spline.n_segments
    before = np.array([-1e300, -2.5, -1e-300, -0.0])
    after = n + np.array([1e-12, 0.5, 7.0, 1e300])
    inside = grid(n)
    reference = HermiteSpline(points, tangents)  # "error": the same curve on the domain
    for nu in range(4):
        # values and derivatives at the clipped parameter, exactly
        np.testing.assert_array_equal(spline(before, nu=nu), np.tile(spline(0.0, nu=nu), (4, 1)))
        np.testing.assert_array_equal(
            spline(after, nu=nu), np.tile(spline(float(n), nu=nu), (4, 1))
        )
        np.testing.assert_array_equal(spline(inside, nu=nu), reference(inside, nu=nu))
        np.testing.assert_array_equal(
            reference(after, nu=nu, out_of_range="clamp"), spline(after, nu=nu)
        )


def test_clamp_by_hand():
    # x = u on one segment (P0 = 0, P1 = 1, T = 1): clamped x is min(max(u, 0), 1), x' = 1
    spline = HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]], out_of_range="clamp")
    u = np.array([[-3.0, 0.25], [1.0, 4.5]])
    u_copy = u.copy()
    np.testing.assert_array_equal(spline(u)[..., 0], [[0.0, 0.25], [1.0, 1.0]])
    np.testing.assert_array_equal(spline(u, nu=1)[..., 0], np.ones((2, 2)))
    np.testing.assert_array_equal(spline(u, nu=2)[..., 0], np.zeros((2, 2)))
    np.testing.assert_array_equal(u, u_copy)  # the caller's parameters are not clipped
    np.testing.assert_array_equal(spline(-3.0, out_of_range="extrapolate"), [-3.0])
    with pytest.raises(ValueError, match=r"`u` must lie in \[0, 1\] .* got -3\.0"):
        spline(u, out_of_range="error")


@pytest.mark.parametrize("mode", ["error", "clamp", "extrapolate"])
def test_closed_splines_wrap_whatever_out_of_range_says(mode):
    rng = np.random.default_rng(11)
    points, tangents = rng.normal(size=(4, 2)), rng.normal(size=(4, 2))
    wrapping = HermiteSpline(points, tangents, closed=True)
    spline = HermiteSpline(points, tangents, closed=True, out_of_range=mode)
    assert spline.out_of_range == mode
    u = np.array([-9.375, -0.5, 4.25, 13.5])  # dyadic: wrapping is exact
    for nu in range(4):
        np.testing.assert_array_equal(spline(u, nu=nu), wrapping(u, nu=nu))
        np.testing.assert_array_equal(spline(u, nu=nu), spline(u % 4.0, nu=nu))
        for override in ("error", "clamp", "extrapolate"):
            np.testing.assert_array_equal(
                spline(u, nu=nu, out_of_range=override), wrapping(u, nu=nu)
            )


@pytest.mark.parametrize("mode", [None, "wrap", "Clamp", 0, ["clamp"]])
def test_bad_out_of_range_is_refused_by_name(mode):
    points, tangents = [[0.0], [1.0]], np.ones((2, 1))  # x = u
    if mode is not None:  # None is the call's "keep the spline's policy"
        with pytest.raises(ValueError, match="`out_of_range` must be one of"):
            HermiteSpline(points, tangents, out_of_range=mode)
        with pytest.raises(ValueError, match="`out_of_range` must be one of"):
            HermiteSpline(points, tangents)(0.5, out_of_range=mode)
    else:
        with pytest.raises(ValueError, match="`out_of_range` must be one of"):
            HermiteSpline(points, tangents, out_of_range=mode)
        np.testing.assert_array_equal(
            HermiteSpline(points, tangents)(0.5, out_of_range=mode), [0.5]
        )


@pytest.mark.parametrize("mode", ["error", "clamp", "extrapolate"])
def test_out_of_range_is_kept_by_copies_and_value_semantics(mode):
    rng = np.random.default_rng(12)
    points, tangents = rng.normal(size=(4, 2)), rng.normal(size=(4, 2))
    spline = HermiteSpline(points, tangents, out_of_range=mode)
    others = [
        HermiteSpline(points, tangents, out_of_range=m) for m in ("error", "clamp", "extrapolate")
    ]
    assert [spline == other for other in others] == [
        m == mode for m in ("error", "clamp", "extrapolate")
    ]
    copy = pickle.loads(pickle.dumps(spline))  # loads without a DeprecationWarning
    assert copy == spline
    assert hash(copy) == hash(spline)
    assert copy.out_of_range == mode
    assert spline.derived(("mode",), lambda twin: twin.out_of_range) == mode
    edited = spline.with_segments(points, 1, 2, spline.segment_tangents[1:2])
    assert edited.out_of_range == mode
    assert edited == spline
    assert ("out_of_range" in repr(spline)) == (mode != "error")
    assert HermiteSpline.from_bezier(spline.to_bezier(), out_of_range=mode).out_of_range == mode


# -- Bezier ----------------------------------------------------------------------------------


def bernstein(control, t):
    """Cubic Bezier by the Bernstein form, shape (..., dim)."""
    t = np.asarray(t)[..., None]
    s = 1 - t
    return (
        s**3 * control[0]
        + 3 * s**2 * t * control[1]
        + 3 * s * t**2 * control[2]
        + (t**3 * control[3])
    )


def test_from_bezier_hand_made_control_points():
    p0, h0, h1, p1 = [0.0, 0.0], [0.5, 1.0], [1.5, 2.0], [2.0, 0.0]
    h2, h3, p2 = [2.5, -2.0], [4.0, 1.0], [5.0, 0.5]
    control = np.array([[p0, h0, h1, p1], [p1, h2, h3, p2]])
    spline = HermiteSpline.from_bezier(control)
    np.testing.assert_array_equal(spline.points, [p0, p1, p2])
    # Tangents 3 (handle_out - P0) and 3 (P1 - handle_in), by hand.
    expected = np.array([[[1.5, 3.0], [1.5, -6.0]], [[1.5, -6.0], [3.0, -1.5]]])
    np.testing.assert_array_equal(spline.segment_tangents, expected)
    t = np.linspace(0, 1, 9)
    np.testing.assert_allclose(spline(t), bernstein(control[0], t), rtol=0, atol=1e-14)
    np.testing.assert_allclose(spline(1 + t), bernstein(control[1], t), rtol=0, atol=1e-14)
    np.testing.assert_allclose(spline.to_bezier(), control, rtol=0, atol=1e-15)


def test_from_bezier_closed_and_flags():
    control = np.array(
        [[[0.0, 0.0], [1.0, 1.0], [2.0, 1.0], [3.0, 0.0]],
         [[3.0, 0.0], [2.0, -1.0], [1.0, -1.0], [0.0, 0.0]]]
    )  # fmt: skip
    spline = HermiteSpline.from_bezier(control, closed=True)
    assert spline.closed
    assert spline.n_segments == 2
    t = np.linspace(0, 1, 5)
    np.testing.assert_allclose(spline(t), bernstein(control[0], t), atol=1e-14)
    np.testing.assert_allclose(spline(1 + t), bernstein(control[1], t), atol=1e-14)
    assert HermiteSpline.from_bezier(control[:1]).out_of_range == "error"
    for mode in ("error", "clamp", "extrapolate"):
        assert HermiteSpline.from_bezier(control[:1], out_of_range=mode).out_of_range == mode


@given(st.booleans(), st.booleans(), st.data())
def test_bezier_round_trip(closed, broken, data):
    points, tangents = data.draw(spline_data(closed=closed, per_segment=broken))
    spline = HermiteSpline(points, tangents, closed=closed)
    control = spline.to_bezier()
    assert control.shape == (spline.n_segments, 4, spline.dim)
    back = HermiteSpline.from_bezier(control, closed=closed)
    np.testing.assert_array_equal(back.points, spline.points)
    # 3 ((P + T/3) - P) = T up to rounding of order eps (|P| + |T|).
    tol = 1e-12 * data_scale(points, tangents)
    np.testing.assert_allclose(back.segment_tangents, spline.segment_tangents, rtol=0, atol=tol)
    u = grid(spline.n_segments, per_unit=4)
    np.testing.assert_allclose(back(u), spline(u), rtol=0, atol=tol)
    # Each segment evaluates as its Bezier curve.
    t = np.linspace(0, 1, 5)
    for i in range(spline.n_segments):
        np.testing.assert_allclose(spline(i + t), bernstein(control[i], t), rtol=0, atol=tol)


@pytest.mark.parametrize("closed", [False, True])
def test_from_bezier_rejects_gaps(closed):
    control = np.array(
        [[[0.0, 0.0], [1.0, 1.0], [2.0, 1.0], [3.0, 0.0]],
         [[3.0, 0.1], [2.0, -1.0], [1.0, -1.0], [0.0, 0.0]]]
    )  # fmt: skip
    with pytest.raises(ValueError, match="`control_points`"):
        HermiteSpline.from_bezier(control, closed=closed)


def test_from_bezier_rejects_open_loop_closure_gap():
    control = np.array(
        [[[0.0, 0.0], [1.0, 1.0], [2.0, 1.0], [3.0, 0.0]],
         [[3.0, 0.0], [2.0, -1.0], [1.0, -1.0], [0.5, 0.0]]]
    )  # fmt: skip
    HermiteSpline.from_bezier(control)  # fine when open
    with pytest.raises(ValueError, match="`control_points`"):
        HermiteSpline.from_bezier(control, closed=True)


@pytest.mark.parametrize(
    "control",
    [np.zeros((2, 3, 2)), np.zeros((4, 2)), np.zeros((0, 4, 2)), np.zeros((1, 4, 2, 1)),
     [[[0.0], [np.nan], [1.0], [2.0]]], "abc"],
)  # fmt: skip
def test_from_bezier_bad_shapes(control):
    with pytest.raises((ValueError, TypeError), match="`control_points`"):
        HermiteSpline.from_bezier(control)


def test_from_bezier_single_closed_segment_rejected():
    control = np.array([[[0.0, 0.0], [1.0, 1.0], [2.0, 1.0], [0.0, 0.0]]])
    with pytest.raises(ValueError, match="`control_points`"):
        HermiteSpline.from_bezier(control, closed=True)


# -- PPoly -----------------------------------------------------------------------------------


@given(st.booleans(), st.booleans(), st.data())
def test_ppoly_agrees(closed, broken, data):
    points, tangents = data.draw(spline_data(closed=closed, per_segment=broken))
    spline = HermiteSpline(points, tangents, closed=closed)
    ppoly = spline.to_ppoly()
    n = spline.n_segments
    np.testing.assert_array_equal(ppoly.x, np.arange(n + 1))
    # a 1-D spline gives a scalar-valued PPoly (so roots() works), others one axis per dim
    assert ppoly.c.shape == ((4, n) if spline.dim == 1 else (4, n, spline.dim))
    u = grid(n)
    if closed:  # periodic: dyadic parameters outside the domain wrap exactly
        u = np.concatenate([u, u - n, u + 2 * n, [-0.375, n + 0.625]])
    tol = 1e-12 * data_scale(points, tangents)
    for nu in range(4):
        values = ppoly(u, nu).reshape(u.size, spline.dim)
        np.testing.assert_allclose(values, spline(u, nu=nu), rtol=0, atol=tol)


def test_ppoly_of_a_1d_spline_is_scalar_valued_and_finds_roots():
    # s(u) = u^3 - 3u^2 + 2u on one segment has roots 0, 1, 2 on [0, 2] (Hermite data from it)
    cubic = np.polynomial.Polynomial([0.0, 2.0, -3.0, 1.0])
    slope = cubic.deriv()
    spline = HermiteSpline([[cubic(0.0)], [cubic(1.0)], [cubic(2.0)]],
                           [[slope(0.0)], [slope(1.0)], [slope(2.0)]])  # fmt: skip
    ppoly = spline.to_ppoly()
    assert ppoly.c.shape == (4, 2)
    roots = ppoly.roots()
    assert roots.dtype == np.float64
    np.testing.assert_allclose(np.unique(roots.round(12)), [0.0, 1.0, 2.0], rtol=0, atol=1e-12)
    crossings = ppoly.solve(0.375, extrapolate=False)  # (u - 0.5)(u^2 - 2.5u + 0.75) = 0
    np.testing.assert_allclose(crossings, [(2.5 - np.sqrt(3.25)) / 2, 0.5], rtol=0, atol=1e-12)


@pytest.mark.parametrize("closed", [False, True])
def test_zero_tangents_give_exactly_zero_derivatives_at_their_knots(closed):
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.2, 0.0], [2.3, 1.1, 0.4], [0.7, 2.9, 1.3]])
    tangents = np.array([[0.0, 0.0, 0.0], [0.9, 0.4, 0.1], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    spline = HermiteSpline(points, tangents, closed=closed)
    knots = np.arange(points.shape[0]) + 0.0  # closed: u = 3 starts the closing segment
    np.testing.assert_array_equal(spline(knots, nu=1)[[0, 2, 3]], 0.0)
    np.testing.assert_array_equal(spline(knots), points)


def test_ppoly_extrapolation_modes():
    rng = np.random.default_rng(3)
    points, tangents = rng.normal(size=(3, 2)), rng.normal(size=(3, 2))
    assert np.isnan(HermiteSpline(points, tangents).to_ppoly()(2.5)).all()
    extrapolating = HermiteSpline(points, tangents, out_of_range="extrapolate")
    u = np.array([-1.5, 2.5, 4.0])
    np.testing.assert_allclose(extrapolating.to_ppoly()(u), extrapolating(u), atol=1e-12)
    # scipy cannot clamp: a clamping spline's PPoly gives NaN outside, as an erroring one's
    assert np.isnan(HermiteSpline(points, tangents, out_of_range="clamp").to_ppoly()(u)).all()
    assert HermiteSpline(points, tangents, closed=True).to_ppoly().extrapolate == "periodic"


# -- immutability and dtypes -----------------------------------------------------------------


def test_inputs_are_not_modified_nor_shared():
    rng = np.random.default_rng(7)
    points, tangents = rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    points_copy, tangents_copy = points.copy(), tangents.copy()
    u = np.array([0.5, 1.5, 2.25])
    u_copy = u.copy()
    spline = HermiteSpline(points, tangents)
    before = spline(u)
    spline(u, nu=2)
    spline.to_bezier()
    spline.to_ppoly()
    np.testing.assert_array_equal(points, points_copy)
    np.testing.assert_array_equal(tangents, tangents_copy)
    np.testing.assert_array_equal(u, u_copy)
    # Mutating the caller's arrays afterwards does not change the spline.
    points[:] = 0.0
    tangents[:] = 0.0
    np.testing.assert_array_equal(spline(u), before)
    np.testing.assert_array_equal(spline.points, points_copy)

    control = spline.to_bezier()
    control_copy = control.copy()
    HermiteSpline.from_bezier(control)
    np.testing.assert_array_equal(control, control_copy)


def test_arrays_are_read_only():
    spline = HermiteSpline(np.zeros((3, 2)), np.ones((3, 2)))
    for array in (spline.points, spline.segment_tangents, spline.coefficients):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1.0
        with pytest.raises(ValueError, match="read-only"):
            array += 1.0
    np.testing.assert_array_equal(spline.points, np.zeros((3, 2)))


def test_integer_input_gives_float64():
    spline = HermiteSpline([[0, 0], [3, 0], [3, 3]], [[3, 0], [0, 3], [0, 3]])
    for array in (spline.points, spline.segment_tangents, spline.coefficients):
        assert array.dtype == np.float64
    assert spline(1).dtype == np.float64
    assert spline(np.array([0, 1, 2])).dtype == np.float64
    # Segment 0: P0 = (0, 0), T0 = (3, 0), P1 = (3, 0), T1 = (0, 3); at t = 1/2 the basis
    # gives (1/2)(0,0) + (1/8)(3,0) + (1/2)(3,0) + (-1/8)(0,3) = (15/8, -3/8).
    np.testing.assert_allclose(spline(0.5), [15 / 8, -3 / 8], atol=1e-15)


def test_repr_mentions_sizes():
    text = repr(HermiteSpline(np.zeros((3, 2)), np.ones((3, 2)), closed=True))
    assert "n_segments=3" in text
    assert "dim=2" in text


# -- validation ------------------------------------------------------------------------------


GOOD_TANGENTS = np.ones((3, 2))

BAD_POINTS = [
    ([[0.0, 0.0]], ValueError),
    (np.zeros((0, 2)), ValueError),
    ([], ValueError),
    ([0.0, 1.0, 2.0], ValueError),
    (np.zeros((3, 2, 1)), ValueError),
    (np.zeros((3, 0)), ValueError),
    (5.0, ValueError),
    ([[0.0, 0.0], [np.nan, 1.0], [2.0, 2.0]], ValueError),
    ([[0.0, 0.0], [1.0, np.inf], [2.0, 2.0]], ValueError),
    ([[0.0, 0.0], [1.0, -np.inf], [2.0, 2.0]], ValueError),
    ([[0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0]], ValueError),
    ([["a", "b"], ["c", "d"], ["e", "f"]], TypeError),
    ("points", TypeError),
    (np.zeros((3, 2), dtype=complex), TypeError),
    ([[0, 0], [1, None], [2, 2]], TypeError),
]


@pytest.mark.parametrize(("points", "error"), BAD_POINTS)
def test_bad_points(points, error):
    tangents = np.ones((3, 2))
    with pytest.raises(error, match="`points`"):
        HermiteSpline(points, tangents)


@pytest.mark.parametrize("closed", [False, True])
def test_single_point_rejected_open_and_closed(closed):
    with pytest.raises(ValueError, match="`points`"):
        HermiteSpline([[1.0, 2.0]], [[0.0, 0.0]], closed=closed)


BAD_TANGENTS = [
    (np.ones((2, 2)), False, ValueError),  # one per point, too few
    (np.ones((4, 2)), False, ValueError),  # too many
    (np.ones((3, 3)), False, ValueError),  # wrong dimension
    (np.ones((3, 2, 2)), False, ValueError),  # per-segment, but 3 segments for an open spline
    (np.ones((2, 2, 2)), True, ValueError),  # per-segment, but a closed spline has 3
    (np.ones((2, 3, 2)), False, ValueError),  # three per segment
    (np.ones(6), False, ValueError),  # flat
    (np.ones((3, 2, 1, 1)), False, ValueError),  # rank 4
    (1.0, False, ValueError),  # scalar
    ([[0.0, 0.0], [np.nan, 0.0], [0.0, 0.0]], False, ValueError),
    ([[0.0, 0.0], [np.inf, 0.0], [0.0, 0.0]], False, ValueError),
    (np.full((2, 2, 2), -np.inf), False, ValueError),
    ([["a", "b"], ["c", "d"], ["e", "f"]], False, TypeError),
    (np.ones((3, 2)) * 1j, False, TypeError),
    (np.ones((3, 2), dtype=object), False, TypeError),
]


@pytest.mark.parametrize(("tangents", "closed", "error"), BAD_TANGENTS)
def test_bad_tangents(tangents, closed, error):
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    with pytest.raises(error, match="`tangents`"):
        HermiteSpline(points, tangents, closed=closed)


@pytest.mark.parametrize("nu", [-1, 4, 1.5, True, "0"])
def test_call_bad_nu(nu):
    spline = HermiteSpline(np.zeros((2, 1)), np.ones((2, 1)))
    with pytest.raises((ValueError, TypeError), match="`nu`"):
        spline(0.5, nu=nu)


@pytest.mark.parametrize(
    ("u", "error"),
    [(np.nan, ValueError), ([0.5, np.inf], ValueError), ([-np.inf], ValueError),
     ("0.5", TypeError), (0.5j, TypeError)],
)  # fmt: skip
@pytest.mark.parametrize("closed", [False, True])
def test_call_bad_u(u, error, closed):
    for mode in ("error", "clamp", "extrapolate"):
        spline = HermiteSpline(np.zeros((2, 1)), np.ones((2, 1)), closed=closed, out_of_range=mode)
        with pytest.raises(error, match="`u`"):
            spline(u)


# -- deprecated spellings (until hermite 0.3) ------------------------------------------------


def deprecated_line():
    rng = np.random.default_rng(13)
    return rng.normal(size=(4, 2)), rng.normal(size=(4, 2))


@pytest.mark.parametrize(("flag", "mode"), [(True, "extrapolate"), (False, "error")])
def test_constructor_extrapolate_keyword_is_deprecated(flag, mode):
    points, tangents = deprecated_line()
    with pytest.warns(
        DeprecationWarning, match=r"HermiteSpline\(extrapolate=.*out_of_range="
    ) as caught:
        old = HermiteSpline(points, tangents, extrapolate=flag)
    assert caught[0].filename == __file__  # the warning points at the caller's line
    new = HermiteSpline(points, tangents, out_of_range=mode)
    assert old == new
    assert old.out_of_range == mode
    u = np.array([-0.5, 1.5, 3.0])
    if flag:
        np.testing.assert_array_equal(old(u), new(u))
    np.testing.assert_array_equal(old(u[1:]), new(u[1:]))


def test_constructor_options_by_position_are_deprecated():
    points, tangents = deprecated_line()
    with pytest.warns(DeprecationWarning, match="passing closed to HermiteSpline by position"):
        closed = HermiteSpline(points, tangents, True)
    assert closed == HermiteSpline(points, tangents, closed=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        old = HermiteSpline(points, tangents, False, True)
    messages = [str(w.message) for w in caught]
    assert all(w.category is DeprecationWarning for w in caught)
    assert any("passing closed, extrapolate to HermiteSpline by position" in m for m in messages)
    assert any("HermiteSpline(extrapolate=True)" in m for m in messages)
    assert old == HermiteSpline(points, tangents, out_of_range="extrapolate")


def test_constructor_refuses_out_of_range_and_extrapolate_together():
    points, tangents = deprecated_line()
    for mode in ("error", "clamp", "extrapolate"):  # an explicit "error" counts as given
        with pytest.raises(TypeError, match="got `out_of_range` and the deprecated `extrapolate`"):
            HermiteSpline(points, tangents, out_of_range=mode, extrapolate=True)
    with pytest.raises(TypeError, match="`extrapolate` must be True or False, got 'yes'"):
        HermiteSpline(points, tangents, extrapolate="yes")


def test_extrapolate_property_is_deprecated():
    points, tangents = deprecated_line()
    for mode in ("error", "clamp", "extrapolate"):
        spline = HermiteSpline(points, tangents, out_of_range=mode)
        with pytest.warns(DeprecationWarning, match=r"HermiteSpline\.extrapolate is deprecated"):
            flag = spline.extrapolate
        assert flag is (mode == "extrapolate")


@pytest.mark.parametrize(("flag", "mode"), [(True, "extrapolate"), (False, "error")])
def test_call_extrapolate_keyword_is_deprecated(flag, mode):
    points, tangents = deprecated_line()
    spline = HermiteSpline(points, tangents, out_of_range="clamp")
    u = np.array([-0.5, 1.5, 3.5]) if flag else np.array([0.5, 1.5])
    for nu in range(4):
        with pytest.warns(DeprecationWarning, match=r"spline\(extrapolate=") as caught:
            old = spline(u, nu=nu, extrapolate=flag)
        assert caught[0].filename == __file__
        np.testing.assert_array_equal(old, spline(u, nu=nu, out_of_range=mode))
    if not flag:
        with (
            pytest.warns(DeprecationWarning, match=r"spline\(extrapolate=False\)"),
            pytest.raises(ValueError, match="`u` must lie"),
        ):
            spline(3.5, extrapolate=False)
    with pytest.raises(TypeError, match="got `out_of_range` and the deprecated `extrapolate`"):
        spline(u, out_of_range=mode, extrapolate=flag)


@pytest.mark.parametrize(("flag", "mode"), [(True, "extrapolate"), (False, "error")])
def test_call_extrapolate_by_position_is_deprecated(flag, mode):
    points, tangents = deprecated_line()
    spline = HermiteSpline(points, tangents, out_of_range="clamp")
    u = np.array([-0.5, 1.5, 3.5]) if flag else np.array([0.5, 1.5])
    with pytest.warns(DeprecationWarning, match=rf"spline\(extrapolate={flag}\)") as caught:
        old = spline(u, 1, flag)  # the 0.1 signature: spline(u, nu, extrapolate)
    assert caught[0].filename == __file__
    np.testing.assert_array_equal(old, spline(u, 1, out_of_range=mode))
    with pytest.warns(DeprecationWarning, match=rf"spline\(extrapolate={flag}\)"):
        assert spline(u, 0, np.bool_(flag)).shape == (u.size, 2)


def test_from_bezier_extrapolate_and_positional_closed_are_deprecated():
    control = HermiteSpline(*deprecated_line(), closed=True).to_bezier()
    with pytest.warns(DeprecationWarning, match=r"from_bezier\(extrapolate=True\)") as caught:
        old = HermiteSpline.from_bezier(control[:1], extrapolate=True)
    assert caught[0].filename == __file__
    assert old == HermiteSpline.from_bezier(control[:1], out_of_range="extrapolate")
    positional = "passing closed to HermiteSpline.from_bezier by position"
    with pytest.warns(DeprecationWarning, match=positional):
        loop = HermiteSpline.from_bezier(control, True)
    assert loop == HermiteSpline.from_bezier(control, closed=True)
    with pytest.raises(TypeError, match="got `out_of_range` and the deprecated `extrapolate`"):
        HermiteSpline.from_bezier(control[:1], out_of_range="clamp", extrapolate=False)
