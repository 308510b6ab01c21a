"""SVG path data out (``HermiteSpline.to_svg_path``) and in (``hermite.svg.from_svg_path``).

Expected control points are written from the SVG specification's definitions in each test, and
arcs are checked against the specification's endpoint-to-centre conversion (implementation
notes F.6.5 and F.6.6) computed here, not against svgelements.
"""

from __future__ import annotations

import importlib
import io
import itertools
import math
import re
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hermite import ArcLengthTable, HermiteSpline, catmull_rom
from hermite._bezier import svg_number
from hermite.svg import from_svg_path, read_svg, to_svg_path

# The SVG 1.1 path grammar's number, written from the grammar (not from hermite's source).
SVG_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def controls(d: str, **options: float) -> list[tuple[np.ndarray, bool]]:
    return [(s.to_bezier(), s.closed) for s in from_svg_path(d, **options)]


def line(p0, p1) -> np.ndarray:
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    return np.array([p0 + k / 3.0 * (p1 - p0) for k in range(4)])


def quadratic(p0, q, p2, t) -> np.ndarray:
    p0, q, p2 = (np.asarray(p, float) for p in (p0, q, p2))
    t = np.asarray(t)[:, None]
    return (1 - t) ** 2 * p0 + 2 * t * (1 - t) * q + t**2 * p2


def one(d: str) -> HermiteSpline:
    (spline,) = from_svg_path(d)
    return spline


def random_spline(seed: int, n: int, closed: bool, scale: float) -> HermiteSpline:
    rng = np.random.default_rng(seed)
    n_segments = n if closed else n - 1
    points = rng.normal(size=(n, 2)) * scale
    tangents = rng.normal(size=(n_segments, 2, 2)) * scale
    return HermiteSpline(points, tangents, closed=closed)


# -- writing ------------------------------------------------------------------------------------


def test_path_data_of_a_known_spline():
    spline = HermiteSpline([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]], [[3, 3], [3, 0], [0, 3]])
    assert spline.to_svg_path() == "M 0 0 C 1 1 2 0 3 0 C 4 0 3 2 3 3"


def test_a_closed_spline_ends_with_z_after_a_c_per_segment():
    spline = catmull_rom([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]], closed=True)
    d = spline.to_svg_path()
    assert d.count("M") == 1
    assert d.count("C") == 3
    assert d.endswith(" Z")
    last = d.split("C")[-1].split()
    assert last[-3:] == ["0", "0", "Z"]  # the last cubic ends at the first point


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_numbers_parse_back_exactly_in_svg_grammar(value):
    text = svg_number(value)
    assert SVG_NUMBER.fullmatch(text), text
    assert float(text) == value
    assert math.copysign(1.0, float(text)) == math.copysign(1.0, value)


@pytest.mark.parametrize(
    ("value", "text"),
    [(1e-5, "0.00001"), (1e16, "10000000000000000"), (-0.0, "-0"), (0.1, "0.1"),
     (1.5e-300, "1.5e-300"), (2.5, "2.5"), (-7.0, "-7")],
)  # fmt: skip
def test_number_spellings(value, text):
    assert svg_number(value) == text


# -- round trips --------------------------------------------------------------------------------


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("seed", range(12))
def test_round_trip_gives_the_spline_back(seed, closed):
    scale = [1e-6, 1.0, 1e3, 1e7][seed % 4]
    spline = random_spline(seed, 2 + seed % 5, closed, scale)
    (back,) = from_svg_path(spline.to_svg_path())
    assert back.closed is closed
    np.testing.assert_array_equal(back.points, spline.points)  # bit for bit
    np.testing.assert_array_equal(back.to_bezier()[:, [0, 3]], spline.to_bezier()[:, [0, 3]])
    extent = np.abs(spline.to_bezier()).max()
    np.testing.assert_allclose(back.to_bezier(), spline.to_bezier(), rtol=0, atol=1e-12 * extent)
    np.testing.assert_allclose(
        back.segment_tangents, spline.segment_tangents, rtol=0, atol=1e-12 * extent
    )


