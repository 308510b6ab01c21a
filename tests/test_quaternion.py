"""Layer 4a: scalar-first unit quaternions, checked against scipy and hand-derived values.

References are independent of the module under test: scipy.spatial.transform.Rotation and Slerp
(always with ``scalar_first=True``), the quaternion units (i j = k, ...) and quarter turns of the
basis vectors worked out by the right-hand rule.

Tolerances. Unit quaternions have components in [-1, 1], so one Hamilton product or one matrix
entry is a sum of at most four products and carries an error of a few ulp (~1e-15). Comparisons of
two independent computations of the same rotation therefore use 1e-12: three orders of magnitude
of headroom for rounding, while any convention error (order of the product, sign of the vector
part, passive instead of active rotation) is O(1). Identities that involve only one or two
roundings of O(1) values (unit norm after normalising) use a few ulp (1e-15).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp
from scipy.special import ndtri

from hermite import quaternion as quat
from hermite._frame_math import matrix_quaternions
from strategies import float_arrays

EPS = np.finfo(np.float64).eps
TOL = 1e-12  # two independent computations of one rotation (see the module docstring)
ULP_TOL = 1e-15  # a handful of roundings of O(1) values (~4.5 eps)

QI = np.array([0.0, 1.0, 0.0, 0.0])
QJ = np.array([0.0, 0.0, 1.0, 0.0])
QK = np.array([0.0, 0.0, 0.0, 1.0])
ONE = np.array([1.0, 0.0, 0.0, 0.0])
EX, EY, EZ = np.eye(3)


# -- strategies and independent helpers ------------------------------------------------------

# Gaussian components by inverse-CDF sampling of uniform draws: a normalised Gaussian 4-vector is
# uniform on the 3-sphere, i.e. a uniformly random rotation, while hypothesis still shrinks.
_uniform = st.floats(min_value=1e-4, max_value=1.0 - 1e-4, allow_subnormal=False)


@st.composite
def unit_quaternions(draw: st.DrawFn, zeros: bool = False) -> np.ndarray:
    """A unit quaternion from a normalised Gaussian 4-vector (norm > 0.1 before normalising).

    With ``zeros`` each component is exactly 0 about half the time (ndtri(0.5) == 0), which
    exercises the w == 0 ties of :func:`canonical` and half turns.
    """
    component = (st.just(0.5) | _uniform) if zeros else _uniform
    gaussian = ndtri(np.array(draw(st.lists(component, min_size=4, max_size=4))))
    norm = float(np.linalg.norm(gaussian))
    assume(norm > 0.1)
    return gaussian / norm


@st.composite
def unit_vectors(draw: st.DrawFn) -> np.ndarray:
    """A uniformly random unit 3-vector (normalised Gaussian, norm > 0.1 before normalising)."""
    gaussian = ndtri(np.array(draw(st.lists(_uniform, min_size=3, max_size=3))))
    norm = float(np.linalg.norm(gaussian))
    assume(norm > 0.1)
    return gaussian / norm


scales = st.floats(min_value=0.1, max_value=10.0)
vectors = float_arrays((3,))
fractions = st.floats(min_value=0.0, max_value=1.0)


def scipy_rotation(q):
    return Rotation.from_quat(np.asarray(q, dtype=np.float64), scalar_first=True)


def scipy_quat(rotation):
    return rotation.as_quat(scalar_first=True)


def aligned(q, reference):
    """``q`` or ``-q``, whichever points the same way as ``reference`` (same rotation)."""
    q = np.asarray(q, dtype=np.float64)
    dot = np.sum(q * reference, axis=-1, keepdims=True)
    return np.where(dot < 0.0, -q, q)


def assert_same_rotation(q, expected, atol=TOL):
    """Quaternions equal up to the overall sign (q and -q are one rotation)."""
    np.testing.assert_allclose(aligned(q, expected), expected, rtol=0, atol=atol)


def rotation_distance(p, q):
    """Angle of the rotation taking ``q`` to ``p``: 4 atan2(|p - s q|, |p + s q|), s = sign(p.q).

    For unit 4-vectors at angle phi, |p - q| = 2 sin(phi/2) and |p + q| = 2 cos(phi/2), and the
    rotation angle is 2 phi; atan2 keeps it accurate for tiny and for large angles alike.
    """
    q = aligned(q, p)
    return 4.0 * np.arctan2(np.linalg.norm(p - q, axis=-1), np.linalg.norm(p + q, axis=-1))


def random_unit_quaternions(rng, shape):
    g = rng.standard_normal((*shape, 4))
    return g / np.linalg.norm(g, axis=-1, keepdims=True)


def half_turn_quaternion(axis):
    """The rotation by pi about the unit ``axis`` is (0, axis): w = cos(pi/2) = 0 by hand."""
    return np.concatenate([[0.0], axis])


# -- identity ----------------------------------------------------------------------------------


def test_identity_values_and_shapes():
    np.testing.assert_array_equal(quat.identity(), ONE)
    stack = quat.identity((2, 3))
    assert stack.shape == (2, 3, 4)
    np.testing.assert_array_equal(stack, np.broadcast_to(ONE, (2, 3, 4)))
    np.testing.assert_array_equal(quat.to_matrix(quat.identity()), np.eye(3))


# -- multiply ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("p", "q", "expected"),
    [
        (QI, QJ, QK),  # i j = k
        (QJ, QK, QI),  # j k = i
        (QK, QI, QJ),  # k i = j
        (QJ, QI, -QK),  # j i = -k
        (QK, QJ, -QI),
        (QI, QK, -QJ),
        (QI, QI, -ONE),  # i^2 = j^2 = k^2 = -1
        (QJ, QJ, -ONE),
        (QK, QK, -ONE),
        (ONE, QK, QK),
    ],
)
def test_multiply_unit_table(p, q, expected):
    np.testing.assert_array_equal(quat.multiply(p, q), expected)


def test_multiply_ijk_is_minus_one():
    np.testing.assert_array_equal(quat.multiply(quat.multiply(QI, QJ), QK), -ONE)


@given(unit_quaternions(), unit_quaternions())
def test_multiply_matches_scipy_composition(p, q):
    # scipy's r_p * r_q applies r_q first, then r_p: the same convention as multiply(p, q).
    expected = scipy_quat(scipy_rotation(p) * scipy_rotation(q))
    assert_same_rotation(quat.multiply(p, q), expected)


@given(unit_quaternions(), unit_quaternions())
def test_multiply_composes_matrices(p, q):
    # R(p q) = R(p) R(q), independent of the sign choice since R is even in q.
    left = scipy_rotation(p).as_matrix() @ scipy_rotation(q).as_matrix()
    np.testing.assert_allclose(quat.to_matrix(quat.multiply(p, q)), left, rtol=0, atol=TOL)


@given(unit_quaternions(), unit_quaternions(), vectors)
def test_multiply_applies_right_factor_first(p, q, v):
    expected = scipy_rotation(p).apply(scipy_rotation(q).apply(v))
    got = quat.rotate(quat.multiply(p, q), v)
    np.testing.assert_allclose(got, expected, rtol=0, atol=TOL * 10.0)  # |v| <= 10 sqrt(3)


@given(unit_quaternions(), unit_quaternions(), unit_quaternions())
def test_multiply_is_associative(p, q, r):
    left = quat.multiply(quat.multiply(p, q), r)
    right = quat.multiply(p, quat.multiply(q, r))
    np.testing.assert_allclose(left, right, rtol=0, atol=TOL)


@given(unit_quaternions(), scales)
def test_multiply_identity_is_neutral(q, scale):
    q = scale * q
    np.testing.assert_array_equal(quat.multiply(quat.identity(), q), q)
    np.testing.assert_array_equal(quat.multiply(q, quat.identity()), q)


@given(unit_quaternions(), unit_quaternions(), scales, scales)
def test_multiply_norm_is_multiplicative(p, q, a, b):
    product = quat.multiply(a * p, b * q)
    np.testing.assert_allclose(np.linalg.norm(product), a * b, rtol=1e-14)


def test_multiply_is_not_commutative():
    p = quat.from_axis_angle(EX, np.pi / 2)
    q = quat.from_axis_angle(EY, np.pi / 2)
    assert not np.allclose(quat.multiply(p, q), quat.multiply(q, p))


def test_multiply_broadcasts_stack_with_single():
    rng = np.random.default_rng(1)
    p = random_unit_quaternions(rng, (5,))
    q = random_unit_quaternions(rng, ())
    got = quat.multiply(p, q)
    assert got.shape == (5, 4)
    for i in range(5):
        np.testing.assert_array_equal(got[i], quat.multiply(p[i], q))
    np.testing.assert_array_equal(quat.multiply(q, p)[3], quat.multiply(q, p[3]))


def test_multiply_broadcasts_leading_axes():
    rng = np.random.default_rng(2)
    p = random_unit_quaternions(rng, (2, 1))
    q = random_unit_quaternions(rng, (3,))
    got = quat.multiply(p, q)
    assert got.shape == (2, 3, 4)
    for a in range(2):
        for b in range(3):
            np.testing.assert_array_equal(got[a, b], quat.multiply(p[a, 0], q[b]))
            assert_same_rotation(
                got[a, b], scipy_quat(scipy_rotation(p[a, 0]) * scipy_rotation(q[b]))
            )


def test_multiply_integer_input():
    got = quat.multiply([0, 1, 0, 0], [0, 0, 1, 0])
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got, QK)


# -- conjugate and inverse -------------------------------------------------------------------


def test_conjugate_example_and_no_negative_zero():
    np.testing.assert_array_equal(quat.conjugate([1.0, 2.0, 3.0, 4.0]), [1.0, -2.0, -3.0, -4.0])
    conj = quat.conjugate(ONE)
    np.testing.assert_array_equal(conj, ONE)
    assert not np.signbit(conj).any()


@given(unit_quaternions(), scales)
def test_conjugate_gives_squared_norm(q, scale):
    q = scale * q
    np.testing.assert_allclose(
        quat.multiply(q, quat.conjugate(q)), [scale**2, 0, 0, 0], rtol=0, atol=1e-13 * scale**2
    )


@given(unit_quaternions())
def test_conjugate_is_scipy_inverse(q):
    assert_same_rotation(quat.conjugate(q), scipy_quat(scipy_rotation(q).inv()))


@given(unit_quaternions(), scales)
def test_inverse_of_non_unit_quaternion(q, scale):
    # |q| in [0.1, 10]: q and conj(q)/|q|^2 are O(|q|) and O(1/|q|), so the products are O(1)
    # sums of four terms with relative errors of a few ulp.
    q = scale * q
    inv = quat.inverse(q)
    np.testing.assert_allclose(quat.multiply(q, inv), ONE, rtol=0, atol=1e-14)
    np.testing.assert_allclose(quat.multiply(inv, q), ONE, rtol=0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(inv), 1.0 / scale, rtol=1e-14)


def test_inverse_example():
    np.testing.assert_array_equal(quat.inverse([2.0, 0.0, 0.0, 0.0]), [0.5, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(quat.inverse([0.0, 0.0, 0.0, -4.0]), [0.0, 0.0, 0.0, 0.25])


def test_inverse_of_zero_raises():
    with pytest.raises(ValueError, match="`q`"):
        quat.inverse([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="`q`"):
        quat.inverse([ONE, [0.0, 0.0, 0.0, 0.0]])


# -- normalize ---------------------------------------------------------------------------------


@given(unit_quaternions(), st.floats(min_value=1e-3, max_value=1e3))
def test_normalize_gives_unit_norm_same_direction(q, scale):
    got = quat.normalize(scale * q)
    np.testing.assert_allclose(np.linalg.norm(got), 1.0, rtol=0, atol=4 * EPS)
    np.testing.assert_allclose(got, q, rtol=0, atol=4 * EPS)


def test_normalize_example_and_stack():
    np.testing.assert_array_equal(quat.normalize([0.0, 0.0, 3.0, 4.0]), [0.0, 0.0, 0.6, 0.8])
    stack = quat.normalize([[2.0, 0.0, 0.0, 0.0], [0.0, -5.0, 0.0, 0.0]])
    np.testing.assert_array_equal(stack, [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]])


def test_normalize_zero_raises():
    with pytest.raises(ValueError, match="`q`"):
        quat.normalize(np.zeros(4))
    with pytest.raises(ValueError, match="`q`"):
        quat.normalize([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])


# -- canonical ---------------------------------------------------------------------------------


def _assert_canonical_sign(c):
    """w > 0, or w == 0 and the first nonzero of x, y, z positive."""
    nonzero = c[c != 0.0]
    assert nonzero.size > 0
    assert nonzero[0] > 0.0


@given(unit_quaternions(zeros=True), scales)
def test_canonical_picks_one_sign_per_rotation(q, scale):
    q = scale * q
    from_q, from_minus_q = quat.canonical(q), quat.canonical(-q)
    # == on purpose: both must be the same floats, with no -0.0 (which == would accept, so the
    # sign bits are checked separately).
    np.testing.assert_array_equal(from_q, from_minus_q)
    assert np.array_equal(np.signbit(from_q), np.signbit(from_minus_q))
    assert not np.signbit(from_q[from_q == 0.0]).any()
    _assert_canonical_sign(from_q)
    # the same quaternion up to sign, exactly (negation is exact)
    assert np.array_equal(from_q, q) or np.array_equal(from_q, -q)
    # hence the same rotation, bit for bit (R(q) is even in q)
    np.testing.assert_array_equal(quat.to_matrix(from_q), quat.to_matrix(q))
    np.testing.assert_array_equal(quat.canonical(from_q), from_q)


@pytest.mark.parametrize(
    ("q", "expected"),
    [
        ([-0.5, 0.5, -0.5, 0.5], [0.5, -0.5, 0.5, -0.5]),
        ([0.5, -0.5, 0.5, -0.5], [0.5, -0.5, 0.5, -0.5]),
        ([0.0, 0.0, -1.0, 0.0], [0.0, 0.0, 1.0, 0.0]),
        ([-0.0, -0.6, 0.8, 0.0], [0.0, 0.6, -0.8, 0.0]),
        ([0.0, 0.0, 0.0, -1.0], [0.0, 0.0, 0.0, 1.0]),
        ([0.0, 0.0, 0.6, -0.8], [0.0, 0.0, 0.6, -0.8]),
        ([-1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]),
        ([-1.0, -0.0, 0.0, -0.0], [1.0, 0.0, 0.0, 0.0]),
    ],
)
def test_canonical_examples(q, expected):
    got = quat.canonical(q)
    np.testing.assert_array_equal(got, expected)
    assert not np.signbit(got[got == 0.0]).any()
    np.testing.assert_array_equal(quat.canonical(np.negative(q)), got)


def test_canonical_stack():
    q = np.array([[-0.5, 0.5, -0.5, 0.5], [0.0, -1.0, 0.0, 0.0], [0.6, 0.0, -0.8, 0.0]])
    expected = [[0.5, -0.5, 0.5, -0.5], [0.0, 1.0, 0.0, 0.0], [0.6, 0.0, -0.8, 0.0]]
    np.testing.assert_array_equal(quat.canonical(q), expected)
    np.testing.assert_array_equal(quat.canonical(q[np.newaxis]), [expected])


# -- rotate ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("axis", "v", "expected"),
    [
        # right-hand rule, active: a quarter turn about z takes x to y and y to -x
        (EZ, EX, EY),
        (EZ, EY, -EX),
        (EZ, EZ, EZ),
        (EX, EY, EZ),
        (EX, EZ, -EY),
        (EY, EZ, EX),
        (EY, EX, -EZ),
    ],
)
def test_rotate_quarter_turns(axis, v, expected):
    # q = (cos(pi/4), sin(pi/4) axis) by hand; cos and sin of pi/4 round to the same double.
    s = np.sqrt(0.5)
    q = np.concatenate([[s], s * axis])
    np.testing.assert_allclose(quat.rotate(q, v), expected, rtol=0, atol=ULP_TOL)
    np.testing.assert_allclose(quat.to_matrix(q) @ v, expected, rtol=0, atol=ULP_TOL)


@pytest.mark.parametrize(("axis", "v"), [(EZ, EX), (EX, EY), (EY, EZ)])
def test_rotate_half_turns(axis, v):
    q = half_turn_quaternion(axis)
    np.testing.assert_array_equal(quat.rotate(q, v), -v)
    np.testing.assert_array_equal(quat.rotate(q, axis), axis)


@given(unit_quaternions(), vectors)
def test_rotate_matches_scipy_and_matrix(q, v):
    # |v| <= 10 sqrt(3), so absolute errors scale by ~17: allow TOL * 10 per unit of |v|.
    expected = scipy_rotation(q).apply(v)
    np.testing.assert_allclose(quat.rotate(q, v), expected, rtol=0, atol=TOL * 10.0)
    np.testing.assert_allclose(quat.to_matrix(q) @ v, expected, rtol=0, atol=TOL * 10.0)
    np.testing.assert_allclose(quat.rotate(-q, v), expected, rtol=0, atol=TOL * 10.0)


@given(unit_quaternions(), vectors)
def test_rotate_preserves_norm(q, v):
    got = quat.rotate(q, v)
    np.testing.assert_allclose(np.linalg.norm(got), np.linalg.norm(v), rtol=0, atol=1e-13)


@given(unit_quaternions(), vectors)
def test_rotate_by_inverse_undoes(q, v):
    back = quat.rotate(quat.conjugate(q), quat.rotate(q, v))
    np.testing.assert_allclose(back, v, rtol=0, atol=1e-13)


def test_rotate_broadcasting():
    rng = np.random.default_rng(3)
    q5 = random_unit_quaternions(rng, (5,))
    v = rng.standard_normal(3)
    got = quat.rotate(q5, v)
    assert got.shape == (5, 3)
    np.testing.assert_allclose(got, scipy_rotation(q5).apply(v), rtol=0, atol=TOL)

    q = random_unit_quaternions(rng, ())
    v6 = rng.standard_normal((6, 3))
    got = quat.rotate(q, v6)
    assert got.shape == (6, 3)
    np.testing.assert_allclose(got, scipy_rotation(q).apply(v6), rtol=0, atol=TOL)

    q21 = random_unit_quaternions(rng, (2, 1))
    v3 = rng.standard_normal((3, 3))
    got = quat.rotate(q21, v3)
    assert got.shape == (2, 3, 3)
    for a in range(2):
        np.testing.assert_allclose(got[a], scipy_rotation(q21[a, 0]).apply(v3), atol=TOL)
    np.testing.assert_allclose(
        got, np.einsum("...ij,...j->...i", quat.to_matrix(q21), v3), rtol=0, atol=TOL
    )


def test_rotate_integer_input():
    got = quat.rotate([0, 0, 0, 1], [1, 0, 0])  # half turn about z
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got, [-1.0, 0.0, 0.0])


# -- to_matrix / from_matrix -------------------------------------------------------------------


@given(unit_quaternions(zeros=True))
def test_to_matrix_matches_scipy(q):
    np.testing.assert_allclose(quat.to_matrix(q), scipy_rotation(q).as_matrix(), atol=TOL)


@given(unit_quaternions())
def test_to_matrix_is_a_rotation(q):
    m = quat.to_matrix(q)
    np.testing.assert_allclose(m.T @ m, np.eye(3), rtol=0, atol=TOL)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, rtol=0, atol=TOL)


def test_to_matrix_example_and_stack():
    expected = np.diag([1.0, -1.0, -1.0])  # half turn about x
    np.testing.assert_array_equal(quat.to_matrix(QI), expected)
    stack = quat.to_matrix(np.stack([[ONE, QI], [QJ, QK]]))
    assert stack.shape == (2, 2, 3, 3)
    np.testing.assert_array_equal(stack[0, 0], np.eye(3))
    np.testing.assert_array_equal(stack[0, 1], expected)
    np.testing.assert_array_equal(stack[1, 0], np.diag([-1.0, 1.0, -1.0]))
    np.testing.assert_array_equal(stack[1, 1], np.diag([-1.0, -1.0, 1.0]))


@given(unit_quaternions(zeros=True))
def test_matrix_round_trip(q):
    # up to sign: compare after aligning signs (canonical forms of q and of the round trip can
    # differ for half turns, where w is 0 in q but a rounding-sized +-1e-17 after the trip)
    back = quat.from_matrix(quat.to_matrix(q))
    assert_same_rotation(back, q)
    np.testing.assert_allclose(np.linalg.norm(back), 1.0, rtol=0, atol=ULP_TOL)


@given(unit_quaternions())
def test_matrix_round_trip_canonical(q):
    assume(abs(q[0]) > 1e-6)  # well away from half turns, the canonical sign is unambiguous
    back = quat.from_matrix(quat.to_matrix(q))
    np.testing.assert_allclose(back, quat.canonical(q), rtol=0, atol=TOL)
    assert back[0] > 0.0


@given(unit_quaternions(zeros=True))
def test_from_matrix_matches_scipy(q):
    m = scipy_rotation(q).as_matrix()
    assert_same_rotation(quat.from_matrix(m), scipy_quat(Rotation.from_matrix(m)))


@given(unit_vectors())
def test_from_matrix_half_turns(axis):
    # rotation by pi: w = 0 and trace = -1, where dividing by 4 w would lose everything
    m = Rotation.from_rotvec(np.pi * axis).as_matrix()
    got = quat.from_matrix(m)
    assert_same_rotation(got, half_turn_quaternion(axis))
    assert abs(got[0]) < TOL
    np.testing.assert_allclose(quat.to_matrix(got), m, rtol=0, atol=TOL)


@pytest.mark.parametrize("angle", [1e-4, 1e-8, 1e-12])
def test_from_matrix_near_identity(angle):
    rng = np.random.default_rng(4)
    axes = rng.standard_normal((20, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    m = Rotation.from_rotvec(angle * axes).as_matrix()
    got = quat.from_matrix(m)
    expected = scipy_quat(Rotation.from_rotvec(angle * axes))  # w > 0 for these
    np.testing.assert_allclose(got[:, 0], expected[:, 0], rtol=0, atol=ULP_TOL)
    # the vector part, of size angle/2, to relative accuracy (not just absolute 1e-16)
    np.testing.assert_allclose(got[:, 1:], expected[:, 1:], rtol=0, atol=1e-9 * angle)


def test_from_matrix_examples_and_stack():
    np.testing.assert_array_equal(quat.from_matrix(np.eye(3)), ONE)
    np.testing.assert_array_equal(quat.from_matrix(np.eye(3, dtype=int)), ONE)
    # half turn about z: canonical (0, 0, 0, 1), from the z^2 branch
    np.testing.assert_array_equal(quat.from_matrix(np.diag([-1.0, -1.0, 1.0])), QK)
    quarter_z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # x -> y
    np.testing.assert_allclose(
        quat.from_matrix(quarter_z), [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], rtol=0, atol=ULP_TOL
    )
    rng = np.random.default_rng(5)
    q = random_unit_quaternions(rng, (2, 3))
    got = quat.from_matrix(quat.to_matrix(q))
    assert got.shape == (2, 3, 4)
    assert_same_rotation(got, q)


def test_from_matrix_is_the_shared_conversion_for_any_leading_shape():
    # one implementation of the conversion: from_matrix only checks and reshapes around it
    rng = np.random.default_rng(6)
    q = random_unit_quaternions(rng, (2, 3, 2))
    m = quat.to_matrix(q)
    got = quat.from_matrix(m)
    assert got.shape == (2, 3, 2, 4)
    np.testing.assert_array_equal(got.reshape(-1, 4), matrix_quaternions(m.reshape(-1, 3, 3)))
    assert quat.from_matrix(np.empty((0, 3, 3))).shape == (0, 4)
    assert quat.from_matrix(np.empty((2, 0, 3, 3))).shape == (2, 0, 4)
    # the canonical sign on ties (w = 0): the first nonzero of x, y, z positive
    half_turns = [
        np.diag([1.0, -1.0, -1.0]),
        np.diag([-1.0, 1.0, -1.0]),
        np.diag([-1.0, -1.0, 1.0]),
    ]
    np.testing.assert_array_equal(quat.from_matrix(np.stack(half_turns)), [QI, QJ, QK])
    about_x_minus_y = quat.to_matrix([0.0, np.sqrt(0.5), -np.sqrt(0.5), 0.0])
    got = quat.from_matrix(about_x_minus_y)
    assert got[0] == 0.0
    assert got[1] > 0.0
    assert got[2] < 0.0
    np.testing.assert_array_equal(quat.canonical(got), got)


def test_rotation_matrix_to_quaternion_is_deprecated_and_answers_as_from_matrix():
    rng = np.random.default_rng(7)
    m = quat.to_matrix(random_unit_quaternions(rng, (4, 5)))
    with pytest.warns(DeprecationWarning, match=r"rotation_matrix_to_quaternion\(m\)") as caught:
        old = quat.rotation_matrix_to_quaternion(m)
    assert caught[0].filename == __file__
    np.testing.assert_array_equal(old, quat.from_matrix(m))
    # still without from_matrix's checks, as before: a scaled rotation is not refused
    with pytest.warns(DeprecationWarning, match="rotation_matrix_to_quaternion"):
        unchecked = quat.rotation_matrix_to_quaternion(2.0 * np.eye(3))
    np.testing.assert_array_equal(unchecked, ONE)


@pytest.mark.parametrize(
    "matrix",
    [
        np.diag([1.0, 1.0, -1.0]),  # reflection, det -1
        -np.eye(3),  # point inversion, det -1
        -Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix(),  # improper rotation
        2.0 * np.eye(3),  # scaled
        0.5 * Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix(),
        np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),  # shear, det +1
        np.zeros((3, 3)),
        np.stack([np.eye(3), np.diag([1.0, -1.0, 1.0])]),  # one bad matrix in a stack
    ],
)
def test_from_matrix_rejects_non_rotations(matrix):
    with pytest.raises(ValueError, match="`matrix`"):
        quat.from_matrix(matrix)


@pytest.mark.parametrize("shape", [(3,), (9,), (3, 4), (4, 3), (4, 4), (2, 2), (5, 3, 2)])
def test_from_matrix_rejects_wrong_shapes(shape):
    with pytest.raises(ValueError, match="`matrix`"):
        quat.from_matrix(np.ones(shape))


# -- from_axis_angle / to_axis_angle -----------------------------------------------------------


@given(unit_vectors(), scales, st.floats(min_value=-2 * np.pi, max_value=2 * np.pi))
def test_from_axis_angle_matches_scipy(axis, length, angle):
    got = quat.from_axis_angle(length * axis, angle)  # the axis need not be unit
    expected = scipy_quat(Rotation.from_rotvec(angle * axis))
    assert_same_rotation(got, expected)
    np.testing.assert_allclose(np.linalg.norm(got), 1.0, rtol=0, atol=ULP_TOL)
    # half-angle form: cos(angle / 2) exactly as the scalar part, no sign flip
    np.testing.assert_allclose(got[0], np.cos(angle / 2), rtol=0, atol=ULP_TOL)


@given(unit_vectors(), st.floats(min_value=1e-8, max_value=np.pi))
def test_axis_angle_round_trip(axis, angle):
    back_axis, back_angle = quat.to_axis_angle(quat.from_axis_angle(axis, angle))
    assert back_axis.shape == (3,)
    assert back_angle.shape == ()
    assert 0.0 <= back_angle <= np.pi
    np.testing.assert_allclose(back_angle, angle, rtol=1e-12)
    np.testing.assert_allclose(back_axis, axis, rtol=0, atol=TOL)


@given(unit_vectors(), st.floats(min_value=np.pi + 1e-6, max_value=2 * np.pi - 1e-6))
def test_axis_angle_beyond_half_turn_flips_axis(axis, angle):
    # a turn by angle in (pi, 2 pi) is the turn by 2 pi - angle about -axis
    back_axis, back_angle = quat.to_axis_angle(quat.from_axis_angle(axis, angle))
    np.testing.assert_allclose(back_angle, 2 * np.pi - angle, rtol=0, atol=TOL)
    np.testing.assert_allclose(back_axis, -axis, rtol=0, atol=TOL)


@given(unit_quaternions(zeros=True), scales)
def test_to_axis_angle_matches_scipy_rotvec(q, scale):
    axis, angle = quat.to_axis_angle(scale * q)
    assert 0.0 <= angle <= np.pi
    np.testing.assert_allclose(np.linalg.norm(axis), 1.0, rtol=0, atol=ULP_TOL)
    rotvec = scipy_rotation(q).as_rotvec()
    if np.pi - angle > 1e-6:  # at a half turn, rotvec and -rotvec are the same rotation
        np.testing.assert_allclose(angle * axis, rotvec, rtol=0, atol=TOL)
    # and back: the same rotation as q
    assert_same_rotation(quat.from_axis_angle(axis, angle), q)
    # q and -q give the same axis and angle
    minus_axis, minus_angle = quat.to_axis_angle(-scale * q)
    np.testing.assert_array_equal(minus_axis, axis)
    np.testing.assert_array_equal(minus_angle, angle)


def test_to_axis_angle_of_identity():
    axis, angle = quat.to_axis_angle(quat.identity())
    np.testing.assert_array_equal(angle, 0.0)
    np.testing.assert_array_equal(axis, EX)
    axis, angle = quat.to_axis_angle([-3.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(angle, 0.0)
    np.testing.assert_array_equal(axis, EX)
    np.testing.assert_allclose(quat.from_axis_angle([0.0, 1.0, 0.0], 0.0), ONE, atol=0)


def test_to_axis_angle_half_turn_tie_rule():
    # (0, 0, -1, 0) and (0, 0, 1, 0) are one half turn; the canonical pick is +y
    axis, angle = quat.to_axis_angle([0.0, 0.0, -1.0, 0.0])
    np.testing.assert_array_equal(axis, EY)
    np.testing.assert_allclose(angle, np.pi, rtol=0, atol=ULP_TOL)


@pytest.mark.parametrize("tiny", [1e-10, 1e-13, 1e-150])
def test_axis_angle_tiny_angles(tiny):
    rng = np.random.default_rng(6)
    axes = rng.standard_normal((10, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    q = quat.from_axis_angle(axes, tiny)
    back_axis, back_angle = quat.to_axis_angle(q)
    # the relative accuracy of the angle, which acos(w) would lose entirely (w rounds to 1)
    np.testing.assert_allclose(back_angle, tiny, rtol=1e-6)
    np.testing.assert_allclose(back_axis, axes, rtol=0, atol=1e-6)
    np.testing.assert_allclose(scipy_rotation(q).as_rotvec(), tiny * axes, rtol=0, atol=1e-6 * tiny)


def test_axis_angle_broadcasting():
    rng = np.random.default_rng(7)
    angles = rng.uniform(0.1, 3.0, size=5)
    q = quat.from_axis_angle([0, 0, 2], angles)  # integer axis
    assert q.shape == (5, 4)
    np.testing.assert_allclose(q, scipy_quat(Rotation.from_rotvec(angles[:, None] * EZ)), atol=TOL)
    axes = rng.standard_normal((5, 3))
    q = quat.from_axis_angle(axes, 1)  # integer angle
    assert q.shape == (5, 4)
    unit_axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    np.testing.assert_allclose(q, scipy_quat(Rotation.from_rotvec(unit_axes)), atol=TOL)
    q = quat.from_axis_angle(axes[:, None, :], angles[:4])
    assert q.shape == (5, 4, 4)
    back_axis, back_angle = quat.to_axis_angle(q)
    assert back_axis.shape == (5, 4, 3)
    assert back_angle.shape == (5, 4)
    np.testing.assert_allclose(back_angle, np.broadcast_to(angles[:4], (5, 4)), rtol=1e-12)
    np.testing.assert_allclose(back_axis, np.broadcast_to(unit_axes[:, None], (5, 4, 3)), atol=TOL)


def test_from_axis_angle_zero_axis_raises():
    with pytest.raises(ValueError, match="`axis`"):
        quat.from_axis_angle([0.0, 0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="`axis`"):
        quat.from_axis_angle([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], 1.0)


def test_to_axis_angle_zero_raises():
    with pytest.raises(ValueError, match="`q`"):
        quat.to_axis_angle(np.zeros(4))


# -- slerp -------------------------------------------------------------------------------------


@given(unit_quaternions(), unit_quaternions(), fractions)
def test_slerp_matches_scipy(q0, q1, t):
    # |q0 . q1| > 1e-6: away from exactly opposite orientations (relative turn by pi), where
    # the two arcs are equally short and either choice is right.
    assume(abs(np.dot(q0, q1)) > 1e-6)
    expected = Slerp([0.0, 1.0], scipy_rotation(np.stack([q0, q1])))([t])
    got = quat.slerp(q0, q1, t)
    assert got.shape == (4,)
    assert_same_rotation(got, scipy_quat(expected)[0])
    np.testing.assert_allclose(quat.to_matrix(got), expected.as_matrix()[0], rtol=0, atol=TOL)


@given(unit_quaternions(), unit_quaternions(), fractions)
def test_slerp_moves_along_the_shortest_arc_at_constant_speed(q0, q1, t):
    assume(abs(np.dot(q0, q1)) > 1e-6)
    got = quat.slerp(q0, q1, t)
    total = rotation_distance(q0, q1)  # in [0, pi]: the short way round
    np.testing.assert_allclose(rotation_distance(q0, got), t * total, rtol=0, atol=TOL)
    np.testing.assert_allclose(rotation_distance(got, q1), (1 - t) * total, rtol=0, atol=TOL)
    np.testing.assert_allclose(np.linalg.norm(got), 1.0, rtol=0, atol=ULP_TOL)


@given(unit_quaternions(), unit_quaternions(), fractions)
def test_slerp_takes_short_arc_for_either_sign(q0, q1, t):
    assume(abs(np.dot(q0, q1)) > 1e-6)
    if np.dot(q0, q1) < 0.0:
        q0_, q1_ = q0, q1
    else:
        q0_, q1_ = q0, -q1
    # now q0_ . q1_ < 0: the result must equal slerp to -q1_ (the nearer representative)
    np.testing.assert_allclose(
        quat.slerp(q0_, q1_, t), quat.slerp(q0_, -q1_, t), rtol=0, atol=ULP_TOL
    )


@given(unit_quaternions(), unit_quaternions(), scales)
def test_slerp_endpoints(q0, q1, scale):
    start = quat.slerp(scale * q0, q1, 0.0)
    np.testing.assert_array_equal(start, quat.normalize(scale * q0))  # bitwise
    np.testing.assert_array_equal(quat.slerp(q0, q1, 0.0), quat.normalize(q0))
    end = quat.slerp(q0, scale * q1, 1.0)
    assert_same_rotation(end, q1, atol=2 * ULP_TOL)
    unit = quat.normalize(scale * q1)
    if abs(np.dot(q0, q1)) > 1e-6:  # away from half turns, the shorter arc gives the sign
        np.testing.assert_array_equal(end, np.sign(np.dot(q0, q1)) * unit)  # bitwise
    else:
        assert np.array_equal(end, unit) or np.array_equal(end, -unit)


def test_slerp_endpoint_in_a_stack_of_t_is_exact():
    rng = np.random.default_rng(8)
    q0, q1 = random_unit_quaternions(rng, (2,))
    got = quat.slerp(q0, q1, [0.0, 0.5, 0.0, 1.0])
    np.testing.assert_array_equal(got[0], quat.normalize(q0))
    np.testing.assert_array_equal(got[2], quat.normalize(q0))
    np.testing.assert_array_equal(got[3], np.sign(np.dot(q0, q1)) * quat.normalize(q1))


def test_slerp_half_way_example():
    half = quat.slerp(quat.identity(), quat.from_axis_angle(EZ, np.pi / 2), 0.5)
    expected = [np.cos(np.pi / 8), 0.0, 0.0, np.sin(np.pi / 8)]
    np.testing.assert_allclose(half, expected, rtol=0, atol=ULP_TOL)


def test_slerp_short_arc_example():
    # q1 = -(quarter turn about z): the same orientation, so the path is the 45-degree turn
    q1 = -quat.from_axis_angle(EZ, np.pi / 2)
    half = quat.slerp(quat.identity(), q1, 0.5)
    assert_same_rotation(half, quat.from_axis_angle(EZ, np.pi / 4), atol=ULP_TOL)


@pytest.mark.parametrize("angle", [1e-9, 1e-12])
def test_slerp_nearly_equal_inputs_from_identity(angle):
    # q0 = identity makes q0* q1 = q1 exact, so the result must reproduce
    # from_axis_angle(axis, t angle) to relative accuracy in its (tiny) vector part.
    rng = np.random.default_rng(9)
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    q1 = quat.from_axis_angle(axis, angle)
    t = np.linspace(0.0, 1.0, 9)
    got = quat.slerp(quat.identity(), q1, t)
    expected = quat.from_axis_angle(axis, t * angle)
    np.testing.assert_allclose(got[:, 0], expected[:, 0], rtol=0, atol=ULP_TOL)
    np.testing.assert_allclose(got[:, 1:], expected[:, 1:], rtol=1e-12, atol=0)


@given(unit_quaternions(), unit_vectors(), fractions)
def test_slerp_nearly_equal_inputs(q0, axis, t):
    # q1 one nano-radian from q0. Both are O(1) floats, so their relative turn is only known to
    # ~eps / 1e-9 ~ 1e-7 relatively; the result must still lie on the geodesic to a few ulp.
    angle = 1e-9
    q1 = quat.multiply(q0, quat.from_axis_angle(axis, angle))
    got = quat.slerp(q0, q1, t)
    expected = quat.multiply(q0, quat.from_axis_angle(axis, t * angle))
    np.testing.assert_allclose(got, expected, rtol=0, atol=2 * ULP_TOL)
    np.testing.assert_allclose(np.linalg.norm(got), 1.0, rtol=0, atol=ULP_TOL)
    np.testing.assert_allclose(rotation_distance(q0, got), t * angle, rtol=0, atol=1e-6 * angle)
    expected_scipy = Slerp([0.0, 1.0], scipy_rotation(np.stack([q0, q1])))([t])
    assert_same_rotation(got, scipy_quat(expected_scipy)[0], atol=2 * ULP_TOL)


def test_slerp_of_equal_inputs_is_constant():
    rng = np.random.default_rng(10)
    q = random_unit_quaternions(rng, ())
    got = quat.slerp(q, q, np.linspace(0.0, 1.0, 5))
    np.testing.assert_allclose(got, np.broadcast_to(q, (5, 4)), rtol=0, atol=ULP_TOL)


def test_slerp_broadcasts_t():
    rng = np.random.default_rng(11)
    q0, q1 = random_unit_quaternions(rng, (2,))
    t = np.linspace(0.0, 1.0, 7)
    got = quat.slerp(q0, q1, t)
    assert got.shape == (7, 4)
    for i in range(7):
        np.testing.assert_array_equal(got[i], quat.slerp(q0, q1, t[i]))
    expected = Slerp([0.0, 1.0], scipy_rotation(np.stack([q0, q1])))(t)
    np.testing.assert_allclose(quat.to_matrix(got), expected.as_matrix(), rtol=0, atol=TOL)
    np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, rtol=0, atol=ULP_TOL)


def test_slerp_broadcasts_stacks():
    rng = np.random.default_rng(12)
    q0 = random_unit_quaternions(rng, (5,))
    q1 = random_unit_quaternions(rng, (5,))
    t = rng.uniform(size=5)
    got = quat.slerp(q0, q1, t)
    assert got.shape == (5, 4)
    for i in range(5):
        np.testing.assert_array_equal(got[i], quat.slerp(q0[i], q1[i], t[i]))
    grid = quat.slerp(q0, q1, t[:3, None])
    assert grid.shape == (3, 5, 4)
    np.testing.assert_array_equal(grid[2, 4], quat.slerp(q0[4], q1[4], t[2]))
    assert quat.slerp(q0, q1[0], 0.25).shape == (5, 4)


def test_slerp_integer_input():
    got = quat.slerp([1, 0, 0, 0], [0, 0, 0, 1], 1)  # identity to half turn about z
    assert got.dtype == np.float64
    assert_same_rotation(got, QK, atol=ULP_TOL)


def test_slerp_zero_quaternion_names_argument():
    # _validation: every check names the argument (here `q0` / `q1`) in backticks
    with pytest.raises(ValueError, match="`q0`"):
        quat.slerp(np.zeros(4), ONE, 0.5)
    with pytest.raises(ValueError, match="`q1`"):
        quat.slerp(ONE, np.zeros(4), 0.5)


# Half turns: r = q0* q1 with w == 0, where both arcs are equally short. slerp's tie rule (its
# Notes) makes the choice from r alone, so it survives rounding and left multiplication.
HALF_TURN_AXES = [
    EX,
    EY,
    EZ,
    -EX,
    -EY,
    -EZ,
    np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0),  # equal magnitudes, opposite signs
    np.array([0.0, -1.0, 1.0]) / np.sqrt(2.0),
    np.array([-1.0, 1.0, -1.0]) / np.sqrt(3.0),
]


def _half_turn_cases(rng, n):
    """Random q0, exact-by-hand half turns q1 = q0 (0, axis), random left factors p and t."""
    q0 = random_unit_quaternions(rng, (n,))
    axes = rng.standard_normal((n, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    axes[: len(HALF_TURN_AXES)] = HALF_TURN_AXES
    half_turns = np.concatenate([np.zeros((n, 1)), axes], axis=-1)
    q1 = quat.multiply(q0, half_turns)
    p = random_unit_quaternions(rng, (n,))
    t = rng.uniform(0.05, 0.95, n)  # away from the ends, where both arcs meet
    return q0, q1, p, t


def test_slerp_half_turn_is_left_invariant():
    # slerp(p q0, p q1, t) = p slerp(q0, q1, t). Before the tie rule the arc followed the sign of
    # w at rounding level, and 230 of these 600 cases turned the other way round (an O(1) error).
    rng = np.random.default_rng(20240611)
    q0, q1, p, t = _half_turn_cases(rng, 600)
    moved = quat.slerp(quat.multiply(p, q0), quat.multiply(p, q1), t)
    expected = quat.multiply(p, quat.slerp(q0, q1, t))
    np.testing.assert_allclose(moved, expected, rtol=0, atol=TOL)


def test_slerp_half_turn_ignores_the_sign_of_q1():
    # q1 and -q1 are one rotation: r and -r give the same decision, so the same path, bitwise
    rng = np.random.default_rng(20240612)
    q0, q1, _, t = _half_turn_cases(rng, 200)
    np.testing.assert_array_equal(quat.slerp(q0, -q1, t), quat.slerp(q0, q1, t))


def test_slerp_half_turn_stays_on_the_half_turn_great_circle():
    # either arc of a half turn moves at constant speed: t pi from q0 and (1 - t) pi to q1
    rng = np.random.default_rng(20240613)
    q0, q1, _, t = _half_turn_cases(rng, 200)
    got = quat.slerp(q0, q1, t)
    np.testing.assert_allclose(rotation_distance(q0, got), t * np.pi, rtol=0, atol=TOL)
    np.testing.assert_allclose(rotation_distance(got, q1), (1 - t) * np.pi, rtol=0, atol=TOL)


@pytest.mark.parametrize(
    ("q1", "axis"),
    [
        (QK, EZ),
        (-QK, EZ),  # w == 0: the arc about +z, whichever sign q1 has
        ([1e-16, 0.0, 0.0, -1.0], EZ),  # w > 0 at rounding level is a tie too (the old rule: -z)
        ([-1e-16, 0.0, 0.0, 1.0], EZ),
        ([0.0, -1e-17, 0.0, -1.0], EZ),  # x at rounding level does not count as first nonzero
        ([0.0, -0.6, 0.8, 0.0], [0.6, -0.8, 0.0]),  # first clear component, x, made positive
        ([0.0, 0.0, -0.6, 0.8], [0.0, 0.6, -0.8]),
        (-QI, EX),
        ([2e-14, 0.0, 0.0, -1.0], -EZ),  # beyond the tie: the shorter arc, here about -z
    ],
)
def test_slerp_half_turn_tie_rule(q1, axis):
    # from the identity the relative rotation is q1 itself; the tie rule picks the sign of r
    # whose first component above 64 eps in (x, y, z) is positive, i.e. the turn about `axis`
    q1, axis = np.asarray(q1, dtype=np.float64), np.asarray(axis, dtype=np.float64)
    sign = np.sign(np.dot(axis, q1[1:]))  # the representative of q1 turning about +axis
    angle = 2.0 * np.arctan2(np.linalg.norm(q1[1:]), sign * q1[0])  # pi up to |w|
    t = np.array([0.25, 0.5, 0.75])
    got = quat.slerp(ONE, q1, t)
    expected = quat.from_axis_angle(axis / np.linalg.norm(axis), t * angle)
    np.testing.assert_allclose(got, expected, rtol=0, atol=ULP_TOL)


def test_slerp_start_is_the_normalised_q0_not_the_input():
    # a q0 one ulp-level scaling off unit length: t = 0 returns normalize(q0), bitwise, which
    # differs from the input in the last bits; the promise is about the normalised value
    rng = np.random.default_rng(20240614)
    q0, q1 = random_unit_quaternions(rng, (2,))
    q0 = (1.0 + 4 * EPS) * quat.normalize(q0)
    start = quat.slerp(q0, q1, 0.0)
    assert not np.array_equal(start, q0)
    np.testing.assert_array_equal(start, quat.normalize(q0))
    tiny = np.array([1.0, 1e-9, 0.0, 0.0])  # norm 1 + 5e-19, which rounds to 1
    np.testing.assert_array_equal(quat.slerp(tiny, q1, 0.0), quat.normalize(tiny))


def test_slerp_end_is_the_normalised_q1_with_the_arrival_sign():
    # t = 1 returns normalize(q1) bitwise, negated when the shorter arc leads to -q1 (q0.q1 < 0)
    rng = np.random.default_rng(20240615)
    q0, q1 = random_unit_quaternions(rng, (2,))
    q1 = (1.0 + 4 * EPS) * q1
    for sign in (1.0, -1.0):
        end = quat.slerp(q0, sign * q1, 1.0)
        arrival = 1.0 if np.dot(q0, sign * q1) > 0.0 else -1.0
        np.testing.assert_array_equal(end, arrival * quat.normalize(sign * q1))
    # at a half turn the tie rule decides: from the identity to -k the arc about +z ends at +k
    np.testing.assert_array_equal(quat.slerp(ONE, -QK, 1.0), QK)


# -- scipy conversions -------------------------------------------------------------------------


@given(unit_quaternions(zeros=True))
def test_scipy_round_trip(q):
    rotation = quat.to_scipy(q)
    assert isinstance(rotation, Rotation)
    assert rotation.single
    np.testing.assert_allclose(rotation.as_matrix(), quat.to_matrix(q), rtol=0, atol=TOL)
    back = quat.from_scipy(rotation)
    assert back.shape == (4,)
    assert back.dtype == np.float64
    assert_same_rotation(back, q, atol=ULP_TOL)


def test_scipy_round_trip_stacks():
    rng = np.random.default_rng(13)
    q = random_unit_quaternions(rng, (5,))
    rotation = quat.to_scipy(q)
    assert len(rotation) == 5
    back = quat.from_scipy(rotation)
    assert back.shape == (5, 4)
    assert_same_rotation(back, q, atol=ULP_TOL)

    q3 = random_unit_quaternions(rng, (2, 3))
    rotation = quat.to_scipy(q3)  # flattened to one stack of 6
    assert len(rotation) == 6
    np.testing.assert_allclose(
        rotation.as_matrix(), quat.to_matrix(q3).reshape(6, 3, 3), rtol=0, atol=TOL
    )
    assert_same_rotation(quat.from_scipy(rotation), q3.reshape(6, 4), atol=ULP_TOL)


def test_from_scipy_examples():
    np.testing.assert_array_equal(quat.from_scipy(Rotation.identity()), ONE)
    r = Rotation.from_rotvec([0.0, 0.0, np.pi / 2])
    np.testing.assert_allclose(
        quat.from_scipy(r), [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], rtol=0, atol=ULP_TOL
    )


@pytest.mark.parametrize("value", [np.eye(3), ONE, [1.0, 0.0, 0.0, 0.0], None, "identity"])
def test_from_scipy_rejects_non_rotations(value):
    with pytest.raises(TypeError, match="`rotation`"):
        quat.from_scipy(value)


# -- validation and purity ---------------------------------------------------------------------

Q = np.array([0.5, -0.5, 0.5, 0.5])
Q2 = np.array([0.1, 0.7, -0.7, 0.1])
V = np.array([1.0, -2.0, 0.5])
M = Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix()

CALLS = {
    "multiply": lambda a: quat.multiply(a["q"], a["q2"]),
    "conjugate": lambda a: quat.conjugate(a["q"]),
    "inverse": lambda a: quat.inverse(a["q"]),
    "normalize": lambda a: quat.normalize(a["q"]),
    "canonical": lambda a: quat.canonical(a["q"]),
    "rotate": lambda a: quat.rotate(a["q"], a["v"]),
    "to_matrix": lambda a: quat.to_matrix(a["q"]),
    "from_matrix": lambda a: quat.from_matrix(a["m"]),
    "from_axis_angle": lambda a: quat.from_axis_angle(a["v"], a["angle"]),
    "to_axis_angle": lambda a: quat.to_axis_angle(a["q"]),
    "slerp": lambda a: quat.slerp(a["q"], a["q2"], a["t"]),
    "to_scipy": lambda a: quat.to_scipy(a["q"]),
}


def _arguments():
    return {
        "q": -np.stack([Q, Q2]),  # w < 0, so canonical has something to flip
        "q2": np.stack([Q2, Q]),
        "v": np.stack([V, -V]),
        "m": np.stack([M, M.T]),
        "angle": np.array([0.4, -1.0]),
        "t": np.array([0.0, 0.3]),
    }


@pytest.mark.parametrize("name", sorted(CALLS))
def test_inputs_are_never_modified(name):
    arguments = _arguments()
    copies = {key: value.copy() for key, value in arguments.items()}
    CALLS[name](arguments)
    for key, value in arguments.items():
        np.testing.assert_array_equal(value, copies[key], err_msg=f"{name} modified {key}")


def _as_arrays(result):
    """The float arrays a call returns: the result, the pair from to_axis_angle, or scipy's."""
    if isinstance(result, Rotation):
        return [scipy_quat(result)]
    return list(result) if isinstance(result, tuple) else [result]


