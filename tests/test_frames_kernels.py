"""The numba frame-propagation kernel against its NumPy reference, on the same inputs.

Each step is two reflections and a projection of O(1) vectors: a few ulp of rounding, which
rotations do not amplify along the chain, so the two agree to 1e-13 over 200 nodes.
"""

from __future__ import annotations

import numpy as np
import pytest

from hermite import ArcLengthTable, HermiteSpline, catmull_rom
from hermite import _frames_kernels as kernels
from hermite import _frames_reference as reference
from hermite._arclength_reference import unpack

TOL = 1e-13


def unit_rows(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def inputs(seed, n):
    """Random nodes: a random walk of positions, unit tangents, candidate normals, masks."""
    rng = np.random.default_rng(seed)
    positions = np.cumsum(rng.uniform(-1.0, 1.0, (n, 3)), axis=0)
    if seed % 3 == 1 and n > 1:  # smooth: tangents close to the chords, as along a curve
        tangents = np.gradient(positions, axis=0)
        tangents += 0.1 * rng.normal(size=tangents.shape)
        tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    else:
        tangents = unit_rows(rng, n)
    candidates = rng.normal(size=(n, 3))
    valid = rng.random(n) < (0.0, 0.3, 0.7, 1.0)[seed % 4]
    valid[0] = True  # the documented precondition
    if seed % 5 == 0 and n > 3:  # degenerate steps: repeated node, then an exact tangent match
        positions[2] = positions[1]
        tangents[2] = tangents[1]
        valid[2] = False
    return positions, tangents, candidates, valid


@pytest.mark.parametrize("align", [False, True])
@pytest.mark.parametrize("n", [1, 2, 5, 200])
@pytest.mark.parametrize("seed", range(10))
def test_propagate_normals_matches_reference(seed, n, align):
    positions, tangents, candidates, valid = inputs(seed, n)
    expected = np.full((n, 3), np.nan)
    got = np.full((n, 3), np.nan)
    reference.propagate_normals(positions, tangents, candidates, valid, align, expected)
    kernels.propagate_normals(positions, tangents, candidates, valid, align, got)
    np.testing.assert_allclose(got, expected, rtol=0, atol=TOL)
    # both give unit normals perpendicular to the tangents
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0, rtol=0, atol=TOL)
    np.testing.assert_allclose(np.sum(got * tangents, axis=1), 0.0, rtol=0, atol=TOL)


def test_propagate_normals_reads_read_only_inputs_and_leaves_them_alone():
    positions, tangents, candidates, valid = inputs(4, 50)
    copies = [a.copy() for a in (positions, tangents, candidates, valid)]
    for a in (positions, tangents, candidates, valid):
        a.flags.writeable = False
    got = np.empty((50, 3))
    kernels.propagate_normals(positions, tangents, candidates, valid, True, got)
    for a, b in zip((positions, tangents, candidates, valid), copies, strict=True):
        np.testing.assert_array_equal(a, b)


def test_valid_nodes_take_their_candidates_and_align_flips_them():
    positions, tangents, candidates, valid = inputs(3, 30)  # every node valid
    assert valid.all()
    expected = candidates - np.sum(candidates * tangents, axis=1, keepdims=True) * tangents
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    plain = np.empty((30, 3))
    kernels.propagate_normals(positions, tangents, candidates, valid, False, plain)
    np.testing.assert_allclose(plain, expected, rtol=0, atol=TOL)
    aligned = np.empty((30, 3))
    kernels.propagate_normals(positions, tangents, candidates, valid, True, aligned)
    # align: each candidate, as given, is flipped when it faces away from the previous normal
    signs = np.ones(30)
    for k in range(1, 30):
        signs[k] = -1.0 if candidates[k] @ (signs[k - 1] * plain[k - 1]) < 0.0 else 1.0
    assert np.any(signs < 0.0)
    np.testing.assert_allclose(aligned, signs[:, None] * plain, rtol=0, atol=TOL)


