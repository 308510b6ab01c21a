"""Followers: exact distance per step, the end modes, acceleration, timed profiles, follow()."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.interpolate import PchipInterpolator

from hermite import (
    ArcLengthTable,
    FrameTable,
    HermiteSpline,
    catmull_rom,
    orientation_by_distance,
    quaternion,
)
from hermite.follower import DistanceProfile, Follower

UNEVEN = [[0.0, 0.0], [0.3, 0.1], [4.0, 0.5], [4.5, 3.0], [4.6, 3.1], [9.0, 6.0]]


def true_distance(spline, u):
    """s(u) by quadrature of |P'|, segment by segment."""

    def speed(x):
        return float(np.linalg.norm(spline(x, nu=1)))

    whole = min(int(np.floor(u)), spline.n_segments - 1)
    total = sum(quad(speed, i, i + 1, epsabs=1e-13, epsrel=1e-13)[0] for i in range(whole))
    return total + quad(speed, whole, u, epsabs=1e-13, epsrel=1e-13)[0]


def test_distance_per_step_is_speed_times_dt_on_an_uneven_curve():
    table = ArcLengthTable(catmull_rom(UNEVEN, alpha=0.0), tolerance=1e-12)
    follower = Follower(table, speed=3.0, mode="once")
    dt = 1.0 / 60.0
    previous = true_distance(table.spline, float(table.param_at(follower.distance)))
    steps = []
    for _ in range(120):
        follower.step(dt)
        now = true_distance(table.spline, float(table.param_at(follower.distance)))
        steps.append(now - previous)
        previous = now
    np.testing.assert_allclose(steps, 3.0 * dt, rtol=0, atol=2e-12 * table.length)
    # while uniform steps of the parameter cover very unequal distances on this curve
    u = np.linspace(0, table.spline.n_segments, 121)
    chords = np.linalg.norm(np.diff(table.spline(u), axis=0), axis=1)
    assert chords.max() > 5 * chords.min()


def test_once_stops_at_the_end():
    table = ArcLengthTable(catmull_rom(UNEVEN))
    follower = Follower(table, speed=4.0, mode="once")
    while not follower.finished:
        position, _ = follower.step(0.25)
    assert follower.distance == table.length
    assert follower.velocity == 0.0
    np.testing.assert_allclose(position, UNEVEN[-1], atol=1e-12)
    assert follower.step(1.0).position.tolist() == position.tolist()
    follower.speed = -4.0  # a new speed sets it going again, backwards
    follower.step(0.5)
    assert follower.distance == pytest.approx(table.length - 2.0, abs=1e-12)


def test_loop_wraps_exactly():
    table = ArcLengthTable(catmull_rom(UNEVEN))
    length = table.length
    follower = Follower(table, speed=5.0, distance=length - 1.0)
    follower.step(0.5)  # 2.5 along: 1 to the end, 1.5 from the start
    assert follower.distance == pytest.approx(1.5, abs=1e-12)
    np.testing.assert_allclose(follower.pose().position, table.sample_by_distance(1.5))


def test_loop_on_a_closed_path_is_seamless():
    angles = np.linspace(0, 2 * np.pi, 7, endpoint=False)
    table = ArcLengthTable(
        catmull_rom(np.column_stack([np.cos(angles), np.sin(angles)]), closed=True)
    )
    follower = Follower(table, speed=2.0, distance=table.length - 0.05)
    positions = np.array([follower.step(0.01).position for _ in range(10)])
    gaps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    np.testing.assert_allclose(gaps, 0.02, rtol=1e-3)  # chords of 0.02 arcs on a unit-ish loop


def test_ping_pong_turns_back_at_both_ends_and_faces_the_way_it_goes():
    path = catmull_rom([[0.0, 0.0, 0.0], [3.0, 1.0, 0.0], [5.0, 4.0, 1.0]])
    table = ArcLengthTable(path)
    length = table.length
    follower = Follower(table, speed=2.0, distance=length - 0.5, mode="ping_pong")
    follower.step(1.0)  # 0.5 to the end, then 1.5 back
    assert follower.distance == pytest.approx(length - 1.5, abs=1e-12)
    assert follower.velocity == -2.0
    _, orientation = follower.pose()
    forward = quaternion.rotate(orientation, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(
        forward, -table.sample_by_distance(follower.distance, nu=1), atol=1e-9
    )
    up = quaternion.rotate(orientation, [0.0, 0.0, 1.0])
    frame_up = quaternion.rotate(orientation_by_distance(table, follower.distance), [0, 0, 1.0])
    np.testing.assert_allclose(up, frame_up, atol=1e-12)  # turned about the up axis
    # and back at the start it turns forward again
    follower.step((length - 1.5) / 2.0 + 0.25)
    assert follower.distance == pytest.approx(0.5, abs=1e-9)
    assert follower.velocity == 2.0
    forward = quaternion.rotate(follower.pose().orientation, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(forward, table.sample_by_distance(0.5, nu=1), atol=1e-9)


def test_ping_pong_over_many_lengths_in_one_step():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [10.0, 0.0]]))
    follower = Follower(table, speed=1.0, distance=2.0, mode="ping_pong")
    follower.step(35.0)  # 37: 10 out, 10 back, 10 out, then 7 back -> at 3 going back
    assert follower.distance == pytest.approx(3.0, abs=1e-9)
    assert follower.velocity == -1.0


