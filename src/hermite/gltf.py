"""Baked glTF animation out: a node moving along a path at constant speed (``hermite[gltf]``).

:func:`export_gltf` samples an arc-length table and its frames at evenly spaced times and
writes them as one glTF 2.0 animation: a node whose ``translation`` and ``rotation`` follow
the path from time 0 to ``duration`` at constant speed, LINEAR between keyframes. Blender
(File > Import > glTF 2.0), Godot, three.js, Babylon.js and Unity (through a glTF importer
such as glTFast or UnityGLTF) import it as an animated empty, node or camera.

Axes: glTF is right-handed with +Y up; hermite is right-handed with +Z up, so a point
``(x, y, z)`` is written as ``(x, z, -y)`` (as Blender's glTF exporter writes it).
Orientations go through :func:`hermite.to_gltf`: with ``body="object"`` the node's +Z (an
asset's front in glTF) is turned onto the path's tangent and its +Y onto the frames' normal;
with ``body="camera"`` its -Z (where a glTF camera looks) is the tangent and +Y the normal, and
the node carries a perspective camera. The frame table's own body axes (``forward_axis`` and
``up_axis``) say which of its axes are the tangent and the normal; they are mapped, not
written: the file's rotation always takes glTF's forward and up onto the path.

glTF interpolates LINEAR rotations by spherical interpolation of the stored quaternions, which
takes the long way round between ``q`` and a nearby ``-q``, so the keyframes are made
sign-continuous (:func:`hermite.quaternion.sign_continuous`) before they are written. All
accessor data is float32 (glTF has no float64), so positions and quaternions in the file are
hermite's float64 values rounded to float32.

Files: a ``.glb`` path gets one binary file (JSON chunk and BIN chunk); a ``.gltf`` path gets
one self-contained JSON file whose buffer is embedded as a base64 ``data:`` URI (no side
``.bin`` file). Importing this module needs pygltflib (``pip install 'hermite[gltf]'``).
"""

from __future__ import annotations

import base64
import math
import numbers
import os
from pathlib import Path
from typing import cast

import numpy as np
import numpy.typing as npt

from hermite._validation import as_real, check_choice, check_flag
from hermite.arclength import ArcLengthTable
from hermite.engines import Body, to_gltf
from hermite.frames import FrameTable
from hermite.quaternion import sign_continuous

try:
    import pygltflib
except ImportError as error:  # pragma: no cover - exercised with pygltflib hidden
    raise ImportError(
        "hermite.gltf needs pygltflib to write glTF files: pip install 'hermite[gltf]'"
    ) from error

__all__ = ["CAMERA_YFOV", "CAMERA_ZNEAR", "MAX_KEYFRAMES", "export_gltf"]

MAX_KEYFRAMES = 1_000_000
"""The most keyframes one export writes (9 hours at 30 frames per second)."""

CAMERA_YFOV = math.radians(50.0)
"""Vertical field of view, radians, of the camera written with ``body="camera"`` (three.js's)."""

CAMERA_ZNEAR = 0.1
"""Near clipping distance of that camera; it has no far plane (an infinite projection)."""

Float32Array = npt.NDArray[np.float32]

_BODIES: tuple[Body, ...] = ("object", "camera")
_EXTENSIONS = (".gltf", ".glb")
_FLOAT32_MAX = float(np.finfo(np.float32).max)
_DATA_URI = "data:application/octet-stream;base64,"

# Indices into the file's arrays, in the order they are written.
_RIDER = 0  # the moving node; the path's node, if any, is 1
_TIMES, _TRANSLATIONS, _ROTATIONS, _LINE = 0, 1, 2, 3  # accessors, one buffer view each
_TRANSLATION_SAMPLER, _ROTATION_SAMPLER = 0, 1


def _file_path(path: object) -> Path:
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"`path` must be a str or os.PathLike, got {type(path).__name__}")
    target = Path(path)
    if target.suffix.lower() not in _EXTENSIONS:
        raise ValueError(f"`path` must end in .gltf or .glb, got {str(target)!r}")
    return target


def _positive(value: object, name: str) -> float:
    number = as_real(value, name)
    if not number > 0.0:
        raise ValueError(f"`{name}` must be positive, got {number!r}")
    return number


def _keyframe_count(duration: float, fps: object, keyframes: object) -> int:
    """Keyframes from ``keyframes`` or from ``fps`` (30 when neither is given)."""
    if keyframes is not None:
        if fps is not None:
            raise ValueError(f"give `fps` or `keyframes`, not both (got {fps!r} and {keyframes!r})")
        if isinstance(keyframes, bool) or not isinstance(keyframes, numbers.Integral):
            raise TypeError(f"`keyframes` must be an integer, got {keyframes!r}")
        count = int(keyframes)
        if not 2 <= count <= MAX_KEYFRAMES:
            raise ValueError(f"`keyframes` must be in [2, {MAX_KEYFRAMES}], got {count}")
        return count
    rate = 30.0 if fps is None else _positive(fps, "fps")
    steps = duration * rate
    if not steps <= MAX_KEYFRAMES - 1:  # also catches an overflow to inf
        raise ValueError(
            f"`fps` * `duration` must give at most {MAX_KEYFRAMES} keyframes, got "
            f"{rate!r} * {duration!r}"
        )
    # a product within 1e-9 of a whole number is that number: 0.1 s at 30 fps is 3 steps
    return max(2, math.ceil(steps - 1e-9) + 1)