@pytest.mark.parametrize("name", sorted(CALLS))
def test_read_only_inputs_accepted(name):
    arguments = _arguments()
    for value in arguments.values():
        value.flags.writeable = False
    got = _as_arrays(CALLS[name](arguments))
    expected = _as_arrays(CALLS[name]({key: value.copy() for key, value in arguments.items()}))
    assert len(got) == len(expected)
    for array, reference in zip(got, expected, strict=True):
        assert isinstance(array, np.ndarray)
        assert array.dtype == np.float64
        assert array.shape == reference.shape
        assert array.flags.writeable  # a fresh result, not a view of a read-only input
        np.testing.assert_array_equal(array, reference)  # as from writeable copies, and
        assert array.tobytes() == reference.tobytes()  # bitwise (signs of zeros too)


def test_outputs_do_not_alias_inputs():
    q = np.array([1.0, 0.0, 0.0, 0.0])
    for result in (quat.conjugate(q), quat.normalize(q), quat.canonical(q)):
        result[...] = 7.0
    np.testing.assert_array_equal(q, ONE)
    start = quat.slerp(q, QK, 0.0)
    start[...] = 7.0
    np.testing.assert_array_equal(q, ONE)


NAN_CASES = [
    ("p", lambda: quat.multiply([np.nan, 0, 0, 0], ONE)),
    ("q", lambda: quat.multiply(ONE, [1.0, np.nan, 0, 0])),
    ("q", lambda: quat.conjugate([1.0, 0, np.nan, 0])),
    ("q", lambda: quat.inverse([1.0, 0, 0, np.nan])),
    ("q", lambda: quat.normalize([np.nan, 0, 0, 0])),
    ("q", lambda: quat.canonical([np.nan, 0, 0, 0])),
    ("q", lambda: quat.rotate([np.nan, 0, 0, 0], V)),
    ("v", lambda: quat.rotate(ONE, [np.nan, 0, 0])),
    ("q", lambda: quat.to_matrix([np.nan, 0, 0, 0])),
    ("matrix", lambda: quat.from_matrix(np.full((3, 3), np.nan))),
    ("axis", lambda: quat.from_axis_angle([np.nan, 0, 0], 1.0)),
    ("angle", lambda: quat.from_axis_angle(EX, np.nan)),
    ("q", lambda: quat.to_axis_angle([np.nan, 0, 0, 0])),
    ("q0", lambda: quat.slerp([np.nan, 0, 0, 0], ONE, 0.5)),
    ("q1", lambda: quat.slerp(ONE, [np.nan, 0, 0, 0], 0.5)),
    ("t", lambda: quat.slerp(ONE, QK, np.nan)),
    ("q", lambda: quat.to_scipy([np.nan, 0, 0, 0])),
    ("q", lambda: quat.rotate([np.inf, 0, 0, 0], V)),
]


