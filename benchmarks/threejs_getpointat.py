"""three.js ``CatmullRomCurve3.getPointAt`` beside hermite's tables, on the benchmark curve.

When ``node`` and ``npm`` are on PATH, installs ``three`` from npm into a temporary directory
(removed afterwards; nothing goes into the repository), writes the benchmark curve's 50 points
(``conftest.benchmark_curve()``) for a ``CatmullRomCurve3(points, false, "catmullrom", 0.5)``
and times ``getPointAt(u)`` on 1e6 random and 1e6 sorted fractions ``u`` (the default
``arcLengthDivisions``, 200 chords over the whole curve, about 4 a segment), one call a query
into a reused ``Vector3``. In the same run it times hermite's default certified table (1e-10),
the NumPy chord baseline and the plain numba chord baseline (``_baseline.py``, 64 chords a
segment) on the same queries as distances, ``d = u * length`` with hermite's length. Every
callable runs once before it is timed (V8's and numba's JIT); each time is the best of
``--repeat`` runs. Prints Markdown rows: method | random ns/query | sorted ns/query | max
position error, the error against hermite's certified 1e-12 table at the same distances.

What matches: three.js's ``"catmullrom"`` curve type with tension 0.5 is the uniform
Catmull-Rom spline (tangent ``(P_{i+1} - P_{i-1}) / 2``), hermite's ``alpha=0``; at an open
curve's ends three.js extrapolates phantom points ``P_{-1} = 2 P_0 - P_1`` and ``P_n = 2 P_{n-1}
- P_{n-2}`` (``CatmullRomCurve3.getPoint``), which is hermite's ``end="extrapolate"``. Its
``getPoint(t)`` takes ``t`` in [0, 1] over the whole curve, segment ``floor(49 t)``, so
``getPoint(t)`` is hermite's ``spline(49 t)``: the script checks this first, on 4,901
parameters including both end segments, and prints the largest difference. What differs is
only the arc length: ``getPointAt(u)`` maps ``u`` through 200 cumulative chord lengths of the
whole curve (binary search, linear interpolation of ``t``), so its error is a chord table's
with about 4 chords a segment.

hermite's rows use ``HERMITE_NUM_THREADS`` as the environment sets it (printed); three.js
and the numba baseline run on one thread.

Usage: ``python benchmarks/threejs_getpointat.py [--queries 1000000] [--repeat 3]`` (from the
repository root). Without ``node`` or ``npm`` (or when ``npm install three`` fails) it prints
that it skipped, and exits with status 0.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import hermite
from _baseline import NumbaChordTable, NumpyChordTable
from conftest import benchmark_curve

SAMPLES = 64

# Reads points.f64 (n x 3), t.f64 (parameters for getPoint) and u_random.f64 / u_sorted.f64
# (fractions for getPointAt) from the working directory, writes the positions as float64 files
# and the timings as JSON on stdout.
NODE_SCRIPT = r"""
import { readFileSync, writeFileSync } from "node:fs";
import { CatmullRomCurve3, Vector3, REVISION } from "three";

const repeat = Number(process.argv[2]);
const read = (name) => {
    const bytes = readFileSync(name);
    return new Float64Array(bytes.buffer, bytes.byteOffset, bytes.length / 8);
};
const flat = read("points.f64");
const points = [];
for (let i = 0; i < flat.length; i += 3) {
    points.push(new Vector3(flat[i], flat[i + 1], flat[i + 2]));
}
const curve = new CatmullRomCurve3(points, false, "catmullrom", 0.5);
const target = new Vector3();

function run(method, input, out) {
    for (let i = 0; i < input.length; i++) {
        curve[method](input[i], target);
        out[3 * i] = target.x;
        out[3 * i + 1] = target.y;
        out[3 * i + 2] = target.z;
    }
}

const t = read("t.f64");
const atT = new Float64Array(3 * t.length);
run("getPoint", t, atT);
writeFileSync("at_t.out.f64", atT);

