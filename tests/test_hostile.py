"""Reliability under hostile use (issue 18): bounded caches, no reference cycles, overflowing
motion, named errors for degenerate keys and knots, the hash contract, pickling with every
protocol, shared builds across threads, an unreadable numba cache and masked arrays.
"""

from __future__ import annotations

import gc
import json
import os
import pickle
import re
import shutil
import subprocess
import sys
import threading
import weakref
from pathlib import Path

import numpy as np
import pytest

import hermite
from hermite import (
    ArcLengthTable,
    DistanceProfile,
    EditablePath,
    Follower,
    FrameTable,
    HermiteSpline,
    catmull_rom,
    frame_table,
    orientation_by_distance,
)
from hermite._cache import MAX_DERIVED
from strategies import cached_tables

SQUARE = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.5], [4.0, 4.0, 1.0], [0.0, 4.0, 0.5]]


def loop3d():
    return ArcLengthTable(catmull_rom(SQUARE, closed=True))


# -- the derived caches are bounded, shared across threads and form no cycles ---------------


def test_frame_tables_per_table_are_bounded():
    table = ArcLengthTable(catmull_rom(SQUARE[:3]))
    ups = np.random.default_rng(0).normal(size=(60, 3)) + np.array([0.0, 0.0, 3.0])
    kept = []
    for up in ups:
        orientation_by_distance(table, 1.0, up=tuple(up))
        kept.append(len(table._memo))
    assert max(kept) == MAX_DERIVED
    # the most recent ones are the ones kept: asking again returns the same object
    assert frame_table(table, up=tuple(ups[-1])) is frame_table(table, up=tuple(ups[-1]))


def test_tables_per_spline_are_bounded():
    spline = catmull_rom([[0.0, 0.0], [3.0, 1.0], [4.0, 5.0]])
    for k in range(30):
        hermite.sample_by_distance(spline, 1.0, tolerance=1e-10 * (1 + k))
    assert len(cached_tables(spline)) == MAX_DERIVED


def test_dropping_the_last_reference_frees_a_spline_and_its_cached_table():
    spline = catmull_rom([[0.0, 0.0, 0.0], [3.0, 1.0, 0.0], [4.0, 5.0, 1.0]])
    hermite.sample_by_distance(spline, 1.0)
    hermite.closest_parameter(spline, [1.0, 1.0, 0.0])  # the box hierarchy is cached too
    table = ArcLengthTable(spline)
    frame_table(table)
    spline_ref, table_ref = weakref.ref(spline), weakref.ref(table)
    gc.disable()  # only reference counting: a cycle would keep them alive
    try:
        del spline, table
        assert spline_ref() is None
        assert table_ref() is None
    finally:
        gc.enable()


def test_cached_frames_are_built_on_an_equal_twin():
    table = loop3d()
    frames = frame_table(table)
    assert frames.table == table
    assert hash(frames.table) == hash(table)
    follower = Follower(table, frames=frames)  # a cached table's frames are accepted
    assert follower.frames is frames


def test_eight_threads_asking_for_frames_share_one_build():
    table = loop3d()
    barrier = threading.Barrier(8)
    results = [None] * 8

    def ask(k):
        barrier.wait()
        results[k] = frame_table(table)

    threads = [threading.Thread(target=ask, args=(k,)) for k in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(result is results[0] for result in results)


def test_followers_build_frames_only_when_asked_for_orientation():
    table = loop3d()
    follower = Follower(table, speed=2.0)
    follower.distance = 1.0
    follower.table.sample_by_distance(follower.distance)
    assert len(table._memo) == 0  # construction and stepping need no frames
    _, orientation = follower.step(0.1)  # a pose asks for the orientation: now they are built
    assert len(table._memo) == 1
    np.testing.assert_allclose(
        orientation, frame_table(table).orientation_by_distance(follower.distance), atol=1e-15
    )


# -- motion that overflows is refused up front and changes nothing -------------------------


@pytest.mark.parametrize("mode", ["once", "loop", "ping_pong"])
def test_overflowing_steps_are_refused_by_name_and_leave_the_follower_unchanged(mode):
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 1.0], [4.0, 5.0]]))
    follower = Follower(table, speed=1e300, max_acceleration=1e300, mode=mode, distance=1.0)
    before = (follower.distance, follower.velocity, follower.time, follower.finished)
    with pytest.raises(ValueError, match=r"`speed`.*`max_acceleration`.*`dt`"):
        follower.step(1e10)
    assert (follower.distance, follower.velocity, follower.time, follower.finished) == before
    follower.time = 1.7e308
    with pytest.raises(ValueError, match="`dt`"):
        follower.step(1.7e308)
    assert np.isfinite(follower.distance)


def test_distance_profiles_refuse_overflowing_keys_by_name():
    with pytest.raises(ValueError, match=r"`times` span .* overflows"):
        DistanceProfile([-1e308, 1e308], [0.0, 1.0])
    close = re.escape("`times` 0.0 and 5e-324 are too close for `distances`")
    with pytest.raises(ValueError, match=close):
        DistanceProfile([0.0, 5e-324], [0.0, 1.0])
    profile = DistanceProfile([0.0, 5e-324], [0.0, 0.0])  # no motion: nothing overflows
    assert float(profile(0.0)) == 0.0


def test_subnormal_knot_spacing_is_named_as_such():
    subnormal = re.escape("too close together for alpha=1.0: a chord of 5e-324")
    with pytest.raises(ValueError, match=subnormal):
        catmull_rom([[0.0, 0.0], [5e-324, 0.0], [1.0, 0.0]], alpha=1.0)


# -- contracts ----------------------------------------------------------------------------


