"""The car on the shipped 3D track: on the tangent, never flipping, a lap that closes."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from hermite import catmull_rom, quaternion
from hermite.__main__ import main
from hermite.car import CAR_FACES, CAR_SHAPE, CarRide, car_vertices, demo_track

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


def test_car_command_rejects_unknown_formats(tmp_path):
    with pytest.raises(ValueError, match=r"`out` must end in \.gif or \.mp4"):
        main(["car", "--out", str(tmp_path / "car.avi"), "--frames", "2"])
    plt.close("all")
