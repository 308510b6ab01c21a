"""Baked glTF animation (``hermite.gltf``): files read back and checked against hermite.

Each file is written to ``tmp_path``, read back (pygltflib for the document, the buffer decoded
here with NumPy from the GLB's BIN chunk or the ``data:`` URI) and compared with hermite's own
values computed independently of the exporter: positions from
:meth:`ArcLengthTable.sample_by_distance` mapped to glTF's axes by hand (``(x, y, z) ->
(x, z, -y)``), orientations checked by turning glTF's forward and up axes with SciPy's
scalar-last ``Rotation.from_quat`` (glTF's ``[x, y, z, w]`` layout) and comparing them with the
frames' tangent and normal from :meth:`FrameTable.frames_by_distance`.

Tolerances: the stored float32 values must be *exactly* the float32 rounding of hermite's
float64 values (``np.float32(x)``, a relative error of at most 2**-24); vectors turned by the
stored quaternions must match the frames to 1e-6 (a unit quaternion rounded to float32 is off
by at most 4 * 2**-24 in norm, which moves a rotated unit vector by less than 5e-7).

``check_spec`` checks the glTF 2.0 specification's requirements (schema ``required`` fields,
enumerations, index ranges, the MUSTs on accessor bounds, animation inputs and the GLB
container), written out from the spec. When node and npm are on the PATH, the files are also
loaded by three.js's ``GLTFLoader`` and checked by the Khronos glTF validator (both installed
from npm into a temporary directory); those tests skip, with the reason, when that is not
possible.
"""

from __future__ import annotations

import base64
import importlib
import json
import math
import shutil
import struct
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import hermite
from hermite import ArcLengthTable, FrameTable, catmull_rom, quaternion

pygltflib = pytest.importorskip("pygltflib")
from hermite.gltf import CAMERA_YFOV, MAX_KEYFRAMES, export_gltf  # noqa: E402

ROTATED = 1e-6  # turned unit vectors, from float32 quaternions (see the module docstring)

RAIL_POINTS = [[0, -20, 2], [15, -12, 4], [20, 2, 6], [12, 16, 9], [-4, 20, 12], [-18, 10, 10]]
RING = [[10.0, 0.0, 1.0], [0.0, 10.0, 2.0], [-10.0, 0.0, 1.0], [0.0, -10.0, 0.0]]


@pytest.fixture(scope="module")
def rail():
    return ArcLengthTable(catmull_rom(RAIL_POINTS))


@pytest.fixture(scope="module")
def ring():
    return ArcLengthTable(catmull_rom(RING, closed=True))


def gltf_axes(p):
    """glTF world coordinates of hermite points, written out: (x, y, z) -> (x, z, -y)."""
    p = np.asarray(p, dtype=float)
    return np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=-1)


# -- reading a file back -------------------------------------------------------------------------

GLB_MAGIC, GLB_JSON, GLB_BIN = 0x46546C67, 0x4E4F534A, 0x004E4942
DATA_URI = "data:application/octet-stream;base64,"


def split_glb(data):
    """The JSON document and the BIN chunk of a GLB, checking the container (GLB_FORMAT.md)."""
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert (magic, version, length) == (GLB_MAGIC, 2, len(data))
    json_length, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == GLB_JSON
    assert json_length % 4 == 0  # chunks are 4-byte aligned
    text = data[20 : 20 + json_length]
    assert text == text.rstrip(b" ") + b" " * (len(text) - len(text.rstrip(b" ")))  # space-padded
    offset = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<II", data, offset)
    assert bin_type == GLB_BIN
    assert bin_length % 4 == 0
    assert offset + 8 + bin_length == len(data)
    return json.loads(text.decode("utf-8")), data[offset + 8 : offset + 8 + bin_length]


def read(path):
    """(JSON document as a dict, buffer 0's bytes) of a .glb or .gltf file."""
    data = path.read_bytes()
    if path.suffix == ".glb":
        document, blob = split_glb(data)
        assert "uri" not in document["buffers"][0]  # GLB-stored buffer
        assert len(blob) - 3 <= document["buffers"][0]["byteLength"] <= len(blob)
        return document, blob[: document["buffers"][0]["byteLength"]]
    document = json.loads(data.decode("utf-8"))
    uri = document["buffers"][0]["uri"]
    assert uri.startswith(DATA_URI)
    blob = base64.b64decode(uri[len(DATA_URI) :])
    assert len(blob) == document["buffers"][0]["byteLength"]
    return document, blob


WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
FLOAT = 5126


def decode(document, blob, index):
    """Accessor ``index`` as a float32 array of shape (count, width), from the buffer's bytes."""
    accessor = document["accessors"][index]
    assert accessor["componentType"] == FLOAT
    view = document["bufferViews"][accessor["bufferView"]]
    width = WIDTH[accessor["type"]]
    start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    values = np.frombuffer(blob, dtype="<f4", count=accessor["count"] * width, offset=start)
    return values.reshape(accessor["count"], width)


# -- the specification's requirements -----------------------------------------------------------

COMPONENT_SIZES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
PATHS = {"translation": "VEC3", "rotation": "VEC4", "scale": "VEC3", "weights": "SCALAR"}


def check_spec(document, blob):
    """The glTF 2.0 requirements this kind of file is subject to, from the specification."""
    # asset: `version` is required; the root's arrays, when present, have at least one item.
    assert document["asset"]["version"] == "2.0"
    for key, value in document.items():
        if isinstance(value, list):
            assert value, f"{key}: arrays in the root must not be empty (minItems 1)"
    buffers, views = document["buffers"], document["bufferViews"]
    accessors = document["accessors"]
    # buffer: `byteLength` required, >= 1.
    for buffer in buffers:
        assert buffer["byteLength"] >= 1
    assert buffers[0]["byteLength"] == len(blob)
    # bufferView: `buffer` and `byteLength` required; it lies inside its buffer; `target` is
    # ARRAY_BUFFER or ELEMENT_ARRAY_BUFFER when given.
    for view in views:
        assert 0 <= view["buffer"] < len(buffers)
        assert view["byteLength"] >= 1
        assert (
            view.get("byteOffset", 0) + view["byteLength"] <= buffers[view["buffer"]]["byteLength"]
        )
        assert view.get("target", 34962) in (34962, 34963)
    # accessor: `componentType`, `count` (>= 1) and `type` required; the data fits its view;
    # its offset (and the view's) is a multiple of the component size; `min`/`max`, when given,
    # have one entry per component and MUST match the data.
    for index, accessor in enumerate(accessors):
        assert accessor["componentType"] in COMPONENT_SIZES
        assert accessor["count"] >= 1
        assert accessor["type"] in WIDTH
        size = COMPONENT_SIZES[accessor["componentType"]] * WIDTH[accessor["type"]]
        view = views[accessor["bufferView"]]
        offset = accessor.get("byteOffset", 0)
        assert offset + size * accessor["count"] <= view["byteLength"]
        assert (offset + view.get("byteOffset", 0)) % COMPONENT_SIZES[
            accessor["componentType"]
        ] == 0
        if "min" in accessor or "max" in accessor:
            values = decode(document, blob, index)
            assert accessor["min"] == values.min(axis=0).tolist()
            assert accessor["max"] == values.max(axis=0).tolist()
    # animation: `channels` and `samplers` required (>= 1 each); channel: `sampler` and
    # `target` (`path` required, one of four); sampler: `input` and `output`, interpolation one
    # of three. The input accessor MUST have `min` and `max`, be float scalars and strictly
    # increasing; LINEAR outputs have one element per input; rotations are unit quaternions.
    nodes = document.get("nodes", [])
    for animation in document["animations"]:
        assert animation["channels"]
        assert animation["samplers"]
        for channel in animation["channels"]:
            sampler = animation["samplers"][channel["sampler"]]
            target = channel["target"]
            assert target["path"] in PATHS
            assert 0 <= target["node"] < len(nodes)
            assert sampler.get("interpolation", "LINEAR") in ("LINEAR", "STEP", "CUBICSPLINE")
            times = accessors[sampler["input"]]
            assert "min" in times
            assert "max" in times
            assert (times["type"], times["componentType"]) == ("SCALAR", FLOAT)
            assert np.all(np.diff(decode(document, blob, sampler["input"])[:, 0]) > 0)
            output = accessors[sampler["output"]]
            assert output["count"] == times["count"]
            assert (output["type"], output["componentType"]) == (PATHS[target["path"]], FLOAT)
            if target["path"] == "rotation":
                norms = np.linalg.norm(decode(document, blob, sampler["output"]), axis=1)
                assert np.abs(norms - 1.0).max() < 1e-6
        pairs = [(c["target"]["node"], c["target"]["path"]) for c in animation["channels"]]
        assert len(pairs) == len(set(pairs))  # one channel per node and property
    # mesh: `primitives` required (>= 1); primitive: `attributes` required; `mode` in 0..6;
    # POSITION is a float VEC3 and MUST have `min` and `max`.
    for mesh in document.get("meshes", []):
        assert mesh["primitives"]
        for primitive in mesh["primitives"]:
            assert primitive["attributes"]
            assert primitive.get("mode", 4) in range(7)
            position = accessors[primitive["attributes"]["POSITION"]]
            assert (position["type"], position["componentType"]) == ("VEC3", FLOAT)
            assert "min" in position
            assert "max" in position
            assert views[position["bufferView"]].get("target") == 34962
    # camera: `type` required; a perspective camera needs `yfov` > 0 and `znear` > 0.
    for camera in document.get("cameras", []):
        assert camera["type"] == "perspective"
        assert camera["perspective"]["yfov"] > 0
        assert camera["perspective"]["znear"] > 0
    # node: references in range; a rotation is a unit quaternion; scene: `nodes` are roots.
    for node in nodes:
        assert 0 <= node.get("mesh", 0) < max(1, len(document.get("meshes", [])))
        assert 0 <= node.get("camera", 0) < max(1, len(document.get("cameras", [])))
        if "rotation" in node:
            assert abs(np.linalg.norm(node["rotation"]) - 1.0) < 1e-6
    assert 0 <= document["scene"] < len(document["scenes"])
    children = {child for node in nodes for child in node.get("children", [])}
    for scene in document["scenes"]:
        assert all(0 <= k < len(nodes) and k not in children for k in scene["nodes"])