@pytest.mark.parametrize("dt", [0.5, 0.1, 0.037])
def test_acceleration_limit_integrates_exactly(dt):
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [100.0, 0.0]]))
    follower = Follower(table, speed=6.0, max_acceleration=2.0, mode="once")
    assert follower.velocity == 0.0
    elapsed = 0.0
    for _ in range(round(5.0 / dt)):
        follower.step(dt)
        elapsed += dt
        ramp = min(elapsed, 3.0)  # 3 s to reach 6 at 2 per second squared
        expected = 0.5 * 2.0 * ramp**2 + 6.0 * (elapsed - ramp)
        assert follower.distance == pytest.approx(expected, abs=1e-9)
        assert follower.velocity <= 6.0
    # slowing down to a stop under the same limit
    follower.speed = 0.0
    before = follower.distance
    follower.step(4.0)
    assert follower.velocity == 0.0
    assert follower.distance == pytest.approx(before + 9.0, abs=1e-9)  # 6^2 / (2 * 2)


def test_two_dimensional_yaw_faces_the_tangent():
    table = ArcLengthTable(catmull_rom(UNEVEN))
    follower = Follower(table, speed=1.0)
    for _ in range(20):
        _, orientation = follower.step(0.3)
        forward = quaternion.rotate(orientation, [1.0, 0.0, 0.0])
        tangent = table.sample_by_distance(follower.distance, nu=1)
        np.testing.assert_allclose(forward[:2], tangent, atol=1e-12)
        assert forward[2] == 0.0


def test_three_dimensional_orientation_is_the_frames():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [3.0, 1.0, 0.0], [5.0, 4.0, 1.0]]))
    frames = FrameTable(table, mode="up_vector")
    follower = Follower(table, speed=1.5, frames=frames)
    _, orientation = follower.step(1.0)
    np.testing.assert_array_equal(orientation, frames.orientation_by_distance(1.5))
    assert Follower(table).pose().orientation is not None
    assert Follower(ArcLengthTable(catmull_rom([[0.0], [1.0]]))).pose().orientation is None


def test_follow_keeps_to_its_branch_through_a_self_crossing():
    s = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    eight = ArcLengthTable(
        catmull_rom(np.column_stack([np.sin(s), np.sin(s) * np.cos(s)]), closed=True)
    )
    follower = Follower(eight, window=0.3)
    walk = np.linspace(0.0, eight.length, 300, endpoint=False)
    along = eight.sample_by_distance(walk)
    tangent = eight.sample_by_distance(walk, nu=1)
    sideways = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    targets = along + 0.05 * sideways  # a character walking just beside the rail
    jumped = 0
    for target, expected in zip(targets, walk, strict=True):
        follower.follow(target)
        gap = (follower.distance - expected + eight.length / 2) % eight.length - eight.length / 2
        assert abs(gap) < 0.02
        globally = float(eight.closest_distance(target))
        other = (globally - expected + eight.length / 2) % eight.length - eight.length / 2
        jumped += abs(other) > 0.5
    assert jumped > 0  # the unwarmed search does jump to the other branch near the crossing


def test_follow_catches_up_with_a_point_that_runs_ahead():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]]))
    follower = Follower(table, window=1.0)
    reached = []
    for _ in range(12):
        follower.follow([9.0, 0.5])
        reached.append(follower.distance)
    # a window's length per call, then there
    np.testing.assert_allclose(reached[:8], np.arange(1.0, 9.0), atol=1e-9)
    np.testing.assert_allclose(reached[8:], 9.0, atol=1e-9)


@pytest.mark.parametrize("easing", ["smooth", "smoothstep", "linear"])
def test_profile_arrives_at_every_key_at_its_time(easing):
    times = [0.0, 1.0, 2.5, 4.0]
    distances = [0.0, 3.0, 4.0, 9.0]
    profile = DistanceProfile(times, distances, easing=easing)
    np.testing.assert_allclose(profile(times), distances, atol=1e-12)
    t = np.linspace(0.0, 4.0, 801)
    d = profile(t)
    assert np.all(np.diff(d) >= -1e-12)  # increasing keys: never moves backwards
    assert np.all(d <= 9.0 + 1e-12)
    # the speed is the derivative of the distance (away from keys, where "linear" has a kink)
    away = np.min(np.abs(t[:, None] - np.array(times)), axis=1) > 0.011
    np.testing.assert_allclose(profile(t[away], nu=1), np.gradient(d, t)[away], atol=0.05)
    if easing != "linear":
        assert profile(0.0, nu=1) == 0.0
        assert profile(4.0, nu=1) == pytest.approx(0.0, abs=1e-12)
    if easing == "smoothstep":
        np.testing.assert_allclose(profile(times, nu=1), 0.0, atol=1e-12)
    if easing == "smooth":
        assert profile(1.0, nu=1) > 0.5  # passes the middle keys without stopping