def test_double_reflection_is_exact_on_a_circle():
    # for a circular arc the rotation-minimizing normal is the plane normal or the inward
    # normal (both turn with the arc); the double reflection reproduces them for any step
    angles = np.linspace(0.0, 2.5, 9)
    positions = np.column_stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)])
    tangents = np.column_stack([-np.sin(angles), np.cos(angles), np.zeros_like(angles)])
    up = np.broadcast_to([0.0, 0.0, 1.0], positions.shape)
    carried = reference.double_reflection(
        positions[:-1], tangents[:-1], up[:-1], positions[1:], tangents[1:]
    )
    np.testing.assert_allclose(carried, up[1:], rtol=0, atol=1e-15)
    inward = -positions
    carried = reference.double_reflection(
        positions[:-1], tangents[:-1], inward[:-1], positions[1:], tangents[1:]
    )
    np.testing.assert_allclose(carried, inward[1:], rtol=0, atol=1e-14)


def _query_inputs(table, frames, d):
    """What FrameTable passes the query kernel for distances ``d``."""
    positions = table.sample_by_distance(d)
    tangents = table.sample_by_distance(d, nu=1)
    curvatures = table.sample_by_distance(d, nu=2)
    angles = np.random.default_rng(0).uniform(-3, 3, d.shape)
    codes = {"rotation_minimizing": 0, "frenet": 1, "up_vector": 2}
    return (
        frames._node_distances, frames._node_positions, frames._node_tangents,
        frames._node_normals, frames._twist, frames._exact, codes[frames.mode], frames._up,
        0.05, d, positions, tangents, curvatures, angles, frames.body_axes,
    )  # fmt: skip


@pytest.mark.parametrize("mode", ["rotation_minimizing", "frenet", "up_vector"])
@pytest.mark.parametrize("closed", [False, True])
def test_query_frames_matches_reference(mode, closed):
    from hermite import ArcLengthTable, FrameTable, catmull_rom

    rng = np.random.default_rng(7 + closed)
    points = rng.normal(size=(9, 3)) * 3.0
    points[4] = points[3] + [0.0, 0.0, 1.0]  # a vertical step: up-vector frames carry there
    table = ArcLengthTable(catmull_rom(points, closed=closed))
    frames = FrameTable(table, mode=mode, forward_axis=(0, 0, -1), up_axis=(0, 1, 0))
    d = np.concatenate([rng.uniform(0, table.length, 400), [0.0, table.length]])
    fast_frames, fast_q = np.empty((d.size, 3, 3)), np.empty((d.size, 4))
    slow_frames, slow_q = np.empty((d.size, 3, 3)), np.empty((d.size, 4))
    if mode == "rotation_minimizing":  # the angle pieces' query
        angles = np.random.default_rng(0).uniform(-3, 3, d.shape)
        args = (
            frames._bounds, frames._helpers, frames._series, frames._offsets,
            table.param_at(d), table.sample_by_distance(d, nu=1), angles, frames.body_axes,
        )  # fmt: skip
        kernels.query_rmf(*args, fast_frames, fast_q)
        reference.query_rmf(*args, slow_frames, slow_q)
    else:
        args = _query_inputs(table, frames, d)
        kernels.query_frames(*args, fast_frames, fast_q)
        reference.query_frames(*args, slow_frames, slow_q)
    np.testing.assert_allclose(fast_frames, slow_frames, rtol=0, atol=1e-13)
    # the same rotation: q and -q are one (the sign rule could differ where w rounds to 0)
    gap = np.minimum(np.abs(fast_q - slow_q).max(axis=1), np.abs(fast_q + slow_q).max(axis=1))
    assert gap.max() < 1e-13
    np.testing.assert_allclose(np.linalg.norm(fast_q, axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all((fast_q[:, 0] > 0.0) | (np.abs(fast_q[:, 0]) < 1e-12))


def test_matrix_quaternions_against_scipy():
    from scipy.spatial.transform import Rotation

    rotations = Rotation.random(500, random_state=3)
    matrices = np.ascontiguousarray(rotations.as_matrix())
    expected = rotations.as_quat()[:, [3, 0, 1, 2]]  # scipy is scalar-last
    ours = reference.matrix_quaternions(matrices)
    gap = np.minimum(np.abs(ours - expected).max(axis=1), np.abs(ours + expected).max(axis=1))
    assert gap.max() < 1e-14
    assert np.all(ours[:, 0] >= 0.0)


def test_scalar_frame_queries_equal_the_batch_path():
    from hermite import ArcLengthTable, FrameTable, catmull_rom

    points = np.random.default_rng(2).normal(size=(7, 3)) * 2.0
    for closed in (False, True):
        table = ArcLengthTable(catmull_rom(points, closed=closed))
        for mode in ("rotation_minimizing", "frenet", "up_vector"):
            frames = FrameTable(table, mode=mode, roll=([0.0, 1.0], [0.0, 0.3]))
            d = np.linspace(-1.0, table.length + 1.0, 41)
            batch = frames.orientation_by_distance(d)
            one_by_one = np.array([frames.orientation_by_distance(float(x)) for x in d])
            np.testing.assert_allclose(one_by_one, batch, rtol=0, atol=1e-15)
            assert frames.orientation_by_distance(1.5).shape == (4,)


def _rmf_curves():
    """A helix, a random walk, a closed loop, a curve with zero tangents and a repeated point."""
    rng = np.random.default_rng(4)
    angle = np.linspace(0.0, 4.0 * np.pi, 13)
    helix = np.column_stack([np.cos(angle), np.sin(angle), 0.3 * angle])
    walk = np.cumsum(rng.uniform(-1.0, 1.0, (12, 3)), axis=0)
    turn = angle[:6]  # a closed loop of 6 points (angle[6] would repeat the first)
    loop = np.column_stack([np.cos(turn), np.sin(turn), 0.2 * np.sin(3 * turn)])
    stops = np.array([[0, 0, 0], [1, 1, 0.5], [2, 0, 1], [3.5, 1, 0], [4, 3, 2], [4, 3, 2]])
    tangents = np.gradient(stops, axis=0)
    tangents[[0, 2, 4, 5]] = 0.0  # zero-speed knots, and a point segment at the end
    # a straight stop (P' = P'' = 0: P = p0 + (p1 - p0) t**3), a straight segment (the helper
    # across the middle tangent), a hairpin and a turn from -x over +y to +z (the helper
    # limit halves it)
    bends = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 0.1, 0], [1, 0.1, 0.05], [1, 2, 1]])
    bend_tangents = np.array([[0, 0, 0], [3, 0, 0], [1, 0, 0], [-1, 0, 0], [-3, 0, 0], [0, 0, 3]])
    return {
        "stop-straight-hairpin": HermiteSpline(bends, bend_tangents),
        "helix": catmull_rom(helix),
        "walk": catmull_rom(walk),
        "loop": catmull_rom(loop, closed=True),
        "zero-tangents": HermiteSpline(stops, tangents),
    }


