"""The numba evaluation kernel against its NumPy reference, and both against first principles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hermite import _spline_kernels as kernels
from hermite import _spline_reference as reference


def random_case(seed):
    rng = np.random.default_rng(seed)
    n_segments = int(rng.integers(1, 7))
    dim = int(rng.integers(1, 5))
    coefficients = np.ascontiguousarray(rng.uniform(-10, 10, size=(n_segments, 4, dim)))
    inside = rng.uniform(0, n_segments, size=40)
    outside = rng.uniform(-3 * n_segments - 2, 4 * n_segments + 2, size=40)
    special = np.array(
        [0.0, -0.0, float(n_segments), -1.0, -float(n_segments), 2.0 * n_segments,
         n_segments - 1e-12, 1e-300, -1e-300, -1e-12, 0.5, *range(n_segments + 1)]
    )  # fmt: skip
    u = np.ascontiguousarray(np.concatenate([inside, outside, special]))
    return coefficients, u


def end_of(coefficients):
    """The last knot's point and tangent (2, dim), as the spline passes them to the kernels."""
    last = coefficients[-1]
    return np.ascontiguousarray([last.sum(axis=0), last[1] + 2 * last[2] + 3 * last[3]])


def descending_polyval_reference(coefficients, u, nu, periodic):
    """First principles: wrap, locate by floor, evaluate the segment's derivative by polyval."""
    n_segments = coefficients.shape[0]
    out = np.empty((u.shape[0], coefficients.shape[2]))
    for q, value in enumerate(u):
        if periodic:
            value = value % n_segments  # exact for floats (fmod semantics, sign of divisor)
        i = min(max(math.floor(value), 0), n_segments - 1)
        for d in range(coefficients.shape[2]):
            poly = np.polyder(coefficients[i, ::-1, d], nu) if nu else coefficients[i, ::-1, d]
            out[q, d] = np.polyval(poly, value - i)
    return out


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("nu", [0, 1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_kernel_matches_reference(seed, nu, periodic):
    coefficients, u = random_case(seed)
    fast = kernels.spline_evaluate(coefficients, end_of(coefficients), u, nu, periodic)
    slow = reference.spline_evaluate(coefficients, end_of(coefficients), u, nu, periodic)
    assert fast.shape == slow.shape == (u.shape[0], coefficients.shape[2])
    assert fast.dtype == np.float64
    scale = float(np.abs(slow).max())
    np.testing.assert_allclose(fast, slow, rtol=1e-13, atol=1e-13 * scale)
    # Both against an independent evaluation. Horner vs polyval rounding is a few eps times
    # sum |c_k| |t|^k, with |t| up to ~4 n_segments + 3 outside the domain.
    expected = descending_polyval_reference(coefficients, u, nu, periodic)
    t_max = 4.0 * coefficients.shape[0] + 3.0
    bound = 6.0 * 40.0 * np.abs(coefficients).max() * t_max**3
    np.testing.assert_allclose(slow, expected, rtol=0, atol=1e-14 * bound)


@pytest.mark.parametrize("periodic", [False, True])
def test_kernel_accepts_read_only_inputs_and_does_not_modify_them(periodic):
    coefficients, u = random_case(42)
    coefficients_copy, u_copy = coefficients.copy(), u.copy()
    end = end_of(coefficients)
    end.flags.writeable = False
    coefficients.flags.writeable = False
    u.flags.writeable = False
    fast = kernels.spline_evaluate(coefficients, end, u, 1, periodic)
    np.testing.assert_array_equal(coefficients, coefficients_copy)
    np.testing.assert_array_equal(u, u_copy)
    slow = reference.spline_evaluate(
        coefficients_copy, end_of(coefficients_copy), u_copy, 1, periodic
    )
    np.testing.assert_allclose(fast, slow, rtol=1e-13, atol=1e-13 * np.abs(slow).max())


def test_kernel_empty_parameters():
    coefficients, _ = random_case(0)
    out = kernels.spline_evaluate(coefficients, end_of(coefficients), np.zeros(0), 0, False)
    assert out.shape == (0, coefficients.shape[2])


@pytest.mark.parametrize("u", [1e6, 1e15, 9.3e18, 1e19, 1e20, -1e19, -1e20, 1e300, -1e300])
@pytest.mark.parametrize("periodic", [False, True])
def test_kernel_matches_reference_for_huge_parameters(u, periodic):
    # "Same interface and results" holds for any finite u, not just moderate ones.
    coefficients, _ = random_case(3)
    coefficients = np.ascontiguousarray(coefficients[:, :, :1])
    params = np.array([u])
    with np.errstate(over="ignore", invalid="ignore"):
        slow = reference.spline_evaluate(coefficients, end_of(coefficients), params, 3, periodic)
        fast = kernels.spline_evaluate(coefficients, end_of(coefficients), params, 3, periodic)
    # nu = 3 is the constant 6 c3 of the located segment, so this compares segment choice.
    np.testing.assert_allclose(fast, slow, rtol=1e-13)
    index, t = reference.locate_segments(params, coefficients.shape[0], periodic)
    fast_index, fast_t = kernels.locate_segment(u, coefficients.shape[0], periodic)
    assert fast_index == int(index[0])
    assert fast_t == pytest.approx(float(t[0]), rel=1e-13)
    if periodic:  # wrapped parameters always land on the curve: 0 <= t <= 1
        assert 0.0 <= fast_t <= 1.0


# -- locating segments -----------------------------------------------------------------------

# (u, n_segments, periodic, expected index, expected t), from the documented convention:
# segment i covers [i, i + 1), the last is closed, outside values extrapolate the end
# segments, periodic values wrap into [0, n_segments) first.
LOCATIONS = [
    (0.0, 3, False, 0, 0.0),
    (1.0, 3, False, 1, 0.0),
    (2.0, 3, False, 2, 0.0),
    (3.0, 3, False, 2, 1.0),
    (2.5, 3, False, 2, 0.5),
    (0.25, 3, False, 0, 0.25),
    (-0.5, 3, False, 0, -0.5),
    (-2.0, 3, False, 0, -2.0),
    (4.5, 3, False, 2, 2.5),
    (0.0, 1, False, 0, 0.0),
    (1.0, 1, False, 0, 1.0),
    (7.0, 1, False, 0, 7.0),
    (3.0, 3, True, 0, 0.0),
    (-0.5, 3, True, 2, 0.5),
    (-3.0, 3, True, 0, 0.0),
    (-1.0, 3, True, 2, 0.0),
    (6.25, 3, True, 0, 0.25),
    (-6.75, 3, True, 2, 0.25),
    (5.5, 3, True, 2, 0.5),
    (1.5, 1, True, 0, 0.5),
    (-0.25, 1, True, 0, 0.75),
    (4.0, 4, True, 0, 0.0),
]


@pytest.mark.parametrize(("u", "n_segments", "periodic", "index", "t"), LOCATIONS)
def test_locate_segment_matches_convention_and_reference(u, n_segments, periodic, index, t):
    fast_index, fast_t = kernels.locate_segment(u, n_segments, periodic)
    slow_index, slow_t = reference.locate_segments(np.array([u]), n_segments, periodic)
    assert fast_index == index
    assert int(slow_index[0]) == index
    assert fast_t == t
    assert float(slow_t[0]) == t


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("periodic", [False, True])
def test_locate_segment_agrees_with_locate_segments(seed, periodic):
    coefficients, u = random_case(seed)
    n_segments = coefficients.shape[0]
    u = np.concatenate([u, np.arange(-2 * n_segments, 3 * n_segments + 1, dtype=float)])
    indices, ts = reference.locate_segments(u, n_segments, periodic)
    assert indices.dtype == np.intp
    assert ((indices >= 0) & (indices < n_segments)).all()
    for value, index, t in zip(u, indices, ts, strict=True):
        fast_index, fast_t = kernels.locate_segment(float(value), n_segments, periodic)
        assert fast_index == index
        assert fast_t == pytest.approx(t, rel=1e-13, abs=1e-13)
        # index + t reconstructs u (wrapped when periodic) up to the wrap's rounding.
        target = value - n_segments * math.floor(value / n_segments) if periodic else value
        assert index + t == pytest.approx(target, abs=1e-13 * max(1.0, abs(value)))
        if periodic:
            assert 0.0 <= t <= 1.0


@pytest.mark.parametrize("module", [kernels, reference])
@pytest.mark.parametrize("periodic", [False, True])
def test_the_last_knot_gives_its_own_point_and_tangent_exactly(module, periodic):
    """Where t == 1 (the end of the last segment) nu = 0, 1 return ``end`` bit for bit."""
    coefficients, _ = random_case(5)
    n = coefficients.shape[0]
    end = np.ascontiguousarray(np.random.default_rng(1).uniform(-1, 1, (2, coefficients.shape[2])))
    end[1, 0] = 0.0  # as a zero end tangent would be: exactly zero, not a rounded sum
    u = np.array([float(n)] if not periodic else [-1e-300, -5e-324])  # both land on t == 1
    for nu in (0, 1):
        np.testing.assert_array_equal(module.spline_evaluate(coefficients, end, u, nu, periodic),
                                      np.broadcast_to(end[nu], (u.size, end.shape[1])))  # fmt: skip
    # second derivatives, and every other parameter, still come from the coefficients
    inside = np.array([0.0, n - 0.5])
    np.testing.assert_array_equal(
        module.spline_evaluate(coefficients, end, inside, 1, periodic),
        module.spline_evaluate(coefficients, end_of(coefficients), inside, 1, periodic),
    )
