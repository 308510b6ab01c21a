"""Layer 4b: orientation frames along a 3D path, by distance, as scalar-first quaternions.

At every distance the frame is right-handed and orthonormal: the unit tangent ``T`` (forward),
a normal ``N`` (the body's up) and ``B = T x N``. Modes:

``"rotation_minimizing"`` (default)
    No twist about the tangent beyond what the curve forces. Each segment is cut into pieces,
    each with a fixed helper vector ``h`` that stays away from the tangent (``|h . T| <= 0.9``
    at the piece's sample points); about the reference frame ``R = unit(h - (h . T) T)``,
    ``S = T x R`` the normal is ``N = cos(phi) R + sin(phi) S``, and the angle obeys
    ``dphi/du = (h . T) (T' . S) / |h - (h . T) T|`` (``T' = dT/du``), integrated per piece as
    a Chebyshev series (Clenshaw-Curtis, degree 16). A query sums its piece's series at its
    parameter and builds ``R`` and ``S`` about the exact unit tangent there, so ``T`` is exact
    and ``N`` perpendicular to it. At a knot the normal arriving is turned by the smallest
    rotation onto the next tangent. The first normal is world ``up`` made perpendicular to
    the first tangent.
``"frenet"``
    (Catmull-Rom splines are only C1: their curvature vector, and so the principal normal,
    jumps at knots. Frenet frames follow it; the other modes do not.)
    ``N`` is the principal normal (the direction of the curvature vector ``d2P/ds2``), with its
    sign kept continuous from node to node (so inflections do not flip the frame). Where the
    curvature is below ``curvature_threshold``, the frame is carried rotation-minimally instead.
``"up_vector"``
    Keep world ``up`` as close as possible: ``N`` is ``up`` made perpendicular to ``T`` (so the
    body's up stays in the plane of ``up`` and ``T``). Where ``T`` is within ``1e-9`` of
    parallel to ``up``, the frame is carried rotation-minimally from the nearest node; with
    ``vertical_blend``, blended smoothly into that nearer vertical (:mod:`hermite._frame_nodes`).

Accuracy: ``tolerance`` (default 1e-10 rad) bounds the angle about the tangent between the
frame's normal and the exact rotation-minimizing one (the solution of
``dN/ds = -(N . dT/ds) T``), at any distance; :attr:`FrameTable.max_error` is the build's
estimate of it.

How the rotation-minimizing build meets the tolerance, and what :attr:`FrameTable.max_error`
adds for rounding, is told in :mod:`hermite._rmf_kernels`; the node placement of the other modes
in :mod:`hermite._frame_nodes`.

Closed curves: a rotation-minimizing (or carried) frame does not in general return to itself
after a lap; the mismatch angle about the tangent (the holonomy) is spread linearly in arc
length, so the frame is continuous at the seam. ``roll`` adds a bank angle about ``T``, keyed by
distance: between two keys a monotone cubic (PCHIP, Fritsch-Carlson slopes) never leaves the
range of their two angles, is exact at the keys and C1; before the first key and after the last
the end angles hold (closed curves: periodic, the last key running on to the first a lap later).

Quaternions are scalar-first ``(w, x, y, z)``: the rotation that takes the body's
``forward_axis`` to ``T``, its ``up_axis`` to ``N`` and ``forward_axis x up_axis`` to ``B``.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Literal, TypeGuard

import numpy as np
import numpy.typing as npt

from hermite import _frame_math, _frame_query_kernels, _pictures, _rmf_kernels, _threads
from hermite._attributes import ReadOnly
from hermite._deprecation import keyword_only_options
from hermite._frame_math import first_normal, signed_angle
from hermite._frame_nodes import build_nodes
from hermite._validation import (
    OUT_OF_RANGE,
    FloatArray,
    OutOfRange,
    as_float_array,
    as_real,
    as_unit_vector,
    body_axes,
    check_choice,
    read_only,
)
from hermite.arclength import ArcLengthTable

__all__ = ["FRAME_MODES", "FrameTable"]

_MODE_CODES = {
    "rotation_minimizing": _frame_math.ROTATION_MINIMIZING,
    "frenet": _frame_math.FRENET,
    "up_vector": _frame_math.UP_VECTOR,
}

FrameMode = Literal["rotation_minimizing", "frenet", "up_vector"]
FRAME_MODES = ("rotation_minimizing", "frenet", "up_vector")
_PARALLEL = _frame_math.PARALLEL  # |T x up| below this counts as parallel
_DEFAULT_TOLERANCE = 1e-10  # radians: the default bound on the transported normal's angle error
_TOLERANCE_RANGE = (1e-12, 1e-2)
_CHUNK_QUERIES = 65536  # distances per thread at least, as the arc-length table splits them


def _contiguous_floats(d: object) -> TypeGuard[FloatArray]:
    """Whether ``d`` is a C-contiguous float64 ndarray (no subclass): the kernels read it as is."""
    return type(d) is np.ndarray and d.dtype == np.float64 and d.flags.c_contiguous


class FrameTable:
    """Orientation frames along the curve of an arc-length table.

    Parameters
    ----------
    table : ArcLengthTable
        The distance table of a 3D spline.
    mode : {"rotation_minimizing", "frenet", "up_vector"}, default "rotation_minimizing"
        How the normal is chosen (see the module notes).
    up : array_like, shape (3,), default (0, 0, 1)
        World up: the first normal of rotation-minimizing and Frenet-fallback frames is ``up``
        made perpendicular to the first tangent; ``"up_vector"`` frames follow it everywhere.
        Where ``up`` is parallel (or antiparallel) to the first tangent, to within ``1e-9``,
        the first normal is instead the world axis least aligned with that tangent (the first
        of x, y, z on a tie) made perpendicular to it: a straight climb up +Z with the default
        ``up`` starts with normal +X.
    forward_axis, up_axis : array_like, shape (3,), default (1, 0, 0) and (0, 0, 1)
        The body's forward and up axes, perpendicular (Godot: forward (0, 0, -1), up (0, 1, 0)).
    roll : tuple of array_like, optional
        ``(distances, angles)``: two 1-D arrays of equal length, at least 2 keys, bank angles
        in radians about the tangent keyed by distance (strictly increasing, within
        [0, length]). Monotone cubic between keys (no overshoot), end angles held outside
        them, periodic on closed curves (see the module notes). A constant bank ``a`` is
        ``([0, length], [a, a])``.
    tolerance : float, default 1e-10
        Bound, in radians within [1e-12, 1e-2], on the angle error of the rotation-minimizing
        frames (and of the carried parts of the other modes), reported as estimated by
        :attr:`max_error` (see the module notes): rotation-minimizing frames halve their pieces
        and cut their series to it, the other modes place their nodes by it. Nodes are never
        denser than one per 0.0015 rad of tangent turn (at least 48 per arc-length interval):
        on long paths (thousands of segments sharing one angle budget) that bound keeps the
        memory in check, and :attr:`max_error` can then exceed ``tolerance``.
    max_turn : float, optional
        If given, also the largest turn of the tangent, in radians within [1e-6, 0.5], from
        one frame node to the next (averaged over each interval of the arc-length table), in
        the modes with nodes; rotation-minimizing frames have none and are not changed by it.
    curvature_threshold : float, optional
        For ``"frenet"``: below this curvature (default 5% of the curve's mean curvature) the
        frame is carried rotation-minimally, then blended back onto the principal normal
        where the curvature returns (near an inflection the principal normal spins fast).
    out_of_range : {"clamp", "error"}, default "clamp"
        What distances outside ``[0, length]`` do on an open curve (closed curves wrap); the
        queries can override it.
    vertical_blend : float, optional
        For ``"up_vector"``, radians in [0.01, pi/2]: nearer vertical than this the frame blends
        from level into rotation-minimizing transport (the horizon tilts instead of spinning).

    Examples
    --------
    >>> import numpy as np
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> helix = [[np.cos(a), np.sin(a), 0.2 * a] for a in np.linspace(0, 6, 13)]
    >>> frames = FrameTable(ArcLengthTable(catmull_rom(helix)))
    >>> q = frames.orientation_by_distance([0.0, 1.0])
    >>> q.shape, np.allclose(np.linalg.norm(q, axis=-1), 1.0)
    ((2, 4), True)
    """

    __slots__ = (
        "_arc",
        "_blend",
        "_body",
        "_bounds",
        "_buffer",
        "_clamp",
        "_closed",
        "_curvature_threshold",
        "_helpers",
        "_holonomy",
        "_length",
        "_max_error",
        "_mode",
        "_nodes",
        "_offsets",
        "_options",
        "_roll",
        "_series",
        "_steps",
        "_table",
        "_up",
    )

    @keyword_only_options(
        "mode", "up", "forward_axis", "up_axis", "roll", "tolerance", "max_turn",
        "curvature_threshold",
    )  # fmt: skip
    def __init__(
        self,
        table: ArcLengthTable,
        *,
        mode: FrameMode = "rotation_minimizing",
        up: npt.ArrayLike = (0.0, 0.0, 1.0),
        forward_axis: npt.ArrayLike = (1.0, 0.0, 0.0),
        up_axis: npt.ArrayLike = (0.0, 0.0, 1.0),
        roll: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
        tolerance: float = _DEFAULT_TOLERANCE,
        max_turn: float | None = None,
        curvature_threshold: float | None = None,
        out_of_range: OutOfRange = "clamp",
        vertical_blend: float | None = None,
    ) -> None:
        if not isinstance(table, ArcLengthTable):
            raise TypeError(f"`table` must be an ArcLengthTable, got {type(table).__name__}")
        self._options: dict[str, Any] = {
            "mode": mode, "up": up, "forward_axis": forward_axis, "up_axis": up_axis,
            "roll": roll, "tolerance": tolerance, "max_turn": max_turn,
            "curvature_threshold": curvature_threshold, "out_of_range": out_of_range,
            "vertical_blend": vertical_blend,
        }  # fmt: skip
        if table.spline.dim != 3:
            raise ValueError(
                f"`table` must measure a 3D spline for frames, got dimension {table.spline.dim}"
            )
        self._table = table
        self._mode = check_choice(mode, "mode", FRAME_MODES)
        self._clamp = check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
        self._up = as_unit_vector(up, "up")
        forward, body_up = body_axes(forward_axis, up_axis)
        self._body = read_only(np.stack([forward, body_up, np.cross(forward, body_up)], axis=1))
        bound = as_real(tolerance, "tolerance")
        low, high = _TOLERANCE_RANGE
        if not low <= bound <= high:
            raise ValueError(f"`tolerance` must lie in [{low!r}, {high!r}] radians, got {bound!r}")
        turn = None if max_turn is None else as_real(max_turn, "max_turn")
        if turn is not None and not 1e-6 <= turn <= 0.5:
            raise ValueError(f"`max_turn` must lie in [1e-6, 0.5] radians, got {turn!r}")
        self._length = table.length
        self._closed = table.spline.closed
        if self._length <= 0.0:
            raise ValueError("`table` must measure a curve of positive length for frames")
        self._curvature_threshold = (
            None
            if curvature_threshold is None
            else as_real(curvature_threshold, "curvature_threshold")
        )
        self._roll = self._roll_spline(roll)
        blend = None if vertical_blend is None else as_real(vertical_blend, "vertical_blend")
        if blend is not None and not (self._mode == "up_vector" and 0.01 <= blend <= math.pi / 2):
            raise ValueError(
                "`vertical_blend` must lie in [0.01, pi/2] radians, with mode='up_vector', "
                f"got {blend!r} with mode={self._mode!r}"
            )
        self._blend = blend
        empty = read_only(np.empty((0, 3)))
        self._bounds, self._helpers = read_only(np.empty((0, 2))), empty
        self._series, self._offsets = read_only(np.empty(0)), read_only(np.zeros(1, np.int64))
        self._nodes = read_only(np.empty((0, _frame_math.NODE_WIDTH)))
        self._steps = read_only(np.empty((0, _frame_math.STEP_WIDTH)))
        if self._mode == "rotation_minimizing":
            self._build_pieces(bound)
        else:
            self._build_nodes(bound, turn)
        self._pack()

    def _pack(self) -> None:
        """Everything a query reads into one read-only buffer; the arrays become its views."""
        views = _frame_math.FrameViews(
            self._body, self._up, self._bounds, self._helpers, self._series,
            self._offsets.astype(np.float64), self._nodes, self._steps, np.empty(0), np.empty(0),
            _frame_math.piece_ranges(self._bounds, self._table.spline.n_segments)
            if self._mode == "rotation_minimizing"
            else np.empty(0),
        )  # fmt: skip
        header = (_MODE_CODES[self._mode], self._closed, self._length, self._holonomy,
                  self._curvature_threshold or 0.0)  # fmt: skip
        self._buffer = read_only(_frame_math.pack_frames(header, views, self._roll))
        packed = _frame_math.unpack_frames(self._buffer)
        self._body, self._up, self._bounds, self._helpers = packed[:4]
        self._series, self._nodes, self._steps = packed.series, packed.nodes, packed.steps
        self._arc = self._table._buffer  # the kernels read the arc-length table's buffer

    def _build_nodes(self, tolerance: float, max_turn: float | None) -> None:
        nodes = build_nodes(
            self._table, self._mode, self._up, self._curvature_threshold, tolerance, max_turn,
            self._blend,
        )  # fmt: skip
        table, steps = _frame_math.node_table(
            nodes.distances, nodes.positions, nodes.tangents, nodes.normals, nodes.twist,
            nodes.exact,
        )  # fmt: skip
        self._nodes, self._steps = read_only(table), read_only(steps)
        self._max_error, self._curvature_threshold = nodes.max_error, nodes.curvature_threshold
        self._holonomy = 0.0

    # -- construction --------------------------------------------------------------------------

    def _roll_spline(
        self, roll: tuple[npt.ArrayLike, npt.ArrayLike] | None
    ) -> _frame_math.RollCurve | None:
        """The roll angle by distance: monotone cubic keys, held outside them (see roll)."""
        if roll is None:
            return None
        try:
            keys, angles = roll
        except (TypeError, ValueError):
            kind = type(roll).__name__
            raise ValueError(
                f"`roll` must be a pair (distances, angles) of 1-D arrays, got {kind}"
            ) from None
        distances = as_float_array(keys, "roll[0]")  # the distances
        values = as_float_array(angles, "roll[1]")  # the angles
        if distances.ndim != 1 or values.ndim != 1:
            raise ValueError(
                "`roll` must be a pair (distances, angles) of 1-D arrays, got shapes "
                f"{distances.shape} and {values.shape} (a constant bank of angle a is two keys: "
                "([0, length], [a, a]))"
            )
        if distances.shape != values.shape or distances.size < 2:
            raise ValueError(
                "`roll` needs as many angles as distances, at least 2 keys, got "
                f"{distances.size} distances and {values.size} angles"
            )
        if np.any(np.diff(distances) <= 0.0) or distances[0] < 0.0 or distances[-1] > self._length:
            raise ValueError(f"`roll` distances must increase strictly within [0, {self._length}]")
        if not self._closed:
            return _frame_math.held_pchip(distances, values)
        lap = distances[0] + self._length  # a key a lap after the first closes the loop
        if distances[-1] >= lap:
            if distances[-1] > lap or values[-1] != values[0]:
                raise ValueError(
                    "`roll` on a closed curve: a key a lap after the first must repeat "
                    f"its angle, got {float(values[-1])!r} at {float(distances[-1])!r} "
                    f"after {float(values[0])!r} at {float(distances[0])!r}"
                )
            distances, values = distances[:-1], values[:-1]
        return _frame_math.periodic_pchip(distances, values, self._length)

    def _build_pieces(self, tolerance: float) -> None:
        """Rotation-minimizing frames: the angle from each piece's reference frame, integrated.

        See the module notes. The kernel returns the pieces and, per table, the summed error
        estimates, the piece count and the normal arriving at the end.
        """
        table = self._table
        coefficients = table.spline.coefficients
        first_tangent = table.sample_by_distance(0.0, nu=1)
        start = first_normal(first_tangent, self._up)
        bounds, helpers, series, offsets, stats = _rmf_kernels.build_rmf(
            coefficients, start, 0.9 * tolerance
        )
        self._bounds, self._helpers = read_only(bounds), read_only(helpers)
        self._series, self._offsets = read_only(series), read_only(offsets)
        pieces = int(stats[1])
        estimates = float(stats[0] + stats[7] + math.sqrt(stats[8]) + stats[9])
        self._max_error = min(estimates + _frame_math.rmf_rounding(pieces), math.pi)
        self._holonomy = 0.0
        if self._closed:
            self._holonomy = float(signed_angle(stats[4:7], start, first_tangent))

    # -- value semantics -----------------------------------------------------------------------

    def __reduce__(self) -> tuple[object, ...]:
        return (functools.partial(FrameTable, **self._options), (self._table,))

    def __repr__(self) -> str:
        return (
            f"FrameTable({self._table!r}, mode={self._mode!r}, "
            f"{self._size_text()}, holonomy={self._holonomy!r})"
        )

    def _size_text(self) -> str:
        rmf = self._mode == "rotation_minimizing"
        return f"pieces={self._bounds.shape[0]}" if rmf else f"nodes={self._nodes.shape[0]}"

    def _repr_svg_(self) -> str:
        """The picture a notebook shows: the curve, its normals (the body's up), numbers."""
        d = np.linspace(0.0, self._length, _pictures.SAMPLES + 1)
        marks = _pictures.distance_marks(self._closed)
        lines = [f"mode {self._mode}", self._size_text().replace("=", " "),
                 f"length {_pictures.number(self._length)}"]  # fmt: skip
        return _pictures.curve_picture(
            "FrameTable", lines, self._table.sample_by_distance(d), d, parameter_name="distance",
            marks=marks, arrows=self.frames_by_distance(d[marks])[1],
        )  # fmt: skip

    # -- queries -------------------------------------------------------------------------------

    holonomy: ReadOnly[float] = ReadOnly(
        "Angle (radians, about the tangent at the start) that closes the loop; 0 if open."
    )

    @property
    def max_error(self) -> float:
        """Estimated largest angle error (radians) about the tangent, at any distance.

        Of the rotation-minimizing frames (in the other modes: of their carried parts),
        against the exact rotation-minimizing frame; on closed curves against the exact frame
        with the exact holonomy spread. The summed error estimates of the pieces' angle series
        (in the other modes: of the intervals' double reflections), signs ignored, plus
        allowances for rounding (see the module notes): an estimate, not a proof. At most
        ``tolerance``, unless rounding dominates (the tightest tolerances on long curves, or
        far from the origin) or a cusp stopped the refinement.
        """
        return self._max_error

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays this frame table holds (not counting its arc-length table)."""
        return int(self._buffer.nbytes + self._offsets.nbytes)

    @property
    def node_distances(self) -> FloatArray:
        """Read-only distances of the frame nodes (Frenet and up-vector modes; empty otherwise)."""
        return self._nodes[:, _frame_math.NODE_DISTANCE]

    mode: ReadOnly[str] = ReadOnly("The frame mode.")

    table: ReadOnly[ArcLengthTable] = ReadOnly("The arc-length table these frames follow.")

    body_axes: ReadOnly[FloatArray] = ReadOnly(
        "The body's forward, up and side axes as the columns of a read-only (3, 3) array.",
        slot="_body",
    )

    def frames_by_distance(
        self, d: npt.ArrayLike, out_of_range: OutOfRange | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Tangent, normal and binormal at distances ``d``.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve (wrapped on closed curves).
        out_of_range : {"clamp", "error"}, optional
            Override the frame table's policy for distances outside an open curve.

        Returns
        -------
        tangent, normal, binormal : ndarray, shape (..., 3)
            A right-handed orthonormal frame at each distance, roll included.
        """
        out, shape = self._query(d, out_of_range, 13)  # each quaternion, then T, N, B
        tangents, normals, binormals = (out[:, k : k + 3].reshape(*shape, 3) for k in (4, 7, 10))
        return tangents, normals, binormals

    def orientation_by_distance(
        self, d: npt.ArrayLike, out_of_range: OutOfRange | None = None
    ) -> FloatArray:
        """Scalar-first unit quaternions ``(w, x, y, z)`` of the body at distances ``d``.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve.
        out_of_range : {"clamp", "error"}, optional
            As for :meth:`frames_by_distance`.

        Returns
        -------
        ndarray, shape (..., 4)
            Rotations taking ``forward_axis`` to the tangent and ``up_axis`` to the normal, in
            canonical sign (``w >= 0``); :func:`hermite.quaternion.sign_continuous` makes a
            sampled sequence sign-continuous for engines that interpolate the components.
        """
        if type(d) is float:  # one distance from game code: one kernel call, one array
            clamp = self._clamp
            if out_of_range is not None:
                clamp = check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
            out = np.empty(4)
            if _frame_query_kernels.orient_one(self._arc, self._buffer, d, clamp, out):
                return out
        quaternions, shape = self._query(d, out_of_range, 4)  # a bad scalar raises here
        return quaternions.reshape(*shape, 4)

    def _query(
        self, d: npt.ArrayLike, out_of_range: OutOfRange | None, width: int
    ) -> tuple[FloatArray, tuple[int, ...]]:
        """Rows (m, width) by the query kernel, and the shape of ``d``.

        Each row is a quaternion (width 4), or a quaternion and the rows T, N, B (width 13). The
        kernel, per distance: its parameter and the exact tangent there; from the piece (or the
        node) before it, the mode's normal (see the module notes); then the roll and the
        holonomy's share, and the body's quaternion.
        """
        clamp = self._clamp
        if out_of_range is not None:
            clamp = check_choice(out_of_range, "out_of_range", OUT_OF_RANGE) == "clamp"
        distances: FloatArray = d if _contiguous_floats(d) else as_float_array(d, "d")
        flat = distances.reshape(-1)  # read, never written
        out = np.empty((flat.size, width))
        arc, buffer = self._arc, self._buffer
        bad = _threads.in_parallel(
            lambda d, o: _frame_query_kernels.orient(arc, buffer, d, clamp, o),
            flat, out, _CHUNK_QUERIES,
        )  # fmt: skip
        if bad >= 0:  # not finite (as_float_array says so first, as it did), or outside
            as_float_array(distances, "d")
            self._raise_outside(flat)
        return out, distances.shape

    def transform_by_distance(
        self, d: npt.ArrayLike, out_of_range: OutOfRange | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Position ``(..., 3)`` and scalar-first orientation ``(..., 4)`` at distances ``d``.

        The car's transform per frame, in one call; ``out_of_range`` as for
        :meth:`frames_by_distance`.
        """
        distances = as_float_array(d, "d")
        orientation = self.orientation_by_distance(distances, out_of_range)
        return self._table.sample_by_distance(distances, out_of_range="clamp"), orientation

    def _raise_outside(self, flat: FloatArray) -> None:
        """Refuse distances outside an open curve (``out_of_range="error"``), naming the first."""
        outside = np.flatnonzero((flat < 0.0) | (flat > self._length))
        if outside.size:
            raise ValueError(
                f"`d` must lie in [0, {self._length!r}] on this open curve with "
                f"out_of_range='error', got {float(flat[outside[0]])!r} at index {int(outside[0])}"
            )