PROFILE_TIMES = np.array([0.0, 1.0, 2.5, 4.0])
PROFILE_DISTANCES = np.array([0.0, 3.0, 4.0, 9.0])


def closed_form_acceleration(easing, t):
    """d2/dt2 of the profile inside the keys, written out per easing from its definition."""
    j = np.clip(np.searchsorted(PROFILE_TIMES, t, side="right") - 1, 0, PROFILE_TIMES.size - 2)
    t0, h = PROFILE_TIMES[j], np.diff(PROFILE_TIMES)[j]
    p0, p1 = PROFILE_DISTANCES[j], PROFILE_DISTANCES[j + 1]
    x = (t - t0) / h
    if easing == "linear":  # p0 + (p1 - p0) x: no acceleration
        return np.zeros_like(t)
    if easing == "smoothstep":  # p0 + (p1 - p0)(3x^2 - 2x^3), x'' = 0, x' = 1/h
        return (p1 - p0) * (6.0 - 12.0 * x) / h**2
    # smooth: the Hermite cubic on the PCHIP slopes, at rest at both ends; its second
    # derivative from h00'' = 12x - 6, h10'' = 6x - 4, h01'' = 6 - 12x, h11'' = 6x - 2
    slopes = PchipInterpolator(PROFILE_TIMES, PROFILE_DISTANCES).derivative()(PROFILE_TIMES)
    slopes[[0, -1]] = 0.0
    m0, m1 = slopes[j], slopes[j + 1]
    return (
        (12 * x - 6) * p0 + (6 * x - 4) * h * m0 + (6 - 12 * x) * p1 + (6 * x - 2) * h * m1
    ) / h**2


@pytest.mark.parametrize("easing", ["smooth", "smoothstep", "linear"])
def test_profile_acceleration_is_the_closed_form_and_the_derivative_of_the_speed(easing):
    profile = DistanceProfile(PROFILE_TIMES, PROFILE_DISTANCES, easing=easing)
    t = np.linspace(-1.0, 5.0, 1201)
    inside = (t >= 0.0) & (t <= 4.0)
    acceleration = profile(t, nu=2)
    assert acceleration.shape == t.shape
    # the closed form: linear in t between keys, O(10) coefficients, a few roundings
    np.testing.assert_allclose(
        acceleration[inside], closed_form_acceleration(easing, t[inside]), rtol=0, atol=1e-12
    )
    np.testing.assert_array_equal(acceleration[~inside], 0.0)  # at rest outside the keys
    # a central difference of the speed, away from the keys (where the acceleration jumps):
    # the speed is at most quadratic between keys, so the difference is exact but for
    # rounding, about eps |speed| / h ~ 1e-11
    h = 1e-4
    away = np.min(np.abs(t[:, None] - PROFILE_TIMES), axis=1) > 2 * h
    away &= inside
    central = (profile(t[away] + h, nu=1) - profile(t[away] - h, nu=1)) / (2 * h)
    np.testing.assert_allclose(acceleration[away], central, rtol=0, atol=1e-9)
    # at a key, the limit from the interval after it (before it, at the last key); the jerk
    # is below 100 here, so 1e-9 away the acceleration moves by less than 1e-7
    for key in PROFILE_TIMES[:-1]:
        assert profile(key, nu=2) == pytest.approx(profile(key + 1e-9, nu=2), abs=1e-6)
    last = PROFILE_TIMES[-1]
    assert profile(last, nu=2) == pytest.approx(profile(last - 1e-9, nu=2), abs=1e-6)


def test_profile_derivative_orders_and_shapes():
    profile = DistanceProfile(PROFILE_TIMES, PROFILE_DISTANCES, easing="smoothstep")
    t = np.array([[0.25, 1.0], [3.0, 7.0]])
    for nu in (0, 1, 2):
        assert profile(t, nu=nu).shape == (2, 2)
        assert np.shape(profile(0.5, nu=nu)) == ()
    np.testing.assert_array_equal(profile(t, nu=0), profile(t))
    # smoothstep by hand on [0, 1]: 3 x^2 - 2 x^3 of 3, at x = 1/4: 3 (3/16 - 2/64) = 15/32
    assert profile(0.25) == pytest.approx(3 * (3 / 16 - 2 / 64), abs=1e-15)
    assert profile(0.25, nu=1) == pytest.approx(3 * 6 * 0.25 * 0.75, abs=1e-15)
    assert profile(0.25, nu=2) == pytest.approx(3 * (6 - 12 * 0.25), abs=1e-15)
    for nu, error in ((3, ValueError), (-1, ValueError), (1.0, TypeError), (True, TypeError)):
        with pytest.raises(error, match="`nu`"):
            profile(0.5, nu=nu)


