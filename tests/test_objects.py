"""Immutable objects: pickling, equality, repr, and sharing one table between threads."""

from __future__ import annotations

import importlib
import json
import os
import pickle
import pkgutil
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numba
import numpy as np
import pytest
from numba.core.dispatcher import Dispatcher

import hermite
from hermite import ArcLengthTable, FrameTable, HermiteSpline, _jit, catmull_rom


def curve(closed=False, seed=4):
    return catmull_rom(np.random.default_rng(seed).uniform(0, 10, (7, 3)), closed=closed)


@pytest.mark.parametrize("closed", [False, True])
def test_splines_pickle_to_equal_read_only_splines(closed):
    spline = curve(closed)
    copy = pickle.loads(pickle.dumps(spline))
    assert copy == spline
    assert hash(copy) == hash(spline)
    assert copy is not spline
    assert not copy.points.flags.writeable
    assert not copy.coefficients.flags.writeable
    u = np.linspace(0, spline.n_segments, 11)
    np.testing.assert_array_equal(copy(u), spline(u))


def test_spline_equality_sees_every_field():
    spline = curve()
    points, tangents = spline.points.copy(), spline.segment_tangents.copy()
    assert HermiteSpline(points, tangents) == spline
    moved = points.copy()
    moved[2, 1] += 1e-12
    assert HermiteSpline(moved, tangents) != spline
    assert HermiteSpline(points, tangents, out_of_range="extrapolate") != spline
    assert spline != "a spline"


@pytest.mark.parametrize("options", [{}, {"samples_per_segment": 8}, {"out_of_range": "error"}])
def test_tables_pickle_to_equal_tables(options):
    table = ArcLengthTable(curve(), **options)
    copy = pickle.loads(pickle.dumps(table))
    assert copy == table
    assert hash(copy) == hash(table)
    d = np.linspace(0, table.length, 17)
    np.testing.assert_array_equal(copy.sample_by_distance(d), table.sample_by_distance(d))
    assert copy.max_error == table.max_error
    assert ArcLengthTable(curve(), tolerance=1e-6) != ArcLengthTable(curve())


def test_frame_tables_pickle_with_their_options():
    table = ArcLengthTable(curve(closed=True))
    frames = FrameTable(table, mode="up_vector", roll=([0.0, 3.0], [0.2, -0.1]))
    copy = pickle.loads(pickle.dumps(frames))
    d = np.linspace(0, table.length, 13)
    np.testing.assert_array_equal(
        copy.orientation_by_distance(d), frames.orientation_by_distance(d)
    )
    assert copy.mode == "up_vector"


def test_reprs_are_readable():
    table = ArcLengthTable(curve())
    assert repr(table.spline) == "HermiteSpline(n_points=7, dim=3, n_segments=6, closed=False)"
    assert repr(table).startswith("ArcLengthTable(HermiteSpline(n_points=7")
    assert "tolerance=1e-10" in repr(table)
    assert repr(FrameTable(table)).startswith("FrameTable(ArcLengthTable(")


@pytest.mark.parametrize("options", [{}, {"samples_per_segment": 16}])
def test_eight_threads_share_one_table(options):
    table = ArcLengthTable(curve(closed=True, seed=9), **options)
    frames = FrameTable(table)
    rng = np.random.default_rng(2)
    batches = [rng.uniform(-table.length, 2 * table.length, 20_000) for _ in range(8)]
    expected = [
        (table.sample_by_distance(b), table.param_at(b), frames.orientation_by_distance(b[:500]))
        for b in batches
    ]

    def work(batch):
        return (
            table.sample_by_distance(batch),
            table.param_at(batch),
            frames.orientation_by_distance(batch[:500]),
        )

    with ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(work, batches * 3))
    for index, result in enumerate(results):
        for got, want in zip(result, expected[index % 8], strict=True):
            np.testing.assert_array_equal(got, want)


# Which kernels warm_up() runs, measured with the JIT off (kernels are plain Python functions
# there, so a trace sees every call, also kernel to kernel), in a child process either way.
# "entries" are the kernels called from the Python layer rather than from another kernel.
_TRACE_WARM_UP = """
import inspect, json, pkgutil, sys
import hermite
kernels = {}
for info in pkgutil.iter_modules(hermite.__path__):
    if info.name.startswith("_") and info.name.endswith(("_kernels", "_kernel_tools")):
        module = __import__(f"hermite.{info.name}", fromlist=["_"])
        for name, function in vars(module).items():
            if inspect.isfunction(function) and function.__module__ == module.__name__:
                kernels[function.__code__] = f"{info.name}.{name}"
ran, entries = set(), set()
def trace(frame, event, arg):
    if frame.f_code in kernels:
        ran.add(kernels[frame.f_code])
        if frame.f_back.f_code not in kernels:
            entries.add(kernels[frame.f_code])
sys.settrace(trace)
result = hermite.warm_up()
sys.settrace(None)
print(json.dumps([repr(result), sorted(kernels.values()), sorted(ran), sorted(entries)]))
"""

# Kernels warm_up() does not run: buffer growth in certified table builds, which the tiny
# warm-up curve never outgrows (they are compiled into the builds all the same), and the plain
# scan of a parameter window, which no query calls: the definition the tests hold the pruned
# range search to.
_NOT_WARMED = {
    "_kernel_tools.grow", "_kernel_tools.grow_rows", "_closest_kernels.closest_in_windows"
}  # fmt: skip


