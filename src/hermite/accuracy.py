"""Layer 4: how accurate arc-length tables are on your curve, measured.

How many samples per segment does my curve need? Chord tables with ``k`` samples per segment
and certified tables of the curve are measured against a certified table at
:data:`REFERENCE_TOLERANCE` (``1e-13`` of the length), the truth here (the tests check it
against ``scipy.integrate.quad``); ``python -m hermite error FILE`` does it for a file.

What the errors mean
--------------------
Every error is absolute, in the curve's own units (those of its points), and the maxima are
over ``queries`` distances ``d_j = j L / (queries - 1)``, ``j = 0 .. queries - 1``, evenly
spread over ``[0, L]``, ``L`` the reference length:

- *max distance error*: ``max_j |s(table.param_at(d_j)) - d_j|``, ``s`` the reference's
  ``distance_at``: how far along the curve from ``d_j`` the table puts you (on a closed curve
  the difference is taken round the loop, in ``[-L/2, L/2)``). A certified table's tolerance
  bounds this, relative to the length: ``<= tolerance * L``.
- *max position error*: ``max_j |P(table.param_at(d_j)) - P(reference.param_at(d_j))|``, the
  straight-line distance between the point the table gives and the true point.
- *length error*: ``|table.length - L|`` (a chord table is always short).

CSV and JSON files of points
----------------------------
``.json`` files are JSON, anything else CSV. A CSV file has one point per line, its
coordinates separated by commas (or by blanks, on a line without commas); ``#`` starts a
comment; blank lines are skipped; a first line with no number in it is a header. A JSON file
is a list of points, ``[[x, y], ...]``, or an object ``{"points": [...], "tangents": [...],
"closed": false}`` where ``tangents`` (optional, shape ``(n, dim)`` or ``(n_segments, 2, dim)``
as for :class:`~hermite.HermiteSpline`) makes it a saved spline, used as it is.
"""

from __future__ import annotations

import functools
import json
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt

from hermite._validation import check_samples, check_tolerance
from hermite.arclength import MIN_TOLERANCE, ArcLengthTable
from hermite.spline import HermiteSpline
from hermite.tangents import catmull_rom

if TYPE_CHECKING:  # matplotlib is optional (the ``demo`` extra)
    from matplotlib.axes import Axes

__all__ = [
    "CERTIFIED_TOLERANCES",
    "DEFAULT_SAMPLES",
    "REFERENCE_TOLERANCE",
    "SAMPLE_FILE",
    "ErrorRow",
    "decay_order",
    "draw_error_table",
    "error_table",
    "fewest_samples",
    "format_table",
    "load_curve",
]

