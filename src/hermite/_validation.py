"""Input validation shared by every public entry point.

Every check raises ``ValueError`` or ``TypeError`` whose message names the argument in backticks,
states the rule and shows what was received. Validators return new float64 arrays (or read-only
views of them), so callers never modify their inputs.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

_FEW_NUMBERS = 16  # arrays this small are checked for finiteness in Python: faster than NumPy

# The out-of-range vocabulary (the conventions page): queries by distance clamp or refuse;
# queries by spline parameter may also extrapolate, since only a polynomial continues past its ends.
OutOfRange = Literal["clamp", "error"]
OUT_OF_RANGE: tuple[OutOfRange, ...] = ("clamp", "error")
SplineOutOfRange = Literal["error", "clamp", "extrapolate"]
SPLINE_OUT_OF_RANGE: tuple[SplineOutOfRange, ...] = ("error", "clamp", "extrapolate")

__all__ = [
    "OUT_OF_RANGE",
    "SPLINE_OUT_OF_RANGE",
    "FloatArray",
    "IntArray",
    "OutOfRange",
    "SplineOutOfRange",
    "as_float_array",
    "as_points",
    "as_real",
    "as_unit_vector",
    "body_axes",
    "check_choice",
    "check_derivative_order",
    "check_flag",
    "check_samples",
    "check_tolerance",
    "check_unit_interval",
    "read_only",
    "scaled_norm",
    "unit_rows",
]


def _describe(array: np.ndarray[Any, Any]) -> str:
    return f"shape {array.shape} and dtype {array.dtype}"


def _refuse_masked(value: object, name: str) -> None:
    """Masked arrays would lose their mask silently in np.asarray: refuse them by name."""
    if isinstance(value, np.ma.MaskedArray):
        raise TypeError(
            f"`{name}` is a masked array, whose mask hermite would silently drop: fill it "
            "(`.filled(value)`) or keep the unmasked entries (`.compressed()`) first"
        )


def as_float_array(value: object, name: str) -> FloatArray:
    """Convert ``value`` to a finite float64 array, rejecting non-numeric and non-finite input.

    Parameters
    ----------
    value : array_like
        Anything NumPy can turn into a real numeric array (lists, scalars, integer arrays).
    name : str
        The argument name used in error messages.

    Returns
    -------
    ndarray of float64
        A new array (never a view of ``value``), of the same shape.

    Raises
    ------
    TypeError
        If ``value`` is not real-valued numeric data (strings, objects, complex numbers), or
        is a masked array.
    ValueError
        If any entry is NaN or infinite.
    """
    _refuse_masked(value, name)
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as error:  # ragged nested sequences
        raise ValueError(f"`{name}` must be a rectangular numeric array: {error}") from None
    if raw.dtype.kind not in "biuf":
        raise TypeError(f"`{name}` must hold real numbers, got {_describe(raw)}")
    array = np.array(raw, dtype=np.float64, copy=True)
    # NumPy's reductions cost microseconds on one point: a few numbers are checked in Python
    few = array.size <= _FEW_NUMBERS
    if not (all(map(math.isfinite, array.ravel().tolist())) if few else np.isfinite(array).all()):
        bad = np.argwhere(~np.isfinite(array))[0]
        where = tuple(int(i) for i in bad)
        raise ValueError(
            f"`{name}` must be finite, got {array[where] if where else array.item()} "
            f"at index {where}"
        )
    return array


def as_points(value: object, name: str = "points", min_count: int = 2) -> FloatArray:
    """Validate a point array of shape ``(n, dim)`` with ``n >= min_count``.

    Parameters
    ----------
    value : array_like, shape (n, dim)
        The points.
    name : str
        The argument name used in error messages.
    min_count : int
        The smallest acceptable ``n``.

    Returns
    -------
    ndarray of float64, shape (n, dim)
        A new contiguous array.
    """
    points = as_float_array(value, name)
    if points.ndim != 2:
        hint = " (for 1-D data pass `values[:, None]`)" if points.ndim == 1 else ""
        raise ValueError(f"`{name}` must have shape (n, dim), got shape {points.shape}{hint}")
    if points.shape[1] < 1:
        raise ValueError(f"`{name}` must have at least one coordinate, got shape {points.shape}")
    if points.shape[0] < min_count:
        raise ValueError(
            f"`{name}` must hold at least {min_count} points, got {points.shape[0]} "
            f"(shape {points.shape})"
        )
    return points


def check_flag(value: object, name: str) -> bool:
    """Validate a boolean option (``bool`` or ``numpy.bool_``) and return it as ``bool``."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"`{name}` must be True or False, got {value!r}")
    return bool(value)


