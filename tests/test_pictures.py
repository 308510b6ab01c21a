"""The notebook pictures (``_repr_svg_``): valid SVG, the curve where it should be, the numbers.

Ground truth, none of it taken from :mod:`hermite._pictures`:

* the documents are parsed by ``xml.etree.ElementTree``, an XML parser;
* the curve's samples are the spline's own values (``spline(u)``, ``table.sample_by_distance``),
  and the fit is an affine map, so a straight curve must give collinear pixels and a uniformly
  scaled curve (1e-300, 1e300) the same pixels as at scale 1;
* the isometric view from ``(1, -1, 1)`` with ``z`` up is checked on the coordinate axes by
  hand: ``z`` straight up, ``x`` down to the right and ``y`` up to the right, both at 30 degrees;
* the text is compared with numbers computed here (``f"{table.length:.4g}"``, counts).

Pixel coordinates are written with two decimals, so pixel comparisons allow 0.006.
"""

from __future__ import annotations

import math
import types
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from hermite import ArcLengthTable, FrameTable, HermiteSpline, catmull_rom
from hermite._pictures import curve_picture, distance_marks, parameter_grid, spline_picture

SVG = "{http://www.w3.org/2000/svg}"
WIDTH, HEIGHT = 420.0, 240.0
PANEL = (8.0, 8.0, 232.0, 232.0)
INNER = (20.0, 20.0, 220.0, 220.0)  # the panel less its 12-pixel margin
PIXEL = 0.006  # two decimals written
# a straight polyline: each written point is within 0.005 sqrt(2) of the exact one, and the line
# through the rounded first and last points moves by as much again
LINE = 2 * 0.005 * math.sqrt(2.0) + 1e-9
HELIX = [[math.cos(a), math.sin(a), 0.2 * a] for a in np.linspace(0.0, 6.0, 13)]
LOOP2D = [[0.0, 0.0], [3.0, 1.0], [4.0, 3.0], [1.0, 4.0], [-1.0, 2.0]]


def parse(svg: str) -> ET.Element:
    assert isinstance(svg, str)  # IPython's convention: _repr_svg_ returns the document
    root = ET.fromstring(svg)
    assert root.tag == f"{SVG}svg"
    assert (root.get("width"), root.get("height")) == ("420", "240")
    assert root.get("viewBox") == "0 0 420 240"
    assert "nan" not in svg.lower()
    return root


def polyline(root: ET.Element) -> np.ndarray:
    (curve,) = [e for e in root.iter(f"{SVG}polyline") if e.get("class") == "curve"]
    text = curve.get("points", "").split()
    pixels = np.array([[float(v) for v in pair.split(",")] for pair in text]).reshape(-1, 2)
    assert np.isfinite(pixels).all()
    assert (pixels >= 0.0).all()
    assert (pixels[:, 0] <= WIDTH).all()
    assert (pixels[:, 1] <= HEIGHT).all()
    return pixels


def marks(root: ET.Element) -> np.ndarray:
    circles = list(root.iter(f"{SVG}circle"))
    return np.array([[float(c.get("cx", "")), float(c.get("cy", ""))] for c in circles]).reshape(
        -1, 2
    )


def texts(root: ET.Element) -> list[str]:
    (facts,) = [g for g in root.iter(f"{SVG}g") if g.get("class") == "facts"]
    return [t.text or "" for t in facts.iter(f"{SVG}text")]


def inside(pixels: np.ndarray, box: tuple[float, float, float, float], slack=PIXEL) -> bool:
    left, top, right, bottom = box
    x, y = pixels[:, 0], pixels[:, 1]
    return bool(
        (x >= left - slack).all()
        and (x <= right + slack).all()
        and (y >= top - slack).all()
        and (y <= bottom + slack).all()
    )