#: Relative tolerance of the certified table every other table is measured against.
REFERENCE_TOLERANCE = 1e-13
#: The chord tables of :func:`error_table` by default: 2, 4, ..., 1024 samples per segment.
DEFAULT_SAMPLES = tuple(2**k for k in range(1, 11))
#: The certified tables of :func:`error_table` by default (relative tolerances).
CERTIFIED_TOLERANCES = (1e-6, 1e-8, 1e-10, 1e-12)
#: 50 points of the benchmark curve of ``benchmarks/RESULTS.md`` (use ``alpha=0``), shipped.
SAMPLE_FILE = Path(__file__).with_name("data") / "benchmark_points.csv"
_MAX_SAMPLES = 1_000_000  # as ArcLengthTable's samples_per_segment
_KINDS = {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null"}


class ErrorRow(NamedTuple):
    """One table measured by :func:`error_table`: errors in the curve's units (module notes)."""

    samples_per_segment: int | None  # chord table: k; certified table: None
    tolerance: float | None  # certified table: relative tolerance; chord table: None
    n_intervals: int
    length: float  # the reference length L
    length_error: float
    max_distance_error: float
    max_position_error: float
    max_error: float  # the table's own bound, ArcLengthTable.max_error
    build_seconds: float  # NaN without timing
    query_seconds: float  # per distance of sample_by_distance; NaN without timing

    @property
    def label(self) -> str:
        """``"chord, k=8"`` or ``"certified, 1e-10"``."""
        if self.samples_per_segment is not None:
            return f"chord, k={self.samples_per_segment}"
        return f"certified, {self.tolerance:g}"


def _whole(value: object, name: str, low: int) -> int:
    """An integer ``value`` in ``[low, 1000000]``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"`{name}` must be an integer, got {value!r}")
    if not low <= value <= _MAX_SAMPLES:
        raise ValueError(f"`{name}` must lie in [{low}, {_MAX_SAMPLES}], got {value!r}")
    return int(value)


def _best_time(call: Callable[[], object]) -> float:  # after the caller's warm-up call
    best = math.inf
    for _ in range(2):
        start = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - start)
    return best


class _Measure:
    """The reference table of a curve and the true answers at the evenly spread distances."""

    def __init__(self, spline: HermiteSpline, queries: int) -> None:
        self.spline = spline
        self.reference = ArcLengthTable(spline, tolerance=REFERENCE_TOLERANCE)
        self.length = self.reference.length
        if not self.length > 0.0:
            raise ValueError("`spline` has length zero: its points all coincide")
        self.distances = np.linspace(0.0, self.length, queries)
        self.true_points = spline(self.reference.param_at(self.distances))

    def errors(self, table: ArcLengthTable) -> tuple[float, float]:
        """``(max distance error, max position error)`` of ``table``."""
        params = table.param_at(self.distances)
        error = self.reference.distance_at(params) - self.distances
        if self.spline.closed:  # the difference round the loop
            error = (error + 0.5 * self.length) % self.length - 0.5 * self.length
        moved = np.linalg.norm(self.spline(params) - self.true_points, axis=-1)
        return float(np.max(np.abs(error))), float(np.max(moved))


def error_table(
    spline: HermiteSpline,
    samples_per_segment: Sequence[int] = DEFAULT_SAMPLES,
    *,
    tolerances: Sequence[float] = CERTIFIED_TOLERANCES,
    queries: int = 10_001,
    timing: bool = True,
) -> tuple[ErrorRow, ...]:
    """Measure chord and certified tables of ``spline`` against the reference table.

    Parameters
    ----------
    spline : HermiteSpline
        The curve.
    samples_per_segment : sequence of int, default 2, 4, ..., 1024
        One chord table per entry (each in ``[1, 1000000]``).
    tolerances : sequence of float, default (1e-6, 1e-8, 1e-10, 1e-12)
        One certified table per relative tolerance (each in ``[1e-14, 0.1]``).
    queries : int, default 10001
        How many evenly spread distances the errors are measured at (at least 2); also the
        batch size of the query timing.
    timing : bool, default True
        Time the build and ``sample_by_distance`` on ``queries`` random distances (per
        distance), best of 2 after a warm-up, with ``time.perf_counter``; for information.
        Without it both are NaN.

    Returns
    -------
    tuple of ErrorRow
        The chord tables in the order given, then the certified tables. Errors are absolute,
        in the curve's units, as the module notes define them.

    Raises
    ------
    ValueError
        For an argument out of range, or a curve of length zero.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> curve = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5]])
    >>> rows = error_table(curve, [4, 16, 64], tolerances=[1e-8], queries=1001, timing=False)
    >>> [row.label for row in rows]
    ['chord, k=4', 'chord, k=16', 'chord, k=64', 'certified, 1e-08']
    >>> errors = [row.max_distance_error for row in rows]
    >>> bool(errors[0] > errors[1] > errors[2])  # about 16 times smaller per step
    True
    >>> bool(rows[-1].max_distance_error <= 1e-8 * rows[-1].length)
    True
    """
    counts = [check_samples(k) for k in samples_per_segment]
    certified = [float(t) if isinstance(t, int | float | np.floating) else t for t in tolerances]
    for value in certified:
        if not (isinstance(value, float) and MIN_TOLERANCE <= value <= 0.1):
            raise ValueError(f"`tolerances` must be reals in [{MIN_TOLERANCE}, 0.1], got {value!r}")
    measure = _Measure(spline, _whole(queries, "queries", 2))
    batch = np.random.default_rng(0).uniform(0.0, measure.length, measure.distances.size)
    options: list[dict[str, Any]] = [{"samples_per_segment": k} for k in counts]
    options += [{"tolerance": t} for t in certified]
    rows = []
    for option in options:
        table = ArcLengthTable(spline, **option)
        build = query = math.nan
        if timing:
            build = _best_time(functools.partial(ArcLengthTable, spline, **option))
            table.sample_by_distance(batch)  # warm-up: the query kernels
            query = _best_time(functools.partial(table.sample_by_distance, batch)) / batch.size
        distance_error, position_error = measure.errors(table)
        length_error = abs(table.length - measure.length)
        rows.append(ErrorRow(table.samples_per_segment, table.tolerance, table.n_intervals,
                             measure.length, length_error, distance_error, position_error,
                             table.max_error, build, query))  # fmt: skip
    return tuple(rows)


def fewest_samples(
    spline: HermiteSpline,
    tolerance: float,
    *,
    queries: int = 10_001,
    max_samples: int = 65_536,
) -> int:
    """The fewest chord samples per segment whose max distance error meets ``tolerance``.

    Measured as :func:`error_table` does: chord tables of ``1, 2, 4, ...`` samples per segment
    until one meets ``max distance error <= tolerance * L`` (what a certified table of this
    tolerance keeps), then bisection between the last that fails and the first that meets it:
    ``k`` meets the tolerance and ``k - 1`` does not, both measured (or ``k`` is 1).

    Parameters
    ----------
    spline : HermiteSpline
        The curve.
    tolerance : float
        Relative to the length, in ``[1e-11, 0.1]`` (well above the reference's ``1e-13``).
    queries : int, default 10001
        How many evenly spread distances the error is measured at (at least 2).
    max_samples : int, default 65536
        Give up past this many samples per segment (at most 1000000).

    Returns
    -------
    int
        Samples per segment.

    Raises
    ------
    ValueError
        If ``max_samples`` do not meet the tolerance, or an argument is out of range.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> curve = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5]])
    >>> k = fewest_samples(curve, 1e-4, queries=1001)
    >>> k
    29
    >>> [row.max_distance_error <= 1e-4 * row.length
    ...  for row in error_table(curve, [k - 1, k], tolerances=[], queries=1001, timing=False)]
    [False, True]
    """
    target = check_tolerance(tolerance, 1e-11, 0.1)
    limit = _whole(max_samples, "max_samples", 1)
    measure = _Measure(spline, _whole(queries, "queries", 2))
    L = measure.length

    def meets(k: int) -> bool:
        return measure.errors(ArcLengthTable(spline, samples_per_segment=k))[0] <= target * L

    low, high = 0, 1  # low fails (0 samples: no table), high is the next to try
    while not meets(high):
        if high == limit:
            error, _ = measure.errors(ArcLengthTable(spline, samples_per_segment=limit))
            raise ValueError(
                f"`tolerance` {target:g} needs more than `max_samples` = {limit} samples per "
                f"segment on this curve (there the max distance error is {error:.3g}, "
                f"{error / measure.length:.3g} of the length): a certified table meets it"
            )
        low, high = high, min(2 * high, limit)
    while high - low > 1:
        middle = (low + high) // 2
        if meets(middle):
            high = middle
        else:
            low = middle
    return high


def decay_order(rows: Sequence[ErrorRow]) -> float:
    """The fitted order ``p`` of ``max distance error ~ k**p`` over the chord rows, ``k >= 8``.

    A least-squares line through ``log k`` and ``log error`` of the rows with ``k >= 8`` (where
    the asymptotic order shows) and an error above ``1e-12 L`` (the reference's reach). Near
    ``-2`` on a curved path; NaN with fewer than two such rows (a straight line's is exact).

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> curve = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5]])
    >>> rows = error_table(curve, [8, 32, 128], tolerances=[], queries=1001, timing=False)
    >>> round(decay_order(rows), 1)
    -2.0
    """
    fit = [
        (row.samples_per_segment, row.max_distance_error)
        for row in rows
        if row.samples_per_segment is not None
        and row.samples_per_segment >= 8
        and row.max_distance_error > 1e-12 * row.length
    ]
    if len({k for k, _ in fit}) < 2:
        return math.nan
    k, error = np.log(np.array(fit, dtype=float)).T
    return float(np.polyfit(k, error, 1)[0])


def format_table(rows: Sequence[ErrorRow]) -> str:
    """The rows as aligned text columns with their units, one line per table.

    Examples
    --------
    >>> from hermite import catmull_rom
    >>> curve = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5]])
    >>> text = format_table(error_table(curve, [16], tolerances=[1e-8], timing=False))
    >>> print(text)  # doctest: +ELLIPSIS
    table             intervals  length err  max dist err  relative  max pos err  max_error ...
    chord, k=16              48   1.223e-03     2.040e-03   3.1e-04    2.040e-03  3.603e-03 ...
    certified, 1e-08          5   2.3...e-13     3.236e-09   4.8e-10    3.236e-09  7.273e-09 ...
    """
    header = (
        "table", "intervals", "length err", "max dist err", "relative", "max pos err",
        "max_error", "build ms", "query ns",
    )  # fmt: skip
    lines: list[Sequence[str]] = [header]
    for row in rows:
        errors = (row.length_error, row.max_distance_error, row.max_position_error)
        cells = [row.label, f"{row.n_intervals}", *(f"{error:.3e}" for error in errors)]
        cells.insert(4, f"{row.max_distance_error / row.length:.1e}")
        cells.append(f"{row.max_error:.3e}")
        times = (row.build_seconds * 1e3, row.query_seconds * 1e9)
        lines.append((*cells, *("-" if math.isnan(t) else f"{t:.3g}" for t in times)))
    widths = [max(len(line[column]) for line in lines) for column in range(len(header))]
    return "\n".join(
        "  ".join(
            cell.ljust(width) if column == 0 else cell.rjust(width)
            for column, (cell, width) in enumerate(zip(line, widths, strict=True))
        ).rstrip()
        for line in lines
    )


def draw_error_table(rows: Sequence[ErrorRow], axes: Axes) -> None:
    """Draw the chord rows' errors against ``k`` on matplotlib ``axes``, log-log.

    Max distance error (circles), ``max_error`` (crosses), a ``k**-2`` line, and each certified
    row's max distance error as a dotted line. matplotlib is the ``demo`` extra.
    """
    chord = [row for row in rows if row.samples_per_segment is not None]
    floor = 1e-16 * max((row.length for row in rows), default=1.0)  # log scale: no zeros
    if chord:
        k = np.array([row.samples_per_segment for row in chord], dtype=float)
        error = np.maximum([row.max_distance_error for row in chord], floor)
        axes.loglog(k, error, "o-", label="chord table: max distance error")
        axes.loglog(k, [row.max_error for row in chord], "x--", label="chord table: max_error")
        axes.loglog(k, error[-1] * (k / k[-1]) ** -2.0, ":", color="0.4", label="slope $k^{-2}$")
    for row in rows:
        if row.tolerance is not None:
            level = max(row.max_distance_error, floor)
            axes.axhline(level, color="tab:green", lw=0.8, ls=":")
            axes.annotate(f"certified {row.tolerance:g}", (0.01, level), fontsize=7,
                          xycoords=("axes fraction", "data"))  # fmt: skip
    axes.set(xscale="log", yscale="log", xlabel="samples per segment $k$")
    axes.set_ylabel("max distance error (curve units)")
    axes.legend(fontsize=8, loc="upper right")


# -- files of points ---------------------------------------------------------------------------


def _row(values: Sequence[float], where: str, file: str, dim: int | None) -> list[float]:
    if dim is not None and len(values) != dim:
        raise ValueError(
            f"`path` {file!r}, {where}: {len(values)} coordinates, but the points before have {dim}"
        )
    for value in values:
        if not math.isfinite(value):
            raise ValueError(f"`path` {file!r}, {where}: {value!r} is not a finite number")
    return list(values)


def _is_number(field: str) -> bool:
    try:
        float(field)
    except ValueError:
        return False
    return True


def _csv_points(text: str, file: str) -> list[list[float]]:
    rows: list[list[float]] = []
    started = False  # something came before: no header after it
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        fields = [f.strip() for f in line.split(",")] if "," in line else line.split()
        bad = [field for field in fields if not _is_number(field)]
        if fields and not started and len(bad) == len(fields):
            started = True  # the header
            continue
        started = started or bool(fields)
        if bad:
            raise ValueError(f"`path` {file!r}, line {number}: {bad[0]!r} is not a number")
        if fields:
            where, dim = f"line {number}", len(rows[0]) if rows else None
            rows.append(_row([float(field) for field in fields], where, file, dim))
    return rows


def _json_points(value: object, file: str) -> list[list[float]]:
    if not isinstance(value, list):
        kind = _KINDS.get(type(value), "a number")
        raise ValueError(f"`path` {file!r}: 'points' must be a list of points, got {kind}")
    rows: list[list[float]] = []
    for index, point in enumerate(value):
        where = f"points[{index}]"
        if not isinstance(point, list) or not all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in point
        ):
            raise ValueError(
                f"`path` {file!r}, {where}: a point must be a list of numbers, got "
                f"{json.dumps(point)[:40]}"
            )
        rows.append(_row([float(x) for x in point], where, file, len(rows[0]) if rows else None))
    return rows


def _json_curve(text: str, file: str) -> tuple[list[list[float]], Any, bool]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"`path` {file!r}, line {error.lineno}: not JSON ({error.msg})") from None
    if isinstance(data, list):
        return _json_points(data, file), None, False
    keys = {"points", "tangents", "closed"}
    if not isinstance(data, dict) or "points" not in data or set(data) - keys:
        found = sorted(data) if isinstance(data, dict) else _KINDS.get(type(data), "a number")
        raise ValueError(
            f"`path` {file!r}: the file must hold a list of points or an object with "
            f"'points' and optionally 'tangents' and 'closed', got {found}"
        )
    closed = data.get("closed", False)
    if not isinstance(closed, bool):
        raise ValueError(f"`path` {file!r}: 'closed' must be true or false, got {closed!r}")
    return _json_points(data["points"], file), data.get("tangents"), closed


def load_curve(
    path: str | Path,
    *,
    alpha: float = 0.5,
    tension: float = 0.0,
    closed: bool = False,
    end: str | None = None,
    end_tangents: npt.ArrayLike | None = None,
) -> HermiteSpline:
    """The curve in a CSV or JSON file of points (formats in the module notes).

    Points become :func:`~hermite.catmull_rom` with these options; a JSON object with
    ``tangents`` is a saved spline, built as it is (closed if the file or ``closed`` says so).

    Parameters
    ----------
    path : str or Path
        The file.
    alpha, tension, closed, end, end_tangents
        As for :func:`~hermite.catmull_rom`.

    Returns
    -------
    HermiteSpline

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        For a file that is not UTF-8 text, holds fewer than two points, a ragged row, a field
        that is not a finite number, or JSON of another shape: naming the file and line (CSV)
        or point (JSON).

    Examples
    --------
    >>> load_curve(SAMPLE_FILE, alpha=0.0)
    HermiteSpline(n_points=50, dim=3, n_segments=49, closed=False)
    """
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(
            f"`path` {file!r}: not UTF-8 text (byte {error.start}: {error.reason})"
        ) from None
    tangents = None
    if Path(path).suffix.lower() == ".json":
        points, tangents, closed_in_file = _json_curve(text, file)
        closed = closed or closed_in_file
    else:
        points = _csv_points(text, file)
    if len(points) < 2:
        raise ValueError(
            f"`path` {file!r}: {len(points)} point{'' if len(points) == 1 else 's'}"
            f"{' (the file is empty)' if not text.strip() else ''}, at least 2 are needed"
        )
    if tangents is None:
        return catmull_rom(
            points, alpha=alpha, tension=tension, closed=closed, end=end, end_tangents=end_tangents
        )
    try:
        return HermiteSpline(points, tangents, closed=closed)
    except (TypeError, ValueError) as error:
        raise ValueError(f"`path` {file!r}: 'tangents': {error}") from None