def test_follower_on_a_profile_reaches_places_at_times():
    table = ArcLengthTable(catmull_rom(UNEVEN))
    keys = [0.0, 0.4 * table.length, table.length]
    profile = DistanceProfile([0.0, 2.0, 5.0], keys)
    follower = Follower(table, profile=profile, mode="once")
    for _ in range(20):
        follower.step(0.1)
    assert follower.distance == pytest.approx(keys[1], abs=1e-12)
    for _ in range(40):
        follower.step(0.1)
    assert follower.finished
    assert follower.distance == pytest.approx(table.length, abs=1e-12)


def test_profile_loop_and_ping_pong_modes():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [10.0, 0.0]]))
    profile = DistanceProfile([0.0, 4.0], [0.0, 8.0], easing="linear")
    looped = Follower(table, profile=profile, mode="loop")
    looped.step(5.0)  # one second into the second run
    assert looped.distance == pytest.approx(2.0)
    bounced = Follower(table, profile=profile, mode="ping_pong")
    bounced.step(5.0)  # the profile played backwards for one second
    assert bounced.distance == pytest.approx(6.0)
    assert bounced.velocity == pytest.approx(-2.0)


def test_bad_arguments_are_refused_by_name():
    table = ArcLengthTable(catmull_rom(UNEVEN))
    with pytest.raises(TypeError, match="`table` must be an ArcLengthTable"):
        Follower(table.spline)
    with pytest.raises(ValueError, match="`mode` must be one of"):
        Follower(table, mode="bounce")
    with pytest.raises(ValueError, match="`dt` must be at least 0"):
        Follower(table).step(-0.1)
    with pytest.raises(ValueError, match="`dt` must be finite"):
        Follower(table).step(np.nan)
    with pytest.raises(ValueError, match="`max_acceleration` must be positive"):
        Follower(table, max_acceleration=0.0)
    profile = DistanceProfile([0.0, 1.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="give `profile` or `speed`"):
        Follower(table, speed=2.0, profile=profile)
    with pytest.raises(TypeError, match="`profile` must be a DistanceProfile"):
        Follower(table, profile=[0.0, 1.0])
    with pytest.raises(ValueError, match="takes its speed from the profile"):
        Follower(table, profile=profile).speed = 3.0
    with pytest.raises(ValueError, match="`frames` apply to 3D paths only"):
        Follower(table, frames=object())
    path3 = ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]))
    other = FrameTable(ArcLengthTable(catmull_rom([[0.0, 0.0, 0.0], [2.0, 1.0, 0.0]])))
    with pytest.raises(ValueError, match="`frames` must be a FrameTable built on `table`"):
        Follower(path3, frames=other)
    with pytest.raises(ValueError, match="`times` must increase strictly"):
        DistanceProfile([0.0, 0.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="`times` and `distances` must be two equally long"):
        DistanceProfile([0.0], [0.0])
    with pytest.raises(ValueError, match="`easing` must be one of"):
        DistanceProfile([0.0, 1.0], [0.0, 1.0], easing="bouncy")
    with pytest.raises(ValueError, match="`distances` must be finite"):
        DistanceProfile([0.0, 1.0], [0.0, np.inf])


# -- stored distances stay on the path for every input (issue 11: the flaky fuzz case) ---------

EDGE_DISTANCES = [-5e-324, 5e-324, -0.0, 0.0, -1e-300, -1e-13, 1e-13]


def _nudged(length):
    """Distances at and a few ulps either side of both ends."""
    near_end = [float(np.nextafter(length, sign * np.inf)) for sign in (-1.0, 1.0)]
    beyond = [length + k * float(np.spacing(length)) for k in (2, 3, -2)]
    return [length, *near_end, *beyond]


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("mode", ["once", "loop", "ping_pong"])
def test_every_stored_distance_stays_in_range(mode, closed):
    spline = (
        catmull_rom([[0.0, 0.0], [3.0, 1.0], [4.0, 5.0]], closed=True)
        if closed
        else HermiteSpline([[0.0], [1000.0]], [[1000.0], [1000.0]])
    )
    table = ArcLengthTable(spline)
    length = table.length
    starts = EDGE_DISTANCES + _nudged(length) + [-length, 2 * length, -3.5 * length, 1e20, -1e20]
    for start in starts:
        for speed in (0.0, 1.0, -1.0, 5e-324, -5e-324, 1e6):
            follower = Follower(table, speed=speed, distance=start, mode=mode)
            assert 0.0 <= follower.distance <= length, (start, speed)
            assert math.copysign(1.0, follower.distance) == 1.0, (start, speed)  # no -0.0
            for dt in (0.0, 5e-324, 1e-3, 0.7, 1e15):
                follower.step(dt)
                assert 0.0 <= follower.distance <= length, (start, speed, dt)


def test_the_subnormal_ping_pong_case_from_the_fuzz_suite():
    table = ArcLengthTable(HermiteSpline([[0.0], [1000.0]], [[1000.0], [1000.0]]))
    follower = Follower(table, distance=-5e-324, mode="ping_pong")
    follower.step(0.0)
    assert follower.distance == 0.0


@pytest.mark.parametrize("mode", ["loop", "ping_pong"])
def test_huge_steps_reduce_exactly(mode):
    """One step of 5e20 on a closed path: the exact remainder, not travelled - laps * length."""
    from fractions import Fraction

    table = ArcLengthTable(
        catmull_rom([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], closed=True)
    )
    length = table.length
    follower = Follower(table, speed=5.0, mode=mode)
    follower.step(1e20)
    period = Fraction(length) * (1 if mode == "loop" else 2)
    phase = Fraction(5e20) % period  # 5.0 * 1e20 is exact in float64
    exact = phase if phase <= Fraction(length) else period - phase
    assert 0.0 <= follower.distance <= length
    assert abs(Fraction(follower.distance) - exact) <= 2 * Fraction(float(np.spacing(length)))
    assert (follower.velocity < 0.0) == (mode == "ping_pong" and phase > Fraction(length))


# -- deprecated spellings (until hermite 0.3) ------------------------------------------------


@pytest.mark.parametrize("easing", ["smooth", "smoothstep", "linear"])
def test_profile_speed_is_deprecated_and_answers_as_nu_1(easing):
    profile = DistanceProfile(PROFILE_TIMES, PROFILE_DISTANCES, easing=easing)
    t = np.linspace(-1.0, 5.0, 61)
    with pytest.warns(DeprecationWarning, match=r"DistanceProfile\.speed\(time\)") as caught:
        old = profile.speed(t)
    assert caught[0].filename == __file__
    np.testing.assert_array_equal(old, profile(t, nu=1))


def test_profile_easing_by_position_is_deprecated():
    with pytest.warns(DeprecationWarning, match="passing easing to DistanceProfile by position"):
        old = DistanceProfile(PROFILE_TIMES, PROFILE_DISTANCES, "linear")
    new = DistanceProfile(PROFILE_TIMES, PROFILE_DISTANCES, easing="linear")
    assert repr(old) == repr(new)
    t = np.linspace(-1.0, 5.0, 61)
    for nu in (0, 1, 2):
        np.testing.assert_array_equal(old(t, nu=nu), new(t, nu=nu))


def test_profile_pickles_without_a_warning():
    profile = DistanceProfile(PROFILE_TIMES, PROFILE_DISTANCES, easing="smoothstep")
    copy = pickle.loads(pickle.dumps(profile))  # warnings are errors here
    assert repr(copy) == repr(profile)
    t = np.linspace(-1.0, 5.0, 61)
    np.testing.assert_array_equal(copy(t, nu=2), profile(t, nu=2))


# -- issue 17: state, laps, heading, finishing to rounding, one rule for distances outside --------

ANGLES = np.linspace(0.0, 2.0 * np.pi, 9, endpoint=False)
OVAL = np.column_stack([40.0 * np.cos(ANGLES), 25.0 * np.sin(ANGLES) + 3.0 * np.sin(3 * ANGLES)])


@pytest.fixture(scope="module")
def track():
    return ArcLengthTable(catmull_rom(OVAL, closed=True), tolerance=1e-12)


def lap_times(follower, frames, dt=1.0 / 60.0):
    """The follower's last_lap_time at every frame where its lap count went up."""
    times, laps = [], follower.laps
    for _ in range(frames):
        follower.step(dt)
        if follower.laps != laps:
            assert follower.laps == laps + 1
            laps = follower.laps
            times.append(follower.last_lap_time)
    return np.array(times)


@pytest.mark.parametrize("speed", [23.0, 37.3, 61.7])
def test_lap_times_at_constant_speed_are_length_over_speed(track, speed):
    length = track.length
    follower = Follower(track, speed=speed, distance=5.0)
    times = lap_times(follower, 60 * 90)
    assert times.size >= 9
    # the first crossing is (length - 5) / speed in, the rest one length / speed apart
    assert times[0] == pytest.approx((length - 5.0) / speed, rel=1e-12)
    np.testing.assert_allclose(np.diff(times), length / speed, rtol=1e-12, atol=0)
    # inside the frame, not at its end: the crossings are not multiples of 1/60
    frames = times * 60.0
    assert np.max(np.abs(frames - np.round(frames))) > 0.05
    assert follower.travelled == pytest.approx(5.0 + speed * follower.time, rel=1e-12)


def test_lap_times_of_an_accelerating_follower_are_the_kinematics(track):
    """From rest at 4 per second squared up to 30: s(t) = 2 t^2 for t <= 7.5, then 30 t - 112.5."""
    length = track.length
    follower = Follower(track, speed=30.0, max_acceleration=4.0)
    times = lap_times(follower, 60 * 60)

    def crossing(s):  # the time at which s(t) = s, from the closed form
        return math.sqrt(s / 2.0) if s <= 112.5 else 7.5 + (s - 112.5) / 30.0

    exact = np.array([crossing(k * length) for k in range(1, times.size + 1)])
    assert length > 112.5  # the first lap is crossed after the ramp; a short loop below
    np.testing.assert_allclose(times, exact, rtol=1e-12, atol=0)
    short = ArcLengthTable(catmull_rom(OVAL / 10.0, closed=True), tolerance=1e-12)
    on_the_ramp = Follower(short, speed=30.0, max_acceleration=4.0)
    times = lap_times(on_the_ramp, 60 * 5)
    ramp_laps = [k for k in range(1, times.size + 1) if k * short.length <= 112.5]
    assert len(ramp_laps) >= 2  # laps completed while still accelerating
    for k in ramp_laps:
        assert times[k - 1] == pytest.approx(crossing(k * short.length), rel=1e-12)


def test_a_lap_line_crossed_backwards(track):
    length = track.length
    backwards = Follower(track, speed=-10.0, distance=2.0)
    backwards.step(0.5)  # 5 back from 2: over the line at 0.2 s
    assert backwards.laps == -1
    assert backwards.last_lap_time == pytest.approx(0.2, rel=1e-12)
    assert backwards.distance == pytest.approx(length - 3.0, rel=1e-12)
    assert backwards.travelled == pytest.approx(-3.0, abs=1e-12)


def test_a_lap_line_turn_closed_form():
    """s(t) = 5 + 10 t - 20 t^2 on a loop of 6: out over the line at 6 and back, in one step."""
    loop = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 0.0]], closed=True))
    follower = Follower(loop, speed=10.0, max_acceleration=40.0, distance=5.0)
    follower.velocity = 10.0
    follower.speed = -10.0  # s(t) = 5 + 10 t - 20 t^2 until the velocity reaches -10 at 0.5 s
    follower.step(0.5)
    # s = 6 at 10 t - 20 t^2 = 1: t = (10 -+ sqrt(100 - 80)) / 40; out at the first, back at the
    # second; at 0.5 s it is at 5 again, one lap line crossed each way
    out, back = (10 - math.sqrt(20)) / 40, (10 + math.sqrt(20)) / 40
    assert follower.laps == 0
    assert follower.last_lap_time == pytest.approx(back, rel=1e-12)
    assert follower.distance == pytest.approx(5.0, abs=1e-12)
    follower = Follower(loop, speed=10.0, max_acceleration=40.0, distance=5.0)
    follower.velocity, follower.speed = 10.0, -10.0
    follower.step(0.2)  # out over the line, not yet back
    assert follower.laps == 1
    assert follower.last_lap_time == pytest.approx(out, rel=1e-12)