def collinear(pixels: np.ndarray) -> float:
    """Largest distance in pixels of the pixels from the line through the first and last."""
    direction = pixels[-1] - pixels[0]
    offsets = pixels - pixels[0]
    cross = offsets[:, 0] * direction[1] - offsets[:, 1] * direction[0]
    return float(np.abs(cross).max() / np.linalg.norm(direction))


# -- the three objects -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("points", "closed", "dim_text", "caption"),
    [
        ([[0.0], [2.0], [1.0], [3.0]], False, "dim 1", "value against u"),
        (LOOP2D, True, "dim 2", None),
        (LOOP2D, False, "dim 2", None),
        (HELIX, False, "dim 3", "isometric view, z up"),
        (HELIX, True, "dim 3", "isometric view, z up"),
        (np.eye(4).tolist(), False, "dim 4", "isometric: x, y, z of 4"),
    ],
)
def test_a_spline_draws_its_samples_knots_and_numbers(points, closed, dim_text, caption):
    spline = catmull_rom(points, closed=closed)
    root = parse(spline._repr_svg_())
    pixels = polyline(root)
    assert pixels.shape == (32 * spline.n_segments + 1, 2)
    assert inside(pixels, INNER)
    dots = marks(root)
    assert dots.shape == (len(points), 2)
    # the dots are the knots: the samples at u = 0, 1, 2, ...
    np.testing.assert_allclose(dots, pixels[: 32 * len(points) : 32], atol=PIXEL)
    if closed:  # the loop's last sample is its first point again
        np.testing.assert_allclose(pixels[-1], pixels[0], atol=PIXEL)
    widths = np.ptp(np.asarray(points, dtype=float), axis=0)
    lines = texts(root)
    expected = [
        "HermiteSpline",
        f"points {len(points)}",
        f"segments {spline.n_segments}",
        dim_text,
        f"closed {closed}",
        "extent " + " x ".join(f"{w:.4g}" for w in widths),
    ]
    assert lines[: len(expected)] == expected
    if caption is not None:
        assert caption in lines


def test_a_table_draws_equal_distances_and_its_numbers():
    table = ArcLengthTable(catmull_rom(HELIX))
    root = parse(table._repr_svg_())
    pixels = polyline(root)
    assert pixels.shape == (241, 2)
    assert inside(pixels, INNER)
    assert marks(root).shape == (13, 2)  # every 20th of 241 samples: 1/12 of the length apart
    lines = texts(root)
    assert lines[:5] == [
        "ArcLengthTable",
        f"length {table.length:.4g}",
        "certified, tolerance 1e-10",
        f"intervals {table.n_intervals}",
        lines[4],
    ]
    assert lines[4].startswith("bytes ")
    assert int(lines[4].split()[1]) >= table.interval_distances.nbytes


def test_a_chord_table_says_so():
    table = ArcLengthTable(catmull_rom(LOOP2D, closed=True), samples_per_segment=8)
    root = parse(table._repr_svg_())
    assert "8 chords per segment" in texts(root)
    assert marks(root).shape == (12, 2)  # a loop's end is its start: not marked twice
    assert polyline(root).shape == (241, 2)


def test_the_table_picture_samples_by_distance():
    # a straight line with uneven knots: equal distances are equal steps on the picture
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 1.0], [4.0, 4.0]]))
    pixels = polyline(parse(table._repr_svg_()))
    steps = np.linalg.norm(np.diff(pixels, axis=0), axis=1)
    np.testing.assert_allclose(steps, steps.mean(), atol=2 * PIXEL)
    assert collinear(pixels) < LINE


@pytest.mark.parametrize("mode", ["rotation_minimizing", "frenet", "up_vector"])
def test_frames_draw_their_normals_and_numbers(mode):
    frames = FrameTable(ArcLengthTable(catmull_rom(HELIX)), mode=mode)
    root = parse(frames._repr_svg_())
    pixels = polyline(root)
    assert pixels.shape == (241, 2)
    assert inside(pixels, (36.0, 36.0, 204.0, 204.0))  # the margin grows by an arrow
    (arrows,) = [e for e in root.iter(f"{SVG}path") if e.get("class") == "arrows"]
    assert arrows.get("d", "").count("M") == 13
    lines = texts(root)
    size = frames.node_distances.size
    count = f"nodes {size}" if mode != "rotation_minimizing" else lines[2]
    assert lines[:4] == ["FrameTable", f"mode {mode}", count, f"length {frames.table.length:.4g}"]
    if mode == "rotation_minimizing":
        assert count.startswith("pieces ")


