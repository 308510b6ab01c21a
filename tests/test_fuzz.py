"""Hostile-input fuzzing of the whole public API.

The contract, for every public function, method and constructor: a call either

* returns finite results of the documented shapes (no NaN or infinity anywhere in the output),
  leaving every input exactly as it was (bit for bit, flags included), or
* raises ``ValueError`` or ``TypeError`` whose message names the offending argument in
  backticks (one of the parameters of the function called, or a keyword it was given).

Anything else is a bug: another exception type (``IndexError``, ``ZeroDivisionError``,
``OverflowError``, ``MemoryError``, numba errors, ``AssertionError``), a ``RuntimeWarning``
(pytest turns warnings into errors), a silently non-finite output, a modified input, or a hang.
:func:`check_call` enforces it. The hypothesis tests feed it NaN, infinities, -0.0, subnormals,
magnitudes from 1e-300 to 1e308, empty arrays, single and repeated points, collinear points,
wrong ranks and shapes, every dtype kind (bool, int, float32, complex, object, strings), Python
lists and scalars, ragged lists, None, strided, transposed and read-only views. The explicit tests
after them pin every failure found, one test per bug, with the smallest input that shows it.

Hang safety. A certified arc-length build ran for many minutes when the squared speed was
subnormal (speeds between about 1e-164 and 1e-152; see
:func:`test_table_build_of_a_tiny_curve_terminates`, which runs in a subprocess with a time
limit). So the in-process fuzzing of arc lengths and frames draws coordinates as small integers
times scales that keep every speed out of that band (and skips curves a table refuses with a
ValueError, which the constructor fuzzing covers); everything else sees arbitrary floats.
"""

from __future__ import annotations

import copy
import inspect
import math
import re
import subprocess
import sys
import tempfile
import textwrap
import warnings
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, note, reject, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.interpolate import PPoly
from scipy.spatial.transform import Rotation

from hermite import (
    ArcLengthTable,
    DistanceProfile,
    EditablePath,
    Follower,
    FrameTable,
    HermiteSpline,
    catmull_rom,
    closest_parameter,
    hermite_basis,
    hermite_matrix,
    kochanek_bartels,
    orientation_by_distance,
    sample_by_distance,
    transform_by_distance,
)
from hermite import quaternion as quat

NAN, INF = float("nan"), float("inf")
MAX = float(np.finfo(np.float64).max)
TINY = float(np.finfo(np.float64).tiny)  # smallest normal
SUBNORMAL = 5e-324

# -- the contract ----------------------------------------------------------------------------

BACKTICKED = re.compile(r"`([^`]+)`")
SELF_NAMES = ((HermiteSpline, "spline"), (ArcLengthTable, "table"), (FrameTable, "frames"))


def _parameter_names(fn: Callable[..., object], kwargs: dict[str, object]) -> set[str]:
    """Names an error of ``fn`` may blame: its parameters, plus keywords passed through ``**``."""
    target = fn.__init__ if inspect.isclass(fn) else fn  # type: ignore[misc]
    try:
        parameters = inspect.signature(target).parameters.values()
    except ValueError:  # no signature (some builtins): any backticked name will do
        return set()
    names = {p.name for p in parameters if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)}
    if any(p.kind is p.VAR_KEYWORD for p in parameters):
        names |= set(kwargs)
    names.discard("self")
    owner = getattr(fn, "__self__", None)  # a method may blame the object it is called on
    names |= {name for kind, name in SELF_NAMES if isinstance(owner, kind)}
    return names


def _fingerprint(value: object) -> object:
    """A record of ``value`` that compares equal only if nothing in it changed (bit for bit)."""
    if isinstance(value, np.ndarray):
        contents = (
            tuple(id(item) for item in value.ravel(order="K"))
            if value.dtype.kind == "O"
            else value.tobytes(order="A")
        )
        return ("ndarray", value.dtype.str, value.shape, value.strides, value.flags.writeable,
                contents)  # fmt: skip
    if isinstance(value, list | tuple):
        return (type(value).__name__, tuple(_fingerprint(item) for item in value))
    if isinstance(value, dict):
        return ("dict", tuple((key, _fingerprint(item)) for key, item in value.items()))
    if isinstance(value, HermiteSpline):
        return ("spline", id(value), value.coefficients.tobytes(), value.points.tobytes())
    if isinstance(value, ArcLengthTable):
        return ("table", id(value), value.length, value.segment_lengths.tobytes())
    if isinstance(value, float | int | str | bytes | complex | np.generic) or value is None:
        return ("value", type(value).__name__, repr(value))
    return ("object", id(value))  # identity only


def _numeric_leaves(result: object) -> list[np.ndarray]:
    """Every array of numbers a result holds (tuples, library objects, scipy objects)."""
    if isinstance(result, tuple | list):
        return [leaf for item in result for leaf in _numeric_leaves(item)]
    if isinstance(result, HermiteSpline):
        return [result.points, result.segment_tangents, result.coefficients]
    if isinstance(result, ArcLengthTable):
        return [np.asarray(result.length), result.segment_lengths]
    if isinstance(result, FrameTable):
        return [np.asarray(result.holonomy)]
    if isinstance(result, EditablePath):
        return [result.points, result.spline.coefficients, np.asarray(result.table.length)]
    if isinstance(result, Follower):
        return [np.asarray([result.distance, result.velocity, result.speed])]
    if isinstance(result, DistanceProfile):
        return [result.distances]
    if result is None:  # an orientation a path of this dimension does not have
        return []
    if isinstance(result, PPoly):
        return [result.c, result.x]
    if isinstance(result, Rotation):
        return [result.as_quat()]
    if isinstance(result, np.ndarray | np.generic | float | int):
        return [np.asarray(result)]
    raise AssertionError(f"unexpected result type {type(result).__name__}")


def _show(value: object) -> str:
    """repr, with the data of library objects spelled out so a failure can be replayed."""
    if isinstance(value, HermiteSpline):
        return (
            f"HermiteSpline({value.points.tolist()}, {value.segment_tangents.tolist()}, "
            f"closed={value.closed})"
        )
    if isinstance(value, ArcLengthTable):
        return (
            f"ArcLengthTable({_show(value.spline)}, samples_per_segment="
            f"{value.samples_per_segment}, tolerance={value.tolerance})"
        )
    if isinstance(value, FrameTable):
        return f"<FrameTable mode={value.mode!r} of {_show(value._table)}>"
    return repr(value)[:300]


def _describe_call(fn: Callable[..., object], args: tuple[object, ...], kwargs: dict) -> str:
    name = getattr(fn, "__qualname__", repr(fn))
    shown = [_show(a) for a in args] + [f"{k}={_show(v)}" for k, v in kwargs.items()]
    owner = getattr(fn, "__self__", None)
    where = (
        f" on {_show(owner)}"
        if isinstance(owner, HermiteSpline | ArcLengthTable | FrameTable)
        else ""
    )
    return f"{name}({', '.join(shown)}){where}"