@pytest.mark.parametrize("tolerance", [1e-10, 1e-7])
@pytest.mark.parametrize(
    "name", ["helix", "walk", "loop", "zero-tangents", "stop-straight-hairpin"]
)
def test_build_rmf_matches_reference(name, tolerance):
    # the same pieces (the decisions agree), and the same values to rounding: the series are
    # sums of 17 values of O(1), the end normal is carried through every piece
    table = ArcLengthTable(_rmf_curves()[name])
    coefficients = unpack(table._buffer)[0]
    start = reference.perpendicular(np.array([0.0, 0.0, 1.0]), table.sample_by_distance(0.0, nu=1))
    fast = kernels.build_rmf(coefficients, start, tolerance)
    slow = reference.build_rmf(coefficients, start, tolerance)
    bounds, helpers, series, offsets, stats = fast
    assert bounds.shape[0] == stats[1] > table.spline.n_segments - 2
    np.testing.assert_array_equal(bounds, slow[0])
    np.testing.assert_array_equal(offsets, slow[3])
    np.testing.assert_allclose(helpers, slow[1], rtol=0, atol=1e-14)
    np.testing.assert_allclose(series, slow[2], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(stats[[1, 2, 3]], slow[4][[1, 2, 3]])
    np.testing.assert_allclose(stats[4:7], slow[4][4:7], rtol=0, atol=1e-12)
    # the error estimates: tails and cut terms where the rate is rounding noise differ by ulps
    np.testing.assert_allclose(stats[[0, 7, 8, 9]], slow[4][[0, 7, 8, 9]], rtol=1e-6, atol=1e-15)