def check_against_hermite(path, table, frames, duration, count, body="object"):
    """The file's times, translations and rotations are hermite's, to float32 precision."""
    document, blob = read(path)
    check_spec(document, blob)
    sampler_input = document["animations"][0]["samplers"][0]["input"]
    times = decode(document, blob, sampler_input)[:, 0]
    expected_times = np.linspace(0.0, duration, count)
    np.testing.assert_array_equal(times, expected_times.astype(np.float32))
    distances = np.linspace(0.0, table.length, count)  # length * k / (count - 1)
    translation = decode(document, blob, 1)
    np.testing.assert_array_equal(
        translation, gltf_axes(table.sample_by_distance(distances)).astype(np.float32)
    )
    rotation = decode(document, blob, 2).astype(np.float64)
    # the same float32 values as hermite's own conversion of its quaternions ...
    q = quaternion.sign_continuous(frames.orientation_by_distance(distances))
    axes = frames.body_axes
    _, converted = hermite.to_gltf(
        np.zeros(3), q, forward_axis=axes[:, 0], up_axis=axes[:, 1], body=body
    )
    np.testing.assert_array_equal(rotation, converted.astype(np.float32))
    # ... which turn glTF's forward and up onto the frames' tangent and normal
    tangent, normal, _ = frames.frames_by_distance(distances)
    turned = Rotation.from_quat(rotation)
    forward = [0.0, 0.0, 1.0] if body == "object" else [0.0, 0.0, -1.0]
    assert np.abs(turned.apply(forward) - gltf_axes(tangent)).max() < ROTATED
    assert np.abs(turned.apply([0.0, 1.0, 0.0]) - gltf_axes(normal)).max() < ROTATED
    # sign-continuous: LINEAR rotation keys are slerped as stored
    assert np.all(np.sum(rotation[1:] * rotation[:-1], axis=1) > 0.0)
    return document, blob


# -- the tests ------------------------------------------------------------------------------------


