"""The frame kernels, their uncompiled source and their NumPy twin, on the same inputs.

Every behaviour test runs once per implementation (:mod:`twins`) of the node kernels
(:mod:`hermite._frames_kernels`: ``propagate_normals``, ``query_frames``), of the
rotation-minimizing ones (:mod:`hermite._rmf_kernels`: ``build_rmf``, ``query_rmf``) and of the
whole query (:mod:`hermite._frame_query_kernels`: ``orient``, ``orient_one``), against
ground truth:

* closed forms: candidates made perpendicular to their tangents (and flipped to face the
  previous normal); the double reflection, exact round a circle for the plane's and the inward
  normal; straight lines, where the carried normal turns only by the steps' twist; the up-vector
  and Frenet rules; hand-made rotation-minimizing pieces evaluated as Chebyshev sums; planar
  curves, whose rotation-minimizing normal keeps its components along the plane's normal;
* the rotation-minimizing frame as the solution of ``dN/ds = -(N . dT/ds) T``
  (:func:`test_frames.rmf_reference`, solve_ivp at rtol 1e-13);
* ``scipy.spatial.transform.Rotation`` for the quaternions;
* the public :class:`hermite.FrameTable` (the kernels as the library calls them);

and, with the tolerances at which the kernels and their twin agree, against the NumPy
reference. The whole query is also checked against the separate calls it replaced (the table's
parameter and tangent queries, then ``query_rmf`` or ``query_frames``): the same operations in
the same order, so the compiled kernel and its uncompiled source must equal them bit for bit,
in every mode, on chord and certified tables, open and closed, with and without roll. The
query tests take their nodes and pieces from real frame tables (built once) as well as from
small hand-made inputs.

Each propagation step is two reflections and a projection of O(1) vectors: a few ulp of
rounding, which rotations do not amplify along the chain, so the implementations agree to 1e-13
over 200 nodes.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import hermite
import twins
from hermite import ArcLengthTable, FrameTable, HermiteSpline, _frame_math, catmull_rom
from hermite import _frame_query_kernels as query_kernels
from hermite import _frames_kernels as kernels
from hermite import _frames_reference as reference
from hermite import _rmf_kernels as rmf_kernels
from hermite._frame_math import (
    EPS,
    FRENET,
    NODE_DISTANCE,
    NODE_NORMAL,
    NODE_POSITION,
    NODE_TANGENT,
    NODE_WIDTH,
    PARALLEL,
    ROTATION_MINIMIZING,
    STEP_EXACT,
    STEP_TWIST,
    STEP_WIDTH,
    UP_VECTOR,
    double_reflection,
    matrix_quaternions,
    perpendicular,
)
from hermite.frames import FRAME_MODES
from test_frames import (
    REFERENCE_ERROR,
    planar,
    rmf_reference,
    tilted_plane,
    vertical_seam_loop,
)
from test_frames import walk as random_walk

TOL = 1e-13
# Frames built from O(1) unit vectors in a few dozen operations (new checks; measured <= 7e-16)
FRAME_TOL = 1e-14
MODE_CODES = {"rotation_minimizing": ROTATION_MINIMIZING, "frenet": FRENET, "up_vector": UP_VECTOR}


def _matrix_quaternion_one(m, out):
    """The reference's batch :func:`matrix_quaternions` with the kernel helper's signature."""
    out[:] = matrix_quaternions(m[np.newaxis])[0]


IMPLEMENTATIONS = twins.implementations(
    [kernels, rmf_kernels, query_kernels],
    reference,
    [
        "propagate_normals",
        "query_frames",
        "build_rmf",
        "query_rmf",
        "matrix_quaternion",
        "orient",
        "orient_one",
    ],
    reference_adapters={"matrix_quaternion": _matrix_quaternion_one},
)
implementation = twins.fixture(IMPLEMENTATIONS)


def test_the_implementations_are_what_their_names_say():
    """kernel: compiled (unless JIT is off); py_func: its Python source; reference: the twin."""
    twins.check_implementations(IMPLEMENTATIONS, reference, adapted=["matrix_quaternion"])


# -- helpers -----------------------------------------------------------------------------------


def read_only(*arrays):
    for array in arrays:
        array.flags.writeable = False
    return arrays


def unit_rows(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def turned(normal, tangent, angle):
    """``normal`` (perpendicular to unit ``tangent``) turned by ``angle`` about it (Rodrigues)."""
    angle = np.asarray(angle)[..., np.newaxis]
    return np.cos(angle) * normal + np.sin(angle) * np.cross(tangent, normal)


def quaternion_gap(a, b):
    """Largest component gap between rows of quaternions, q and -q being one rotation."""
    return np.minimum(np.abs(a - b).max(axis=1), np.abs(a + b).max(axis=1))


def assert_public_frames(implementation, frames, d, got_frames, got_q):
    """The query's frames and quaternions are the FrameTable's own (exactly, for the kernel)."""
    public = np.stack(frames.frames_by_distance(d), axis=1)
    public_q = frames.orientation_by_distance(d)
    if implementation.name == "kernel":
        np.testing.assert_array_equal(got_frames, public)
        np.testing.assert_array_equal(got_q, public_q)
    np.testing.assert_allclose(got_frames, public, rtol=0, atol=1e-13)
    assert quaternion_gap(got_q, public_q).max() < 1e-13


def check_frames(frames, quaternions, tangents, body, tol=FRAME_TOL):
    """What every query gives: rows T (the tangents passed in), N and B = T x N orthonormal, and
    unit quaternions in canonical sign that take the body's axes onto them (scipy)."""
    assert np.all(np.isfinite(frames))
    assert np.all(np.isfinite(quaternions))
    np.testing.assert_array_equal(frames[:, 0], tangents)
    t, n, b = frames[:, 0], frames[:, 1], frames[:, 2]
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, rtol=0, atol=tol)
    np.testing.assert_allclose(np.sum(t * n, axis=1), 0.0, rtol=0, atol=tol)
    np.testing.assert_allclose(b, np.cross(t, n), rtol=0, atol=tol)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all((quaternions[:, 0] > 0.0) | (np.abs(quaternions[:, 0]) < 1e-12))
    rotation = Rotation.from_quat(quaternions, scalar_first=True).as_matrix()  # not hermite's
    np.testing.assert_allclose(rotation @ body, np.swapaxes(frames, 1, 2), rtol=0, atol=tol)


def run_query_frames(implementation, *args):
    """``implementation.query_frames`` into new (NaN-filled) frames and quaternions."""
    m = args[5].shape[0]
    frames, quaternions = np.full((m, 3, 3), np.nan), np.full((m, 4), np.nan)
    implementation.query_frames(*args, frames, quaternions)
    return frames, quaternions


