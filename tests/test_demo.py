"""The explainer, driven headless (Agg) through real matplotlib mouse events."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.backend_bases import MouseEvent
from PIL import Image
from scipy.integrate import quad

from hermite.__main__ import main
from hermite.demo import RACE_FRAMES, SAVED_FILES, TOGGLES, Explainer


@pytest.fixture
def explainer():
    made = Explainer()
    yield made
    plt.close(made.figure)


def send(explainer, name, pixel, button=1, dblclick=False):
    """Deliver one mouse event at display coordinates ``pixel``, as a GUI backend would."""
    canvas = explainer.figure.canvas
    event = MouseEvent(name, canvas, *pixel, button=button, dblclick=dblclick)
    canvas.callbacks.process(name, event)


def pixel_of(explainer, where):
    return explainer.ax.transData.transform(np.asarray(where, dtype=float))


def data_at(explainer, pixel):
    return explainer.ax.transData.inverted().transform(pixel)


def drag(explainer, start, end):
    """Press at data point ``start``, move to ``end`` in two steps, release; return the end."""
    from_pixel, to_pixel = pixel_of(explainer, start), pixel_of(explainer, end)
    send(explainer, "button_press_event", from_pixel)
    send(explainer, "motion_notify_event", (from_pixel + to_pixel) / 2)
    send(explainer, "motion_notify_event", to_pixel)
    send(explainer, "button_release_event", to_pixel)
    # a drag keeps the view, so the pixel still means the same data point
    return data_at(explainer, to_pixel)


def arc_length(spline, u):
    """s(u) by adaptive quadrature of |P'|, segment by segment (independent of the tables)."""

    def speed(x):
        return float(np.linalg.norm(spline(x, nu=1)))

    whole = int(np.floor(u))
    total = sum(quad(speed, i, i + 1, epsabs=1e-13, epsrel=1e-13)[0] for i in range(whole))
    if u > whole:
        total += quad(speed, whole, u, epsabs=1e-13, epsrel=1e-13)[0]
    return total


def test_dragging_a_point_moves_it_and_the_curve_follows(explainer):
    before_points = explainer.points.copy()
    before_curve = explainer.curve_line.get_xydata().copy()
    target = before_points[2] + np.array([0.4, -0.6])
    landed = drag(explainer, before_points[2], target)
    np.testing.assert_allclose(explainer.points[2], landed, atol=1e-12)
    np.testing.assert_allclose(landed, target, atol=0.02)  # within a pixel or so
    np.testing.assert_array_equal(np.delete(explainer.points, 2, 0), np.delete(before_points, 2, 0))
    # the spline is rebuilt through the new point, and the drawn curve is that spline
    np.testing.assert_allclose(explainer.spline(2.0), landed, atol=1e-12)
    drawn = explainer.curve_line.get_xydata()
    np.testing.assert_allclose(drawn, explainer.spline(np.linspace(0, 4, len(drawn))), atol=1e-12)
    assert np.abs(drawn - before_curve).max() > 0.3
    # segments away from the point do not move: Hermite segments are local
    np.testing.assert_allclose(drawn[:50], before_curve[:50], atol=1e-12)


def test_dragging_a_handle_changes_that_tangent(explainer):
    tangents = explainer.tangents.copy()
    handle = explainer.handles[1]
    landed = drag(explainer, handle, handle + np.array([0.5, 0.5]))
    np.testing.assert_allclose(explainer.tangents[1], 3 * (landed - explainer.points[1]))
    np.testing.assert_allclose(explainer.spline(1.0, nu=1), explainer.tangents[1], atol=1e-12)
    np.testing.assert_array_equal(np.delete(explainer.tangents, 1, 0), np.delete(tangents, 1, 0))
    assert np.abs(explainer.tangents[1] - tangents[1]).max() > 1.0


def test_double_click_adds_a_point_where_it_belongs(explainer):
    near_segment_2 = explainer.spline(2.5) + np.array([0.05, 0.05])
    pixel = pixel_of(explainer, near_segment_2)
    send(explainer, "button_press_event", pixel, dblclick=True)
    assert len(explainer.points) == 6
    clicked = data_at(explainer, pixel)
    np.testing.assert_allclose(explainer.points[3], clicked, atol=0.02)
    np.testing.assert_allclose(explainer.spline(3.0), explainer.points[3], atol=1e-12)
    assert explainer.spline.n_segments == 5
    assert explainer.t_slider.valmax == 5.0


def test_right_click_deletes_a_point(explainer):
    doomed = explainer.points[3].copy()
    send(explainer, "button_press_event", pixel_of(explainer, doomed), button=3)
    assert len(explainer.points) == 4
    assert not np.any(np.all(explainer.points == doomed, axis=1))
    assert explainer.spline.n_segments == 3