def check_call(fn: Callable[..., object], *args: object, **kwargs: object) -> object:
    """Call ``fn`` and enforce the contract; return the result, or None if it raised properly.

    Warnings are errors inside the call (as under pytest), so floating-point overflow shows up
    as a RuntimeWarning, which the contract forbids.
    """
    before = [_fingerprint(a) for a in args]
    before_kw = {k: _fingerprint(v) for k, v in kwargs.items()}
    call = _describe_call(fn, args, kwargs)
    result: object = None
    refusal: ValueError | TypeError | None = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            result = fn(*args, **kwargs)
    except (ValueError, TypeError) as error:
        refusal = error
    except Exception as error:  # any other type breaks the contract
        pytest.fail(f"{call} raised {type(error).__name__}: {error}", pytrace=False)
    if refusal is not None:
        message = str(refusal)
        # `roll[0]` names the argument `roll` (its first part)
        named = {m.split()[0].split("[")[0] for m in BACKTICKED.findall(message) if m.split()}
        allowed = _parameter_names(fn, kwargs)
        assert named & allowed if allowed else named, (
            f"{call} raised {type(refusal).__name__} naming no argument of {sorted(allowed)} "
            f"in backticks: {message!r}"
        )
    else:
        for leaf in _numeric_leaves(result):
            if leaf.dtype.kind in "fc":
                assert np.isfinite(leaf).all(), f"{call} returned non-finite values: {leaf!r}"
    for position, (old, value) in enumerate(zip(before, args, strict=True)):
        assert _fingerprint(value) == old, f"{call} modified argument {position}: now {value!r}"
    for key, old in before_kw.items():
        assert _fingerprint(kwargs[key]) == old, f"{call} modified `{key}`: now {kwargs[key]!r}"
    return result


# -- strategies ------------------------------------------------------------------------------

SPECIAL = (0.0, -0.0, SUBNORMAL, -SUBNORMAL, TINY, 1e-300, 1e-12, 0.5, 1.0, -1.0, 3.0, 1e12,
           1e150, 1e300, -1e300, MAX, -MAX, NAN, INF, -INF)  # fmt: skip
DIMS = st.integers(1, 4)
hostile_floats = st.one_of(
    st.sampled_from(SPECIAL), st.floats(), st.floats(min_value=-10.0, max_value=10.0)
)
# Scales for curves in the hang-free fuzzing (no speed in [1e-164, 1e-152], see the docstring);
# 1e-200 and 1e-300 curves have squared speeds that underflow to exactly zero.
SAFE_SCALES = (1e-300, 1e-200, 1e-12, 1e-3, 1.0, 1e3, 1e12, 1e100, 1e150)
# Scales of the curves whose tables are queried (a table may refuse the extreme ones above).
TABLE_SCALES = (1e-12, 1e-3, 1.0, 1e3, 1e12, 1e100)
ALL_SCALES = (*SAFE_SCALES, SUBNORMAL, 1e-158, 1e154, 1e200, 1e300, MAX)

# Inputs that are not arrays of real numbers at all. Fresh copies each draw (lists are mutable).
JUNK = (None, "abc", "", b"\x01", [[1.0, 2.0], [3.0]], [1.0, [2.0, 3.0]], [[[]]], {"a": 1}, set(),
        object(), 1j, [1j, 2.0], [], (), True, 10**400, [10**400], np.datetime64("2020-01-01"),
        np.array(["1.0", "2.0"]), np.array([1.0, None], dtype=object), Ellipsis)  # fmt: skip
junk = st.sampled_from(JUNK).map(copy.deepcopy)

FORMS = ("float64", "float64", "float64", "float32", "int64", "uint8", "bool", "complex",
         "object", "str", "list", "python", "strided", "fortran", "readonly", "float16",
         "longdouble")  # fmt: skip


