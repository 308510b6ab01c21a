"""Layer 5: positions and orientations for Unity, Godot, glTF and Blender.

Ground truth is each engine's own rotation, written here from the engine's source or spec and
not from :mod:`hermite.quaternion`: Unity's ``Quaternion * Vector3`` and ``AngleAxis``
(UnityCsReference, ``Quaternion.cs``), Godot's ``Quaternion::xform``, ``Quaternion(axis, angle)``
and ``Basis::set_quaternion`` (``core/math``), glTF's ``rotation`` ``[x, y, z, w]`` through
SciPy's scalar-last ``Rotation.from_quat`` (the same layout), and Blender's ``Quaternion @ Vector``
as the sandwich ``q (0, v) q*`` of scalar-first quaternions. Each test turns the engine's own
forward and up axes with the converted quaternion and compares them with the hermite frame's
tangent and normal (from :meth:`FrameTable.frames_by_distance`, not from its quaternions), mapped
into the engine's world axes by hand-written tables.

Unity's rotation formula has the same components as a right-handed one; its handedness is in the
axes, and ``test_unity_is_left_handed`` pins it: a positive turn about up takes forward to right
(clockwise seen from above), as Unity documents.

Tolerance: 1e-12, as in ``test_quaternion.py``: two independent computations of one unit vector
from unit quaternions differ by a few ulp, while a wrong axis, sign or order is an O(1) error.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import hermite
from hermite import ArcLengthTable, FrameTable, car, catmull_rom, quaternion

TOL = 1e-12

# Engine world coordinates of hermite's (x, y, z), written out per engine (not taken from the
# module): Unity (x, z, y), Godot and glTF (x, z, -y), Blender (x, y, z).
WORLD = {
    "unity": lambda p: np.stack([p[..., 0], p[..., 2], p[..., 1]], axis=-1),
    "godot": lambda p: np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=-1),
    "gltf": lambda p: np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=-1),
    "blender": lambda p: np.array(p, dtype=float),
}
# (engine, body): forward, up and right in the engine's local axes, from the engines' manuals.
AXES = {
    ("unity", "object"): ([0, 0, 1], [0, 1, 0], [1, 0, 0]),
    ("unity", "camera"): ([0, 0, 1], [0, 1, 0], [1, 0, 0]),
    ("godot", "object"): ([0, 0, -1], [0, 1, 0], [1, 0, 0]),
    ("godot", "camera"): ([0, 0, -1], [0, 1, 0], [1, 0, 0]),
    ("gltf", "object"): ([0, 0, 1], [0, 1, 0], [-1, 0, 0]),  # "-X as right"
    ("gltf", "camera"): ([0, 0, -1], [0, 1, 0], [1, 0, 0]),
    ("blender", "object"): ([0, -1, 0], [0, 0, 1], [-1, 0, 0]),
    ("blender", "camera"): ([0, 0, -1], [0, 1, 0], [1, 0, 0]),
}
CONVERTERS = {
    "unity": hermite.to_unity,
    "godot": hermite.to_godot,
    "gltf": hermite.to_gltf,
    "blender": hermite.to_blender,
}


# -- the engines' own rotations -----------------------------------------------------------------


def unity_rotate(q, v):
    """Unity's ``Quaternion * Vector3`` for ``q = (x, y, z, w)``, as in Quaternion.cs."""
    x, y, z, w = np.moveaxis(np.asarray(q), -1, 0)
    vx, vy, vz = np.moveaxis(np.broadcast_to(v, (*np.shape(q)[:-1], 3)), -1, 0)
    x2, y2, z2 = x * 2.0, y * 2.0, z * 2.0
    xx, yy, zz, xy, xz, yz = x * x2, y * y2, z * z2, x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    return np.stack(
        [
            (1.0 - (yy + zz)) * vx + (xy - wz) * vy + (xz + wy) * vz,
            (xy + wz) * vx + (1.0 - (xx + zz)) * vy + (yz - wx) * vz,
            (xz - wy) * vx + (yz + wx) * vy + (1.0 - (xx + yy)) * vz,
        ],
        axis=-1,
    )