@pytest.mark.parametrize(("argument", "call"), NAN_CASES)
def test_non_finite_input_raises(argument, call):
    with pytest.raises(ValueError, match=f"`{argument}`"):
        call()


SHAPE_CASES = [
    ("p", lambda: quat.multiply([1.0, 0.0, 0.0], ONE)),
    ("q", lambda: quat.multiply(ONE, np.ones((2, 5)))),
    ("q", lambda: quat.conjugate([1.0, 0.0, 0.0])),
    ("q", lambda: quat.inverse(np.ones((3, 3)))),
    ("q", lambda: quat.normalize(1.0)),
    ("q", lambda: quat.canonical(np.ones(5))),
    ("q", lambda: quat.rotate(np.ones(3), V)),
    ("v", lambda: quat.rotate(ONE, np.ones(4))),
    ("q", lambda: quat.to_matrix(np.eye(3))),
    ("axis", lambda: quat.from_axis_angle(ONE, 1.0)),
    ("q", lambda: quat.to_axis_angle(np.ones(3))),
    ("q0", lambda: quat.slerp(np.ones(3), ONE, 0.5)),
    ("q1", lambda: quat.slerp(ONE, np.ones(5), 0.5)),
    ("q", lambda: quat.to_scipy(np.eye(3))),
]