@pytest.mark.parametrize("extension", [".glb", ".gltf"])
@pytest.mark.parametrize("body", ["object", "camera"])
def test_file_holds_hermites_positions_and_rotations(tmp_path, rail, extension, body):
    frames = FrameTable(rail)
    written = export_gltf(rail, tmp_path / f"rail{extension}", duration=12.0, fps=30, body=body)
    assert written == tmp_path / f"rail{extension}"
    document, _ = check_against_hermite(written, rail, frames, 12.0, 361, body)
    # the canonical quaternions flip sign once on this rail; the file's do not
    raw = frames.orientation_by_distance(np.linspace(0.0, rail.length, 361))
    assert (np.sum(raw[1:] * raw[:-1], axis=1) < 0).sum() == 1
    (node,) = document["nodes"]
    assert node["name"] == "rail"
    assert ("camera" in node) == (body == "camera")
    if body == "camera":
        assert document["cameras"][0]["perspective"]["yfov"] == CAMERA_YFOV
    loaded = pygltflib.GLTF2.load(str(written))  # pygltflib reads it too
    assert [a.count for a in loaded.accessors] == [361, 361, 361]
    assert loaded.animations[0].channels[1].target.path == "rotation"


def test_glb_and_gltf_hold_the_same_document_and_bytes(tmp_path, rail):
    glb, blob_glb = read(export_gltf(rail, tmp_path / "a.glb", duration=3.0, line=True))
    gltf, blob_gltf = read(export_gltf(rail, tmp_path / "a.gltf", duration=3.0, line=True))
    assert blob_glb == blob_gltf
    del gltf["buffers"][0]["uri"]
    assert glb == gltf


def test_export_is_deterministic(tmp_path, rail):
    first = export_gltf(rail, tmp_path / "one.glb", duration=2.0, line=True).read_bytes()
    again = export_gltf(rail, tmp_path / "two.glb", duration=2.0, line=True).read_bytes()
    assert first == again


@pytest.mark.parametrize(
    ("duration", "options", "count", "step"),
    [
        (4.0, {"fps": 24}, 97, 1 / 24),  # whole number of frames: spacing exactly 1 / fps
        (1.05, {"fps": 10}, 12, 1.05 / 11),  # 10.5 frames: 11 steps, each under 0.1 s
        (2.0, {}, 61, 1 / 30),  # default 30 frames per second
        (5.0, {"keyframes": 2}, 2, 5.0),
        (0.01, {"fps": 30}, 2, 0.01),  # shorter than a frame: the two ends
    ],
)
def test_keyframe_times(tmp_path, rail, duration, options, count, step):
    document, blob = read(export_gltf(rail, tmp_path / "t.glb", duration=duration, **options))
    times = decode(document, blob, 0)[:, 0].astype(np.float64)
    assert times.size == count
    assert times[0] == 0.0
    assert times[-1] == np.float32(duration)
    assert np.abs(np.diff(times) - step).max() <= 4 * np.spacing(np.float32(duration))
    assert document["accessors"][0]["min"] == [0.0]
    assert document["accessors"][0]["max"] == [float(np.float32(duration))]


def test_constant_speed(tmp_path, rail):
    """Equal times cover equal distances: the keyframes are equally spaced along the path."""
    count = 1201
    document, blob = read(export_gltf(rail, tmp_path / "s.glb", duration=10.0, keyframes=count))
    positions = decode(document, blob, 1).astype(np.float64)
    chords = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    arc = rail.length / (count - 1)
    # A chord of an arc of length s is shorter by at most (kappa s)**2 / 24 relative, and
    # float32 rounding moves each end by at most sqrt(3) * 2**-24 * |p|.
    d = np.linspace(0.0, rail.length, 20001)
    velocity, acceleration = rail.sample_by_distance(d, nu=1), rail.sample_by_distance(d, nu=2)
    kappa = np.linalg.norm(np.cross(velocity, acceleration), axis=1).max()  # unit speed
    rounding = 2 * math.sqrt(3) * 2.0**-24 * np.abs(positions).max() / arc
    bound = (kappa * arc) ** 2 / 24 + rounding
    assert bound < 1e-4
    assert np.abs(chords / arc - 1.0).max() <= bound


