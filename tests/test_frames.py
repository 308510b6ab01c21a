"""Layer 4b: orientation frames along 3D paths, against independent references.

References, none of them taken from :mod:`hermite.frames`:

* the rotation-minimizing frame as the solution of ``dN/ds = -(N . dT/ds) T`` integrated by
  ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-13), one segment at a time because the curvature
  of a Catmull-Rom spline jumps at its knots; ``T`` and ``dT/ds`` come from the certified
  arc-length table (tolerance 1e-12), which has its own test suite;
* closed-form facts: the rotation-minimizing normal of a planar curve keeps its component along
  the plane's normal; its angular velocity ``T x dT/ds`` has no component along ``T``, so
  ``(dN/ds) . B = 0`` and the frame turns by at most the tangent's turn; the up-vector normal is
  ``up - (up . T) T`` normalised;
* ``scipy.spatial.transform.Rotation`` (``scalar_first=True``) for the quaternions' matrices and
  ``scipy.interpolate.PchipInterpolator`` for roll keys, besides their rule checked directly
  (exact at keys, monotone between them, held outside).

Tolerances. Frame vectors are unit vectors built from O(1) values in a few dozen operations, so
1e-12 leaves three orders of magnitude for rounding; the rotation-minimizing angle error is
documented within ``tolerance`` (default 1e-10 rad) and estimated by ``max_error``, which the
solve_ivp reference checks up to its own error (``REFERENCE_ERROR``); bounds derived from finite
differences or from the tangent's turn are worked out next to each test.
"""

from __future__ import annotations

import functools
import itertools
import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.spatial.transform import Rotation

import hermite
from hermite import (
    ArcLengthTable,
    FrameTable,
    HermiteSpline,
    catmull_rom,
    frame_table,
    orientation_by_distance,
    transform_by_distance,
)
from hermite.car import demo_track
from hermite.frames import FRAME_MODES

EPS = float(np.finfo(np.float64).eps)
TOL = 1e-12  # frame vectors, quaternions (see the module docstring)
RMF_TOL = 1e-10  # the default `tolerance`: the documented bound on the rotation-minimizing angle
# solve_ivp's own error: solved again at rtol 3e-14 (scipy's floor, 100 eps), the reference moved
# by up to 1.1e-12 rad (walk49) and 1.8e-13 (track); on the s-curve, whose exact frame is known
# in closed form, it erred by 1.3e-13 (the frames by 1e-15)
REFERENCE_ERROR = 2e-12
UP = np.array([0.0, 0.0, 1.0])
SQRT_HALF = np.sqrt(0.5)
BODY_AXES = {  # forward_axis, up_axis
    "default": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "godot": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "y-forward": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "oblique": ((SQRT_HALF, SQRT_HALF, 0.0), (-0.5, 0.5, SQRT_HALF)),
}


# -- curves --------------------------------------------------------------------------------------


def helix_points():
    a = np.linspace(0.0, 6.0, 13)
    return np.column_stack([np.cos(a), np.sin(a), 0.3 * a])


def walk(seed, n, straight_at=None, max_bend=1.6):
    """A random 3D walk of ``n`` points: chords in [0.8, 1.6], each bent by <= ``max_bend`` rad.

    With ``straight_at=k``, points ``k+1 .. k+4`` continue the previous chord in a straight line
    (five collinear points: the middle segments of the Catmull-Rom spline are exactly straight).
    """
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    points = [rng.uniform(-1.0, 1.0, 3)]
    for k in range(n - 1):
        if straight_at is not None and straight_at <= k < straight_at + 4:
            points.append(points[-1] + direction)
            continue
        while True:
            bent = rng.normal(size=3)
            bent /= np.linalg.norm(bent)
            if np.arccos(np.clip(bent @ direction, -1.0, 1.0)) <= max_bend:
                break
        direction = bent
        points.append(points[-1] + rng.uniform(0.8, 1.6) * direction)
    return np.array(points)


def tilted_plane():
    """An orthonormal pair spanning a plane through the origin that no axis lies in."""
    e1 = np.array([1.0, 0.3, 0.2])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e1, [0.2, -0.5, 1.0])
    e2 /= np.linalg.norm(e2)
    return e1, e2


def s_curve():
    """A planar S (one inflection) in a tilted plane."""
    a = np.linspace(0.0, 1.0, 9)
    e1, e2 = tilted_plane()
    return np.outer(4.0 * a, e1) + np.outer(np.sin(2.0 * np.pi * a), e2)


def planar(seed, axes):
    """Random points in the coordinate plane of the two ``axes`` (others exactly zero)."""
    rng = np.random.default_rng(seed)
    points = np.zeros((7, 3))
    points[:, axes] = np.cumsum(rng.uniform(-1.5, 1.5, (7, 2)) + np.array([1.0, 0.0]), axis=0)
    return points


def monotone_climb(exit_point, exit_tangent):
    """Approach along +x, climb an exactly vertical segment, leave along ``exit_tangent``.

    Hermite tangents chosen so the horizontal velocity of the approach, (1 - t)(3t + 1), and of
    the exit vanish only at the vertical segment's ends (a Catmull-Rom spline cannot do this:
    next to an exactly vertical segment its horizontal velocity changes sign inside the
    neighbouring segment, so T passes through vertical there, where the up-vector rule flips).
    """
    points = [(0.0, 0.0, 0.0), (1.0, 0.0, 1.0), (1.0, 0.0, 2.0), exit_point]
    tangents = [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), exit_tangent]
    return HermiteSpline(np.array(points), np.array(tangents))


CURVES = {
    "helix": lambda: catmull_rom(helix_points()),
    "walk5": lambda: catmull_rom(walk(5, 7)),
    "walk6": lambda: catmull_rom(walk(6, 8)),
    "straight3": lambda: catmull_rom(walk(3, 12, straight_at=4)),
    "straight4": lambda: catmull_rom(walk(4, 12, straight_at=6)),
    "s-curve": lambda: catmull_rom(s_curve()),
    # a repeated point: a zero-length segment (centripetal, so the tangent stays continuous)
    "repeat": lambda: catmull_rom(np.repeat(walk(7, 7), [1, 1, 1, 2, 1, 1, 1], axis=0)),
    "closed11": lambda: catmull_rom(walk(11, 7), closed=True),
    "closed12": lambda: catmull_rom(walk(12, 6), closed=True),
    "plane-xy": lambda: catmull_rom(planar(21, [0, 1])),
    "plane-xz": lambda: catmull_rom(planar(22, [0, 2])),
    "plane-tilted": lambda: catmull_rom(planar(23, [0, 1]) @ np.stack([*tilted_plane(), UP])),
    "climb+y": lambda: monotone_climb((1.0, 1.0, 3.0), (0.0, 1.0, 0.0)),
    "climb-x": lambda: monotone_climb((0.0, 0.0, 3.0), (-1.0, 0.0, 0.0)),
    "climb+x": lambda: monotone_climb((2.0, 0.0, 3.0), (1.0, 0.0, 0.0)),
    "seam-loop": lambda: vertical_seam_loop(),
    "walk49": lambda: catmull_rom(walk(0, 50)),  # 49 segments
    "track": demo_track,  # the closed 3D track of the benchmarks
    "walk5-far": lambda: catmull_rom(walk(5, 7) + 1e4),  # walk5, 10 km from the origin
}
OPEN_RANDOM = ["walk5", "walk6"]
STRAIGHT = ["straight3", "straight4", "repeat"]
CLOSED = ["closed11", "closed12"]
CLIMBS = ["climb+y", "climb-x", "climb+x"]


@functools.cache
def table_of(name):
    return ArcLengthTable(CURVES[name](), tolerance=1e-12)


@functools.cache
def frames_of(name, mode="rotation_minimizing"):
    return FrameTable(table_of(name), mode=mode)


