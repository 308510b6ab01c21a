"""The explainer's figures, drawn headless (Agg) and written to files."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image
from scipy.integrate import quad

from hermite.__main__ import main
from hermite.demo import RACE_FRAMES, SAVED_FILES, TOGGLES, Explainer, save


@pytest.fixture
def explainer():
    made = Explainer()
    yield made
    plt.close(made.figure)


def arc_length(spline, u):
    """s(u) by adaptive quadrature of |P'|, segment by segment (independent of the tables)."""

    def speed(x):
        return float(np.linalg.norm(spline(x, nu=1)))

    whole = int(np.floor(u))
    total = sum(quad(speed, i, i + 1, epsabs=1e-13, epsrel=1e-13)[0] for i in range(whole))
    if u > whole:
        total += quad(speed, whole, u, epsabs=1e-13, epsrel=1e-13)[0]
    return total


def legend_labels(explainer):
    return [text.get_text() for text in explainer.ax.get_legend().get_texts()]


LAYERS = [
    ("control points", lambda e: [e.point_dots]),
    ("tangent handles", lambda e: [e.handle_dots, e.handle_lines]),
    ("velocity vectors", lambda e: [e.velocity_arrows]),
    ("table samples", lambda e: [e.sample_dots]),
]


@pytest.mark.parametrize(("label", "artists"), LAYERS)
def test_layers_hide_and_show(explainer, label, artists):
    assert all(artist.get_visible() for artist in artists(explainer))
    explainer.set_visible(label, False)
    assert not any(artist.get_visible() for artist in artists(explainer))
    others = [name for name in TOGGLES if name != label]
    assert all(explainer.visible[name] for name in others)
    explainer.set_visible(label, True)
    assert all(artist.get_visible() for artist in artists(explainer))


@pytest.mark.parametrize(("label", "artists"), LAYERS)
def test_the_legend_lists_only_the_layers_shown(explainer, label, artists):
    legend_artist = artists(explainer)[0]
    everything = legend_labels(explainer)
    assert legend_artist.get_label() in everything
    assert everything[-1] == "P(t)"
    explainer.set_visible(label, False)
    assert legend_labels(explainer) == [
        name for name in everything if name != legend_artist.get_label()
    ]
    explainer.set_visible(label, True)
    assert legend_labels(explainer) == everything


def test_an_unknown_layer_is_refused(explainer):
    with pytest.raises(ValueError, match=r"`label` must be one of \(.*\), got 'grid'"):
        explainer.set_visible("grid", False)


def test_samples_readout_equals_the_error_computed_independently(explainer):
    explainer.set_samples(24)
    k = explainer.samples_per_segment
    assert k == 24
    spline = explainer.spline
    n = spline.n_segments
    # an independent chord table: k chords per segment, linear interpolation of u in s
    nodes = np.arange(n * k + 1) / k
    chords = np.linalg.norm(np.diff(spline(nodes), axis=0), axis=1)
    cumulative = np.concatenate([[0.0], np.cumsum(chords)])
    true_length = arc_length(spline, float(n))
    assert explainer.length_error == pytest.approx(true_length - cumulative[-1], rel=1e-9)
    d = np.linspace(0.0, cumulative[-1], 400 * n + 1)
    u = np.interp(d, cumulative, nodes)
    worst = max(abs(arc_length(spline, x) - target) for x, target in zip(u, d, strict=True))
    assert explainer.distance_error == pytest.approx(worst, rel=1e-7)
    text = explainer.readout.get_text()
    assert f"length error {true_length - cumulative[-1]:.3e}" in text
    assert f"max distance error {worst:.3e}" in text
    assert f"{k} samples/segment" in text
    assert len(explainer.sample_dots.get_xdata()) == n * k + 1


