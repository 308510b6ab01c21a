"""Bytes per segment of hermite's arc-length tables (issue 14's memory target: <= 200 at 1e-10).

Prints a Markdown table: for the 64-chord table and the certified tables at 1e-10 (the default)
and 1e-12, the bytes a table holds divided by the number of segments, on the benchmark curve
(``conftest.benchmark_curve()``, 49 segments) and on a 100,000-segment curve of the same kind
(``benchmark_curve(100_001, seed=7)``, the build benchmarks' curve), with the intervals per
segment beside them.

Usage: ``python benchmarks/table_memory.py [--segments 49 100000]`` (from the repository root).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import hermite
from conftest import benchmark_curve

KINDS = {
    "chord-64": {"samples_per_segment": 64},
    "certified 1e-10 (default)": {"tolerance": 1e-10},
    "certified 1e-12": {"tolerance": 1e-12},
}


def table_bytes(table: hermite.ArcLengthTable) -> tuple[int, str]:
    """The bytes ``table`` holds, and where the figure comes from."""
    return int(table.nbytes), "table.nbytes"


def curve_of(n_segments: int) -> hermite.HermiteSpline:
    """The benchmark curve for 49 segments, else the same kind of curve with ``n_segments``."""
    return benchmark_curve() if n_segments == 49 else benchmark_curve(n_segments + 1, seed=7)


def rows(segment_counts: list[int]) -> list[str]:
    """The Markdown table's lines: one row a table kind, one column pair a curve."""
    curves = {n: curve_of(n) for n in segment_counts}
    header = "| table |" + "".join(f" B/segment, {n:,} seg. | intervals/segment |" for n in curves)
    lines = [header, "|---|" + "---:|---:|" * len(curves)]
    sources = set()
    for name, options in KINDS.items():
        cells = []
        for n, curve in curves.items():
            table = hermite.ArcLengthTable(curve, **options)
            size, source = table_bytes(table)
            sources.add(source)
            cells.append(f" {size / n:.0f} | {table.n_intervals / n:.2f} |")
        lines.append(f"| {name} |" + "".join(cells))
    lines.append("")
    lines.append(f"bytes from {', '.join(sorted(sources))}")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, nargs="+", default=[49, 100_000])
    arguments = parser.parse_args()
    print("\n".join(rows(arguments.segments)))


if __name__ == "__main__":
    main()
