"""The explainer's JSON API: what the page asks for, computed by hermite.

Each route of :mod:`hermite.explainer` under ``/api/`` is one function here, from parsed JSON
(dicts, lists and numbers) to a JSON-ready dict. The page only draws these answers: every
curve, sample, error, speed and car pose comes from the library. Nothing here touches the
network; the server checks hosts, sizes and routes, and this module checks the content.

A curve travels as ``{"points", "tangents_in", "tangents_out", "closed"}``: ``n`` points in 2D,
the derivative arriving at each point and the one leaving it (equal unless the user broke the
handles apart). Segment ``i`` runs from point ``i`` to point ``i + 1`` with
``tangents_out[i]`` and ``tangents_in[i + 1]``.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Hashable
from threading import Lock
from typing import Any, TypeVar, cast

import numpy as np

from hermite._validation import FloatArray
from hermite.arclength import ArcLengthTable
from hermite.basis import hermite_basis
from hermite.car import CAR_FACES, CarRide, car_vertices
from hermite.closest import closest_parameter
from hermite.frames import FrameMode
from hermite.spline import HermiteSpline

__all__ = [
    "CAR_MODES",
    "MAX_POINTS",
    "MAX_SAMPLES",
    "RACE_STEPS",
    "SWEEP",
    "ApiError",
    "Curve",
    "approximation",
    "arclength",
    "basis",
    "car",
    "curve",
    "insert",
    "parse_curve",
    "scrub",
    "start",
]

MAX_POINTS = 64  # a drag stays well under 15 ms up to here (the target is 50 points)
MIN_SAMPLES, MAX_SAMPLES = 1, 128  # the samples-per-segment slider
START_SAMPLES = 8
# samples per segment of the log-log plot: roughly even steps of log k
SWEEP = (1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128)
# Points drawn along the hero curve in all, 8 to 64 per segment, and velocity arrows in all, 1
# to 4 per segment: formatting floats as JSON is most of a drag step's time on the server
# (about 0.7 us each), so their number is capped.
CURVE_POINTS = 400
ARROWS = 64
PLOT_POINTS = 1600  # in all, 8 to 64 per segment, for speed and s(u) against u
BASIS_SAMPLES = 101
RACE_STEPS = 240  # frames per lap of the race: 4 s at 60 frames a second
CAR_STEPS = 240
CAR_SCALE = 2.0  # the car drawn twice life size, to be seen on a 147 m track
CAR_MODES = ("rotation_minimizing", "up_vector")
# coordinates beyond this are surely not a drawing; it keeps every length far from overflow
MAX_COORDINATE = 1e6
REFERENCE_TOLERANCE = 1e-12  # the certified table every error is measured against
ERROR_SAMPLES = 400  # distances per segment at which a chord table's distance error is measured

# The opening curve: a hook and a long straight run, so that uniform t visibly changes speed.
START_POINTS = ((0.0, 0.0), (1.5, 2.5), (3.5, 2.8), (4.0, 0.8), (8.0, 1.5))


class ApiError(ValueError):
    """A request the API cannot answer: ``status`` (4xx) and a message naming the problem."""

    def __init__(self, message: str, status: int = 400) -> None:
        super().__init__(message)
        self.status = status


class Curve:
    """A parsed curve: the arrays the page sent and the spline they make.

    Parameters
    ----------
    points, tangents_in, tangents_out : ndarray, shape (n, 2)
        Points, arriving and leaving tangents.
    closed : bool
        Whether a segment joins the last point to the first.
    """

    def __init__(
        self, points: FloatArray, tangents_in: FloatArray, tangents_out: FloatArray, closed: bool
    ) -> None:
        self.points = points
        self.tangents_in = tangents_in
        self.tangents_out = tangents_out
        self.closed = closed
        n = len(points)
        n_segments = n if closed else n - 1
        ends = (np.arange(n_segments) + 1) % n
        segment_tangents = np.stack([tangents_out[:n_segments], tangents_in[ends]], axis=1)
        self.spline = HermiteSpline(points, segment_tangents, closed=closed)
        self.key: Hashable = (
            points.tobytes(),
            tangents_in.tobytes(),
            tangents_out.tobytes(),
            closed,
        )

    def to_json(self) -> dict[str, Any]:
        """The curve as the page sends it."""
        return {
            "points": self.points.tolist(),
            "tangents_in": self.tangents_in.tolist(),
            "tangents_out": self.tangents_out.tolist(),
            "closed": self.closed,
        }


def _field(body: Any, name: str) -> Any:
    if not isinstance(body, dict):
        raise ApiError(f"the request body must be a JSON object, got {_kind(body)}")
    if name not in body:
        raise ApiError(f"`{name}` is missing from the request")
    return body[name]


def _kind(value: Any) -> str:
    return {dict: "an object", list: "an array", str: "a string", bool: "a boolean"}.get(
        type(value), "null" if value is None else "a number"
    )


def _number(value: Any, name: str) -> float:
    # bool is an int in Python, but true is not a number in JSON
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ApiError(f"`{name}` must be a number, got {_kind(value)}")
    number = float(value)
    if not math.isfinite(number):
        raise ApiError(f"`{name}` must be finite, got {value!r}")
    return number


def _integer(value: Any, name: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ApiError(f"`{name}` must be an integer, got {_kind(value)} {value!r}")
    if not low <= value <= high:
        raise ApiError(f"`{name}` must lie in [{low}, {high}], got {value}")
    return value


def _pairs(value: Any, name: str, n: int | None) -> FloatArray:
    """A list of ``[x, y]`` pairs of finite numbers, ``n`` of them if given."""
    if not isinstance(value, list):
        raise ApiError(f"`{name}` must be an array of [x, y] pairs, got {_kind(value)}")
    if n is None and not 2 <= len(value) <= MAX_POINTS:
        raise ApiError(f"`{name}` must hold 2 to {MAX_POINTS} points, got {len(value)}")
    if n is not None and len(value) != n:
        raise ApiError(f"`{name}` must hold one pair per point ({n}), got {len(value)}")
    for k, pair in enumerate(value):
        if not (isinstance(pair, list) and len(pair) == 2):
            raise ApiError(f"`{name}[{k}]` must be an [x, y] pair, got {pair!r:.40}")
        for number in pair:
            _number(number, f"{name}[{k}]")
    array = np.array(value, dtype=float).reshape(len(value), 2)
    if np.abs(array).max() > MAX_COORDINATE:
        raise ApiError(f"`{name}` has a coordinate beyond +-{MAX_COORDINATE:g}")
    array.flags.writeable = False
    return array


def parse_curve(body: Any) -> Curve:
    """The curve of a request body ``{"curve": {...}}``, checked.

    Raises
    ------
    ApiError
        Naming the field and what is wrong with it: a missing field, a wrong shape, a
        non-number, NaN or infinity, too many or too few points, or a curve hermite refuses.
    """
    data = _field(body, "curve")
    points = _pairs(_field(data, "points"), "curve.points", None)
    n = len(points)
    tangents_in = _pairs(_field(data, "tangents_in"), "curve.tangents_in", n)
    tangents_out = _pairs(_field(data, "tangents_out"), "curve.tangents_out", n)
    closed = _field(data, "closed")
    if not isinstance(closed, bool):
        raise ApiError(f"`curve.closed` must be true or false, got {_kind(closed)}")
    if closed and n < 3:
        raise ApiError(f"a closed `curve` needs at least 3 points, got {n}")
    try:
        return Curve(points, tangents_in, tangents_out, closed)
    except ValueError as error:
        raise ApiError(f"`curve`: {error}") from error


T = TypeVar("T")


class _Memo:
    """The last few values per key, shared by the server's threads.

    The page asks for the arc length and for the approximation of the same curve right after
    each other; both need its certified table, which is built once.
    """

    def __init__(self, size: int) -> None:
        self._size = size
        self._values: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = Lock()

    def get(self, key: Hashable, build: Callable[[], T]) -> T:
        with self._lock:
            if key in self._values:
                self._values.move_to_end(key)
                return cast(T, self._values[key])
        value = build()  # outside the lock: another thread may build the same value
        with self._lock:
            self._values[key] = value
            while len(self._values) > self._size:
                self._values.popitem(last=False)
        return value


_tables = _Memo(8)
_rides = _Memo(len(CAR_MODES))


def _reference(shape: Curve) -> ArcLengthTable:
    return _tables.get(
        shape.key, lambda: ArcLengthTable(shape.spline, tolerance=REFERENCE_TOLERANCE)
    )


def _grid(n_segments: int, per_segment: int) -> FloatArray:
    return np.linspace(0.0, n_segments, n_segments * per_segment + 1)


def start() -> dict[str, Any]:
    """``GET /api/start``: the opening curve, the limits and the animation lengths."""
    points = np.array(START_POINTS)
    # uniform Catmull-Rom tangents, one-sided at the ends, linked
    tangents = np.empty_like(points)
    tangents[1:-1] = (points[2:] - points[:-2]) / 2
    tangents[0] = points[1] - points[0]
    tangents[-1] = points[-1] - points[-2]
    opening = Curve(points, tangents, tangents, closed=False)
    return {
        "curve": opening.to_json(),
        "limits": {
            "max_points": MAX_POINTS,
            "min_points": 2,
            "min_samples": MIN_SAMPLES,
            "max_samples": MAX_SAMPLES,
        },
        "samples": START_SAMPLES,
        "race_steps": RACE_STEPS,
        "car_modes": list(CAR_MODES),
    }


def curve(body: Any) -> dict[str, Any]:
    """``POST /api/curve``: the hero curve drawn, its velocity arrows and its bounds."""
    shape = parse_curve(body)
    spline = shape.spline
    n_segments = spline.n_segments
    u = _grid(n_segments, min(64, max(8, CURVE_POINTS // n_segments)))
    drawn = spline(u)
    per_segment = min(4, max(1, ARROWS // n_segments))
    arrows = (np.arange(n_segments * per_segment) + 0.5) / per_segment
    handles = np.concatenate(
        [shape.points - shape.tangents_in / 3, shape.points + shape.tangents_out / 3]
    )
    every = np.concatenate([drawn, shape.points, handles])
    low, high = every.min(axis=0), every.max(axis=0)
    return {
        "n_segments": n_segments,
        "u": u.tolist(),
        "points": drawn.tolist(),
        "velocity": {
            "u": arrows.tolist(),
            "at": spline(arrows).tolist(),
            "vector": spline(arrows, nu=1).tolist(),
        },
        "bounds": [*low.tolist(), *high.tolist()],
    }


def scrub(body: Any) -> dict[str, Any]:
    """``POST /api/scrub``: P(u), P'(u), the segment, its local t and the basis there."""
    shape = parse_curve(body)
    n_segments = shape.spline.n_segments
    u = _number(_field(body, "u"), "u")
    if not 0.0 <= u <= n_segments:
        raise ApiError(f"`u` must lie in [0, {n_segments}] for this curve, got {u!r}")
    segment = min(int(u), n_segments - 1)
    local_t = u - segment
    velocity = shape.spline(u, nu=1)
    return {
        "u": u,
        "segment": segment,
        "local_t": local_t,
        "point": shape.spline(u).tolist(),
        "velocity": velocity.tolist(),
        "speed": float(np.hypot(*velocity)),
        "basis": hermite_basis(local_t).tolist(),
        "basis_derivative": hermite_basis(local_t, nu=1).tolist(),
    }