def test_several_splines_in_one_d_come_back_in_order():
    splines = [random_spline(k, 3 + k, k % 2 == 1, 10.0) for k in range(4)]
    back = from_svg_path(to_svg_path(splines))
    assert [s.closed for s in back] == [s.closed for s in splines]
    for got, want in zip(back, splines, strict=True):
        np.testing.assert_array_equal(got.points, want.points)


def test_a_second_round_trip_is_the_identity_on_the_text():
    d = random_spline(3, 6, True, 100.0).to_svg_path()
    assert one(d).to_svg_path() == d


# -- every command, absolute and relative -------------------------------------------------------

P = [[1.0, 2.0], [4.0, 6.0]]


@pytest.mark.parametrize(
    "d",
    ["M 1 2 L 4 6", "m 1 2 l 3 4", "M 1 2 4 6", "m 1 2 3 4", "M1,2L4,6", "M1 2l3 4",
     "  M 1,2 , 4 ,6  ", "M1e0 .2e1L4 6"],
)  # fmt: skip
def test_lines(d):
    ((control, closed),) = controls(d)
    assert not closed
    np.testing.assert_allclose(control, [line(*P)], rtol=0, atol=1e-12)


def test_implicit_linetos_after_a_relative_moveto_are_relative():
    ((control, _),) = controls("m 1 2 3 4 1 1")
    np.testing.assert_allclose(control, [line([1, 2], [4, 6]), line([4, 6], [5, 7])], atol=1e-12)


