"""Every documented error, raised through the public API with the message it promises.

Each row of ``CASES`` makes one public call with one bad input and gives the exception type and
a regex of the message (naming the argument in backticks). Row ids start with the stem of the
module that raises (``validation-`` for ``_validation.py``). ``test_every_raise_site_is_covered``
parses ``src/hermite`` for every ``raise ValueError/TypeError(...)``, runs all the rows and checks
that each site (except the ``UNREACHABLE`` ones) was raised from, with its own wording.
"""

from __future__ import annotations

import ast
import functools
import io
import re
import traceback
from collections import Counter
from pathlib import Path
from typing import NamedTuple
from unittest import mock

import numpy as np
import pytest

import hermite
from hermite import (
    ArcLengthTable,
    DistanceProfile,
    Follower,
    FrameTable,
    HermiteSpline,
    car,
    catmull_rom,
    closest_parameter,
    hermite_basis,
    hermite_matrix,
    kochanek_bartels,
    sample_by_distance,
)
from hermite import distributed as sharded
from hermite import quaternion as quat
from hermite.accuracy import error_table, fewest_samples, load_curve
from hermite.basis import derivative_coefficients  # public in hermite.basis, not re-exported
from hermite.car import CarRide
from hermite.demo import Explainer
from hermite.edit import EditablePath
from hermite.svg import from_svg_path, read_svg

SOURCE = Path(hermite.__file__).resolve().parent

TWO = [[0.0], [1.0]]  # two 1-D points
THREE = [[0.0], [1.0], [2.0]]
RING = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]


# Valid objects the rows call methods on, built once (they are immutable).
@functools.cache
def batch_table() -> hermite.BatchTable:
    """Two 1-D paths, of lengths 1 and 2 (chord tables: exactly)."""
    return hermite.BatchTable(hermite.SplineBatch([TWO, [[0.0], [2.0]]]), samples_per_segment=1)


@functools.cache
def line2d() -> HermiteSpline:
    return catmull_rom([[0.0, 0.0], [1.0, 0.0]])


@functools.cache
def table2d() -> ArcLengthTable:
    return ArcLengthTable(line2d())


@functools.cache
def table3d() -> ArcLengthTable:
    return ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]))


@functools.cache
def loop3d() -> ArcLengthTable:
    return ArcLengthTable(catmull_rom(RING, closed=True))


def without_ffmpeg(call):
    """Run ``call`` as on a machine where matplotlib finds no ffmpeg."""
    from matplotlib.animation import FFMpegWriter

    with mock.patch.object(FFMpegWriter, "isAvailable", return_value=False):
        return call()


@functools.cache
def _points_files() -> Path:
    import atexit
    import shutil
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="hermite-test-errors-"))
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    return folder


def points_file(name: str, contents: bytes) -> Path:
    """A file ``name`` holding ``contents``, for hermite.accuracy.load_curve."""
    path = _points_files() / name
    path.write_bytes(contents)
    return path


def esc(text: str) -> str:
    return re.escape(text)


def hide_layer(label):
    """Hide the layer ``label`` of a default explainer's figure, then close the figure."""
    import matplotlib.pyplot as plt

    explainer = Explainer()
    try:
        explainer.set_visible(label, False)
    finally:
        plt.close(explainer.figure)


def late_follower() -> Follower:
    """A follower whose clock is near the largest float."""
    follower = Follower(table2d())
    follower.time = 1.7e308
    return follower


def export_gltf(*args, **options):
    """``hermite.gltf.export_gltf`` to a file no row reaches (the arguments are checked first)."""
    from hermite.gltf import export_gltf as export

    target = args[1] if len(args) > 1 else Path("never-written.glb")
    return export(args[0] if args else table3d(), target, *args[2:], **options)


THREE = [[0.0], [1.0], [3.0]]


def _ppoly(c, x=(0.0, 1.0, 2.0)):
    from scipy.interpolate import PPoly

    return PPoly(np.asarray(c, dtype=float), np.asarray(x), extrapolate=False)


def keyed():
    """A 1-D spline through 0, 1, 3 keyed at x = 0, 0.5, 2."""
    return HermiteSpline(THREE, [[2.0], [2.0], [1.0]], knots=[0.0, 0.5, 2.0])


def batch_tangents(paths, alpha, end="extrapolate", end_tangents=None):
    """``_batch_tangents.batch_coefficients`` on open 1-D ``paths`` (hermite.batch calls it)."""
    from hermite._batch_tangents import batch_coefficients

    offsets = np.cumsum([0] + [len(path) for path in paths])
    points = np.array([point for path in paths for point in path], dtype=np.float64)
    return batch_coefficients(points, offsets, alpha, 0.0, False, end, end_tangents)