@pytest.fixture(scope="module")
def warm_up_trace():
    env = os.environ | {"NUMBA_DISABLE_JIT": "1"}
    completed = subprocess.run(
        [sys.executable, "-c", _TRACE_WARM_UP], env=env, capture_output=True, text=True, timeout=600
    )
    assert completed.returncode == 0, completed.stderr
    result, kernels, ran, entries = json.loads(completed.stdout)
    return result, set(kernels), set(ran), set(entries)


def _kernel_dispatchers():
    """The compiled kernels of this process by "module.name" (none with NUMBA_DISABLE_JIT=1)."""
    found = {}
    for info in pkgutil.iter_modules(hermite.__path__):
        if info.name.startswith("_") and info.name.endswith(("_kernels", "_kernel_tools")):
            module = importlib.import_module(f"hermite.{info.name}")
            for name, value in vars(module).items():
                if isinstance(value, Dispatcher) and value.py_func.__module__ == module.__name__:
                    found[f"{info.name}.{name}"] = value
    return found


def test_warm_up_runs_every_kernel(warm_up_trace):
    result, kernels, ran, entries = warm_up_trace
    assert result == "None"
    assert len(kernels) > 30  # the four kernel modules were found
    assert entries <= ran <= kernels
    assert kernels >= _NOT_WARMED  # the exceptions still name real kernels
    missing = kernels - ran - _NOT_WARMED - {"_spline_kernels.spline_evaluate"}
    assert not missing, f"warm_up() never runs {sorted(missing)}"
    assert not ran & _NOT_WARMED  # if warm_up() starts running one, drop it from the list


def test_warm_up_evaluates_splines(warm_up_trace):
    _, _, ran, _ = warm_up_trace
    assert "_spline_kernels.spline_evaluate" in ran


def test_after_warm_up_nothing_is_left_to_compile(warm_up_trace):
    # Import compiles nothing (tests/test_first_import.py checks it in a fresh process);
    # warm_up() compiles the signatures of every kernel and runs every entry once, so that
    # neither warm_up() again nor a real call compiles anything after it.
    _, kernels, _, entries = warm_up_trace
    dispatchers = _kernel_dispatchers()
    if numba.config.DISABLE_JIT:  # plain Python functions: nothing to compile
        assert dispatchers == {}
        assert hermite.warm_up() is None
        return
    assert set(dispatchers) == kernels
    assert hermite.warm_up() is None
    assert _jit.pending() == []
    for name in sorted(entries):
        assert dispatchers[name].nopython_signatures, f"warm_up() left {name} uncompiled"
    before = {name: list(kernel.nopython_signatures) for name, kernel in dispatchers.items()}
    assert hermite.warm_up() is None
    path = hermite.catmull_rom(np.random.default_rng(3).uniform(0, 10, (9, 3)), closed=True)
    table = hermite.ArcLengthTable(path)
    table.sample_by_distance(np.linspace(0.0, table.length, 5), nu=2)
    hermite.orientation_by_distance(table, 1.0, mode="frenet")
    table.closest_point([[1.0, 2.0, 3.0]])
    for name, kernel in dispatchers.items():
        assert kernel.nopython_signatures == before[name], f"{name} compiled after warm_up()"


def test_imports_and_computes_where_no_numba_cache_is_writable(tmp_path):
    """An installed, read-only package: numba finds no cache directory and hermite still works.

    numba looks in NUMBA_CACHE_DIR, then ``__pycache__`` beside the source, then the user cache
    directory. Each is made impossible to create (a regular file stands where a directory must
    go), which fails even for root, who ignores permission bits.
    """
    package = tmp_path / "site" / "hermite"
    shutil.copytree(
        Path(hermite.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__")
    )
    (package / "__pycache__").write_text("not a directory")
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    env = {key: value for key, value in os.environ.items() if not key.startswith("NUMBA_CACHE")}
    env |= {
        "PYTHONPATH": str(package.parent),
        "PYTHONDONTWRITEBYTECODE": "1",
        "NUMBA_CACHE_DIR": str(blocker / "numba"),
        "XDG_CACHE_HOME": str(blocker / "cache"),
        "HOME": str(blocker),
    }
    script = (
        "import json, hermite, hermite._jit as jit\n"
        "table = hermite.ArcLengthTable(hermite.catmull_rom([[0, 0], [3, 0], [3, 4]]))\n"
        "print(json.dumps([hermite.__file__, table.length, jit.cache_fallbacks]))\n"
    )
    completed = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=600
    )
    assert completed.returncode == 0, completed.stderr
    location, length, fallbacks = json.loads(completed.stdout)
    assert Path(location).parent == package
    expected = hermite.ArcLengthTable(hermite.catmull_rom([[0, 0], [3, 0], [3, 4]])).length
    assert length == pytest.approx(expected, rel=1e-14)
    if os.environ.get("NUMBA_DISABLE_JIT", "0") == "0":
        assert "locate_segment" in fallbacks
        assert "build_certified" in fallbacks
    else:  # no compiling, so nothing to cache
        assert fallbacks == []