def basis() -> dict[str, Any]:
    """``GET /api/basis``: h1..h4 and their derivatives on a grid of ``t`` in [0, 1]."""
    t = np.linspace(0.0, 1.0, BASIS_SAMPLES)
    return {
        "t": t.tolist(),
        "h": hermite_basis(t).T.tolist(),
        "dh": hermite_basis(t, nu=1).T.tolist(),
    }


def arclength(body: Any) -> dict[str, Any]:
    """``POST /api/arclength``: speed and s(u) against u, and the race of t against distance.

    The race lasts :data:`RACE_STEPS` frames. The naive marker takes equal steps of ``u``, the
    other equal steps of distance (``param_at`` of the certified table, so each step is
    ``length / RACE_STEPS`` to about ``1e-12`` of the length); ``speed`` is the distance along
    the curve per frame at each entry.
    """
    shape = parse_curve(body)
    spline = shape.spline
    table = _reference(shape)
    n_segments = spline.n_segments
    u = _grid(n_segments, min(64, max(8, PLOT_POINTS // n_segments)))
    naive_u = np.linspace(0.0, n_segments, RACE_STEPS + 1)
    arc_u = table.param_at(np.linspace(0.0, table.length, RACE_STEPS + 1))
    naive_speed = np.linalg.norm(spline(naive_u, nu=1), axis=-1) * (n_segments / RACE_STEPS)
    return {
        "length": table.length,
        "u": u.tolist(),
        "speed": np.linalg.norm(spline(u, nu=1), axis=-1).tolist(),
        "distance": table.distance_at(u).tolist(),
        "race": {
            "steps": RACE_STEPS,
            "naive": {
                "u": naive_u.tolist(),
                "points": spline(naive_u).tolist(),
                "speed": naive_speed.tolist(),
            },
            "arclength": {
                "u": arc_u.tolist(),
                "points": spline(arc_u).tolist(),
                "speed": np.full(RACE_STEPS + 1, table.length / RACE_STEPS).tolist(),
            },
        },
    }


def _chord_errors(table: ArcLengthTable, samples: int) -> tuple[ArcLengthTable, float, float]:
    """The chord table of ``samples`` per segment, its length error and its distance error.

    The distance error is the largest ``|s(chord.param_at(d)) - d|`` over
    :data:`ERROR_SAMPLES` distances per segment, ``s`` from the certified ``table``.
    """
    chord = ArcLengthTable(table.spline, samples_per_segment=samples)
    d = np.linspace(0.0, chord.length, ERROR_SAMPLES * table.spline.n_segments + 1)
    distance_error = float(np.max(np.abs(table.distance_at(chord.param_at(d)) - d)))
    return chord, abs(chord.length - table.length), distance_error


def approximation(body: Any) -> dict[str, Any]:
    """``POST /api/approximation``: a chord table's samples and errors, and the sweep of k."""
    shape = parse_curve(body)
    samples = _integer(_field(body, "samples"), "samples", MIN_SAMPLES, MAX_SAMPLES)
    table = _reference(shape)
    chord, length_error, distance_error = _chord_errors(table, samples)
    sweep = _tables.get(("sweep", shape.key), lambda: [_chord_errors(table, k)[1:] for k in SWEEP])
    return {
        "samples": samples,
        "chord_points": shape.spline(_grid(shape.spline.n_segments, samples)).tolist(),
        "length": table.length,
        "chord_length": chord.length,
        "length_error": length_error,
        "distance_error": distance_error,
        "sweep": {
            "samples": list(SWEEP),
            "length_error": [errors[0] for errors in sweep],
            "distance_error": [errors[1] for errors in sweep],
        },
    }


def insert(body: Any) -> dict[str, Any]:
    """``POST /api/insert``: the curve with a point added at ``at``, where it belongs.

    The point goes between the two points whose segment passes nearest to it; past an end of an
    open curve (nearest at the end, and beyond it along the end tangent) it extends the curve.
    Within ``radius`` of an existing point nothing is added: that would make a zero-length
    segment. A new inner point gets linked Catmull-Rom tangents, half the chord between its
    neighbours; a new end point the chord to its neighbour.
    """
    shape = parse_curve(body)
    at = _pairs([_field(body, "at")], "at", 1)[0]
    radius = _number(_field(body, "radius"), "radius")
    if radius < 0.0:
        raise ApiError(f"`radius` must not be negative, got {radius!r}")
    points, n = shape.points, len(shape.points)
    if n >= MAX_POINTS:
        raise ApiError(f"the curve already has the most points allowed ({MAX_POINTS})")
    if np.min(np.hypot(*(points - at).T)) <= radius:
        return {"curve": shape.to_json(), "index": None, "reason": "a point is already there"}
    n_segments = shape.spline.n_segments
    u = float(closest_parameter(shape.spline, at))
    start_ahead = float(np.dot(at - points[0], shape.tangents_out[0]))
    end_ahead = float(np.dot(at - points[-1], shape.tangents_in[-1]))
    if not shape.closed and u <= 0.0 and start_ahead < 0.0:
        index, tangent, reason = 0, points[0] - at, "before the start"
    elif not shape.closed and u >= n_segments and end_ahead > 0.0:
        index, tangent, reason = n, at - points[-1], "past the end"
    else:
        segment = min(int(u), n_segments - 1)
        index = segment + 1
        tangent = (points[index % n] - points[segment]) / 2
        reason = f"between points {segment} and {index % n}"

    def grow(values: FloatArray) -> FloatArray:
        return np.insert(values, index, tangent, axis=0)

    grown = Curve(
        np.insert(points, index, at, axis=0),
        grow(shape.tangents_in),
        grow(shape.tangents_out),
        shape.closed,
    )
    return {"curve": grown.to_json(), "index": index, "reason": reason}


def _ride(mode: str) -> dict[str, Any]:
    ride = CarRide(mode=cast(FrameMode, mode))  # car() checked the name
    table = ride.table
    distances = np.arange(CAR_STEPS) * (table.length / CAR_STEPS)
    positions, orientations = ride.frames.transform_by_distance(distances)
    vertices = car_vertices(positions, orientations, scale=CAR_SCALE)
    track = table.sample_by_distance(np.linspace(0.0, table.length, 401))
    return {
        "mode": mode,
        "length": table.length,
        "track": track.tolist(),
        "faces": [list(face) for face in CAR_FACES],
        "steps": CAR_STEPS,
        "frames": vertices.tolist(),
    }


def car(mode: str) -> dict[str, Any]:
    """``GET /api/car?mode=...``: the shipped 3D track and the car's vertices along a lap."""
    if mode not in CAR_MODES:
        raise ApiError(f"`mode` must be one of {', '.join(CAR_MODES)}, got {mode!r:.40}")
    return _rides.get(mode, lambda: _ride(mode))