def run_query_rmf(implementation, *args):
    """``implementation.query_rmf`` into new (NaN-filled) frames and quaternions."""
    m = args[4].shape[0]
    frames, quaternions = np.full((m, 3, 3), np.nan), np.full((m, 4), np.nan)
    implementation.query_rmf(*args, frames, quaternions)
    return frames, quaternions


GODOT_BODY = np.ascontiguousarray(
    np.stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], np.cross([0.0, 0.0, -1.0], [0.0, 1.0, 0.0])], 1)
)
read_only(GODOT_BODY)


# -- propagate_normals -------------------------------------------------------------------------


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
def test_propagate_normals_matches_reference(implementation, seed, n, align):
    positions, tangents, candidates, valid = inputs(seed, n)
    expected = np.full((n, 3), np.nan)
    got = np.full((n, 3), np.nan)
    reference.propagate_normals(positions, tangents, candidates, valid, align, expected)
    implementation.propagate_normals(positions, tangents, candidates, valid, align, got)
    np.testing.assert_allclose(got, expected, rtol=0, atol=TOL)
    # unit normals perpendicular to the tangents
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0, rtol=0, atol=TOL)
    np.testing.assert_allclose(np.sum(got * tangents, axis=1), 0.0, rtol=0, atol=TOL)
    # the valid nodes take their candidates made perpendicular (node 0 never flips)
    own = perpendicular(candidates, tangents)
    along = np.sum(got * own, axis=1)[valid]
    np.testing.assert_allclose(np.abs(along), 1.0, rtol=0, atol=TOL)
    assert along[0] > 0.0
    if not align:
        np.testing.assert_allclose(got[valid], own[valid], rtol=0, atol=TOL)


def test_propagate_normals_reads_read_only_inputs_and_leaves_them_alone(implementation):
    positions, tangents, candidates, valid = inputs(4, 50)
    copies = [a.copy() for a in (positions, tangents, candidates, valid)]
    writable = np.full((50, 3), np.nan)
    implementation.propagate_normals(*copies, True, writable)
    read_only(positions, tangents, candidates, valid)
    got = np.full((50, 3), np.nan)
    implementation.propagate_normals(positions, tangents, candidates, valid, True, got)
    for a, b in zip((positions, tangents, candidates, valid), copies, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(got, writable)


def test_valid_nodes_take_their_candidates_and_align_flips_them(implementation):
    positions, tangents, candidates, valid = inputs(3, 30)  # every node valid
    assert valid.all()
    expected = candidates - np.sum(candidates * tangents, axis=1, keepdims=True) * tangents
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    plain = np.empty((30, 3))
    implementation.propagate_normals(positions, tangents, candidates, valid, False, plain)
    np.testing.assert_allclose(plain, expected, rtol=0, atol=TOL)
    aligned = np.empty((30, 3))
    implementation.propagate_normals(positions, tangents, candidates, valid, True, aligned)
    # align: each candidate, as given, is flipped when it faces away from the previous normal
    signs = np.ones(30)
    for k in range(1, 30):
        signs[k] = -1.0 if candidates[k] @ (signs[k - 1] * plain[k - 1]) < 0.0 else 1.0
    assert np.any(signs < 0.0)
    np.testing.assert_allclose(aligned, signs[:, None] * plain, rtol=0, atol=TOL)


def circle(angles):
    """Points and unit tangents of the unit circle in the xy plane at ``angles``."""
    zero = np.zeros_like(angles)
    positions = np.column_stack([np.cos(angles), np.sin(angles), zero])
    tangents = np.column_stack([-np.sin(angles), np.cos(angles), zero])
    return positions, tangents


def circle_normals(positions, normal):
    """The exact rotation-minimizing normals round the unit circle: ``"plane"`` (+Z) or inward."""
    if normal == "plane":
        return np.broadcast_to([0.0, 0.0, 1.0], positions.shape).copy()
    return -positions


def test_double_reflection_is_exact_on_a_circle():
    # for a circular arc the rotation-minimizing normal is the plane normal or the inward
    # normal (both turn with the arc); the double reflection reproduces them for any step
    angles = np.linspace(0.0, 2.5, 9)
    positions, tangents = circle(angles)
    up = np.broadcast_to([0.0, 0.0, 1.0], positions.shape)
    carried = double_reflection(positions[:-1], tangents[:-1], up[:-1], positions[1:], tangents[1:])
    np.testing.assert_allclose(carried, up[1:], rtol=0, atol=1e-15)
    inward = -positions
    carried = double_reflection(
        positions[:-1], tangents[:-1], inward[:-1], positions[1:], tangents[1:]
    )
    np.testing.assert_allclose(carried, inward[1:], rtol=0, atol=1e-14)


@pytest.mark.parametrize("normal", ["plane", "inward"])
def test_propagate_normals_carries_exactly_round_a_circle(implementation, normal):
    # only node 0 is valid: every other normal is carried, and round a circle the double
    # reflection is exact for steps of any size (here up to 2.4 rad)
    angles = np.concatenate([[0.0], np.cumsum(np.random.default_rng(1).uniform(0.05, 2.4, 12))])
    positions, tangents = circle(angles)
    exact = circle_normals(positions, normal)
    candidates = np.random.default_rng(2).normal(size=positions.shape)  # ignored after node 0
    candidates[0] = exact[0] + 0.5 * tangents[0]  # made perpendicular: the exact normal
    valid = np.zeros(angles.size, dtype=bool)
    valid[0] = True
    for align in (False, True):
        got = np.full(positions.shape, np.nan)
        implementation.propagate_normals(positions, tangents, candidates, valid, align, got)
        np.testing.assert_allclose(got, exact, rtol=0, atol=1e-14)


# -- quaternions -------------------------------------------------------------------------------


def test_matrix_quaternions_against_scipy():
    rotations = Rotation.random(500, random_state=3)
    matrices = np.ascontiguousarray(rotations.as_matrix())
    expected = rotations.as_quat()[:, [3, 0, 1, 2]]  # scipy is scalar-last
    ours = matrix_quaternions(matrices)
    gap = quaternion_gap(ours, expected)
    assert gap.max() < 1e-14
    assert np.all(ours[:, 0] >= 0.0)


def half_turns():
    """Rotations by pi, ``2 a a^T - I`` (symmetric to the last bit: w = 0 exactly, and the sign
    rule falls to x, then y, then z), the identity, and their quaternions in canonical sign."""
    axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, -1], [-1, 0, 1], [1, -2, 2]]
    axes = np.array(axes, dtype=float)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    matrices = 2.0 * axes[:, :, np.newaxis] * axes[:, np.newaxis, :] - np.eye(3)
    expected = np.column_stack([np.zeros(len(axes)), axes])  # w = cos(pi/2), v = sin(pi/2) a
    first = np.argmax(expected != 0.0, axis=1)
    expected *= np.sign(expected[np.arange(len(axes)), first])[:, np.newaxis]
    matrices = np.concatenate([matrices, np.eye(3)[np.newaxis]])
    return matrices, np.concatenate([expected, [[1.0, 0.0, 0.0, 0.0]]])