def test_path_mesh(tmp_path, rail):
    written = export_gltf(rail, tmp_path / "line.gltf", duration=4.0, fps=25, line=True)
    document, blob = check_against_hermite(written, rail, FrameTable(rail), 4.0, 101)
    assert [node.get("name") for node in document["nodes"]] == ["rail", "rail-path"]
    assert document["scenes"][document["scene"]]["nodes"] == [0, 1]
    (mesh,) = document["meshes"]
    (primitive,) = mesh["primitives"]
    assert primitive["mode"] == 3  # LINE_STRIP
    vertices = decode(document, blob, primitive["attributes"]["POSITION"])
    np.testing.assert_array_equal(vertices, decode(document, blob, 1))  # the keyframe positions
    assert document["nodes"][1]["mesh"] == 0
    assert all(c["target"]["node"] == 0 for c in document["animations"][0]["channels"])
    bare, _ = read(export_gltf(rail, tmp_path / "bare.gltf", duration=4.0, fps=25))
    assert "meshes" not in bare
    assert len(bare["nodes"]) == 1


def test_given_frames_and_their_body_axes(tmp_path, rail):
    """Up-vector frames with roll, and body axes of another convention, mapped onto glTF's."""
    keys = np.array([0.2, 0.8]) * rail.length
    roll = (keys, np.radians([0.0, -20.0]))
    frames = FrameTable(rail, mode="up_vector", roll=roll)
    godot_body = FrameTable(
        rail, mode="up_vector", roll=roll, forward_axis=(0, 0, -1), up_axis=(0, 1, 0)
    )
    check_against_hermite(
        export_gltf(rail, tmp_path / "f.glb", duration=6.0, frames=frames), rail, frames, 6.0, 181
    )
    path = export_gltf(rail, tmp_path / "g.glb", duration=6.0, frames=godot_body)
    check_against_hermite(path, rail, godot_body, 6.0, 181)
    ours, _ = read(tmp_path / "f.glb")
    one = decode(*read(tmp_path / "f.glb"), 2)
    other = decode(*read(tmp_path / "g.glb"), 2)
    assert ours["accessors"][2]["count"] == 181
    assert np.abs(one - other).max() < ROTATED  # the body axes change nothing in the file


def test_closed_curve_loops(tmp_path, ring):
    frames = FrameTable(ring)
    path = export_gltf(ring, tmp_path / "ring.glb", duration=8.0, fps=20)
    document, blob = check_against_hermite(path, ring, frames, 8.0, 161)
    translation, rotation = decode(document, blob, 1), decode(document, blob, 2)
    assert np.abs(translation[-1] - translation[0]).max() <= 4 * np.spacing(np.float32(10.0))
    turn = Rotation.from_quat(rotation[-1]) * Rotation.from_quat(rotation[0]).inv()
    assert turn.magnitude() < ROTATED  # back to the first rotation: a seamless loop


def test_string_path_and_upper_case_extension(tmp_path, rail):
    written = export_gltf(rail, str(tmp_path / "RAIL.GLB"), duration=1.0)
    assert written.read_bytes()[:4] == b"glTF"