def unity_angle_axis(degrees, axis):
    """Unity's ``Quaternion.AngleAxis(angle, axis)``, ``(x, y, z, w)``."""
    half = np.radians(degrees) / 2.0
    return np.array([*(np.sin(half) * np.asarray(axis, float)), np.cos(half)])


def unity_multiply(a, b):
    """Unity's ``lhs * rhs`` (``rhs`` applied first), ``(x, y, z, w)``."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by + ay * bw + az * bx - ax * bz,
            aw * bz + az * bw + ax * by - ay * bx,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def godot_rotate(q, v):
    """Godot's ``Quaternion::xform``: ``v + 2 (w (u x v) + u x (u x v))``, ``q = (x, y, z, w)``."""
    q = np.asarray(q)
    u, w = q[..., :3], q[..., 3:]
    uv = np.cross(u, np.broadcast_to(v, u.shape))
    return v + 2.0 * (uv * w + np.cross(u, uv))


def godot_from_axis_angle(axis, angle):
    """Godot's ``Quaternion(axis, angle)`` (right-handed), ``(x, y, z, w)``."""
    return np.array([*(np.sin(angle / 2.0) * np.asarray(axis, float)), np.cos(angle / 2.0)])


def godot_set_quaternion(q):
    """Godot's ``Basis::set_quaternion``: the rows it sets, so column k is axis k."""
    x, y, z, w = np.moveaxis(np.asarray(q), -1, 0)
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz, xx, xy, xz = w * xs, w * ys, w * zs, x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    rows = [
        [1.0 - (yy + zz), xy - wz, xz + wy],
        [xy + wz, 1.0 - (xx + zz), yz - wx],
        [xz - wy, yz + wx, 1.0 - (xx + yy)],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def gltf_rotate(q, v):
    """A glTF node's ``rotation`` ``[x, y, z, w]`` applied to ``v`` (SciPy's own layout)."""
    q = np.asarray(q)
    flat = Rotation.from_quat(q.reshape(-1, 4)).apply(np.broadcast_to(v, (q[..., 0].size, 3)))
    return flat.reshape((*q.shape[:-1], 3))


def blender_rotate(q, v):
    """Blender's ``Quaternion((w, x, y, z)) @ Vector(v)``: the sandwich ``q (0, v) q*``."""

    def hamilton(a, b):
        aw, av = a[..., :1], a[..., 1:]
        bw, bv = b[..., :1], b[..., 1:]
        return np.concatenate(
            [aw * bw - np.sum(av * bv, -1, keepdims=True), aw * bv + bw * av + np.cross(av, bv)],
            axis=-1,
        )

    q = np.asarray(q)
    pure = np.concatenate(
        [np.zeros((*q.shape[:-1], 1)), np.broadcast_to(v, (*q.shape[:-1], 3))], -1
    )
    return hamilton(hamilton(q, pure), q * [1.0, -1.0, -1.0, -1.0])[..., 1:]


ROTATE = {
    "unity": unity_rotate,
    "godot": godot_rotate,
    "gltf": gltf_rotate,
    "blender": blender_rotate,
}
PAIRS = sorted(AXES)


# -- the paths ----------------------------------------------------------------------------------


@functools.cache
def track() -> ArcLengthTable:
    return ArcLengthTable(car.demo_track())


SQRT_HALF = np.sqrt(0.5)
FRAME_OPTIONS = {
    "default": {},
    "godot-body": {"forward_axis": (0, 0, -1), "up_axis": (0, 1, 0), "up": (0, 1, 0)},
    "skew-body-rolled": {
        "mode": "up_vector",
        "forward_axis": (0.0, SQRT_HALF, SQRT_HALF),
        "up_axis": (0.0, -SQRT_HALF, SQRT_HALF),
        "roll": ([0.0, 40.0, 90.0, 140.0], [0.0, 0.4, -0.3, 0.1]),
    },
}


@functools.cache
def frames(name: str) -> FrameTable:
    return FrameTable(track(), **FRAME_OPTIONS[name])


def body_keywords(name: str) -> dict[str, object]:
    options = FRAME_OPTIONS[name]
    return {k: options[k] for k in ("forward_axis", "up_axis") if k in options}


# -- body axes on the 3D track ------------------------------------------------------------------


@pytest.mark.parametrize("frame_name", sorted(FRAME_OPTIONS))
@pytest.mark.parametrize(("engine", "body"), PAIRS)
def test_engine_axes_follow_the_frames(engine, body, frame_name):
    table = frames(frame_name)
    d = np.linspace(0.0, track().length, 61)
    positions, orientations = table.transform_by_distance(d)
    tangents, normals, _ = table.frames_by_distance(d)
    new_positions, q = CONVERTERS[engine](
        positions, orientations, body=body, **body_keywords(frame_name)
    )
    forward, up, _ = AXES[engine, body]
    rotate = ROTATE[engine]
    assert np.abs(rotate(q, forward) - WORLD[engine](tangents)).max() <= TOL
    assert np.abs(rotate(q, up) - WORLD[engine](normals)).max() <= TOL
    assert np.abs(np.linalg.norm(q, axis=-1) - 1.0).max() <= TOL
    assert np.array_equal(new_positions, WORLD[engine](positions))


@pytest.mark.parametrize(("engine", "body"), PAIRS)
def test_positions_move_along_the_engine_forward(engine, body):
    """The tangent mapped like a position is where the engine's forward points."""
    d = np.linspace(0.0, track().length, 37)
    _, orientations = frames("default").transform_by_distance(d)
    velocity = track().sample_by_distance(d, nu=1)
    mapped, q = CONVERTERS[engine](velocity, orientations, body=body)
    assert np.abs(ROTATE[engine](q, AXES[engine, body][0]) - mapped).max() <= TOL


@pytest.mark.parametrize("engine", sorted(CONVERTERS))
def test_positions_by_hand(engine):
    expected = {
        "unity": [1.0, 3.0, 2.0],
        "godot": [1.0, 3.0, -2.0],
        "gltf": [1.0, 3.0, -2.0],
        "blender": [1.0, 2.0, 3.0],
    }[engine]
    positions, _ = CONVERTERS[engine]([1.0, 2.0, 3.0], quaternion.identity())
    assert positions.tolist() == expected


def test_unity_is_left_handed():
    """Unity documents AngleAxis(90, up) * forward as right: clockwise seen from above."""
    turned = unity_rotate(unity_angle_axis(90.0, [0, 1, 0]), [0.0, 0.0, 1.0])
    assert np.abs(turned - [1.0, 0.0, 0.0]).max() <= TOL
    # and hermite's left turn (+Y from +X, about +Z) arrives as Unity's forward
    _, q = hermite.to_unity([0, 0, 0], quaternion.from_axis_angle([0, 0, 1], np.pi / 2))
    assert np.abs(unity_rotate(q, [0, 0, 1]) - [0.0, 0.0, 1.0]).max() <= TOL


def test_godot_basis_is_godots():
    d = np.linspace(0.0, track().length, 25).reshape(5, 5)
    tangents, normals, _ = frames("default").frames_by_distance(d)
    _, q = hermite.to_godot(*frames("default").transform_by_distance(d))
    basis = hermite.godot_basis(q)
    assert basis.shape == (5, 5, 3, 3)
    assert np.abs(basis - godot_set_quaternion(q)).max() <= TOL
    assert np.abs(-basis[..., :, 2] - WORLD["godot"](tangents)).max() <= TOL  # -Basis.z
    assert np.abs(basis[..., :, 1] - WORLD["godot"](normals)).max() <= TOL  # Basis.y


def test_gltf_matches_blenders_exporter():
    """glTF-Blender-IO's swizzle: location (x, z, -y), rotation (w, x, z, -y)."""
    d = np.linspace(0.0, track().length, 19)
    blender_body = {"forward_axis": (0, -1, 0), "up_axis": (0, 0, 1)}
    table = FrameTable(track(), **blender_body)
    positions, orientations = table.transform_by_distance(d)
    location, rotation = hermite.to_blender(positions, orientations, **blender_body)
    assert np.array_equal(location, positions)
    assert np.abs(rotation - orientations).max() <= TOL  # Blender's body: nothing to turn
    w, x, y, z = np.moveaxis(rotation, -1, 0)
    swizzled = np.stack([x, z, -y, w], axis=-1)  # (w, x, z, -y), then glTF's x, y, z, w
    translation, gltf_rotation = hermite.to_gltf(positions, orientations, **blender_body)
    px, py, pz = positions.T
    assert np.array_equal(translation, np.stack([px, pz, -py], axis=-1))
    assert np.abs(gltf_rotation - swizzled).max() <= TOL


unit = st.floats(-1.0, 1.0, allow_nan=False)


@given(
    q=st.tuples(unit, unit, unit, unit),
    forward=st.tuples(unit, unit, unit),
    helper=st.tuples(unit, unit, unit),
    pair=st.sampled_from(PAIRS),
)
def test_any_rotation_and_body_axes(q, forward, helper, pair):
    """Random rotations and body axes: the engine's forward and up are C R(q) f and C R(q) u."""
    q, f, h = np.array(q), np.array(forward), np.array(helper)
    assume(np.linalg.norm(q) > 0.1 and np.linalg.norm(f) > 0.1)
    f = f / np.linalg.norm(f)
    u = h - np.dot(h, f) * f
    assume(np.linalg.norm(u) > 0.1)
    u = u / np.linalg.norm(u)
    q = q / np.linalg.norm(q)
    engine, body = pair
    turned = Rotation.from_quat(q, scalar_first=True)  # SciPy: the hermite side's reference
    _, converted = CONVERTERS[engine]([0, 0, 0], q, forward_axis=f, up_axis=u, body=body)
    engine_forward, engine_up, _ = AXES[engine, body]
    rotate = ROTATE[engine]
    assert np.abs(rotate(converted, engine_forward) - WORLD[engine](turned.apply(f))).max() <= TOL
    assert np.abs(rotate(converted, engine_up) - WORLD[engine](turned.apply(u))).max() <= TOL


# -- the roll sign ------------------------------------------------------------------------------

ROLL = 0.3


@functools.cache
def straight() -> ArcLengthTable:
    return ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [0.0, 20.0, 0.0]]))  # heading +Y


