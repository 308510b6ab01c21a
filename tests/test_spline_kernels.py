"""The evaluation kernel, its uncompiled source and its NumPy twin, against first principles.

Every behaviour test runs once per implementation (:mod:`twins`); cross-checks against the
NumPy reference keep the tolerances at which the implementations agree.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

import twins
from hermite import _spline_kernels as kernels
from hermite import _spline_reference as reference


def _locate_one(u, n_segments, periodic):
    """The reference's vectorised ``locate_segments`` with the kernel's scalar signature."""
    index, t = reference.locate_segments(np.array([u]), n_segments, periodic)
    return int(index[0]), float(t[0])


IMPLEMENTATIONS = twins.implementations(
    [kernels],
    reference,
    ["locate_segment", "spline_evaluate"],
    reference_adapters={"locate_segment": _locate_one},
)
implementation = twins.fixture(IMPLEMENTATIONS)


def test_the_implementations_are_what_their_names_say():
    """kernel: compiled (unless JIT is off); py_func: its Python source; reference: the twin."""
    twins.check_implementations(IMPLEMENTATIONS, reference, adapted=["locate_segment"])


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


def exact_location(u, n_segments, periodic):
    """Segment and local parameter of ``u`` in exact rational arithmetic."""
    value = Fraction(u)
    if periodic:
        value %= n_segments
    index = min(max(math.floor(value), 0), n_segments - 1)
    return index, value - index


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("nu", [0, 1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_evaluation_matches_first_principles(implementation, seed, nu, periodic):
    coefficients, u = random_case(seed)
    got = implementation.spline_evaluate(coefficients, end_of(coefficients), u, nu, periodic)
    assert got.shape == (u.shape[0], coefficients.shape[2])
    assert got.dtype == np.float64
    # Against an independent evaluation. Horner vs polyval rounding is a few eps times
    # sum |c_k| |t|^k, with |t| up to ~4 n_segments + 3 outside the domain.
    expected = descending_polyval_reference(coefficients, u, nu, periodic)
    t_max = 4.0 * coefficients.shape[0] + 3.0
    bound = 6.0 * 40.0 * np.abs(coefficients).max() * t_max**3
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-14 * bound)
    # and against the NumPy twin, which uses the same Horner scheme
    slow = reference.spline_evaluate(coefficients, end_of(coefficients), u, nu, periodic)
    assert slow.shape == got.shape
    scale = float(np.abs(slow).max())
    np.testing.assert_allclose(got, slow, rtol=1e-13, atol=1e-13 * scale)


@pytest.mark.parametrize("periodic", [False, True])
def test_evaluation_accepts_read_only_inputs_and_does_not_modify_them(implementation, periodic):
    coefficients, u = random_case(42)
    coefficients_copy, u_copy = coefficients.copy(), u.copy()
    end = end_of(coefficients)
    end_copy = end.copy()
    end.flags.writeable = False
    coefficients.flags.writeable = False
    u.flags.writeable = False
    got = implementation.spline_evaluate(coefficients, end, u, 1, periodic)
    np.testing.assert_array_equal(coefficients, coefficients_copy)
    np.testing.assert_array_equal(u, u_copy)
    np.testing.assert_array_equal(end, end_copy)
    slow = reference.spline_evaluate(
        coefficients_copy, end_of(coefficients_copy), u_copy, 1, periodic
    )
    np.testing.assert_allclose(got, slow, rtol=1e-13, atol=1e-13 * np.abs(slow).max())
    expected = descending_polyval_reference(coefficients_copy, u_copy, 1, periodic)
    bound = 6.0 * 40.0 * np.abs(coefficients_copy).max() * (4.0 * coefficients.shape[0] + 3.0) ** 3
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-14 * bound)


@pytest.mark.parametrize("nu", [0, 1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_evaluation_of_no_parameters(implementation, nu, periodic):
    coefficients, _ = random_case(0)
    out = implementation.spline_evaluate(
        coefficients, end_of(coefficients), np.zeros(0), nu, periodic
    )
    assert out.shape == (0, coefficients.shape[2])
    assert out.dtype == np.float64


@pytest.mark.parametrize("u", [1e6, 1e15, 9.3e18, 1e19, 1e20, -1e19, -1e20, 1e300, -1e300])
@pytest.mark.parametrize("periodic", [False, True])
def test_huge_parameters(implementation, u, periodic):
    # "Same interface and results" holds for any finite u, not just moderate ones.
    coefficients, _ = random_case(3)
    coefficients = np.ascontiguousarray(coefficients[:, :, :1])
    n_segments = coefficients.shape[0]
    params = np.array([u])
    with np.errstate(over="ignore", invalid="ignore"):
        slow = reference.spline_evaluate(coefficients, end_of(coefficients), params, 3, periodic)
        got = implementation.spline_evaluate(
            coefficients, end_of(coefficients), params, 3, periodic
        )
    # nu = 3 is the constant 6 c3 of the located segment, so this compares segment choice.
    np.testing.assert_allclose(got, slow, rtol=1e-13)
    index, t = reference.locate_segments(params, n_segments, periodic)
    got_index, got_t = implementation.locate_segment(u, n_segments, periodic)
    assert got_index == int(index[0])
    assert got_t == pytest.approx(float(t[0]), rel=1e-13)
    # against exact arithmetic: the segment, its constant third derivative, and t
    exact_index, exact_t = exact_location(u, n_segments, periodic)
    assert got_index == exact_index
    assert float(got[0, 0]) == 6.0 * coefficients[exact_index, 3, 0]
    assert got_t == pytest.approx(float(exact_t), rel=1e-13, abs=1e-13)
    if periodic:  # wrapped parameters always land on the curve: 0 <= t <= 1
        assert 0.0 <= got_t <= 1.0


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
def test_locate_segment_matches_convention(implementation, u, n_segments, periodic, index, t):
    got_index, got_t = implementation.locate_segment(u, n_segments, periodic)
    assert got_index == index
    assert got_t == t


def test_vectorised_locate_segments_matches_convention():
    """The reference's batch form, on all of :data:`LOCATIONS` at once."""
    for n_segments in (1, 3, 4):
        for periodic in (False, True):
            rows = [row for row in LOCATIONS if row[1:3] == (n_segments, periodic)]
            if not rows:
                continue
            u = np.array([row[0] for row in rows])
            index, t = reference.locate_segments(u, n_segments, periodic)
            np.testing.assert_array_equal(index, [row[3] for row in rows])
            np.testing.assert_array_equal(t, [row[4] for row in rows])


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("periodic", [False, True])
def test_locate_segment_agrees_with_locate_segments(implementation, seed, periodic):
    coefficients, u = random_case(seed)
    n_segments = coefficients.shape[0]
    u = np.concatenate([u, np.arange(-2 * n_segments, 3 * n_segments + 1, dtype=float)])
    indices, ts = reference.locate_segments(u, n_segments, periodic)
    assert indices.dtype == np.intp
    assert ((indices >= 0) & (indices < n_segments)).all()
    for value, index, t in zip(u, indices, ts, strict=True):
        got_index, got_t = implementation.locate_segment(float(value), n_segments, periodic)
        assert got_index == index
        assert got_t == pytest.approx(t, rel=1e-13, abs=1e-13)
        # index + t reconstructs u (wrapped when periodic) up to the wrap's rounding.
        target = value - n_segments * math.floor(value / n_segments) if periodic else value
        assert got_index + got_t == pytest.approx(target, abs=1e-13 * max(1.0, abs(value)))
        exact_index, exact_t = exact_location(float(value), n_segments, periodic)
        assert got_index == exact_index
        assert got_t == pytest.approx(float(exact_t), rel=1e-13, abs=1e-13)
        if periodic:
            assert 0.0 <= got_t <= 1.0


@pytest.mark.parametrize("periodic", [False, True])
def test_the_last_knot_gives_its_own_point_and_tangent_exactly(implementation, periodic):
    """Where t == 1 (the end of the last segment) nu = 0, 1 return ``end`` bit for bit."""
    evaluate = implementation.spline_evaluate
    coefficients, _ = random_case(5)
    n = coefficients.shape[0]
    end = np.ascontiguousarray(np.random.default_rng(1).uniform(-1, 1, (2, coefficients.shape[2])))
    end[1, 0] = 0.0  # as a zero end tangent would be: exactly zero, not a rounded sum
    u = np.array([float(n)] if not periodic else [-1e-300, -5e-324])  # both land on t == 1
    for nu in (0, 1):
        np.testing.assert_array_equal(evaluate(coefficients, end, u, nu, periodic),
                                      np.broadcast_to(end[nu], (u.size, end.shape[1])))  # fmt: skip
    # second derivatives, and every other parameter, still come from the coefficients
    inside = np.array([0.0, n - 0.5])
    np.testing.assert_array_equal(
        evaluate(coefficients, end, inside, 1, periodic),
        evaluate(coefficients, end_of(coefficients), inside, 1, periodic),
    )