def test_matrix_quaternion_against_scipy(implementation):
    """The kernels' one-matrix helper (and the reference's batch) against scipy, canonical sign."""
    rotations = Rotation.random(200, random_state=5)
    matrices = np.ascontiguousarray(rotations.as_matrix())
    expected = rotations.as_quat(scalar_first=True)
    ours = np.full((200, 4), np.nan)
    for m, out in zip(matrices, ours, strict=True):
        implementation.matrix_quaternion(m, out)
    assert quaternion_gap(ours, expected).max() < 1e-14
    assert np.all(ours[:, 0] > 0.0)
    matrices, expected = half_turns()
    ours = np.full(expected.shape, np.nan)
    for m, out in zip(matrices, ours, strict=True):
        implementation.matrix_quaternion(np.ascontiguousarray(m), out)
    np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-15)
    assert (
        quaternion_gap(ours, Rotation.from_matrix(matrices).as_quat(scalar_first=True)).max()
        < 1e-15
    )
    assert not np.any(np.signbit(ours[ours == 0.0]))  # no -0.0


# -- query_frames: hand-made nodes -------------------------------------------------------------

LINE = np.array([2.0, 1.0, 2.0]) / 3.0  # a straight line's direction
LINE_NORMAL = np.array([1.0, -2.0, 0.0]) / np.sqrt(5.0)  # perpendicular to it
LINE_START = np.array([0.5, -1.0, 2.0])
LINE_NODES = np.array([0.0, 0.7, 1.5, 1.6, 3.0])
LINE_TWISTS = np.array([0.4, -1.1, 0.25, 2.0])


def line_case(exact, direction=LINE, normal=LINE_NORMAL, m=60, seed=0):
    """Nodes along a straight line whose normals turn by the steps' twists, and queries.

    Along a straight line the double reflection carries a normal unchanged, so the carried
    normal at ``d`` is the first one turned by the twists interpolated linearly in distance.
    """
    rng = np.random.default_rng(seed)
    cumulative = np.concatenate([[0.0], np.cumsum(LINE_TWISTS)])
    nodes = np.empty((LINE_NODES.size, NODE_WIDTH))
    nodes[:, NODE_DISTANCE] = LINE_NODES
    nodes[:, NODE_POSITION : NODE_POSITION + 3] = LINE_START + np.outer(LINE_NODES, direction)
    nodes[:, NODE_TANGENT : NODE_TANGENT + 3] = direction
    nodes[:, NODE_NORMAL : NODE_NORMAL + 3] = turned(normal, direction, cumulative)
    steps = np.empty((LINE_TWISTS.size, STEP_WIDTH))
    steps[:, STEP_TWIST] = LINE_TWISTS
    steps[:, STEP_EXACT] = exact
    d = np.concatenate([rng.uniform(0.0, LINE_NODES[-1], m - LINE_NODES.size), LINE_NODES])
    positions = LINE_START + np.outer(d, direction)
    tangents = np.ascontiguousarray(np.broadcast_to(direction, positions.shape))
    carried = turned(normal, direction, np.interp(d, LINE_NODES, cumulative))
    step = np.clip(np.searchsorted(LINE_NODES, d, side="right") - 1, 0, LINE_TWISTS.size - 1)
    angles = rng.uniform(-3.0, 3.0, d.size)
    return nodes, steps, d, positions, tangents, carried, step, angles


@pytest.mark.parametrize("mode", ["rotation_minimizing", "frenet", "up_vector"])
def test_query_frames_carries_along_a_straight_line_by_the_twist(implementation, mode):
    # no step exact: every mode carries the normal, turned by its share of the step's twist
    nodes, steps, d, positions, tangents, carried, _, angles = line_case(exact=0.0)
    curvatures = np.random.default_rng(3).normal(size=positions.shape)  # not read
    up = np.array([0.0, 0.0, 1.0])
    args = (nodes, steps, MODE_CODES[mode], up, 0.0, d, positions, tangents, curvatures)
    frames, quaternions = run_query_frames(implementation, *read_only(*args[:2]), *args[2:],
                                           angles, GODOT_BODY)  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    np.testing.assert_allclose(frames[:, 1], turned(carried, LINE, angles), rtol=0, atol=1e-14)


def test_query_frames_follows_the_up_vector_where_its_steps_are_exact(implementation):
    exact = np.array([1.0, 0.0, 1.0, 0.0])
    nodes, steps, d, positions, tangents, carried, step, angles = line_case(exact)
    up = np.array([0.0, 0.6, 0.8])  # not parallel to the line
    rule = perpendicular(up, LINE)
    frames, quaternions = run_query_frames(
        implementation, nodes, steps, UP_VECTOR, up, 0.0, d, positions, tangents, tangents,
        angles, GODOT_BODY,
    )  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    ruled = exact[step] == 1.0
    assert 0 < ruled.sum() < d.size
    expected = np.where(ruled[:, np.newaxis], rule, carried)
    np.testing.assert_allclose(frames[:, 1], turned(expected, LINE, angles), rtol=0, atol=1e-14)


def test_query_frames_falls_back_where_the_tangent_is_parallel_to_up(implementation):
    # nodes up the z axis with up = z: |T x up| <= PARALLEL carries the normal (x, turned by
    # the twists), a tangent tilted past PARALLEL takes the rule (~ -y for a tilt towards +y)
    direction, normal = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    nodes, steps, d, positions, tangents, carried, _, _ = line_case(1.0, direction, normal)
    tilts = np.zeros(d.size)
    tilts[1::3] = 0.5 * PARALLEL
    tilts[2::3] = 2.0 * PARALLEL
    # not at the nodes themselves: with no step to reflect across, the second reflection alone
    # would mirror the normal in the plane of the two tangents
    tilts[-LINE_NODES.size :] = 0.0
    tangents = np.column_stack([np.zeros(d.size), tilts, np.ones(d.size)])
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    frames, quaternions = run_query_frames(
        implementation, nodes, steps, UP_VECTOR, direction, 0.0, d, positions, tangents,
        tangents, np.zeros(d.size), GODOT_BODY,
    )  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    below = tilts <= PARALLEL  # within the tilt (measured: 4e-10 and 2e-9)
    np.testing.assert_allclose(frames[below, 1], carried[below], rtol=0, atol=1e-8)
    np.testing.assert_allclose(
        frames[~below, 1], np.broadcast_to([0.0, -1.0, 0.0], (np.sum(~below), 3)), rtol=0, atol=1e-8
    )