def rolled(angle: float) -> FrameTable:
    return FrameTable(straight(), roll=([0.0, straight().length], [angle, angle]))


def test_positive_roll_leans_up_to_the_right_in_hermite():
    """Heading +Y with +Z up, the right is +X: a positive roll tilts the normal towards it."""
    _, normal, binormal = rolled(ROLL).frames_by_distance(10.0)
    expected = [np.sin(ROLL), 0.0, np.cos(ROLL)]
    assert np.abs(normal - expected).max() <= TOL
    assert np.abs(binormal - [np.cos(ROLL), 0.0, -np.sin(ROLL)]).max() <= TOL  # B = T x N


@pytest.mark.parametrize(("engine", "body"), PAIRS)
def test_positive_roll_leans_up_to_the_engine_right(engine, body):
    forward, up, right = AXES[engine, body]
    rotate = ROTATE[engine]
    _, level = CONVERTERS[engine](*rolled(0.0).transform_by_distance(10.0), body=body)
    _, banked = CONVERTERS[engine](*rolled(ROLL).transform_by_distance(10.0), body=body)
    world_right = rotate(level, right)
    assert np.abs(world_right - WORLD[engine](np.array([1.0, 0.0, 0.0]))).max() <= TOL
    leaning = np.cos(ROLL) * rotate(level, up) + np.sin(ROLL) * world_right
    assert np.abs(rotate(banked, up) - leaning).max() <= TOL
    assert np.abs(rotate(banked, forward) - rotate(level, forward)).max() <= TOL