@pytest.mark.parametrize(("argument", "call"), SHAPE_CASES)
def test_wrong_last_axis_raises_naming_argument(argument, call):
    with pytest.raises(ValueError, match=f"`{argument}`"):
        call()


def test_non_numeric_input_raises_type_error():
    with pytest.raises(TypeError, match="`q`"):
        quat.to_matrix(["a", "b", "c", "d"])
    with pytest.raises(TypeError, match="`q`"):
        quat.normalize(np.array([1j, 0, 0, 0]))


# -- sign_continuous -----------------------------------------------------------------------------


def sign_jumps(q, axis=0):
    """How many neighbours along ``axis`` have a negative dot product."""
    q = np.moveaxis(q, axis, 0)
    return int(np.sum(np.sum(q[1:] * q[:-1], axis=-1) < 0.0))


def assert_same_signs_up_to_one_flip_each(result, q):
    """Every quaternion of ``result`` is exactly ``q`` or ``-q`` (the same rotation)."""
    same = np.all(result == q, axis=-1)
    opposite = np.all(result == -q, axis=-1)
    assert np.all(same | opposite)


@pytest.mark.parametrize("mode", ["rotation_minimizing", "up_vector", "frenet"])
def test_sign_continuous_on_the_frames_of_a_real_track(mode):
    from hermite import ArcLengthTable, FrameTable
    from hermite.car import demo_track

    table = ArcLengthTable(demo_track())
    d = np.linspace(0.0, table.length, 301)
    q = FrameTable(table, mode=mode).orientation_by_distance(d)
    before = q.copy()
    assert sign_jumps(q) == 3  # canonical w >= 0: the components jump three times in a lap
    result = quat.sign_continuous(q)
    np.testing.assert_array_equal(q, before)  # input unchanged
    assert sign_jumps(result) == 0
    assert_same_signs_up_to_one_flip_each(result, q)
    np.testing.assert_array_equal(result[0], q[0])  # the first keeps its sign
    # the same rotations, by scipy's matrices
    np.testing.assert_allclose(
        Rotation.from_quat(result, scalar_first=True).as_matrix(),
        Rotation.from_quat(q, scalar_first=True).as_matrix(),
        rtol=0,
        atol=TOL,
    )
    # neighbours now differ by the small rotation between frames: |p - q| = 2 sin(angle / 4)
    steps = np.linalg.norm(np.diff(result, axis=0), axis=-1)
    rotations = Rotation.from_quat(q, scalar_first=True)
    angles = (rotations[1:].inv() * rotations[:-1]).magnitude()
    np.testing.assert_allclose(steps, 2.0 * np.sin(angles / 4.0), rtol=0, atol=TOL)


