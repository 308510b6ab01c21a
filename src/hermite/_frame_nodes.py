"""Frame nodes for the Frenet and up-vector modes: where to put them, and their normals.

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

Up-vector frames with ``vertical_blend`` (an angle ``width``): the level normal (``up`` made
perpendicular to ``T``) holds at nodes whose tangent is at least ``width`` from vertical (from
``up`` or ``-up``). Over each run of nodes nearer vertical, ``C`` is the normal carried
rotation-minimally from the level one before the run, and ``a`` the angle about ``T`` from ``C``
to the level normal (unwrapped along the run from 0; where the run ends, the next node is level
again, or on a closed curve whose seam lies in the run the first node's normal is the target).
The normal is ``C`` turned by ``psi``, grown from 0 at ``dpsi = w da + (1 - w) m dsigma``: ``w =
3 x**2 - 2 x**3``, ``x`` the tangent's angle from vertical over ``width`` (capped at 1),
``dsigma`` the tangent's turn, and ``m`` the run's mean of ``da/dsigma`` weighted by ``1 - w``,
so that ``psi`` ends on ``a`` (level again). Far from vertical the frame follows the level
normal's own twist; near vertical, where that twist grows like ``cot`` of the angle per unit of
tangent turn, it is replaced by its mean over the run (rotation minimizing plus a twist in
proportion to the tangent's turn); the rate is continuous where runs begin and end. Nodes are
at most ``0.005 width`` rad of tangent turn apart, and queries interpolate the twist between
them.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hermite import _frames_kernels
from hermite._frame_math import (
    EPS,
    PARALLEL,
    any_perpendicular,
    double_reflection,
    perpendicular,
    rotate_about,
    signed_angle,
)
from hermite._validation import FloatArray, read_only
from hermite.arclength import ArcLengthTable

__all__ = ["Nodes", "build_nodes"]

_PARALLEL = PARALLEL
_EPS = EPS
# The pilot nodes, from which the error estimate sets the final spacing: the tangent turns by at
# most _PILOT_TURN per pilot step, and every arc-length interval gets at least _PILOT_STEPS
# (even: the coarse transport takes every other pilot node).
_PILOT_TURN = 0.02
_PILOT_STEPS = 4
# no interval gets more than this many times its pilot steps (cusps, where the tangent reverses
# and no step is small enough, would otherwise ask for millions); max_error then says so
_MAX_REFINE = 64
# and none gets more than a node per _DENSEST_TURN of tangent turn (with at least
# _DENSEST_STEPS): about three times the density of the fixed 0.005-rad spacing it replaced.
# On short paths the tolerance is met well below it; on long ones (thousands of segments share
# one angle budget) it bounds memory, and max_error reports the larger error honestly.
_DENSEST_TURN = 0.0015
_DENSEST_STEPS = 48
# with ``vertical_blend``: nodes at most this times its width of tangent turn apart
_BLEND_TURN = 0.005


class Nodes(NamedTuple):
    """The frame nodes of a table, and what the build measured."""

    distances: FloatArray
    positions: FloatArray
    tangents: FloatArray
    normals: FloatArray
    twist: FloatArray  # per step: the turn from the carried normal onto the next node's
    exact: npt.NDArray[np.bool_]  # per step: whether the mode's rule holds at both ends
    max_error: float
    curvature_threshold: float


def build_nodes(
    table: ArcLengthTable,
    mode: str,
    up: FloatArray,
    curvature_threshold: float | None,
    tolerance: float,
    max_turn: float | None,
    vertical_blend: float | None = None,
) -> Nodes:
    """Nodes and normals of ``mode`` frames (``"frenet"`` or ``"up_vector"``) along ``table``.

    ``curvature_threshold`` ``None`` means 5% of the curve's mean curvature (Frenet only);
    ``vertical_blend`` (up-vector only) the width of the blend near vertical (module notes).
    """
    builder = _NodeBuilder(table, mode, up, curvature_threshold)
    builder._vertical_blend = vertical_blend
    if vertical_blend is not None:
        densest = _BLEND_TURN * vertical_blend
        max_turn = densest if max_turn is None else min(max_turn, densest)
    builder._build_nodes(tolerance, max_turn)
    assert builder._curvature_threshold is not None
    return Nodes(
        builder._node_distances, builder._node_positions, builder._node_tangents,
        builder._node_normals, builder._twist, builder._exact, builder._max_error,
        builder._curvature_threshold,
    )  # fmt: skip


class _NodeBuilder:
    """One node build: the table, the mode's options, and the results as they are made."""

    def __init__(
        self, table: ArcLengthTable, mode: str, up: FloatArray, curvature_threshold: float | None
    ) -> None:
        self._table = table
        self._mode = mode
        self._up = up
        self._curvature_threshold = curvature_threshold
        self._length = table.length
        self._closed = table.spline.closed
        self._vertical_blend: float | None = None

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
            level = across > _PARALLEL
            if self._vertical_blend is not None:
                level = across >= math.sin(self._vertical_blend)
            return perpendicular(np.broadcast_to(self._up, tangents.shape), tangents), level
        return np.zeros_like(tangents), np.zeros(d.shape, dtype=bool)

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
        u = self._table._u_at(d[at_rest])
        at = u if spline.knots is None else self._table.param_at(d[at_rest])
        first, second, third = (spline(at, nu=nu) for nu in (1, 2, 3))  # directions alone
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
        starts = table._distance_at_u(np.arange(table.spline.n_segments + 0.0))
        edges = np.unique(np.concatenate([table.interval_distances, starts, [self._length]]))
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
        blend = self._vertical_blend is not None and bool(np.any(valid))
        if not blend and not valid[0]:  # the start: world up made perpendicular to the tangent
            start = perpendicular(self._up, tangents[0])
            if np.linalg.norm(np.cross(tangents[0], self._up)) <= _PARALLEL:
                start = any_perpendicular(tangents[0])
            candidates[0] = start
        valid[0] |= not blend
        normals = np.empty_like(positions)
        if self._vertical_blend is not None and blend:
            _level_normals(positions, tangents, candidates, valid, self._closed, self._up,
                           self._vertical_blend, normals)  # fmt: skip
        else:
            _frames_kernels.propagate_normals(
                positions, tangents, candidates, valid, self._mode == "frenet", normals
            )
        if self._vertical_blend is not None and not blend:  # nowhere level: from the start
            _blend_level_runs(positions, tangents, normals, candidates, valid, self._closed,
                              self._up, self._vertical_blend)  # fmt: skip
        elif self._mode != "rotation_minimizing" and self._vertical_blend is None:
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
            twist = signed_angle(arriving, normals[1:], tangents[1:])
        self._twist = read_only(twist)
        self._exact = read_only(valid[:-1] & valid[1:])  # steps where the mode's rule holds
        self._holonomy = 0.0
        if self._closed and self._mode == "rotation_minimizing":
            self._holonomy = float(signed_angle(normals[-1], normals[0], tangents[0]))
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
        start = any_perpendicular(tangents[0])
        fine, coarse, noisy = (
            _carry(points[::stride], directions[::stride], start)
            for (points, directions), stride in (
                ((positions, tangents), 1),
                ((positions, tangents), 2),
                (nudged, 1),
            )
        )
        growth = np.abs(np.diff(signed_angle(coarse, fine[::2], tangents[::2])))
        growth = np.minimum(growth, 2.0 * np.pi - growth) / 15.0  # (a cusp turns them apart)
        result: FloatArray = np.add.reduceat(growth, np.cumsum(pilot // 2) - pilot // 2)
        return result, float(np.max(np.abs(signed_angle(fine, noisy, tangents))))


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
            turn = float(signed_angle(arriving, normals[last + 1], tangents[last + 1]))
            end = distances[last + 1]
        elif closed:  # the last node is the first node's point: meet its normal there
            turn = float(signed_angle(normals[last], normals[0], tangents[last]))
            end = distances[last]
        else:  # an open end: nothing to meet
            continue
        weights = (distances[first : last + 1] - start) / (end - start)
        normals[first : last + 1] = rotate_about(
            normals[first : last + 1], tangents[first : last + 1], turn * weights
        )


def _runs(valid: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """First and last index of each run of ``False`` in ``valid``."""
    carried = np.flatnonzero(~valid)
    breaks = np.flatnonzero(np.diff(carried) > 1)
    starts = carried[np.concatenate([[0], breaks + 1])] if carried.size else carried
    ends = carried[np.concatenate([breaks, [carried.size - 1]])] if carried.size else carried
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def _level_normals(
    positions: FloatArray,
    tangents: FloatArray,
    level: FloatArray,
    valid: npt.NDArray[np.bool_],
    closed: bool,
    up: FloatArray,
    width: float,
    out: FloatArray,
) -> None:
    """Blended up-vector normals, from the first level node (``valid``; there is one) on.

    Nodes before it are reached backwards from it on an open curve, and round the seam on a
    closed one (whose last node is the first node's point), so no run starts unlevelled.
    """
    k = int(np.flatnonzero(valid)[0])
    n = valid.size
    paths = [np.arange(k, n), np.arange(k, -1, -1)] if not closed else [
        np.concatenate([np.arange(k, n), np.arange(1, k + 1)])
    ]  # fmt: skip
    for order in paths:
        if order.size < 2:
            continue
        normals = np.empty((order.size, 3))
        _frames_kernels.propagate_normals(
            positions[order], tangents[order], level[order], valid[order], False, normals
        )
        _blend_level_runs(
            positions[order], tangents[order], normals, level[order], valid[order], False, up,
            width,
        )  # fmt: skip
        out[order] = normals
    if closed:
        out[0] = out[n - 1]


def _blend_level_runs(
    positions: FloatArray,
    tangents: FloatArray,
    normals: FloatArray,
    level: FloatArray,
    valid: npt.NDArray[np.bool_],
    closed: bool,
    up: FloatArray,
    width: float,
) -> None:
    """Near vertical, turn the carried normals by ``psi`` (the module notes), run by run."""
    for first, last in _runs(valid):
        rows = np.arange(first, last + 1)
        targets, carried = level[rows], normals[rows]
        if last + 1 < normals.shape[0]:  # the next node is level again
            arriving = perpendicular(
                double_reflection(
                    positions[last], tangents[last], normals[last], positions[last + 1],
                    tangents[last + 1],
                ),
                tangents[last + 1],
            )  # fmt: skip
            rows = np.append(rows, last + 1)
            carried = np.vstack([carried, arriving])
            targets = np.vstack([targets, normals[last + 1]])
        elif closed:  # the last node is the first node's point: end on its normal
            targets = targets.copy()
            targets[-1] = normals[0]
        ahead = tangents[rows]
        angles = np.unwrap(np.concatenate([[0.0], signed_angle(carried, targets, ahead)]))
        across = np.linalg.norm(np.cross(ahead, up), axis=-1)
        x = np.minimum(np.arcsin(np.minimum(across, 1.0)) / width, 1.0)
        weight = np.concatenate([[1.0], x * x * (3.0 - 2.0 * x)])  # the node before is level
        step_weight = 0.5 * (weight[1:] + weight[:-1])
        before = tangents[np.append(first - 1, rows)]  # the tangent's turn over each step
        lengths = 2.0 * np.arcsin(
            np.minimum(0.5 * np.linalg.norm(np.diff(before, axis=0), axis=-1), 1.0)
        )
        turns = np.diff(angles)
        rest = np.sum((1.0 - step_weight) * lengths)
        mean = float(np.sum((1.0 - step_weight) * turns)) / rest if rest > 0.0 else 0.0
        psi = np.cumsum(step_weight * turns + (1.0 - step_weight) * mean * lengths)
        turned = rotate_about(carried, ahead, psi)
        normals[first : last + 1] = turned[: last + 1 - first]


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