def test_inputs_are_not_modified(tmp_path, rail):
    frames = FrameTable(rail)
    before = frames.orientation_by_distance(np.linspace(0.0, rail.length, 5))
    export_gltf(rail, tmp_path / "x.glb", duration=1.0, frames=frames)
    np.testing.assert_array_equal(
        frames.orientation_by_distance(np.linspace(0, rail.length, 5)), before
    )


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda t, p: export_gltf(t.spline, p, duration=1.0), TypeError, "`source` must be an"),
        (
            lambda t, p: export_gltf(ArcLengthTable(catmull_rom([[0, 0], [1, 1]])), p, duration=1),
            ValueError,
            r"`source` must measure a 3D spline, got dimension 2",
        ),
        (lambda t, p: export_gltf(t, 5, duration=1.0), TypeError, "`path` must be a str"),
        (
            lambda t, p: export_gltf(t, p.with_suffix(".obj"), duration=1.0),
            ValueError,
            r"`path` must end in \.gltf or \.glb",
        ),
        (lambda t, p: export_gltf(t, p, duration=0.0), ValueError, "`duration` must be positive"),
        (lambda t, p: export_gltf(t, p, duration=-1.0), ValueError, "`duration` must be positive"),
        (lambda t, p: export_gltf(t, p, duration=math.nan), ValueError, "`duration` must be fin"),
        (lambda t, p: export_gltf(t, p, duration="1"), TypeError, "`duration` must be a real"),
        (lambda t, p: export_gltf(t, p, duration=1.0, fps=0), ValueError, "`fps` must be posit"),
        (lambda t, p: export_gltf(t, p, duration=1.0, fps=-30), ValueError, "`fps` must be pos"),
        (
            lambda t, p: export_gltf(t, p, duration=1e6, fps=30),
            ValueError,
            rf"`fps` \* `duration` must give at most {MAX_KEYFRAMES} keyframes",
        ),
        (
            lambda t, p: export_gltf(t, p, duration=1.0, keyframes=1),
            ValueError,
            r"`keyframes` must be in \[2, ",
        ),
        (
            lambda t, p: export_gltf(t, p, duration=1.0, keyframes=2.0),
            TypeError,
            "`keyframes` must be an integer",
        ),
        (
            lambda t, p: export_gltf(t, p, duration=1.0, keyframes=True),
            TypeError,
            "`keyframes` must be an integer",
        ),
        (
            lambda t, p: export_gltf(t, p, duration=1.0, fps=30, keyframes=31),
            ValueError,
            "give `fps` or `keyframes`, not both",
        ),
        (
            lambda t, p: export_gltf(t, p, duration=1e39, fps=1e-40),
            ValueError,
            r"`duration` must fit in float32 \(at most 3.40282",
        ),
        (
            lambda t, p: export_gltf(
                ArcLengthTable(catmull_rom([[0, 0, 0], [1e39, 0, 0]])), p, duration=1.0
            ),
            ValueError,
            r"`source` must stay within float32's range .*, reaches 1\.0+1e\+39",
        ),
        (
            lambda t, p: export_gltf(t, p, duration=1.0, frames=t),
            TypeError,
            "`frames` must be a FrameTable or None, got ArcLengthTable",
        ),
        (
            lambda t, p: export_gltf(
                t, p, duration=1.0, frames=FrameTable(ArcLengthTable(catmull_rom(RING)))
            ),
            ValueError,
            "`frames` must be a FrameTable built on `source`",
        ),
        (lambda t, p: export_gltf(t, p, duration=1.0, body="light"), ValueError, "`body` must be"),
        (lambda t, p: export_gltf(t, p, duration=1.0, line=1), TypeError, "`line` must be True"),
        (lambda t, p: export_gltf(t, p, duration=1.0, name=3), TypeError, "`name` must be a str"),
    ],
)
def test_bad_arguments_name_themselves(tmp_path, rail, call, error, match):
    target = tmp_path / "bad.glb"
    with pytest.raises(error, match=match):
        call(rail, target)
    assert not target.exists()  # nothing is written before the arguments are checked


def test_without_pygltflib_the_import_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygltflib", None)  # import pygltflib raises ImportError
    monkeypatch.delitem(sys.modules, "hermite.gltf")
    with pytest.raises(ImportError, match=r"pip install 'hermite\[gltf\]'"):
        importlib.import_module("hermite.gltf")


# -- three.js and the Khronos validator under node ------------------------------------------------

NPM_PACKAGES = {"three": "three@0.187.0", "validator": "gltf-validator@2.0.0-dev.3.10"}

LOAD_SCRIPT = """
import { readFileSync } from 'node:fs';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
// FileLoader (used for the data: URI of a .gltf) reports progress with the browser's
// ProgressEvent, which node does not have.
globalThis.ProgressEvent ??= class extends Event {
  constructor(type, init = {}) { super(type); Object.assign(this, init); }
};
const bytes = readFileSync(process.argv[2]);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
new GLTFLoader().parse(buffer, '', (gltf) => {
  const clip = gltf.animations[0];
  const tracks = clip.tracks.map((t) => ({
    name: t.name, kind: t.ValueTypeName, interpolation: t.getInterpolation(),
    times: Array.from(t.times), values: Array.from(t.values),
  }));
  const node = gltf.scene.children[0];
  console.log(JSON.stringify({ name: clip.name, duration: clip.duration, tracks,
                               node: node.name, camera: node.isCamera === true }));
}, (error) => { console.error(String(error)); process.exit(1); });
"""