def _frames_for(source: ArcLengthTable, frames: object) -> FrameTable:
    if frames is None:
        return FrameTable(source)
    if not isinstance(frames, FrameTable):
        raise TypeError(f"`frames` must be a FrameTable or None, got {type(frames).__name__}")
    if not (frames.table is source or frames.table == source):
        raise ValueError("`frames` must be a FrameTable built on `source`")
    return frames


def _bounds(values: Float32Array) -> dict[str, list[float]]:
    """An accessor's ``min`` and ``max``: exactly the float32 values in the buffer."""
    return {"min": values.min(axis=0).tolist(), "max": values.max(axis=0).tolist()}


def export_gltf(
    source: ArcLengthTable,
    path: str | os.PathLike[str],
    *,
    duration: float,
    fps: float | None = None,
    keyframes: int | None = None,
    frames: FrameTable | None = None,
    body: Body = "object",
    line: bool = False,
    name: str = "rail",
) -> Path:
    """Write a glTF 2.0 file with a node moving along ``source`` at constant speed.

    The keyframes are evenly spaced in time from 0 to ``duration`` (both included), and so
    evenly spaced in distance from 0 to ``source.length``: keyframe ``k`` of ``n`` is at time
    ``duration * k / (n - 1)`` and distance ``length * k / (n - 1)``. Positions come from
    :meth:`ArcLengthTable.sample_by_distance`, orientations from the frame table, both
    converted by :func:`hermite.to_gltf` (see the module notes for the axes), rotations made
    sign-continuous. On a closed curve the last keyframe is back at the start, so the
    animation loops seamlessly.

    Parameters
    ----------
    source : ArcLengthTable
        The distance table of a 3D spline.
    path : str or os.PathLike
        The file to write (its folder must exist); its extension picks the container:
        ``.glb`` binary, ``.gltf`` JSON with the buffer embedded as a ``data:`` URI.
        An existing file is replaced.
    duration : float
        Seconds from the start of the path to its end, positive.
    fps : float, optional
        Keyframes per second, positive: ``ceil(duration * fps) + 1`` keyframes (at least 2),
        so the spacing is at most ``1 / fps`` (exactly that when ``duration * fps`` is whole;
        a product within 1e-9 of a whole number counts as whole).
        Default 30 when ``keyframes`` is not given; give one of the two.
    keyframes : int, optional
        The number of keyframes instead, in [2, :data:`MAX_KEYFRAMES`].
    frames : FrameTable, optional
        The orientations, built on ``source``; default ``FrameTable(source)``
        (rotation-minimizing, starting with the normal nearest world up +Z). Its
        ``body_axes`` say which body axes are the tangent and the normal.
    body : {"object", "camera"}, default "object"
        ``"object"``: the node's +Z faces along the path, +Y along the normal (an empty to
        parent a model to). ``"camera"``: its -Z looks along the path, +Y up, and the node
        holds a perspective camera (:data:`CAMERA_YFOV`, :data:`CAMERA_ZNEAR`).
    line : bool, default False
        Also write the path as a line-strip mesh (``mode`` 3) on a second, static node, its
        vertices the keyframe positions: the polyline the LINEAR translation traces.
    name : str, default "rail"
        The name of the moving node and of the animation (the path node is ``name + "-path"``,
        the camera ``name + "-camera"``).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        A ``duration`` or ``fps`` that is not positive, both ``fps`` and ``keyframes``, too many
        keyframes, a ``duration`` or path beyond float32's range, ``frames`` of another table,
        a 2D ``source``, or a ``path`` not ending in ``.gltf`` or ``.glb``.
    TypeError
        Arguments of the wrong type.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> rail = ArcLengthTable(catmull_rom([[0, 0, 0], [10, 0, 2], [20, 5, 2]]))
    >>> folder = Path(tempfile.mkdtemp())
    >>> written = export_gltf(rail, folder / "rail.glb", duration=4.0, fps=24, line=True)
    >>> written.name, written.read_bytes()[:4]
    ('rail.glb', b'glTF')
    >>> import pygltflib
    >>> gltf = pygltflib.GLTF2.load(written)
    >>> [accessor.count for accessor in gltf.accessors]  # times, translations, rotations, line
    [97, 97, 97, 97]
    >>> gltf.accessors[0].min, gltf.accessors[0].max  # seconds
    ([0.0], [4.0])
    """
    if not isinstance(source, ArcLengthTable):
        raise TypeError(f"`source` must be an ArcLengthTable, got {type(source).__name__}")
    if source.spline.dim != 3:
        raise ValueError(f"`source` must measure a 3D spline, got dimension {source.spline.dim}")
    target = _file_path(path)
    seconds = _positive(duration, "duration")
    count = _keyframe_count(seconds, fps, keyframes)
    kind = cast("Body", check_choice(body, "body", _BODIES))
    with_line = check_flag(line, "line")
    if not isinstance(name, str):
        raise TypeError(f"`name` must be a str, got {type(name).__name__}")
    table = _frames_for(source, frames)

    if seconds > _FLOAT32_MAX:
        raise ValueError(
            f"`duration` must fit in float32 (at most {_FLOAT32_MAX!r}), got {seconds!r}"
        )
    # float32 tells n <= MAX_KEYFRAMES evenly spaced times apart (2**24 steps would be needed)
    times = np.linspace(0.0, seconds, count).astype(np.float32)
    distances = np.linspace(0.0, source.length, count)
    positions = source.sample_by_distance(distances, out_of_range="clamp")
    reach = float(np.abs(positions).max())
    if reach > _FLOAT32_MAX:
        raise ValueError(
            f"`source` must stay within float32's range (|x| <= {_FLOAT32_MAX!r}), "
            f"reaches {reach!r}"
        )
    orientations = sign_continuous(table.orientation_by_distance(distances))
    translations, rotations = to_gltf(
        positions,
        orientations,
        forward_axis=table.body_axes[:, 0],
        up_axis=table.body_axes[:, 1],
        body=kind,
    )
    gltf, blob = _document(
        times.reshape(-1, 1),
        translations.astype(np.float32),
        rotations.astype(np.float32),
        kind,
        with_line,
        name,
    )
    if target.suffix.lower() == ".glb":
        gltf.set_binary_blob(blob)
        gltf.save_binary(str(target))
    else:
        gltf.buffers[0].uri = _DATA_URI + base64.b64encode(blob).decode("ascii")
        gltf.save_json(str(target))
    return target