def test_up_vector_normals_on_a_flat_curve_point_straight_up():
    # the normals are +z; the isometric view shows z straight up at sqrt(2/3) of its length
    flat = [[0.0, 0.0, 0.0], [2.0, 1.0, 0.0], [4.0, 0.0, 0.0], [5.0, 2.0, 0.0]]
    frames = FrameTable(ArcLengthTable(catmull_rom(flat)), mode="up_vector")
    root = parse(frames._repr_svg_())
    (arrows,) = [e for e in root.iter(f"{SVG}path") if e.get("class") == "arrows"]
    moves = [part for part in arrows.get("d", "").split("M") if part]
    ends = np.array([[float(v) for v in m.replace("L", ",").split(",")] for m in moves])
    np.testing.assert_allclose(ends[:, 2] - ends[:, 0], 0.0, atol=2 * PIXEL)
    np.testing.assert_allclose(ends[:, 3] - ends[:, 1], -16.0 * math.sqrt(2.0 / 3.0), atol=0.02)
    np.testing.assert_allclose(ends[:, :2], marks(root), atol=PIXEL)


# -- the fit and the view: ground truth --------------------------------------------------------


def test_a_straight_2d_line_is_a_straight_polyline_with_its_slope():
    spline = catmull_rom([[0.0, 0.0], [1.0, 2.0], [1.5, 3.0], [3.0, 6.0]])
    pixels = polyline(parse(spline._repr_svg_()))
    assert collinear(pixels) < LINE
    run, rise = pixels[-1] - pixels[0]
    assert rise == pytest.approx(-2.0 * run, abs=2 * PIXEL)  # y up: the picture's y flipped
    # fitted with the aspect kept: the longer side (y) fills the inner box, centred
    assert (pixels[:, 1].min(), pixels[:, 1].max()) == pytest.approx((20.0, 220.0), abs=PIXEL)
    assert (pixels[:, 0].min(), pixels[:, 0].max()) == pytest.approx((70.0, 170.0), abs=PIXEL)


@pytest.mark.parametrize(
    ("axis", "direction"),
    [
        (0, (math.cos(math.pi / 6), math.sin(math.pi / 6))),  # x: down to the right (y down)
        (1, (math.cos(math.pi / 6), -math.sin(math.pi / 6))),  # y: up to the right
        (2, (0.0, -1.0)),  # z: straight up
    ],
)
def test_the_isometric_view_of_the_axes(axis, direction):
    ends = np.zeros((2, 3))
    ends[1, axis] = 1.0
    spline = HermiteSpline(ends, np.tile(ends[1], (2, 1)))
    pixels = polyline(parse(spline._repr_svg_()))
    assert collinear(pixels) < LINE
    step = pixels[-1] - pixels[0]
    np.testing.assert_allclose(step / np.linalg.norm(step), direction, atol=1e-4)


def test_a_3d_line_stays_straight_and_the_picture_keeps_its_proportions():
    line = [[0.0, 0.0, 0.0], [1.0, 2.0, -3.0], [2.0, 4.0, -6.0]]
    pixels = polyline(parse(catmull_rom(line)._repr_svg_()))
    assert collinear(pixels) < LINE
    # a square of side 1 in the xz plane: projected widths sqrt(1/2) across, up to sqrt(3/2)
    square = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
    spline = HermiteSpline(square, np.zeros((4, 2, 3)), closed=True)
    dots = marks(parse(spline._repr_svg_()))
    across = dots[1] - dots[0]
    up = dots[3] - dots[0]
    # |P(x axis)| = |(1/sqrt2, -1/sqrt6)| = sqrt(2/3) = |P(z axis)|: equal lengths on the picture
    assert np.linalg.norm(up) / np.linalg.norm(across) == pytest.approx(1.0, rel=3e-4)
    assert abs(across @ up) / (np.linalg.norm(across) * np.linalg.norm(up)) == pytest.approx(
        0.5, abs=3e-4
    )  # the x and z axes meet at 60 degrees on the picture