VALIDATE_SCRIPT = """
import { readFileSync } from 'node:fs';
import validator from 'gltf-validator';
const bytes = new Uint8Array(readFileSync(process.argv[2]));
const report = await validator.validateBytes(bytes);
console.log(JSON.stringify(report.issues));
"""


@pytest.fixture(scope="module")
def npm_folder(tmp_path_factory):
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed for the three.js and glTF validator checks")
    folder = tmp_path_factory.mktemp("npm")
    (folder / "package.json").write_text('{"type": "module", "private": true}')
    (folder / "load.mjs").write_text(LOAD_SCRIPT)
    (folder / "validate.mjs").write_text(VALIDATE_SCRIPT)
    return folder


def npm_install(folder, package):
    try:
        done = subprocess.run(
            ["npm", "install", "--no-audit", "--no-fund", "--no-save", package],
            cwd=folder, capture_output=True, text=True, timeout=120, check=False,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        pytest.skip(f"npm install {package} timed out")
    if done.returncode != 0:
        pytest.skip(f"npm install {package} failed: {done.stderr.strip()[-300:]}")


def run_node(folder, script, file):
    done = subprocess.run(
        ["node", script, str(file)], cwd=folder, capture_output=True, text=True, timeout=60,
        check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def three(npm_folder):
    npm_install(npm_folder, NPM_PACKAGES["three"])
    return npm_folder


@pytest.fixture(scope="module")
def khronos_validator(npm_folder):
    npm_install(npm_folder, NPM_PACKAGES["validator"])
    return npm_folder


@pytest.mark.parametrize(
    ("name", "body", "line"),
    [("rail.glb", "camera", True), ("rail.gltf", "object", False), ("ring.glb", "object", True)],
)
def test_threejs_gltfloader_reads_the_animation(tmp_path, three, rail, ring, name, body, line):
    table = ring if name.startswith("ring") else rail
    written = export_gltf(table, tmp_path / name, duration=5.0, fps=24, body=body, line=line)
    document, blob = read(written)
    loaded = run_node(three, "load.mjs", written)
    assert loaded["name"] == "rail"
    assert loaded["duration"] == pytest.approx(5.0, abs=0.0)
    assert loaded["camera"] == (body == "camera")
    position, rotation = loaded["tracks"]
    assert (position["kind"], rotation["kind"]) == ("vector", "quaternion")
    assert position["name"] == f"{loaded['node']}.position"
    assert rotation["name"] == f"{loaded['node']}.quaternion"
    assert position["interpolation"] == rotation["interpolation"] == 2301  # InterpolateLinear
    times = decode(document, blob, 0)[:, 0]
    for track, accessor in ((position, 1), (rotation, 2)):
        # three keeps the float32 arrays: the same numbers, exactly
        np.testing.assert_array_equal(np.float32(track["times"]), times)
        np.testing.assert_array_equal(
            np.float32(track["values"]), decode(document, blob, accessor).reshape(-1)
        )


@pytest.mark.parametrize("name", ["rail.glb", "rail.gltf"])
@pytest.mark.parametrize("body", ["object", "camera"])
def test_khronos_validator_finds_no_errors_or_warnings(
    tmp_path, khronos_validator, rail, name, body
):
    written = export_gltf(rail, tmp_path / name, duration=3.0, body=body, line=True)
    issues = run_node(khronos_validator, "validate.mjs", written)
    assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), issues["messages"]
    infos = {message["code"] for message in issues["messages"]}
    # an object's node is an empty, to parent a model to: the validator notes it, no more
    assert infos <= {"NODE_EMPTY"}
    assert ("NODE_EMPTY" in infos) == (body == "object")


# -- Blender's glTF importer, when Blender is on the PATH ------------------------------------------

BLENDER_SCRIPT = """
import json, sys
import numpy
numpy.bool = getattr(numpy, "bool", bool)  # Blender 3.4's importer still spells np.bool
import bpy
from mathutils import Vector
file, fps, frames = sys.argv[-3], int(sys.argv[-2]), json.loads(sys.argv[-1])
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = fps  # the importer places keys at time * fps
bpy.ops.import_scene.gltf(filepath=file)
rider = bpy.data.objects["rail"]
keys = [point.co[0] for point in bpy.data.actions[0].fcurves[0].keyframe_points]
poses = []
for k in frames:
    scene.frame_set(k)
    matrix = rider.matrix_world
    poses.append([list(matrix.translation), list(matrix.to_quaternion())])
meshes = [[len(m.vertices), len(m.edges), len(m.polygons)] for m in bpy.data.meshes]
print("RESULT" + json.dumps({"type": rider.type, "keys": [keys[0], keys[-1], len(keys)],
                             "poses": poses, "meshes": meshes}))
"""


@pytest.mark.parametrize("body", ["camera", "object"])
def test_blender_imports_the_rail_where_hermite_puts_it(tmp_path, rail, body):
    """Blender's own importer: locations are hermite's, rotations those of ``to_blender``."""
    blender = shutil.which("blender")
    if blender is None:
        pytest.skip("Blender is not on the PATH")
    frames = FrameTable(rail, mode="up_vector")
    written = export_gltf(
        rail, tmp_path / "rail.glb", duration=12.0, fps=30, frames=frames, body=body, line=True
    )
    (tmp_path / "check.py").write_text(BLENDER_SCRIPT)
    picked = [0, 1, 90, 181, 270, 359, 360]
    done = subprocess.run(
        [blender, "-b", "--factory-startup", "--python", str(tmp_path / "check.py"), "--",
         str(written), "30", json.dumps(picked)],
        capture_output=True, text=True, timeout=180, check=False,
    )  # fmt: skip
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULT")]
    if not lines and "No module named 'numpy'" in done.stdout + done.stderr:
        pytest.skip("Blender's Python has no numpy, which its glTF importer needs")
    assert lines, done.stdout[-2000:] + done.stderr[-2000:]
    result = json.loads(lines[0][len("RESULT") :])
    assert result["type"] == ("CAMERA" if body == "camera" else "EMPTY")
    assert result["keys"] == [0.0, 360.0, 361]  # keyframe k on frame k
    assert result["meshes"] == [[361, 360, 0]]  # the line: vertices and edges, no faces
    distances = np.linspace(0.0, rail.length, 361)[picked]
    positions, orientations = frames.transform_by_distance(distances)
    _, expected = hermite.to_blender(positions, orientations, body=body)
    located = np.array([pose[0] for pose in result["poses"]])
    turned = np.array([pose[1] for pose in result["poses"]])
    # Blender keeps float32: each coordinate within float32 rounding of hermite's
    assert np.abs(located - positions).max() <= 2.0**-24 * np.abs(positions).max()
    sign = np.sign(np.sum(turned * expected, axis=1, keepdims=True))
    assert np.abs(turned - sign * expected).max() < ROTATED


@pytest.mark.parametrize("limit", [MAX_KEYFRAMES, 1000])
def test_keyframe_limit(tmp_path, rail, limit, monkeypatch):
    """``MAX_KEYFRAMES`` keyframes are allowed, one more is not (by ``fps`` or ``keyframes``).

    The refusals are checked at the real limit; the export exactly at a limit with the limit
    lowered to 1000 (a million keyframes take 80 s with the kernels running as Python, in the
    JIT-off pass, and check nothing more).
    """
    monkeypatch.setattr(hermite.gltf, "MAX_KEYFRAMES", limit)
    steps = limit - 1
    with pytest.raises(ValueError, match="`keyframes` must be in"):
        export_gltf(rail, tmp_path / "m.glb", duration=1.0, keyframes=limit + 1)
    with pytest.raises(ValueError, match="must give at most"):
        export_gltf(rail, tmp_path / "m.glb", duration=1.0, fps=steps + 0.5)
    if limit == MAX_KEYFRAMES:
        return
    document, _ = read(export_gltf(rail, tmp_path / "m.glb", duration=1.0, fps=steps))
    assert document["accessors"][0]["count"] == limit