def test_many_laps_in_one_step_count_exactly():
    loop = ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], closed=True))
    length = loop.length
    follower = Follower(loop, speed=1000.0)
    follower.step(1.0)
    assert follower.laps == math.floor(1000.0 / length)
    assert follower.travelled == pytest.approx(1000.0, rel=1e-13)
    # the last crossing: laps * length covered at 1000 per second
    assert follower.last_lap_time == pytest.approx(follower.laps * length / 1000.0, rel=1e-12)
    huge = Follower(loop, distance=1e20)
    from fractions import Fraction

    assert huge.laps == int(Fraction(1e20) // Fraction(length))
    assert huge.travelled == pytest.approx(1e20, rel=1e-15)


def test_landing_on_the_line_counts_the_lap_then():
    loop = ArcLengthTable(catmull_rom([[0.0, 0.0], [2.0, 0.0]], closed=True))  # length 4
    length = loop.length
    follower = Follower(loop, speed=length / 2.0)
    follower.step(2.0)
    assert (follower.laps, follower.distance, follower.last_lap_time) == (1, 0.0, 2.0)
    follower.step(0.5)
    assert (follower.laps, follower.last_lap_time) == (1, 2.0)  # not counted twice
    assert Follower(loop, distance=length).distance == 0.0  # [0, length) in loop mode
    assert Follower(loop, distance=length).laps == 1


def test_setting_the_state_rejoins_and_is_checked(track):
    length = track.length
    car = Follower(track, speed=20.0, max_acceleration=5.0)
    for _ in range(600):
        car.step(1.0 / 60.0)
    laps = car.laps
    car.distance, car.velocity = 30.0, 0.0  # a crash: back on the track at 30, at rest
    assert (car.distance, car.velocity, car.laps) == (30.0, 0.0, laps)  # no lap crossed
    assert car.travelled == laps * length + 30.0
    car.step(1.0)  # from rest under 5 per s^2: 2.5 further, velocity 5
    assert car.distance == pytest.approx(32.5, abs=1e-12)
    assert car.velocity == pytest.approx(5.0, abs=1e-12)
    car.velocity = 25.0  # faster than the target: it slows down to 20 under the limit
    car.step(1.0)
    assert car.velocity == 20.0
    assert car.distance == pytest.approx(32.5 + 25.0 - 2.5, abs=1e-12)
    # without max_acceleration every step moves at speed, whatever velocity was set
    steady = Follower(track, speed=3.0)
    steady.velocity = 100.0
    steady.step(1.0)
    assert (steady.distance, steady.velocity) == (3.0, 3.0)
    # set past the line by the mode's rule: wraps, and counts
    car.distance = -1.0
    assert car.distance == pytest.approx(length - 1.0)
    assert car.laps == laps - 1
    car.distance = 2 * length + 1.0
    assert car.distance == pytest.approx(1.0)
    assert car.laps == laps + 1
    # a finished follower set back goes again; a profile follower is moved by its time
    once = Follower(track, speed=length, mode="once")
    once.step(1.0)
    assert once.finished
    assert once.distance == length
    once.distance = 10.0
    assert not once.finished
    once.step(0.1)
    assert once.distance == pytest.approx(10.0 + 0.1 * length)
    timed = Follower(track, profile=DistanceProfile([0.0, 4.0], [0.0, 40.0], easing="linear"))
    timed.time = 3.0
    timed.step(0.5)
    assert timed.distance == pytest.approx(35.0)
    for name, value, error in (("distance", np.nan, ValueError), ("velocity", "fast", TypeError)):
        with pytest.raises(error, match=f"`{name}`"):
            setattr(car, name, value)
    with pytest.raises(ValueError, match="`time`"):
        car.time = np.inf
    for name in ("finished", "laps", "last_lap_time"):
        with pytest.raises(AttributeError, match=f"`{name}` is read-only"):
            setattr(car, name, 1)


def test_follow_over_the_lap_line_counts_the_lap(track):
    length = track.length
    follower = Follower(track, distance=length - 1.0, window=5.0)
    follower.follow(track.sample_by_distance(1.0))
    assert follower.distance == pytest.approx(1.0, abs=1e-7)
    assert follower.laps == 1
    assert follower.travelled == pytest.approx(length + 1.0, abs=1e-7)
    follower.follow(track.sample_by_distance(length - 2.0))
    assert follower.laps == 0
    assert follower.travelled == pytest.approx(length - 2.0, abs=1e-7)


def test_heading_is_the_tangent_angle_and_the_quaternion_angle():
    table = ArcLengthTable(catmull_rom(UNEVEN))
    follower = Follower(table, speed=1.3, mode="ping_pong")
    turned = 0
    for _ in range(60):
        _, orientation = follower.step(0.5)
        tangent = table.sample_by_distance(follower.distance, nu=1) * np.sign(follower.velocity)
        expected = math.atan2(tangent[1], tangent[0])
        assert follower.heading == pytest.approx(expected, abs=1e-15)
        w, x, y, z = orientation
        assert (x, y) == (0.0, 0.0)
        quaternion_angle = 2.0 * math.atan2(z, w)
        gap = (follower.heading - quaternion_angle + math.pi) % (2 * math.pi) - math.pi
        assert abs(gap) < 4e-16
        assert -math.pi < follower.heading <= math.pi
        turned += follower.velocity < 0.0
    assert 0 < turned < 60  # both ways along the path
    # a closed form: a straight line from (0, 0) to (3, 4), and facing back along it
    line = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 4.0]]))
    assert Follower(line, distance=2.0).heading == pytest.approx(math.atan2(4.0, 3.0), abs=3e-16)
    back = Follower(line, distance=4.9, mode="ping_pong")
    back.step(0.2)  # turned at the end
    assert back.heading == pytest.approx(math.atan2(-4.0, -3.0), abs=1e-15)
    assert Follower(ArcLengthTable(catmull_rom([[1.0, 0.0], [-1.0, 0.0]]))).heading == math.pi