@pytest.mark.parametrize(
    ("d", "ends"),
    [("M 1 2 H 5 V 7", [[1, 2], [5, 2], [5, 7]]), ("M 1 2 h 4 v 5", [[1, 2], [5, 2], [5, 7]]),
     ("M 1 2 H 5 6 V 0 -1", [[1, 2], [5, 2], [6, 2], [6, 0], [6, -1]]),
     ("M 1 2 h 4 1 v -2 -1", [[1, 2], [5, 2], [6, 2], [6, 0], [6, -1]])],
)  # fmt: skip
def test_horizontal_and_vertical_lines(d, ends):
    ((control, _),) = controls(d)
    expected = [line(a, b) for a, b in itertools.pairwise(ends)]
    np.testing.assert_allclose(control, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("d", ["M 1 2 C 3 4 5 6 7 8", "m 1 2 c 2 2 4 4 6 6", "M1 2C3,4,5,6,7,8"])
def test_cubics(d):
    ((control, _),) = controls(d)
    np.testing.assert_array_equal(control, [[[1, 2], [3, 4], [5, 6], [7, 8]]])


@pytest.mark.parametrize(
    ("d", "last"),
    [("M 0 0 C 1 1 2 1 3 0 S 5 1 6 0", [[3, 0], [4, -1], [5, 1], [6, 0]]),
     ("m 0 0 c 1 1 2 1 3 0 s 2 1 3 0", [[3, 0], [4, -1], [5, 1], [6, 0]]),
     ("M 0 0 C 1 1 2 1 3 0 s 2 1 3 0", [[3, 0], [4, -1], [5, 1], [6, 0]]),
     ("M 0 0 C 1 1 2 1 3 0 S 5 1 6 0 S 8 1 9 0", [[6, 0], [7, -1], [8, 1], [9, 0]]),
     ("M 0 0 C 1 1 2 1 3 0 S 5 1 6 0 8 1 9 0", [[6, 0], [7, -1], [8, 1], [9, 0]])],
)  # fmt: skip
def test_smooth_cubics_reflect_the_previous_cubic_handle(d, last):
    ((control, _),) = controls(d)
    np.testing.assert_allclose(control[-1], last, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("d", "start"),
    [("M 0 0 S 5 1 6 0", [0, 0]), ("M 0 0 Q 1 1 2 0 S 5 1 6 0", [2, 0]),
     ("M 0 0 L 2 0 S 5 1 6 0", [2, 0]), ("M 0 0 Q 1 1 2 0 s 3 1 4 0", [2, 0]),
     ("M 0 0 C 1 1 1 1 2 0 M 2 0 S 5 1 6 0", [2, 0]), ("M 0 0 A 1 1 0 0 1 2 0 S 5 1 6 0", [2, 0])],
)  # fmt: skip
def test_a_smooth_cubic_after_no_cubic_starts_at_the_current_point(d, start):
    # the specification: if the previous command was not C, c, S or s, the first control point
    # is the current point (svgelements would reflect a quadratic's control point here)
    last = controls(d)[-1][0][-1]
    np.testing.assert_allclose(last, [start, start, [5, 1], [6, 0]], rtol=0, atol=1e-12)


@pytest.mark.parametrize("d", ["M 1 2 Q 3 5 7 2", "m 1 2 q 2 3 6 0", "M1,2Q3,5,7,2"])
def test_quadratics_are_exact_cubics(d):
    spline = one(d)
    t = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(spline(t), quadratic([1, 2], [3, 5], [7, 2], t), atol=1e-12)


@pytest.mark.parametrize(
    "d", ["M 0 0 Q 1 2 2 0 T 4 0 T 6 0", "m 0 0 q 1 2 2 0 t 2 0 t 2 0", "M 0 0 Q 1 2 2 0 T 4 0 6 0"]
)
def test_smooth_quadratics_reflect_the_previous_control_point(d):
    spline = one(d)
    t = np.linspace(0.0, 1.0, 11)
    # controls: (1, 2); reflected about (2, 0): (3, -2); about (4, 0): (5, 2)
    for k, (p0, q, p2) in enumerate([([0, 0], [1, 2], [2, 0]), ([2, 0], [3, -2], [4, 0]),
                                      ([4, 0], [5, 2], [6, 0])]):  # fmt: skip
        np.testing.assert_allclose(spline(k + t), quadratic(p0, q, p2, t), atol=1e-12)


@pytest.mark.parametrize("d", ["M 0 0 C 1 1 2 1 3 0 T 5 2", "M 0 0 L 3 0 T 5 2", "M 3 0 T 5 2"])
def test_a_smooth_quadratic_after_no_quadratic_is_a_line(d):
    # its control point is the current point: the quadratic from (3, 0) to (5, 2) is straight
    last = controls(d)[0][0][-1]
    t = np.linspace(0.0, 1.0, 11)
    spline = HermiteSpline.from_bezier([last])
    np.testing.assert_allclose(spline(t), quadratic([3, 0], [3, 0], [5, 2], t), atol=1e-12)


@pytest.mark.parametrize("d", ["M 0 0 L 4 0 L 4 3 Z", "m 0 0 l 4 0 l 0 3 z", "M0 0 4 0 4 3z"])
def test_z_closes_with_a_line_back(d):
    ((control, closed),) = controls(d)
    assert closed
    expected = [line([0, 0], [4, 0]), line([4, 0], [4, 3]), line([4, 3], [0, 0])]
    np.testing.assert_allclose(control, expected, rtol=0, atol=1e-12)


def test_z_at_the_first_point_adds_no_segment():
    ((control, closed),) = controls("M 0 0 L 4 0 L 4 3 L 0 0 Z")
    assert closed
    assert control.shape == (3, 4, 2)


def test_after_z_the_next_subpath_starts_at_the_first_point():
    (_, c1), (second, c2), (third, c3) = controls("M 1 1 l 3 0 l 0 3 z l 2 -1 z m 1 1 l 0 5")
    assert (c1, c2, c3) == (True, True, False)
    np.testing.assert_allclose(second[0], line([1, 1], [3, 0]), atol=1e-12)
    np.testing.assert_allclose(third, [line([2, 2], [2, 7])], atol=1e-12)


def test_a_closed_loop_of_one_curve_is_split_at_its_middle():
    (spline,) = from_svg_path("M 0 0 C 3 3 -3 3 0 0 Z")
    assert spline.closed
    assert spline.n_segments == 2
    cubic = HermiteSpline.from_bezier([[[0, 0], [3, 3], [-3, 3], [0, 0]]])
    u = np.linspace(0.0, 2.0, 21)
    np.testing.assert_allclose(spline(u), cubic(u / 2), atol=1e-12)


# -- elliptical arcs ----------------------------------------------------------------------------


def arc_centre(x1, y1, rx, ry, phi_degrees, large, sweep, x2, y2):
    """The specification's F.6.5 endpoint-to-centre conversion with F.6.6's radius rules."""
    rx, ry, phi = abs(rx), abs(ry), math.radians(phi_degrees % 360)
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = (x1 - x2) / 2, (y1 - y2) / 2
    x1p, y1p = c * dx + s * dy, -s * dx + c * dy
    scale = x1p**2 / rx**2 + y1p**2 / ry**2
    if scale > 1:
        rx, ry = rx * math.sqrt(scale), ry * math.sqrt(scale)
    numerator = max(0.0, rx**2 * ry**2 - rx**2 * y1p**2 - ry**2 * x1p**2)
    root = math.sqrt(numerator / (rx**2 * y1p**2 + ry**2 * x1p**2))
    root = -root if large == sweep else root
    cxp, cyp = root * rx * y1p / ry, -root * ry * x1p / rx
    cx, cy = c * cxp - s * cyp + (x1 + x2) / 2, s * cxp + c * cyp + (y1 + y2) / 2

    def angle(ux, uy, vx, vy):
        return math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)

    theta1 = angle(1, 0, (x1p - cxp) / rx, (y1p - cyp) / ry)
    delta = angle((x1p - cxp) / rx, (y1p - cyp) / ry, (-x1p - cxp) / rx, (-y1p - cyp) / ry)
    if not sweep and delta > 0:
        delta -= 2 * math.pi
    elif sweep and delta < 0:
        delta += 2 * math.pi

    def point(theta):
        theta = np.asarray(theta)
        ex, ey = rx * np.cos(theta), ry * np.sin(theta)
        return np.stack([c * ex - s * ey + cx, s * ex + c * ey + cy], axis=-1)

    return point, theta1, delta