def apply_form(array: np.ndarray, form: str) -> object:
    """``array`` (float64) dressed as ``form``: another dtype, a Python object or a view."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if form == "float64":
            return array
        if form in ("float32", "complex", "object", "str", "float16", "longdouble", "bool"):
            dtype = {"float32": np.float32, "complex": np.complex128, "object": object,
                     "str": str, "float16": np.float16, "longdouble": np.longdouble,
                     "bool": bool}[form]  # fmt: skip
            return array.astype(dtype)
        if form in ("int64", "uint8"):
            clean = np.nan_to_num(array, nan=0.0, posinf=1e6, neginf=-1e6).clip(-1e6, 1e6)
            return clean.astype(np.int64 if form == "int64" else np.uint8)
        if form == "list":
            return array.tolist()
        if form == "python":
            return array.tolist() if array.ndim else float(array)
        if form == "strided":
            return np.stack([array, array], axis=-1)[..., 0]
        if form == "fortran":
            return np.asfortranarray(array)
        if form == "readonly":
            frozen = array.copy()
            frozen.flags.writeable = False
            return frozen
    raise AssertionError(form)


def hostile(base: st.SearchStrategy[np.ndarray]) -> st.SearchStrategy[object]:
    """Mostly ``base`` in some form; sometimes junk or an array of the wrong shape."""
    wrong = hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=4),
        elements=hostile_floats,
    )
    return st.one_of(
        st.tuples(base, st.sampled_from(FORMS)).map(lambda pair: apply_form(*pair)),
        st.tuples(base, st.sampled_from(FORMS)).map(lambda pair: apply_form(*pair)),
        st.tuples(base, st.sampled_from(FORMS)).map(lambda pair: apply_form(*pair)),
        junk,
        wrong,
    )


def float_array(shape: tuple[int, ...], elements: st.SearchStrategy[float] = hostile_floats):
    return hnp.arrays(np.float64, shape, elements=elements)


@st.composite
def curve_points(
    draw: st.DrawFn,
    min_points: int = 1,
    max_points: int = 12,
    dims: st.SearchStrategy[int] = DIMS,
    scales: tuple[float, ...] = ALL_SCALES,
) -> np.ndarray:
    """Small-integer points times a scale, in hostile patterns (repeats, lines, a point)."""
    n = draw(st.integers(min_points, max_points))
    dim = draw(dims)
    grid = draw(float_array((n, dim), st.integers(-3, 3).map(float)))
    scale = draw(st.sampled_from(scales))
    pattern = draw(st.sampled_from(("random", "repeated", "equal", "collinear", "stall")))
    if pattern == "repeated" and n >= 2:  # runs of repeated points
        grid = np.repeat(grid[: (n + 1) // 2], 2, axis=0)[:n]
    elif pattern == "equal":
        grid = np.broadcast_to(grid[:1], grid.shape).copy()
    elif pattern == "collinear" and n >= 1:
        grid = np.outer(draw(float_array((n,), st.integers(-3, 3).map(float))), grid[0])
    elif pattern == "stall" and n >= 3:  # a zero-length segment between long ones
        grid[1:] *= 100.0
        grid[n // 2] = grid[n // 2 - 1]
    with np.errstate(over="ignore"):  # huge scales may overflow to inf: hostile too
        return grid * scale


@st.composite
def splines(
    draw: st.DrawFn,
    dims: st.SearchStrategy[int] = DIMS,
    scales: tuple[float, ...] = SAFE_SCALES,
    max_points: int = 8,
) -> HermiteSpline:
    """Valid splines: Catmull-Rom, TCB or explicit tangents (cusps, zero tangents, broken)."""
    points = draw(curve_points(min_points=2, max_points=max_points, dims=dims, scales=scales))
    closed = draw(st.booleans())
    kind = draw(st.sampled_from(("catmull_rom", "tcb", "tangents", "per_segment")))
    if kind == "catmull_rom":
        alpha = draw(st.sampled_from((0.0, 0.5, 1.0)))
        return catmull_rom(points, alpha=alpha, closed=closed)
    if kind == "tcb":
        tcb = draw(st.sampled_from((-1.0, 0.0, 0.5, 1.0)))
        return kochanek_bartels(points, tension=tcb, continuity=-tcb, bias=tcb, closed=closed)
    n, dim = points.shape
    n_segments = n if closed else n - 1
    shape = (n, dim) if kind == "tangents" else (n_segments, 2, dim)
    scale = float(np.abs(points).max()) or 1.0
    tangents = draw(float_array(shape, st.sampled_from((0.0, 0.0, 1.0, -2.0, 1e-9)))) * scale
    return HermiteSpline(points, tangents, closed=closed)


def distance_queries(length: float, knots: np.ndarray) -> st.SearchStrategy[np.ndarray]:
    """Distances: specials, inside, beyond both ends, exactly at knots, huge."""
    inside = st.floats(min_value=-1.5, max_value=2.5).map(lambda f: f * length)
    at_knots = st.sampled_from(knots.tolist()) if knots.size else st.just(0.0)
    values = st.one_of(st.sampled_from(SPECIAL), inside, at_knots, st.floats())
    shapes = hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=5)
    return hnp.arrays(np.float64, shapes, elements=values)


flags = st.one_of(st.booleans(), st.sampled_from((None, 0, 1, np.bool_(True), "yes", 2.5)))
# no bools: a bool in a call's third place is the deprecated positional `extrapolate`
spline_out_of_range = st.sampled_from(
    ("error", "clamp", "extrapolate", None, "wrap", "Clamp", "", 0, 2.5, ["clamp"])
)
derivative_orders = st.one_of(
    st.integers(-2, 5), st.sampled_from((True, 1.0, None, "1", np.int64(1), np.uint8(2), 1.5))
)


# -- layer 1: basis --------------------------------------------------------------------------


@given(
    t=hostile(
        hnp.arrays(
            np.float64,
            hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
            elements=hostile_floats,
        )
    ),
    nu=derivative_orders,
)
def test_fuzz_hermite_basis(t, nu):
    result = check_call(hermite_basis, t, nu=nu)
    if result is not None:
        assert result.shape == (*np.shape(np.asarray(t)), 4)


@given(nu=derivative_orders)
def test_fuzz_hermite_matrix(nu):
    result = check_call(hermite_matrix, nu)
    if result is not None:
        assert result.shape == (4, 4)


# -- layer 2: splines ------------------------------------------------------------------------


@st.composite
def spline_arguments(draw: st.DrawFn) -> tuple[object, object, object, object]:
    points = draw(curve_points(min_points=0, scales=ALL_SCALES, dims=st.integers(0, 4)))
    if draw(st.booleans()):  # sprinkle specials
        points = points.copy()
        if points.size:
            points.flat[draw(st.integers(0, points.size - 1))] = draw(hostile_floats)
    closed = draw(flags)
    n, dim = points.shape
    n_segments = n if closed else max(n - 1, 0)
    shape = draw(st.sampled_from(((n, dim), (n_segments, 2, dim), (n + 1, dim), (n, 2, dim))))
    tangents = draw(float_array(shape, st.one_of(st.sampled_from(SPECIAL), st.floats(-3, 3))))
    return (draw(hostile(st.just(points))), draw(hostile(st.just(tangents))), closed,
            draw(spline_out_of_range))  # fmt: skip


@given(arguments=spline_arguments())
def test_fuzz_spline_constructor(arguments):
    points, tangents, closed, out_of_range = arguments
    spline = check_call(HermiteSpline, points, tangents, closed=closed, out_of_range=out_of_range)
    if spline is not None:
        n, dim = np.shape(np.asarray(points))
        assert spline.dim == dim
        assert spline.n_segments == (n if closed else n - 1)
        assert spline.coefficients.shape == (spline.n_segments, 4, dim)


@given(
    spline=splines(scales=ALL_SCALES[:-3]),
    u=hostile(
        hnp.arrays(
            np.float64,
            hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
            elements=st.one_of(hostile_floats, st.floats(-1.0, 13.0)),
        )
    ),
    nu=derivative_orders,
    out_of_range=spline_out_of_range,
)
def test_fuzz_spline_call(spline, u, nu, out_of_range):
    values = check_call(spline, u, nu=nu, out_of_range=out_of_range)
    if values is not None:
        assert values.shape == (*np.shape(np.asarray(u)), spline.dim)


@given(spline=splines(scales=ALL_SCALES[:-3]))
def test_fuzz_spline_conversions(spline):
    control = check_call(spline.to_bezier)
    if control is not None:
        assert control.shape == (spline.n_segments, 4, spline.dim)
        again = check_call(HermiteSpline.from_bezier, control, closed=spline.closed)
        if again is not None:
            assert again.n_segments == spline.n_segments
    ppoly = check_call(spline.to_ppoly)
    if ppoly is not None:
        value_shape = () if spline.dim == 1 else (spline.dim,)  # 1-D: scalar-valued
        assert ppoly.c.shape == (4, spline.n_segments, *value_shape)


@given(
    control=hostile(
        hnp.arrays(
            np.float64,
            st.tuples(st.integers(0, 4), st.sampled_from((4, 4, 3)), st.integers(0, 3)),
            elements=st.one_of(hostile_floats, st.integers(-3, 3).map(float)),
        )
    ),
    closed=flags,
    out_of_range=spline_out_of_range,
)
def test_fuzz_from_bezier(control, closed, out_of_range):
    spline = check_call(
        HermiteSpline.from_bezier, control, closed=closed, out_of_range=out_of_range
    )
    if spline is not None:
        assert spline.n_segments == np.shape(np.asarray(control))[0]


# -- layer 2b: tangents ----------------------------------------------------------------------

ends = st.one_of(st.none(), st.sampled_from(("extrapolate", "natural", "clamped", "Natural", 3)))
reals = st.one_of(
    hostile_floats, st.sampled_from((0, 1, True, None, "0.5", np.float32(0.5), np.array(0.5)))
)


@st.composite
def tangent_arguments(draw: st.DrawFn) -> tuple[object, dict[str, object]]:
    points = draw(curve_points(min_points=0, scales=ALL_SCALES, dims=st.integers(0, 4)))
    if draw(st.booleans()) and points.size:
        points = points.copy()
        points.flat[draw(st.integers(0, points.size - 1))] = draw(hostile_floats)
    options: dict[str, object] = {"closed": draw(flags), "end": draw(ends)}
    if draw(st.booleans()):
        dim = points.shape[1]
        shape = draw(st.sampled_from(((2, dim), (2, dim), (dim,), (3, dim))))
        options["end_tangents"] = draw(hostile(float_array(shape)))
    return draw(hostile(st.just(points))), options


@given(arguments=tangent_arguments(), alpha=reals, tension=reals)
def test_fuzz_catmull_rom(arguments, alpha, tension):
    points, options = arguments
    spline = check_call(catmull_rom, points, alpha=alpha, tension=tension, **options)
    if spline is not None:
        knots = np.asarray(points, dtype=np.float64)
        n = knots.shape[0]
        assert spline.n_segments == (n if spline.closed else n - 1)
        # the curve passes through its points (rounding relative to the coefficients)
        at_knots = spline(np.arange(n, dtype=np.float64))
        slack = 1e-12 * float(np.abs(spline.coefficients).max(initial=0.0)) * 8
        assert np.all(np.abs(at_knots - knots) <= slack)


per_point = st.one_of(
    reals, float_array((3,)), st.sampled_from(([0.0, 0.5, -1.0], [[0.0]], [0.0, 1.0]))
)


@given(arguments=tangent_arguments(), tension=per_point, continuity=per_point, bias=per_point)
def test_fuzz_kochanek_bartels(arguments, tension, continuity, bias):
    points, options = arguments
    spline = check_call(
        kochanek_bartels, points, tension=tension, continuity=continuity, bias=bias, **options
    )
    if spline is not None:
        n = np.shape(np.asarray(points))[0]
        assert spline.n_segments == (n if spline.closed else n - 1)


# -- layer 3: arc length ---------------------------------------------------------------------

samples_options = st.sampled_from(
    (None, None, 1, 2, 7, np.int64(3), 0, -1, 1_000_001, 2.0, True, "4", [4], NAN)
)
tolerance_options = st.sampled_from(
    (None, None, 1e-14, 1e-12, 1e-10, 1e-3, 0.1, 0.2, 0.0, -1e-3, 1e-15, NAN, INF, 1, True,
     "1e-6", np.float32(1e-6), np.float64(1e-8), [1e-6])
)  # fmt: skip
out_of_range_options = st.sampled_from(("clamp", "error", None, "wrap", 0, ["clamp"]))


@given(
    spline=st.one_of(splines(), junk),
    samples=samples_options,
    tolerance=tolerance_options,
    out_of_range=out_of_range_options,
)
def test_fuzz_arclength_table_constructor(spline, samples, tolerance, out_of_range):
    table = check_call(
        ArcLengthTable,
        spline,
        samples_per_segment=samples,
        tolerance=tolerance,
        out_of_range=out_of_range,
    )
    if table is not None:
        assert table.segment_lengths.shape == (spline.n_segments,)
        assert table.length >= 0.0
        assert np.all(table.segment_lengths >= 0.0)
        assert math.isclose(float(table.segment_lengths.sum()), table.length, rel_tol=1e-9)


def _table_or_reject(spline: HermiteSpline, **options: object) -> ArcLengthTable:
    """A table to query; a curve the library refuses (by ValueError) is tested elsewhere."""
    try:
        return ArcLengthTable(spline, **options)  # type: ignore[arg-type]
    except ValueError:
        reject()


@st.composite
def tables(draw: st.DrawFn, dims: st.SearchStrategy[int] = DIMS) -> ArcLengthTable:
    spline = draw(splines(dims=dims, scales=TABLE_SCALES))
    if draw(st.booleans()):
        return _table_or_reject(spline, samples_per_segment=draw(st.sampled_from((1, 3, 16))))
    return _table_or_reject(spline, tolerance=draw(st.sampled_from((1e-10, 1e-6, 1e-13))))


@given(table=tables(), data=st.data())
def test_fuzz_table_queries(table, data):
    spline = table.spline
    knots = table.distance_at(np.arange(spline.n_segments + 1.0))
    d = data.draw(hostile(distance_queries(table.length, knots)), label="d")
    policy = data.draw(out_of_range_options, label="out_of_range")
    nu = data.draw(derivative_orders, label="nu")
    u = data.draw(
        hostile(
            float_array(
                (data.draw(st.integers(0, 4)),), st.one_of(hostile_floats, st.floats(-1, 13))
            )
        ),
        label="u",
    )
    params = check_call(table.param_at, d, out_of_range=policy)
    if params is not None:
        shape = np.shape(np.asarray(d))
        assert params.shape == shape
        assert np.all((params >= 0.0) & (params <= spline.n_segments))
    points = check_call(table.sample_by_distance, d, nu=nu, out_of_range=policy)
    if points is not None:
        assert points.shape == (*np.shape(np.asarray(d)), spline.dim)
        if nu == 1:  # unit tangents, or zero where every derivative vanishes
            norms = np.linalg.norm(points, axis=-1)
            assert np.all((np.abs(norms - 1.0) < 1e-9) | (norms == 0.0))
    distances = check_call(table.distance_at, u)
    if distances is not None:
        assert distances.shape == np.shape(np.asarray(u))
        assert np.all((distances >= 0.0) & (distances <= table.length))


@given(
    table=tables(),
    n=st.sampled_from((None, None, -1, 0, 1, 2, 12, True, 2.0, "3", np.int64(5), np.uint8(3))),
    spacing=st.one_of(st.none(), hostile_floats, st.sampled_from(("1", [0.5], 1))),
    nu=derivative_orders,
)
def test_fuzz_evenly_spaced(table, n, spacing, nu):
    points = check_call(table.evenly_spaced, n=n, spacing=spacing, nu=nu)
    if points is not None:
        assert points.ndim == 2
        assert points.shape[1] == table.spline.dim
        if n is not None:
            assert points.shape[0] == int(n)


@settings(max_examples=30)
@given(spline=splines(scales=TABLE_SCALES), samples=st.sampled_from((1, 2, 5)))
def test_fuzz_chord_table_max_error(spline, samples):
    table = _table_or_reject(spline, samples_per_segment=samples)
    error = check_call(ArcLengthTable.max_error.fget, table)
    assert error is not None
    assert error >= 0.0


@given(
    spline=st.one_of(splines(), junk),
    data=st.data(),
    samples=samples_options,
    tolerance=tolerance_options,
    out_of_range=out_of_range_options,
)
def test_fuzz_module_sample_by_distance(spline, data, samples, tolerance, out_of_range):
    d = data.draw(hostile(distance_queries(3.0, np.array([0.0, 1.0]))), label="d")
    nu = data.draw(derivative_orders, label="nu")
    check_call(
        sample_by_distance,
        spline,
        d,
        nu=nu,
        samples_per_segment=samples,
        tolerance=tolerance,
        out_of_range=out_of_range,
    )


# -- closest points and followers ------------------------------------------------------------

window_options = st.sampled_from((None, None, 0.5, 1e-300, 1e300, 0.0, -1.0, NAN, INF, "1", [1.0]))


@given(spline=st.one_of(splines(scales=ALL_SCALES[:-3]), junk), data=st.data())
def test_fuzz_closest_parameter(spline, data):
    dim = spline.dim if isinstance(spline, HermiteSpline) else 2
    k = data.draw(st.integers(0, 4), label="k")
    points = data.draw(hostile(float_array((k, dim))), label="points")
    ranges = data.draw(
        st.one_of(st.none(), hostile(float_array((k, 2), st.floats(-3, 12)))), label="ranges"
    )
    u = check_call(closest_parameter, spline, points, ranges)
    if u is not None:
        assert u.shape == np.shape(np.asarray(points))[:-1]
        assert np.all((u >= 0.0) & (u <= spline.n_segments))


@given(table=tables(), data=st.data())
def test_fuzz_closest_distance(table, data):
    dim = table.spline.dim
    shape = data.draw(st.sampled_from(((), (3,), (2, 2), (0,))), label="shape")
    points = data.draw(hostile(float_array((*shape, dim))), label="points")
    near = data.draw(st.one_of(st.none(), hostile(float_array(shape))), label="near")
    window = data.draw(window_options, label="window")
    d = check_call(table.closest_distance, points, near=near, window=window)
    if d is not None:
        assert np.all((d >= 0.0) & (d <= table.length))
    found = check_call(table.closest_point, points, near=near, window=window)
    if found is not None:
        assert found.shape[-1] == dim


hostile_scalars = st.one_of(hostile_floats, junk, st.sampled_from((1, True, np.float32(2.0))))


@settings(max_examples=40)
@given(table=st.one_of(tables(dims=st.sampled_from((1, 2, 3))), junk), data=st.data())
def test_fuzz_follower(table, data):
    options = {
        name: data.draw(hostile_scalars, label=name)
        for name in ("speed", "distance", "max_acceleration")
        if data.draw(st.booleans(), label=f"give {name}")
    }
    options["mode"] = data.draw(st.sampled_from(("once", "loop", "ping_pong", "x", None)))
    follower = check_call(Follower, table, **options)
    if follower is None:
        return
    for _ in range(3):
        pose = check_call(follower.step, data.draw(hostile_scalars, label="dt"))
        if pose is not None:
            assert 0.0 <= follower.distance <= table.length
    point = data.draw(hostile(float_array((table.spline.dim,))), label="point")
    check_call(follower.follow, point)
    assert 0.0 <= follower.distance <= table.length


@given(data=st.data())
def test_fuzz_distance_profile(data):
    k = data.draw(st.integers(0, 5), label="k")
    times = data.draw(hostile(float_array((k,), st.floats(-5, 5))), label="times")
    distances = data.draw(hostile(float_array((k,))), label="distances")
    easing = data.draw(st.sampled_from(("smooth", "smoothstep", "linear", "cubic", None, 3)))
    profile = check_call(DistanceProfile, times, distances, easing=easing)
    if profile is None:
        return
    time = data.draw(hostile(float_array((3,))), label="time")
    check_call(profile, time)
    check_call(profile, time, nu=1)
    check_call(profile, time, nu=data.draw(derivative_orders, label="nu"))


@settings(max_examples=40)
@given(
    points=curve_points(min_points=2, max_points=8, scales=TABLE_SCALES),
    closed=st.booleans(),
    data=st.data(),
)
def test_fuzz_editable_path(points, closed, data):
    path = check_call(EditablePath, points, closed=closed, alpha=0.5)
    if path is None:
        return
    index = data.draw(st.one_of(st.integers(-10, 10), junk), label="index")
    point = data.draw(hostile(float_array((points.shape[1],))), label="point")
    for edit in (path.move, path.insert):
        edited = check_call(edit, index, point)
        if edited is not None:
            assert edited.table.length >= 0.0
    check_call(path.remove, index)


# -- layer 4: frames -------------------------------------------------------------------------

vectors3 = st.one_of(
    st.sampled_from(((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0))),
    hostile(float_array((3,))),
    hostile(float_array((2,))),
)


@st.composite
def frame_options(draw: st.DrawFn) -> dict[str, object]:
    options: dict[str, object] = {}
    if draw(st.booleans()):
        options["mode"] = draw(
            st.sampled_from(("rotation_minimizing", "frenet", "up_vector", "x", 1))
        )
    if draw(st.booleans()):
        options["up"] = draw(vectors3)
    if draw(st.booleans()):
        forward, body_up = draw(st.sampled_from((((0, 0, -1), (0, 1, 0)), ((1, 0, 0), (1, 1, 0)))))
        options["forward_axis"], options["up_axis"] = forward, body_up
    if draw(st.booleans()):
        options["forward_axis"] = draw(vectors3)
    if draw(st.booleans()):  # no tiny valid values: 1e-6 builds millions of nodes
        options["max_turn"] = draw(
            st.sampled_from((0.005, 0.05, 0.5, 0.0, 1e-7, 0.6, NAN, INF, "x", [0.1], None))
        )
    if draw(st.booleans()):
        options["curvature_threshold"] = draw(
            st.one_of(hostile_floats, st.sampled_from(("x", [0.1, 0.2])))
        )
    if draw(st.booleans()):
        keys = draw(
            st.sampled_from(
                ([0.0], [0.0, 1.0], [0.5, 0.25], [0.0, 1e300], [], [NAN], [0.0, 0.5, 1.0])
            )
        )
        angles = draw(st.one_of(float_array((len(keys),)), st.sampled_from(([0.0], None, "ab"))))
        options["roll"] = draw(
            st.sampled_from(((keys, angles), (keys,), 5, "ab", (keys, angles, keys)))
        )
    return options


@st.composite
def paths(draw: st.DrawFn) -> ArcLengthTable:
    """3D tables, including vertical segments (tangent parallel to up), cusps, two-point loops."""
    kind = draw(st.sampled_from(("random", "vertical", "two_point_loop", "cusp")))
    scale = draw(st.sampled_from(TABLE_SCALES))
    if kind == "vertical":
        points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 3.0], [1.0, 0.0, 3.0]])
        spline = catmull_rom(points[: draw(st.integers(2, 4))] * scale)
    elif kind == "two_point_loop":
        spline = catmull_rom(
            draw(float_array((2, 3), st.integers(-2, 2).map(float))) * scale, closed=True
        )
    elif kind == "cusp":
        points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]) * scale
        tangents = np.array(
            [[1.0, 0.0, 0.0], [draw(st.sampled_from((0.0, 1e-9))), 0.0, 0.0], [0.0, 1.0, 0.0]]
        )
        spline = HermiteSpline(points, tangents * scale, closed=draw(st.booleans()))
    else:
        spline = draw(splines(dims=st.just(3), max_points=6, scales=TABLE_SCALES))
    return _table_or_reject(spline)


def _check_frames(tangent, normal, binormal):
    for vector in (tangent, normal, binormal):
        assert np.allclose(np.linalg.norm(vector, axis=-1), 1.0, atol=1e-9)
    assert np.allclose(np.sum(tangent * normal, axis=-1), 0.0, atol=1e-9)
    assert np.allclose(np.cross(tangent, normal), binormal, atol=1e-9)


@settings(max_examples=40)
@given(
    table=st.one_of(paths(), paths(), tables(dims=st.sampled_from((2, 3)))),
    options=frame_options(),
    data=st.data(),
)
def test_fuzz_frame_table(table, options, data):
    note(_show(table))
    frames = check_call(FrameTable, table, **options)
    if frames is None:
        return
    d = data.draw(hostile(distance_queries(table.length, np.array([0.0, table.length]))), label="d")
    triple = check_call(frames.frames_by_distance, d)
    if triple is not None:
        shape = np.shape(np.asarray(d))
        assert all(v.shape == (*shape, 3) for v in triple)
        _check_frames(*triple)
    q = check_call(frames.orientation_by_distance, d)
    if q is not None:
        assert q.shape == (*np.shape(np.asarray(d)), 4)
        assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-9)
    transform = check_call(frames.transform_by_distance, d)
    if transform is not None:
        assert transform[0].shape == (*np.shape(np.asarray(d)), 3)
        assert transform[1].shape == (*np.shape(np.asarray(d)), 4)


@settings(max_examples=30)
@given(table=paths(), options=frame_options(), data=st.data())
def test_fuzz_table_orientation_shortcuts(table, options, data):
    note(_show(table))
    d = data.draw(hostile(distance_queries(table.length, np.array([0.0]))), label="d")
    q = check_call(orientation_by_distance, table, d, **options)
    if q is not None:
        assert q.shape == (*np.shape(np.asarray(d)), 4)
    check_call(transform_by_distance, table, d, **options)


@given(table=junk)
def test_fuzz_frame_table_rejects_non_tables(table):
    check_call(FrameTable, table)


# -- layer 4: quaternions --------------------------------------------------------------------

quaternion_like = hostile(
    hnp.arrays(
        np.float64,
        st.one_of(
            hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=3).map(lambda s: (*s, 4)),
            hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
        ),
        elements=st.one_of(hostile_floats, st.floats(-1.0, 1.0)),
    )
)
vector_like = hostile(
    hnp.arrays(
        np.float64,
        st.one_of(
            hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=3).map(lambda s: (*s, 3)),
            hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=4),
        ),
        elements=st.one_of(hostile_floats, st.floats(-1.0, 1.0)),
    )
)
scalars_like = hostile(
    hnp.arrays(np.float64, st.sampled_from(((), (), (1,), (2,), (3,))), elements=hostile_floats)
)


def _unit_norms(q):
    return np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-9)


@given(q=quaternion_like, p=quaternion_like)
def test_fuzz_quaternion_unary_and_product(q, p):
    for fn in (quat.conjugate, quat.inverse, quat.normalize, quat.canonical, quat.to_matrix):
        result = check_call(fn, q)
        if result is not None and fn is quat.normalize:
            assert _unit_norms(result)
    result = check_call(quat.to_axis_angle, q)
    if result is not None:
        axis, angle = result
        assert _unit_norms(axis)
        assert np.all((angle >= 0.0) & (angle <= np.pi))
    check_call(quat.multiply, p, q)


@given(q=quaternion_like, v=vector_like)
def test_fuzz_quaternion_rotate(q, v):
    check_call(quat.rotate, q, v)


@given(q0=quaternion_like, q1=quaternion_like, t=scalars_like)
def test_fuzz_slerp(q0, q1, t):
    result = check_call(quat.slerp, q0, q1, t)
    if result is not None:
        assert _unit_norms(result)


@given(axis=vector_like, angle=scalars_like)
def test_fuzz_from_axis_angle(axis, angle):
    result = check_call(quat.from_axis_angle, axis, angle)
    if result is not None:
        assert _unit_norms(result)


rotations = st.builds(
    lambda q: quat.to_matrix(q / np.linalg.norm(q)),
    float_array((4,), st.floats(0.1, 1.0)),
)


@given(
    matrix=st.one_of(
        rotations, hostile(float_array((3, 3))), hostile(float_array((2, 3, 3))), quaternion_like
    )
)
def test_fuzz_from_matrix(matrix):
    result = check_call(quat.from_matrix, matrix)
    if result is not None:
        assert _unit_norms(result)


@given(q=quaternion_like)
def test_fuzz_to_scipy(q):
    rotation = check_call(quat.to_scipy, q)
    if rotation is not None:
        assert _unit_norms(rotation.as_quat())


@given(
    rotation=st.one_of(
        junk, st.builds(lambda q: Rotation.from_quat(q), float_array((4,), st.floats(0.1, 1.0)))
    )
)
def test_fuzz_from_scipy(rotation):
    result = check_call(quat.from_scipy, rotation)
    if result is not None:
        assert _unit_norms(result)


shapes_like = st.one_of(
    st.lists(st.integers(-2, 3), max_size=3).map(tuple),
    junk,
    st.sampled_from((3, (2.5,), (np.int64(2),), ("2",))),
)


@given(shape=shapes_like)
def test_fuzz_identity(shape):
    result = check_call(quat.identity, shape)
    if result is not None:
        assert result.shape == (*shape, 4)


# -- explicit hostile examples that the contract must survive (not bugs: regressions) ----------


@pytest.mark.parametrize(
    "points",
    [
        [[1.0, 2.0]] * 4,  # all points equal
        [[0.0], [0.0], [1.0], [1.0], [2.0]],  # repeated points
        [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]],  # collinear
        np.arange(12.0).reshape(6, 2)[::2],  # strided
        np.arange(12.0).reshape(2, 6).T,  # transposed
        np.array([[0.0, 1.0], [-0.0, 2.0]]),  # negative zero
        [[0.0], [SUBNORMAL]],
        [[True], [False]],
        np.array([[1.0], [2.0]], dtype=np.float32),
    ],
)
@pytest.mark.parametrize("closed", [False, True])
def test_hostile_points_through_every_layer(points, closed):
    spline = check_call(catmull_rom, points, closed=closed)
    assert spline is not None
    table = check_call(ArcLengthTable, spline)
    if table is None:  # refused by a proper ValueError (a subnormal curve, say)
        return
    check_call(table.sample_by_distance, [-1.0, 0.0, 1e300, -1e300, table.length], nu=1)
    check_call(table.evenly_spaced, n=5)


@pytest.mark.parametrize("scale", [1e-12, 1e-3, 1.0, 1e12, 1e100, 1e150])
def test_length_scales_with_the_curve(scale):
    """Scaled points give the scaled length, or a ValueError, never a wrong length."""
    points = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 1.0], [3.0, 1.0, 1.0]])
    reference = ArcLengthTable(catmull_rom(points), tolerance=1e-12).length
    table = check_call(ArcLengthTable, catmull_rom(points * scale), tolerance=1e-12)
    assert table is None or math.isclose(table.length, reference * scale, rel_tol=1e-10)


@pytest.mark.parametrize("mode", ["rotation_minimizing", "frenet", "up_vector"])
@pytest.mark.parametrize(
    "points",
    [
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0]],  # tangent parallel to up throughout
        [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 5.0, 1.0]],  # zero segment
    ],
)
def test_frames_on_degenerate_paths(mode, points):
    frames = check_call(FrameTable, ArcLengthTable(catmull_rom(points)), mode=mode)
    assert frames is not None
    d = np.linspace(-1.0, 15.0, 17)
    _check_frames(*check_call(frames.frames_by_distance, d))


@pytest.mark.parametrize("mode", ["rotation_minimizing", "frenet", "up_vector"])
def test_frames_on_a_two_point_loop(mode):
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]], closed=True))
    frames = check_call(FrameTable, table, mode=mode)
    assert frames is not None
    _check_frames(*check_call(frames.frames_by_distance, np.linspace(-3.0, 3.0, 13)))


# -- bugs found by this suite: one test each, with the smallest input that shows it ------------
# (a test whose bug has since been fixed stays as a regression test)


@pytest.mark.parametrize("t", [1e300, -1e200, [0.5, 1e103]])
def test_basis_accepts_any_real_t(t):
    """hermite_basis documents 'any real value is accepted'; t**3 overflows to a warning."""
    check_call(hermite_basis, t)


@pytest.mark.parametrize("u", [1e103, -1e200])
def test_extrapolated_spline_stays_finite(u):
    """out_of_range="extrapolate" with a huge u returns +-inf silently instead of a ValueError."""
    spline = HermiteSpline([[0.0], [1.0]], [[0.0], [0.0]], out_of_range="extrapolate")
    check_call(spline, u)


def test_from_bezier_with_huge_handles():
    """3 * (handle - P0) overflows: a RuntimeWarning instead of a ValueError naming the input."""
    check_call(HermiteSpline.from_bezier, [[[0.0], [1e308], [-1e308], [0.0]]])


def test_from_bezier_overflow_names_its_own_argument():
    """Overflowing coefficients: the message blames `points` and `tangents`, which from_bezier
    does not have, instead of `control_points`."""
    check_call(HermiteSpline.from_bezier, [[[1e308], [1e308], [-1e308], [-1e308]]])


def test_from_bezier_with_zero_dimensions():
    """Shape (1, 4, 0): numpy's 'zero-size array to reduction' ValueError names no argument."""
    check_call(HermiteSpline.from_bezier, np.zeros((1, 4, 0)))