# -- independent helpers -------------------------------------------------------------------------


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def dot(a, b):
    return np.sum(a * b, axis=-1)


def signed_angle(a, b, axis):
    """Angle turning ``a`` onto ``b`` about ``axis`` (all rows perpendicular to ``axis``)."""
    return np.arctan2(dot(np.cross(a, b), axis), dot(a, b))


def wrap(angle):
    """Angles into [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def knots(table):
    """Distances of the knots, both ends included."""
    spline = table.spline
    result = table.distance_at(np.arange(spline.n_segments + 1.0))
    result[-1] = table.length  # a closed curve's end parameter wraps to distance 0
    return result


def chord_angles(unit_vectors):
    """Angles between consecutive unit vectors, accurate for small angles too."""
    return 2.0 * np.arcsin(
        np.minimum(1.0, np.linalg.norm(np.diff(unit_vectors, axis=0), axis=-1) / 2)
    )


def step_angles(tangent, normal, binormal):
    """Rotation angle between consecutive frames: ||R1 - R2||_F^2 = 8 sin^2(angle / 2)."""
    frames = np.stack([tangent, normal, binormal], axis=-1)
    squares = np.sum(np.diff(frames, axis=0) ** 2, axis=(-1, -2))
    return 2.0 * np.arcsin(np.minimum(1.0, np.sqrt(squares / 8.0)))


def straddles(s, marks):
    """For each step [s_i, s_i+1], whether one of ``marks`` lies in it (ends included)."""
    return np.array([np.any((marks >= a) & (marks <= b)) for a, b in itertools.pairwise(s)])


def rmf_reference(table, n0, s):
    """Solve dN/ds = -(N . dT/ds) T from N(0) = n0, evaluated at sorted distances ``s``.

    One solve_ivp run per segment: the curvature is discontinuous at the knots.
    """
    edges = knots(table)

    def rhs(distance, n):
        return -np.dot(n, table.sample_by_distance(float(distance), nu=2)) * (
            table.sample_by_distance(float(distance), nu=1)
        )

    out = np.empty((s.size, 3))
    n = np.array(n0, dtype=float)
    for a, b in itertools.pairwise(edges):
        if b <= a:  # a zero-length segment (a repeated point)
            continue
        inside = (s >= a) & (s < b)
        solution = solve_ivp(
            rhs, (a, b), n, method="DOP853", rtol=1e-13, atol=1e-15,
            t_eval=np.append(s[inside], b),
        )  # fmt: skip
        assert solution.success
        out[inside] = solution.y[:, :-1].T
        n = solution.y[:, -1]
    out[s >= edges[-1]] = n
    return out


def assert_orthonormal_frames(tangent, normal, binormal, tol=TOL):
    for v in (tangent, normal, binormal):
        np.testing.assert_allclose(np.linalg.norm(v, axis=-1), 1.0, rtol=0, atol=tol)
    for a, b in ((tangent, normal), (tangent, binormal), (normal, binormal)):
        np.testing.assert_allclose(dot(a, b), 0.0, rtol=0, atol=tol)
    np.testing.assert_allclose(binormal, np.cross(tangent, normal), rtol=0, atol=tol)
    det = np.linalg.det(np.stack([tangent, normal, binormal], axis=-1))
    np.testing.assert_allclose(det, 1.0, rtol=0, atol=tol)


def queries(table, n=257, seed=0):
    """Both ends, the knots and random distances along the curve."""
    rng = np.random.default_rng(seed)
    return np.sort(
        np.concatenate([[0.0, table.length], knots(table), rng.uniform(0, table.length, n)])
    )


# -- frames and quaternions ----------------------------------------------------------------------

GENERAL = ["helix", "walk5", "straight3", "s-curve", "closed11", "climb+y"]


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize("name", GENERAL)
def test_frames_are_orthonormal_right_handed_with_the_exact_tangent(name, mode):
    table = table_of(name)
    d = queries(table)
    tangent, normal, binormal = frames_of(name, mode).frames_by_distance(d)
    assert_orthonormal_frames(tangent, normal, binormal)
    np.testing.assert_allclose(tangent, table.sample_by_distance(d, nu=1), rtol=0, atol=TOL)


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize("axes", sorted(BODY_AXES))
@pytest.mark.parametrize("name", ["helix", "walk6", "closed12"])
def test_quaternions_take_the_body_axes_onto_the_frame(name, axes, mode):
    forward, up_axis = (np.array(v) for v in BODY_AXES[axes])
    table = table_of(name)
    frames = FrameTable(table, mode=mode, forward_axis=forward, up_axis=up_axis)
    d = queries(table, seed=1)
    q = frames.orientation_by_distance(d)
    assert q.shape == (d.size, 4)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, rtol=0, atol=TOL)
    assert np.all(q[:, 0] >= 0.0)  # canonical sign
    rotation = Rotation.from_quat(q, scalar_first=True).as_matrix()  # independent of hermite
    tangent, normal, binormal = frames.frames_by_distance(d)
    np.testing.assert_allclose(
        rotation @ forward, table.sample_by_distance(d, nu=1), rtol=0, atol=TOL
    )
    np.testing.assert_allclose(rotation @ forward, tangent, rtol=0, atol=TOL)
    np.testing.assert_allclose(rotation @ up_axis, normal, rtol=0, atol=TOL)
    np.testing.assert_allclose(rotation @ np.cross(forward, up_axis), binormal, rtol=0, atol=TOL)
    # the library's own matrix agrees with scipy's
    np.testing.assert_allclose(hermite.quaternion.to_matrix(q), rotation, rtol=0, atol=TOL)


def test_body_axes_do_not_change_the_frame():
    table = table_of("walk5")
    d = queries(table)
    reference = frames_of("walk5").frames_by_distance(d)
    godot = FrameTable(table, forward_axis=(0, 0, -2.0), up_axis=(0, 3.0, 0)).frames_by_distance(d)
    for a, b in zip(reference, godot, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL)


@pytest.mark.parametrize(
    ("forward", "up_axis"),
    [((1, 0, 0), (1, 0, 1)), ((1, 0, 0), (-1, 0, 0)), ((0, 0, -1), (0, 0.01, 1))],
)
def test_body_axes_must_be_perpendicular(forward, up_axis):
    with pytest.raises(ValueError, match="`forward_axis`"):
        FrameTable(table_of("helix"), forward_axis=forward, up_axis=up_axis)


def test_scalar_distances_give_single_frames():
    frames = frames_of("helix")
    q = frames.orientation_by_distance(1.25)
    assert q.shape == (4,)
    tangent, normal, binormal = frames.frames_by_distance(np.float64(1.25))
    assert tangent.shape == normal.shape == binormal.shape == (3,)
    np.testing.assert_array_equal(q, frames.orientation_by_distance([1.25])[0])


# -- rotation-minimizing frames ------------------------------------------------------------------


PLANAR = ["s-curve", "plane-xy", "plane-xz", "plane-tilted"]


@functools.cache
def ode_solution(name):
    """Distances (both ends, the knots, 500 random ones) and the exact rotation-minimizing
    normals there, from the first normal of ``name``'s frames (the same for any tolerance).

    Planar curves need no solver: the rotation-minimizing normal keeps its components along
    the plane's normal n and along T x n (d(T x n)/ds = K x n is along T).
    """
    table = table_of(name)
    s = np.unique(queries(table, n=500, seed=11))
    tangent, normal, _ = frames_of(name).frames_by_distance(s)
    if name in PLANAR:
        points = table.spline.points
        n = unit(np.cross(points[1] - points[0], points[2] - points[0]))
        return s, (normal[0] @ n) * n + (normal[0] @ np.cross(tangent[0], n)) * np.cross(tangent, n)
    reference = rmf_reference(table, normal[0], s)
    # the reference is transported, not renormalised: check the solve stayed on the sphere
    np.testing.assert_allclose(np.linalg.norm(reference, axis=-1), 1.0, rtol=0, atol=1e-11)
    np.testing.assert_allclose(dot(reference, tangent), 0.0, rtol=0, atol=1e-11)
    return s, reference


def ode_errors(frames, name):
    """Angles (radians) about T from the exact rotation-minimizing normal to the frames' normal,
    at ``ode_solution(name)``'s distances; on a closed curve the exact normal is first turned
    by its share of the exact holonomy (the angle that closes the exact frame after a lap)."""
    s, reference = ode_solution(name)
    tangent, normal, _ = frames.frames_by_distance(s)
    exact = reference - dot(reference, tangent)[:, None] * tangent
    error = signed_angle(exact, normal, tangent)
    if frames.table.spline.closed:  # s[-1] is the length, where the frames are back at the start
        holonomy = signed_angle(exact[-1], normal[0], tangent[0])
        error = wrap(error - holonomy * s / s[-1])
    return error


# climbs: up-vector tests only; walk5-far: its own test
ODE_CURVES = [name for name in CURVES if name not in [*CLIMBS, "walk5-far"]]
# where the truncation, not rounding or the reference's error, sets the error
TRUNCATED = [*OPEN_RANDOM, *STRAIGHT, *CLOSED, "helix", "seam-loop", "walk49", "track"]


@pytest.mark.parametrize("tolerance", [None, 1e-7])
@pytest.mark.parametrize("name", ODE_CURVES)
def test_rotation_minimizing_frames_match_the_ode_within_max_error(name, tolerance):
    # at the knots and 500 random distances (queries end with a partial step from a node)
    table = table_of(name)
    frames = frames_of(name) if tolerance is None else FrameTable(table, tolerance=tolerance)
    assert 0.0 < frames.max_error <= (RMF_TOL if tolerance is None else tolerance)
    worst = np.abs(ode_errors(frames, name)).max()
    assert worst <= frames.max_error + REFERENCE_ERROR
    if name in TRUNCATED:  # an estimate, not a wild overestimate: measured 0.08 to 1 of it
        assert worst >= frames.max_error / 25.0


def test_max_error_is_tight_where_the_errors_share_a_sign():
    # along the helix the double reflection errs the same way at every step, so the unsigned
    # sum is the accumulated error: measured 0.99 of the estimate
    for frames in (frames_of("helix"), FrameTable(table_of("helix"), tolerance=1e-7)):
        assert np.abs(ode_errors(frames, "helix")).max() >= 0.5 * frames.max_error


def test_max_error_counts_the_rounding_of_positions_far_from_the_origin():
    # an ulp of a coordinate near 1e4 (2e-12) tilts the cubics' derivatives, so the tangent, by
    # about that over the speed; the angle's rate takes that times the tangent's turn. The
    # estimate adds that per segment, in quadrature, and the largest tilt (4.6e-11 here, 1.7e-12
    # near the origin); measured errors 4.5e-12 against 1.2e-12
    near, far = frames_of("walk5"), frames_of("walk5-far")
    near_error = np.abs(ode_errors(near, "walk5")).max()
    far_error = np.abs(ode_errors(far, "walk5-far")).max()
    assert far_error > 1.5 * near_error
    assert far.max_error > 10 * near.max_error  # the allowance grows with the coordinates
    assert far.max_error <= RMF_TOL
    assert near_error <= near.max_error + REFERENCE_ERROR
    assert far_error <= far.max_error + REFERENCE_ERROR


@pytest.mark.parametrize("name", ["walk5", "helix", "closed11", "walk49"])
def test_a_looser_tolerance_takes_fewer_coefficients_and_errs_more(name):
    default = frames_of(name)
    loose = FrameTable(table_of(name), tolerance=1e-7)
    assert loose._series.size < 0.7 * default._series.size
    assert loose.nbytes < default.nbytes
    assert default.max_error < loose.max_error <= 1e-7
    loose_error = np.abs(ode_errors(loose, name)).max()
    assert np.abs(ode_errors(default, name)).max() < loose_error <= loose.max_error


@pytest.mark.parametrize("name", ["walk5", "closed11", "straight3"])
def test_carried_frenet_frames_are_as_accurate(name):
    # with a curvature threshold no point reaches, Frenet frames are carried all the way by
    # double reflection on the up-vector frames' nodes (a closed curve's carried run meets the
    # first normal at the end, like the holonomy spread); rotation-minimizing frames integrate
    # their angle instead (see test_rotation_minimizing_frames_match_the_ode_within_max_error)
    frames = FrameTable(table_of(name), mode="frenet", curvature_threshold=1e9)
    np.testing.assert_array_equal(
        frames.node_distances, frames_of(name, "up_vector").node_distances
    )
    assert frames.max_error == frames_of(name, "up_vector").max_error <= RMF_TOL
    assert np.abs(ode_errors(frames, name)).max() <= frames.max_error + REFERENCE_ERROR


@pytest.mark.parametrize("name", ["walk5", "closed11", "climb+y", "seam-loop"])
def test_the_node_modes_place_the_same_nodes(name):
    # Frenet and up-vector frames (carried by double reflection where their rule fails) share
    # nodes; rotation-minimizing frames have pieces of an integrated angle and no nodes
    nodes = frames_of(name, "up_vector").node_distances
    assert nodes.size > 0
    assert frames_of(name).node_distances.size == 0
    np.testing.assert_array_equal(frames_of(name, "frenet").node_distances, nodes)
    assert frames_of(name, "frenet").max_error == frames_of(name, "up_vector").max_error


def test_max_turn_adds_nodes_where_the_tangent_turns():
    # the node modes; carried Frenet frames (a threshold no point reaches) can be checked
    # against the ODE. Rotation-minimizing frames accept max_turn and have no nodes to cap
    table = table_of("walk5")
    carried = {"mode": "frenet", "curvature_threshold": 1e9}
    default = FrameTable(table, **carried)
    np.testing.assert_array_equal(
        FrameTable(table, max_turn=None, **carried).node_distances, default.node_distances
    )
    np.testing.assert_array_equal(
        FrameTable(table, max_turn=0.002).orientation_by_distance(queries(table)),
        frames_of("walk5").orientation_by_distance(queries(table)),
    )
    capped = FrameTable(table, max_turn=0.002, **carried)
    nodes = capped.node_distances
    assert nodes.size > 2 * default.node_distances.size
    # each interval of the table gets at least its turn / max_turn steps; the probes that
    # measure the turn fall short of it by a relative 1e-5 at most
    turns, _ = tangent_turns(table, knots(table), sub=400)
    assert nodes.size - 1 >= 0.999 * turns.sum() / 0.002
    assert capped.max_error <= RMF_TOL
    assert np.abs(ode_errors(capped, "walk5")).max() <= capped.max_error + REFERENCE_ERROR


def test_frames_pickle_and_cache_with_their_tolerance():
    table = table_of("closed12")
    frames = FrameTable(table, tolerance=1e-8, max_turn=0.01)
    copy = pickle.loads(pickle.dumps(frames))
    assert copy.max_error == frames.max_error
    d = queries(table)
    np.testing.assert_array_equal(
        copy.orientation_by_distance(d), frames.orientation_by_distance(d)
    )
    assert frame_table(table, tolerance=1e-10) is frame_table(table)  # the default, filled in
    assert frame_table(table, tolerance=1e-8) is not frame_table(table)
    assert (
        frame_table(table, tolerance=1e-8).max_error == FrameTable(table, tolerance=1e-8).max_error
    )


@pytest.mark.parametrize("up", [(0, 0, 1), (0, 1, 0), (1, 2, 3)])
@pytest.mark.parametrize("name", ["helix", "walk5"])
def test_first_normal_is_world_up_made_perpendicular(name, up):
    up = unit(up)
    table = table_of(name)
    for mode in ("rotation_minimizing", "up_vector"):
        tangent, normal, _ = FrameTable(table, mode=mode, up=up).frames_by_distance(0.0)
        np.testing.assert_allclose(normal, unit(up - (up @ tangent) * tangent), rtol=0, atol=TOL)


def test_planar_curve_in_xy_keeps_normal_up():
    table = table_of("plane-xy")
    d = queries(table)
    for mode in ("rotation_minimizing", "up_vector"):
        _, normal, _ = frames_of("plane-xy", mode).frames_by_distance(d)
        np.testing.assert_allclose(normal, np.broadcast_to(UP, normal.shape), rtol=0, atol=TOL)


def test_planar_curve_in_xz_keeps_binormal_constant():
    # up (0, 0, 1) lies in the plane: N starts in the plane, so B = T x N is the plane normal
    table = table_of("plane-xz")
    _, normal, binormal = frames_of("plane-xz").frames_by_distance(queries(table))
    np.testing.assert_allclose(np.abs(binormal[0, 1]), 1.0, rtol=0, atol=TOL)
    np.testing.assert_allclose(
        binormal, np.broadcast_to(binormal[0], binormal.shape), rtol=0, atol=TOL
    )
    np.testing.assert_allclose(normal[:, 1], 0.0, rtol=0, atol=TOL)


@pytest.mark.parametrize("name", ["plane-tilted", "s-curve"])
def test_planar_curve_in_a_tilted_plane_keeps_components_along_its_normal(name):
    # the frame turns about the plane's normal n only, so N . n and B . n stay constant
    table = table_of(name)
    points = table.spline.points
    plane_normal = unit(np.cross(points[1] - points[0], points[2] - points[0]))
    _, normal, binormal = frames_of(name).frames_by_distance(queries(table))
    for v in (normal, binormal):
        np.testing.assert_allclose(v @ plane_normal, (v @ plane_normal)[0], rtol=0, atol=TOL)


def fd_twist(frames_by_distance, s, h):
    """Central difference of N, dotted with B: the twist rate about the tangent at ``s``."""
    _, ahead, _ = frames_by_distance(s + h)
    _, behind, _ = frames_by_distance(s - h)
    _, _, binormal = frames_by_distance(s)
    return dot(ahead - behind, binormal) / (2.0 * h)


def fd_twist_tolerance(table, s, h):
    """Bound, at each of ``s``, on the central difference's error for a twist-free frame.

    D = (N(s + h) - N(s - h)) / 2h = N' + h^2/6 N''' + O(h^4). With K = dT/ds and N' = -(N.K) T,
    N''' . B = -2 (N . K') (K . B) - (N . K) (K' . B), so |N''' . B| <= 3 |K| |K'| (K' = dK/ds,
    estimated by central differences; the factor 1.5 covers its change over [s - h, s + h]).
    Rounding of N (a few ulp) adds ~eps/h. The discrete frame itself twists a little (its angle
    error against the exact frame, <= 1e-10, changes over node steps): allow 1e-9 per unit
    length, a rate that sustained over one unit of length would already break the documented
    1e-10 angle error tenfold.
    """
    g = 1e-4
    curvature = np.linalg.norm(table.sample_by_distance(s, nu=2), axis=-1)
    change = table.sample_by_distance(s + g, nu=2) - table.sample_by_distance(s - g, nu=2)
    third = np.linalg.norm(change, axis=-1) / (2.0 * g)
    return 1.5 * h**2 / 2.0 * curvature * third + 8.0 * EPS / h + 1e-9


def away_from_knots(table, s, margin):
    return s[np.min(np.abs(s[:, None] - knots(table)[None, :]), axis=1) > margin]


@pytest.mark.parametrize("name", ["helix", *OPEN_RANDOM, "straight3"])
def test_rotation_minimizing_frames_do_not_twist(name):
    table = table_of(name)
    h = 1e-5
    s = away_from_knots(table, np.linspace(0.01, table.length - 0.01, 1501), 4e-4)
    twist = fd_twist(frames_of(name).frames_by_distance, s, h)
    assert np.all(np.abs(twist) <= fd_twist_tolerance(table, s, h))


@pytest.mark.parametrize("name", CLOSED)
def test_closed_curve_frames_twist_only_by_the_spread_holonomy(name):
    # turned back by holonomy * s / length about T, the loop's frame is twist-free again
    table = table_of(name)
    frames = frames_of(name)
    rate = frames.holonomy / table.length
    assert abs(rate) > 1e-2  # a loop that needs a correction

    def uncorrected(d):
        tangent, normal, _ = frames.frames_by_distance(d)
        angle = -rate * d[:, None]
        normal = np.cos(angle) * normal + np.sin(angle) * np.cross(tangent, normal)
        return tangent, normal, np.cross(tangent, normal)

    h = 1e-5
    s = away_from_knots(table, np.linspace(0.01, table.length - 0.01, 1501), 4e-4)
    assert np.all(np.abs(fd_twist(uncorrected, s, h)) <= fd_twist_tolerance(table, s, h))


def tangent_turns(table, s, sub=8):
    """Turn of the tangent over each step of ``s``, from ``sub`` chords on the unit sphere.

    A sum of chord angles approaches the integral of the curvature from below; at the small
    sub-steps used here (< 3e-3 rad) it is short by a relative ~1e-6 at most.
    """
    fine = np.concatenate([np.linspace(a, b, sub + 1)[:-1] for a, b in itertools.pairwise(s)])
    fine = np.append(fine, s[-1])
    tangents = table.sample_by_distance(fine, nu=1)
    return chord_angles(tangents).reshape(-1, sub), tangents


@pytest.mark.parametrize("name", [*STRAIGHT, "s-curve", "walk5"])
@pytest.mark.parametrize("mode", ["rotation_minimizing", "up_vector"])
def test_no_flips_between_nearby_distances(name, mode):
    """Consecutive quaternions stay within the rotation the frame's angular velocity allows.

    Rotation-minimizing: omega = T x dT/ds, |omega| = curvature, so the frame turns by at most
    the tangent's turn. Up-vector: N = up - (up.T) T normalised adds the twist rate
    (dN/ds) . B = -(up.T)(dT/ds . B) / |T x up|, so |omega| <= curvature (1 + |cot angle(T, up)|).
    For quaternions, |q1 . q2| = cos(angle / 2).
    """
    table = table_of(name)
    s = np.linspace(0.0, table.length, 3001)
    turns, tangents = tangent_turns(table, s)
    if mode == "up_vector":
        across = np.linalg.norm(np.cross(tangents, UP), axis=-1)
        assert across.min() > 1e-2  # never near vertical: the rule holds everywhere
        cot = np.abs(tangents @ UP) / across
        factor = 1.0 + np.maximum(cot[1:], cot[:-1]).reshape(turns.shape)
        bound = 1.1 * np.sum(turns * factor, axis=1)
    else:
        bound = 1.001 * np.sum(turns, axis=1)
    q = frames_of(name, mode).orientation_by_distance(s)
    closeness = np.abs(dot(q[1:], q[:-1]))
    assert np.all(closeness >= np.cos(np.minimum(bound, np.pi) / 2.0) - 1e-13)
    assert closeness.min() > 0.99  # small steps, small rotations: no flip anywhere


def max_step_angle(frames, table, n, exclude_knots):
    s = np.linspace(0.0, table.length, n + 1)
    angles = step_angles(*frames.frames_by_distance(s))
    if exclude_knots:
        angles = angles[~straddles(s, knots(table))]
    return float(angles.max())


@pytest.mark.parametrize("name", [*STRAIGHT, "s-curve", "helix", *OPEN_RANDOM])
def test_frenet_normals_never_reverse_and_stay_continuous(name):
    # the principal normal legitimately jumps at knots (Catmull-Rom splines are only C1), so
    # steps with a knot in them are left out; elsewhere halving the step must halve the
    # largest step rotation (a jump would not shrink), straight runs and inflections included
    table = table_of(name)
    frames = frames_of(name, "frenet")
    s = np.linspace(0.0, table.length, 4001)
    _, normal, _ = frames.frames_by_distance(s)
    inside = ~straddles(s, knots(table))
    assert np.all(dot(normal[1:], normal[:-1])[inside] > 0.0)
    coarse = max_step_angle(frames, table, 2000, exclude_knots=True)
    fine = max_step_angle(frames, table, 4000, exclude_knots=True)
    assert fine <= 0.6 * coarse + 1e-12
    assert coarse < 0.1


@pytest.mark.parametrize("name", ["helix", *OPEN_RANDOM, *STRAIGHT, "s-curve"])
def test_frenet_normal_is_the_principal_normal_where_curvature_is_clear(name):
    # with an explicit threshold: wherever the curvature exceeds twice the threshold at every
    # point within 0.25 (a margin larger than any node step), N is +-K/|K|
    threshold = 0.05
    table = table_of(name)
    frames = FrameTable(table, mode="frenet", curvature_threshold=threshold)
    s = np.linspace(0.0, table.length, 4001)
    curvature = np.linalg.norm(table.sample_by_distance(s, nu=2), axis=-1)
    window = int(np.ceil(0.25 / (s[1] - s[0])))
    low = np.convolve(curvature <= 2 * threshold, np.ones(2 * window + 1), mode="same") > 0
    clear = ~low
    assert clear.mean() > 0.3
    _, normal, _ = frames.frames_by_distance(s[clear])
    principal = unit(table.sample_by_distance(s[clear], nu=2))
    np.testing.assert_allclose(np.abs(dot(normal, principal)), 1.0, rtol=0, atol=TOL)


# -- closed curves -------------------------------------------------------------------------------


def max_rate(frames, table, n=4000):
    """Largest rotation per unit distance of the frame between nearby distances."""
    s = np.linspace(0.0, table.length, n + 1)
    return float(step_angles(*frames.frames_by_distance(s)).max() / (s[1] - s[0]))


@pytest.mark.parametrize("mode", ["rotation_minimizing", "up_vector"])
@pytest.mark.parametrize("name", CLOSED)
def test_closed_curve_frames_agree_at_the_seam(name, mode):
    table = table_of(name)
    frames = frames_of(name, mode)
    length = table.length
    at_start = frames.frames_by_distance(0.0)
    for a, b in zip(at_start, frames.frames_by_distance(length), strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL)
    for a, b in zip(at_start, frames.frames_by_distance(length * (1.0 - 4 * EPS)), strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL)
    q = frames.orientation_by_distance([0.0, length])
    np.testing.assert_allclose(np.abs(q[0] @ q[1]), 1.0, rtol=0, atol=TOL)
    # continuity: across the seam the frame turns no faster than elsewhere
    tiny = 1e-7
    rate = max_rate(frames, table)
    across = step_angles(*(np.stack(v) for v in zip(
        frames.frames_by_distance(length - tiny), frames.frames_by_distance(tiny), strict=True
    )))  # fmt: skip
    assert across[0] <= 1.5 * rate * 2 * tiny + 1e-12
    # wrapping: a lap later, or before the start, is the same frame
    d = np.linspace(0.0, length, 17)
    for shift in (length, -length, 3 * length):
        for a, b in zip(
            frames.frames_by_distance(d), frames.frames_by_distance(d + shift), strict=True
        ):
            np.testing.assert_allclose(a, b, rtol=0, atol=TOL)


@pytest.mark.parametrize("name", CLOSED)
def test_seam_correction_is_linear_in_distance(name):
    table = table_of(name)
    frames = frames_of(name)
    length = table.length
    holonomy = frames.holonomy
    assert -np.pi < holonomy <= np.pi
    assert abs(holonomy) > 0.1  # these loops do not close by themselves
    s, transported = ode_solution(name)  # the uncorrected rotation-minimizing frame
    tangent, normal, _ = frames.frames_by_distance(s)
    transported = transported - dot(transported, tangent)[:, None] * tangent
    angle = signed_angle(transported, normal, tangent)
    np.testing.assert_allclose(angle, holonomy * s / length, rtol=0, atol=RMF_TOL)
    # the holonomy is the angle that closes the transported frame onto the start
    closing = signed_angle(transported[-1], normal[0], tangent[0])
    assert abs(wrap(closing - holonomy)) <= RMF_TOL


def test_open_curves_and_other_modes_have_no_holonomy():
    assert frames_of("helix").holonomy == 0.0
    assert frames_of("closed11", "up_vector").holonomy == 0.0


def test_open_curves_clamp_distances():
    table = table_of("walk5")
    frames = frames_of("walk5")
    for outside, inside in ((-1.0, 0.0), (table.length + 2.0, table.length)):
        for a, b in zip(
            frames.frames_by_distance(outside), frames.frames_by_distance(inside), strict=True
        ):
            np.testing.assert_array_equal(a, b)


def vertical_seam_loop():
    """A closed loop whose seam (knot 0) is in the middle of an exactly vertical straight run.

    Hermite tangents chosen so the run is met and left monotonically (T is parallel to up only
    on the run): there the up-vector rule is undefined and the curvature is zero, so frenet and
    up-vector frames are carried across the seam.
    """
    points = [(0, 0, 0), (0, 0, 1), (1, 0, 2), (2, 1, 1.5), (1, 2.5, 0), (-1, 2, -1.5),
              (-2, 1, -2), (-1, 0, -2), (0, 0, -1)]  # fmt: skip
    tangents = [(0, 0, 1), (0, 0, 1), (1, 0, 0), (0, 1, -0.5), (-1, 0.3, -1), (-1, -1, -0.3),
                (0.3, -1, 0), (1, 0, 0), (0, 0, 1)]  # fmt: skip
    return HermiteSpline(np.array(points, float), np.array(tangents, float), closed=True)


@pytest.mark.parametrize("mode", FRAME_MODES)
def test_closed_curve_frames_are_continuous_when_carried_across_the_seam(mode):
    # module docstring: "a rotation-minimizing (or carried) frame does not in general return to
    # itself after a lap; the mismatch ... is spread linearly ..., so the frame is continuous
    # at the seam"
    table = ArcLengthTable(vertical_seam_loop(), tolerance=1e-12)
    frames = FrameTable(table, mode=mode)
    tiny = 1e-7
    before = frames.frames_by_distance(table.length - tiny)
    after = frames.frames_by_distance(tiny)
    np.testing.assert_allclose(before[0], after[0], rtol=0, atol=1e-12)  # T: a straight run
    # along this loop every mode's frame turns by less than 10 rad per unit length away from
    # the seam (rotation-minimizing: 5.3 at most; blends: at most pi over a run of length >= 1)
    np.testing.assert_allclose(before[1], after[1], rtol=0, atol=10 * 2 * tiny)


# -- up-vector frames ----------------------------------------------------------------------------


@pytest.mark.parametrize("up", [(0, 0, 1), (0, 1, 0), (1, -1, 2)])
@pytest.mark.parametrize("name", ["helix", *OPEN_RANDOM, *STRAIGHT, "closed11"])
def test_up_vector_normal_lies_in_the_plane_of_up_and_tangent(name, up):
    up = unit(up)
    table = table_of(name)
    d = queries(table)
    tangent, normal, _ = FrameTable(table, mode="up_vector", up=up).frames_by_distance(d)
    across = np.cross(tangent, up)
    assert np.linalg.norm(across, axis=-1).min() > 1e-2  # never near parallel to up here
    np.testing.assert_allclose(dot(normal, across), 0.0, rtol=0, atol=TOL)
    assert np.all(normal @ up > 0.0)
    np.testing.assert_allclose(
        normal, unit(up - (tangent @ up)[:, None] * tangent), rtol=0, atol=TOL
    )


@pytest.mark.parametrize("name", CLIMBS)
def test_up_vector_frames_across_a_vertical_segment(name):
    table = table_of(name)
    frames = frames_of(name, "up_vector")
    s = np.linspace(0.0, table.length, 4001)
    tangent, normal, binormal = frames.frames_by_distance(s)
    assert np.all(np.isfinite(tangent) & np.isfinite(normal) & np.isfinite(binormal))
    assert_orthonormal_frames(tangent, normal, binormal)
    np.testing.assert_allclose(tangent, table.sample_by_distance(s, nu=1), rtol=0, atol=TOL)
    across = np.linalg.norm(np.cross(tangent, UP), axis=-1)
    vertical = (s >= knots(table)[1]) & (s <= knots(table)[2])
    assert np.all(across[vertical] <= 1e-12)  # the middle segment really is vertical
    # away from the vertical stretch the rule holds exactly
    ruled = across > 0.05
    np.testing.assert_allclose(dot(normal, np.cross(tangent, UP))[ruled], 0.0, rtol=0, atol=TOL)
    assert np.all(normal[ruled] @ UP > 0.0)
    # no flips: small steps everywhere, and halving the step halves the largest one
    coarse = max_step_angle(frames, table, 2000, exclude_knots=False)
    fine = max_step_angle(frames, table, 4000, exclude_knots=False)
    assert coarse < 0.05
    assert fine <= 0.6 * coarse


@pytest.mark.parametrize("tilt", [1e-5, 1e-7])
def test_up_vector_frames_stay_orthonormal_near_vertical(tilt):
    # a straight line tilted from vertical by ``tilt`` (far above the 1e-9 fallback): the rule
    # applies, and the frame must be as orthonormal as anywhere else
    direction = unit([tilt, 0.3 * tilt, 1.0])
    line = catmull_rom(np.outer([0.0, 1.0, 2.0], direction))
    table = ArcLengthTable(line, tolerance=1e-12)
    frames = FrameTable(table, mode="up_vector")
    d = np.linspace(0.0, table.length, 7)
    tangent, normal, binormal = frames.frames_by_distance(d)
    assert_orthonormal_frames(tangent, normal, binormal)
    rotation = Rotation.from_quat(frames.orientation_by_distance(d), scalar_first=True)
    np.testing.assert_allclose(rotation.apply([1.0, 0.0, 0.0]), tangent, rtol=0, atol=TOL)


# -- roll ----------------------------------------------------------------------------------------


def roll_angles(name, mode, roll, s=None):
    table = table_of(name)
    s = np.linspace(0.0, table.length, 301) if s is None else s
    free_t, free_n, _ = frames_of(name, mode).frames_by_distance(s)
    tangent, normal, binormal = FrameTable(table, mode=mode, roll=roll).frames_by_distance(s)
    assert_orthonormal_frames(tangent, normal, binormal)
    np.testing.assert_array_equal(tangent, free_t)
    return s, signed_angle(free_n, normal, tangent)


def assert_roll_keys_rule(s, angle, keys, angles, sampled=None):
    """Exact at the keys, monotone from one key to the next (so within their two angles).

    ``sampled``: how many of the keys, from the first, are among ``s`` (default all).
    """
    for key, value in list(zip(keys, angles, strict=True))[:sampled]:
        assert np.abs(angle[s == key] - value).max() <= TOL
    for k in range(len(keys) - 1):
        inside = (s >= keys[k]) & (s <= keys[k + 1])
        low, high = sorted((angles[k], angles[k + 1]))
        assert angle[inside].min() >= low - TOL
        assert angle[inside].max() <= high + TOL
        way = 1.0 if angles[k + 1] >= angles[k] else -1.0
        assert (way * np.diff(angle[inside])).min() >= -2 * TOL


ROLL_KEYS = {  # angles in degrees, at evenly spaced distances
    "bump": [0.0, 0.0, 20.0, 0.0, 0.0],  # a natural cubic spline rolled -16.2 degrees between
    "peak": [0.0, 20.0, 0.0],  # a natural cubic spline reached 179 degrees past the keys
    "two": [5.0, -30.0],  # two keys extrapolated linearly
    "mixed": [17.0, -69.0, 143.0, 23.0, 23.0, -40.0],
}


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize("keyed", sorted(ROLL_KEYS))
def test_roll_keys_have_no_overshoot_and_hold_outside(mode, keyed):
    length = table_of("walk5").length
    angles = np.radians(ROLL_KEYS[keyed])
    keys = np.linspace(0.5, length - 0.5, angles.size)
    s = np.union1d(np.linspace(0.0, length, 1201), keys)
    s, angle = roll_angles("walk5", mode, (keys, angles), s)
    assert_roll_keys_rule(s, angle, keys, angles)
    assert np.abs(angle[s <= keys[0]] - angles[0]).max() <= TOL  # held before the first key
    assert np.abs(angle[s >= keys[-1]] - angles[-1]).max() <= TOL  # and after the last
    # the rule named in the docs: scipy's PCHIP (Fritsch-Carlson slopes), clamped at the ends
    expected = PchipInterpolator(keys, angles)(np.clip(s, keys[0], keys[-1]))
    assert np.abs(angle - expected).max() <= TOL


def test_a_constant_bank_is_two_equal_keys():
    for name in ("walk5", "closed11"):
        length = table_of(name).length
        _, angle = roll_angles(name, "rotation_minimizing", ([0.0, length], [0.7, 0.7]))
        assert np.abs(wrap(angle - 0.7)).max() <= TOL


def test_roll_on_a_closed_curve_is_periodic():
    table = table_of("closed11")
    length = table.length
    keys = np.array([1.0, 4.0, 8.0])
    angles = np.array([0.5, -0.8, 1.9])
    s = np.union1d(np.linspace(0.0, length, 1201), keys)
    s, angle = roll_angles("closed11", "rotation_minimizing", (keys, angles), s)
    # from the last key the angle runs on to the first key's a lap later
    lapped = np.where(s < keys[0], s + length, s)
    order = np.argsort(lapped)
    assert_roll_keys_rule(
        lapped[order], wrap(angle[order]), np.append(keys, keys[0] + length),
        np.append(angles, angles[0]), sampled=keys.size,
    )  # fmt: skip
    # and the rolled frame is continuous at the seam: Fritsch-Carlson slopes are at most three
    # times the smaller neighbouring secant, so the roll turns by at most 3 max|secant| per metre
    frames = FrameTable(table, roll=(keys, angles))
    tiny = 1e-7
    ends = [frames.frames_by_distance(length - tiny), frames.frames_by_distance(tiny)]
    across = step_angles(*(np.stack(v) for v in zip(*ends, strict=True)))
    secants = np.diff(np.append(angles, angles[0])) / np.diff(np.append(keys, keys[0] + length))
    roll_rate = 3.0 * np.abs(secants).max()
    assert across[0] <= 1.5 * (max_rate(frames_of("closed11"), table) + roll_rate) * 2 * tiny


def test_roll_key_at_the_end_of_a_loop():
    # distances "within [0, length]": on a loop, the key at length is the key at 0 again; either
    # accept it (and interpolate the keys) or refuse it with a message that names `roll`
    table = table_of("closed12")
    keys, angles = [0.0, 2.0, table.length], [0.4, -0.3, 0.4]
    message = None
    try:
        FrameTable(table, roll=(keys, angles))
    except ValueError as error:
        message = str(error)
    if message is not None:
        assert "`roll`" in message
        return
    s, angle = roll_angles("closed12", "rotation_minimizing", (keys, angles))
    assert abs(wrap(angle[0] - 0.4)) <= TOL
    assert abs(wrap(np.interp(2.0, s, angle) + 0.3)) <= 1e-3


# -- up-vector frames with vertical_blend ------------------------------------------------------


def tilted_loop(tilt_degrees, start=-0.5 * np.pi, closed=False, radius=10.0):
    """A vertical loop in a plane tilted by ``tilt_degrees``: the tangent passes that near vertical.

    ``start`` is the angle of the first point (-pi/2: the bottom, tangent horizontal; 0: the
    tangent at its closest to vertical). 40 chords a lap; open loops repeat the first point.
    """
    tilt = np.radians(tilt_degrees)
    across, climb = np.array([1.0, 0.0, 0.0]), np.array([0.0, np.sin(tilt), np.cos(tilt)])
    a = start + np.linspace(0.0, 2.0 * np.pi, 41)[: 40 if closed else 41]
    points = radius * (np.cos(a)[:, np.newaxis] * across + np.sin(a)[:, np.newaxis] * climb)
    return ArcLengthTable(catmull_rom(points, closed=closed))


def consecutive_turns(tangent):
    """Angle between consecutive unit tangents."""
    chords = np.linalg.norm(np.diff(tangent, axis=0), axis=-1)
    return 2.0 * np.arcsin(np.minimum(0.5 * chords, 1.0))


# The stated bound: between samples the frame turns at most (1 + LEVEL_FACTOR / width) times the
# tangent. From the blend's rule (module notes of hermite._frame_nodes), the twist per unit of
# tangent turn is w |da/dsigma| + (1 - w) |m|: w <= 1.125 x and |da/dsigma| <= cot(theta) give
# at most 1.125 / width; one passage near vertical needs a net twist |D| <= pi over a run whose
# (1 - w)-weighted tangent turn is at least width, so |m| <= pi / width. The frame turn is
# sqrt(1 + twist**2) <= 1 + twist per unit of tangent turn: LEVEL_FACTOR = 1.125 + pi, rounded
# up (4.3). Measured on these loops: at most 1 + 3.07 / width.
LEVEL_FACTOR = 4.3


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("width", [0.1, 0.3, 0.6, 1.5])
@pytest.mark.parametrize("tilt", [0.0, 0.5, 1.6, 5.0, 20.0])
def test_vertical_blend_turns_at_most_a_stated_factor_of_the_path(tilt, width, closed):
    table = tilted_loop(tilt, start=0.0 if closed else -0.5 * np.pi, closed=closed)
    s = np.linspace(0.0, table.length, 1201)
    tangent, normal, binormal = FrameTable(
        table, mode="up_vector", vertical_blend=width
    ).frames_by_distance(s)
    assert_orthonormal_frames(tangent, normal, binormal)
    path = consecutive_turns(tangent)
    assert np.all(step_angles(tangent, normal, binormal) <= (1.0 + LEVEL_FACTOR / width) * path)


def test_up_vector_frames_without_the_blend_spin_near_vertical():
    # the regression: at 1.6 degrees from vertical plain up-vector frames turned 30 times as
    # fast as the tangent (37 degrees in one of 301 frames); rotation-minimizing frames turn no
    # faster than it but tilt the horizon (by the plane's 1.6 degrees, and more on 3D paths)
    table = tilted_loop(1.6)
    s = np.linspace(0.0, table.length, 301)
    plain = FrameTable(table, mode="up_vector").frames_by_distance(s)
    ratio = step_angles(*plain) / consecutive_turns(plain[0])
    assert ratio.max() > 30.0
    assert ratio.max() > 1.0 + LEVEL_FACTOR / 0.3
    blended = FrameTable(table, mode="up_vector", vertical_blend=0.3).frames_by_distance(s)
    assert np.all(step_angles(*blended) <= (1.0 + LEVEL_FACTOR / 0.3) * consecutive_turns(plain[0]))


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("width", [0.1, 0.6])
def test_vertical_blend_is_level_away_from_vertical(width, closed):
    # where the tangent is at least 1.01 width from vertical (nodes lie at most 0.005 width of
    # tangent turn apart, so both nodes around a sample are level) the frame is the level one
    table = tilted_loop(1.6, start=0.0 if closed else -0.5 * np.pi, closed=closed)
    s = np.linspace(0.0, table.length, 2001)
    tangent, normal, binormal = FrameTable(
        table, mode="up_vector", vertical_blend=width
    ).frames_by_distance(s)
    from_vertical = np.arcsin(np.minimum(np.linalg.norm(np.cross(tangent, UP), axis=-1), 1.0))
    far = from_vertical >= 1.01 * width
    assert far.sum() > 100
    assert np.abs(binormal[far] @ UP).max() <= TOL  # a level horizon
    level = unit(UP - dot(UP, tangent)[:, np.newaxis] * tangent)
    np.testing.assert_allclose(normal[far], level[far], rtol=0, atol=TOL)
    # nearer vertical it is not (the blend tilts the horizon instead of spinning it)
    assert np.abs(binormal[from_vertical < 0.5 * width] @ UP).max() > 1e-3


def test_vertical_blend_is_continuous_at_a_seam_near_vertical():
    table = tilted_loop(1.6, start=0.0, closed=True)
    frames = FrameTable(table, mode="up_vector", vertical_blend=0.3)
    _, normal, _ = frames.frames_by_distance(np.array([0.0, table.length]))
    np.testing.assert_allclose(normal[0], normal[1], rtol=0, atol=TOL)


@pytest.mark.parametrize(
    "build",
    [lambda: FrameTable(tilted_loop(0.0, start=0.0, closed=True), mode="up_vector",
                        vertical_blend=1.5),
     lambda: FrameTable(table_of("straight3"), mode="frenet")],
)  # fmt: skip
def test_a_query_an_ulp_past_a_node_is_the_node_frame(build):
    # there the position rounds to the node's but the tangent may differ by an ulp: a lone
    # second reflection (the first skipped for the zero chord) mirrored the normal, by 86
    # degrees on the loop, where steps are carried (the rule does not hold at their ends)
    frames = build()
    nodes = frames.node_distances[:-1]
    at, past = (frames.frames_by_distance(d)[1] for d in (nodes, np.nextafter(nodes, np.inf)))
    assert np.abs(at - past).max() <= TOL


def test_vertical_blend_through_frame_table_and_pickle():
    table = tilted_loop(1.6)
    d = queries(table)
    frames = FrameTable(table, mode="up_vector", vertical_blend=0.3)
    np.testing.assert_array_equal(
        frame_table(table, mode="up_vector", vertical_blend=0.3).orientation_by_distance(d),
        frames.orientation_by_distance(d),
    )
    np.testing.assert_array_equal(
        pickle.loads(pickle.dumps(frames)).orientation_by_distance(d),
        frames.orientation_by_distance(d),
    )


@pytest.mark.parametrize(
    ("mode", "width"),
    [("up_vector", 0.0), ("up_vector", 0.005), ("up_vector", 1.6), ("up_vector", np.nan),
     ("rotation_minimizing", 0.3), ("frenet", 0.3), ("up_vector", "wide")],
)  # fmt: skip
def test_bad_vertical_blend(mode, width):
    with pytest.raises((ValueError, TypeError), match="`vertical_blend`"):
        FrameTable(table_of("helix"), mode=mode, vertical_blend=width)


# -- ArcLengthTable conveniences -----------------------------------------------------------------


@pytest.mark.parametrize("mode", FRAME_MODES)
def test_table_orientation_matches_frame_table(mode):
    table = table_of("helix")
    d = queries(table)
    expected = FrameTable(table, mode=mode).orientation_by_distance(d)
    np.testing.assert_array_equal(orientation_by_distance(table, d, mode=mode), expected)
    options = {
        "mode": mode,
        "up": (0.0, 1.0, 0.0),
        "forward_axis": (0, 0, -1),
        "up_axis": (0, 1, 0),
    }
    np.testing.assert_array_equal(
        orientation_by_distance(table, d, **options),
        FrameTable(table, **options).orientation_by_distance(d),
    )
    roll = ([1.0, 3.0], [0.2, -0.4])
    np.testing.assert_array_equal(
        orientation_by_distance(table, d, mode=mode, roll=roll),
        FrameTable(table, mode=mode, roll=roll).orientation_by_distance(d),
    )


def test_table_orientation_defaults_to_rotation_minimizing():
    table = table_of("walk6")
    d = queries(table)
    np.testing.assert_array_equal(
        orientation_by_distance(table, d), frames_of("walk6").orientation_by_distance(d)
    )
    assert frame_table(table) is frame_table(table)
    assert frame_table(table, mode="frenet") is frame_table(table, mode="frenet")
    assert frame_table(table, mode="frenet").mode == "frenet"
    assert frame_table(table, up=(0, 1, 0)) is not frame_table(table, up=(0, 0, 1))


@pytest.mark.parametrize("shape", [(), (5,), (2, 3)])
@pytest.mark.parametrize("mode", FRAME_MODES)
def test_transform_shapes_and_values(shape, mode):
    table = table_of("closed12")
    rng = np.random.default_rng(7)
    d = rng.uniform(0.0, table.length, shape)
    positions, q = transform_by_distance(table, d, mode=mode)
    assert positions.shape == (*shape, 3)
    assert q.shape == (*shape, 4)
    np.testing.assert_array_equal(positions, table.sample_by_distance(d))
    np.testing.assert_array_equal(q, orientation_by_distance(table, d, mode=mode))
    frames = FrameTable(table, mode=mode)
    tangent, normal, binormal = frames.frames_by_distance(d)
    assert tangent.shape == normal.shape == binormal.shape == (*shape, 3)
    assert frames.orientation_by_distance(d).shape == (*shape, 4)
    p2, q2 = frames.transform_by_distance(d)
    np.testing.assert_array_equal(p2, positions)
    np.testing.assert_array_equal(q2, q)


def test_transform_of_a_python_float():
    table = table_of("helix")
    positions, q = transform_by_distance(table, 2.5)
    assert positions.shape == (3,)
    assert q.shape == (4,)
    np.testing.assert_array_equal(positions, table.sample_by_distance(2.5))


# -- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize("dim", [1, 2, 4])
def test_frames_need_a_3d_spline(dim):
    points = np.random.default_rng(dim).uniform(-1, 1, (4, dim))
    with pytest.raises(ValueError, match="3D"):
        FrameTable(ArcLengthTable(catmull_rom(points)))


def test_frames_need_a_table():
    with pytest.raises(TypeError, match="`table`"):
        FrameTable(catmull_rom(helix_points()))


@pytest.mark.parametrize("mode", ["banana", "Frenet", "", None])
def test_unknown_mode(mode):
    with pytest.raises(ValueError, match="`mode`"):
        FrameTable(table_of("helix"), mode=mode)
    with pytest.raises(ValueError, match="`mode`"):
        orientation_by_distance(table_of("helix"), 1.0, mode=mode)


@pytest.mark.parametrize(
    ("name", "value"),
    [("up", (0, 0, 0)), ("up", (0, 1)), ("up", (0, np.nan, 1)), ("forward_axis", (0, 0, 0)),
     ("up_axis", (0.0, 0.0, 0.0)), ("up_axis", np.eye(3))],
)  # fmt: skip
def test_bad_vectors(name, value):
    with pytest.raises(ValueError, match=f"`{name}`"):
        FrameTable(table_of("helix"), **{name: value})


@pytest.mark.parametrize("bad", [np.nan, [0.0, np.inf], [[1.0, -np.inf]]])
def test_non_finite_distances(bad):
    frames = frames_of("helix")
    calls = (
        frames.frames_by_distance,
        frames.orientation_by_distance,
        frames.transform_by_distance,
        functools.partial(orientation_by_distance, table_of("helix")),
    )
    for query in calls:
        with pytest.raises(ValueError, match="`d`"):
            query(bad)


@pytest.mark.parametrize(
    "roll",
    [([2.0, 1.0], [0.1, 0.2]), ([1.0, 1.0], [0.1, 0.2]), ([1.0, 2.0], [0.1]),
     ([1.0, 2.0, 3.0], [0.1, 0.2]), ([], []), ([-0.5, 1.0], [0.1, 0.2]), ([1.0, 1e3], [0.1, 0.2]),
     (1.0,), 3.0, ([1.0, 2.0], [0.1, 0.2], [0.3]),
     [0.0, 0.3], ([2.0], [0.7]), (2.0, 0.7), ([[1.0, 2.0]], [[0.1, 0.2]])],
)  # fmt: skip
def test_bad_roll(roll):
    with pytest.raises(ValueError, match="`roll`"):
        FrameTable(table_of("helix"), roll=roll)


def test_non_finite_roll_angle():
    with pytest.raises(ValueError, match="`roll"):
        FrameTable(table_of("helix"), roll=([1.0, 2.0], [0.1, np.nan]))


@pytest.mark.parametrize("max_turn", [0.0, -0.01, 1e-7, 0.51, 3.0, np.nan, np.inf])
def test_bad_max_turn(max_turn):
    with pytest.raises(ValueError, match="`max_turn`"):
        FrameTable(table_of("helix"), max_turn=max_turn)


@pytest.mark.parametrize("tolerance", [0.0, -1e-10, 9e-13, 0.011, 1.0, np.nan, np.inf])
def test_bad_tolerance(tolerance):
    with pytest.raises(ValueError, match="`tolerance`"):
        FrameTable(table_of("helix"), tolerance=tolerance)


@pytest.mark.parametrize("tolerance", ["1e-10", None, [1e-10], True, 1e-10j])
def test_tolerance_must_be_a_real_number(tolerance):
    with pytest.raises(TypeError, match="`tolerance`"):
        FrameTable(table_of("helix"), tolerance=tolerance)


# -- up parallel to the first tangent (documented in FrameTable's `up`) ----------------------


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize(
    ("start", "up", "expected"),
    [
        ((0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),  # climbing +Z, default up: +X
        ((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0)),  # antiparallel: the same rule
        ((1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (0.0, 1.0, 0.0)),  # along +X: the y axis
        ((0.0, 1.0, 1.0), (0.0, 3.0, 3.0), (1.0, 0.0, 0.0)),  # x is least aligned
    ],
)
def test_up_parallel_to_the_first_tangent_starts_on_the_least_aligned_axis(
    start, up, expected, mode
):
    direction = np.array(start) / np.linalg.norm(start)
    bend = np.cross(direction, expected)  # the curve turns away from the start direction later
    points = [np.zeros(3), 2.0 * direction, 4.0 * direction, 5.0 * direction + bend]
    tangents = [direction, direction, direction, direction]
    table = ArcLengthTable(HermiteSpline(points, tangents))
    frames = FrameTable(table, mode=mode, up=up)
    tangent, normal, _ = frames.frames_by_distance(0.0)
    np.testing.assert_allclose(tangent, direction, rtol=0, atol=TOL)
    # (Frenet: the first segment is straight, so it starts by the same rule and carries it)
    np.testing.assert_allclose(normal, expected, rtol=0, atol=TOL)
