"""Layer 5: positions and orientations for Unity, Godot, glTF and Blender.

hermite's world is right-handed with +Z up, and its quaternions are scalar-first
``(w, x, y, z)``, taking the body's ``forward_axis`` (default +X) onto the path's tangent and its
``up_axis`` (default +Z) onto the normal (see :class:`hermite.FrameTable`). Each engine differs in
three things, and each converter here handles all three:

* the **world axes**: engine coordinates are ``C @ p`` for a fixed signed permutation ``C``;
* the **body axes**: the engine's own forward and up of an object (or a camera) in its local
  coordinates;
* the **quaternion layout**: component order, scalar-last for all but Blender.

=========  ==========  ====  =========================  ===============  ==============
engine     handedness  up    world ``C @ (x, y, z)``    object forward,  camera forward,
                                                        up               up
=========  ==========  ====  =========================  ===============  ==============
Unity      left        +Y    ``(x, z, y)``              +Z, +Y           +Z, +Y
Godot      right       +Y    ``(x, z, -y)``             -Z, +Y           -Z, +Y
glTF       right       +Y    ``(x, z, -y)``             +Z, +Y           -Z, +Y
Blender    right       +Z    ``(x, y, z)``              -Y, +Z           -Z, +Y
=========  ==========  ====  =========================  ===============  ==============

hermite's +Y (the direction a default body faces after a quarter turn left) becomes the engine's
forward direction in Unity (+Z) and Godot (-Z); the glTF and Blender mappings are the ones
Blender's glTF exporter uses (``(x, y, z) -> (x, z, -y)``), so a Blender object facing -Y faces
+Z in glTF.

The converted quaternion ``q_e`` satisfies ``R(q_e) F_e = C T`` and ``R(q_e) U_e = C N``: turning
the engine's forward ``F_e`` and up ``U_e`` by the engine's own rotation of ``q_e`` gives the
path's tangent ``T`` and normal ``N`` in engine coordinates. The map is linear in ``q``
(``q_e = (w, det(C) C v) k`` for a fixed quaternion ``k`` of the body axes), so ``-q`` gives
``-q_e``: a sign-continuous sequence stays sign-continuous, and no sign is picked.

Roll: a positive ``roll`` of a frame table is a right-handed turn about the forward direction,
so the up vector leans to the body's right: the right side dips, as when banking into a
right-hand bend, and seen from behind the body turns clockwise. The conventions page states it
in each engine's own terms.
"""

from __future__ import annotations

from typing import Literal, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from hermite._validation import FloatArray, as_float_array, body_axes, check_choice, unit_rows
from hermite.quaternion import from_matrix, multiply, to_matrix

__all__ = [
    "ENGINES",
    "EngineConvention",
    "engine_convention",
    "godot_basis",
    "to_blender",
    "to_engine",
    "to_gltf",
    "to_godot",
    "to_unity",
]

Engine = Literal["unity", "godot", "gltf", "blender"]
Body = Literal["object", "camera"]
ENGINES: tuple[Engine, ...] = ("unity", "godot", "gltf", "blender")
_BODIES: tuple[Body, ...] = ("object", "camera")


class EngineConvention(NamedTuple):
    """An engine's axes: its world map, its body's forward and up, its quaternion layout."""

    world: FloatArray
    """``(3, 3)``: engine coordinates are ``world @ p`` for hermite coordinates ``p``."""
    forward: FloatArray
    """``(3,)``: the body's forward, in the engine's local coordinates."""
    up: FloatArray
    """``(3,)``: the body's up, in the engine's local coordinates."""
    scalar_first: bool
    """Whether the engine's quaternions are ``(w, x, y, z)`` (else ``(x, y, z, w)``)."""


def _constant(rows: list[list[float]] | list[float]) -> FloatArray:
    array = np.array(rows, dtype=np.float64)
    array.flags.writeable = False
    return array