def test_finished_at_the_frame_that_reaches_the_end_of_a_profile():
    """Issue 17: 300 steps of 1/30 on a 10 s profile summed to 9.999999999999975 s: not done."""
    table = ArcLengthTable(catmull_rom(UNEVEN))
    length = table.length
    follower = Follower(table, profile=DistanceProfile([0, 10], [0, length]), mode="once")
    for frame in range(1, 301):
        follower.step(1 / 30)
        assert follower.finished == (frame == 300), frame
    assert follower.time == 10.0  # a compensated sum of the steps
    assert follower.distance == length
    # and not early: a frame short, or the clock set an ulp below a tolerance's worth (a linear
    # profile, whose distance is below the end there too: "smooth" is flat at its end, so 8 ulps
    # of time before it its distance rounds to the length or an ulp below, by machine)
    early = Follower(
        table, profile=DistanceProfile([0, 10], [0, length], easing="linear"), mode="once"
    )
    early.time = 10.0 - 8 * math.ulp(10.0)
    early.step(0.0)
    assert not early.finished
    assert early.distance < length
    flat = Follower(table, profile=DistanceProfile([0, 10], [0, length]), mode="once")
    flat.time = 10.0 - 8 * math.ulp(10.0)
    flat.step(0.0)
    assert not flat.finished