LINE = ([[0.0], [1.0]], [[0.0], [0.0]])


@pytest.mark.parametrize(
    ("fn", "args", "flag"),
    [
        (HermiteSpline, LINE, "closed"),
        (HermiteSpline, LINE, "out_of_range"),
        (HermiteSpline(*LINE), (0.5,), "out_of_range"),
        (HermiteSpline.from_bezier, ([[[0.0], [1.0], [2.0], [3.0]]],), "closed"),
        (catmull_rom, LINE[:1], "closed"),
        (kochanek_bartels, LINE[:1], "closed"),
    ],
    ids=[
        "spline-closed",
        "spline-out_of_range",
        "call-out_of_range",
        "from_bezier",
        "catmull_rom",
        "kochanek_bartels",
    ],
)
def test_array_flags_are_rejected_by_name(fn, args, flag):
    """closed/out_of_range given an array: numpy's 'truth value ... ambiguous' names no argument."""
    check_call(fn, *args, **{flag: np.array([True, False])})


@pytest.mark.parametrize("spacing", [SUBNORMAL, 1e-320])
def test_evenly_spaced_with_a_subnormal_spacing(spacing):
    """length / spacing is inf: math.floor raises OverflowError instead of a ValueError."""
    table = ArcLengthTable(catmull_rom([[0.0], [1.0]]))
    check_call(table.evenly_spaced, spacing=spacing)


