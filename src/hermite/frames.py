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
    parallel to ``up``, the frame is carried rotation-minimally from the nearest node.

Accuracy: ``tolerance`` (default 1e-10 rad) bounds the angle about the tangent between the
frame's normal and the exact rotation-minimizing one (the solution of
``dN/ds = -(N . dT/ds) T``), at any distance; :attr:`FrameTable.max_error` is the build's
estimate of it.

Rotation-minimizing frames (the build works to ``0.9 tolerance``, leaving the rest for the
rounding below): a piece is halved until the tail of the degree-16 interpolant of
its rate, ``2 half (|a15| + |a16|)``, is within its share of a quarter of the tolerance (shared
out over the segments by parameter), or the tail is at the rounding floor of the rate, or the
piece is 30 halvings deep (a cusp); these errors carry along the curve and are summed. Each
piece's series is then cut after the fewest terms whose dropped magnitudes, doubled, stay
within half the tolerance (and whose derivative, a twist rate, within 8 tolerance per unit
parameter), corrected to keep its end values, so its error stays inside the piece: the largest
is added. Rounding: an ulp of a coordinate tilts the cubic's derivatives, so the tangent, by
about ``eps |P| / |P'|``; ``max_error`` adds that times the tangent's turn over each piece (the
angle's rate; summed over a segment's pieces, and in quadrature over the segments, whose
coefficients are rounded independently), plus the largest of them (the frame's tilt at a
query), plus
``16 eps (1 + sqrt(pieces))`` for the arithmetic. Since signs are ignored it bounds the
accumulated error at every distance, also after a closed curve's holonomy is spread. It
exceeds ``tolerance`` only where rounding dominates (curves far from the origin for their size)
or at a cusp. ``max_turn`` does not apply: there are no nodes.

Closed curves: a rotation-minimizing (or carried) frame does not in general return to itself
after a lap; the mismatch angle about the tangent (the holonomy) is spread linearly in arc
length, so the frame is continuous at the seam. ``roll`` adds a bank angle about ``T``, keyed by
distance and interpolated by a cubic spline (periodic on closed curves).

Quaternions are scalar-first ``(w, x, y, z)``: the rotation that takes the body's
``forward_axis`` to ``T``, its ``up_axis`` to ``N`` and ``forward_axis x up_axis`` to ``B``.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from hermite import _frame_math, _frames_kernels, _rmf_kernels
from hermite._deprecation import keyword_only_options
from hermite._frame_math import first_normal, signed_angle
from hermite._frame_nodes import build_nodes
from hermite._validation import (
    FloatArray,
    as_float_array,
    as_real,
    check_choice,
    read_only,
    unit_rows,
)
from hermite.arclength import ArcLengthTable

__all__ = [
    "FRAME_MODES",
    "FrameTable",
    "frame_table",
    "orientation_by_distance",
    "transform_by_distance",
]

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