def test_race_arc_marker_advances_equal_distances_and_the_naive_one_does_not(explainer):
    spline = explainer.spline
    length = arc_length(spline, float(spline.n_segments))
    naive_s, arc_s = [], []
    for frame in range(1, RACE_FRAMES // 2 + 1):
        explainer.show_race_frame(frame)
        naive_u, arc_u = explainer.race_parameters()
        for name, u, trace in (("naive", naive_u, naive_s), ("arc", arc_u, arc_s)):
            marker = explainer.race_markers[name][0]
            np.testing.assert_allclose(marker.get_xydata()[0], spline(u), atol=1e-12)
            trace.append(arc_length(spline, u))
    arc_steps, naive_steps = np.diff(arc_s), np.diff(naive_s)
    np.testing.assert_allclose(arc_steps, length / RACE_FRAMES, rtol=0, atol=1e-9 * length)
    assert naive_steps.max() > 2.0 * naive_steps.min()
    explainer.show_race_frame(RACE_FRAMES + 3)  # frames count modulo a lap
    assert explainer.race_frame == 3


def test_the_race_is_shown_where_its_markers_are_farthest_apart(explainer):
    # at the lap's start both markers sit on P0: the still and the GIF's first frame show
    # instead the frame at which they are farthest apart along the curve
    reference = explainer.reference

    def gap(frame):
        naive, arc = explainer.race_parameters(frame)
        return abs(float(reference.distance_at(naive) - reference.distance_at(arc)))

    gaps = [gap(frame) for frame in range(RACE_FRAMES)]
    assert explainer.race_start == int(np.argmax(gaps))
    assert explainer.race_frame == explainer.race_start
    assert gaps[0] == 0.0
    assert gaps[explainer.race_start] > 0.1 * reference.length
    naive_dot, arc_dot = (explainer.race_markers[name][0] for name in ("naive", "arc"))
    apart = np.linalg.norm(naive_dot.get_xydata()[0] - arc_dot.get_xydata()[0])
    assert apart > 0.05 * reference.length


def test_t_reads_out_position_velocity_and_speed(explainer):
    explainer.set_t(2.25)
    np.testing.assert_allclose(explainer.marker.get_xydata()[0], explainer.spline(2.25))
    velocity = explainer.spline(2.25, nu=1)
    text = explainer.readout.get_text()
    assert f"speed |P'(t)| = {np.linalg.norm(velocity):.3f}" in text
    assert f"P'(t) = ({velocity[0]:.3f}, {velocity[1]:.3f})" in text
    assert explainer.basis_cursor.get_xdata()[0] == pytest.approx(0.25)
    from hermite import hermite_basis

    np.testing.assert_allclose(explainer.basis_dots.get_ydata(), hermite_basis(0.25))


def test_inputs_are_copied_and_validated():
    points = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    explainer = Explainer(points)
    try:
        points[0] = 5.0
        assert explainer.points[0, 0] == 0.0
        assert not explainer.points.flags.writeable
        assert not explainer.tangents.flags.writeable
    finally:
        plt.close(explainer.figure)
    with pytest.raises(ValueError, match=r"`points` must have shape \(n, 2\)"):
        Explainer([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    with pytest.raises(ValueError, match="`tangents` must have the shape of `points`"):
        Explainer(points, tangents=[[1.0, 0.0]])


def test_save_hides_layers_in_the_toggled_figure_and_restores_them(explainer, tmp_path):
    drawn = []  # the legend and layers as each PNG is written
    write = explainer.figure.savefig

    def record(path, **options):
        drawn.append((legend_labels(explainer), dict(explainer.visible)))
        write(path, **options)

    explainer.figure.savefig = record
    written = explainer.save(tmp_path, race_frames=2)
    assert [path.name for path in written] == list(SAVED_FILES)
    (opening, shown), (toggled, shown_toggled) = drawn
    assert opening == ["control points", "tangent handles P + T/3", "velocity P'(t) / 4",
                       "table samples", "P(t)"]  # fmt: skip
    assert all(shown.values())
    assert toggled == ["control points", "table samples", "P(t)"]
    assert not shown_toggled["tangent handles"]
    assert not shown_toggled["velocity vectors"]
    # the explainer is left as it was
    assert legend_labels(explainer) == opening
    assert explainer.samples_per_segment == 10
    assert explainer.race_frame == explainer.race_start


def _centre_of(colour, pixels, tolerance=40):
    near = np.all(np.abs(pixels.astype(int) - colour) <= tolerance, axis=-1)
    rows, cols = np.nonzero(near)
    assert len(rows) > 20, colour  # the marker is drawn
    return np.array([cols.mean(), rows.mean()])


def test_race_gif_is_large_and_its_first_frame_shows_two_places(tmp_path):
    written = save(tmp_path, race_frames=4)
    assert [path.name for path in written] == list(SAVED_FILES)
    assert plt.get_fignums() == []  # save closes what it drew
    with Image.open(tmp_path / "race.gif") as gif:
        assert gif.size == (960, 420)
        assert gif.n_frames == 4
        gif.seek(0)
        first = np.asarray(gif.convert("RGB"))
    # the marker and trail of equal steps of t are tab:orange, those of distance tab:blue
    orange = _centre_of((255, 127, 14), first)
    blue = _centre_of((31, 119, 180), first)
    assert np.linalg.norm(orange - blue) > 60, (orange, blue)


def test_demo_save_writes_images(tmp_path, capsys):
    # --save creates its directory and the missing parents, like mkdir -p
    target = tmp_path / "missing" / "parents" / "images"
    main(["demo", "--save", str(target)])
    assert capsys.readouterr().out.splitlines() == [
        f"wrote {target / name}" for name in SAVED_FILES
    ]
    assert sorted(path.name for path in target.iterdir()) == sorted(SAVED_FILES)  # no probe left
    for name in ("explainer.png", "explainer-toggled.png"):
        with Image.open(target / name) as image:
            assert image.size[0] > 800
    with Image.open(target / "race.gif") as gif:
        assert gif.n_frames == RACE_FRAMES
    plt.close("all")


def test_car_command_refuses_bad_numbers(capsys):
    for argv in (["car", "--frames", "0"], ["car", "--speed", "-2"]):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
        assert f"error: {argv[1]}: must" in capsys.readouterr().err