def test_a_press_away_from_everything_changes_nothing(explainer):
    points, tangents = explainer.points.copy(), explainer.tangents.copy()
    drag(explainer, [6.0, -1.5], [7.0, -1.0])
    np.testing.assert_array_equal(explainer.points, points)
    np.testing.assert_array_equal(explainer.tangents, tangents)


def click_toggle(explainer, label):
    box = explainer.checks.labels[TOGGLES.index(label)].get_window_extent()
    send(explainer, "button_press_event", ((box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2))


@pytest.mark.parametrize(
    ("label", "artists"),
    [
        ("control points", lambda e: [e.point_dots]),
        ("tangent handles", lambda e: [e.handle_dots, e.handle_lines]),
        ("velocity vectors", lambda e: [e.velocity_arrows]),
        ("table samples", lambda e: [e.sample_dots]),
    ],
)
def test_toggles_hide_and_show(explainer, label, artists):
    assert all(artist.get_visible() for artist in artists(explainer))
    click_toggle(explainer, label)
    assert not any(artist.get_visible() for artist in artists(explainer))
    others = [name for name in TOGGLES if name != label]
    assert all(explainer.visible[name] for name in others)
    click_toggle(explainer, label)
    assert all(artist.get_visible() for artist in artists(explainer))


def test_hidden_points_cannot_be_grabbed(explainer):
    click_toggle(explainer, "control points")
    points = explainer.points.copy()
    drag(explainer, points[2], points[2] + np.array([0.5, 0.5]))
    np.testing.assert_array_equal(explainer.points, points)


def test_samples_slider_readout_equals_the_error_computed_independently(explainer):
    ax = explainer.samples_slider.ax
    # press on the slider's track where value 24 sits
    pixel = ax.transData.transform((24.0, 0.5))
    send(explainer, "button_press_event", pixel)
    send(explainer, "button_release_event", pixel)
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
    for _ in range(RACE_FRAMES // 2):
        explainer.advance()  # the animation timer's callback
        naive_u, arc_u = explainer.race_parameters()
        for name, u, trace in (("naive", naive_u, naive_s), ("arc", arc_u, arc_s)):
            marker = explainer.race_markers[name][1]
            np.testing.assert_allclose(marker.get_xydata()[0], spline(u), atol=1e-12)
            trace.append(arc_length(spline, u))
    arc_steps, naive_steps = np.diff(arc_s), np.diff(naive_s)
    np.testing.assert_allclose(arc_steps, length / RACE_FRAMES, rtol=0, atol=1e-9 * length)
    assert naive_steps.max() > 2.0 * naive_steps.min()


def test_timer_drives_the_race(explainer):
    timer = explainer.start_animation()
    try:
        for callback, _, _ in timer.callbacks:
            callback()
        assert explainer.race_frame == 1
    finally:
        timer.stop()


def test_t_slider_reads_out_position_velocity_and_speed(explainer):
    explainer.t_slider.set_val(2.25)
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
        explainer.points[0] = 5.0
        assert points[0, 0] == 0.0
    finally:
        plt.close(explainer.figure)
    with pytest.raises(ValueError, match=r"`points` must have shape \(n, 2\)"):
        Explainer([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    with pytest.raises(ValueError, match="`tangents` must have the shape of `points`"):
        Explainer(points, tangents=[[1.0, 0.0]])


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


def test_demo_without_a_display_writes_files(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    main(["demo"])
    assert "no display" in capsys.readouterr().out
    assert (tmp_path / "hermite-demo" / "explainer.png").is_file()
    plt.close("all")


def test_with_a_display_the_programs_open_windows(monkeypatch):
    import hermite.demo

    shown = []
    monkeypatch.setattr(hermite.demo, "has_display", lambda: True)

    def show():  # what a window does first: draw (which starts an animation)
        plt.gcf().canvas.draw()
        shown.append(plt.gcf())

    monkeypatch.setattr(plt, "show", show)
    main(["demo"])
    main(["car", "--frames", "3"])
    assert len(shown) == 2
    plt.close("all")


def test_has_display_reads_the_backend_and_the_environment(monkeypatch):
    import hermite.demo

    assert not hermite.demo.has_display()  # the tests run on Agg
    monkeypatch.setattr(hermite.demo.mpl, "get_backend", lambda: "QtAgg")
    monkeypatch.setattr(hermite.demo.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not hermite.demo.has_display()
    monkeypatch.setenv("DISPLAY", ":0")
    assert hermite.demo.has_display()
    monkeypatch.setattr(hermite.demo.sys, "platform", "darwin")
    assert hermite.demo.has_display()


def test_car_command_refuses_bad_numbers(capsys):
    for argv in (["car", "--frames", "0"], ["car", "--speed", "-2"]):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
        assert f"error: {argv[1]}: must" in capsys.readouterr().err
