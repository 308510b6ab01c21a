"""The first import compiles nothing; each kernel compiles on its first call, and only then.

The subprocess checks run with numba's JIT on (also in the JIT-off pass of CI) and an empty
``NUMBA_CACHE_DIR``, as a new user's first run after installing. Timings are not asserted here
(the machine is shared): ``benchmarks/cold_start.py`` measures them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

import hermite
from hermite import _jit

FIRST_RUN = """
import json, numpy as np
import hermite, hermite._jit as jit

def compiled():
    return sorted(
        f"{d.py_func.__module__.rsplit('.', 1)[-1]}.{d.py_func.__qualname__}"
        for d in jit._dispatchers if d.signatures
    )

report = {"kinds": sorted({type(d).__name__ for d in jit._dispatchers}),
          "kernels": len(jit._dispatchers), "pending_at_import": jit.pending(),
          "compiled_at_import": compiled()}
path = hermite.catmull_rom(np.random.default_rng(12345).uniform(0, 10, (50, 3)), alpha=0.0)
report["value"] = hermite.sample_by_distance(path, 3.7).tolist()
report["pending_after_query"] = jit.pending()
report["compiled_after_query"] = compiled()
seen = []
hermite.warm_up(progress=lambda done, total, name: seen.append([done, total, name]))
report["progress"] = seen
report["pending_after_warm_up"] = jit.pending()
print(json.dumps(report))
"""


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    cache = tmp_path_factory.mktemp("empty-numba-cache")
    env = {key: value for key, value in os.environ.items() if not key.startswith("NUMBA_")}
    env |= {"NUMBA_CACHE_DIR": str(cache), "NUMBA_DISABLE_JIT": "0"}
    completed = subprocess.run(
        [sys.executable, "-c", FIRST_RUN], env=env, capture_output=True, text=True, timeout=900
    )
    assert completed.returncode == 0, completed.stderr
    return json.loads(completed.stdout.strip().splitlines()[-1])


def test_import_compiles_no_kernel(first_run):
    assert first_run["kinds"] == ["CPUDispatcher"]
    assert first_run["kernels"] > 30
    assert first_run["compiled_at_import"] == []
    # every kernel with explicit signatures waits for its first call
    assert len(first_run["pending_at_import"]) >= 15


def test_a_query_compiles_only_the_kernels_it_needs(first_run):
    pending = set(first_run["pending_after_query"])
    compiled = set(first_run["compiled_after_query"])
    assert {
        "_arclength_build_kernels.build_certified",
        "_arclength_build_kernels.bucket_starts",
        "_arclength_kernels.sample_one",
    } <= compiled
    # frames, closest points, chord tables and spline evaluation were not asked for
    assert {
        "_rmf_kernels.build_rmf",
        "_rmf_kernels.query_rmf",
        "_frames_kernels.query_frames",
        "_closest_kernels.closest_on_curve",
        "_arclength_build_kernels.chord_nodes",
        "_spline_kernels.spline_evaluate",
    } <= pending
    assert not pending & compiled
    expected = hermite.sample_by_distance(
        hermite.catmull_rom(np.random.default_rng(12345).uniform(0, 10, (50, 3)), alpha=0.0), 3.7
    )
    np.testing.assert_array_equal(first_run["value"], expected)


def test_warm_up_compiles_the_rest_and_reports_progress(first_run):
    progress = first_run["progress"]
    left = first_run["pending_after_query"]
    assert [name for _, _, name in progress] == left
    assert [done for done, _, _ in progress] == list(range(1, len(left) + 1))
    assert {total for _, total, _ in progress} == {len(left)}
    assert first_run["pending_after_warm_up"] == []


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="kernels are plain Python functions")
def test_a_kernel_takes_exactly_its_signatures_once_compiled():
    kernel = hermite._arclength_kernels.param_at
    hermite.warm_up()
    assert kernel.signatures  # compiled, and compiling is off, as for eager signatures
    table = hermite.ArcLengthTable(hermite.catmull_rom([[0.0, 0.0], [3.0, 4.0]]))
    out = np.empty(2)
    readonly = np.array([1.0, 2.0])
    readonly.flags.writeable = False
    for distances in (np.array([1.0, 2.0]), readonly):  # writable and read-only inputs
        assert kernel(table._buffer, distances, True, out) == -1
        np.testing.assert_allclose(out, [0.2, 0.4], rtol=1e-12)
    count = len(kernel.signatures)
    with pytest.raises(TypeError, match="No matching definition"):
        kernel(table._buffer, np.array([1, 2]), True, out)  # int64 distances: not a signature
    assert len(kernel.signatures) == count


def test_cli_warm_up_prints_a_bar_per_kernel():
    env = os.environ.copy()
    completed = subprocess.run(
        [sys.executable, "-m", "hermite", "warm-up"],
        env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr
    lines = completed.stdout.splitlines()
    assert lines[-1].startswith("warm: every kernel compiled or loaded in ")
    for line in lines[:-1]:
        assert line.startswith("[")
        assert "/" in line


def test_pending_is_empty_once_everything_is_compiled():
    hermite.warm_up()
    assert _jit.pending() == []
