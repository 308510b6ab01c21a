"""Frame benchmarks: orientation queries through the numba kernel against its NumPy twin.

The baseline runs the same query (double reflection from the node before, the mode's rule,
roll and holonomy, the body quaternion) with ``hermite._frames_reference.query_frames``, the
NumPy implementation the kernel replaced, on the same inputs. Rows: one distance (what a game
loop asks per object per frame) and 100,000 distances.
"""

from __future__ import annotations

import numpy as np
import pytest

import hermite
from hermite import _frames_reference
from hermite.car import demo_track


@pytest.fixture(scope="module")
def frames():
    return hermite.FrameTable(hermite.ArcLengthTable(demo_track()))


def numpy_orientation(frames, d):
    """FrameTable.orientation_by_distance with the NumPy twin in place of the kernel."""
    flat = np.minimum(np.atleast_1d(np.asarray(d, dtype=float)) % frames.table.length,
                      frames.table.length)  # fmt: skip
    table = frames.table
    positions = table.sample_by_distance(flat)
    tangents = table.sample_by_distance(flat, nu=1)
    angles = frames.holonomy * flat / table.length
    out_frames, out_q = np.empty((flat.size, 3, 3)), np.empty((flat.size, 4))
    _frames_reference.query_frames(
        frames._node_distances, frames._node_positions, frames._node_tangents,
        frames._node_normals, frames._twist, frames._exact, 0, frames._up, 0.0, flat,
        positions, tangents, tangents, angles, frames.body_axes, out_frames, out_q,
    )  # fmt: skip
    return out_q


@pytest.mark.parametrize("kind", ["baseline-numpy-reference", "hermite-kernel"])
def test_one_orientation(benchmark, frames, kind):
    benchmark.group = "one orientation (closed 3D track)"
    if kind == "baseline-numpy-reference":

        def run(d):
            return numpy_orientation(frames, d)[0]

    else:
        run = frames.orientation_by_distance
    run(12.5)  # warm-up
    q = benchmark(run, 12.5)
    np.testing.assert_allclose(q, frames.orientation_by_distance(12.5), atol=1e-13)


@pytest.mark.parametrize("kind", ["baseline-numpy-reference", "hermite-kernel"])
def test_100k_orientations(benchmark, frames, kind):
    benchmark.group = "100k orientations (closed 3D track)"
    d = np.random.default_rng(0).uniform(0.0, frames.table.length, 100_000)
    if kind == "baseline-numpy-reference":

        def run(distances):
            return numpy_orientation(frames, distances)

    else:
        run = frames.orientation_by_distance
    run(d[:10])  # warm-up
    q = benchmark(run, d)
    assert q.shape == (100_000, 4)