def test_roll_in_unitys_terms():
    """A positive roll a is Unity's local rotation of -a degrees about Vector3.forward."""
    _, level = hermite.to_unity(*rolled(0.0).transform_by_distance(10.0))
    _, banked = hermite.to_unity(*rolled(ROLL).transform_by_distance(10.0))
    local = unity_multiply(level, unity_angle_axis(-np.degrees(ROLL), [0, 0, 1]))
    assert min(np.abs(local - banked).max(), np.abs(local + banked).max()) <= TOL


def test_roll_in_godots_terms():
    """A positive roll a is Godot's rotate_object_local(Vector3.FORWARD, a)."""
    _, level = hermite.to_godot(*rolled(0.0).transform_by_distance(10.0))
    _, banked = hermite.to_godot(*rolled(ROLL).transform_by_distance(10.0))
    local = unity_multiply(level, godot_from_axis_angle([0, 0, -1], ROLL))  # same product
    assert min(np.abs(local - banked).max(), np.abs(local + banked).max()) <= TOL


# -- shapes, signs, inputs ----------------------------------------------------------------------


def test_shapes_broadcast_independently_and_inputs_are_unchanged():
    positions = np.arange(24.0).reshape(2, 4, 3)
    orientations = quaternion.normalize(np.arange(1.0, 13.0).reshape(3, 4))
    before = positions.copy(), orientations.copy()
    for engine in hermite.ENGINES:
        p, q = hermite.to_engine(engine, positions, orientations)
        assert p.shape == (2, 4, 3)
        assert q.shape == (3, 4)
        assert hermite.to_engine(engine, positions[0, 0], orientations[0])[1].shape == (4,)
    assert np.array_equal(positions, before[0])
    assert np.array_equal(orientations, before[1])
    assert hermite.godot_basis(orientations).shape == (3, 3, 3)
    assert np.array_equal(orientations, before[1])