# Messages print values as Python numbers (``5.0``, never ``np.float64(5.0)``); some patterns
# stop before a value that depends on the test curve's length.
CASES = [
    # -- _validation.py: as_float_array ---------------------------------------------------------
    pytest.param(
        lambda: catmull_rom([[0.0, 0.0], [1.0]]),
        ValueError,
        esc("`points` must be a rectangular numeric array: "),
        id="validation-ragged-points",
    ),
    pytest.param(
        lambda: HermiteSpline(np.ma.masked_array(TWO, mask=[[0], [1]]), TWO),
        TypeError,
        esc("`points` is a masked array, whose mask hermite would silently drop: fill it ")
        + esc("(`.filled(value)`) or keep the unmasked entries (`.compressed()`) first"),
        id="validation-masked-array",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0, 0.0], [5e-324, 0.0], [1.0, 0.0]], alpha=1.0),
        ValueError,
        esc("`points` are too close together for alpha=1.0: a chord of 5e-324 beside one of ")
        + esc("1.0 gives knot spacings whose ratio overflows float64; merge the near-duplicate ")
        + esc("points or use a smaller alpha"),
        id="tangents-subnormal-knot-spacing",
    ),
    pytest.param(
        lambda: quat.rotate(quat.identity(), [[1.0, 0.0, 0.0], [1.0]]),
        ValueError,
        esc("`v` must be a rectangular numeric array: "),
        id="validation-ragged-quaternion-vectors",
    ),
    pytest.param(
        lambda: HermiteSpline(TWO, [["a"], ["b"]]),
        TypeError,
        esc("`tangents` must hold real numbers, got shape (2, 1) and dtype <U1"),
        id="validation-string-tangents",
    ),
    pytest.param(
        lambda: quat.normalize([1j, 0.0, 0.0, 0.0]),
        TypeError,
        esc("`q` must hold real numbers, got shape (4,) and dtype complex128"),
        id="validation-complex-quaternion",
    ),
    pytest.param(
        lambda: table2d().param_at(None),
        TypeError,
        esc("`d` must hold real numbers, got shape () and dtype object"),
        id="validation-none-distance",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), up="abc"),
        TypeError,
        esc("`up` must hold real numbers, got shape () and dtype <U3"),
        id="validation-string-up",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0, 0.0], [1.0, np.nan]]),
        ValueError,
        esc("`points` must be finite, got nan at index (1, 1)"),
        id="validation-nan-point",
    ),
    pytest.param(
        lambda: hermite_basis(np.inf),
        ValueError,
        esc("`t` must be finite, got inf at index ()"),
        id="validation-infinite-scalar-t",
    ),
    pytest.param(
        lambda: line2d()([0.5, -np.inf]),
        ValueError,
        esc("`u` must be finite, got -inf at index (1,)"),
        id="validation-infinite-u",
    ),
    pytest.param(
        lambda: kochanek_bartels(TWO, continuity=[0.0, np.nan]),
        ValueError,
        esc("`continuity` must be finite, got nan at index (1,)"),
        id="validation-nan-continuity",
    ),
    # -- _validation.py: as_points --------------------------------------------------------------
    pytest.param(
        lambda: catmull_rom([0.0, 1.0, 2.0]),
        ValueError,
        esc(
            "`points` must have shape (n, dim), got shape (3,) "
            "(for 1-D data pass `values[:, None]`)"
        ),
        id="validation-1d-points-with-hint",
    ),
    pytest.param(
        lambda: HermiteSpline(np.zeros((2, 2, 2)), np.zeros((2, 2))),
        ValueError,
        esc("`points` must have shape (n, dim), got shape (2, 2, 2)") + "$",
        id="validation-3d-points-without-hint",
    ),
    pytest.param(
        lambda: kochanek_bartels(np.zeros((3, 0))),
        ValueError,
        esc("`points` must have at least one coordinate, got shape (3, 0)"),
        id="validation-points-without-coordinates",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0, 0.0]]),
        ValueError,
        esc("`points` must hold at least 2 points, got 1 (shape (1, 2))"),
        id="validation-single-point",
    ),
    # -- _validation.py: check_flag -------------------------------------------------------------
    pytest.param(
        lambda: catmull_rom(TWO, closed=1),
        TypeError,
        esc("`closed` must be True or False, got 1"),
        id="validation-integer-closed",
    ),
    pytest.param(
        lambda: HermiteSpline(TWO, TWO, out_of_range="yes"),
        ValueError,
        esc("`out_of_range` must be one of 'error', 'clamp', 'extrapolate', got 'yes'"),
        id="validation-unknown-spline-out-of-range",
    ),
    pytest.param(
        lambda: line2d()(0.5, out_of_range=0),
        ValueError,
        esc("`out_of_range` must be one of 'error', 'clamp', 'extrapolate', got 0"),
        id="validation-integer-spline-out-of-range-override",
    ),
    # -- _validation.py: as_real ----------------------------------------------------------------
    pytest.param(
        lambda: catmull_rom(TWO, tension="0.5"),
        TypeError,
        esc("`tension` must be a real number, got '0.5'"),
        id="validation-string-tension",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(spacing=True),
        TypeError,
        esc("`spacing` must be a real number, got True"),
        id="validation-boolean-spacing",
    ),
    pytest.param(
        lambda: catmull_rom(TWO, tension=np.array([0.0, 0.5])),
        TypeError,
        esc("`tension` must be a real number, got array([0. , 0.5])"),
        id="validation-array-tension",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), curvature_threshold=np.array(1j)),
        TypeError,
        esc("`curvature_threshold` must be a real number, got array(0.+1.j)"),
        id="validation-complex-curvature-threshold",
    ),
    pytest.param(
        lambda: catmull_rom(TWO, tension=np.nan),
        ValueError,
        esc("`tension` must be finite, got nan") + "$",
        id="validation-nan-tension",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), max_turn=np.inf),
        ValueError,
        esc("`max_turn` must be finite, got inf") + "$",
        id="validation-infinite-max-turn",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), tolerance="1e-10"),
        TypeError,
        esc("`tolerance` must be a real number, got '1e-10'"),
        id="validation-string-frame-tolerance",
    ),
    # -- _validation.py: unit_rows --------------------------------------------------------------
    pytest.param(
        lambda: quat.normalize([0.0, 0.0, 0.0, 0.0]),
        ValueError,
        esc("`q` must be nonzero") + "$",
        id="validation-normalize-zero-quaternion",
    ),
    pytest.param(
        lambda: quat.from_axis_angle([0.0, 0.0, 0.0], 1.0),
        ValueError,
        esc("`axis` must be nonzero") + "$",
        id="validation-zero-axis",
    ),
    pytest.param(
        lambda: quat.slerp(quat.identity(), [0.0, 0.0, 0.0, 0.0], 0.5),
        ValueError,
        esc("`q1` must be nonzero") + "$",
        id="validation-slerp-zero-end",
    ),
    # -- _validation.py: check_derivative_order -------------------------------------------------
    pytest.param(
        lambda: line2d()(0.5, nu=1.5),
        TypeError,
        esc("`nu` must be an integer, got 1.5 of type float"),
        id="validation-float-nu",
    ),
    pytest.param(
        lambda: hermite_basis(0.5, nu=True),
        TypeError,
        esc("`nu` must be an integer, got True of type bool"),
        id="validation-boolean-nu",
    ),
    pytest.param(
        lambda: table2d().sample_by_distance([0.5], nu="1"),
        TypeError,
        esc("`nu` must be an integer, got '1' of type str"),
        id="validation-string-nu-by-distance",
    ),
    pytest.param(
        lambda: line2d()(0.5, nu=4),
        ValueError,
        esc("`nu` must be between 0 and 3, got 4"),
        id="validation-spline-nu-too-high",
    ),
    pytest.param(
        lambda: hermite_matrix(nu=-1),
        ValueError,
        esc("`nu` must be between 0 and 3, got -1"),
        id="validation-matrix-nu-negative",
    ),
    pytest.param(
        lambda: table2d().sample_by_distance(0.5, nu=3),
        ValueError,
        esc("`nu` must be between 0 and 2, got 3"),
        id="validation-distance-nu-too-high",
    ),
    # -- _validation.py: check_unit_interval ----------------------------------------------------
    pytest.param(
        lambda: catmull_rom(TWO, alpha="0.5"),
        TypeError,
        esc("`alpha` must be a real number, got '0.5'"),
        id="validation-string-alpha",
    ),
    pytest.param(
        lambda: catmull_rom(TWO, alpha=2),
        ValueError,
        esc("`alpha` must lie in [0, 1], got 2.0"),
        id="validation-alpha-above-one",
    ),
    pytest.param(
        lambda: catmull_rom(TWO, alpha=float("nan")),
        ValueError,
        esc("`alpha` must lie in [0, 1], got nan"),
        id="validation-nan-alpha",
    ),
    # -- _validation.py: check_choice -----------------------------------------------------------
    pytest.param(
        lambda: catmull_rom(TWO, end="periodic"),
        ValueError,
        esc("`end` must be one of 'extrapolate', 'natural', 'clamped', got 'periodic'"),
        id="validation-unknown-end",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), out_of_range="wrap"),
        ValueError,
        esc("`out_of_range` must be one of 'clamp', 'error', got 'wrap'"),
        id="validation-unknown-out-of-range",
    ),
    pytest.param(
        lambda: table2d().param_at(0.5, out_of_range="raise"),
        ValueError,
        esc("`out_of_range` must be one of 'clamp', 'error', got 'raise'"),
        id="validation-unknown-out-of-range-override",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), mode="frenet_serret"),
        ValueError,
        esc(
            "`mode` must be one of 'rotation_minimizing', 'frenet', 'up_vector', "
            "got 'frenet_serret'"
        ),
        id="validation-unknown-frame-mode",
    ),
    # -- arclength.py ---------------------------------------------------------------------------
    pytest.param(
        lambda: ArcLengthTable([[0.0, 0.0], [1.0, 0.0]]),
        TypeError,
        esc("`spline` must be a HermiteSpline, got list (build one with hermite.catmull_rom"),
        id="arclength-table-of-non-spline",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), samples_per_segment=4, tolerance=1e-8),
        ValueError,
        esc(
            "give `samples_per_segment` (chord table) or `tolerance` (certified table), "
            "not both: got 4 and 1e-08"
        ),
        id="arclength-both-table-kinds",
    ),
    pytest.param(
        lambda: ArcLengthTable(HermiteSpline([[0.0], [1e-200]], [[1e-200], [1e-200]])),
        ValueError,
        esc(
            "`spline` is out of range for float64 arc lengths: its derivative coefficients "
            "reach 1e-200, outside [1e-150, 1e150]; rescale the curve"
        ),
        id="arclength_build-tiny-spline",
    ),
    pytest.param(
        lambda: ArcLengthTable(HermiteSpline(TWO, [[1e151], [0.0]])),
        ValueError,
        esc(
            "`spline` is out of range for float64 arc lengths: "
            "its derivative coefficients reach 2e+151"
        ),
        id="arclength_build-huge-spline",
    ),
    pytest.param(
        lambda: table2d().sample_by_distance(np.array([0.5, np.nan])),
        ValueError,
        esc("`d` must be finite, got nan at index (1,)"),
        id="arclength_queries-nan-distance-array",
    ),
    pytest.param(
        lambda: table2d().sample_by_distance(float("nan")),
        ValueError,
        esc("`d` must be finite, got "),
        id="arclength_queries-nan-distance-scalar-open",
    ),
    pytest.param(
        lambda: loop3d().sample_by_distance(float("inf")),
        ValueError,
        esc("`d` must be finite, got inf"),
        id="arclength_queries-infinite-distance-scalar-closed",
    ),
    pytest.param(
        lambda: table2d().param_at(np.array([np.inf])),
        ValueError,
        esc("`d` must be finite, got "),
        id="arclength_queries-infinite-distance-param-at",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), out_of_range="error").sample_by_distance([0.5, 5.0]),
        ValueError,
        r"`d` must lie in \[0, [0-9.]+\] on this open curve with out_of_range='error', "
        r"got 5\.0 at index \(1,\)$",
        id="arclength_queries-distance-beyond-end",
    ),
    pytest.param(
        lambda: table2d().param_at(-1.0, out_of_range="error"),
        ValueError,
        r"`d` must lie in \[0, [0-9.]+\] on this open curve with out_of_range='error', got ",
        id="arclength_queries-distance-before-start-override",
    ),
    pytest.param(
        lambda: table2d().sample_by_distance(10**400),
        ValueError,
        esc("`d` must be finite, got an integer of 401 digits"),
        id="arclength_queries-integer-distance-beyond-float64",
    ),
    pytest.param(
        lambda: table2d().distance_at([0.5, -0.5], out_of_range="error"),
        ValueError,
        esc(
            "`u` must lie in [0, 1] for this open spline with out_of_range='error' "
            "(pass out_of_range='clamp' or 'extrapolate' to accept it), got -0.5"
        ),
        id="knots-distance-at-parameter-outside",
    ),
    pytest.param(
        lambda: ArcLengthTable(keyed()).distance_at([2.5], out_of_range="error"),
        ValueError,
        esc("`u` must lie in [0.0, 2.0] (the knots) for this open spline with out_of_range="),
        id="knots-distance-at-beyond-the-knots",
    ),
    pytest.param(
        lambda: keyed()(-0.5),
        ValueError,
        esc("`u` must lie in [0.0, 2.0] (the knots) for this open spline with out_of_range="),
        id="knots-spline-call-beyond-the-knots",
    ),
    pytest.param(
        lambda: HermiteSpline(THREE, THREE, knots=[0.0, 1.0]),
        ValueError,
        esc("`knots` must have shape (3,) for 3 points, got shape (2,)"),
        id="knots-wrong-count",
    ),
    pytest.param(
        lambda: EditablePath([[0.0], [1.0], [3.0]]).insert(1, [0.5], knot=0.5),
        ValueError,
        esc("`knot` is the new point's knot on a path keyed by explicit knots, and only there"),
        id="edit-knot-without-explicit-knots",
    ),
    pytest.param(
        lambda: EditablePath([[0.0], [1.0], [3.0]], knots=[0.0, 1.0, 2.0]).insert(1, [0.5], 5.0),
        ValueError,
        esc("`point` makes a path hermite cannot key: `knots` must be strictly increasing"),
        id="edit-knot-out-of-order",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0], [1.0], [1.0]], knots="chordal"),
        ValueError,
        esc("`points` 1 and 2 coincide: knots spaced 'chordal' need distinct neighbouring points"),
        id="knots-spaced-coincident-points",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0], [1.0]], alpha=1.0, knots=[0.0, 1.0]),
        ValueError,
        esc("`alpha` spaces knots: give `knots` or `alpha`, got alpha=1.0"),
        id="tangents-knots-and-alpha",
    ),
    pytest.param(
        lambda: closest_parameter(
            HermiteSpline(THREE, THREE, knots=[0.0, 1.0, 2.0, 3.0], closed=True),
            [[0.5]],
            ranges=[0.0, 3.5],
        ),
        ValueError,
        esc("`ranges` must span at most one lap (3.0) of this closed spline"),
        id="closest-knotted-ranges-over-a-lap",
    ),
    pytest.param(
        lambda: HermiteSpline.from_scipy(np.poly1d([1.0, 2.0])),
        TypeError,
        esc("`interpolant` must be a scipy.interpolate PPoly or BPoly (CubicHermiteSpline, "),
        id="bezier-from-scipy-not-a-piecewise-polynomial",
    ),
    pytest.param(
        lambda: HermiteSpline.from_scipy(_ppoly(np.ones((5, 2)))),
        ValueError,
        esc("`interpolant` has degree 4: hermite takes cubics (degree 3 or less)"),
        id="bezier-from-scipy-degree",
    ),
    pytest.param(
        lambda: HermiteSpline.from_scipy(_ppoly(np.ones((4, 2, 2, 2)))),
        ValueError,
        esc("`interpolant` must be scalar or vector valued along axis 0, got values of shape "),
        id="bezier-from-scipy-matrix-valued",
    ),
    pytest.param(
        lambda: HermiteSpline.from_scipy(_ppoly(np.ones((4, 2)), [2.0, 1.0, 0.0])),
        ValueError,
        esc("`interpolant` must have increasing breakpoints"),
        id="bezier-from-scipy-decreasing-breakpoints",
    ),
    pytest.param(
        lambda: HermiteSpline.from_scipy(_ppoly(np.array([[0.0, 0.0]] * 3 + [[0.0, 1.0]]))),
        ValueError,
        esc("`interpolant` must be continuous: its pieces meet 1 apart"),
        id="bezier-from-scipy-not-continuous",
    ),
    pytest.param(
        lambda: HermiteSpline(THREE, THREE, knots=[0.0, 1.0, 1.0]),
        ValueError,
        esc("`knots` must be strictly increasing, got knots[1] = 1.0 and knots[2] = 1.0"),
        id="knots-not-increasing",
    ),
    pytest.param(
        lambda: HermiteSpline(THREE, THREE, knots=[-1.7e308, 1.7e308, 1.79e308]),
        ValueError,
        esc("`knots` are too far apart: their differences overflow float64"),
        id="knots-too-far-apart",
    ),
    pytest.param(
        lambda: keyed().with_segments(THREE, 0, 1, np.zeros((1, 2, 1))),
        ValueError,
        esc("`with_segments` edits splines without `knots` only"),
        id="spline-with-segments-knots",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(),
        ValueError,
        esc("give exactly one of `n` and `spacing`, got n=None, spacing=None"),
        id="arclength_queries-evenly-spaced-neither",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(n=3, spacing=0.5),
        ValueError,
        esc("give exactly one of `n` and `spacing`, got n=3, spacing=0.5"),
        id="arclength_queries-evenly-spaced-both",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(n=2.5),
        TypeError,
        esc("`n` must be an integer, got 2.5"),
        id="arclength_queries-evenly-spaced-float-n",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(n=0),
        ValueError,
        esc("`n` must be in [1, 100000000], got 0"),
        id="arclength_queries-evenly-spaced-zero-n",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(spacing=-0.5),
        ValueError,
        esc("`spacing` must be positive, got -0.5"),
        id="arclength_queries-evenly-spaced-negative-spacing",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(spacing=1e-12),
        ValueError,
        esc("`spacing` 1e-12 gives more than 100000000 points; use a larger one"),
        id="arclength_queries-evenly-spaced-tiny-spacing",
    ),
    pytest.param(
        lambda: table2d().evenly_spaced(spacing=5e-324),
        ValueError,
        esc("`spacing` 5e-324 gives more than 100000000 points"),
        id="arclength_queries-evenly-spaced-subnormal-spacing",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), samples_per_segment=2.5),
        TypeError,
        esc("`samples_per_segment` must be an integer, got 2.5"),
        id="validation-float-samples",
    ),
    pytest.param(
        lambda: sample_by_distance(line2d(), 0.5, samples_per_segment=True),
        TypeError,
        esc("`samples_per_segment` must be an integer, got True"),
        id="validation-boolean-samples-function",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), samples_per_segment=0),
        ValueError,
        esc("`samples_per_segment` must be in [1, 1000000], got 0"),
        id="validation-zero-samples",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), tolerance="1e-8"),
        TypeError,
        esc("`tolerance` must be a real number, got '1e-8'"),
        id="validation-string-tolerance",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), tolerance=1.0),
        ValueError,
        esc("`tolerance` must lie in [1e-14, 0.1], got 1.0"),
        id="validation-tolerance-too-loose",
    ),
    pytest.param(
        lambda: sample_by_distance(line2d(), 0.5, tolerance=1e-15),
        ValueError,
        esc("`tolerance` must lie in [1e-14, 0.1], got 1e-15"),
        id="validation-tolerance-too-tight-function",
    ),
    pytest.param(
        lambda: sample_by_distance(table2d(), 0.5),
        TypeError,
        esc("`spline` must be a HermiteSpline, got ArcLengthTable") + "$",
        id="arclength-sample-by-distance-of-table",
    ),
    pytest.param(
        lambda: table2d().with_segments(catmull_rom([[0, 0], [1, 0], [2, 1]], closed=True), 0, 1),
        TypeError,
        esc("`spline` must be a HermiteSpline, open or closed as the table's") + "$",
        id="arclength-with-segments-closed-spline",
    ),
    pytest.param(
        lambda: table2d().with_segments(line2d(), 1, 0),
        ValueError,
        esc("`first` and `stop` must satisfy 0 <= first <= stop <= 1, got 1 and 0") + "$",
        id="arclength-with-segments-range",
    ),
    pytest.param(
        lambda: table2d().with_segments(HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]]), 0, 1),
        ValueError,
        esc("`spline` does not fit the replaced segments of this table") + "$",
        id="arclength-with-segments-other-dimension",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), None, 1e-8, "clamp", "extra"),
        TypeError,
        esc("ArcLengthTable() got 4 options by position, more than its 3 (`samples_per_segment`, "),
        id="deprecation-too-many-positional",
    ),
    pytest.param(
        lambda: ArcLengthTable(line2d(), None, 1e-8, tolerance=1e-8),
        TypeError,
        esc("ArcLengthTable() got `tolerance` by position and by keyword") + "$",
        id="deprecation-option-by-position-and-keyword",
    ),
    pytest.param(
        lambda: hermite.frame_table(line2d()),
        TypeError,
        esc("`table` must be an ArcLengthTable, got HermiteSpline") + "$",
        id="orientation-frame-table-of-spline",
    ),
    # -- engines.py -----------------------------------------------------------------------------
    pytest.param(
        lambda: hermite.to_unity([[0.0, 0.0]], quat.identity()),
        ValueError,
        esc("`positions` must have shape (..., 3) (x, y, z), got (1, 2)") + "$",
        id="engines-positions-shape",
    ),
    pytest.param(
        lambda: hermite.to_godot([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ValueError,
        esc("`orientations` must have shape (..., 4) (scalar-first w, x, y, z), got (3,)") + "$",
        id="engines-orientations-shape",
    ),
    pytest.param(
        lambda: hermite.godot_basis(5.0),
        ValueError,
        esc("`quaternions` must have shape (..., 4) (Godot's x, y, z, w), got ()") + "$",
        id="engines-godot-basis-scalar",
    ),
    pytest.param(
        lambda: hermite.to_gltf([0.0, 0.0, 0.0], quat.identity(), up_axis=(1.0, 0.0, 1.0)),
        ValueError,
        esc("`forward_axis` and `up_axis` must be perpendicular, got [1.0, 0.0, 0.0] and ")
        + esc("[0.7071067811865475, 0.0, 0.7071067811865475]")
        + "$",
        id="validation-oblique-body-axes-engines",
    ),
    # -- gltf.py --------------------------------------------------------------------------------
    pytest.param(
        lambda: export_gltf(line2d(), "a.glb", duration=1.0),
        TypeError,
        esc("`source` must be an ArcLengthTable, got HermiteSpline") + "$",
        id="gltf-source-type",
    ),
    pytest.param(
        lambda: export_gltf(table2d(), "a.glb", duration=1.0),
        ValueError,
        esc("`source` must measure a 3D spline, got dimension 2") + "$",
        id="gltf-source-2d",
    ),
    pytest.param(
        lambda: export_gltf(table3d(), 7, duration=1.0),
        TypeError,
        esc("`path` must be a str or os.PathLike, got int") + "$",
        id="gltf-path-type",
    ),
    pytest.param(
        lambda: export_gltf(table3d(), "rail.fbx", duration=1.0),
        ValueError,
        esc("`path` must end in .gltf or .glb, got 'rail.fbx'") + "$",
        id="gltf-path-extension",
    ),
    pytest.param(
        lambda: export_gltf(duration=0.0),
        ValueError,
        esc("`duration` must be positive, got 0.0") + "$",
        id="gltf-duration-positive",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, fps=-24),
        ValueError,
        esc("`fps` must be positive, got -24.0") + "$",
        id="gltf-fps-positive",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, fps=24, keyframes=25),
        ValueError,
        esc("give `fps` or `keyframes`, not both (got 24 and 25)") + "$",
        id="gltf-fps-and-keyframes",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, keyframes=25.0),
        TypeError,
        esc("`keyframes` must be an integer, got 25.0") + "$",
        id="gltf-keyframes-type",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, keyframes=1),
        ValueError,
        esc("`keyframes` must be in [2, 1000000], got 1") + "$",
        id="gltf-keyframes-range",
    ),
    pytest.param(
        lambda: export_gltf(duration=1e6, fps=30),
        ValueError,
        esc("`fps` * `duration` must give at most 1000000 keyframes, got 30.0 * 1000000.0") + "$",
        id="gltf-too-many-keyframes",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, frames=table3d()),
        TypeError,
        esc("`frames` must be a FrameTable or None, got ArcLengthTable") + "$",
        id="gltf-frames-type",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, frames=FrameTable(loop3d())),
        ValueError,
        esc("`frames` must be a FrameTable built on `source`") + "$",
        id="gltf-frames-other-table",
    ),
    pytest.param(
        lambda: export_gltf(duration=1.0, name=None),
        TypeError,
        esc("`name` must be a str, got NoneType") + "$",
        id="gltf-name-type",
    ),
    pytest.param(
        lambda: export_gltf(duration=1e39, fps=1e-40),
        ValueError,
        esc("`duration` must fit in float32 (at most 3.4028234663852886e+38), got 1e+39") + "$",
        id="gltf-duration-float32",
    ),
    pytest.param(
        lambda: export_gltf(ArcLengthTable(catmull_rom([[0, 0, 0], [1e39, 0, 0]])), duration=1),
        ValueError,
        esc("`source` must stay within float32's range (|x| <= 3.4028234663852886e+38), ")
        + r"reaches 1\.0+1e\+39$",
        id="gltf-source-float32",
    ),
    # -- basis.py -------------------------------------------------------------------------------
    pytest.param(
        lambda: derivative_coefficients(np.zeros((3, 2)), 1),
        ValueError,
        esc("`coefficients` must have shape (4, ...), got shape (3, 2)"),
        id="basis-coefficients-not-cubic",
    ),
    pytest.param(
        lambda: hermite_basis([0.5, 1e200]),
        ValueError,
        esc("`t` is too large: the cubic basis overflows float64"),
        id="basis-huge-t",
    ),
    # -- frames.py ------------------------------------------------------------------------------
    pytest.param(
        lambda: FrameTable(line2d()),
        TypeError,
        esc("`table` must be an ArcLengthTable, got HermiteSpline"),
        id="frames-table-of-spline",
    ),
    pytest.param(
        lambda: FrameTable(table2d()),
        ValueError,
        esc("`table` must measure a 3D spline for frames, got dimension 2"),
        id="frames-2d-table",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), up=[0.0, 1.0]),
        ValueError,
        esc("`up` must be a 3-vector, got shape (2,)"),
        id="validation-2-vector-up",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), up_axis=np.eye(3)),
        ValueError,
        esc("`up_axis` must be a 3-vector, got shape (3, 3)"),
        id="validation-matrix-up-axis",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), forward_axis=[0, 0, 0]),
        ValueError,
        esc("`forward_axis` must be nonzero, got [0.0, 0.0, 0.0]"),
        id="validation-zero-forward-axis",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), forward_axis=(2.0, 0.0, 0.0), up_axis=(1.0, 1.0, 0.0)),
        ValueError,
        esc("`forward_axis` and `up_axis` must be perpendicular, got [1.0, 0.0, 0.0] and [0.7071"),
        id="validation-oblique-body-axes-frames",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), max_turn=1.0),
        ValueError,
        esc("`max_turn` must lie in [1e-6, 0.5] radians, got 1.0"),
        id="frames-max-turn-too-large",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), tolerance=0.1),
        ValueError,
        esc("`tolerance` must lie in [1e-12, 0.01] radians, got 0.1"),
        id="frames-tolerance-too-large",
    ),
    pytest.param(
        lambda: FrameTable(ArcLengthTable(catmull_rom([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]))),
        ValueError,
        esc("`table` must measure a curve of positive length for frames"),
        id="frames-zero-length-curve",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=0.5),
        ValueError,
        esc("`roll` must be a pair (distances, angles) of 1-D arrays, got float"),
        id="frames-roll-not-a-pair",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=([0.0, 1.0], [0.0, 0.5], [1.0])),
        ValueError,
        esc("`roll` must be a pair (distances, angles)"),
        id="frames-roll-triple",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=([0.0, 1.0], [0.0])),
        ValueError,
        esc("`roll` needs as many angles as distances, at least 2 keys, got 2 distances and 1"),
        id="frames-roll-count-mismatch",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=([0.5], [0.2])),
        ValueError,
        esc("`roll` needs as many angles as distances, at least 2 keys, got 1 distances and 1"),
        id="frames-roll-single-key",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=[0.0, 0.3]),
        ValueError,
        esc(
            "`roll` must be a pair (distances, angles) of 1-D arrays, got shapes () and () "
            "(a constant bank of angle a is two keys: ([0, length], [a, a]))"
        ),
        id="frames-roll-list-of-two-numbers",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=([], [])),
        ValueError,
        esc("`roll` needs as many angles as distances, at least 2 keys, got 0 distances and 0"),
        id="frames-roll-empty",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=([1.0, 0.5], [0.0, 0.0])),
        ValueError,
        r"`roll` distances must increase strictly within \[0, [0-9.]+\]$",
        id="frames-roll-decreasing",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), roll=([0.0, 5.0], [0.0, 0.0])),
        ValueError,
        r"`roll` distances must increase strictly within \[0, [0-9.]+\]$",
        id="frames-roll-beyond-length",
    ),
    pytest.param(
        lambda: FrameTable(loop3d(), roll=([0.0, loop3d().length], [0.0, 1.0])),
        ValueError,
        esc("`roll` on a closed curve: a key a lap after the first must repeat its angle, got "),
        id="frames-roll-lap-key-changes-angle",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), vertical_blend=0.3),
        ValueError,
        esc("`vertical_blend` must lie in [0.01, pi/2] radians, with mode='up_vector', got 0.3 ")
        + esc("with mode='rotation_minimizing'"),
        id="frames-vertical-blend-without-up-vector",
    ),
    pytest.param(
        lambda: FrameTable(table3d(), out_of_range="error").orientation_by_distance([0.0, -0.5]),
        ValueError,
        esc("`d` must lie in [0, ")
        + r"[0-9.e+-]+"
        + esc("] on this open curve with ")
        + esc("out_of_range='error', got -0.5 at index 1")
        + "$",
        id="frames-distance-outside-with-error",
    ),
    # -- quaternion.py --------------------------------------------------------------------------
    pytest.param(
        lambda: quat.conjugate([1.0, 0.0, 0.0]),
        ValueError,
        esc("`q` must have shape (..., 4) (scalar-first w, x, y, z), got (3,)"),
        id="quaternion-3-component-q",
    ),
    pytest.param(
        lambda: quat.multiply(1.0, quat.identity()),
        ValueError,
        esc("`p` must have shape (..., 4) (scalar-first w, x, y, z), got ()"),
        id="quaternion-scalar-p",
    ),
    pytest.param(
        lambda: quat.rotate(quat.identity(), [1.0, 0.0]),
        ValueError,
        esc("`v` must have shape (..., 3), got (2,)"),
        id="quaternion-2-vector-v",
    ),
    pytest.param(
        lambda: quat.from_axis_angle(np.zeros((2, 4)), 0.5),
        ValueError,
        esc("`axis` must have shape (..., 3), got (2, 4)"),
        id="quaternion-4-vector-axis",
    ),
    pytest.param(
        lambda: quat.inverse([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]),
        ValueError,
        esc("`q` holds a zero quaternion, which is no rotation"),
        id="quaternion-inverse-of-zero",
    ),
    pytest.param(
        lambda: quat.inverse([1e308, 1e308, 1e308, 1e308]),
        ValueError,
        esc("`q` is too large: its norm overflows float64"),
        id="quaternion-inverse-norm-overflow",
    ),
    pytest.param(
        lambda: quat.multiply(np.zeros((2, 4)), np.zeros((3, 4))),
        ValueError,
        esc("`p` and `q` must broadcast together, got shapes (2, 4), (3, 4)"),
        id="quaternion-multiply-shapes",
    ),
    pytest.param(
        lambda: quat.slerp(quat.identity((2,)), quat.identity((2,)), [0.0, 0.5, 1.0]),
        ValueError,
        esc("`q0`, `q1` and `t` must broadcast together, got shapes (2, 4), (2, 4), (3, 1)"),
        id="quaternion-slerp-shapes",
    ),
    pytest.param(
        lambda: quat.from_axis_angle(np.eye(3), [0.0, 1.0]),
        ValueError,
        esc("`axis` and `angle` must broadcast together, got shapes (3, 3), (2, 1)"),
        id="quaternion-axis-angle-shapes",
    ),
    pytest.param(
        lambda: quat.multiply([1e200, 0.0, 0.0, 0.0], [1e200, 0.0, 0.0, 0.0]),
        ValueError,
        esc("`p` and `q` are too large: the result overflows float64"),
        id="quaternion-multiply-overflow",
    ),
    pytest.param(
        lambda: quat.rotate([1e200, 0.0, 0.0, 1.0], [1e200, 0.0, 0.0]),
        ValueError,
        esc("`q` and `v` are too large: the result overflows float64"),
        id="quaternion-rotate-overflow",
    ),
    pytest.param(
        lambda: quat.to_matrix([0.0, 1e200, 1e200, 0.0]),
        ValueError,
        esc("`q` is too large: the result overflows float64"),
        id="quaternion-to-matrix-overflow",
    ),
    pytest.param(
        lambda: quat.inverse([5e-324, 0.0, 0.0, 0.0]),
        ValueError,
        esc("`q` is too small to invert: the result overflows float64"),
        id="quaternion-inverse-tiny",
    ),
    pytest.param(
        lambda: quat.identity(3),
        TypeError,
        esc("`shape` must be a tuple of non-negative integers, got 3"),
        id="quaternion-identity-integer-shape",
    ),
    pytest.param(
        lambda: quat.identity((2, -1)),
        TypeError,
        esc("`shape` must be a tuple of non-negative integers, got (2, -1)"),
        id="quaternion-identity-negative-shape",
    ),
    pytest.param(
        lambda: quat.from_matrix(np.eye(4)),
        ValueError,
        esc("`matrix` must have shape (..., 3, 3), got (4, 4)"),
        id="quaternion-matrix-4x4",
    ),
    pytest.param(
        lambda: quat.from_matrix(np.diag([1.0, 1.0, -1.0])),
        ValueError,
        esc("`matrix` must be a rotation: orthonormal with determinant +1"),
        id="quaternion-matrix-reflection",
    ),
    pytest.param(
        lambda: quat.from_matrix(2.0 * np.eye(3)),
        ValueError,
        esc("`matrix` must be a rotation: orthonormal with determinant +1"),
        id="quaternion-matrix-scaled",
    ),
    pytest.param(
        lambda: quat.from_scipy(quat.identity()),
        TypeError,
        esc("`rotation` must be a scipy Rotation, got ndarray"),
        id="quaternion-from-scipy-array",
    ),
    pytest.param(
        lambda: quat.sign_continuous(np.ones((3, 4)), axis=0.0),
        TypeError,
        esc("`axis` must be an integer, got float"),
        id="quaternion-sign-continuous-float-axis",
    ),
    pytest.param(
        lambda: quat.sign_continuous(np.ones((3, 4)), axis=-1),
        ValueError,
        esc("`axis` must be an axis of `q` other than its last (the components), got -1 ")
        + esc("for shape (3, 4)"),
        id="quaternion-sign-continuous-component-axis",
    ),
    # -- spline.py ------------------------------------------------------------------------------
    pytest.param(
        lambda: HermiteSpline(TWO, [[0.0]]),
        ValueError,
        esc(
            "`tangents` must have shape (2, 1) (one per point) or (1, 2, 1) (two per segment) "
            "for 2 points of dimension 1, got shape (1, 1)"
        ),
        id="spline-tangent-shape-open",
    ),
    pytest.param(
        lambda: HermiteSpline(TWO, np.zeros((1, 2, 1)), closed=True),
        ValueError,
        esc(
            "`tangents` must have shape (2, 1) (one per point) or (2, 2, 1) (two per segment) "
            "for 2 points of dimension 1 on a closed spline, got shape (1, 2, 1)"
        ),
        id="spline-tangent-shape-closed",
    ),
    pytest.param(
        lambda: HermiteSpline([[0.0], [1e308]], [[1e308], [1e308]]),
        ValueError,
        esc(
            "`points` and `tangents` are too large: the cubic coefficients overflow float64 "
            "(largest magnitude 1e+308); scale the curve down"
        ),
        id="bezier-coefficient-overflow",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier(np.zeros((2, 3, 2))),
        ValueError,
        esc(
            "`control_points` must have shape (n_segments, 4, dim) with n_segments >= 1 "
            "and dim >= 1, got shape (2, 3, 2)"
        ),
        id="bezier-three-controls",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier(np.zeros((0, 4, 2))),
        ValueError,
        esc("`control_points` must have shape (n_segments, 4, dim) with n_segments >= 1"),
        id="bezier-no-segments",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier([[[0.0], [1e308], [-1e308], [0.0]]]),
        ValueError,
        esc(
            "`control_points` are too large: the tangents overflow float64 "
            "(largest magnitude 1e+308)"
        ),
        id="bezier-handle-overflow",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier(
            [[[0.0], [1.0], [2.0], [3.0]], [[4.0], [5.0], [6.0], [7.0]]]
        ),
        ValueError,
        esc(
            "`control_points` segments must join: a segment's last point must equal the "
            "next segment's first point, largest gap 1"
        ),
        id="bezier-gap-open",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier(
            [[[0.0], [1.0], [2.0], [3.0]], [[3.0], [5.0], [6.0], [7.0]]], closed=True
        ),
        ValueError,
        esc(
            "`control_points` segments must join: a segment's last point must equal the "
            "next segment's first point (and the last the first), largest gap 7"
        ),
        id="bezier-gap-closed",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier([[[0.0], [1.0], [2.0], [0.0]]], closed=True),
        ValueError,
        esc("`control_points` of a closed spline need at least 2 segments"),
        id="bezier-closed-single-segment",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).to_svg_path(),
        ValueError,
        esc(
            "`spline` must be 2-D for SVG path data (x, y), got a spline of dimension 3; "
            "keep two of its coordinates first"
        ),
        id="bezier-svg-path-of-3d-spline",
    ),
    # -- svg.py ---------------------------------------------------------------------------------
    pytest.param(
        lambda: from_svg_path("M 0 0 L 1 2 x 3"),
        ValueError,
        esc(
            "`d` is not valid SVG path data at index 12: expected a command letter "
            "(MLHVCSQTAZ, or lower case), got 'x' (near 'M 0 0 L 1 2 x 3')"
        ),
        id="svg-path-data-garbage",
    ),
    pytest.param(
        lambda: from_svg_path("L 1 1"),
        ValueError,
        esc("`d` is not valid SVG path data at index 0: path data must begin with a moveto"),
        id="svg-path-data-without-moveto",
    ),
    pytest.param(
        lambda: from_svg_path("M 0 0 A 1 1 0 2 0 5 5"),
        ValueError,
        esc("`d` is not valid SVG path data at index 14: expected a flag (0 or 1) for 'A', "),
        id="svg-path-data-bad-arc-flag",
    ),
    pytest.param(
        lambda: from_svg_path("M 0 0 L 1 2, L 3 4"),
        ValueError,
        esc("`d` is not valid SVG path data at index 13: expected a number after ',' in 'L'"),
        id="svg-path-data-trailing-comma",
    ),
    pytest.param(
        lambda: from_svg_path("M 0 0 L 1e999 0"),
        ValueError,
        esc("`d` is not valid SVG path data at index 8: '1e999' is outside the float64 range"),
        id="svg-path-data-number-overflow",
    ),
    pytest.param(
        lambda: from_svg_path(b"M 0 0 L 1 1"),
        TypeError,
        esc("`d` must be a str of SVG path data, got bytes"),
        id="svg-path-data-bytes",
    ),
    pytest.param(
        lambda: from_svg_path("M 0 0 L 1 1", arc_tolerance=0.0),
        ValueError,
        esc("`arc_tolerance` must be positive, got 0.0"),
        id="svg-arc-tolerance-zero",
    ),
    pytest.param(
        lambda: from_svg_path("M 0 0 A 1e6 1e6 0 0 1 1e6 1e6", arc_tolerance=1e-12),
        ValueError,
        esc("`arc_tolerance` 1e-12 is out of float64's reach for the arc at index 6 of `d`: ")
        + esc("4096 cubics still deviate from it by "),
        id="svg-arc-tolerance-unreachable",
    ),
    pytest.param(
        lambda: from_svg_path("M 0 0 C 1e308 0 -1e308 0 0 0"),
        ValueError,
        esc(
            "`d` has a subpath at index 0 that gives no spline: `control_points` are too "
            "large: the tangents overflow float64 (largest magnitude 1e+308)"
        ),
        id="svg-subpath-overflows",
    ),
    pytest.param(
        lambda: read_svg(
            io.StringIO('<svg xmlns="http://www.w3.org/2000/svg"><path id="p" d="M 0"/></svg>')
        ),
        ValueError,
        esc("`source` has a <path id='p'> that fails: `d` is not valid SVG path data at index 3"),
        id="svg-file-with-malformed-path",
    ),
    pytest.param(
        lambda: HermiteSpline.from_bezier([[[0.0], [5e307], [-5e307], [0.0]]]),
        ValueError,
        esc(
            "`control_points` give no valid spline: `points` and `tangents` are too large: "
            "the cubic coefficients overflow float64"
        ),
        id="spline-bezier-coefficient-overflow",
    ),
    pytest.param(
        lambda: line2d()([0.5, 2.0]),
        ValueError,
        esc(
            "`u` must lie in [0, 1] for this open spline with out_of_range='error' "
            "(pass out_of_range='clamp' or 'extrapolate' to accept it), got 2.0"
        ),
        id="knots-parameter-beyond-end",
    ),
    pytest.param(
        lambda: HermiteSpline(TWO, [[0.0], [0.0]], out_of_range="extrapolate")(1e200),
        ValueError,
        esc("`u` is too far outside the domain: the extrapolated cubic overflows float64"),
        id="spline-extrapolation-overflow",
    ),
    pytest.param(
        lambda: HermiteSpline(TWO, [[0.0], [0.0]])(-1e200, out_of_range="extrapolate"),
        ValueError,
        esc("`u` is too far outside the domain: the extrapolated cubic overflows float64"),
        id="spline-extrapolation-overflow-override",
    ),
    pytest.param(
        lambda: HermiteSpline(TWO, TWO, out_of_range="clamp", extrapolate=True),
        TypeError,
        esc(
            "HermiteSpline() got `out_of_range` and the deprecated `extrapolate`: "
            "give `out_of_range` only"
        ),
        id="deprecation-out-of-range-and-deprecated-extrapolate",
    ),
    pytest.param(
        lambda: line2d().with_segments([[0.0, 0.0], [1.0, 0.0]], 0, 2, np.zeros((1, 2, 2))),
        ValueError,
        esc("`first` and `stop` must satisfy 0 <= first <= stop <= 1, got 0 and 2"),
        id="bezier-with-segments-range",
    ),
    pytest.param(
        lambda: line2d().with_segments([[0.0, 0.0], [1.0, 0.0]], 0, 1, np.zeros((2, 2))),
        ValueError,
        esc(
            "`tangents` must have shape (k, 2, 2) with k = 1 for 2 points of dimension 2, "
            "got shape (2, 2) and points of dimension 2"
        ),
        id="bezier-with-segments-tangents-shape",
    ),
    # -- tangents.py ----------------------------------------------------------------------------
    pytest.param(
        lambda: catmull_rom(THREE, closed=True, end="natural"),
        ValueError,
        esc("`end` and `end_tangents` do not apply to closed splines, got end='natural'"),
        id="tangents-closed-with-end",
    ),
    pytest.param(
        lambda: kochanek_bartels(THREE, closed=True, end_tangents=[[0.0], [0.0]]),
        ValueError,
        esc("`end` and `end_tangents` do not apply to closed splines, got end=None"),
        id="tangents-closed-with-end-tangents",
    ),
    pytest.param(
        lambda: catmull_rom(TWO, end_tangents=[[1.0], [1.0]]),
        ValueError,
        esc("`end_tangents` needs end='clamped', got end='extrapolate'"),
        id="tangents-end-tangents-without-clamped",
    ),
    pytest.param(
        lambda: kochanek_bartels(TWO, end="natural", end_tangents=[[1.0], [1.0]]),
        ValueError,
        esc("`end_tangents` needs end='clamped', got end='natural'"),
        id="tangents-end-tangents-with-natural",
    ),
    pytest.param(
        lambda: catmull_rom(TWO, end="clamped"),
        ValueError,
        esc("`end_tangents` is required with end='clamped': pass (start, end)"),
        id="tangents-clamped-without-end-tangents",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0, 0.0], [1.0, 1.0]], end="clamped", end_tangents=[1.0, 1.0]),
        ValueError,
        esc("`end_tangents` must have shape (2, 2) (start and end tangent), got shape (2,)"),
        id="tangents-end-tangents-shape",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0], [1e308], [-1e308]], alpha=0.0),
        ValueError,
        esc("`points` and `tension` give tangents that overflow float64: scale the points down"),
        id="tangents-catmull-rom-overflow",
    ),
    pytest.param(  # chords that overflow with alpha > 0: this error, not a RuntimeWarning
        lambda: catmull_rom([[0.0], [1e308], [-1e308]], alpha=0.5),
        ValueError,
        esc("`points` and `tension` give tangents that overflow float64: scale the points down"),
        id="tangents-catmull-rom-overflow-centripetal",
    ),
    pytest.param(
        lambda: catmull_rom([[0.0], [1.0], [3.0]], tension=-1e308),
        ValueError,
        esc("`points` and `tension` give tangents that overflow float64"),
        id="tangents-catmull-rom-huge-tension",
    ),
    pytest.param(
        lambda: kochanek_bartels([[0.0], [1e308], [-1e308]]),
        ValueError,
        esc("`points`, `tension`, `continuity` and `bias` give tangents that overflow float64"),
        id="tangents-kochanek-bartels-overflow",
    ),
    pytest.param(
        lambda: kochanek_bartels(THREE, tension=[0.0, 0.0]),
        ValueError,
        esc("`tension` must be a scalar or have shape (3,) (one per point), got shape (2,)"),
        id="tangents-per-point-tension-shape",
    ),
    pytest.param(
        lambda: kochanek_bartels(THREE, bias=np.zeros((3, 1))),
        ValueError,
        esc("`bias` must be a scalar or have shape (3,) (one per point), got shape (3, 1)"),
        id="tangents-per-point-bias-shape",
    ),
    # -- arclength.py, closest.py: nearest points ----------------------------------------------
    pytest.param(
        lambda: table2d().closest_distance([0.0, 0.0], window=1.0),
        ValueError,
        esc("`window` needs `near`: the distance to search around"),
        id="arclength_queries-window-without-near",
    ),
    pytest.param(
        lambda: table2d().closest_point([0.0, 0.0], near=0.5, window=-1.0),
        ValueError,
        esc("`window` must be positive, got -1.0"),
        id="arclength_queries-negative-window",
    ),
    pytest.param(
        lambda: closest_parameter(table2d(), [0.0, 0.0]),
        TypeError,
        esc("`spline` must be a HermiteSpline, got ArcLengthTable"),
        id="closest-not-a-spline",
    ),
    pytest.param(
        lambda: closest_parameter(line2d(), [[0.0, 0.0, 0.0]]),
        ValueError,
        esc("`points` must have shape (..., 2) for this 2D spline, got shape (1, 3)"),
        id="closest-points-dimension",
    ),
    pytest.param(
        lambda: closest_parameter(line2d(), [0.0, 0.0], ranges=0.5),
        ValueError,
        esc("`ranges` must have shape (..., 2) (low, high), got ()"),
        id="closest-ranges-shape",
    ),
    pytest.param(
        lambda: closest_parameter(line2d(), [[0.0, 0.0]] * 3, ranges=[[0.0, 1.0]] * 2),
        ValueError,
        esc("`ranges` of shape (2, 2) must broadcast against points of shape (3,)"),
        id="closest-ranges-broadcast",
    ),
    pytest.param(
        lambda: closest_parameter(line2d(), [0.0, 0.0], ranges=[1.0, 0.0]),
        ValueError,
        esc("`ranges` must have low <= high in every row"),
        id="closest-ranges-reversed",
    ),
    pytest.param(
        lambda: closest_parameter(loop3d().spline, [0.0, 0.0, 0.0], ranges=[0.0, 99.0]),
        ValueError,
        r"`ranges` must span at most one lap \([0-9]+\) of this closed spline",
        id="closest-ranges-beyond-a-lap",
    ),
    pytest.param(
        lambda: closest_parameter(line2d(), [0.0, 0.0], [0.0, 1.0], windows=[0.0, 1.0]),
        TypeError,
        esc("closest_parameter() got `ranges` and the deprecated `windows`: give `ranges` only"),
        id="closest-ranges-and-deprecated-windows",
    ),
    pytest.param(
        lambda: table2d().closest_distance([[0.0, 0.0]] * 3, near=[0.0, 1.0]),
        ValueError,
        esc("`near` of shape (2,) must broadcast against the points' shape (3,)"),
        id="arclength_queries-near-shape",
    ),
    # -- follower.py -------------------------------------------------------------------------
    pytest.param(
        lambda: Follower(table2d()).follow([1.0, 2.0, 3.0]),
        ValueError,
        esc("`point` must have shape (2,), got (3,)"),
        id="follower-point-shape",
    ),
    pytest.param(
        lambda: Follower(table2d(), window=0.0),
        ValueError,
        esc("`window` must be positive, got 0.0"),
        id="follower-window",
    ),
    pytest.param(
        lambda: Follower(line2d()),
        TypeError,
        esc("`table` must be an ArcLengthTable, got HermiteSpline"),
        id="follower-not-a-table",
    ),
    pytest.param(
        lambda: Follower(ArcLengthTable(catmull_rom([[1.0, 1.0], [1.0, 1.0]]))),
        ValueError,
        esc("`table` must measure a path of positive length"),
        id="follower-point-path",
    ),
    pytest.param(
        lambda: Follower(table2d(), profile="keys"),
        TypeError,
        esc("`profile` must be a DistanceProfile, got str"),
        id="follower-profile-type",
    ),
    pytest.param(
        lambda: Follower(table2d(), max_acceleration=1.0, profile=DistanceProfile([0, 1], [0, 1])),
        ValueError,
        esc("give `profile` or `speed` and `max_acceleration`, not both"),
        id="follower-profile-and-acceleration",
    ),
    pytest.param(
        lambda: Follower(table2d(), max_acceleration=-2.0),
        ValueError,
        esc("`max_acceleration` must be positive, got -2.0"),
        id="follower-negative-acceleration",
    ),
    pytest.param(
        lambda: Follower(table2d(), frames=FrameTable(table3d())),
        ValueError,
        esc("`frames` apply to 3D paths only"),
        id="follower-frames-on-2d",
    ),
    pytest.param(
        lambda: Follower(table3d(), frames=FrameTable(loop3d())),
        ValueError,
        esc("`frames` must be a FrameTable built on `table`"),
        id="follower-frames-of-another-table",
    ),
    pytest.param(
        lambda: setattr(Follower(table2d(), profile=DistanceProfile([0, 1], [0, 1])), "speed", 2),
        ValueError,
        esc("a follower on a `profile` takes its speed from the profile"),
        id="follower-speed-with-profile",
    ),
    pytest.param(
        lambda: Follower(table2d()).step(-1.0),
        ValueError,
        esc("`dt` must be at least 0, got -1.0"),
        id="follower-negative-dt",
    ),
    pytest.param(
        lambda: Follower(table2d(), speed=1e300, max_acceleration=1e300).step(1e10),
        ValueError,
        esc("the step overflows float64: `speed` 1e+300, `max_acceleration` 1e+300 and `dt` ")
        + esc("10000000000.0 move beyond the largest float"),
        id="follower-step-overflows",
    ),
    pytest.param(
        lambda: late_follower().step(1.7e308),
        ValueError,
        esc("`dt` 1.7e+308 takes the follower's time past the largest float"),
        id="follower-time-overflows",
    ),
    pytest.param(
        lambda: DistanceProfile([-1e308, 1e308], [0.0, 1.0]),
        ValueError,
        esc("`times` span inf seconds: the duration overflows float64; shift or scale the keys"),
        id="follower-profile-duration-overflows",
    ),
    pytest.param(
        lambda: DistanceProfile([0.0, 5e-324, 1.0], [0.0, 1.0, 2.0]),
        ValueError,
        esc("`times` 0.0 and 5e-324 are too close for `distances` 0.0 and 1.0: the speed ")
        + esc("between them overflows float64"),
        id="follower-profile-keys-too-close",
    ),
    pytest.param(
        lambda: DistanceProfile([0.0, 1.0, 2.0], [0.0, 1.0]),
        ValueError,
        esc(
            "`times` and `distances` must be two equally long sequences of at least 2 keys, "
            "got 3 times and 2 distances"
        ),
        id="follower-profile-key-count",
    ),
    pytest.param(
        lambda: DistanceProfile([0.0, 2.0, 1.0], [0.0, 1.0, 2.0]),
        ValueError,
        esc("`times` must increase strictly"),
        id="follower-profile-times-order",
    ),
    pytest.param(
        lambda: Follower(table3d()).heading,
        ValueError,
        esc("`heading` is an angle in the plane: a 2D path's, not 3D"),
        id="follower-heading-not-2d",
    ),
    # -- edit.py -------------------------------------------------------------------------------
    pytest.param(
        lambda: EditablePath([[0.0, 0.0], [1.0, 0.0]]).move(True, [0.0, 0.0]),
        TypeError,
        esc("`index` must be an integer, got True"),
        id="edit-boolean-index",
    ),
    pytest.param(
        lambda: EditablePath([[0.0, 0.0], [1.0, 0.0]]).insert(-4, [0.0, 0.0]),
        ValueError,
        esc("`index` must be in [-3, 3), got -4"),
        id="edit-index-range",
    ),
    pytest.param(
        lambda: EditablePath([[0.0, 0.0], [1.0, 0.0]]).move(0, [0.0]),
        ValueError,
        esc("`point` must have shape (2,), got (1,)"),
        id="edit-point-shape",
    ),
    pytest.param(
        lambda: EditablePath([[0.0, 0.0], [1.0, 0.0]]).move(0, [1e300, 0.0]),
        ValueError,
        esc("`point` makes a curve hermite cannot measure: `spline` is out of range"),
        id="edit-point-out-of-range",
    ),
    pytest.param(
        lambda: EditablePath([[0.0], [1.0], [2.0]], alpha=0.0).move(0, [-1.7e308]),
        ValueError,
        esc("`point` makes a curve hermite cannot measure: `points` and `tension` give"),
        id="edit-point-overflows-tangents",
    ),
    pytest.param(
        lambda: EditablePath([[0.0, 0.0], [1.0, 0.0]], closed=True).remove(1),
        ValueError,
        esc("`index`: removing a point would leave too few (1)"),
        id="edit-remove-too-many",
    ),
    pytest.param(
        lambda: EditablePath([[0.0, 0.0], [1.0, 0.0]], closed=True).move(0, [1e300, 0.0]),
        ValueError,
        esc("`point` makes a curve hermite cannot measure: `spline` is out of range"),
        id="edit-seam-point-out-of-range",
    ),
    pytest.param(
        lambda: EditablePath([[0.0], [1.0]], samples_per_segment=4, tolerance=1e-6),
        ValueError,
        esc("give `samples_per_segment` (chord table) or `tolerance` (certified table), not"),
        id="edit-chord-and-certified",
    ),
    pytest.param(
        lambda: EditablePath([[0.0], [2.0]], samples_per_segment=1).param_at(
            [1.0, 3.0], out_of_range="error"
        ),
        ValueError,
        esc("`d` must lie in [0, 2.0] on this open curve with out_of_range='error', got 3.0 at")
        + esc(" index (1,)"),
        id="edit-distance-outside",
    ),
    # -- car.py and demo.py: the programs behind python -m hermite car / demo --------------
    pytest.param(
        lambda: CarRide(track=catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])),
        ValueError,
        esc("`track` must be a closed spline: the car drives laps"),
        id="car-open-track",
    ),
    pytest.param(
        lambda: CarRide(speed=float("nan")),
        ValueError,
        esc("`speed` must be positive and finite, got nan"),
        id="car-nan-speed",
    ),
    pytest.param(
        lambda: car.animate(CarRide(), n_frames=0),
        ValueError,
        esc("`n_frames` must be at least 1, got 0"),
        id="car-no-frames",
    ),
    pytest.param(
        lambda: car.animation_writer("lap.webm"),
        ValueError,
        esc("`out` cannot be written as an animation: must end in .gif or .mp4, got 'lap.webm'"),
        id="car-unknown-format",
    ),
    pytest.param(
        lambda: without_ffmpeg(lambda: car.animation_writer("lap.mp4")),
        ValueError,
        esc("`out` cannot be written as an animation: asks for an MP4, but ffmpeg is not ")
        + esc("installed: use a .gif name"),
        id="car-mp4-without-ffmpeg",
    ),
    pytest.param(
        lambda: Explainer([[0.0, 0.0]]),
        ValueError,
        esc("`points` must have shape (n, 2) with n >= 2, got (1, 2)"),
        id="demo-one-point",
    ),
    pytest.param(
        lambda: Explainer([[0.0, 0.0], [1.0, 1.0]], tangents=[[1.0, 0.0]]),
        ValueError,
        esc("`tangents` must have the shape of `points`, (2, 2), got (1, 2)"),
        id="demo-tangent-count",
    ),
    pytest.param(
        lambda: hide_layer("grid"),
        ValueError,
        esc(
            "`label` must be one of ('control points', 'tangent handles', "
            "'velocity vectors', 'table samples'), got 'grid'"
        ),
        id="demo-unknown-layer",
    ),
    pytest.param(
        lambda: error_table(line2d(), [2], queries=2.0),
        TypeError,
        esc("`queries` must be an integer, got 2.0"),
        id="accuracy-queries-not-an-integer",
    ),
    pytest.param(
        lambda: fewest_samples(line2d(), 1e-6, max_samples=0),
        ValueError,
        esc("`max_samples` must lie in [1, 1000000], got 0"),
        id="accuracy-max-samples-out-of-range",
    ),
    pytest.param(
        lambda: error_table(line2d(), [2], tolerances=[1e-3, 0.5]),
        ValueError,
        esc("`tolerances` must be reals in [1e-14, 0.1], got 0.5"),
        id="accuracy-tolerances-out-of-range",
    ),
    pytest.param(
        lambda: error_table(catmull_rom([[1.0, 2.0], [1.0, 2.0]]), [2]),
        ValueError,
        esc("`spline` has length zero: its points all coincide"),
        id="accuracy-zero-length",
    ),
    pytest.param(
        lambda: fewest_samples(catmull_rom(RING, closed=True), 1e-9, queries=11, max_samples=4),
        ValueError,
        r"`tolerance` 1e-09 needs more than `max_samples` = 4 samples per segment on this curve "
        r"\(there the max distance error is .*, .* of the length\): a certified table meets it",
        id="accuracy-tolerance-out-of-reach",
    ),
    pytest.param(
        lambda: load_curve(points_file("binary.csv", b"\x00\xff")),
        ValueError,
        r"`path` '.*binary.csv': not UTF-8 text \(byte 1: invalid start byte\)",
        id="accuracy-not-text",
    ),
    pytest.param(
        lambda: load_curve(points_file("one.csv", b"x,y\n1,2\n")),
        ValueError,
        r"`path` '.*one.csv': 1 point, at least 2 are needed",
        id="accuracy-one-point",
    ),
    pytest.param(
        lambda: load_curve(points_file("ragged.csv", b"0,0\n1,1,1\n")),
        ValueError,
        r"`path` '.*ragged.csv', line 2: 3 coordinates, but the points before have 2",
        id="accuracy-ragged-row",
    ),
    pytest.param(
        lambda: load_curve(points_file("inf.csv", b"0,0\n1,inf\n")),
        ValueError,
        r"`path` '.*inf.csv', line 2: inf is not a finite number",
        id="accuracy-not-finite",
    ),
    pytest.param(
        lambda: load_curve(points_file("word.csv", b"0,0\n1,east\n")),
        ValueError,
        r"`path` '.*word.csv', line 2: 'east' is not a number",
        id="accuracy-not-a-number",
    ),
    pytest.param(
        lambda: load_curve(points_file("broken.json", b"[[0, 0],\n")),
        ValueError,
        r"`path` '.*broken.json', line 2: not JSON \(Expecting value\)",
        id="accuracy-not-json",
    ),
    pytest.param(
        lambda: load_curve(points_file("keys.json", b'{"points": [], "knots": []}')),
        ValueError,
        r"`path` '.*keys.json': the file must hold a list of points or an object with 'points' "
        r"and optionally 'tangents' and 'closed', got \['knots', 'points'\]",
        id="accuracy-json-shape",
    ),
    pytest.param(
        lambda: load_curve(points_file("flat.json", b'{"points": "0 0 1 1"}')),
        ValueError,
        r"`path` '.*flat.json': 'points' must be a list of points, got a string",
        id="accuracy-json-points-not-a-list",
    ),
    pytest.param(
        lambda: load_curve(points_file("null.json", b"[[0, 0], [1, null]]")),
        ValueError,
        r"`path` '.*null.json', points\[1\]: a point must be a list of numbers, got \[1, null\]",
        id="accuracy-json-not-a-point",
    ),
    pytest.param(
        lambda: load_curve(points_file("closed.json", b'{"points": [[0], [1]], "closed": 1}')),
        ValueError,
        r"`path` '.*closed.json': 'closed' must be true or false, got 1",
        id="accuracy-json-closed",
    ),
    pytest.param(
        lambda: load_curve(points_file("t.json", b'{"points": [[0], [1]], "tangents": [[1]]}')),
        ValueError,
        r"`path` '.*t.json': 'tangents': `tangents` must have shape \(2, 1\) \(one per point\) "
        r"or \(1, 2, 1\) \(two per segment\) for 2 points of dimension 1, got shape \(1, 1\)",
        id="accuracy-json-tangents",
    ),
    # -- _batch_tangents.py: Catmull-Rom tangents of a batch of paths --------------------------
    pytest.param(
        lambda: batch_tangents([THREE, [[0.0], [5e-324], [1.0]]], 1.0),
        ValueError,
        esc("`points` of path 1 are too close together for alpha=1.0: a chord of 5e-324 beside ")
        + esc("one of 1.0 gives knot spacings whose ratio overflows float64; merge the ")
        + esc("near-duplicate points or use a smaller alpha"),
        id="tangents-subnormal-knot-spacing-in-a-batch",
    ),
    pytest.param(
        lambda: batch_tangents([THREE, THREE, [[0.0], [1e308], [-1e308]]], 0.0),
        ValueError,
        esc("`points` and `tension` of path 2 give tangents that overflow float64: scale the ")
        + esc("points down, or bring the shape parameters nearer 0"),
        id="batch_tangents-tangents-overflow",
    ),
    pytest.param(
        lambda: batch_tangents([THREE, [[1e308], [1.5e308]]], 0.0),
        ValueError,
        esc("`points` and the tangents of path 1 are too large: the cubic coefficients overflow ")
        + esc("float64 (largest magnitude 1.5e+308); scale the curve down"),
        id="batch_tangents-coefficients-overflow",
    ),
    pytest.param(
        lambda: batch_tangents([THREE], 0.5, end="clamped"),
        ValueError,
        esc("`end` must be 'extrapolate', 'natural' or 'clamped' on open paths, and ")
        + esc("`end_tangents` given exactly with 'clamped', got end='clamped' and ")
        + esc("end_tangents=None"),
        id="batch_tangents-end-condition",
    ),
    # -- distributed.py: a batch's tables in shards on Dask workers ----------------------------
    pytest.param(
        lambda: sharded.ShardedTable(sharded.SerialClient(), [TWO, TWO]),
        TypeError,
        esc("`batch` must be a SplineBatch, got list"),
        id="distributed-not-a-batch",
    ),
    pytest.param(
        lambda: sharded.ShardedTable(
            mock.Mock(spec=sharded.SerialClient, **{"nthreads.return_value": {}}),
            hermite.SplineBatch([TWO, TWO]),
        ),
        ValueError,
        esc("`client` has no workers: start some, or pass `parts`"),
        id="distributed-no-workers",
    ),
    pytest.param(
        lambda: sharded.ShardedTable(
            sharded.SerialClient(), hermite.SplineBatch([TWO, TWO]), parts=2
        ).param_at([[0, 1]], [0.5, 1.5], out_of_range="error"),
        ValueError,
        esc("`d` must lie in [0, ")
        + r"1\.0\d*"
        + esc("] on open path 1 with out_of_range='error', got 1.5 at index (0, 1)"),
        id="spline_batch-distance-outside-sharded",
    ),
    # -- _spline_batch.py and batch.py: batches of paths and their tables --------------------
    pytest.param(
        lambda: hermite.batch.RaggedPoints.concatenate([]),
        ValueError,
        esc("`parts` must hold at least one RaggedPoints, got none"),
        id="spline_batch-ragged-no-parts",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([[0.0], [1.0]], [0.0, 2.0]),
        TypeError,
        esc("`offsets` must be a 1-D array of integers, got dtype float64 and shape (2,)"),
        id="spline_batch-offsets-not-integers",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([[0.0], [1.0], [2.0]], [0, 2]),
        ValueError,
        esc("`offsets` must start at 0 and end at the number of points (3), with at least one ")
        + esc("path, got [0, 2]"),
        id="spline_batch-offsets-ends",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([[0.0]] * 6, [0, 4, 2, 6]),
        ValueError,
        esc("`offsets` are out of order at path 1: offsets[1:3] = [4, 2]; every path needs at ")
        + esc("least 2 points"),
        id="spline_batch-offsets-out-of-order",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([[0.0]] * 5, [0, 2, 3, 5]),
        ValueError,
        esc("`offsets` leave fewer than 2 points at path 1: offsets[1:3] = [2, 3]"),
        id="spline_batch-offsets-one-point",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO, [[0.0, 1.0], [2.0]]]),
        ValueError,
        esc("`points` must be a rectangular numeric array"),
        id="spline_batch-ragged-path",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO, [["a"], ["b"]]]),
        TypeError,
        esc("`points` must hold real numbers, got dtype <U1"),
        id="spline_batch-strings",
    ),
    pytest.param(
        lambda: hermite.SplineBatch(np.zeros((4, 2))),
        TypeError,
        esc("`points` must be a list of (n_i, dim) arrays, or one (N, dim) array with ")
        + esc("`offsets`; got ndarray without offsets"),
        id="spline_batch-array-without-offsets",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([]),
        ValueError,
        esc("`points` must hold at least one path, got an empty list"),
        id="spline_batch-no-paths",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO, [[0.0, 0.0], [1.0, 1.0]]]),
        ValueError,
        esc("`points` path 1 must have shape (n, 1) with n >= 2 (the first path's dimension), ")
        + esc("got shape (2, 2)"),
        id="spline_batch-path-shape",
    ),
    pytest.param(
        lambda: hermite.SplineBatch(np.zeros(4), [0, 2, 4]),
        ValueError,
        esc("`points` must have shape (N, dim) with offsets, got (4,)"),
        id="spline_batch-flat-shape",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO, [[0.0], [np.nan], [1.0]]]),
        ValueError,
        esc("`points` must be finite: path 1 has [nan] at its point 1"),
        id="spline_batch-nan",
    ),
    pytest.param(
        lambda: batch_table().sample_by_distance([0.5], [1.0]),
        TypeError,
        esc("`path_index` must hold integers, got dtype float64"),
        id="spline_batch-path-index-type",
    ),
    pytest.param(
        lambda: batch_table().sample_by_distance([0, 2], 1.0),
        ValueError,
        esc("`path_index` must lie in [0, 2) for this batch, got 2"),
        id="spline_batch-path-index-range",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO], closed=True, end="natural"),
        ValueError,
        esc("`end` and `end_tangents` do not apply to closed splines, got end='natural'"),
        id="spline_batch-closed-end",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO], end="clamped"),
        ValueError,
        esc("`end_tangents` is required with end='clamped': (n_paths, 2, dim)"),
        id="spline_batch-clamped-without-tangents",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO, TWO], end="clamped", end_tangents=[[[1.0], [1.0]]]),
        ValueError,
        esc("`end_tangents` must be finite with shape (2, 2, 1) (each path's start and end ")
        + esc("tangent), got shape (1, 2, 1)"),
        id="spline_batch-end-tangents-shape",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([TWO], end_tangents=[[[1.0], [1.0]]]),
        ValueError,
        esc("`end_tangents` needs end='clamped', got end='extrapolate'"),
        id="spline_batch-end-tangents-without-clamped",
    ),
    pytest.param(
        lambda: batch_table().batch.spline(1.0),
        TypeError,
        esc("`index` must be an integer, got 1.0"),
        id="spline_batch-index-type",
    ),
    pytest.param(
        lambda: batch_table().batch([0], [2.0]),
        ValueError,
        esc("`u` must lie in [0, 1] on open path 0 with out_of_range='error' (pass ")
        + esc("out_of_range='clamp' or 'extrapolate' to accept it), got 2.0 at index (0,)"),
        id="spline_batch-u-outside",
    ),
    pytest.param(
        lambda: hermite.SplineBatch([[[0.0], [1.0], [0.0]]])(
            [0], [1e300], out_of_range="extrapolate"
        ),
        ValueError,
        esc("`u` is too far outside the domain: the extrapolated cubic overflows float64"),
        id="spline_batch-extrapolation-overflows",
    ),
    pytest.param(
        lambda: batch_table().batch.split(0),
        ValueError,
        esc("`parts` must be a positive integer, got 0"),
        id="spline_batch-split-parts",
    ),
    pytest.param(
        lambda: hermite.SplineBatch.concatenate([]),
        TypeError,
        esc("`batches` must be a non-empty sequence of SplineBatch"),
        id="spline_batch-concatenate-nothing",
    ),
    pytest.param(
        lambda: hermite.SplineBatch.concatenate(
            [hermite.SplineBatch([TWO]), hermite.SplineBatch([TWO], alpha=1.0)]
        ),
        ValueError,
        esc("`batches` must share alpha, tension, closed and end"),
        id="spline_batch-concatenate-options",
    ),
    pytest.param(
        lambda: hermite.BatchTable(hermite.SplineBatch([TWO, [[0.0], [1e-160]]])),
        ValueError,
        esc("`batch` path 1 is out of range for float64 arc lengths: its derivative ")
        + esc("coefficients reach 1e-160, outside [1e-150, 1e150]; rescale it"),
        id="batch-rates",
    ),
    pytest.param(
        lambda: hermite.BatchTable([TWO]),
        TypeError,
        esc("`batch` must be a SplineBatch, got list"),
        id="batch-not-a-batch",
    ),
    pytest.param(
        lambda: hermite.BatchTable(
            hermite.SplineBatch([TWO]), samples_per_segment=2, tolerance=1e-9
        ),
        ValueError,
        esc("give `samples_per_segment` (chord tables) or `tolerance` (certified tables), not ")
        + esc("both: got 2 and 1e-09"),
        id="batch-both-kinds",
    ),
    pytest.param(
        lambda: hermite.BatchTable(hermite.SplineBatch([TWO]), samples_per_segment=2).max_errors,
        ValueError,
        esc("`max_errors` needs certified tables: chord tables have no built-in error bound"),
        id="batch-chord-max-errors",
    ),
    pytest.param(
        lambda: batch_table().sample_by_distance([0, 1], [0.5, 2.5], out_of_range="error"),
        ValueError,
        esc("`d` must lie in [0, 2.0] on open path 1 with out_of_range='error', got 2.5 at ")
        + esc("index (1,)"),
        id="spline_batch-distance-outside",
    ),
    pytest.param(
        lambda: batch_table().evenly_spaced(),
        ValueError,
        esc("give exactly one of `n` and `spacing`, got n=None, spacing=None"),
        id="batch-even-neither",
    ),
    pytest.param(
        lambda: batch_table().evenly_spaced(n=2.0),
        TypeError,
        esc("`n` must be an integer, got 2.0"),
        id="batch-even-n-type",
    ),
    pytest.param(
        lambda: batch_table().evenly_spaced(n=0),
        ValueError,
        esc("`n` must be in [1, 50000000] for 2 paths (at most 100000000 points in all), got 0"),
        id="batch-even-n-range",
    ),
    pytest.param(
        lambda: batch_table().evenly_spaced(spacing=-1.0),
        ValueError,
        esc("`spacing` must be positive, got -1.0"),
        id="batch-even-spacing-sign",
    ),
    pytest.param(
        lambda: batch_table().evenly_spaced(spacing=1e-9),
        ValueError,
        esc("`spacing` 1e-09 gives more than 100000000 points; use a larger one"),
        id="batch-even-spacing-small",
    ),
]