@given(st.lists(unit_quaternions(zeros=True), min_size=0, max_size=12))
def test_sign_continuous_property(rows):
    q = np.array(rows).reshape(-1, 4)
    result = quat.sign_continuous(q)
    assert result.shape == q.shape
    assert sign_jumps(result) == 0
    assert_same_signs_up_to_one_flip_each(result, q)
    if q.shape[0]:
        np.testing.assert_array_equal(result[0], q[0] + 0.0)


@pytest.mark.parametrize("axis", [0, 1, -2, -3])
def test_sign_continuous_along_any_leading_axis(axis):
    rng = np.random.default_rng(7)
    q = rng.normal(size=(5, 6, 4))
    q[..., 0] = np.abs(q[..., 0])  # canonical-looking, with jumps
    before = q.copy()
    result = quat.sign_continuous(q, axis=axis)
    np.testing.assert_array_equal(q, before)
    assert sign_jumps(q, axis) > 0
    assert sign_jumps(result, axis) == 0
    # each sequence along the axis is handled on its own, as a 2-D stack would be
    moved, expected = np.moveaxis(q, axis, 0), np.moveaxis(result, axis, 0)
    for k in range(moved.shape[1]):
        np.testing.assert_array_equal(quat.sign_continuous(moved[:, k]), expected[:, k])


