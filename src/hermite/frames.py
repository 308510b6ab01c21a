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

Frenet and up-vector frames, where their rule fails, carry the normal from node to node by the
double reflection method (Wang, Juttler, Zheng and Liu 2008, fourth order), at nodes evenly
spaced in distance within each interval of the arc-length table; a query takes one more step
from the node before it. The nodes are as many as the error estimate asks for. Pilot nodes
(the tangent turning by at most 0.02 rad from one to the next, at least four per interval)
carry one normal through every pilot node and one through every other; per coarse step the
angle between the two grows by fifteen times the two fine steps' error (the local error is ~
c h**5). With ``n`` steps instead of the pilot's ``m``, an interval whose fine steps err by
``e`` in all (signs ignored) errs by ``e (m / n)**4``; the step counts (never below the
pilot's) are the fewest that keep the sum of those within ``tolerance``, less an allowance for
rounding (measured on the pilot: a third normal carried through its nodes moved by an ulp).
``max_error`` is the sum plus the allowance. It exceeds ``tolerance`` only where rounding
dominates (an ulp of a coordinate tilts a short chord) or at a cusp, where the tangent reverses
and refinement stops at 64 times the pilot's steps. ``max_turn`` can also cap the tangent's
turn per step. The two modes share their nodes.

Closed curves: a rotation-minimizing (or carried) frame does not in general return to itself
after a lap; the mismatch angle about the tangent (the holonomy) is spread linearly in arc
length, so the frame is continuous at the seam. ``roll`` adds a bank angle about ``T``, keyed by
distance and interpolated by a cubic spline (periodic on closed curves).

Quaternions are scalar-first ``(w, x, y, z)``: the rotation that takes the body's
``forward_axis`` to ``T``, its ``up_axis`` to ``N`` and ``forward_axis x up_axis`` to ``B``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from hermite import _frames_kernels, _frames_reference
from hermite._arclength_reference import unpack
from hermite._frames_reference import double_reflection, perpendicular, rotate_about
from hermite._validation import (
    FloatArray,
    as_float_array,
    as_real,
    check_choice,
    read_only,
    unit_rows,
)
from hermite.arclength import ArcLengthTable

__all__ = ["FRAME_MODES", "FrameTable"]

_MODE_CODES = {
    "rotation_minimizing": _frames_reference.ROTATION_MINIMIZING,
    "frenet": _frames_reference.FRENET,
    "up_vector": _frames_reference.UP_VECTOR,
}

FrameMode = Literal["rotation_minimizing", "frenet", "up_vector"]
FRAME_MODES = ("rotation_minimizing", "frenet", "up_vector")
_PARALLEL = _frames_reference.PARALLEL  # |T x up| below this counts as parallel
_DEFAULT_TOLERANCE = 1e-10  # radians: the default bound on the transported normal's angle error
_TOLERANCE_RANGE = (1e-12, 1e-2)
# The pilot nodes, from which the error estimate sets the final spacing: the tangent turns by at
# most _PILOT_TURN per pilot step, and every arc-length interval gets at least _PILOT_STEPS
# (even: the coarse transport takes every other pilot node).
_PILOT_TURN = 0.02
_PILOT_STEPS = 4
_EPS = float(np.finfo(np.float64).eps)
# no interval gets more than this many times its pilot steps (cusps, where the tangent reverses
# and no step is small enough, would otherwise ask for millions); max_error then says so
_MAX_REFINE = 64
# and none gets more than a node per _DENSEST_TURN of tangent turn (with at least
# _DENSEST_STEPS): about three times the density of the fixed 0.005-rad spacing it replaced.
# On short paths the tolerance is met well below it; on long ones (thousands of segments share
# one angle budget) it bounds memory, and max_error reports the larger error honestly.
_DENSEST_TURN = 0.0015
_DENSEST_STEPS = 48


def _unit(vector: npt.ArrayLike, name: str) -> FloatArray:
    array = as_float_array(vector, name)
    if array.shape != (3,):
        raise ValueError(f"`{name}` must be a 3-vector, got shape {array.shape}")
    if not np.any(array):
        raise ValueError(f"`{name}` must be nonzero, got {array.tolist()}")
    return unit_rows(array, name)


def _any_perpendicular(tangent: FloatArray) -> FloatArray:
    """A unit vector perpendicular to the unit 3-vector ``tangent``."""
    helper = np.eye(3)[int(np.argmin(np.abs(tangent)))]
    return perpendicular(helper, tangent)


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

    def __init__(
        self,
        table: ArcLengthTable,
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

    def _candidates(
        self, d: FloatArray, tangents: FloatArray
    ) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
        """Mode-specific normals at distances ``d`` and where they are defined."""
        if self._mode == "frenet":
            curvature = self._table.sample_by_distance(d, nu=2)
            size = np.linalg.norm(curvature, axis=-1)
            threshold = self._curvature_threshold or 0.0
            normals, valid = perpendicular(curvature, tangents), size > threshold
            self._principal_normals_at_rest(d, tangents, normals, valid)
            return normals, valid
        if self._mode == "up_vector":
            across = np.linalg.norm(np.cross(tangents, self._up), axis=-1)
            return perpendicular(np.broadcast_to(self._up, tangents.shape), tangents), (
                across > _PARALLEL
            )
        return np.zeros_like(tangents), np.zeros(d.shape, dtype=bool)

    def _first_normal(self, tangent: FloatArray) -> FloatArray:
        """World up made perpendicular to the first tangent (any perpendicular if parallel)."""
        if np.linalg.norm(np.cross(tangent, self._up)) <= _PARALLEL:
            return _any_perpendicular(tangent)
        return perpendicular(self._up, tangent)

    def _build_pieces(self, tolerance: float) -> None:
        """Rotation-minimizing frames: the angle from each piece's reference frame, integrated.

        See the module notes. The kernel returns the pieces and, per table, the summed error
        estimates, the piece count and the normal arriving at the end.
        """
        table = self._table
        coefficients = unpack(table._buffer)[0]
        first_tangent = table.sample_by_distance(0.0, nu=1)
        start = self._first_normal(first_tangent)
        bounds, helpers, series, offsets, stats = _frames_kernels.build_rmf(
            coefficients, start, 0.9 * tolerance
        )
        self._bounds, self._helpers = read_only(bounds), read_only(helpers)
        self._series, self._offsets = read_only(series), read_only(offsets)
        pieces = int(stats[1])
        estimates = float(stats[0] + stats[7] + math.sqrt(stats[8]) + stats[9])
        self._max_error = min(estimates + _rmf_rounding(pieces), math.pi)
        self._holonomy = 0.0
        if self._closed:
            self._holonomy = float(_signed_angle(stats[4:7], start, first_tangent))

    def _principal_normals_at_rest(
        self,
        d: FloatArray,
        tangents: FloatArray,
        normals: FloatArray,
        valid: npt.NDArray[np.bool_],
    ) -> None:
        """Frenet normals at knots where the speed is zero: the limit of the principal normal.

        There the curvature is infinite (the table's curvature vector is zero by convention),
        but the principal normal has a limit. With a = P'' and b = P''' at the knot,
        P'(t0 + h) ~ a h + b h^2 / 2 and the part of P'' across the tangent is ~ (h / 2) times
        the part of b across a, so the limit is +(that part) leaving the knot and -(it)
        arriving at it (the end of an open curve), where the tangent is -a / |a|.
        """
        at_rest = np.flatnonzero(~valid)
        if at_rest.size == 0:
            return
        spline = self._table.spline
        u = self._table.param_at(d[at_rest])
        first, second, third = (spline(u, nu=nu) for nu in (1, 2, 3))
        stopped = np.all(first == 0.0, axis=-1) & np.any(second != 0.0, axis=-1)
        along = np.sum(third * tangents[at_rest], axis=-1, keepdims=True)
        across = third - along * tangents[at_rest]
        size = np.linalg.norm(across, axis=-1)
        keep = stopped & (size > 1e-12 * np.linalg.norm(third, axis=-1))
        arriving = (u == spline.n_segments) & (not spline.closed)
        sign = np.where(arriving, -1.0, 1.0)[:, np.newaxis]
        rows = at_rest[keep]
        normals[rows] = perpendicular(sign[keep] * across[keep], tangents[rows])
        valid[rows] = True

    def _build_nodes(self, tolerance: float, max_turn: float | None) -> None:
        table = self._table
        starts = table.distance_at(np.arange(table.spline.n_segments + 0.0))
        edges = np.unique(np.concatenate([_interval_edges(table), starts, [self._length]]))
        lengths = np.diff(edges)
        # the tangent's turn over each interval, from 8 probes, sets its number of pilot steps
        probes = 8
        fractions = np.arange(probes + 1) / probes
        inside = edges[:-1, np.newaxis] + lengths[:, np.newaxis] * fractions
        probe_tangents = table.sample_by_distance(inside, nu=1)
        chords = np.linalg.norm(np.diff(probe_tangents, axis=1), axis=-1)
        turns = np.sum(2.0 * np.arcsin(np.minimum(0.5 * chords, 1.0)), axis=1)  # to ~eps
        if self._curvature_threshold is None:  # 5% of the mean curvature
            self._curvature_threshold = 0.05 * float(turns.sum()) / self._length
        pilot = 2 * np.maximum(_PILOT_STEPS // 2, np.ceil(turns / (2.0 * _PILOT_TURN)))
        pilot = pilot.astype(np.intp)
        local, noise = self._pilot_errors(edges, pilot)
        # the truncation's share of the tolerance leaves room for the rounding of twice the
        # steps a first allocation asks for (and is at least half the tolerance)
        steps = self._steps(local, pilot, tolerance, turns, max_turn)
        share = max(0.5 * tolerance, tolerance - _rounding(noise, pilot, 2 * steps))
        steps = self._steps(local, pilot, share, turns, max_turn)
        truncation = float(np.sum(local * (pilot / steps) ** 4))
        # no angle error exceeds pi (where the estimate does, a cusp reversed the tangent)
        self._max_error = min(truncation + _rounding(noise, pilot, steps), math.pi)
        distances = np.unique(  # strictly increasing, even where edges are an ulp apart
            np.append(_spaced(edges, steps), self._length)
        )
        positions = table.sample_by_distance(distances)
        tangents = table.sample_by_distance(distances, nu=1)
        candidates, valid = self._candidates(distances, tangents)
        if not valid[0]:  # the start: world up made perpendicular to the tangent
            start = perpendicular(self._up, tangents[0])
            if np.linalg.norm(np.cross(tangents[0], self._up)) <= _PARALLEL:
                start = _any_perpendicular(tangents[0])
            candidates[0] = start
        valid[0] = True
        normals = np.empty_like(positions)
        _frames_kernels.propagate_normals(
            positions, tangents, candidates, valid, self._mode == "frenet", normals
        )
        if self._mode != "rotation_minimizing":
            _blend_carried_runs(distances, positions, tangents, normals, valid, self._closed)
        # the turn about the tangent from a node's carried normal to the next node's normal,
        # interpolated across each step by queries: zero for rotation-minimizing frames, whose
        # nodes are the carried normals (recomputing it gives rounding, below 1e-16)
        twist = np.zeros(distances.size - 1)
        if self._mode != "rotation_minimizing":
            arriving = perpendicular(
                double_reflection(
                    positions[:-1], tangents[:-1], normals[:-1], positions[1:], tangents[1:]
                ),
                tangents[1:],
            )
            twist = _signed_angle(arriving, normals[1:], tangents[1:])
        self._twist = read_only(twist)
        self._exact = read_only(valid[:-1] & valid[1:])  # steps where the mode's rule holds
        self._holonomy = 0.0
        if self._closed and self._mode == "rotation_minimizing":
            self._holonomy = float(_signed_angle(normals[-1], normals[0], tangents[0]))
        self._node_distances = read_only(distances)
        self._node_positions = read_only(positions)
        self._node_tangents = read_only(tangents)
        self._node_normals = read_only(normals)

    @staticmethod
    def _steps(
        local: FloatArray,
        pilot: npt.NDArray[np.intp],
        tolerance: float,
        turns: FloatArray,
        max_turn: float | None,
    ) -> npt.NDArray[np.intp]:
        """Steps per interval: the allocation for ``tolerance``, capped, then ``max_turn``."""
        steps = np.minimum(np.ceil(_allocate(local, pilot, tolerance)), _MAX_REFINE * pilot)
        densest = np.maximum(_DENSEST_STEPS, np.ceil(turns / _DENSEST_TURN))
        steps = np.maximum(np.minimum(steps, densest), pilot)
        if max_turn is not None:
            steps = np.maximum(steps, np.ceil(turns / max_turn))
        return steps.astype(np.intp)

    def _pilot_errors(
        self, edges: FloatArray, pilot: npt.NDArray[np.intp]
    ) -> tuple[FloatArray, float]:
        """Each interval's estimated pilot-step errors (summed unsigned), and the rounding.

        Step doubling: one normal is carried through every pilot node (fine), another through
        every other one (coarse, the same interval ends since the step counts are even). The
        transport maps the normal plane to the next by a rotation, so the angle between the two
        normals grows, per coarse step, by the coarse step's error minus the two fine steps'
        errors: with local errors ~ c h**5 that is 32 c h**5 - 2 c h**5, fifteen times the fine
        steps' error. Rounding adds a few eps to each increment; it is counted, not floored
        (on the planar curves of the tests, where the transport is exact, it sums to below
        1e-15, and the allocation leaves intervals that small at their pilot count).

        The rounding is measured: a third normal is carried through the pilot nodes with every
        position and tangent coordinate moved by an ulp (up, down or not, at random from a
        fixed seed), and the largest angle between it and the fine normal is returned. It
        reflects the ulps of the positions (an ulp of a coordinate far from the origin tilts a
        short chord, and a chord's tilt turns the carried normal by about its size times the
        curvature) as well as the arithmetic.
        """
        table = self._table
        distances = np.append(_spaced(edges, pilot), self._length)  # duplicates are harmless
        positions = table.sample_by_distance(distances)
        tangents = table.sample_by_distance(distances, nu=1)
        rng = np.random.default_rng(0)  # fixed: every build of a table gives the same frames
        nudged = (_nudge(positions, rng), _nudge(tangents, rng))
        start = _any_perpendicular(tangents[0])
        fine, coarse, noisy = (
            _carry(points[::stride], directions[::stride], start)
            for (points, directions), stride in (
                ((positions, tangents), 1),
                ((positions, tangents), 2),
                (nudged, 1),
            )
        )
        growth = np.abs(np.diff(_signed_angle(coarse, fine[::2], tangents[::2])))
        growth = np.minimum(growth, 2.0 * np.pi - growth) / 15.0  # (a cusp turns them apart)
        result: FloatArray = np.add.reduceat(growth, np.cumsum(pilot // 2) - pilot // 2)
        return result, float(np.max(np.abs(_signed_angle(fine, noisy, tangents))))

    # -- value semantics -----------------------------------------------------------------------

    def __reduce__(self) -> tuple[object, ...]:
        import functools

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
            _frames_kernels.query_rmf(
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
    return 16.0 * _EPS * (1.0 + math.sqrt(pieces))


def _signed_angle(a: FloatArray, b: FloatArray, axis: FloatArray) -> FloatArray:
    """Angle (radians) turning ``a`` onto ``b`` about ``axis``, rows of shape (..., 3)."""
    result: FloatArray = np.arctan2(np.sum(np.cross(a, b) * axis, axis=-1), np.sum(a * b, axis=-1))
    return result


def _blend_carried_runs(
    distances: FloatArray,
    positions: FloatArray,
    tangents: FloatArray,
    normals: FloatArray,
    valid: npt.NDArray[np.bool_],
    closed: bool,
) -> None:
    """Spread, over each run of carried nodes, the turn onto the rule's normal that ends it.

    Where the mode's rule is undefined (Frenet at tiny curvature, up-vector along ``up``) the
    normal is carried rotation-minimally; without this, it would jump back onto the rule's
    normal at the run's end. The turn grows linearly in distance across the run instead. On a
    closed curve a run that reaches the last node (the first node's point) ends on the first
    node's normal.
    """
    carried = np.flatnonzero(~valid)
    if carried.size == 0:
        return
    breaks = np.flatnonzero(np.diff(carried) > 1)
    for first, last in zip(
        carried[np.concatenate([[0], breaks + 1])],
        carried[np.concatenate([breaks, [carried.size - 1]])],
        strict=True,
    ):
        start = distances[first - 1]
        if last + 1 < normals.shape[0]:  # meet the next node's rule normal
            arriving = perpendicular(
                double_reflection(
                    positions[last], tangents[last], normals[last], positions[last + 1],
                    tangents[last + 1],
                ),
                tangents[last + 1],
            )  # fmt: skip
            turn = float(_signed_angle(arriving, normals[last + 1], tangents[last + 1]))
            end = distances[last + 1]
        elif closed:  # the last node is the first node's point: meet its normal there
            turn = float(_signed_angle(normals[last], normals[0], tangents[last]))
            end = distances[last]
        else:  # an open end: nothing to meet
            continue
        weights = (distances[first : last + 1] - start) / (end - start)
        normals[first : last + 1] = rotate_about(
            normals[first : last + 1], tangents[first : last + 1], turn * weights
        )


def _carry(positions: FloatArray, tangents: FloatArray, start: FloatArray) -> FloatArray:
    """Rotation-minimizing normals carried from ``start`` through the nodes given."""
    points, directions = np.ascontiguousarray(positions), np.ascontiguousarray(tangents)
    candidates = np.zeros_like(points)
    candidates[0] = start
    valid = np.zeros(points.shape[0], dtype=bool)
    valid[0] = True
    normals = np.empty_like(points)
    _frames_kernels.propagate_normals(points, directions, candidates, valid, False, normals)
    return normals


def _nudge(values: FloatArray, rng: np.random.Generator) -> FloatArray:
    """``values`` each moved by an ulp up, by an ulp down or not at all, at random."""
    way = rng.integers(-1, 2, values.shape)
    toward = np.where(way > 0, np.inf, -np.inf)
    result: FloatArray = np.where(way == 0, values, np.nextafter(values, toward))
    return result


def _rounding(noise: float, pilot: npt.NDArray[np.intp], steps: npt.NDArray[np.intp]) -> float:
    """Allowance for the rounding of the transport through ``steps`` steps per interval.

    Four times the pilot's measured ``noise`` (at least eps), grown like a random walk from the
    pilot's number of steps to the final one. Checked on the curves of the tests, a 200-point
    random walk and small curves 1e3 to 1e4 from the origin: the drift of the final normals
    with every position and tangent moved by an ulp, and against the same steps in 80-bit
    arithmetic, stayed 2 to 6 times below it.
    """
    return 4.0 * max(noise, _EPS) * math.sqrt(float(steps.sum()) / float(pilot.sum()))


def _allocate(local: FloatArray, pilot: npt.NDArray[np.intp], tolerance: float) -> FloatArray:
    """Steps per interval, at least ``pilot``, the fewest in all for a total error ``tolerance``.

    With n steps instead of the pilot's m an interval's error is e (m / n)**4. Lagrange:
    n = c (e m**4) ** (1/5) with c = (sum of (e m**4) ** (1/5) / tolerance) ** (1/4) over the
    intervals above their pilot count, the others keeping their pilot count and error.
    """
    weights = (local * pilot.astype(np.float64) ** 4) ** 0.2
    steps = pilot.astype(np.float64)
    free = local > 0.0
    for _ in range(local.size + 1):  # each pass fixes more intervals at their pilot count
        left = tolerance - float(np.sum(local[~free]))
        if not np.any(free) or left <= 0.0:
            break
        scale = (float(np.sum(weights[free])) / left) ** 0.25
        proposal = scale * weights
        low = free & (proposal < pilot)
        if not np.any(low):
            steps[free] = proposal[free]
            break
        free &= ~low
    return steps


def _spaced(edges: FloatArray, steps: npt.NDArray[np.intp]) -> FloatArray:
    """``steps[i]`` evenly spaced distances from each ``edges[i]`` (included) to the next."""
    offsets = np.arange(int(steps.sum())) - np.repeat(np.cumsum(steps) - steps, steps)
    result: FloatArray = (
        np.repeat(edges[:-1], steps) + np.repeat(np.diff(edges) / steps, steps) * offsets
    )
    return result


def _interval_edges(table: ArcLengthTable) -> FloatArray:
    """Distances at the boundaries of the table's intervals."""
    return unpack(table._buffer)[2]