def as_real(value: object, name: str) -> float:
    """Validate one finite real number (a Python or NumPy scalar, or a 0-d array)."""
    _refuse_masked(value, name)
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real | np.ndarray):
        raise TypeError(f"`{name}` must be a real number, got {value!r}")
    array = np.asarray(value)
    if array.ndim != 0 or array.dtype.kind not in "iuf":
        raise TypeError(f"`{name}` must be a real number, got {value!r}")
    number = float(array)
    if not np.isfinite(number):
        raise ValueError(f"`{name}` must be finite, got {number!r}")
    return number


def scaled_norm(array: FloatArray) -> FloatArray:
    """Euclidean norms along the last axis, safe from overflow and underflow (keepdims)."""
    scale = np.max(np.abs(array), axis=-1, keepdims=True)
    safe = np.where(scale > 0.0, scale, 1.0)
    with np.errstate(over="ignore"):  # a norm past float64's range is inf; callers check
        result: FloatArray = scale * np.sqrt(np.sum((array / safe) ** 2, axis=-1, keepdims=True))
    return result


def unit_rows(array: FloatArray, name: str) -> FloatArray:
    """Rows (last axis) scaled to unit length, for any finite magnitude; zero rows raise."""
    scale = np.max(np.abs(array), axis=-1, keepdims=True)
    if np.any(scale == 0.0):
        raise ValueError(f"`{name}` must be nonzero")
    scaled = array / scale  # exact enough, and keeps the squares below overflow
    result: FloatArray = scaled / np.sqrt(np.sum(scaled**2, axis=-1, keepdims=True))
    return result


def check_derivative_order(nu: object, max_order: int = 3) -> int:
    """Validate a derivative order ``nu`` in ``0..max_order`` and return it as ``int``."""
    if isinstance(nu, bool) or not isinstance(nu, numbers.Integral):
        raise TypeError(f"`nu` must be an integer, got {nu!r} of type {type(nu).__name__}")
    order = int(nu)
    if not 0 <= order <= max_order:
        raise ValueError(f"`nu` must be between 0 and {max_order}, got {order}")
    return order


def check_unit_interval(value: object, name: str) -> float:
    """Validate a real scalar in the closed interval [0, 1] and return it as ``float``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"`{name}` must be a real number, got {value!r}")
    number = float(value)
    if not 0.0 <= number <= 1.0:  # also rejects NaN
        raise ValueError(f"`{name}` must lie in [0, 1], got {number!r}")
    return number


def check_choice(value: object, name: str, choices: tuple[str, ...]) -> str:
    """Validate that ``value`` is one of the strings in ``choices``."""
    if not isinstance(value, str) or value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise ValueError(f"`{name}` must be one of {options}, got {value!r}")
    return value


ArrayT = TypeVar("ArrayT", bound="np.ndarray[Any, Any]")


def read_only(array: ArrayT) -> ArrayT:
    """Return ``array`` with its write flag cleared (it must own or solely view its data)."""
    array.flags.writeable = False
    return array


def check_samples(samples: object) -> int:
    """A whole ``samples_per_segment`` in [1, 1000000]."""
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer):
        raise TypeError(f"`samples_per_segment` must be an integer, got {samples!r}")
    if not 1 <= samples <= 1_000_000:
        raise ValueError(f"`samples_per_segment` must be in [1, 1000000], got {samples!r}")
    return int(samples)


def check_tolerance(tolerance: object, low: float, high: float) -> float:
    """A real ``tolerance`` within ``[low, high]``."""
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float | np.floating):
        raise TypeError(f"`tolerance` must be a real number, got {tolerance!r}")
    value = float(tolerance)
    if not low <= value <= high:  # also rejects NaN
        raise ValueError(f"`tolerance` must lie in [{low}, {high}], got {value!r}")
    return value


def as_unit_vector(vector: object, name: str) -> FloatArray:
    """A nonzero 3-vector made unit length (a direction: an axis, an up vector)."""
    array = as_float_array(vector, name)
    if array.shape != (3,):
        raise ValueError(f"`{name}` must be a 3-vector, got shape {array.shape}")
    if not np.any(array):
        raise ValueError(f"`{name}` must be nonzero, got {array.tolist()}")
    return unit_rows(array, name)


def body_axes(forward_axis: object, up_axis: object) -> tuple[FloatArray, FloatArray]:
    """A body's forward and up axes as unit 3-vectors, checked to be perpendicular."""
    forward = as_unit_vector(forward_axis, "forward_axis")
    up = as_unit_vector(up_axis, "up_axis")
    if abs(float(np.dot(forward, up))) > 1e-9:
        raise ValueError(
            "`forward_axis` and `up_axis` must be perpendicular, got "
            f"{forward.tolist()} and {up.tolist()}"
        )
    return forward, up