def test_query_frames_follows_the_curvature_on_the_carried_side(implementation):
    # Frenet, where the step is exact and |K| > threshold: K made perpendicular to T, flipped
    # to the carried normal's side; elsewhere the carried normal
    exact = np.array([1.0, 1.0, 0.0, 1.0])
    nodes, steps, d, positions, tangents, carried, step, angles = line_case(exact, seed=4)
    rng = np.random.default_rng(5)
    curvatures = rng.normal(size=positions.shape) * rng.choice([0.1, 3.0], size=(d.size, 1))
    threshold = 0.5
    candidates = perpendicular(curvatures, tangents)
    side = np.sign(np.sum(candidates * carried, axis=1))[:, np.newaxis]
    ruled = (exact[step] == 1.0) & (np.linalg.norm(curvatures, axis=1) > threshold)
    assert 0 < ruled.sum() < d.size
    assert np.any(side[ruled] < 0.0)
    assert np.any(side[ruled] > 0.0)
    expected = np.where(ruled[:, np.newaxis], side * candidates, carried)
    frames, quaternions = run_query_frames(
        implementation, nodes, steps, FRENET, np.array([0.0, 0.0, 1.0]), threshold, d,
        positions, tangents, curvatures, angles, GODOT_BODY,
    )  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    np.testing.assert_allclose(frames[:, 1], turned(expected, LINE, angles), rtol=0, atol=1e-14)


@pytest.mark.parametrize("normal", ["plane", "inward"])
def test_query_frames_carries_exactly_round_a_circle(implementation, normal):
    # nodes round the unit circle (distance = angle), queries anywhere on it: one double
    # reflection from the node before reaches the exact normal, whatever the step
    node_angles = np.array([0.0, 0.3, 1.9, 2.0, 4.1, 6.0])
    node_positions, node_tangents = circle(node_angles)
    node_normals = circle_normals(node_positions, normal)
    nodes = np.column_stack([node_angles, node_positions, node_tangents, node_normals])
    steps = np.zeros((node_angles.size - 1, STEP_WIDTH))
    d = np.concatenate([np.random.default_rng(6).uniform(0.0, 6.0, 50), node_angles])
    positions, tangents = circle(d)
    exact = circle_normals(positions, normal)
    frames, quaternions = run_query_frames(
        implementation, nodes, steps, ROTATION_MINIMIZING, np.array([0.0, 0.0, 1.0]), 0.0, d,
        positions, tangents, tangents, np.zeros(d.size), GODOT_BODY,
    )  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    np.testing.assert_allclose(frames[:, 1], exact, rtol=0, atol=1e-14)


# -- query_frames: nodes of real frame tables --------------------------------------------------


def node_curve(name):
    """Random points with a vertical step (open or closed), or a loop with a vertical run."""
    if name == "seam-loop":  # frenet and up-vector frames are carried along the vertical run
        return np.random.default_rng(9), vertical_seam_loop()
    closed = name == "closed"
    rng = np.random.default_rng(7 + closed)
    points = rng.normal(size=(9, 3)) * 3.0
    points[4] = points[3] + [0.0, 0.0, 1.0]  # a vertical step: up-vector frames carry there
    return rng, catmull_rom(points, closed=closed)


@functools.cache
def node_case(name, mode):
    """A frame table, 400 random distances and both ends, and its query inputs (read-only)."""
    rng, spline = node_curve(name)
    table = ArcLengthTable(spline)
    frames = FrameTable(table, mode=mode, forward_axis=(0, 0, -1), up_axis=(0, 1, 0))
    d = np.concatenate([rng.uniform(0, table.length, 400), [0.0, table.length]])
    positions = table.sample_by_distance(d)
    tangents = table.sample_by_distance(d, nu=1)
    curvatures = table.sample_by_distance(d, nu=2)
    angles = np.random.default_rng(0).uniform(-3, 3, d.shape)
    inputs = read_only(d, positions, tangents, curvatures, angles)
    return table, frames, inputs


def node_query(frames, threshold, inputs):
    """The query kernel's arguments for a frame table's nodes at ``inputs``."""
    return (frames._nodes, frames._steps, MODE_CODES[frames.mode], frames._up, threshold,
            *inputs, frames.body_axes)  # fmt: skip


@functools.cache
def node_reference(name, mode, threshold):
    """The reference's frames and quaternions for :func:`node_case` (computed once)."""
    _, frames, inputs = node_case(name, mode)
    return read_only(*run_query_frames(reference, *node_query(frames, threshold, inputs)))


@pytest.mark.parametrize("mode", ["frenet", "up_vector"])
@pytest.mark.parametrize("name", ["open", "closed", "seam-loop"])
def test_query_frames_matches_reference(implementation, name, mode):
    _, frames, inputs = node_case(name, mode)
    assert frames._nodes.shape == (frames._steps.shape[0] + 1, NODE_WIDTH)
    np.testing.assert_array_equal(frames.node_distances, frames._nodes[:, NODE_DISTANCE])
    if name == "seam-loop":  # both the mode's rule and the carried normal are queried
        assert 0.0 < frames._steps[:, STEP_EXACT].mean() < 1.0
    # the old fixed threshold and the table's own
    for threshold in (0.05, frames._curvature_threshold):
        fast_frames, fast_q = run_query_frames(
            implementation, *node_query(frames, threshold, inputs)
        )
        slow_frames, slow_q = node_reference(name, mode, threshold)
        np.testing.assert_allclose(fast_frames, slow_frames, rtol=0, atol=1e-13)
        # the same rotation: q and -q are one (the sign rule could differ where w rounds to 0)
        assert quaternion_gap(fast_q, slow_q).max() < 1e-13
        check_frames(fast_frames, fast_q, inputs[2], frames.body_axes)