@pytest.mark.parametrize("spacing", [[0.5], [0.5, 1.0], []])
def test_evenly_spaced_with_an_array_spacing(spacing):
    """float() of a non-scalar array: numpy's TypeError names no argument."""
    table = ArcLengthTable(catmull_rom([[0.0], [1.0]]))
    check_call(table.evenly_spaced, spacing=spacing)


def test_evenly_spaced_with_a_huge_count():
    """n = 10**15 raises MemoryError (spacing is capped at 1e8 points; n is not)."""
    table = ArcLengthTable(catmull_rom([[0.0], [1.0]]))
    check_call(table.evenly_spaced, n=10**15)


@pytest.mark.parametrize(
    "options",
    [{"samples_per_segment": [4]}, {"tolerance": np.array(1e-6)}, {"out_of_range": ["clamp"]}],
)
def test_sample_by_distance_with_unhashable_options(options):
    """The memo key is hashed before validation: 'unhashable type' names no argument."""
    check_call(sample_by_distance, catmull_rom([[0.0], [1.0]]), 0.5, **options)


def test_scalar_distance_given_as_a_huge_int():
    """The scalar fast path calls float(d): OverflowError for a Python int beyond float range."""
    table = ArcLengthTable(catmull_rom([[0.0], [1.0]]))
    check_call(table.sample_by_distance, 10**400)