def _document(
    times: Float32Array,
    translations: Float32Array,
    rotations: Float32Array,
    body: Body,
    line: bool,
    name: str,
) -> tuple[pygltflib.GLTF2, bytes]:
    """The glTF document and its one buffer's bytes (little-endian float32 throughout)."""
    count = times.shape[0]
    columns = [times, translations, rotations] + ([translations] if line else [])
    kinds = ["SCALAR", "VEC3", "VEC4", "VEC3"]
    chunks = [np.ascontiguousarray(data, dtype="<f4").tobytes() for data in columns]
    offsets = np.concatenate([[0], np.cumsum([len(chunk) for chunk in chunks])]).tolist()
    views, accessors = [], []
    for index, chunk in enumerate(chunks):
        views.append(
            pygltflib.BufferView(
                buffer=0,
                byteOffset=offsets[index],
                byteLength=len(chunk),
                target=pygltflib.ARRAY_BUFFER if index == _LINE else None,
            )
        )
        bounds = _bounds(columns[index]) if index in (_TIMES, _LINE) else {}
        accessors.append(
            pygltflib.Accessor(
                bufferView=index,
                componentType=pygltflib.FLOAT,
                count=count,
                type=kinds[index],
                **bounds,
            )
        )
    first_translation = translations[0].astype(np.float64).tolist()
    first_rotation = rotations[0].astype(np.float64).tolist()
    rider = pygltflib.Node(name=name, translation=first_translation, rotation=first_rotation)
    cameras = []
    if body == "camera":
        rider.camera = 0
        cameras.append(
            pygltflib.Camera(
                name=f"{name}-camera",
                type="perspective",
                perspective=pygltflib.Perspective(yfov=CAMERA_YFOV, znear=CAMERA_ZNEAR),
            )
        )
    nodes = [rider]
    meshes = []
    if line:
        strip = pygltflib.Primitive(
            attributes=pygltflib.Attributes(POSITION=_LINE), mode=pygltflib.LINE_STRIP
        )
        meshes.append(pygltflib.Mesh(name=f"{name}-path", primitives=[strip]))
        nodes.append(pygltflib.Node(name=f"{name}-path", mesh=0))
    samplers = [
        pygltflib.AnimationSampler(input=_TIMES, output=output, interpolation="LINEAR")
        for output in (_TRANSLATIONS, _ROTATIONS)
    ]
    channels = [
        pygltflib.AnimationChannel(
            sampler=sampler, target=pygltflib.AnimationChannelTarget(node=_RIDER, path=what)
        )
        for sampler, what in (
            (_TRANSLATION_SAMPLER, "translation"),
            (_ROTATION_SAMPLER, "rotation"),
        )
    ]
    gltf = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0", generator="hermite.gltf"),
        scene=0,
        scenes=[pygltflib.Scene(name=f"{name}-scene", nodes=list(range(len(nodes))))],
        nodes=nodes,
        meshes=meshes,
        cameras=cameras,
        animations=[pygltflib.Animation(name=name, channels=channels, samplers=samplers)],
        accessors=accessors,
        bufferViews=views,
        buffers=[pygltflib.Buffer(byteLength=offsets[-1])],
    )
    blob = b"".join(chunks)
    return gltf, blob