def test_equal_objects_hash_equal_across_signed_zeros():
    points = np.array([[0.0, 1.0], [2.0, 0.0], [3.0, 2.0]])
    negative = points.copy()
    negative[0, 0] = -0.0
    negative[1, 1] = -0.0
    a, b = catmull_rom(points), catmull_rom(negative)
    assert a == b
    assert hash(a) == hash(b)
    assert len({a, b}) == 1
    assert len({ArcLengthTable(a), ArcLengthTable(b)}) == 1


def _objects():
    table2 = ArcLengthTable(catmull_rom([[0.0, 0.0], [3.0, 1.0], [4.0, 5.0]]))
    profile = DistanceProfile([0.0, 1.0, 3.0], [0.0, 2.0, 2.5], easing="smoothstep")
    return {
        "HermiteSpline": table2.spline,
        "ArcLengthTable": table2,
        "FrameTable": FrameTable(loop3d()),
        "EditablePath": EditablePath([[0.0, 0.0], [2.0, 0.0], [4.0, 1.0]]).move(1, [2.0, 1.0]),
        "DistanceProfile": profile,
        "Follower": Follower(table2, profile=profile, mode="ping_pong"),
    }


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
@pytest.mark.parametrize("name", sorted(_objects()))
def test_every_public_object_pickles_with_every_protocol(name, protocol):
    original = _objects()[name]
    copy = pickle.loads(pickle.dumps(original, protocol=protocol))
    assert type(copy) is type(original)
    if name == "EditablePath":
        assert copy.changed_segments == original.changed_segments
        np.testing.assert_array_equal(copy.points, original.points)
        assert copy.table == original.table
    elif name == "DistanceProfile":
        t = np.linspace(-1.0, 4.0, 11)
        np.testing.assert_array_equal(copy(t), original(t))
    elif name == "Follower":
        copy.step(1.7)
        original.step(1.7)
        assert copy.distance == original.distance
    elif name == "FrameTable":
        np.testing.assert_array_equal(
            copy.orientation_by_distance([0.0, 3.0]), original.orientation_by_distance([0.0, 3.0])
        )
    else:
        assert copy == original


def test_closed_editable_paths_keep_at_least_two_points_one_rule():
    path = EditablePath([[0.0, 0.0], [2.0, 0.0], [1.0, 2.0]], closed=True)
    smaller = path.remove(1)
    assert len(smaller.points) == 2
    rebuilt = catmull_rom(smaller.points, alpha=0.5, closed=True)
    np.testing.assert_array_equal(smaller.spline.coefficients, rebuilt.coefficients)
    with pytest.raises(ValueError, match="too few"):
        smaller.remove(0)
    assert len(EditablePath([[0.0, 0.0], [2.0, 0.0]], closed=True).points) == 2


@pytest.mark.parametrize(
    "call",
    [
        lambda m: HermiteSpline(m, m),
        lambda m: catmull_rom(m),
        lambda m: ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 1.0]])).sample_by_distance(m[0]),
        lambda m: catmull_rom([[0.0, 0.0], [1.0, 1.0]])(m[0]),
        lambda m: Follower(ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 1.0]]))).follow(m[0]),
    ],
)
def test_masked_arrays_are_refused_by_name(call):
    masked = np.ma.masked_array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.5]], mask=[[0, 0], [1, 0], [0, 0]])
    with pytest.raises(TypeError, match=r"is a masked array.*\.filled.*\.compressed"):
        call(masked)


def test_a_masked_scalar_is_refused_by_name():
    follower = Follower(ArcLengthTable(catmull_rom([[0.0, 0.0], [1.0, 1.0]])))
    with pytest.raises(TypeError, match="`dt` is a masked array"):
        follower.step(np.ma.masked_array(0.1, mask=True))


# -- an unreadable numba cache --------------------------------------------------------------


@pytest.mark.skipif(
    os.environ.get("NUMBA_DISABLE_JIT", "0") != "0", reason="no kernels are compiled or cached"
)
def test_garbage_in_the_cache_index_falls_back_to_compiling_and_says_so_once(tmp_path):
    """Every .nbi file of a warm cache overwritten (text, random bytes, a truncated pickle)."""
    package = tmp_path / "site" / "hermite"
    shutil.copytree(
        Path(hermite.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__")
    )
    cache = tmp_path / "cache"
    env = {key: value for key, value in os.environ.items() if not key.startswith("NUMBA_CACHE")}
    env |= {"PYTHONPATH": str(package.parent), "NUMBA_CACHE_DIR": str(cache)}
    script = (
        "import json, warnings, hermite, hermite._jit as jit\n"
        "table = hermite.ArcLengthTable(hermite.catmull_rom([[0, 0], [3, 0], [3, 4]]))\n"
        "print(json.dumps([table.length, len(jit.cache_fallbacks)]))\n"
    )

    def run():
        completed = subprocess.run(
            [sys.executable, "-W", "always", "-c", script],
            env=env, capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert completed.returncode == 0, completed.stderr
        return json.loads(completed.stdout), completed.stderr

    (length, fallbacks), errors = run()  # fills the cache
    assert fallbacks == 0
    assert "unreadable" not in errors
    indexes = sorted(cache.rglob("*.nbi"))
    assert indexes
    garbage = [b"garbage\n", bytes(range(256)), pickle.dumps((1, 2, 3))[:5]]
    for k, index in enumerate(indexes):
        index.write_bytes(garbage[k % len(garbage)])
    (again, fallbacks), errors = run()
    assert again == length
    assert fallbacks > 0
    assert "Traceback" not in errors
    assert errors.count("numba's cache is unreadable") == 1