def test_orientation_shortcut_with_a_scalar_roll_angle():
    """roll=([0.0], 0.5), a single key, was once a constant bank; roll keys now need two (a
    constant bank is ([0, length], [a, a])). Both the table and the shortcut, whose cache key
    runs np.asarray on the ragged pair, must refuse it naming `roll`, not with numpy's
    'inhomogeneous shape' error."""
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [2.0, 0.0, 1.0]]))
    assert check_call(FrameTable, table, roll=([0.0], 0.5)) is None
    assert check_call(orientation_by_distance, table, 1.0, roll=([0.0], 0.5)) is None
    for call in (FrameTable, lambda t, **o: orientation_by_distance(t, 1.0, **o)):
        with pytest.raises(ValueError, match="`roll`"):
            call(table, roll=([0.0], 0.5))


def test_frames_at_the_end_of_a_curve_ending_in_a_repeated_point():
    """At d = length the parameter lands in the final zero-length segment: the tangent (and the
    binormal) come back as zero vectors, not an orthonormal frame."""
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    frames = check_call(FrameTable, table)
    _check_frames(*check_call(frames.frames_by_distance, [0.5, table.length]))


def test_frames_at_the_end_of_a_loop_back_segment():
    """Two frame nodes at the same distance: 0/0 in the step fraction (RuntimeWarning; NaN
    normals when warnings are ignored)."""
    spline = HermiteSpline([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [1e-9, 0.0, 0.0]])
    table = ArcLengthTable(spline)
    frames = check_call(FrameTable, table)
    check_call(frames.frames_by_distance, table.length)