def test_finished_at_the_frame_that_reaches_the_end_by_speed():
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [10.0, 0.0]]))
    follower = Follower(table, speed=1.0, mode="once")
    for frame in range(1, 301):
        follower.step(1 / 30)
        assert follower.finished == (frame == 300), frame
    assert (follower.distance, follower.velocity) == (table.length, 0.0)
    back = Follower(table, speed=-1.0, distance=table.length, mode="once")
    for frame in range(1, 301):
        back.step(1 / 30)
        assert back.finished == (frame == 300), frame
    assert back.distance == 0.0


def test_distances_outside_the_path_follow_the_mode():
    """Issue 17: Follower(distance=-8) in loop mode started at length - 8, tables clamp to 0."""
    table = ArcLengthTable(catmull_rom(UNEVEN))
    length = table.length
    looped = Follower(table, distance=-8.0)
    assert looped.distance == pytest.approx(length - 8.0, abs=1e-12)
    assert (looped.laps, looped.travelled) == (-1, pytest.approx(-8.0, abs=1e-12))
    # the same place as running back 8 from 0
    ran = Follower(table, speed=-8.0)
    ran.step(1.0)
    assert ran.distance == pytest.approx(looped.distance, abs=1e-12)
    assert ran.laps == -1
    once = Follower(table, distance=-8.0, mode="once")
    assert once.distance == 0.0
    assert not once.finished
    np.testing.assert_array_equal(once.pose().position, table.sample_by_distance(-8.0))
    assert Follower(table, distance=length + 8.0, mode="once").distance == length
    bounced = Follower(table, speed=1.0, distance=-8.0, mode="ping_pong")
    assert bounced.distance == pytest.approx(8.0, abs=1e-12)
    assert bounced.velocity == -1.0  # reflected: facing back
    forward = table.sample_by_distance(bounced.distance, nu=1)
    assert bounced.heading == pytest.approx(math.atan2(-forward[1], -forward[0]), abs=1e-15)
    setter = Follower(table)
    setter.distance = -8.0  # the same rule when set
    assert (setter.distance, setter.laps) == (looped.distance, -1)