# Raise sites no public call can reach, keyed by "file: start of the message", with the reason.
UNREACHABLE = {
    "batch.py: `batch` path {} is too large for float64 arc lengths": (
        "as for arclength.py's check: the rate check before it keeps derivative coefficients "
        "within 1e150, so no squared speed overflows"
    ),
    "arclength.py: `spline` is too large for float64 arc lengths": (
        "the check before it keeps derivative coefficients within 1e150, so a squared speed "
        "is at most ~4e301 per coordinate and its sum overflows only past ~1e7 dimensions"
    ),
}


# Modules of src/hermite outside the library's API, whose errors this file does not audit.
NOT_AUDITED: dict[str, str] = {}


@pytest.mark.parametrize(("call", "error", "pattern"), CASES)
def test_error_is_raised_with_its_message(call, error, pattern):
    with pytest.raises(error, match=pattern) as caught:
        call()
    assert caught.type is error  # not a subclass, such as NumPy's AxisError


# -- the audit: every raise site in src/hermite is reached by some row ---------------------------


class Site(NamedTuple):
    file: str  # e.g. "spline.py"
    line: int
    text: str  # the message with "{}" for each formatted field
    template: str  # a regex for the whole message: literal text, ".*" for each field
    fragment: str  # the longest literal piece


def raise_sites() -> list[Site]:
    """Every ``raise ValueError(...)`` and ``raise TypeError(...)`` in the package's modules."""
    sites = []
    for path in sorted(SOURCE.glob("*.py")):
        if path.name in NOT_AUDITED:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call)):
                continue
            func = node.exc.func
            if not (isinstance(func, ast.Name) and func.id in {"ValueError", "TypeError"}):
                continue
            assert len(node.exc.args) == 1, f"{path.name}:{node.lineno}: one message expected"
            (message,) = node.exc.args
            parts = message.values if isinstance(message, ast.JoinedStr) else [message]
            literals = [
                part.value
                if isinstance(part, ast.Constant) and isinstance(part.value, str)
                else None
                for part in parts
            ]
            sites.append(
                Site(
                    file=path.name,
                    line=node.lineno,
                    text="".join("{}" if piece is None else piece for piece in literals),
                    template="".join(
                        ".*" if piece is None else re.escape(piece) for piece in literals
                    ),
                    fragment=max((piece for piece in literals if piece), key=len, default=""),
                )
            )
    return sites