def test_a_1d_spline_is_a_graph_against_u():
    values = [[0.0], [2.0], [1.0], [3.0]]
    spline = catmull_rom(values)
    pixels = polyline(parse(spline._repr_svg_()))
    np.testing.assert_allclose(np.diff(pixels[:, 0]), 200.0 / 96, atol=2 * PIXEL)  # u steps
    assert (pixels[0, 0], pixels[-1, 0]) == pytest.approx((20.0, 220.0), abs=PIXEL)
    u = np.linspace(0.0, 3.0, 97)
    samples = spline(u)[:, 0]
    low, high = samples.min(), samples.max()
    expected = 220.0 - (samples - low) / (high - low) * 200.0  # each axis fitted on its own
    np.testing.assert_allclose(pixels[:, 1], expected, atol=PIXEL)


def test_a_1d_curve_with_knots_is_drawn_against_x():
    # a stand-in with the attributes a spline with knots has: the parameter axis is x
    spline = catmull_rom([[0.0], [1.0], [0.0]])
    stand_in = types.SimpleNamespace(
        points=spline.points,
        coefficients=spline.coefficients,
        closed=False,
        knots=np.array([0.0, 3.0, 4.0]),
    )
    root = parse(spline_picture(stand_in))
    assert "value against x" in texts(root)
    np.testing.assert_allclose(marks(root)[:, 0], [20.0, 170.0, 220.0], atol=PIXEL)


# -- degenerate and extreme curves ---------------------------------------------------------------


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_equal_points_sit_at_the_centre(dim):
    point = np.full((2, dim), 7.5)
    spline = HermiteSpline(point, np.zeros((2, dim)))
    root = parse(spline._repr_svg_())
    pixels = polyline(root)
    centre = [120.0, 120.0] if dim > 1 else None
    if centre is not None:
        np.testing.assert_allclose(pixels, np.tile(centre, (pixels.shape[0], 1)), atol=PIXEL)
    else:  # a constant graph: the value's axis has no extent, u still runs across
        np.testing.assert_allclose(pixels[:, 1], 120.0, atol=PIXEL)
    assert ("extent " + " x ".join(["0"] * dim)) in texts(root)
    table = ArcLengthTable(spline)
    table_pixels = polyline(parse(table._repr_svg_()))
    assert table_pixels.shape == (241, 2)
    assert "length 0" in texts(parse(table._repr_svg_()))


@pytest.mark.parametrize("scale", [1e-300, 1e-150, 1e150, 1e300])
@pytest.mark.parametrize("points", [LOOP2D, HELIX])
def test_any_scale_draws_the_same_picture(points, scale):
    unit = polyline(parse(catmull_rom(points)._repr_svg_()))
    scaled = catmull_rom(np.asarray(points) * scale)
    pixels = polyline(parse(scaled._repr_svg_()))
    np.testing.assert_allclose(pixels, unit, atol=2 * PIXEL)