@pytest.mark.parametrize(
    "spline",
    [
        HermiteSpline([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]),
        catmull_rom([[0.0, 0.0, 0.0], [0.002, 0.001, 0.0]], closed=True),
    ],
    ids=["out-and-back", "two-point-loop"],
)
def test_frenet_frames_of_a_straight_out_and_back_path(spline):
    """A straight path that reverses: propagate_normals divides by a zero normal's norm."""
    check_call(FrameTable, ArcLengthTable(spline), mode="frenet")


@pytest.mark.parametrize(
    "points",
    [
        [[0.0, 0.0], [1.0, 1.0]],  # 2D: 'frames need a 3D spline'
        [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],  # zero length: 'frames need a curve of positive length'
    ],
)
def test_frame_table_rejections_name_the_table(points):
    check_call(FrameTable, ArcLengthTable(catmull_rom(points)))


@pytest.mark.parametrize(
    "options",
    [{"max_turn": [0.1]}, {"max_turn": [0.1, 0.2]}, {"curvature_threshold": [0.1, 0.2]}],
)
def test_frame_table_with_array_scalars(options):
    """float() of a non-scalar array: numpy's TypeError names no argument."""
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]))
    check_call(FrameTable, table, **options)


HUGE_VECTORS = ([0.0, 0.0, 1e300], [MAX, MAX, MAX])  # a norm of 1e300 / one beyond float64


@pytest.mark.parametrize("name", ["up", "forward_axis", "up_axis"])
@pytest.mark.parametrize("vector", HUGE_VECTORS, ids=["1e300", "max"])
def test_frame_table_with_huge_vectors(name, vector):
    """A direction is normalised by its norm, which overflows (RuntimeWarning) for [MAX] * 3."""
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]))
    if name != "up":  # keep the body axes perpendicular
        vector, other = (
            (vector, [1.0, 0.0, 0.0]) if vector[0] == 0.0 else (vector, [1.0, -1.0, 0.0])
        )
        partner = "up_axis" if name == "forward_axis" else "forward_axis"
        check_call(FrameTable, table, **{name: vector, partner: other})
    else:
        check_call(FrameTable, table, up=vector)