@given(
    speed=st.floats(-80.0, 80.0).filter(lambda v: abs(v) > 0.5),
    start=st.floats(-500.0, 500.0),
    steps=st.lists(st.floats(0.0, 0.5), min_size=1, max_size=60),
)
def test_laps_and_crossing_times_match_the_motion_at_constant_speed(track, speed, start, steps):
    """Against s(t) = start + speed t: the lap count is floor(s / length), and each step that
    crosses lines reports the time of the last one, inside the step."""
    length = track.length

    def off_the_lines(s):  # a distance on a lap line, to rounding, may count either way
        return abs(s / length - round(s / length)) > 1e-9

    follower = Follower(track, speed=speed, distance=start)
    if off_the_lines(start):
        assert follower.laps == math.floor(start / length)
    elapsed = 0.0
    for dt in steps:
        before = follower.laps
        follower.step(dt)
        elapsed += dt
        exact = start + speed * elapsed
        assert follower.travelled == pytest.approx(exact, abs=1e-9)
        if off_the_lines(exact):
            assert follower.laps == math.floor(exact / length)
        if follower.laps != before:
            # the last line passed: the highest going forwards, the lowest going back
            line = max(before, follower.laps) * length if speed > 0 else before * length
            crossed = (line - start) / speed
            assert follower.last_lap_time == pytest.approx(crossed, abs=1e-9)
            assert elapsed - dt - 1e-9 <= follower.last_lap_time <= elapsed + 1e-9