def distance_to_arc(points, point, theta1, delta):
    """Each point's distance to the arc: the nearest of a fine grid of the arc's angle, then a
    golden-section search around it (the distance is unimodal that close to the arc)."""
    grid = theta1 + delta * np.linspace(0.0, 1.0, 2001)
    on_arc = point(grid)
    nearest = np.concatenate([
        np.argmin(np.linalg.norm(chunk[:, None] - on_arc[None], axis=-1), axis=1)
        for chunk in np.array_split(points, max(1, len(points) // 200))
    ])  # fmt: skip
    low_end, high_end = min(theta1, theta1 + delta), max(theta1, theta1 + delta)
    step = abs(delta) / 2000
    low = np.maximum(low_end, grid[nearest] - step)
    high = np.minimum(high_end, grid[nearest] + step)

    def gap(theta):
        return np.linalg.norm(point(theta) - points, axis=-1)

    ratio = (math.sqrt(5) - 1) / 2
    for _ in range(80):
        a, b = high - ratio * (high - low), low + ratio * (high - low)
        left = gap(a) < gap(b)
        high = np.where(left, b, high)
        low = np.where(left, low, a)
    return gap((low + high) / 2)


ARCS = [
    (0.0, 0.0, 5, 5, 0, 0, 1, 10, 0),  # half circle, sweep 1
    (0.0, 0.0, 5, 5, 0, 1, 0, 10, 0),  # the other half
    (0.0, 0.0, 5, 3, 30, 0, 1, 4, 2),  # small arc of a rotated ellipse
    (0.0, 0.0, 5, 3, 30, 1, 1, 4, 2),  # its large arc
    (0.0, 0.0, 5, 3, 30, 1, 0, 4, 2),
    (0.0, 0.0, 5, 3, 30, 0, 0, 4, 2),
    (10.0, -3.0, 40, 7, -75, 1, 0, 12, 2),  # a thin ellipse, nearly all of it
    (0.0, 0.0, 1, 1, 0, 0, 1, 10, 0),  # radii too small: scaled up to a half circle
    (0.0, 0.0, 2, 1, 45, 1, 1, 30, 40),  # too small, rotated
    (3.0, 4.0, 200, 100, 10, 0, 1, 5, 4.5),  # a shallow piece of a large ellipse
]


@pytest.mark.parametrize("tolerance", [1e-2, 1e-6])
@pytest.mark.parametrize("case", ARCS)
def test_arcs_are_within_the_tolerance(case, tolerance):
    x1, y1, rx, ry, phi, large, sweep, x2, y2 = case
    d = f"M {x1} {y1} A {rx} {ry} {phi} {large} {sweep} {x2} {y2}"
    (spline,) = from_svg_path(d, arc_tolerance=tolerance)
    point, theta1, delta = arc_centre(x1, y1, rx, ry, phi, large, sweep, x2, y2)
    np.testing.assert_array_equal(spline(0.0), [x1, y1])
    np.testing.assert_array_equal(spline(float(spline.n_segments)), [x2, y2])
    u = np.linspace(0.0, spline.n_segments, 40 * spline.n_segments + 1)
    samples = spline(u)
    assert distance_to_arc(samples, point, theta1, delta).max() <= tolerance
    # and the curve covers the arc: its middle is near a sample (within tolerance and spacing)
    spacing = np.linalg.norm(np.diff(samples, axis=0), axis=1).max()
    gap = np.linalg.norm(samples - point(theta1 + delta / 2), axis=1).min()
    assert gap <= tolerance + spacing


def test_relative_arcs_match_absolute_ones():
    absolute = controls("M 2 3 A 5 3 30 0 1 6 5")
    relative = controls("m 2 3 a 5 3 30 0 1 4 2")
    np.testing.assert_allclose(relative[0][0], absolute[0][0], rtol=0, atol=1e-12)


def test_a_tighter_tolerance_takes_more_cubics():
    d = "M 0 0 A 50 30 0 1 1 40 20"
    coarse, default, fine = (
        from_svg_path(d, arc_tolerance=t)[0].n_segments for t in (1e-1, 1e-6, 1e-9)
    )
    assert one(d).n_segments == default
    assert coarse < default < fine


def test_the_fewest_equal_pieces_are_used():
    # one piece fewer than chosen misses the tolerance (measured here, independently)
    from svgelements import Path

    from hermite.svg import _arc_pieces

    d, tolerance = "M 0 0 A 5 3 30 1 1 4 2", 1e-4
    n = from_svg_path(d, arc_tolerance=tolerance)[0].n_segments
    fewer = HermiteSpline.from_bezier(_arc_pieces(list(Path(d))[1], n - 1))
    point, theta1, delta = arc_centre(0, 0, 5, 3, 30, 1, 1, 4, 2)
    u = np.linspace(0.0, n - 1, 60 * (n - 1) + 1)
    assert distance_to_arc(fewer(u), point, theta1, delta).max() > tolerance


@pytest.mark.parametrize(
    ("d", "same_as"),
    [("M 0 0 A -5 -3 30 0 1 4 2", "M 0 0 A 5 3 30 0 1 4 2"),  # negative radii: their size
     ("M 0 0 A 5 3 390 0 1 4 2", "M 0 0 A 5 3 30 0 1 4 2"),  # rotation modulo 360
     ("M 0 0 A 5 3 -330 0 1 4 2", "M 0 0 A 5 3 30 0 1 4 2"),
     ("M 0 0 A 1 1 0 1 1 10 0", "M 0 0 A 1 1 0 0 1 10 0")],  # scaled up: large flag moot
)  # fmt: skip
def test_out_of_range_arc_parameters(d, same_as):
    (got, _), (want, _) = controls(d)[0], controls(same_as)[0]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "d", ["M 1 2 A 0 3 0 0 1 7 5", "M 1 2 A 3 0 0 0 1 7 5", "M 1 2 a 0 0 0 1 1 6 3"]
)
def test_a_zero_radius_makes_a_line(d):
    ((control, _),) = controls(d)
    np.testing.assert_allclose(control, [line([1, 2], [7, 5])], rtol=0, atol=1e-12)


def test_an_arc_to_its_own_start_is_left_out():
    assert from_svg_path("M 1 1 A 5 5 0 0 1 1 1") == []
    ((control, _),) = controls("M 0 0 L 1 0 A 5 5 0 1 1 1 0 L 2 0")
    np.testing.assert_allclose(control, [line([0, 0], [1, 0]), line([1, 0], [2, 0])], atol=1e-12)


# -- degenerate input ---------------------------------------------------------------------------


@pytest.mark.parametrize("d", ["", "   \n\t", "M 1 2", "m 1 2 Z", "M 1 2 M 3 4", "M 0 0 z z"])
def test_path_data_that_draws_nothing_gives_no_spline(d):
    assert from_svg_path(d) == []


def test_zero_length_segments_are_kept():
    (spline,) = from_svg_path("M 0 0 L 0 0")
    np.testing.assert_array_equal(spline.points, [[0, 0], [0, 0]])
    np.testing.assert_array_equal(spline.segment_tangents, np.zeros((1, 2, 2)))
    (repeated,) = from_svg_path("M 0 0 L 1 1 L 1 1 L 2 0")
    assert repeated.n_segments == 3
    np.testing.assert_array_equal(repeated.points[1], repeated.points[2])
    assert ArcLengthTable(repeated).length == pytest.approx(2 * math.sqrt(2), rel=1e-9)


def test_out_of_range_goes_to_the_splines():
    (spline,) = from_svg_path("M 0 0 L 1 0", out_of_range="clamp")
    assert spline.out_of_range == "clamp"
    np.testing.assert_array_equal(spline(2.0), [1.0, 0.0])


# -- malformed path data: the index of the first error ------------------------------------------


@pytest.mark.parametrize(
    ("d", "index", "problem"),
    [("M 0 0 L 1 2 x 3", 12, "expected a command letter"),
     ("M 0 0 L 1 2 garbage", 12, "expected a command letter"),  # svgelements stops quietly
     ("L 1 1", 0, "path data must begin with a moveto"),
     ("  C 1 1 2 2 3 3", 2, "path data must begin with a moveto"),
     ("M 0", 3, "expected a number for 'M', got the end"),
     ("M 0 0 L 1 2 3", 13, "expected a number for 'L', got the end"),
     ("M 0 0 A 1 1 0 2 0 5 5", 14, "expected a flag (0 or 1) for 'A'"),
     ("M 0 0 a 1 1 0 0 1 5", 19, "expected a number for 'a'"),
     ("M0,0 L1,", 8, "expected a number for 'L'"),
     ("M,0 0", 1, "expected a number for 'M', got ','"),
     ("M 0 0 L 1 2, L 3 4", 13, "expected a number after ','"),
     ("M 0 0 Z 5", 8, "expected a command letter"),
     ("M 0 0 L 1.5e 2", 11, "expected a number for 'L', got 'e'"),
     ("M 0 0 h", 7, "expected a number for 'h', got the end"),
     ("M 0 0 V", 7, "expected a number for 'V'"),
     ("M\u00a00 0", 1, "expected a number for 'M'"),  # no-break space is no SVG white space
     ("M 0 0 L 1e999 0", 8, "'1e999' is outside the float64 range")],
)  # fmt: skip
def test_malformed_path_data_names_the_index(d, index, problem):
    with pytest.raises(ValueError, match=re.escape(f"at index {index}: {problem}")):
        from_svg_path(d)


# -- the optional extra -------------------------------------------------------------------------


def test_without_svgelements_the_import_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "svgelements", None)  # import svgelements -> ImportError
    monkeypatch.delitem(sys.modules, "hermite.svg")
    with pytest.raises(ImportError, match=re.escape("pip install 'hermite[svg]'")):
        importlib.import_module("hermite.svg")