def test_sign_continuous_keeps_a_zero_dot_and_clears_negative_zeros():
    q = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [-1.0, -0.0, 0.0, 0.0]])
    result = quat.sign_continuous(q)
    # a half turn between neighbours (dot 0) keeps the sign; then (0,-1,0,0).(-1,0,0,0) = 0 too
    np.testing.assert_array_equal(result, q + 0.0)
    assert not np.any(np.signbit(result) & (result == 0.0))


@pytest.mark.parametrize(
    ("q", "axis", "error", "argument"),
    [
        (np.ones((3, 4)), 1, ValueError, "axis"),
        (np.ones((3, 4)), -1, ValueError, "axis"),
        (np.ones((3, 4)), 2, ValueError, "axis"),
        (np.ones((3, 4)), -3, ValueError, "axis"),
        (np.ones(4), 0, ValueError, "axis"),
        (np.ones((3, 4)), 0.0, TypeError, "axis"),
        (np.ones((3, 4)), True, TypeError, "axis"),
        (np.ones((3, 3)), 0, ValueError, "q"),
        ([[np.nan, 0, 0, 1]], 0, ValueError, "q"),
    ],
)
def test_sign_continuous_bad_input(q, axis, error, argument):
    with pytest.raises(error, match=f"`{argument}`"):
        quat.sign_continuous(q, axis=axis)
