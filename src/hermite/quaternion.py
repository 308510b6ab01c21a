"""Layer 4a: unit quaternions for orientation, as plain arrays.

Every quaternion here is **scalar-first**, ``(w, x, y, z)``, in an array of shape ``(..., 4)``;
``q`` and ``-q`` are the same rotation. The product :func:`multiply` ``(p, q)`` is the Hamilton
product ``p q``: the rotation that applies ``q`` first, then ``p`` (as rotation matrices compose,
``R(p q) = R(p) R(q)``). Rotations are active: :func:`rotate` turns vectors, it does not change
coordinates. scipy users convert with :func:`to_scipy` and :func:`from_scipy`
(``scalar_first=True`` underneath).

All functions broadcast over leading axes and never modify their inputs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from hermite._deprecation import warn_renamed
from hermite._frame_math import matrix_quaternions
from hermite._validation import FloatArray, as_float_array, scaled_norm, unit_rows

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

__all__ = [
    "canonical",
    "conjugate",
    "from_axis_angle",
    "from_matrix",
    "from_scipy",
    "identity",
    "inverse",
    "multiply",
    "normalize",
    "rotate",
    "rotation_matrix_to_quaternion",
    "sign_continuous",
    "slerp",
    "to_axis_angle",
    "to_matrix",
    "to_scipy",
]


def _quaternions(q: npt.ArrayLike, name: str = "q") -> FloatArray:
    array = as_float_array(q, name)
    if array.ndim < 1 or array.shape[-1] != 4:
        raise ValueError(
            f"`{name}` must have shape (..., 4) (scalar-first w, x, y, z), got {array.shape}"
        )
    return array


def _vectors(v: npt.ArrayLike, name: str) -> FloatArray:
    array = as_float_array(v, name)
    if array.ndim < 1 or array.shape[-1] != 3:
        raise ValueError(f"`{name}` must have shape (..., 3), got {array.shape}")
    return array


def _nonzero_norm(q: FloatArray, name: str) -> FloatArray:
    norm = scaled_norm(q)  # no overflow for huge components, no underflow for tiny ones
    if np.any(norm == 0.0):
        raise ValueError(f"`{name}` holds a zero quaternion, which is no rotation")
    if not np.isfinite(norm).all():
        raise ValueError(f"`{name}` is too large: its norm overflows float64")
    return norm


def _lead_shape(names: str, *arrays: FloatArray) -> tuple[int, ...]:
    """The broadcast leading shape (all axes but the last) of ``arrays``, or a named error."""
    try:
        return np.broadcast_shapes(*(array.shape[:-1] for array in arrays))
    except ValueError:
        shapes = ", ".join(str(array.shape) for array in arrays)
        raise ValueError(f"{names} must broadcast together, got shapes {shapes}") from None


def _finite(result: FloatArray, problem: str) -> FloatArray:
    if not np.isfinite(result).all():
        raise ValueError(f"{problem}: the result overflows float64")
    return result


def _join(scalar: FloatArray, vector: FloatArray) -> FloatArray:
    """Scalar parts ``(..., 1)`` and vector parts ``(..., 3)`` into quaternions ``(..., 4)``."""
    lead = np.broadcast_shapes(scalar.shape[:-1], vector.shape[:-1])
    return np.concatenate(
        [np.broadcast_to(scalar, (*lead, 1)), np.broadcast_to(vector, (*lead, 3))], axis=-1
    )


def identity(shape: tuple[int, ...] = ()) -> FloatArray:
    """Identity rotations ``(1, 0, 0, 0)`` (scalar-first) of shape ``shape + (4,)``.

    Examples
    --------
    >>> identity()
    array([1., 0., 0., 0.])
    """
    if not isinstance(shape, tuple) or not all(
        isinstance(n, int | np.integer) and not isinstance(n, bool) and n >= 0 for n in shape
    ):
        raise TypeError(f"`shape` must be a tuple of non-negative integers, got {shape!r}")
    result = np.zeros((*shape, 4))
    result[..., 0] = 1.0
    return result


def multiply(p: npt.ArrayLike, q: npt.ArrayLike) -> FloatArray:
    """Hamilton product ``p q`` of scalar-first quaternions: apply ``q``, then ``p``.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Scalar-first quaternions; the leading shapes broadcast.

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> i, j = [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]
    >>> multiply(i, j)  # i j = k
    array([0., 0., 0., 1.])
    """
    a, b = _quaternions(p, "p"), _quaternions(q, "q")
    _lead_shape("`p` and `q`", a, b)
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    with np.errstate(over="ignore", invalid="ignore"):  # checked by _finite
        product = np.stack(
            [
                w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            ],
            axis=-1,
        )
    return _finite(product, "`p` and `q` are too large")


def conjugate(q: npt.ArrayLike) -> FloatArray:
    """Conjugate ``(w, -x, -y, -z)`` of scalar-first quaternions, shape ``(..., 4)``.

    Examples
    --------
    >>> conjugate([1.0, 2.0, 3.0, 4.0])
    array([ 1., -2., -3., -4.])
    """
    result = _quaternions(q)
    result[..., 1:] = 0.0 - result[..., 1:]  # 0 - 0 is +0, so zeros print without a sign
    return result


def inverse(q: npt.ArrayLike) -> FloatArray:
    """Multiplicative inverse ``conj(q) / |q|^2`` of nonzero scalar-first quaternions.

    Examples
    --------
    >>> inverse([2.0, 0.0, 0.0, 0.0])
    array([0.5, 0. , 0. , 0. ])
    """
    array = _quaternions(q)
    norm = _nonzero_norm(array, "q")
    with np.errstate(under="ignore", over="ignore"):  # checked by _finite
        result: FloatArray = conjugate(array) / norm / norm  # norm**2 could overflow
    return _finite(result, "`q` is too small to invert")


def normalize(q: npt.ArrayLike) -> FloatArray:
    """Unit scalar-first quaternions ``q / |q|``; a zero quaternion raises ``ValueError``.

    Examples
    --------
    >>> normalize([0.0, 0.0, 3.0, 4.0])
    array([0. , 0. , 0.6, 0.8])
    """
    return unit_rows(_quaternions(q), "q")


def canonical(q: npt.ArrayLike) -> FloatArray:
    """Pick one of ``q`` and ``-q``: ``w > 0``, or on a tie the first nonzero of x, y, z positive.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Scalar-first quaternions.

    Returns
    -------
    ndarray, shape (..., 4)
        The same rotations, one sign per rotation (so equal rotations compare equal).

    Examples
    --------
    >>> canonical([-0.5, 0.5, -0.5, 0.5])
    array([ 0.5, -0.5,  0.5, -0.5])
    >>> canonical([0.0, 0.0, -1.0, 0.0])
    array([0., 0., 1., 0.])
    """
    array = _quaternions(q)
    first = np.take_along_axis(array, np.argmax(array != 0.0, axis=-1)[..., np.newaxis], -1)
    return np.where(first < 0.0, -array, array) + 0.0  # + 0.0 turns -0.0 into 0.0


def sign_continuous(q: npt.ArrayLike, axis: int = 0) -> FloatArray:
    """The same rotations, signs flipped along ``axis``: neighbours get non-negative dot products.

    Canonical quaternions (``w >= 0``, as frame tables return them) jump to the other sign
    where the rotation passes a half turn, although the orientation moves smoothly. Engines
    and formats that interpolate or filter the four components (keyframe tracks in Unity,
    Godot or glTF, a low-pass filter) need neighbours on the same side: use this before
    exporting a sampled sequence. The first quaternion along ``axis`` keeps its sign; each
    next one is negated when its dot product with its (already adjusted) predecessor is
    negative. A dot product of exactly 0 (a half turn between neighbours) keeps the sign.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Scalar-first quaternions ``(w, x, y, z)``, not necessarily unit.
    axis : int, default 0
        The axis of ``q`` along which the sequence runs (NumPy numbering, negative counts from
        the end); not the last, which holds the components.

    Returns
    -------
    ndarray, shape of ``q``
        A new array: each quaternion is ``q`` or ``-q`` (exactly), so the rotations are the
        same; ``q`` is not modified.

    Examples
    --------
    >>> track = np.array([[0.0, 0.0, 0.0, 1.0], [0.1, 0.0, 0.0, -0.995], [0.3, 0.0, 0.0, -0.954]])
    >>> sign_continuous(track)
    array([[ 0.   ,  0.   ,  0.   ,  1.   ],
           [-0.1  ,  0.   ,  0.   ,  0.995],
           [-0.3  ,  0.   ,  0.   ,  0.954]])
    """
    array = _quaternions(q)
    if isinstance(axis, bool) or not isinstance(axis, int | np.integer):
        raise TypeError(f"`axis` must be an integer, got {type(axis).__name__}")
    if not -array.ndim <= axis < array.ndim or axis % array.ndim == array.ndim - 1:
        raise ValueError(
            f"`axis` must be an axis of `q` other than its last (the components), got {axis} "
            f"for shape {array.shape}"
        )
    moved = np.moveaxis(array, int(axis) % array.ndim, 0)
    flips = np.cumsum(np.sum(moved[1:] * moved[:-1], axis=-1) < 0.0, axis=0) % 2
    signs = np.concatenate([np.ones((1, *moved.shape[1:-1])), 1.0 - 2.0 * flips], axis=0)
    signs = signs[: moved.shape[0]]  # an empty sequence stays empty
    result: FloatArray = np.moveaxis(moved * signs[..., np.newaxis], 0, int(axis) % array.ndim)
    return result + 0.0  # + 0.0 turns -0.0 into 0.0


def rotate(q: npt.ArrayLike, v: npt.ArrayLike) -> FloatArray:
    """Rotate vectors ``v`` by unit scalar-first quaternions ``q`` (``q v q*``).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit scalar-first quaternions (normalise first if unsure).
    v : array_like, shape (..., 3)
        Vectors; the leading shapes broadcast.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> quarter_turn_z = from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    >>> np.round(rotate(quarter_turn_z, [1.0, 0.0, 0.0]), 12) + 0.0
    array([0., 1., 0.])
    """
    array, vectors = _quaternions(q), _vectors(v, "v")
    _lead_shape("`q` and `v`", array, vectors)
    w = array[..., :1]
    axis = array[..., 1:]
    # v + 2 w (a x v) + 2 a x (a x v), the expanded sandwich product
    with np.errstate(over="ignore", invalid="ignore"):  # checked by _finite
        cross = np.cross(axis, vectors)
        result: FloatArray = vectors + 2.0 * w * cross + 2.0 * np.cross(axis, cross)
    return _finite(result, "`q` and `v` are too large")


def to_matrix(q: npt.ArrayLike) -> FloatArray:
    """Rotation matrices of unit scalar-first quaternions, shape ``(..., 3, 3)``.

    ``to_matrix(q) @ v`` equals ``rotate(q, v)``.

    Examples
    --------
    >>> np.round(to_matrix(from_axis_angle([1.0, 0.0, 0.0], np.pi)), 12) + 0.0
    array([[ 1.,  0.,  0.],
           [ 0., -1.,  0.],
           [ 0.,  0., -1.]])
    """
    w, x, y, z = np.moveaxis(_quaternions(q), -1, 0)
    with np.errstate(over="ignore", invalid="ignore"):  # checked by _finite
        matrix = np.stack(
            [
                np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
            ],
            axis=-2,
        )
    return _finite(matrix, "`q` is too large")


def from_matrix(matrix: npt.ArrayLike) -> FloatArray:
    """Unit scalar-first quaternions (canonical sign) of rotation matrices ``(..., 3, 3)``.

    Uses the largest of the four squared components to divide by (Shepperd's choice), so it is
    accurate for every rotation, including half turns. Matrices must be orthonormal with
    determinant +1 to 1e-6. The sign is :func:`canonical`'s: ``w > 0``, or on a tie the first
    nonzero of x, y, z positive.

    Examples
    --------
    >>> from_matrix(np.eye(3))
    array([1., 0., 0., 0.])
    """
    m = as_float_array(matrix, "matrix")
    if m.ndim < 2 or m.shape[-2:] != (3, 3):
        raise ValueError(f"`matrix` must have shape (..., 3, 3), got {m.shape}")
    gram = np.einsum("...ki,...kj->...ij", m, m)
    if not np.allclose(gram, np.eye(3), atol=1e-6) or np.any(np.linalg.det(m) < 0.0):
        raise ValueError("`matrix` must be a rotation: orthonormal with determinant +1")
    return _matrix_quaternions(m)


def _matrix_quaternions(m: FloatArray) -> FloatArray:
    """:func:`hermite._frame_math.matrix_quaternions` for any leading shape ``(..., 3, 3)``."""
    result: FloatArray = matrix_quaternions(m.reshape(-1, 3, 3)).reshape((*m.shape[:-2], 4))
    return result


def rotation_matrix_to_quaternion(m: FloatArray) -> FloatArray:
    """Deprecated: :func:`from_matrix`, which checks its input; removed in hermite 0.3.

    Returns :func:`from_matrix`'s result without its checks, for matrices ``(..., 3, 3)``
    known to be rotations.
    """
    warn_renamed("quaternion.rotation_matrix_to_quaternion(m)", "quaternion.from_matrix(m)")
    return _matrix_quaternions(np.asarray(m, dtype=np.float64))


def from_axis_angle(axis: npt.ArrayLike, angle: npt.ArrayLike) -> FloatArray:
    """Scalar-first quaternions of rotations by ``angle`` (radians, right hand) about ``axis``.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axes (normalised here; must be nonzero).
    angle : array_like, shape (...)
        Angles in radians; broadcasts with the axes' leading shape.

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> np.round(from_axis_angle([0.0, 0.0, 2.0], np.pi), 12) + 0.0
    array([0., 0., 0., 1.])
    """
    axes = _vectors(axis, "axis")
    angles = as_float_array(angle, "angle")[..., np.newaxis]
    _lead_shape("`axis` and `angle`", axes, angles)
    half = 0.5 * angles
    return _join(np.cos(half), np.sin(half) * unit_rows(axes, "axis"))


def to_axis_angle(q: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Axes (unit, shape ``(..., 3)``) and angles in [0, pi] of scalar-first quaternions.

    The identity gives the axis ``(1, 0, 0)`` and angle 0. The angle comes from ``atan2``, so
    it is accurate for tiny rotations too.

    Examples
    --------
    >>> axis, angle = to_axis_angle(from_axis_angle([0.0, 1.0, 0.0], 0.25))
    >>> axis, round(float(angle), 12)
    (array([0., 1., 0.]), 0.25)
    """
    unit = canonical(normalize(q))
    sine = scaled_norm(unit[..., 1:])[..., 0]
    angle = 2.0 * np.arctan2(sine, unit[..., 0])
    vector = np.where(sine[..., np.newaxis] > 0.0, unit[..., 1:], [1.0, 0.0, 0.0])
    axis = unit_rows(vector, "q")  # scaled first: exact for subnormal parts too
    return axis, angle


# |w| of a unit relative rotation at or below this is a half turn to rounding (see slerp's Notes)
_HALF_TURN_TIE = 64.0 * float(np.finfo(np.float64).eps)


def slerp(q0: npt.ArrayLike, q1: npt.ArrayLike, t: npt.ArrayLike) -> FloatArray:
    """Spherical linear interpolation from ``q0`` (t = 0) to ``q1`` (t = 1), shortest arc.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Nonzero scalar-first quaternions, normalised here (unit inputs are the usual case).
    t : array_like, shape (...)
        Interpolation parameters; all three broadcast together.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions: exactly ``normalize(q0)`` at t = 0, and exactly ``normalize(q1)``
        or ``-normalize(q1)`` at t = 1, the sign the arc arrives with (``-`` when
        ``q0 . q1 < 0``, or as the half-turn rule in the Notes decides). For nearly equal inputs
        the small-angle form keeps full precision.

    Notes
    -----
    The path is ``a r**t`` with ``a = normalize(q0)`` and ``r = a* normalize(q1)`` (scalar
    part ``w``), or ``-r``: the sign with ``w > 0``, the shorter arc. When ``|w| <= 64 eps``
    the relative rotation is a half turn to rounding, both arcs are equally long, and the
    sign is instead the one that makes the first of r's ``x, y, z`` with magnitude above
    ``64 eps`` positive (a unit ``r`` with ``w`` that small has a component near 1).

    The rule reads ``r`` alone, and ``(p q0)* (p q1) = q0* q1`` for unit ``p``, so
    ``slerp(p q0, p q1, t) = p slerp(q0, q1, t)`` holds at half turns too; negating ``q1``
    (the same rotation) negates ``r`` and keeps the path. Rounding moves the computed ``r`` by
    a few eps, which changes the decision only if a true ``|w|`` or ``|x|, |y|, |z|`` lies
    within rounding of ``64 eps`` itself, never for exact zeros or components of order 1 (a
    plain "first nonzero component" would flip on the rounding-level x of a turn about y).
    Invariance under right multiplication, ``slerp(q0 p, q1 p, t) = slerp(q0, q1, t) p``,
    holds off ties only: it turns the axis of ``r``, and no choice of one of two opposite
    axes is unchanged by every rotation.

    Examples
    --------
    >>> half = slerp(identity(), from_axis_angle([0.0, 0.0, 1.0], np.pi / 2), 0.5)
    >>> np.allclose(half, from_axis_angle([0.0, 0.0, 1.0], np.pi / 4))
    True
    >>> slerp(identity(), [0.0, 0.0, 0.0, -1.0], 0.5)  # a half turn: the arc about +z
    array([0.70710678, 0.        , 0.        , 0.70710678])
    """
    a, b = unit_rows(_quaternions(q0, "q0"), "q0"), unit_rows(_quaternions(q1, "q1"), "q1")
    fraction = as_float_array(t, "t")[..., np.newaxis]
    _lead_shape("`q0`, `q1` and `t`", a, b, fraction)
    # relative rotation r = a* b, flipped onto the short arc (or by the half-turn rule); then
    # a r^t via its angle
    relative = multiply(conjugate(a), b)
    scalar, vector = relative[..., 0:1], relative[..., 1:]
    clear = np.abs(vector) > _HALF_TURN_TIE  # never all False when |w| <= the tie
    first = np.take_along_axis(vector, np.argmax(clear, axis=-1)[..., np.newaxis], -1)
    flip = np.where(np.abs(scalar) <= _HALF_TURN_TIE, first < 0.0, scalar < 0.0)
    relative = np.where(flip, -relative, relative)
    sine = scaled_norm(relative[..., 1:])  # no underflow to 0 for tiny nonzero parts
    half_angle = np.arctan2(sine, relative[..., 0:1])
    scaled = fraction * half_angle
    # sin(t x) / sin(x) with the t-times-axis limit where the angle vanishes
    ratio = np.where(sine > 0.0, np.sin(scaled) / np.where(sine > 0.0, sine, 1.0), fraction)
    power = _join(np.cos(scaled), ratio * relative[..., 1:])
    result = multiply(a, power)
    shape = result.shape
    # the ends exactly: a r^0 = a, and a (s r) = s a a* b = s b for the sign s taken
    result = np.where(np.broadcast_to(fraction == 1.0, shape), np.where(flip, 0.0 - b, b), result)
    return np.where(np.broadcast_to(fraction == 0.0, shape), np.broadcast_to(a, shape), result)


def to_scipy(q: npt.ArrayLike) -> Rotation:
    """A :class:`scipy.spatial.transform.Rotation` from scalar-first quaternions ``(..., 4)``.

    A single quaternion gives a single rotation; stacks of more than one axis are flattened to
    one stack of ``N`` rotations.

    Examples
    --------
    >>> to_scipy([1.0, 0.0, 0.0, 0.0]).as_quat(scalar_first=True)
    array([1., 0., 0., 0.])
    """
    from scipy.spatial.transform import Rotation

    array = unit_rows(_quaternions(q), "q")  # scipy's own error would not name `q`
    return Rotation.from_quat(array.reshape(-1, 4) if array.ndim > 2 else array, scalar_first=True)


def from_scipy(rotation: Rotation) -> FloatArray:
    """Scalar-first quaternions ``(..., 4)`` of a :class:`scipy.spatial.transform.Rotation`.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation
    >>> from_scipy(Rotation.identity())
    array([1., 0., 0., 0.])
    """
    from scipy.spatial.transform import Rotation

    if not isinstance(rotation, Rotation):
        raise TypeError(f"`rotation` must be a scipy Rotation, got {type(rotation).__name__}")
    result: FloatArray = np.asarray(rotation.as_quat(scalar_first=True), dtype=np.float64)
    return result