@pytest.mark.parametrize("mode", ["frenet", "up_vector"])
@pytest.mark.parametrize("name", ["open", "closed", "seam-loop"])
def test_query_frames_gives_the_tables_frames_and_rule(implementation, name, mode):
    # what FrameTable passes (no roll: zero angles), its node normals at its nodes and the
    # mode's rule on exact steps
    table, frames, (d, *_) = node_case(name, mode)
    if table.spline.closed:
        d = np.minimum(d % table.length, table.length)  # as FrameTable wraps them
    nodes = frames._nodes
    d = np.concatenate([d, nodes[:-1, NODE_DISTANCE]])  # the last node ends the last step
    positions = table.sample_by_distance(d)
    tangents = table.sample_by_distance(d, nu=1)
    curvatures = table.sample_by_distance(d, nu=2) if mode == "frenet" else tangents
    args = (nodes, frames._steps, MODE_CODES[mode], frames._up, frames._curvature_threshold, d,
            positions, tangents, curvatures, np.zeros(d.size), frames.body_axes)  # fmt: skip
    got_frames, got_q = run_query_frames(implementation, *args)
    check_frames(got_frames, got_q, tangents, frames.body_axes)
    assert_public_frames(implementation, frames, d, got_frames, got_q)
    # at each node (but the last): the node's normal
    at_nodes = got_frames[-(nodes.shape[0] - 1) :, 1]
    node_normals = nodes[:-1, NODE_NORMAL : NODE_NORMAL + 3]
    np.testing.assert_allclose(at_nodes, node_normals, rtol=0, atol=1e-14)
    # on exact steps, the rule's normal
    step = np.clip(np.searchsorted(nodes[:, 0], d, side="right") - 1, 0, nodes.shape[0] - 2)
    exact = frames._steps[step, STEP_EXACT] == 1.0
    if mode == "up_vector":
        rule = perpendicular(np.broadcast_to(frames._up, tangents.shape), tangents)
        ruled = exact & (np.linalg.norm(np.cross(tangents, frames._up), axis=1) > PARALLEL)
    else:
        rule = perpendicular(curvatures, tangents)
        ruled = exact & (np.linalg.norm(curvatures, axis=1) > frames._curvature_threshold)
        # on the carried normal's side (the side rule itself is checked on hand-made nodes)
        rule *= np.sign(np.sum(rule * got_frames[:, 1], axis=1))[:, np.newaxis]
    assert ruled.mean() > 0.5
    np.testing.assert_allclose(got_frames[ruled, 1], rule[ruled], rtol=0, atol=1e-14)


# -- rotation-minimizing pieces ----------------------------------------------------------------


def chebyshev_sum(coefficients, x):
    return sum(c * np.cos(k * np.arccos(x)) for k, c in enumerate(coefficients))


def test_query_rmf_on_hand_made_pieces(implementation):
    # three pieces (the segment [2, 3] a skipped point segment): the last piece starting at or
    # before u (the first before them all), its variable clipped to [-1, 1]; the normal is
    # cos(phi) R + sin(phi) T x R with R the helper made perpendicular, then the angles
    rng = np.random.default_rng(8)
    bounds = np.array([[0.0, 0.5], [0.5, 2.0], [3.0, 4.0]])
    helpers = unit_rows(rng, 3)
    pieces = [[0.3, 0.2], [-1.0, 0.5, 0.25], [2.0, 0.0, -0.4, 0.1, 0.05]]
    series = np.concatenate(pieces)
    offsets = np.cumsum([0] + [len(p) for p in pieces])
    u = np.concatenate([[-0.5, 0.0, 0.25, 0.5, 1.0, 2.0, 2.5, 3.0, 3.7, 4.0, 5.0],
                        rng.uniform(-0.5, 4.5, 40)])  # fmt: skip
    tangents = unit_rows(rng, u.size)
    angles = rng.uniform(-3.0, 3.0, u.size)
    frames, quaternions = run_query_rmf(
        implementation, *read_only(bounds, helpers, series, offsets), u, tangents, angles,
        GODOT_BODY,
    )  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    piece = np.maximum(np.searchsorted(bounds[:, 0], u, side="right") - 1, 0)
    a, b = bounds[piece, 0], bounds[piece, 1]
    x = np.clip(2.0 * (u - a) / (b - a) - 1.0, -1.0, 1.0)
    phi = np.array([chebyshev_sum(pieces[p], x_q) for p, x_q in zip(piece, x, strict=True)])
    r = perpendicular(helpers[piece], tangents)
    expected = turned(turned(r, tangents, phi), tangents, angles)
    np.testing.assert_allclose(frames[:, 1], expected, rtol=0, atol=1e-14)


def plane_points():
    """Random points in a plane that no axis lies in."""
    return planar(23, [0, 1]) @ np.stack([*tilted_plane(), [0.0, 0.0, 1.0]])


def _rmf_curves():
    """A helix, a random walk, a closed loop (planar: its heights sin(3 t) vanish at its points),
    a curve with zero tangents and a repeated point, a straight stop, a hairpin and a turn, a
    planar curve and a closed random walk."""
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
        "plane": catmull_rom(plane_points()),
        "closed-walk": catmull_rom(random_walk(11, 7), closed=True),
    }


RMF_CURVES = list(_rmf_curves())


@functools.cache
def rmf_table(name):
    """The curve's certified table (1e-12: the ODE's distances) and the first normal."""
    table = ArcLengthTable(_rmf_curves()[name], tolerance=1e-12)
    start = perpendicular(np.array([0.0, 0.0, 1.0]), table.sample_by_distance(0.0, nu=1))
    return table, read_only(start)[0]


@functools.cache
def built(implementation_name, name, tolerance):
    """An implementation's rotation-minimizing pieces of a curve (read-only, built once)."""
    table, start = rmf_table(name)
    (coefficients,) = read_only(np.array(table.spline.coefficients, order="C"))
    build = IMPLEMENTATIONS[implementation_name].build_rmf
    return read_only(*build(coefficients, start, tolerance))


def rmf_estimate(stats):
    """FrameTable's max_error from a build's stats: the estimates and the rounding allowance."""
    estimates = stats[0] + stats[7] + math.sqrt(stats[8]) + stats[9]
    return estimates + 16.0 * EPS * (1.0 + math.sqrt(stats[1]))


