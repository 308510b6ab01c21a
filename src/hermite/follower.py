"""Followers: objects that move along a path by speed or by a timed profile, frame by frame.

A :class:`Follower` keeps one number of state that matters, its distance along an
:class:`~hermite.ArcLengthTable`, and advances it exactly: ``step(dt)`` moves it by the integral
of its velocity over ``dt`` (``speed * dt`` at constant speed), so the distance covered per
frame does not depend on how unevenly the curve's parameter runs. At the ends it stops
(``"once"``), wraps (``"loop"``) or turns back (``"ping_pong"``). Its velocity can approach a
new speed under an acceleration limit, or follow a :class:`DistanceProfile`: distance keys at
given times, eased in and out, so the object reaches given places at given times.

``follow(point)`` moves a follower to the place on the path nearest a point (a character being
steered along a rail, say), searching only near where the follower already is, so it never
jumps to another part of a path that crosses or passes close to itself.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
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
        copy: FloatArray = self._distances.copy()
        return copy

    def _phase(
        self, time: npt.ArrayLike
    ) -> tuple[FloatArray, npt.NDArray[np.intp], FloatArray, FloatArray]:
        """Clamped times, the key interval of each, its length, and the fraction passed."""
        t: FloatArray = np.clip(as_float_array(time, "time"), self._times[0], self._times[-1])
        index = np.searchsorted(self._times, t, side="right") - 1
        j: npt.NDArray[np.intp] = np.clip(index, 0, self._times.size - 2)
        span: FloatArray = self._times[j + 1] - self._times[j]
        fraction: FloatArray = (t - self._times[j]) / span
        return t, j, span, fraction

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
        t, j, span, x = self._phase(raw)
        low, high = self._distances[j], self._distances[j + 1]
        if order == 0:
            if self._easing == "smooth":
                smooth: FloatArray = np.asarray(self._cubic(t), dtype=float)
                return smooth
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

    def __reduce__(
        self,
    ) -> tuple[Callable[..., DistanceProfile], tuple[FloatArray, FloatArray]]:
        # rebuilt from its keys (the scipy cubic inside does not pickle with protocols 0, 1),
        # the easing by keyword (no deprecation warning on loading)
        return (
            functools.partial(DistanceProfile, easing=self._easing),
            (self._times, self._distances),
        )

    def __repr__(self) -> str:
        return (
            f"DistanceProfile(keys={self._times.size}, duration={self.duration!r}, "
            f"easing={self._easing!r})"
        )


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
        Starting distance along the path.
    mode : {"loop", "once", "ping_pong"}
        At an end of the path: wrap round (seamless on a closed path, a jump back to the start
        on an open one), stop there, or turn back.
    max_acceleration : float, optional
        Largest change of velocity per second on the way to ``speed``; the follower starts at
        rest when given, at ``speed`` otherwise. Not with ``profile``.
    profile : DistanceProfile, optional
        Move by time instead: the distance at ``profile.start + elapsed`` (the modes repeat or
        reverse the profile's time).
    frames : FrameTable, optional
        Orientation frames of ``table`` for a 3D path; ``hermite.frame_table(table)`` by default,
        built when an orientation is first asked for.
    window : float, optional
        How far along the path :meth:`follow` searches from the current distance, either way;
        a tenth of the length by default.

    Examples
    --------
    >>> from hermite import ArcLengthTable, catmull_rom
    >>> path = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]))
    >>> walker = Follower(path, speed=2.0, mode="ping_pong")
    >>> position, heading = walker.step(0.5)
    >>> walker.distance, position, heading  # facing +X
    (1.0, array([1., 0.]), array([1., 0., 0., 0.]))
    >>> position, heading = walker.step(3.0)  # 6 more: to the end at 6 and back to 5
    >>> round(walker.distance, 9), walker.velocity, heading.round(12)  # facing -X
    (5.0, -2.0, array([ 0.,  0.,  0., -1.]))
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
        self._table = table
        self._length = table.length
        self._mode = check_choice(mode, "mode", MODES)
        if profile is not None:
            if not isinstance(profile, DistanceProfile):
                raise TypeError(
                    f"`profile` must be a DistanceProfile, got {type(profile).__name__}"
                )
            if speed is not None or max_acceleration is not None:
                raise ValueError(
                    "give `profile` or `speed` and `max_acceleration`, not both: a profile "
                    "sets the speed"
                )
        self._profile = profile
        self._target = 1.0 if speed is None else as_real(speed, "speed")
        self._acceleration: float | None = None
        if max_acceleration is not None:
            self._acceleration = as_real(max_acceleration, "max_acceleration")
            if not self._acceleration > 0.0:
                raise ValueError(f"`max_acceleration` must be positive, got {self._acceleration!r}")
        self.velocity = 0.0 if self._acceleration is not None else self._target
        self.distance = self._fold(as_real(distance, "distance"))[0]
        self.time = 0.0
        self.finished = False
        self._heading = 1.0  # +1 facing along the path, -1 facing back
        self._frames = self._check_frames(frames)  # None: frame_table(table) on first pose
        self._window = None if window is None else as_real(window, "window")
        if self._window is not None and not self._window > 0.0:
            raise ValueError(f"`window` must be positive, got {self._window!r}")

    def _check_frames(self, frames: FrameTable | None) -> FrameTable | None:
        if frames is None:
            return None
        if self._table.spline.dim != 3:
            raise ValueError("`frames` apply to 3D paths only")
        # frame_table(table) is built on an equal twin of the table (see frame_table)
        if not isinstance(frames, FrameTable) or (
            frames.table is not self._table and frames.table != self._table
        ):
            raise ValueError("`frames` must be a FrameTable built on `table`")
        return frames

    @property
    def frames(self) -> FrameTable | None:
        """The orientation frames of a 3D path (``frame_table(table)`` unless given); else None.

        Built on first use: a follower asked only for positions builds none.
        """
        if self._frames is None and self._table.spline.dim == 3:
            self._frames = frame_table(self._table)
        return self._frames

    # -- state -----------------------------------------------------------------------------

    table: ReadOnly[ArcLengthTable] = ReadOnly("The path.")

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
            self.velocity = self._target
        self.finished = False

    def _fold(self, travelled: float) -> tuple[float, bool, bool]:
        """A distance beyond the ends put back on the path: (distance, turned back, stopped).

        The result lies in ``[0, length]`` for every finite input, subnormals and values an ulp
        outside included, and ``-0.0`` becomes ``0.0``. Loops and ping-pong reduce by the exact
        remainder (``math.fmod``) on the period (``length``, or ``2 * length`` there and back),
        not by ``travelled - laps * length``, which loses everything for huge distances.
        """
        length = self._length
        if 0.0 <= travelled <= length:
            return travelled + 0.0, False, False
        if self._mode == "once":
            return min(max(travelled, 0.0), length), False, True
        period = length if self._mode == "loop" else 2.0 * length
        phase = math.fmod(travelled, period) + 0.0  # exact, in (-period, period); no -0.0
        if phase < 0.0:
            phase += period  # rounds to `period` when phase is a few ulps below 0
        if phase >= period:
            phase = 0.0
        if self._mode == "loop" or phase <= length:
            return phase, False, False
        # ping-pong on the way back: exact (Sterbenz), since length < phase < 2 * length
        return period - phase, True, False

    def _advance(self, dt: float) -> tuple[float, float]:
        """Distance covered in ``dt`` accelerating towards the target, and the velocity after."""
        v, target, limit = self.velocity, self._target * self._heading, self._acceleration
        if limit is None or v == target:
            return target * dt, target
        change = target - v
        ramp = abs(change) / limit  # time to reach the target
        push = math.copysign(limit, change)
        if ramp >= dt:
            return v * dt + 0.5 * push * dt * dt, v + push * dt
        return v * ramp + 0.5 * push * ramp * ramp + target * (dt - ramp), target

    def step(self, dt: float) -> Pose:
        """Advance ``dt`` seconds (``dt >= 0``) and return the new pose.

        A step whose motion overflows float64 raises ValueError naming ``speed``,
        ``max_acceleration`` and ``dt``, and leaves the follower as it was.
        """
        dt = as_real(dt, "dt")
        if dt < 0.0:
            raise ValueError(f"`dt` must be at least 0, got {dt!r}")
        if not math.isfinite(self.time + dt):
            raise ValueError(f"`dt` {dt!r} takes the follower's time past the largest float")
        if self._profile is not None:
            self.time += dt
            return self._step_profile()
        if self.finished:
            self.time += dt
            return self.pose()
        with np.errstate(over="ignore", invalid="ignore"):
            covered, velocity = self._advance(dt)
            travelled = self.distance + covered
        if not (math.isfinite(travelled) and math.isfinite(velocity)):
            raise ValueError(
                f"the step overflows float64: `speed` {self._target!r}, `max_acceleration` "
                f"{self._acceleration!r} and `dt` {dt!r} move beyond the largest float; take "
                "smaller steps or lower the speed"
            )
        distance, turned, stopped = self._fold(travelled)
        self.time += dt
        self.velocity = -velocity if turned else velocity
        if turned:
            self._heading = -self._heading
        if stopped:
            self.velocity = 0.0
            self.finished = True
        self.distance = distance
        return self.pose()

    def _step_profile(self) -> Pose:
        profile = self._profile
        assert profile is not None
        elapsed, duration = self.time, profile.duration
        backwards = False
        if self._mode == "loop":
            elapsed %= duration
        elif self._mode == "once":
            self.finished = elapsed >= duration
            elapsed = min(elapsed, duration)
        else:  # ping-pong: the profile's time runs forth and back (exact remainder, as _fold)
            elapsed = math.fmod(elapsed, 2.0 * duration)
            backwards = elapsed > duration
            if backwards:
                elapsed = 2.0 * duration - elapsed
        moment = profile.start + elapsed
        along = float(profile(moment))
        self.velocity = float(profile(moment, nu=1)) * (-1.0 if backwards else 1.0)
        self._heading = -1.0 if backwards else 1.0
        self.distance = along % self._length if self._table.spline.closed else along
        self.distance = min(max(self.distance, 0.0), self._length)
        return self.pose()

    def pose(self) -> Pose:
        """Position and orientation at the current distance.

        The orientation is a scalar-first quaternion: from the frames on a 3D path, a yaw about
        +Z on a 2D one, None otherwise. After a ping-pong turn it faces back along the path
        (half a turn about the body's up axis); a negative speed reverses without turning.
        """
        table, d = self._table, self.distance
        position = table.sample_by_distance(d)
        frames = self.frames
        if frames is not None:
            orientation = frames.orientation_by_distance(d)
            if self._heading < 0.0:
                up = frames.body_axes[:, 1]
                orientation = multiply(orientation, np.concatenate([[0.0], up]))
            return Pose(position, orientation)
        if table.spline.dim == 2:
            x, y = table.sample_by_distance(d, nu=1) * self._heading
            half = 0.5 * math.atan2(y, x)
            return Pose(position, np.array([math.cos(half), 0.0, 0.0, math.sin(half)]))
        return Pose(position, None)

    def follow(self, point: npt.ArrayLike) -> Pose:
        """Move to the place on the path nearest ``point``, searching near the current one.

        Only the stretch within ``window`` of the current distance (either way) is searched,
        see :meth:`hermite.ArcLengthTable.closest_distance`, so at a crossing the follower
        keeps to its own branch. A point that runs ahead faster than the window per call is
        caught up with over the next calls, never lost.
        """
        target = as_float_array(point, "point")
        dim = self._table.spline.dim
        if target.shape != (dim,):
            raise ValueError(f"`point` must have shape ({dim},), got {target.shape}")
        self.distance = float(
            self._table.closest_distance(target, near=self.distance, window=self._window)
        )
        return self.pose()

    def __repr__(self) -> str:
        source = f"profile={self._profile!r}" if self._profile else f"speed={self._target!r}"
        return (
            f"Follower({self._table!r}, {source}, mode={self._mode!r}, distance={self.distance!r})"
        )