_Y_UP = _constant([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # (x, z, -y)
_WORLDS: dict[Engine, FloatArray] = {
    "unity": _constant([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]),  # (x, z, y)
    "godot": _Y_UP,
    "gltf": _Y_UP,
    "blender": _constant([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
}
_PLUS_Z, _MINUS_Z = _constant([0.0, 0.0, 1.0]), _constant([0.0, 0.0, -1.0])
_PLUS_Y, _MINUS_Y = _constant([0.0, 1.0, 0.0]), _constant([0.0, -1.0, 0.0])
_BODY_AXES: dict[tuple[Engine, Body], tuple[FloatArray, FloatArray]] = {
    ("unity", "object"): (_PLUS_Z, _PLUS_Y),
    ("unity", "camera"): (_PLUS_Z, _PLUS_Y),
    ("godot", "object"): (_MINUS_Z, _PLUS_Y),
    ("godot", "camera"): (_MINUS_Z, _PLUS_Y),
    ("gltf", "object"): (_PLUS_Z, _PLUS_Y),
    ("gltf", "camera"): (_MINUS_Z, _PLUS_Y),
    ("blender", "object"): (_MINUS_Y, _PLUS_Z),
    ("blender", "camera"): (_MINUS_Z, _PLUS_Y),
}


def engine_convention(engine: Engine, body: Body = "object") -> EngineConvention:
    """The axes and quaternion layout of ``engine`` for an object or a camera.

    Parameters
    ----------
    engine : {"unity", "godot", "gltf", "blender"}
        The target.
    body : {"object", "camera"}, default "object"
        Whose forward and up: a model's or a camera's (they differ in glTF and Blender).

    Returns
    -------
    EngineConvention
        ``world`` (3, 3), ``forward`` and ``up`` (3,), read-only, and ``scalar_first``.

    Examples
    --------
    >>> godot = engine_convention("godot")
    >>> godot.world @ [0.0, 1.0, 0.0], godot.forward  # hermite +Y is Godot's forward, -Z
    (array([ 0.,  0., -1.]), array([ 0.,  0., -1.]))
    """
    name = cast("Engine", check_choice(engine, "engine", ENGINES))
    kind = cast("Body", check_choice(body, "body", _BODIES))
    forward, up = _BODY_AXES[name, kind]
    return EngineConvention(_WORLDS[name], forward, up, name == "blender")


def _array(value: npt.ArrayLike, name: str, width: int, what: str) -> FloatArray:
    array = as_float_array(value, name)
    if array.ndim < 1 or array.shape[-1] != width:
        raise ValueError(f"`{name}` must have shape (..., {width}) ({what}), got {array.shape}")
    return array


def to_engine(
    engine: Engine,
    positions: npt.ArrayLike,
    orientations: npt.ArrayLike,
    *,
    forward_axis: npt.ArrayLike = (1.0, 0.0, 0.0),
    up_axis: npt.ArrayLike = (0.0, 0.0, 1.0),
    body: Body = "object",
) -> tuple[FloatArray, FloatArray]:
    """Positions and quaternions of hermite's frames in ``engine``'s axes and layout.

    Parameters
    ----------
    engine : {"unity", "godot", "gltf", "blender"}
        The target (see the module notes for each one's axes).
    positions : array_like, shape (..., 3)
        Points in hermite's world (right-handed, +Z up).
    orientations : array_like, shape (..., 4)
        Scalar-first ``(w, x, y, z)`` quaternions from a :class:`~hermite.FrameTable` (any
        leading shape, not necessarily that of ``positions``); normalised first.
    forward_axis, up_axis : array_like, shape (3,), default (1, 0, 0) and (0, 0, 1)
        The body axes the frame table was built with (its ``forward_axis`` and ``up_axis``;
        ``frames.body_axes[:, 0]`` and ``[:, 1]``), perpendicular.
    body : {"object", "camera"}, default "object"
        Turn the engine's object axes or its camera axes onto the frames.

    Returns
    -------
    positions : ndarray, shape (..., 3)
        ``C @ p`` per point.
    quaternions : ndarray, shape (..., 4)
        The engine's rotations, ``(x, y, z, w)`` for Unity, Godot and glTF, ``(w, x, y, z)``
        for Blender, turning the engine's forward and up onto the path's tangent and normal.

    Examples
    --------
    >>> import numpy as np
    >>> from hermite import quaternion
    >>> heading_y = quaternion.from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)  # +X turned onto +Y
    >>> position, q = to_engine("unity", [1.0, 2.0, 3.0], heading_y)
    >>> position, q.round(12) + 0.0  # hermite +Y is Unity's forward: no rotation
    (array([1., 3., 2.]), array([0., 0., 0., 1.]))
    """
    axes = engine_convention(engine, body)
    points = _array(positions, "positions", 3, "x, y, z")
    raw = _array(orientations, "orientations", 4, "scalar-first w, x, y, z")
    quaternions = unit_rows(raw, "orientations")
    forward, up = body_axes(forward_axis, up_axis)
    world = axes.world
    sign = float(np.linalg.det(world))  # +1 or -1 exactly for a signed permutation
    # C R C^T has the quaternion (w, det(C) C v); k turns the engine's body onto C's image of ours.
    conjugated = np.concatenate(
        [quaternions[..., :1], sign * quaternions[..., 1:] @ world.T], axis=-1
    )
    ours = world @ np.stack([forward, up, np.cross(forward, up)], axis=1)
    ours[:, 2] = np.cross(ours[:, 0], ours[:, 1])
    theirs = np.stack([axes.forward, axes.up, np.cross(axes.forward, axes.up)], axis=1)
    result = multiply(conjugated, from_matrix(ours @ theirs.T))
    if not axes.scalar_first:
        result = np.roll(result, -1, axis=-1)
    return points @ world.T + 0.0, result + 0.0


def to_unity(
    positions: npt.ArrayLike,
    orientations: npt.ArrayLike,
    *,
    forward_axis: npt.ArrayLike = (1.0, 0.0, 0.0),
    up_axis: npt.ArrayLike = (0.0, 0.0, 1.0),
    body: Body = "object",
) -> tuple[FloatArray, FloatArray]:
    """Unity's ``Vector3`` positions and ``Quaternion(x, y, z, w)`` rotations.

    Unity is left-handed, +Y up, objects and cameras face +Z. Positions map ``(x, y, z)`` to
    ``(x, z, y)``; the quaternion turns ``Vector3.forward`` onto the path's tangent and
    ``Vector3.up`` onto its normal. Arguments and results as for :func:`to_engine`.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom, frame_table
    >>> rail = ArcLengthTable(catmull_rom([[0, 0, 0], [10, 0, 0]]))  # along hermite +X
    >>> position, q = to_unity(*frame_table(rail).transform_by_distance(4.0))
    >>> position, q.round(6) + 0.0  # Unity +X: forward (+Z) turned a quarter right about +Y
    (array([4., 0., 0.]), array([0.      , 0.707107, 0.      , 0.707107]))
    """
    return to_engine(
        "unity", positions, orientations, forward_axis=forward_axis, up_axis=up_axis, body=body
    )


def to_godot(
    positions: npt.ArrayLike,
    orientations: npt.ArrayLike,
    *,
    forward_axis: npt.ArrayLike = (1.0, 0.0, 0.0),
    up_axis: npt.ArrayLike = (0.0, 0.0, 1.0),
    body: Body = "object",
) -> tuple[FloatArray, FloatArray]:
    """Godot's ``Vector3`` positions and ``Quaternion(x, y, z, w)`` rotations.

    Godot is right-handed, +Y up, nodes and cameras look down -Z (``Vector3.FORWARD``).
    Positions map ``(x, y, z)`` to ``(x, z, -y)``; the quaternion turns -Z onto the path's
    tangent and +Y onto its normal. :func:`godot_basis` gives the ``Basis`` of the same
    rotations. Arguments and results as for :func:`to_engine`.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom, frame_table
    >>> rail = ArcLengthTable(catmull_rom([[0, 0, 0], [0, 10, 0]]))  # along hermite +Y
    >>> position, q = to_godot(*frame_table(rail).transform_by_distance(4.0))
    >>> position, q.round(12) + 0.0  # Godot -Z, its own forward: no rotation
    (array([ 0.,  0., -4.]), array([0., 0., 0., 1.]))
    """
    return to_engine(
        "godot", positions, orientations, forward_axis=forward_axis, up_axis=up_axis, body=body
    )


def to_gltf(
    positions: npt.ArrayLike,
    orientations: npt.ArrayLike,
    *,
    forward_axis: npt.ArrayLike = (1.0, 0.0, 0.0),
    up_axis: npt.ArrayLike = (0.0, 0.0, 1.0),
    body: Body = "object",
) -> tuple[FloatArray, FloatArray]:
    """The glTF node's ``translation`` and ``rotation`` ``[x, y, z, w]``.

    glTF is right-handed, +Y up; an asset's front faces +Z (its right is -X) and a camera
    looks down -Z with +Y up (``body="camera"``). Positions map ``(x, y, z)`` to
    ``(x, z, -y)``, as Blender's glTF exporter does. Arguments and results as for
    :func:`to_engine`.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom, frame_table
    >>> rail = ArcLengthTable(catmull_rom([[0, 0, 0], [0, -10, 0]]))  # along hermite -Y
    >>> position, q = to_gltf(*frame_table(rail).transform_by_distance(4.0))
    >>> position, q.round(12) + 0.0  # glTF +Z, an asset's front: no rotation
    (array([0., 0., 4.]), array([0., 0., 0., 1.]))
    """
    return to_engine(
        "gltf", positions, orientations, forward_axis=forward_axis, up_axis=up_axis, body=body
    )


def to_blender(
    positions: npt.ArrayLike,
    orientations: npt.ArrayLike,
    *,
    forward_axis: npt.ArrayLike = (1.0, 0.0, 0.0),
    up_axis: npt.ArrayLike = (0.0, 0.0, 1.0),
    body: Body = "object",
) -> tuple[FloatArray, FloatArray]:
    """Blender ``location`` and ``rotation_quaternion`` ``(w, x, y, z)``.

    Blender is right-handed and +Z up like hermite, so positions are unchanged; an object's
    front faces -Y (the direction glTF's +Z front imports to), and a camera looks down its
    local -Z with +Y up (``body="camera"``). The quaternion is scalar-first, as
    ``mathutils.Quaternion((w, x, y, z))`` takes it. Arguments and results as for
    :func:`to_engine`.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom, frame_table
    >>> rail = ArcLengthTable(catmull_rom([[0, 0, 0], [0, -10, 0]]))  # along -Y
    >>> position, q = to_blender(*frame_table(rail).transform_by_distance(4.0))
    >>> position, q.round(12) + 0.0  # an object's front: no rotation
    (array([ 0., -4.,  0.]), array([1., 0., 0., 0.]))
    """
    return to_engine(
        "blender", positions, orientations, forward_axis=forward_axis, up_axis=up_axis, body=body
    )


def godot_basis(quaternions: npt.ArrayLike) -> FloatArray:
    """The ``Basis`` of Godot quaternions ``(x, y, z, w)``, as ``(..., 3, 3)`` matrices.

    Column ``k`` is the basis vector ``Basis.x``, ``.y``, ``.z`` for ``k = 0, 1, 2``, so
    ``Basis(Vector3(*m[:, 0]), Vector3(*m[:, 1]), Vector3(*m[:, 2]))`` rebuilds it and a node
    looks along ``-m[:, 2]``. The quaternions are normalised first.

    Parameters
    ----------
    quaternions : array_like, shape (..., 4)
        Scalar-last ``(x, y, z, w)``, as :func:`to_godot` returns them.

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> import numpy as np
    >>> half_turn_y = [0.0, 1.0, 0.0, 0.0]
    >>> godot_basis(half_turn_y) + 0.0  # Basis.z is now -Z: the node looks down +Z
    array([[-1.,  0.,  0.],
           [ 0.,  1.,  0.],
           [ 0.,  0., -1.]])
    """
    array = unit_rows(_array(quaternions, "quaternions", 4, "Godot's x, y, z, w"), "quaternions")
    return to_matrix(np.roll(array, 1, axis=-1))