def test_writing_needs_no_svgelements(monkeypatch):
    monkeypatch.setitem(sys.modules, "svgelements", None)
    assert catmull_rom([[0.0, 0.0], [1.0, 1.0]]).to_svg_path().startswith("M 0 0 C")


# -- whole files --------------------------------------------------------------------------------


def test_a_file_s_paths_with_their_transforms_and_units(tmp_path):
    file = tmp_path / "drawing.svg"
    file.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="4in" height="2in" viewBox="0 0 192 96">'
        '<g transform="translate(10 20)"><path id="wave" d="M 0 0 L 10 0 L 10 5 Z" '
        'transform="scale(2 3)"/><rect x="1" y="2" width="3" height="4"/></g>'
        '<path d="M 5 5 C 6 5 7 6 7 7"/><defs><path id="hidden" d="M 0 0 L 1 1"/></defs></svg>'
    )
    wave, plain = read_svg(file)
    assert (wave.id, plain.id) == ("wave", None)
    k = 2.0  # 4 inches (384 CSS pixels) over 192 user units
    (loop,) = wave.splines
    assert loop.closed
    expected = [[10 * k, 20 * k], [30 * k, 20 * k], [30 * k, 35 * k]]  # scale, translate, viewBox
    np.testing.assert_allclose(loop.points, expected, rtol=1e-14)
    np.testing.assert_allclose(loop.segment_tangents[0], [[20 * k, 0], [20 * k, 0]], rtol=1e-14)
    (curve,) = plain.splines
    np.testing.assert_allclose(
        curve.to_bezier()[0], k * np.array([[5, 5], [6, 5], [7, 6], [7, 7]]), rtol=1e-14
    )


