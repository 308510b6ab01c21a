"""The car on the shipped 3D track: on the tangent, never flipping, a lap that closes."""

from __future__ import annotations

import tracemalloc

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.animation import AbstractMovieWriter, FFMpegWriter, PillowWriter
from PIL import Image

from hermite import catmull_rom, quaternion
from hermite.__main__ import main
from hermite.car import (
    CAR_FACES,
    CAR_SHAPE,
    WINDOW_TITLE,
    CarRide,
    animate,
    animation_problem,
    animation_writer,
    car_vertices,
    demo_track,
)

STEPS = 3000


@pytest.fixture(scope="module", params=["rotation_minimizing", "up_vector"])
def lap(request):
    """One lap in STEPS equal time steps: the ride, distances, positions and rotation matrices."""
    ride = CarRide(mode=request.param)
    times = np.linspace(0.0, ride.lap_time, STEPS + 1)
    positions, orientations = ride.pose(times)
    return ride, ride.distance(times), positions, quaternion.to_matrix(orientations)


def test_track_is_the_shipped_closed_loop():
    track = demo_track()
    assert track.closed
    assert track.points.shape == (10, 3)
    np.testing.assert_array_equal(track(0.0), track.points[0])


def test_car_moves_at_constant_speed(lap):
    ride, distances, positions, _ = lap
    # equal times give equal distances along the track, and the position is the curve's there
    steps = np.diff(np.unwrap(distances, period=ride.table.length))
    np.testing.assert_allclose(steps, ride.speed * ride.lap_time / STEPS, rtol=1e-12)
    expected = ride.track(ride.table.param_at(distances))
    np.testing.assert_allclose(positions, expected, atol=1e-12 * ride.table.length)


def test_forward_axis_stays_on_the_tangent(lap):
    ride, distances, _, rotations = lap
    velocity = ride.track(ride.table.param_at(distances), nu=1)
    tangent = velocity / np.linalg.norm(velocity, axis=1, keepdims=True)
    np.testing.assert_allclose(rotations[:, :, 0], tangent, atol=1e-12)


def test_frame_never_flips_over_a_lap(lap):
    ride, _, positions, rotations = lap
    up = rotations[:, :, 2]
    # consecutive frames differ by a small rotation: no sudden half-turn anywhere
    step_angles = np.arccos(np.clip(np.sum(up[1:] * up[:-1], axis=1), -1.0, 1.0))
    assert ride.table.length / STEPS < 0.05  # 5 cm steps: the track turns by far less per step
    assert step_angles.max() < 0.02, step_angles.max()
    # the roof stays up: the track has hills and bends, no loop-the-loop
    assert up[:, 2].min() > 0.8
    # after a lap the car is back in the pose it started in
    np.testing.assert_allclose(rotations[-1], rotations[0], atol=1e-9)
    np.testing.assert_allclose(positions[-1], positions[0], atol=1e-9)


def test_frames_are_rotations(lap):
    *_, rotations = lap
    identity = np.broadcast_to(np.eye(3), rotations.shape)
    np.testing.assert_allclose(rotations @ np.swapaxes(rotations, 1, 2), identity, atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(rotations), 1.0, atol=1e-13)


def test_car_vertices_follow_the_pose(lap):
    ride, *_ = lap
    _, orientations = ride.pose(np.array([0.3, 4.0]))
    where = ride.pose(np.array([0.3, 4.0]))[0]
    vertices = car_vertices(where, orientations, scale=2.0)
    assert vertices.shape == (2, len(CAR_SHAPE), 3)
    matrices = quaternion.to_matrix(orientations)
    body = np.einsum("pji,pvj->pvi", matrices, vertices - where[:, None, :]) / 2.0
    np.testing.assert_allclose(body, np.broadcast_to(CAR_SHAPE, body.shape), atol=1e-12)
    assert all(max(face) < len(CAR_SHAPE) for face in CAR_FACES)


