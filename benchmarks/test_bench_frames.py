"""Frame benchmarks: orientation queries through the numba kernel against its NumPy twin, and
frame-table builds against the fixed node spacing the error estimate replaced.

Queries: ``hermite-kernel`` is ``FrameTable.orientation_by_distance``: one call of the fused
kernel (``hermite._frame_query_kernels.orient``, or ``orient_one`` for one float), which takes
the distance to a parameter, the tangent, the piece's angle series about its reference frame,
roll and holonomy and the body quaternion in one pass. The baseline runs the same query (the
table's parameters and tangents, then ``hermite._frames_reference.query_rmf``, the NumPy twin
of the frame step) on the same inputs. Rows: one distance (what a game loop asks per object
per frame) and 100,000 distances.

Builds (issue #11): ``FrameTable(table)`` (pieces of the integrated rotation-minimizing angle,
cut to ``tolerance``) against the build before it, replayed here: nodes where the
tangent turns by 0.005 rad, at least 16 per interval of the arc-length table, then the same
propagation and twists. On the car's closed track and the 49-segment benchmark curve, whose
worst angle errors were 2e-11 and 1.6e-9 rad that way (below 1e-10 now, see ``max_error``).
"""

from __future__ import annotations

import numpy as np
import pytest

import hermite
from hermite import _frames_kernels, _frames_reference
from hermite._frame_math import signed_angle
from hermite._frames_reference import double_reflection, perpendicular
from hermite.car import demo_track


@pytest.fixture(scope="module")
def frames():
    return hermite.FrameTable(hermite.ArcLengthTable(demo_track()))


def numpy_orientation(frames, d):
    """FrameTable.orientation_by_distance with the NumPy twin in place of the kernel."""
    flat = np.minimum(np.atleast_1d(np.asarray(d, dtype=float)) % frames.table.length,
                      frames.table.length)  # fmt: skip
    table = frames.table
    tangents = table.sample_by_distance(flat, nu=1)
    angles = frames.holonomy * flat / table.length
    out_frames, out_q = np.empty((flat.size, 3, 3)), np.empty((flat.size, 4))
    _frames_reference.query_rmf(
        frames._bounds, frames._helpers, frames._series, frames._offsets, table.param_at(flat),
        tangents, angles, frames.body_axes, out_frames, out_q,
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


def fixed_turn_build(table, max_turn=0.005, min_steps=16):
    """The rotation-minimizing build before issue #11: node distances, normals and twists."""
    starts = table.distance_at(np.arange(table.spline.n_segments + 0.0))
    edges = np.unique(np.concatenate([table.interval_distances, starts, [table.length]]))
    inside = edges[:-1, np.newaxis] + np.diff(edges)[:, np.newaxis] * (np.arange(9) / 8)
    probes = table.sample_by_distance(inside, nu=1)
    cosines = np.sum(probes[:, 1:] * probes[:, :-1], axis=-1)
    turns = np.sum(np.arccos(np.clip(cosines, -1.0, 1.0)), axis=1)
    steps = np.maximum(min_steps, np.ceil(turns / max_turn)).astype(np.intp)
    offsets = np.arange(int(steps.sum())) - np.repeat(np.cumsum(steps) - steps, steps)
    distances = np.unique(
        np.append(
            np.repeat(edges[:-1], steps) + np.repeat(np.diff(edges) / steps, steps) * offsets,
            table.length,
        )
    )
    positions = table.sample_by_distance(distances)
    tangents = table.sample_by_distance(distances, nu=1)
    candidates = np.zeros_like(positions)
    candidates[0] = perpendicular(np.array([0.0, 0.0, 1.0]), tangents[0])
    valid = np.zeros(distances.size, dtype=bool)
    valid[0] = True
    normals = np.empty_like(positions)
    _frames_kernels.propagate_normals(positions, tangents, candidates, valid, False, normals)
    arriving = perpendicular(
        double_reflection(positions[:-1], tangents[:-1], normals[:-1], positions[1:], tangents[1:]),
        tangents[1:],
    )
    return distances, normals, signed_angle(arriving, normals[1:], tangents[1:])


@pytest.fixture(scope="module")
def build_tables(curve):
    return {
        "closed 3D track": hermite.ArcLengthTable(demo_track()),
        "49-segment benchmark curve": hermite.ArcLengthTable(curve),
    }


BUILDS = {
    "baseline-max-turn-0.005": None,
    "hermite-tolerance-1e-10": 1e-10,
    "hermite-tolerance-1e-7": 1e-7,
}


@pytest.mark.parametrize("where", ["closed 3D track", "49-segment benchmark curve"])
@pytest.mark.parametrize("kind", list(BUILDS))
def test_build(benchmark, build_tables, where, kind):
    benchmark.group = f"frame table build ({where})"
    table = build_tables[where]
    tolerance = BUILDS[kind]
    if tolerance is None:
        run = fixed_turn_build
    else:

        def run(table):
            return hermite.FrameTable(table, tolerance=tolerance)

    run(table)  # warm-up
    result = benchmark(run, table)
    if tolerance is not None:
        assert result.max_error <= tolerance