@pytest.mark.parametrize("tolerance", [1e-10, 1e-7])
@pytest.mark.parametrize("name", RMF_CURVES)
def test_build_rmf_matches_reference(implementation, name, tolerance):
    # the same pieces (the decisions agree), and the same values to rounding: the series are
    # sums of 17 values of O(1), the end normal is carried through every piece
    table, _ = rmf_table(name)
    bounds, helpers, series, offsets, stats = built(implementation.name, name, tolerance)
    slow = built("reference", name, tolerance)
    assert bounds.shape[0] == stats[1] > table.spline.n_segments - 2
    np.testing.assert_array_equal(bounds, slow[0])
    np.testing.assert_array_equal(offsets, slow[3])
    np.testing.assert_allclose(helpers, slow[1], rtol=0, atol=1e-14)
    np.testing.assert_allclose(series, slow[2], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(stats[[1, 2, 3]], slow[4][[1, 2, 3]])
    np.testing.assert_allclose(stats[4:7], slow[4][4:7], rtol=0, atol=1e-12)
    # the error estimates: tails and cut terms where the rate is rounding noise differ by ulps
    np.testing.assert_allclose(stats[[0, 7, 8, 9]], slow[4][[0, 7, 8, 9]], rtol=1e-6, atol=1e-15)
    # the layout: pieces tile the segments that move, in order; 2 to 18 terms each; unit
    # helpers; the end normal unit and perpendicular to the first tangent
    assert offsets.dtype == np.int64
    assert offsets[0] == 0
    assert offsets[-1] == series.size
    assert np.all((np.diff(offsets) >= 2) & (np.diff(offsets) <= 18))
    c = table.spline.coefficients
    moving = np.flatnonzero(np.any(c[:, 1:] != 0.0, axis=(1, 2)))
    assert bounds[0, 0] == moving[0]
    assert bounds[-1, 1] == moving[-1] + 1
    assert np.all(bounds[:, 0] < bounds[:, 1])
    gaps = bounds[1:, 0] != bounds[:-1, 1]  # only over skipped point segments
    for low, high in zip(bounds[:-1, 1][gaps], bounds[1:, 0][gaps], strict=True):
        assert low == int(low)
        assert high == int(high)
        assert not np.isin(np.arange(int(low), int(high)), moving).any()
    np.testing.assert_allclose(np.linalg.norm(helpers, axis=1), 1.0, rtol=0, atol=1e-15)
    first_tangent = table.sample_by_distance(0.0, nu=1)
    np.testing.assert_allclose(np.linalg.norm(stats[4:7]), 1.0, rtol=0, atol=1e-15)
    assert abs(stats[4:7] @ first_tangent) < 1e-15
    assert 0 <= stats[2] <= stats[1]
    assert 0 <= stats[3] <= stats[1]


@functools.cache
def rmf_truth(name):
    """Distances (both ends, the knots, 60 random ones) and the exact rotation-minimizing
    normals there from the first normal: planar curves in closed form, others by the ODE."""
    table, start = rmf_table(name)
    knots = table.distance_at(np.arange(table.spline.n_segments + 0.0))
    s = np.unique(np.concatenate([knots, np.random.default_rng(12).uniform(0, table.length, 60),
                                  [table.length]]))  # fmt: skip
    tangents = table.sample_by_distance(s, nu=1)
    if name == "plane":  # the components along the plane's normal n and along T x n stay
        points = plane_points()
        n = np.cross(points[1] - points[0], points[2] - points[0])
        n /= np.linalg.norm(n)
        exact = (start @ n) * n + (start @ np.cross(tangents[0], n)) * np.cross(tangents, n)
    else:
        exact = rmf_reference(table, start, s)
    exact = perpendicular(exact, tangents)  # transported, not renormalised
    return s, tangents, exact


def signed_angles(a, b, axis):
    return np.arctan2(np.sum(np.cross(a, b) * axis, axis=1), np.sum(a * b, axis=1))


@pytest.mark.parametrize("tolerance", [1e-10, 1e-7])
@pytest.mark.parametrize("name", ["helix", "loop", "plane", "closed-walk"])
def test_rmf_pieces_follow_the_ode_within_their_estimate(implementation, name, tolerance):
    # build and query by the same implementation; the angle from the exact normal stays within
    # the build's own estimate (FrameTable's max_error), which stays within the tolerance
    table, _ = rmf_table(name)
    bounds, helpers, series, offsets, stats = built(implementation.name, name, tolerance)
    estimate = rmf_estimate(stats)
    assert 0.0 < estimate <= tolerance
    s, tangents, exact = rmf_truth(name)
    s, tangents, exact, end = s[:-1], tangents[:-1], exact[:-1], exact[-1]  # L wraps to 0
    frames, quaternions = run_query_rmf(
        implementation, bounds, helpers, series, offsets, table.param_at(s), tangents,
        np.zeros(s.size), GODOT_BODY,
    )  # fmt: skip
    check_frames(frames, quaternions, tangents, GODOT_BODY)
    worst = np.abs(signed_angles(exact, frames[:, 1], tangents)).max()
    assert worst <= estimate + REFERENCE_ERROR
    if table.spline.closed:  # the end normal, where the tangent is the first again
        gap = signed_angles(end[np.newaxis], stats[np.newaxis, 4:7], tangents[:1])
        assert abs(gap[0]) <= estimate + REFERENCE_ERROR


@functools.cache
def rmf_case(closed):
    rng, spline = node_curve("closed" if closed else "open")
    table = ArcLengthTable(spline)
    frames = FrameTable(table, forward_axis=(0, 0, -1), up_axis=(0, 1, 0))
    d = np.concatenate([rng.uniform(0, table.length, 400), [0.0, table.length]])
    angles = np.random.default_rng(0).uniform(-3, 3, d.shape)
    args = (
        frames._bounds, frames._helpers, frames._series, frames._offsets,
        *read_only(table.param_at(d), table.sample_by_distance(d, nu=1), angles),
        frames.body_axes,
    )  # fmt: skip
    return table, frames, d, args, read_only(*run_query_rmf(reference, *args))


@pytest.mark.parametrize("closed", [False, True])
def test_query_rmf_matches_reference(implementation, closed):
    table, frames, d, args, (slow_frames, slow_q) = rmf_case(closed)
    fast_frames, fast_q = run_query_rmf(implementation, *args)
    np.testing.assert_allclose(fast_frames, slow_frames, rtol=0, atol=1e-13)
    # the same rotation: q and -q are one (the sign rule could differ where w rounds to 0)
    assert quaternion_gap(fast_q, slow_q).max() < 1e-13
    np.testing.assert_allclose(np.linalg.norm(fast_q, axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all((fast_q[:, 0] > 0.0) | (np.abs(fast_q[:, 0]) < 1e-12))
    check_frames(fast_frames, fast_q, args[5], frames.body_axes)
    # with FrameTable's angles (the holonomy spread over a lap; no roll): its frames
    if closed:
        d = np.minimum(d % table.length, table.length)
        assert frames.holonomy != 0.0
    tangents = table.sample_by_distance(d, nu=1)
    got_frames, got_q = run_query_rmf(
        implementation, *args[:4], table.param_at(d), tangents,
        frames.holonomy * d / table.length, frames.body_axes,
    )  # fmt: skip
    assert_public_frames(implementation, frames, d, got_frames, got_q)


# -- FrameTable through the public API ---------------------------------------------------------


def test_scalar_frame_queries_equal_the_batch_path():
    points = np.random.default_rng(2).normal(size=(7, 3)) * 2.0
    roll = ([0.0, 1.0], [0.0, 0.3])
    for closed in (False, True):
        table = ArcLengthTable(catmull_rom(points, closed=closed))
        for mode in ("rotation_minimizing", "frenet", "up_vector"):
            frames = FrameTable(table, mode=mode, roll=roll)
            d = np.linspace(-1.0, table.length + 1.0, 41)
            batch = frames.orientation_by_distance(d)
            one_by_one = np.array([frames.orientation_by_distance(float(x)) for x in d])
            np.testing.assert_allclose(one_by_one, batch, rtol=0, atol=1e-15)
            assert frames.orientation_by_distance(1.5).shape == (4,)
            # the one-call layer gives the same frames
            np.testing.assert_array_equal(
                hermite.orientation_by_distance(table, d, mode=mode, roll=roll), batch
            )
            kept = hermite.frame_table(table, mode=mode)
            np.testing.assert_array_equal(
                kept.orientation_by_distance(d),
                FrameTable(table, mode=mode).orientation_by_distance(d),
            )


# -- the whole query in one kernel (orient, orient_one) ----------------------------------------

ROLLS = {  # roll keys as fractions of the length, and their angles (radians)
    "none": None,
    "keys": ([0.1, 0.35, 0.5, 0.9], [0.4, -1.2, 0.3, 2.0]),
    "lap": ([0.0, 0.6, 1.0], [0.5, -0.4, 0.5]),  # a key a lap after the first (closed curves)
}


@functools.cache
def orient_case(closed, kind, mode, roll):
    """A frame table on a chord or certified table, with roll keys, and its query distances.

    The distances run past both ends (wrapped or clamped), and hit the ends, zeros of both
    signs, a roll key and the nodes or pieces' starts.
    """
    _, spline = node_curve("closed" if closed else "open")
    table = ArcLengthTable(spline, **({"samples_per_segment": 6} if kind == "chord" else {}))
    length = table.length
    keys = None
    if ROLLS[roll] is not None:
        fractions, angles = ROLLS[roll]
        keys = (np.array(fractions) * length, np.array(angles))
    frames = FrameTable(table, mode=mode, roll=keys, forward_axis=(0, 0, -1), up_axis=(0, 1, 0))
    rng = np.random.default_rng(hash((closed, kind, mode, roll)) % 2**32)
    starts = frames._bounds[:, 0] if mode == "rotation_minimizing" else frames.node_distances
    d = np.concatenate([
        rng.uniform(-0.3 * length, 1.3 * length, 30),
        [0.0, -0.0, length, -1e-300, length * (1.0 - 1e-16), 2.5 * length, -length],
        np.asarray(starts[:4], dtype=float)[: 4 if mode != "rotation_minimizing" else 0],
        [0.35 * length],
    ])  # fmt: skip
    return table, frames, read_only(d)[0]


def separate_calls(frames, d, clamp):
    """FrameTable's query as it was before :func:`orient`: the table's queries, then the mode's
    query kernel (compiled), with the angles summed in NumPy. Returns frames and quaternions."""
    table = frames.table
    length, closed = table.length, table.spline.closed
    flat = np.minimum(d % length, length) if closed else np.clip(d, 0.0, length)
    tangents = table.sample_by_distance(flat, nu=1)
    angles = np.zeros(flat.shape)
    if closed:
        angles += frames.holonomy * flat / length
    if frames._roll is not None:
        angles += _frame_math.roll_angles(frames._roll, flat)
    if frames.mode == "rotation_minimizing":
        return run_query_rmf(
            rmf_kernels, frames._bounds, frames._helpers, frames._series,
            frames._offsets, table._u_at(flat), tangents, angles, frames.body_axes,
        )  # fmt: skip
    curvatures = table.sample_by_distance(flat, nu=2) if frames.mode == "frenet" else tangents
    return run_query_frames(
        kernels, frames._nodes, frames._steps, MODE_CODES[frames.mode], frames._up,
        frames._curvature_threshold or 0.0, flat, table.sample_by_distance(flat), tangents,
        curvatures, angles, frames.body_axes,
    )  # fmt: skip


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize("kind", ["certified", "chord"])
@pytest.mark.parametrize(  # a key a lap after the first is for loops
    ("closed", "roll"), [(False, "none"), (False, "keys"), (True, "none"), (True, "keys"),
                         (True, "lap")],
)  # fmt: skip
def test_orient_equals_the_separate_calls(implementation, closed, kind, mode, roll):
    table, frames, d = orient_case(closed, kind, mode, roll)
    expected_frames, expected_q = separate_calls(frames, d, True)
    out = np.full((d.size, 13), np.nan)  # quaternions and frames (width 4: the public tests)
    assert implementation.orient(table._buffer, frames._buffer, d, True, out) == -1
    got_q, got_frames = out[:, :4], out[:, 4:].reshape(-1, 3, 3)
    if implementation.name != "reference":  # the same operations: the same bits
        np.testing.assert_array_equal(got_q, expected_q)
        assert np.array_equal(np.signbit(got_q), np.signbit(expected_q))
        np.testing.assert_array_equal(got_frames, expected_frames)
    else:  # chebval, searchsorted and vector ops instead of the loops: a few ulp
        assert quaternion_gap(got_q, expected_q).max() < 1e-13
        np.testing.assert_allclose(got_frames, expected_frames, rtol=0, atol=1e-13)
    one = np.full(4, np.nan)
    for q in range(0, d.size, 7):
        assert implementation.orient_one(table._buffer, frames._buffer, float(d[q]), True, one)
        if implementation.name != "reference":
            np.testing.assert_array_equal(one, expected_q[q])
        else:
            assert quaternion_gap(one[np.newaxis], expected_q[q : q + 1]).max() < 1e-13


@pytest.mark.parametrize("closed", [False, True])
def test_orient_reports_the_first_bad_distance(implementation, closed):
    table, frames, _ = orient_case(closed, "certified", "rotation_minimizing", "none")
    length = table.length
    d = read_only(np.array([0.5, 1.0, -0.5, length + 1.0, np.nan, np.inf]))[0]
    out = np.empty((d.size, 4))
    # without clamp, an open curve refuses the distances outside it; a loop wraps them
    first_bad = 4 if closed else 2
    assert implementation.orient(table._buffer, frames._buffer, d, False, out) == first_bad
    assert implementation.orient(table._buffer, frames._buffer, d, True, out) == 4
    one = np.full(4, 7.0)
    assert implementation.orient_one(table._buffer, frames._buffer, -0.5, False, one) == closed
    for bad in (math.nan, math.inf, -math.inf):
        assert not implementation.orient_one(table._buffer, frames._buffer, bad, True, one)
    empty = np.empty((0, 4))
    assert implementation.orient(table._buffer, frames._buffer, d[:0], False, empty) == -1


def test_the_roll_kernel_is_scipys_pchip():
    """Held and periodic keys: the kernel's power sum equals scipy's evaluation bit for bit."""
    from scipy.interpolate import PchipInterpolator

    keys = np.array([0.5, 1.25, 3.0, 3.5, 6.0])
    angles = np.array([0.3, -1.0, 0.2, 0.2, 2.5])
    x = np.concatenate([np.linspace(-1.0, 8.0, 301), keys, [np.nextafter(6.0, 0.0)]])
    held = _frame_math.held_pchip(keys, angles)
    periodic = _frame_math.periodic_pchip(keys, angles, 7.0)
    roll = query_kernels._roll  # an inlined helper, compiled alone when called from Python
    clipped = np.clip(x, keys[0], keys[-1])
    expected = PchipInterpolator(keys, angles)(clipped)
    np.testing.assert_array_equal(_frame_math.roll_angles(held, x), expected)
    wrapped = 0.5 + (x - 0.5) % 7.0
    laid = np.concatenate([keys - 7.0, keys, keys + 7.0, [keys[0] + 14.0]])
    loop = PchipInterpolator(laid, np.concatenate([angles, angles, angles, angles[:1]]))
    np.testing.assert_array_equal(_frame_math.roll_angles(periodic, x), loop(wrapped))
    for curve, reference_values in ((held, expected), (periodic, loop(wrapped))):
        got = [roll(curve.kind, curve.low, curve.high, curve.breakpoints, curve.coefficients, v)
               for v in x]  # fmt: skip
        np.testing.assert_array_equal(got, reference_values)


@pytest.mark.parametrize("mode", FRAME_MODES)
def test_the_frame_buffer_holds_the_tables_arrays(mode):
    _, frames, _ = orient_case(True, "certified", mode, "keys")
    views = _frame_math.unpack_frames(frames._buffer)
    assert not frames._buffer.flags.writeable
    for name in ("body", "up", "bounds", "helpers", "series", "nodes", "steps"):
        own = frames.body_axes if name == "body" else getattr(frames, f"_{name}")
        np.testing.assert_array_equal(getattr(views, name), own)
        assert np.shares_memory(getattr(views, name), frames._buffer) or own.size == 0
    np.testing.assert_array_equal(views.offsets, frames._offsets)
    np.testing.assert_array_equal(views.roll_breakpoints, frames._roll.breakpoints)
    np.testing.assert_array_equal(views.roll_coefficients, frames._roll.coefficients)
    assert frames.nbytes == frames._buffer.nbytes + frames._offsets.nbytes
    if mode != "rotation_minimizing":
        assert views.ranges.size == 0
        return
    # each segment's pieces: the last piece starting at or before each whole parameter
    n = frames.table.spline.n_segments
    assert views.ranges.shape == (n + 1,)
    for i in range(n + 1):
        starting = np.flatnonzero(frames._bounds[:, 0] <= i)
        assert views.ranges[i] == (starting[-1] if starting.size else 0)


@pytest.mark.parametrize("out_of_range", ["clamp", "error"])
@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize("closed", [False, True])
def test_public_queries_are_the_one_kernels(closed, mode, out_of_range):
    """orientation_by_distance and frames_by_distance: the kernel's rows, in the shape of d;
    one float through orient_one equals the batch; errors name the distance as before."""
    table, frames, d = orient_case(closed, "certified", mode, "keys")
    inside = d if closed else np.clip(d, 0.0, table.length)
    expected_frames, expected_q = separate_calls(frames, inside, True)
    queries = inside if out_of_range == "error" else d
    for shape in [(queries.size,), (1, queries.size), (queries.size, 1)]:
        q = frames.orientation_by_distance(queries.reshape(shape), out_of_range)
        assert q.shape == (*shape, 4)
        np.testing.assert_array_equal(q.reshape(-1, 4), expected_q)
        t, n, b = frames.frames_by_distance(queries.reshape(shape), out_of_range)
        assert t.shape == n.shape == b.shape == (*shape, 3)
        got = np.stack([t.reshape(-1, 3), n.reshape(-1, 3), b.reshape(-1, 3)], axis=1)
        np.testing.assert_array_equal(got, expected_frames)
    for k in range(0, queries.size, 5):
        one = frames.orientation_by_distance(float(queries[k]), out_of_range)
        assert one.shape == (4,)
        np.testing.assert_array_equal(one, expected_q[k])
        np.testing.assert_array_equal(frames.orientation_by_distance(queries[k]), expected_q[k])
    assert frames.orientation_by_distance(np.empty((0, 2))).shape == (0, 2, 4)
    if not closed:
        outside = table.length + 0.25
        message = f"got {outside!r} at index 1"
        for call in (frames.orientation_by_distance, frames.frames_by_distance):
            with pytest.raises(ValueError, match=message):
                call([0.5, outside], "error")
        with pytest.raises(ValueError, match="at index 0"):
            frames.orientation_by_distance(-0.25, "error")
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match="`d`"):
            frames.orientation_by_distance(bad, out_of_range)


@pytest.mark.parametrize("mode", FRAME_MODES)
def test_public_queries_across_a_point_segment(mode):
    """A repeated point makes a segment without pieces: its neighbours' pieces answer there,
    as the search over all pieces finds them."""
    points = np.random.default_rng(4).normal(size=(7, 3)) * 2.0
    table = ArcLengthTable(catmull_rom(np.repeat(points, [1, 1, 2, 1, 3, 1, 1], axis=0)))
    frames = FrameTable(table, mode=mode)
    if mode == "rotation_minimizing":  # the point segments have no pieces
        segments = np.floor(frames._bounds[:, 0]).astype(int)
        assert not np.isin([2, 5, 6], segments).any()
    d = np.concatenate([np.linspace(0.0, table.length, 97), table.distance_at([2.0, 3.0, 6.0])])
    expected_frames, expected_q = separate_calls(frames, d, True)
    np.testing.assert_array_equal(frames.orientation_by_distance(d), expected_q)
    got = np.stack(frames.frames_by_distance(d), axis=1)
    np.testing.assert_array_equal(got, expected_frames)


def test_float_arrays_are_read_as_they_are_and_refused_as_before():
    """A C-contiguous float64 array goes to the kernel without a copy, unchanged; a non-finite
    distance is refused as such even after one outside the curve (as_float_array's check came
    first), and an array that is not one (a view with strides, a list) gives the same rows."""
    _, frames, d = orient_case(False, "certified", "frenet", "keys")
    length = frames.table.length
    mixed = np.array([0.5, length + 1.0, np.inf])
    with pytest.raises(ValueError, match="`d` must be finite"):
        frames.orientation_by_distance(mixed, "error")
    with pytest.raises(ValueError, match=f"got {length + 1.0!r} at index 1"):
        frames.orientation_by_distance(mixed[:2], "error")
    wide = np.stack([d, d], axis=1)  # a strided column
    expected = frames.orientation_by_distance(d)
    np.testing.assert_array_equal(frames.orientation_by_distance(wide[:, 1]), expected)
    np.testing.assert_array_equal(frames.orientation_by_distance(list(d)), expected)
    np.testing.assert_array_equal(d, wide[:, 0])  # inputs left alone