def test_ride_checks_its_arguments():
    with pytest.raises(ValueError, match="`track` must be a closed spline"):
        CarRide(track=catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]))
    with pytest.raises(ValueError, match="`speed` must be positive and finite"):
        CarRide(speed=-1.0)


def test_car_command_writes_a_gif(tmp_path, capsys):
    out = tmp_path / "car.gif"
    main(["car", "--out", str(out), "--frames", "12", "--mode", "up_vector"])
    assert "12 frames" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.n_frames == 12
    plt.close("all")


def test_car_gif_fills_its_frames_at_equal_scale(tmp_path, capsys):
    out = tmp_path / "car.gif"
    main(["car", "--out", str(out), "--frames", "2"])
    capsys.readouterr()
    with Image.open(out) as gif:
        width, height = gif.size
        pixels = np.asarray(gif.convert("L"))
    # at most 700 x 600 pixels, the size MAX_GIF_FRAMES was set for
    assert width >= 700, gif.size
    assert width * height <= 700 * 600, gif.size
    # what is drawn (anything not white) spans all but a thin margin of the frame
    rows, cols = np.nonzero(pixels < 245)
    spanned = (cols.max() - cols.min()) * (rows.max() - rows.min()) / (width * height)
    assert spanned > 0.85, spanned
    assert rows.min() < 0.05 * height
    assert rows.max() > 0.95 * height
    assert cols.min() < 0.05 * width
    assert cols.max() > 0.95 * width
    plt.close("all")


def test_car_axes_are_labelled_and_at_equal_scale():
    ride = CarRide()
    animation = animate(ride, n_frames=1)
    figure = plt.gcf()
    ax = figure.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")
    spans = np.array([np.ptp(limits) for limits in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())])
    # a metre is as long along every axis, and the box holds the track
    np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0], spans / spans[0])
    track = ride.table.evenly_spaced(n=400)
    for (low, high), values in zip(
        (ax.get_xlim(), ax.get_ylim(), ax.get_zlim()), track.T, strict=True
    ):
        assert low <= values.min()
        assert values.max() <= high
    low, high = ax.get_zlim()
    z_ticks = [tick for tick in ax.get_zticks() if low <= tick <= high]
    assert 2 <= len(z_ticks) <= 4, z_ticks  # few enough to read on the short z axis
    assert figure.get_suptitle().startswith("hermite: a car on a closed track")
    figure.canvas.draw()  # starts the animation (frame 0), as a window's first draw would
    del animation
    plt.close(figure)


def test_car_window_is_titled_and_prints_nothing(monkeypatch, capsys):
    import hermite.car

    shown = []
    monkeypatch.setattr(hermite.car, "has_display", lambda: True)

    def show():  # what a window does first: draw (which starts the animation)
        figure = plt.gcf()
        figure.canvas.draw()
        shown.append(figure.canvas.manager.get_window_title())

    monkeypatch.setattr(plt, "show", show)
    main(["car", "--frames", "3"])
    assert shown == [WINDOW_TITLE]
    assert capsys.readouterr().out == ""  # no "wrote None": nothing was written
    plt.close("all")


