"""The first import and the first query in a fresh process, with an empty and a warm numba cache.

Every figure is a wall time measured in a child process and is also given as a ratio to
``import numba, scipy.interpolate`` measured the same way in the same run (the floor: hermite
needs both). The cold runs each get a new, empty ``NUMBA_CACHE_DIR``, as a new user's first run
after installing; the warm runs share one that the first of them filled.

Usage: ``python benchmarks/cold_start.py [--runs 3]``. It prints a Markdown table (medians over
the runs) for ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

BASELINE = """
import json, time
start = time.perf_counter()
import numba, scipy.interpolate
print(json.dumps({"import": time.perf_counter() - start}))
"""

FIRST_QUERY = """
import json, time
start = time.perf_counter()
import numpy as np
import hermite
imported = time.perf_counter()
path = hermite.catmull_rom(np.random.default_rng(12345).uniform(0, 10, (50, 3)), alpha=0.0)
hermite.sample_by_distance(path, 3.7)
done = time.perf_counter()
print(json.dumps({"import": imported - start, "query": done - imported, "total": done - start}))
"""


def child(script: str, cache: str) -> dict[str, float]:
    env = {key: value for key, value in os.environ.items() if not key.startswith("NUMBA_")}
    env |= {"NUMBA_CACHE_DIR": cache, "PYTHONDONTWRITEBYTECODE": "1"}
    result = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
    )
    times: dict[str, float] = json.loads(result.stdout.strip().splitlines()[-1])
    return times


def demo_seconds(cache: str, out: str) -> float:
    """Wall time of ``python -m hermite demo --save OUT`` (every figure drawn and written)."""
    env = {key: value for key, value in os.environ.items() if not key.startswith("NUMBA_")}
    env |= {"NUMBA_CACHE_DIR": cache, "MPLBACKEND": "Agg"}
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "hermite", "demo", "--save", out],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--no-demo", action="store_true", help="skip the demo's figures")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        warm = os.path.join(scratch, "warm")
        rows: dict[str, list[float]] = {}
        for run in range(args.runs):
            rows.setdefault("baseline", []).append(child(BASELINE, warm)["import"])
            cold = child(FIRST_QUERY, os.path.join(scratch, f"cold{run}"))
            rows.setdefault("cold import", []).append(cold["import"])
            rows.setdefault("cold first query", []).append(cold["query"])
            warmed = child(FIRST_QUERY, warm)  # the first fills the shared cache
            if run == 0:
                warmed = child(FIRST_QUERY, warm)
            rows.setdefault("warm import", []).append(warmed["import"])
            rows.setdefault("warm import and first query", []).append(warmed["total"])
            if not args.no_demo:
                rows.setdefault("cold demo --save", []).append(
                    demo_seconds(os.path.join(scratch, f"demo{run}"), os.path.join(scratch, "out"))
                )
    floor = statistics.median(rows["baseline"])
    floor_name = "`import numba, scipy.interpolate`"
    print(f"| stage ({args.runs} runs, median) | seconds | ratio to {floor_name} |")
    print("|---|---:|---:|")
    for name, values in rows.items():
        value = statistics.median(values)
        print(f"| {name} | {value:.3f} | {value / floor:.2f}x |")


if __name__ == "__main__":
    main()