const result = { revision: REVISION, divisions: curve.arcLengthDivisions, node: process.version };
for (const name of ["u_random", "u_sorted"]) {
    const u = read(name + ".f64");
    const out = new Float64Array(3 * u.length);
    run("getPointAt", u, out);  // warm-up: V8's JIT, and the curve's cached arc lengths
    let best = Infinity;
    for (let r = 0; r < repeat; r++) {
        const start = process.hrtime.bigint();
        run("getPointAt", u, out);
        best = Math.min(best, Number(process.hrtime.bigint() - start));
    }
    result[name] = best / u.length;  // ns per query
    writeFileSync(name + ".out.f64", out);
}
result.length = curve.getLength();
console.log(JSON.stringify(result));
"""


def best_ns_per_query(function: Callable[[np.ndarray], np.ndarray], d: np.ndarray, repeat: int):
    """Positions ``function(d)``, and the best of ``repeat`` timed calls in ns per query."""
    points = function(d)  # JIT warm-up (or cache load) before any timing
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function(d)
        best = min(best, time.perf_counter() - start)
    return points, best / d.size * 1e9


def install_three(directory: Path) -> str | None:
    """``npm install three`` into ``directory``; None when it worked, else why not."""
    completed = subprocess.run(
        ["npm", "install", "three", "--prefix", str(directory), "--silent", "--no-audit",
         "--no-fund", "--no-package-lock"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    if completed.returncode != 0:
        return f"npm install three failed (status {completed.returncode}): {completed.stderr}"
    return None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    arguments = parser.parse_args()
    missing = [tool for tool in ("node", "npm") if shutil.which(tool) is None]
    if missing:
        print(f"skipped: {' and '.join(missing)} not on PATH (three.js needs node and npm)")
        return 0

    curve = benchmark_curve()
    points = np.random.default_rng(12345).uniform(0.0, 10.0, (50, 3))  # conftest's points
    rebuilt = hermite.catmull_rom(points, alpha=0.0, end="extrapolate")
    if not np.array_equal(rebuilt.coefficients, curve.coefficients):
        raise RuntimeError("conftest.benchmark_curve() changed: update the points here")
    reference = hermite.ArcLengthTable(curve, tolerance=1e-12)
    length = hermite.ArcLengthTable(curve).length
    # conftest's random distances (same seed), as fractions of the length for three.js
    d_random = np.random.default_rng(0).uniform(0.0, length, arguments.queries)
    d_sorted = np.sort(d_random)
    parameters = np.linspace(0.0, curve.n_segments, 100 * curve.n_segments + 1)

    with tempfile.TemporaryDirectory(prefix="hermite-threejs-") as name:
        work = Path(name)
        failure = install_three(work)
        if failure is not None:
            print(f"skipped: {failure}")
            return 0
        points.tofile(work / "points.f64")
        (parameters / curve.n_segments).tofile(work / "t.f64")
        (d_random / length).tofile(work / "u_random.f64")
        (d_sorted / length).tofile(work / "u_sorted.f64")
        (work / "bench.mjs").write_text(NODE_SCRIPT)
        completed = subprocess.run(
            ["node", "bench.mjs", str(arguments.repeat)], cwd=work, capture_output=True,
            text=True, check=True,
        )  # fmt: skip
        three = json.loads(completed.stdout)

        def positions(file: str) -> np.ndarray:
            return np.fromfile(work / file, dtype=np.float64).reshape(-1, 3)

        at_t = positions("at_t.out.f64")
        three_random = positions("u_random.out.f64")
        three_sorted = positions("u_sorted.out.f64")

    same_curve = float(np.max(np.abs(at_t - curve(parameters))))
    exact_random = reference.sample_by_distance(d_random)
    exact_sorted = reference.sample_by_distance(d_sorted)

    def error(random_points: np.ndarray, sorted_points: np.ndarray) -> float:
        return float(
            max(
                np.max(np.linalg.norm(random_points - exact_random, axis=1)),
                np.max(np.linalg.norm(sorted_points - exact_sorted, axis=1)),
            )
        )

    rows = [
        (
            f"three.js {three['revision']} getPointAt ({three['divisions']} divisions)",
            three["u_random"], three["u_sorted"], error(three_random, three_sorted),
        )
    ]  # fmt: skip
    tables = {
        "hermite certified 1e-10 (default)": hermite.ArcLengthTable(curve),
        f"NumPy chord baseline ({SAMPLES}/segment)": NumpyChordTable(curve, SAMPLES),
        f"numba chord baseline ({SAMPLES}/segment)": NumbaChordTable(curve, SAMPLES),
    }
    for label, table in tables.items():
        random_points, random_ns = best_ns_per_query(
            table.sample_by_distance, d_random, arguments.repeat
        )
        sorted_points, sorted_ns = best_ns_per_query(
            table.sample_by_distance, d_sorted, arguments.repeat
        )
        rows.append((label, random_ns, sorted_ns, error(random_points, sorted_points)))

    threads = os.environ.get("HERMITE_NUM_THREADS", "unset (one per core)")
    print(
        f"benchmark curve (49 segments, length {length:.10f}); {arguments.queries:,} queries, "
        f"best of {arguments.repeat}; node {three['node']}; HERMITE_NUM_THREADS {threads}"
    )
    print(
        f"three.js getPoint(t) against hermite spline(49 t), 4,901 parameters: max difference "
        f"{same_curve:.2g}; three.js length {three['length']:.10f}"
    )
    print("error: max |position - certified 1e-12 table's position| at the same distances\n")
    print("| method | random ns/query | sorted ns/query | max position error |")
    print("|---|---:|---:|---:|")
    for label, random_ns, sorted_ns, worst in rows:
        print(f"| {label} | {random_ns:.1f} | {sorted_ns:.1f} | {worst:.2g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