@pytest.mark.parametrize("scale", [0.01, 1.0, 250.0])
def test_arc_tolerance_holds_in_the_file_s_pixels(scale):
    text = (
        f'<svg xmlns="http://www.w3.org/2000/svg"><path transform="scale({scale})" '
        'd="M 0 0 A 5 3 30 1 1 4 2"/></svg>'
    )
    ((_, (spline,)),) = read_svg(io.StringIO(text), arc_tolerance=1e-3)
    point, theta1, delta = arc_centre(0, 0, 5 * scale, 3 * scale, 30, 1, 1, 4 * scale, 2 * scale)
    u = np.linspace(0.0, spline.n_segments, 40 * spline.n_segments + 1)
    assert distance_to_arc(spline(u), point, theta1, delta).max() <= 1e-3


def test_a_malformed_path_in_a_file_is_named():
    text = '<svg xmlns="http://www.w3.org/2000/svg"><path id="bad" d="M 0 0 L 1"/></svg>'
    with pytest.raises(ValueError, match=re.escape("<path id='bad'> that fails: `d` is not")):
        read_svg(io.StringIO(text))


def test_millimetres_are_svgelements_0_0393701_inch():
    # CSS: 25.4 mm = 1 in = 96 px; svgelements rounds an mm to 0.0393701 in (5.4e-7 too much)
    text = (
        '<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" '
        'viewBox="0 0 100 50"><path d="M 0 0 L 10 0"/></svg>'
    )
    ((_, (spline,)),) = read_svg(io.StringIO(text))
    np.testing.assert_allclose(spline.points[1], [10 * 96 / 25.4, 0], rtol=6e-7)
    np.testing.assert_array_equal(spline.points[1], [10 * 96 * 0.0393701, 0])
