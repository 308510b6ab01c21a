"""Followers: objects that move along a path by speed or by a timed profile, frame by frame.

A :class:`Follower` moves by the exact integral of its velocity (a speed, under an acceleration
limit, or a :class:`DistanceProfile`); at the ends it stops, wraps and counts laps, or turns back.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable
from fractions import Fraction
from math import ulp
from typing import Literal, NamedTuple

import numpy as np
import numpy.typing as npt

from hermite._attributes import ReadOnly
from hermite._deprecation import keyword_only_options, warn_renamed
from hermite._validation import (
    FloatArray,
    as_float_array,
    as_real,
    check_choice,
    check_derivative_order,
)
from hermite.arclength import ArcLengthTable
from hermite.frames import FrameTable
from hermite.orientation import frame_table
from hermite.quaternion import multiply

__all__ = ["EASINGS", "MODES", "DistanceProfile", "Follower", "Pose"]

Mode = Literal["once", "loop", "ping_pong"]
Easing = Literal["smooth", "smoothstep", "linear"]
MODES: tuple[Mode, ...] = ("once", "loop", "ping_pong")
EASINGS: tuple[Easing, ...] = ("smooth", "smoothstep", "linear")


class Pose(NamedTuple):
    """Where a follower is: position ``(dim,)`` and orientation ``(4,)`` (or None)."""

    position: FloatArray
    orientation: FloatArray | None


class DistanceProfile:
    """Distance along a path as a function of time, through keys ``(time, distance)``.

    Parameters
    ----------
    times : array_like, shape (k,)
        Key times, strictly increasing, at least two.
    distances : array_like, shape (k,)
        Distances along the path at those times; they may go back and forth, and on a closed
        path may run past the length (laps).
    easing : {"smooth", "smoothstep", "linear"}, default "smooth"
        How to move between keys:

        - ``"smooth"`` (default): a monotone C1 cubic (Fritsch-Carlson slopes) through the
          keys, starting and ending at rest; it passes intermediate keys without stopping and
          never overshoots a key, so it never moves backwards between two increasing keys;
        - ``"smoothstep"``: eases in and out of every key, stopping at each;
        - ``"linear"``: constant speed between keys.

    Examples
    --------
    >>> profile = DistanceProfile([0.0, 2.0, 3.0], [0.0, 10.0, 12.0], easing="smoothstep")
    >>> profile([0.0, 1.0, 2.0, 3.5])  # clamped after the last key
    array([ 0.,  5., 10., 12.])
    >>> float(profile(1.0, nu=1))  # the speed: smoothstep peaks at 1.5 times the mean speed
    7.5
    >>> float(profile(0.5, nu=2))  # the acceleration, 6 (10 / 2**2) (1 - 2 * 0.25)
    7.5
    """

    @keyword_only_options("easing")
    def __init__(
        self, times: npt.ArrayLike, distances: npt.ArrayLike, *, easing: Easing = "smooth"
    ) -> None:
        from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

        keys = as_float_array(times, "times").reshape(-1)
        values = as_float_array(distances, "distances").reshape(-1)
        if keys.size < 2 or keys.shape != values.shape:
            raise ValueError(
                "`times` and `distances` must be two equally long sequences of at least 2 keys, "
                f"got {keys.size} times and {values.size} distances"
            )
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):  # checked next
            spans = np.diff(keys)
            rates = np.diff(values) / spans
            duration = keys[-1] - keys[0]
        if np.any(spans <= 0.0):
            raise ValueError("`times` must increase strictly")
        if not (np.isfinite(spans).all() and np.isfinite(duration)):
            raise ValueError(
                f"`times` span {float(duration)!r} seconds: the duration overflows "
                "float64; shift or scale the keys"
            )
        if not np.isfinite(rates).all():
            k = int(np.flatnonzero(~np.isfinite(rates))[0])
            raise ValueError(
                f"`times` {float(keys[k])!r} and {float(keys[k + 1])!r} are too close for "
                f"`distances` {float(values[k])!r} and {float(values[k + 1])!r}: the speed "
                "between them overflows float64"
            )
        self._easing: Easing = EASINGS[EASINGS.index(check_choice(easing, "easing", EASINGS))]
        self._times = keys
        self._distances = values
        slopes = np.zeros_like(keys)
        if self._easing == "smooth":
            slopes = PchipInterpolator(keys, values).derivative()(keys)
            slopes[[0, -1]] = 0.0  # at rest at the first and last key
        self._cubic = CubicHermiteSpline(keys, values, slopes)

    @property
    def start(self) -> float:
        """Time of the first key."""
        return float(self._times[0])

    @property
    def duration(self) -> float:
        """Time from the first key to the last."""
        return float(self._times[-1] - self._times[0])

    @property
    def distances(self) -> FloatArray:
        """The key distances (a copy)."""
        return np.array(self._distances)

    def __call__(self, time: npt.ArrayLike, nu: int = 0) -> FloatArray:
        """Distance at ``time`` (any shape), or its ``nu``-th derivative with respect to time.

        Parameters
        ----------
        time : array_like, shape (...)
            Times; before the first key and after the last the distance is the end key's.
        nu : {0, 1, 2}, default 0
            0 the distance, 1 the speed (signed), 2 the acceleration; both derivatives are
            zero outside the keys. At a key, where the acceleration may jump, it is that of the
            interval after the key (before it, at the last key). With ``"linear"`` easing the
            acceleration is zero: the speed is constant between keys.

        Returns
        -------
        ndarray, shape (...)
        """
        order = check_derivative_order(nu, max_order=2)
        raw = as_float_array(time, "time")
        t = np.clip(raw, self._times[0], self._times[-1])  # clamped, then the key interval
        j = np.clip(np.searchsorted(self._times, t, side="right") - 1, 0, self._times.size - 2)
        span = self._times[j + 1] - self._times[j]
        x = (t - self._times[j]) / span  # the fraction of it passed
        low, high = self._distances[j], self._distances[j + 1]
        if order == 0:
            if self._easing == "smooth":  # the cubic, but exactly the last key at the end
                smooth = np.where(t == self._times[-1], self._distances[-1], self._cubic(t))
                return np.asarray(smooth, dtype=float)
            eased = x * x * (3.0 - 2.0 * x) if self._easing == "smoothstep" else x
            return np.asarray(low + (high - low) * eased)
        if self._easing == "smooth":
            rate = np.asarray(self._cubic(t, order), dtype=float)
        elif order == 1:
            shape = 6.0 * x * (1.0 - x) if self._easing == "smoothstep" else np.ones_like(x)
            rate = (high - low) / span * shape
        elif self._easing == "smoothstep":  # d/dt of 6 x (1 - x) (high - low) / span
            rate = (high - low) / span / span * (6.0 - 12.0 * x)
        else:  # linear: constant speed between keys
            rate = np.zeros_like(x)
        inside = (raw >= self._times[0]) & (raw <= self._times[-1])
        return np.asarray(np.where(inside, rate, 0.0))

    def speed(self, time: npt.ArrayLike) -> FloatArray:
        """Deprecated: ``profile(time, nu=1)``; removed in hermite 0.3."""
        warn_renamed("DistanceProfile.speed(time)", "profile(time, nu=1)")
        return self(time, nu=1)

    def __reduce__(self) -> tuple[Callable[..., DistanceProfile], tuple[FloatArray, ...]]:
        # from the keys (the scipy cubic does not pickle with protocols 0, 1), easing by keyword
        rebuild = functools.partial(DistanceProfile, easing=self._easing)
        return rebuild, (self._times, self._distances)

    def __repr__(self) -> str:
        return (
            f"DistanceProfile(keys={self._times.size}, duration={self.duration!r}, "
            f"easing={self._easing!r})"
        )


_Piece = tuple[float, float, float, float, float]  # (t0, t1, v0, a, covered by t0)


def _accumulate(total: float, low: float, x: float) -> tuple[float, float]:
    """``total + x`` compensated (Neumaier): the rounded sum, and the error carried in low."""
    s = total + x
    low += (total - s) + x if abs(total) >= abs(x) else (x - s) + total
    return s + low, low - ((s + low) - s)


def _last_crossing(length: float, start: float, pieces: list[_Piece]) -> float | None:
    """When, in a step, ``start`` plus the motion last met a multiple of ``length``, or None."""
    for t0, t1, v0, a, before in reversed(pieces):
        h, s0 = t1 - t0, start + before
        s1 = s0 + v0 * h + 0.5 * a * h * h
        line = length * (s1 // length + (0.0 if s1 > s0 else 1.0))
        if min(s0, s1) < line <= max(s0, s1):  # passed forwards into or backwards out of s1
            gap = line - s0  # a piece accelerates constantly one way: the root that does not cancel
            root = math.copysign(math.sqrt(max(0.0, v0 * v0 + 2.0 * a * gap)), s1 - s0)
            return t0 + min(h, max(0.0, 2.0 * gap / (v0 + root) if v0 + root else 0.0))
    return None


class Follower:
    """An object moving along an arc-length table, one ``step(dt)`` per frame.

    Parameters
    ----------
    table : ArcLengthTable
        The path. Orientation needs a 2D path (a yaw about +Z) or a 3D one (frames).
    speed : float, optional
        Target speed in distance units per second, signed (negative runs backwards);
        default 1. Not with ``profile``.
    distance : float
        Starting distance. Outside ``[0, length]`` it is put where moving there would take the
        follower: round the loop in ``"loop"``, open paths too (`laps` counts the turns, so
        `travelled` is the distance given), to the nearest end in ``"once"``, reflected in
        ``"ping_pong"`` (facing back). The table's ``out_of_range`` plays no part.
    mode : {"loop", "once", "ping_pong"}
        At an end of the path: wrap round (seamless on a closed path, a jump back to the start
        on an open one), stop there, or turn back.
    max_acceleration : float, optional
        Largest change of velocity per second on the way to ``speed``; the follower starts at
        rest when given, at ``speed`` otherwise. Not with ``profile``.
    profile : DistanceProfile, optional
        Move by time: to ``profile(profile.start + time)`` (the modes repeat or reverse time).
    frames : FrameTable, optional
        Frames of a 3D ``table``; ``hermite.frame_table(table)``, built on first use, if not.
    window : float, optional
        How far :meth:`follow` searches from `distance`, either way; a tenth of the length.

    Notes
    -----
    `distance`, `velocity`, `speed` and `time` may be set between steps (a respawn, a rejoin
    after a collision). A new `distance` applies at once, by the rule above, and clears
    `finished`, as a new `speed` does; a new `velocity` is where ``max_acceleration`` ramps back
    to `speed` from (without it, steps move at `speed`). On a profile, steps follow `time`.

    Examples
    --------
    A lap of 6 (there and back along a line), 0.5 s to reach 2 per second, a crash at 5.5 s:

    >>> from hermite import ArcLengthTable, catmull_rom
    >>> lap = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 0.0]], closed=True))
    >>> runner = Follower(lap, speed=2.0, max_acceleration=4.0)
    >>> for _ in range(330):
    ...     position, orientation = runner.step(1 / 60)
    >>> runner.laps, round(runner.travelled, 9), round(runner.last_lap_time, 9)  # 6 at 3.25 s
    (1, 10.5, 3.25)
    >>> round(runner.heading, 6), position.round(6), orientation.round(6)  # on the way back
    (3.141593, array([1.5, 0. ]), array([0., 0., 0., 1.]))
    >>> runner.distance, runner.velocity = 1.0, 0.0  # put back at 1, at rest: it ramps up again
    >>> runner.laps, round(runner.travelled, 9), runner.step(0.5).position.round(6)
    (1, 7.0, array([1.5, 0. ]))
    """

    def __init__(
        self,
        table: ArcLengthTable,
        speed: float | None = None,
        *,
        distance: float = 0.0,
        mode: Mode = "loop",
        max_acceleration: float | None = None,
        profile: DistanceProfile | None = None,
        frames: FrameTable | None = None,
        window: float | None = None,
    ) -> None:
        if not isinstance(table, ArcLengthTable):
            raise TypeError(f"`table` must be an ArcLengthTable, got {type(table).__name__}")
        if table.length <= 0.0:
            raise ValueError("`table` must measure a path of positive length")
        self._table, self._length = table, table.length
        self._mode = check_choice(mode, "mode", MODES)
        if profile is not None and not isinstance(profile, DistanceProfile):
            raise TypeError(f"`profile` must be a DistanceProfile, got {type(profile).__name__}")
        if profile is not None and (speed is not None or max_acceleration is not None):
            raise ValueError(
                "give `profile` or `speed` and `max_acceleration`, not both: a profile "
                "sets the speed"
            )
        self._profile = profile
        self._target = 1.0 if speed is None else as_real(speed, "speed")
        limit = None if max_acceleration is None else as_real(max_acceleration, "max_acceleration")
        if limit is not None and not limit > 0.0:
            raise ValueError(f"`max_acceleration` must be positive, got {limit!r}")
        self._acceleration = limit
        self._velocity = 0.0 if self._acceleration is not None else self._target
        self._laps, self._facing = 0, 1.0  # facing: +1 along the path, -1 back
        self._last_lap_time: float | None = None
        self._distance = self._low = self._time = self._time_low = 0.0  # low: compensation
        self.distance = as_real(distance, "distance")
        if frames is not None and table.spline.dim != 3:
            raise ValueError("`frames` apply to 3D paths only")
        # frame_table(table) is built on an equal twin of the table (see frame_table)
        if frames is not None and not (
            isinstance(frames, FrameTable) and (frames.table is table or frames.table == table)
        ):
            raise ValueError("`frames` must be a FrameTable built on `table`")
        self._frames = frames  # None: frame_table(table) on first pose
        self._window = None if window is None else as_real(window, "window")
        if self._window is not None and not self._window > 0.0:
            raise ValueError(f"`window` must be positive, got {self._window!r}")

    @property
    def frames(self) -> FrameTable | None:
        """The frames of a 3D path (``frame_table(table)`` unless given, built on first use)."""
        if self._frames is None and self._table.spline.dim == 3:
            self._frames = frame_table(self._table)
        return self._frames

    table: ReadOnly[ArcLengthTable] = ReadOnly("The path.")
    finished: ReadOnly[bool] = ReadOnly('True once a ``"once"`` follower is at the end it ran to.')
    laps: ReadOnly[int] = ReadOnly(
        'Passes of the lap line (distance 0) forwards less backwards, in ``"loop"`` by speed.'
    )
    last_lap_time: ReadOnly[float | None] = ReadOnly(
        "The `time`, inside the step, of the last crossing of the lap line; None before one."
    )

    @property
    def distance(self) -> float:
        """Where the follower is, in ``[0, length]``, ``[0, length)`` in ``"loop"``; settable."""
        return self._distance

    @distance.setter
    def distance(self, value: float) -> None:
        self._place(as_real(value, "distance"))
        self._finished = False

    @property
    def velocity(self) -> float:
        """The rate of change of `distance`, signed; settable."""
        return self._velocity

    @velocity.setter
    def velocity(self, value: float) -> None:
        self._velocity = as_real(value, "velocity")

    @property
    def time(self) -> float:
        """Seconds stepped, a compensated sum (300 steps of 1/30 make 10.0); settable."""
        return self._time

    @time.setter
    def time(self, value: float) -> None:
        self._time, self._time_low = as_real(value, "time"), 0.0

    @property
    def travelled(self) -> float:
        """The distance unwrapped, ``laps * length + distance``: no jump at the lap line."""
        laps = self._laps if abs(self._laps) < 2**1000 else math.copysign(math.inf, self._laps)
        return laps * self._length + self._distance  # inf past a float's range of laps

    @property
    def heading(self) -> float:
        """Radians from +X to where a 2D follower faces (``atan2`` of its tangent), (-pi, pi]."""
        if (dim := self._table.spline.dim) != 2:
            raise ValueError(f"`heading` is an angle in the plane: a 2D path's, not {dim}D")
        x, y = self._table.sample_by_distance(self._distance, nu=1) * self._facing
        return math.atan2(y + 0.0, x)  # + 0.0: facing -X is pi, not -pi

    @property
    def speed(self) -> float:
        """The target speed (signed); set it to change speed, under ``max_acceleration``."""
        return self._target

    @speed.setter
    def speed(self, value: float) -> None:
        if self._profile is not None:
            raise ValueError("a follower on a `profile` takes its speed from the profile")
        self._target = as_real(value, "speed")
        if self._acceleration is None:
            self._velocity = self._target
        self._finished = False

    def _place(self, travelled: float, low: float = 0.0) -> bool:
        """Go to ``travelled`` on this lap, by the mode (exact, by ``fmod``); True if stopped."""
        length, mode, turned, stopped = self._length, self._mode, False, False
        distance = travelled + 0.0  # no -0.0
        inside = 0.0 <= travelled < length or (travelled == length and mode != "loop")
        if mode == "once" and not inside:
            distance, stopped = min(max(travelled, 0.0), length), True
        elif not inside:
            period = length if mode == "loop" else 2.0 * length
            phase = math.fmod(travelled, period) + 0.0  # exact, in (-period, period)
            phase += period if phase < 0.0 else 0.0  # which rounds to `period` just below 0
            distance = 0.0 if phase >= period else phase
            if mode == "loop":  # an exact count of the periods taken off: laps is an int
                self._laps += round((Fraction(travelled) - Fraction(distance)) / Fraction(length))
            elif distance > length:  # on the way back: exact (Sterbenz), length < phase < period
                distance, turned = period - distance, True
                self._facing, self._velocity = -self._facing, -self._velocity
        self._distance, self._low = distance, 0.0 if stopped else -low if turned else low
        return stopped

    def _advance(self, dt: float) -> tuple[float, float, list[_Piece]]:
        """Covered in ``dt``, the velocity after, and the pieces: ramp (split at 0), cruise."""
        target, limit, v = self._target * self._facing, self._acceleration, self._velocity
        push = reach = 0.0
        v = target if limit is None else v
        if limit is not None and v != target:
            push, reach = math.copysign(limit, target - v), abs(target - v) / limit
        ramp, turn = min(reach, dt), -v / push if push * v < 0.0 else 0.0  # turn: velocity 0
        cuts = sorted({0.0, ramp, dt} | ({turn} if 0.0 < turn < ramp else set()))
        pieces: list[_Piece] = []
        covered = 0.0
        for t0, t1 in itertools.pairwise(cuts):
            a, h = push if t1 <= ramp else 0.0, t1 - t0
            pieces.append((t0, t1, v, a, covered))
            covered += v * h + 0.5 * a * h * h
            v = target if t1 == reach else 0.0 if t1 == turn else v + a * h
        return covered, v, pieces

    def step(self, dt: float) -> Pose:
        """Advance ``dt`` (>= 0) seconds and return the pose; overflowing steps change nothing."""
        dt = as_real(dt, "dt")
        if dt < 0.0:
            raise ValueError(f"`dt` must be at least 0, got {dt!r}")
        if not math.isfinite(self._time + dt):
            raise ValueError(f"`dt` {dt!r} takes the follower's time past the largest float")
        moving = self._profile is None and not self._finished
        covered, velocity, pieces = self._advance(dt) if moving else (0.0, self._velocity, [])
        travelled, low = _accumulate(self._distance, self._low, covered)
        if not (math.isfinite(travelled) and math.isfinite(velocity)):
            raise ValueError(
                f"the step overflows float64: `speed` {self._target!r}, `max_acceleration` "
                f"{self._acceleration!r} and `dt` {dt!r} move beyond the largest float; take "
                "smaller steps or lower the speed"
            )
        start = self._time
        self._time, self._time_low = _accumulate(start, self._time_low, dt)
        if not moving:
            return self.pose() if self._profile is None else self._step_profile()
        lap = _last_crossing(self._length, self._distance, pieces) if self._mode == "loop" else None
        self._last_lap_time = self._last_lap_time if lap is None else start + lap
        end, slack = (self._length if covered > 0.0 else 0.0), 4 * ulp(self._length)
        # steps rounded once each, summed with compensation: a few ulp from the end is the end
        reached = self._mode == "once" and covered != 0.0 and abs(travelled - end) <= slack
        self._velocity = velocity
        if self._place(end if reached else travelled, low) or reached:
            self._velocity, self._finished = 0.0, True
        return self.pose()

    def _step_profile(self) -> Pose:
        profile = self._profile
        assert profile is not None
        elapsed, duration = self._time, profile.duration
        backwards = False
        if self._mode == "loop":
            elapsed %= duration
        elif self._mode == "once":
            # the clock, a compensated sum of steps each off by half an ulp of itself, is within
            # 2 ulp of the time meant: within 4 ulp the end is reached
            self._finished = elapsed >= duration - 4 * ulp(duration)
            elapsed = duration if self._finished else elapsed
        else:  # ping-pong: the profile's time runs forth and back (exact remainder, as _place)
            elapsed = math.fmod(elapsed, 2.0 * duration)
            backwards, elapsed = elapsed > duration, min(elapsed, 2.0 * duration - elapsed)
        moment = profile.start + elapsed
        along = float(profile(moment))
        self._velocity = float(profile(moment, nu=1)) * (-1.0 if backwards else 1.0)
        self._facing = -1.0 if backwards else 1.0
        distance = along % self._length if self._table.spline.closed else along
        self._distance = min(max(distance, 0.0), self._length)
        return self.pose()

    def pose(self) -> Pose:
        """Position, and orientation (scalar-first): the frames' (3D), a yaw by `heading` (2D).

        None on other paths. After a ping-pong turn it faces back (half a turn about the body's
        up axis); a negative speed reverses without turning.
        """
        d, frames = self._distance, self.frames
        position = self._table.sample_by_distance(d)
        if frames is not None:
            orientation = frames.orientation_by_distance(d)
            if self._facing < 0.0:
                up = frames.body_axes[:, 1]
                orientation = multiply(orientation, np.concatenate([[0.0], up]))
            return Pose(position, orientation)
        if self._table.spline.dim == 2:
            half = 0.5 * self.heading
            return Pose(position, np.array([math.cos(half), 0.0, 0.0, math.sin(half)]))
        return Pose(position, None)

    def follow(self, point: npt.ArrayLike) -> Pose:
        """Move to the nearest place to ``point`` within ``window`` of `distance`, either way.

        So at a crossing it keeps to its own branch; a point that runs ahead is caught up with
        over the next calls. See :meth:`hermite.ArcLengthTable.closest_distance`.
        """
        target = as_float_array(point, "point")
        dim = self._table.spline.dim
        if target.shape != (dim,):
            raise ValueError(f"`point` must have shape ({dim},), got {target.shape}")
        d, length = self._distance, self._length
        near = float(self._table.closest_distance(target, near=d, window=self._window))
        if self._mode == "loop" and self._table.spline.closed and abs(near - d) > length / 2:
            near += length if near < d else -length  # the short way, over the lap line
        self._place(near)
        return self.pose()

    def __repr__(self) -> str:
        source = f"profile={self._profile!r}" if self._profile else f"speed={self._target!r}"
        where = f"mode={self._mode!r}, distance={self._distance!r}"
        return f"Follower({self._table!r}, {source}, {where})"