def test_extreme_coordinates_given_directly():
    # near float64's limits, subnormal, and off-centre: a spread of 1e-12 of the magnitude is
    # about 9000 ulps, so its 200 pixels come out to 200 / 9000 = 0.02 pixels
    for curve, slack in (
        (np.array([[-1.7e308, 1.7e308], [1.7e308, -1.7e308], [0.0, 0.0]]), PIXEL),
        (np.array([[5e-324, 0.0], [0.0, 1e-320], [2e-320, 3e-320]]), PIXEL),
        (np.array([[1e300, 1e300], [1e300, 1e300 * (1 + 1e-12)]]), 0.03),
        (np.array([[1.7e308, -1.7e308, 1.7e308], [-1.7e308, 1.7e308, 0.0]]), PIXEL),
        (np.array([[1.7e308], [-1.7e308]]), PIXEL),
    ):
        root = parse(curve_picture("t", [], curve, np.arange(len(curve), dtype=float)))
        pixels = polyline(root)
        assert inside(pixels, INNER, slack)
        assert np.ptp(pixels, axis=0).max() == pytest.approx(200.0, abs=2 * slack)


def test_samples_that_are_not_finite_are_left_out():
    curve = np.array([[0.0, 0.0], [np.nan, 1.0], [1.0, np.inf], [2.0, 2.0]])
    root = parse(curve_picture("t", ["x"], curve, np.arange(4.0), marks=np.array([0, 1, 3])))
    assert polyline(root).shape == (2, 2)
    assert marks(root).shape == (2, 2)
    empty = parse(curve_picture("t", [], np.full((3, 2), np.nan), np.arange(3.0)))
    assert polyline(empty).shape == (0, 2)


def test_many_segments_keep_the_picture_small():
    spline = catmull_rom(np.stack([np.arange(3000.0), np.sin(np.arange(3000.0))], axis=1))
    root = parse(spline._repr_svg_())
    assert polyline(root).shape == (1025, 2)
    assert marks(root).shape == (0, 2)  # 3000 knots: too many to draw
    u, knots = parameter_grid(300, 301)
    assert u.size == 3 * 300 + 1
    assert knots.size == 0  # more than 256
    u, knots = parameter_grid(200, 200)
    np.testing.assert_array_equal(u[knots], np.arange(200.0))


def test_distance_marks():
    np.testing.assert_array_equal(distance_marks(False), np.arange(0, 241, 20))
    np.testing.assert_array_equal(distance_marks(True), np.arange(0, 240, 20))


# -- text ----------------------------------------------------------------------------------------


def test_text_is_escaped_and_always_parses():
    title = 'a<b & "c" > d\x00\x1b'
    root = parse(curve_picture(title, ["<tspan>", "&amp;"], np.eye(2), np.arange(2.0)))
    assert texts(root)[:3] == ['a<b & "c" > d\ufffd\ufffd', "<tspan>", "&amp;"]
    assert root.find(f"{SVG}title") is not None
    long = "x" * 40
    assert texts(parse(curve_picture(long, [], np.eye(2), np.arange(2.0))))[0] == "x" * 26 + "…"


def test_numbers_are_short():
    spline = catmull_rom([[0.0, 0.0], [math.pi, 1.0 / 3.0]])
    assert "extent 3.142 x 0.3333" in texts(parse(spline._repr_svg_()))


# -- plain repr unchanged, pictures deterministic ------------------------------------------------


def test_plain_repr_is_unchanged():
    spline = catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1.0, 0.0]])
    assert repr(spline) == "HermiteSpline(n_points=3, dim=3, n_segments=2, closed=False)"
    table = ArcLengthTable(spline, samples_per_segment=4)
    assert repr(table) == (
        f"ArcLengthTable({spline!r}, samples_per_segment=4, length={table.length!r}, "
        f"n_intervals={table.n_intervals})"
    )
    frames = FrameTable(table, mode="up_vector")
    nodes = frames.node_distances.size
    assert repr(frames) == f"FrameTable({table!r}, mode='up_vector', nodes={nodes}, holonomy=0.0)"
    assert "<svg" not in repr(frames)
    assert str(spline) == repr(spline)


def test_pictures_are_deterministic():
    frames = FrameTable(ArcLengthTable(catmull_rom(HELIX, closed=True)))
    assert frames._repr_svg_() == frames._repr_svg_()
    again = FrameTable(ArcLengthTable(catmull_rom(HELIX, closed=True)))
    assert again._repr_svg_() == frames._repr_svg_()