@pytest.mark.parametrize("fn", [quat.normalize, quat.inverse, quat.to_axis_angle])
@pytest.mark.parametrize(
    "q", [[1e160, 0.0, 0.0, 0.0], [1e300, 0.0, 0.0, 0.0], [MAX] * 4], ids=["1e160", "1e300", "max"]
)
def test_quaternion_norms_of_huge_quaternions(fn, q):
    """|q| of [MAX] * 4 overflows in the scaled norm; inverse's |q| ** 2 overflows above 1.3e154
    (RuntimeWarnings, where the results are representable or a named ValueError is due)."""
    check_call(fn, q)


@pytest.mark.parametrize(
    "q", [[SUBNORMAL] * 4, [1e-170, 0.0, 0.0, 0.0]], ids=["subnormal", "1e-170"]
)
def test_inverse_of_a_tiny_quaternion(q):
    """|q| ** 2 underflows to 0: a divide-by-zero RuntimeWarning, not a value or ValueError."""
    check_call(quat.inverse, q)


@pytest.mark.parametrize("q1", [[0.0, 1e300, 0.0, 0.0], [MAX] * 4], ids=["1e300", "max"])
def test_slerp_of_huge_quaternions(q1):
    check_call(quat.slerp, [1e300, 0.0, 0.0, 0.0], q1, 0.5)


@pytest.mark.parametrize(
    "q", [[1.0, 1e-162, 1e-162, 0.0], [1.0, SUBNORMAL, SUBNORMAL, SUBNORMAL]], ids=["1e-162", "sub"]
)
def test_to_axis_angle_of_a_tiny_rotation(q):
    """The sine |(x, y, z)| loses its digits to underflow: the 'unit' axis has norm 0.87 to 2."""
    result = check_call(quat.to_axis_angle, q)
    assert result is None or _unit_norms(result[0]), result


def test_slerp_far_beyond_nearly_equal_rotations():
    """The sine 1e-162 underflows to 0, so the small-angle limit t * axis is used with
    t = 1e300: the result [1, -1e138, 0, 0] is no unit quaternion."""
    result = check_call(quat.slerp, [1.0, 1e-162, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], 1e300)
    assert result is None or _unit_norms(result), result


@pytest.mark.parametrize("axis", HUGE_VECTORS, ids=["1e300", "max"])
def test_from_axis_angle_with_a_huge_axis(axis):
    check_call(quat.from_axis_angle, axis, 1.0)


@pytest.mark.parametrize(
    ("fn", "args"),
    [
        (quat.multiply, ([1e160, 0.0, 0.0, 0.0], [1e160, 0.0, 0.0, 0.0])),
        (quat.rotate, ([1e200, 1e200, 0.0, 0.0], [1.0, 2.0, 3.0])),
        (quat.to_matrix, ([1e200, 1e200, 0.0, 0.0],)),
    ],
    ids=["multiply", "rotate", "to_matrix"],
)
def test_quaternion_arithmetic_overflow(fn, args):
    """Products of large components overflow to a RuntimeWarning instead of a ValueError."""
    check_call(fn, *args)


@pytest.mark.parametrize("q", [[1e300, 0.0, 0.0, 0.0], [MAX] * 4], ids=["1e300", "max"])
def test_to_scipy_of_a_huge_quaternion(q):
    """A zero 'rotation' must not come back silently (scipy's own norm overflows)."""
    rotation = check_call(quat.to_scipy, q)
    assert rotation is None or _unit_norms(rotation.as_quat()), rotation.as_quat()


def test_to_scipy_of_a_zero_quaternion():
    """scipy's 'Found zero norm quaternions in `quat`' names scipy's argument, not `q`."""
    check_call(quat.to_scipy, [0.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("shape", [(-1,), None, 3, (2.5,), ("2",)])
def test_identity_validates_its_shape(shape):
    check_call(quat.identity, shape)


@pytest.mark.parametrize(
    ("fn", "args"),
    [
        (quat.multiply, (np.ones((2, 4)), np.ones((3, 4)))),
        (quat.rotate, (np.ones((2, 4)), np.ones((3, 3)))),
        (quat.slerp, (np.ones((2, 4)), np.ones((3, 4)), 0.5)),
        (quat.from_axis_angle, (np.ones((2, 3)), np.ones(3))),
    ],
    ids=["multiply", "rotate", "slerp", "from_axis_angle"],
)
def test_quaternion_broadcast_mismatch_names_arguments(fn, args):
    """Leading shapes that do not broadcast: numpy's message names no argument."""
    check_call(fn, *args)


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-163])
def test_length_of_a_tiny_curve(scale):
    """Squared speeds underflow to 0: a curve of extent ~scale gets length 0.0."""
    points = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 1.0]])
    reference = ArcLengthTable(catmull_rom(points), tolerance=1e-12).length
    table = check_call(ArcLengthTable, catmull_rom(points * scale), tolerance=1e-12)
    assert table is None or math.isclose(table.length, reference * scale, rel_tol=1e-10), (
        f"length {table.length!r}, expected {reference * scale!r}"
    )


HANG_LIMIT = 3.0  # seconds for one 1-segment certified build (normally ~1 ms)


def test_table_build_of_a_tiny_curve_terminates():
    """A smoothstep of extent 1e-158 (speeds ~1e-158, squares subnormal) runs for minutes.

    Runs in a subprocess so a hang costs HANG_LIMIT seconds, not the suite; the child prints a
    line once imported, so start-up time does not count.
    """
    code = textwrap.dedent(
        """
        from hermite import ArcLengthTable, HermiteSpline
        ArcLengthTable(HermiteSpline([[0.0], [1.0]], [[0.0], [0.0]]))
        print("ready", flush=True)
        try:
            table = ArcLengthTable(HermiteSpline([[0.0], [1e-158]], [[0.0], [0.0]]))
        except ValueError as error:
            print("refused", error, flush=True)
        else:
            print("length", repr(table.length), flush=True)
        """
    )
    with subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tempfile.gettempdir(),  # an existing directory, whatever the parent's cwd
    ) as child:
        assert child.stdout is not None
        assert child.stderr is not None
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        try:
            child.wait(timeout=HANG_LIMIT)
        except subprocess.TimeoutExpired:
            child.kill()  # the child this test started, before the context manager waits on it
            child.wait()
            hung = True
        else:
            hung = False
        assert not hung, (
            "ArcLengthTable(HermiteSpline([[0.0], [1e-158]], [[0.0], [0.0]])) did not finish "
            f"in {HANG_LIMIT} s"
        )
        assert child.returncode == 0, child.stderr.read()
        outcome, _, detail = child.stdout.read().strip().partition(" ")
    if outcome == "refused":  # a ValueError naming the argument is within the contract
        assert "`spline`" in detail, detail
    else:  # a finite length within the default relative tolerance (1e-10, with 10x slack)
        assert outcome == "length", (outcome, detail)
        assert math.isclose(float(detail), 1e-158, rel_tol=1e-9), detail
