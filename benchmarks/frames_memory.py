"""Frame tables on long random walks: bytes held, peak memory while building, build time.

The walk is ``walk(7, n + 1)`` of ``tests/test_frames.py`` (chords of 0.8 to 1.6, each bent by
up to 1.6 rad) through a centripetal Catmull-Rom spline. The build time of the default
rotation-minimizing ``FrameTable`` is given as a ratio to the certified ``ArcLengthTable``
build of the same curve, in the same process, best of ``--repeat``; kernels are warmed first.

Usage: ``python benchmarks/frames_memory.py [--segments 1000 10000 100000] [--repeat 3]``
(from the repository root).
"""

from __future__ import annotations

import argparse
import sys
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import hermite
from test_frames import walk


def best_time(build: Callable[[object], object], argument: object, repeat: int) -> float:
    """Shortest wall time of ``repeat`` calls of ``build(argument)``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        build(argument)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--repeat", type=int, default=3)
    arguments = parser.parse_args()
    hermite.warm_up()
    print("| segments | table build | frames build | ratio | pieces/segment | bytes held/segment "
          "| peak/segment | max_error |")  # fmt: skip
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n in arguments.segments:
        spline = hermite.catmull_rom(walk(7, n + 1), alpha=0.5)
        table = hermite.ArcLengthTable(spline)
        table_time = best_time(hermite.ArcLengthTable, spline, arguments.repeat)
        frames_time = best_time(hermite.FrameTable, table, arguments.repeat)
        tracemalloc.start()
        frames = hermite.FrameTable(table)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        pieces = frames._bounds.shape[0] / n
        print(
            f"| {n:,} | {table_time:.3f} s | {frames_time:.3f} s | {frames_time / table_time:.1f}x "
            f"| {pieces:.1f} | {frames.nbytes / n:.0f} B | {peak / n:,.0f} B "
            f"| {frames.max_error:.2g} |"
        )


if __name__ == "__main__":
    main()