def test_has_display_reads_the_backend_and_the_environment(monkeypatch):
    import hermite.car

    assert not hermite.car.has_display()  # the tests run on Agg
    monkeypatch.setattr(mpl, "get_backend", lambda: "QtAgg")
    monkeypatch.setattr(hermite.car.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not hermite.car.has_display()
    monkeypatch.setenv("DISPLAY", ":0")
    assert hermite.car.has_display()
    monkeypatch.setattr(hermite.car.sys, "platform", "darwin")
    assert hermite.car.has_display()


def test_car_command_without_a_display_writes_car_gif(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    main(["car", "--frames", "2"])
    out = capsys.readouterr().out
    assert out.startswith("no display: writing the animation to a file instead\nwrote car.gif")
    with Image.open(tmp_path / "car.gif") as gif:
        assert gif.n_frames == 2
    plt.close("all")


def test_car_command_rejects_unknown_formats(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["car", "--out", str(tmp_path / "car.avi"), "--frames", "2"])
    assert stop.value.code == 2
    assert "--out: must end in .gif or .mp4, got" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
    plt.close("all")


def test_animation_writer_names_the_problem(monkeypatch):
    assert animation_problem("lap.GIF") is None
    assert animation_problem("car.png") == "must end in .gif or .mp4, got 'car.png'"
    assert animation_problem("").startswith("must not be empty")
    with pytest.raises(
        ValueError,
        match=r"`out` cannot be written as an animation: must end in \.gif or \.mp4, got 'car'",
    ):
        animation_writer("car")
    # an MP4 needs ffmpeg: where matplotlib finds none, the writer is refused before any drawing
    monkeypatch.setitem(mpl.rcParams, "animation.ffmpeg_path", "/nonexistent/ffmpeg")
    assert animation_problem("lap.mp4").startswith("asks for an MP4, but ffmpeg is not installed")
    with pytest.raises(
        ValueError, match="`out` cannot be written as an animation: asks for an MP4"
    ):
        animation_writer("lap.mp4")
    # where it finds one, an MP4 gets matplotlib's ffmpeg writer (made here, not started)
    monkeypatch.setattr(FFMpegWriter, "isAvailable", classmethod(lambda cls: True))
    assert animation_problem("lap.mp4") is None
    writer = animation_writer("lap.mp4", fps=12)
    assert isinstance(writer, FFMpegWriter)
    assert writer.fps == 12
    assert isinstance(animation_writer("lap.gif"), PillowWriter)
    with pytest.raises(ValueError, match="`n_frames` must be at least 1, got 0"):
        animate(CarRide(), n_frames=0)


class _RecordingWriter(AbstractMovieWriter):
    """A movie writer that keeps no image: the test reads the drawn artists at each frame."""

    def setup(self, fig, outfile, dpi=None):
        super().setup(fig, outfile, dpi=dpi)

    def grab_frame(self, **savefig_kwargs):
        pass

    def finish(self):
        pass


def test_each_frame_shows_the_pose_at_its_time():
    ride = CarRide()
    n_frames = 5
    animation = animate(ride, n_frames=n_frames, scale=2.0)
    up_line = plt.gcf().axes[0].lines[1]
    drawn = []

    def record(frame, total):
        drawn.append((frame, total, np.array(up_line.get_data_3d())))

    animation.save("unused.gif", writer=_RecordingWriter(fps=5), progress_callback=record)
    plt.close("all")
    assert [(frame, total) for frame, total, _ in drawn] == [(k, n_frames) for k in range(5)]
    times = np.arange(n_frames) * (ride.lap_time / n_frames)
    positions, orientations = ride.pose(times)
    ups = positions + 6.0 * quaternion.to_matrix(orientations)[:, :, 2]
    for (frame, _, line), position, up in zip(drawn, positions, ups, strict=True):
        # the line runs from the car's origin 3 * scale along its up axis: the pose of frame k
        np.testing.assert_allclose(
            line, np.stack([position, up], axis=1), atol=1e-12, err_msg=frame
        )
    assert np.ptp(positions, axis=0).max() > 10.0  # the frames do show different poses


def test_animation_memory_does_not_grow_with_the_frame_count():
    # 10**7 poses computed up front would be 10**7 * 7 floats = 560 MB (the vertices 2.9 GB):
    # building the animation must cost what building one of 10 frames costs
    ride = CarRide()
    peaks, animations = {}, {}
    for n_frames in (10, 10**7):
        tracemalloc.start()
        try:
            animations[n_frames] = animate(ride, n_frames=n_frames)
            peaks[n_frames] = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        figure = plt.gcf()
        figure.canvas.draw()  # starts the animation (frame 0), as a window's first draw would
        up_line = figure.axes[0].lines[1]
        np.testing.assert_allclose(np.array(up_line.get_data_3d())[:, 0], ride.pose(0.0)[0])
        plt.close(figure)
    assert peaks[10**7] < 56e6, peaks  # a tenth of the poses alone; about 0.5 MB measured
    assert peaks[10**7] < peaks[10] + 2e6, peaks