def id_stem(row_id: str) -> str:
    return row_id.split("-", 1)[0]


def module_stem(file: str) -> str:
    return Path(file).stem.lstrip("_")


def run_rows() -> list[tuple[str, str, int, str]]:
    """(row id, file and line the exception was raised at, message) for every row."""
    raised = []
    for row in CASES:
        call, error, _ = row.values
        try:
            call()
        except error as exception:
            origin = traceback.extract_tb(exception.__traceback__)[-1]
            path = Path(origin.filename).resolve()
            file = path.name if path.parent == SOURCE else str(path)
            raised.append((row.id, file, origin.lineno, str(exception)))
        else:
            pytest.fail(f"{row.id}: nothing raised")
    return raised


def test_every_raise_site_is_covered():
    sites = raise_sites()
    assert len(sites) > 50, "the source scan found too few raise sites"
    unreachable = set()
    for key in UNREACHABLE:
        file, start = key.split(": ", 1)
        matches = [site for site in sites if site.file == file and site.text.startswith(start)]
        assert len(matches) == 1, f"UNREACHABLE entry {key!r} matches {len(matches)} sites"
        unreachable.add(matches[0])

    raised = run_rows()
    by_site: dict[tuple[str, int], list[str]] = {}
    for row_id, file, line, message in raised:
        assert module_stem(file) == id_stem(row_id), f"{row_id} raised in {file}:{line}"
        assert re.search(r"`\w+`", message), f"{row_id}: message names no argument: {message}"
        by_site.setdefault((file, line), []).append(message)

    site_lines = {(site.file, site.line) for site in sites}
    for site in sites:
        messages = by_site.get((site.file, site.line), [])
        if site in unreachable:
            assert not messages, f"{site.file}:{site.line} is listed as unreachable but was raised"
            continue
        assert messages, f"no row raises from {site.file}:{site.line}: {site.text!r}"
        assert len(site.fragment) >= 8, f"{site.file}:{site.line}: no literal text to check"
        assert any(site.fragment in message for message in messages)
        assert any(re.fullmatch(site.template, message, re.DOTALL) for message in messages), (
            f"{site.file}:{site.line}: no message has the wording {site.text!r}: {messages}"
        )
    stray = set(by_site) - site_lines
    assert not stray, f"rows raised from places that are not raise sites: {stray}"

    sites_per_module = Counter(module_stem(site.file) for site in sites if site not in unreachable)
    rows_per_module = Counter(id_stem(row.id) for row in CASES)
    for module, count in sites_per_module.items():
        assert rows_per_module[module] >= count, f"{module}: {count} sites, fewer rows"