def _unit(vector: npt.ArrayLike, name: str) -> FloatArray:
    array = as_float_array(vector, name)
    if array.shape != (3,):
        raise ValueError(f"`{name}` must be a 3-vector, got shape {array.shape}")
    if not np.any(array):
        raise ValueError(f"`{name}` must be nonzero, got {array.tolist()}")
    return unit_rows(array, name)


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
        ``(distances, angles)``: bank angles in radians about the tangent, keyed by distance
        (strictly increasing, within [0, length]) and interpolated by a cubic spline.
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
        "_body",
        "_bounds",
        "_closed",
        "_curvature_threshold",
        "_exact",
        "_helpers",
        "_holonomy",
        "_length",
        "_max_error",
        "_mode",
        "_node_distances",
        "_node_normals",
        "_node_positions",
        "_node_tangents",
        "_offsets",
        "_options",
        "_roll",
        "_series",
        "_table",
        "_twist",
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
    ) -> None:
        if not isinstance(table, ArcLengthTable):
            raise TypeError(f"`table` must be an ArcLengthTable, got {type(table).__name__}")
        self._options: dict[str, Any] = {
            "mode": mode, "up": up, "forward_axis": forward_axis, "up_axis": up_axis,
            "roll": roll, "tolerance": tolerance, "max_turn": max_turn,
            "curvature_threshold": curvature_threshold,
        }  # fmt: skip
        if table.spline.dim != 3:
            raise ValueError(
                f"`table` must measure a 3D spline for frames, got dimension {table.spline.dim}"
            )
        self._table = table
        self._mode = check_choice(mode, "mode", FRAME_MODES)
        self._up = _unit(up, "up")
        forward, body_up = _unit(forward_axis, "forward_axis"), _unit(up_axis, "up_axis")
        if abs(float(np.dot(forward, body_up))) > 1e-9:
            raise ValueError(
                "`forward_axis` and `up_axis` must be perpendicular, got "
                f"{forward.tolist()} and {body_up.tolist()}"
            )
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
        empty = read_only(np.empty((0, 3)))
        self._bounds, self._helpers = read_only(np.empty((0, 2))), empty
        self._series, self._offsets = read_only(np.empty(0)), read_only(np.zeros(1, np.int64))
        self._node_distances = read_only(np.empty(0))
        self._node_positions = self._node_tangents = self._node_normals = empty
        self._twist, self._exact = read_only(np.empty(0)), read_only(np.empty(0, dtype=bool))
        if self._mode == "rotation_minimizing":
            self._build_pieces(bound)
        else:
            self._build_nodes(bound, turn)

    def _build_nodes(self, tolerance: float, max_turn: float | None) -> None:
        nodes = build_nodes(
            self._table, self._mode, self._up, self._curvature_threshold, tolerance, max_turn
        )
        self._node_distances = read_only(nodes.distances)
        self._node_positions = read_only(nodes.positions)
        self._node_tangents = read_only(nodes.tangents)
        self._node_normals = read_only(nodes.normals)
        self._twist, self._exact = read_only(nodes.twist), read_only(nodes.exact)
        self._max_error, self._curvature_threshold = nodes.max_error, nodes.curvature_threshold
        self._holonomy = 0.0

    # -- construction --------------------------------------------------------------------------

    def _roll_spline(
        self, roll: tuple[npt.ArrayLike, npt.ArrayLike] | None
    ) -> Callable[[FloatArray], FloatArray] | float | None:
        if roll is None:
            return None
        from scipy.interpolate import CubicSpline

        try:
            keys, angles = roll
        except (TypeError, ValueError):
            raise ValueError("`roll` must be a pair (distances, angles)") from None
        distances = as_float_array(keys, "roll[0]").reshape(-1)  # the distances
        values = as_float_array(angles, "roll[1]").reshape(-1)  # the angles
        if distances.shape != values.shape or distances.size == 0:
            raise ValueError(
                "`roll` needs as many angles as distances (at least one), got "
                f"{distances.size} distances and {values.size} angles"
            )
        if np.any(np.diff(distances) <= 0.0) or distances[0] < 0.0 or distances[-1] > self._length:
            raise ValueError(f"`roll` distances must increase strictly within [0, {self._length}]")
        if distances.size == 1:
            return float(values[0])
        if self._closed:  # a key a lap after the first closes the loop smoothly
            lap = distances[0] + self._length
            if distances[-1] >= lap:
                if distances[-1] > lap or values[-1] != values[0]:
                    raise ValueError(
                        "`roll` on a closed curve: a key a lap after the first must repeat "
                        f"its angle, got {float(values[-1])!r} at {float(distances[-1])!r} "
                        f"after {float(values[0])!r} at {float(distances[0])!r}"
                    )
            else:
                distances = np.append(distances, lap)
                values = np.append(values, values[0])
            spline = CubicSpline(distances, values, bc_type="periodic")
        else:
            spline = CubicSpline(distances, values, bc_type="natural")
        return lambda x: np.asarray(spline(x), dtype=np.float64)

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
        self._max_error = min(estimates + _rmf_rounding(pieces), math.pi)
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
        if self._mode == "rotation_minimizing":
            return f"pieces={self._bounds.shape[0]}"
        return f"nodes={self._node_distances.size}"

    # -- queries -------------------------------------------------------------------------------

    @property
    def holonomy(self) -> float:
        """Angle (radians, about the tangent at the start) that closes the loop; 0 if open."""
        return self._holonomy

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
        arrays = (
            self._bounds, self._helpers, self._series, self._offsets, self._node_distances,
            self._node_positions, self._node_tangents, self._node_normals, self._twist,
            self._exact, self._body, self._up,
        )  # fmt: skip
        return sum(int(a.nbytes) for a in arrays)

    @property
    def mode(self) -> str:
        """The frame mode."""
        return self._mode

    @property
    def table(self) -> ArcLengthTable:
        """The arc-length table these frames follow."""
        return self._table

    @property
    def body_axes(self) -> FloatArray:
        """The body's forward, up and side axes as the columns of a read-only (3, 3) array."""
        return self._body

    def frames_by_distance(self, d: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Tangent, normal and binormal at distances ``d``.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve (wrapped on closed curves, clamped on open ones).

        Returns
        -------
        tangent, normal, binormal : ndarray, shape (..., 3)
            A right-handed orthonormal frame at each distance, roll included.
        """
        frames, _, shape = self._query(d)
        tangents, normals, binormals = (frames[:, k].reshape(*shape, 3) for k in range(3))
        return tangents, normals, binormals

    def orientation_by_distance(self, d: npt.ArrayLike) -> FloatArray:
        """Scalar-first unit quaternions ``(w, x, y, z)`` of the body at distances ``d``.

        Parameters
        ----------
        d : array_like, shape (...)
            Distances along the curve.

        Returns
        -------
        ndarray, shape (..., 4)
            Rotations taking ``forward_axis`` to the tangent and ``up_axis`` to the normal, in
            canonical sign (``w >= 0``).
        """
        _, quaternions, shape = self._query(d)
        return quaternions.reshape(*shape, 4)

    def _query(self, d: npt.ArrayLike) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
        """Frames (m, 3, 3), quaternions (m, 4) and the shape of ``d``, by the query kernel.

        From the node before each distance: one double-reflection step to the exact tangent
        there, that step's twist in proportion (zero for rotation-minimizing frames), the
        mode's own normal where its rule holds, then the roll and the holonomy's share.
        """
        table = self._table
        if type(d) is float and math.isfinite(d):  # one distance from game code: scalar paths
            x = (
                min(d % self._length, self._length)
                if self._closed
                else min(max(d, 0.0), self._length)
            )
            shape: tuple[int, ...] = ()
            flat = np.array([x])
            positions = table.sample_by_distance(x).reshape(1, 3)
            tangents = table.sample_by_distance(x, nu=1).reshape(1, 3)
            curvatures = (
                table.sample_by_distance(x, nu=2).reshape(1, 3)
                if self._mode == "frenet"
                else tangents
            )
        else:
            distances = as_float_array(d, "d")
            shape, flat = distances.shape, distances.reshape(-1)
            if self._closed:
                flat = np.minimum(flat % self._length, self._length)
            else:
                flat = np.clip(flat, 0.0, self._length)
            positions = table.sample_by_distance(flat)
            tangents = table.sample_by_distance(flat, nu=1)
            curvatures = (
                table.sample_by_distance(flat, nu=2) if self._mode == "frenet" else tangents
            )
        angles = np.zeros(flat.shape)
        if self._mode == "rotation_minimizing":
            params = table.param_at(flat)
        if self._closed:
            angles += self._holonomy * flat / self._length
        if self._roll is not None:
            angles += self._roll(flat) if callable(self._roll) else self._roll
        frames = np.empty((flat.size, 3, 3))
        quaternions = np.empty((flat.size, 4))
        if self._mode == "rotation_minimizing":
            _rmf_kernels.query_rmf(
                self._bounds, self._helpers, self._series, self._offsets, params, tangents, angles,
                self._body, frames, quaternions,
            )  # fmt: skip
            return frames, quaternions, shape
        _frames_kernels.query_frames(
            self._node_distances, self._node_positions, self._node_tangents,
            self._node_normals, self._twist, self._exact, _MODE_CODES[self._mode], self._up,
            self._curvature_threshold or 0.0, flat, positions, tangents, curvatures, angles,
            self._body, frames, quaternions,
        )  # fmt: skip
        return frames, quaternions, shape

    def transform_by_distance(self, d: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Position ``(..., 3)`` and scalar-first orientation ``(..., 4)`` at distances ``d``.

        The car's transform per frame, in one call.
        """
        distances = as_float_array(d, "d")
        return self._table.sample_by_distance(distances), self.orientation_by_distance(distances)


def _rmf_rounding(pieces: int) -> float:
    """Allowance for the rounding of the rotation-minimizing angle over ``pieces`` pieces."""
    return 16.0 * _frame_math.EPS * (1.0 + math.sqrt(pieces))


def frame_table(table: ArcLengthTable, **options: Any) -> FrameTable:
    """The :class:`FrameTable` of ``table`` with ``options``, built once and kept with the table.

    Options as for :class:`FrameTable`; defaults are filled in, so ``frame_table(table)`` and
    ``frame_table(table, up=(0, 0, 1))`` share one frame table. Options with array values
    (``roll``) are not cached. The table keeps at most :data:`hermite._cache.MAX_DERIVED` (8)
    frame tables, the least recently used dropped first, and threads asking at once share one
    build. A kept frame table's ``table`` is an equal twin of ``table``
    (``frame_table(table).table == table``) that shares its buffer, so nothing forms a
    reference cycle.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]))
    >>> frame_table(table) is frame_table(table, mode="rotation_minimizing")
    True
    """
    if not isinstance(table, ArcLengthTable):
        raise TypeError(f"`table` must be an ArcLengthTable, got {type(table).__name__}")
    try:  # defaults filled in, so frame_table(t) and frame_table(t, up=(0, 0, 1)) share one
        bound = _frame_table_signature().bind(table, **options)
        bound.apply_defaults()
        key: tuple[object, ...] | None = (
            "FrameTable",
            *sorted((k, _hashable(v)) for k, v in bound.arguments.items() if k != "table"),
        )
        hash(key)
    except TypeError:  # an unknown option (FrameTable names it) or an unhashable value
        key = None
    if key is None:
        return FrameTable(table, **options)
    return table.derived(key, lambda twin: FrameTable(twin, **options))


def orientation_by_distance(table: ArcLengthTable, d: npt.ArrayLike, **options: Any) -> FloatArray:
    """Scalar-first quaternions ``(..., 4)`` of the path's frames at distances ``d``.

    One call for game code: ``frame_table(table, **options).orientation_by_distance(d)``.

    Parameters
    ----------
    table : ArcLengthTable
        The path, a 3D curve.
    d : array_like, shape (...)
        Distances along the curve.
    **options
        As for :class:`FrameTable` (``mode``, default ``"rotation_minimizing"``; ``up``,
        ``forward_axis``, ``up_axis``, ``roll``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions ``(w, x, y, z)`` taking the body's axes onto the frames.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> line = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [0.0, 5.0, 0.0]]))
    >>> orientation_by_distance(line, 2.0).round(12)  # +X forward turned onto +Y
    array([0.70710678, 0.        , 0.        , 0.70710678])
    """
    return frame_table(table, **options).orientation_by_distance(d)


def transform_by_distance(
    table: ArcLengthTable, d: npt.ArrayLike, **options: Any
) -> tuple[FloatArray, FloatArray]:
    """Positions ``(..., 3)`` and scalar-first quaternions ``(..., 4)`` at distances ``d``.

    The per-frame transform of an object moving along the path; ``options`` as for
    :func:`orientation_by_distance`.
    """
    return frame_table(table, **options).transform_by_distance(d)


@functools.cache
def _frame_table_signature() -> inspect.Signature:
    return inspect.signature(FrameTable)


def _hashable(value: object) -> object:
    """Tuples for small array-likes (axes, up vectors), so frame options can key a cache."""
    if isinstance(value, list | tuple | np.ndarray):
        try:
            array = np.asarray(value)
        except (TypeError, ValueError):  # ragged: left unhashable, so not cached
            return [value]
        if array.dtype.kind in "biuf" and array.ndim == 1:
            return tuple(float(x) for x in array)
    return value