@pytest.mark.parametrize("engine", sorted(CONVERTERS))
def test_sign_is_kept_so_sequences_stay_continuous(engine):
    q = quaternion.normalize([[0.9, 0.1, -0.3, 0.2], [-0.2, 0.5, 0.4, -0.7]])
    _, plus = CONVERTERS[engine]([0, 0, 0], q)
    _, minus = CONVERTERS[engine]([0, 0, 0], -q)
    assert np.array_equal(minus, -plus)


def test_orientations_are_normalised():
    q = quaternion.from_axis_angle([0.3, -0.2, 0.9], 1.1)
    for engine in hermite.ENGINES:
        assert np.abs(hermite.to_engine(engine, [0, 0, 0], 3.0 * q)[1]
                      - hermite.to_engine(engine, [0, 0, 0], q)[1]).max() <= TOL  # fmt: skip


def test_engine_convention_tables():
    for (engine, body), (forward, up, _) in AXES.items():
        axes = hermite.engine_convention(engine, body)
        assert axes.forward.tolist() == forward
        assert axes.up.tolist() == up
        probe = np.array([1.0, 2.0, 3.0])
        assert np.array_equal(axes.world @ probe, WORLD[engine](probe))
        assert axes.scalar_first == (engine == "blender")
        assert not axes.world.flags.writeable
    assert np.linalg.det(hermite.engine_convention("unity").world) == -1.0  # left-handed


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: hermite.to_unity([0, 0], quaternion.identity()), ValueError, "`positions`"),
        (lambda: hermite.to_godot([0, 0, 0], [1, 0, 0]), ValueError, "`orientations`"),
        (lambda: hermite.to_gltf([0, 0, 0], [0, 0, 0, 0]), ValueError, "`orientations`"),
        (lambda: hermite.to_blender([0, 0, 0], [1, 0, 0, 0], up_axis=(1, 1, 0)), ValueError,
         "`forward_axis` and `up_axis` must be perpendicular"),
        (lambda: hermite.to_engine("unreal", [0, 0, 0], [1, 0, 0, 0]), ValueError, "`engine`"),
        (lambda: hermite.to_unity([0, 0, 0], [1, 0, 0, 0], body="light"), ValueError, "`body`"),
        (lambda: hermite.godot_basis([0, 0, 1]), ValueError, "`quaternions`"),
        (lambda: hermite.to_unity("abc", [1, 0, 0, 0]), TypeError, "`positions`"),
    ],
)  # fmt: skip
def test_bad_input_names_the_argument(call, error, match):
    with pytest.raises(error, match=match):
        call()
