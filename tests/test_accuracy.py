"""hermite.accuracy and ``python -m hermite error``: the measured errors against quadrature and
closed forms, the fewest samples per segment, and every bad file.

The truth of the module is its reference, a certified table at ``REFERENCE_TOLERANCE``; here it
is checked against ``scipy.integrate.quad`` (``tests/arclength_truth.py``) on the benchmark
curve (the shipped sample file) and the closed demo track, and the rows' errors are measured
again with quad. Timings are never asserted. The subprocesses run with ``NUMBA_DISABLE_JIT=1``
and a few hundred distances, as in tests/test_cli.py, so that both passes of CI stay quick.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import os
import subprocess
import sys
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import hermite
from arclength_truth import Truth
from hermite import ArcLengthTable, HermiteSpline, catmull_rom
from hermite.__main__ import main
from hermite.accuracy import (
    REFERENCE_TOLERANCE,
    SAMPLE_FILE,
    decay_order,
    error_table,
    fewest_samples,
    format_table,
    load_curve,
)

SMALL = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5]]
TRACK = files("hermite") / "data" / "track.csv"


@functools.cache
def benchmark() -> HermiteSpline:
    return load_curve(SAMPLE_FILE, alpha=0.0)


@functools.cache
def track() -> HermiteSpline:
    return load_curve(str(TRACK), closed=True)


@functools.cache
def truth(name: str) -> Truth:
    return Truth({"benchmark": benchmark, "track": track}[name]())


def quad_distance_errors(name: str, table: ArcLengthTable, distances: np.ndarray) -> np.ndarray:
    """``s(table.param_at(d)) - d`` with ``s`` by quad (round the loop on a closed curve)."""
    true = truth(name)
    error = np.array([true.s(u) for u in table.param_at(distances)]) - distances
    if true.closed:
        error = (error + 0.5 * true.length) % true.length - 0.5 * true.length
    return error


# -- the sample file and the reference -----------------------------------------------------------


def test_the_sample_file_is_the_benchmark_curve_and_in_the_package():
    assert SAMPLE_FILE.parent == Path(hermite.__file__).parent / "data"
    assert (files("hermite") / "data" / SAMPLE_FILE.name).is_file()
    points = np.random.default_rng(12345).uniform(0.0, 10.0, (50, 3))  # benchmarks/conftest.py
    np.testing.assert_array_equal(benchmark().points, points)
    assert benchmark() == catmull_rom(points, alpha=0.0, end="extrapolate")


@pytest.mark.parametrize("name", ["benchmark", "track"])
def test_the_reference_agrees_with_quad(name):
    spline = {"benchmark": benchmark, "track": track}[name]()
    reference = ArcLengthTable(spline, tolerance=REFERENCE_TOLERANCE)
    true = truth(name)
    assert abs(reference.length - true.length) <= REFERENCE_TOLERANCE * true.length
    distances = np.linspace(0.0, true.length, 97)[:-1]
    error = quad_distance_errors(name, reference, distances)
    assert np.max(np.abs(error)) <= REFERENCE_TOLERANCE * true.length + true.uncertainty
    u = np.linspace(0.0, spline.n_segments, 61)[:-1]
    exact = np.array([true.s(x) for x in u])
    bound = REFERENCE_TOLERANCE * true.length + true.uncertainty
    np.testing.assert_allclose(reference.distance_at(u), exact, rtol=0, atol=bound)


# -- error_table ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["benchmark", "track"])
def test_rows_equal_a_measurement_with_quad(name):
    spline = {"benchmark": benchmark, "track": track}[name]()
    queries = 151
    rows = error_table(spline, [3, 16], tolerances=[1e-6], queries=queries, timing=False)
    true = truth(name)
    # the same grid as the module's, up to the reference's length error (<= 1e-13 L)
    distances = np.linspace(0.0, rows[0].length, queries)
    slack = 3 * REFERENCE_TOLERANCE * true.length + true.uncertainty
    for row in rows:
        option = (
            {"samples_per_segment": row.samples_per_segment}
            if row.tolerance is None
            else {"tolerance": row.tolerance}
        )
        table = ArcLengthTable(spline, **option)
        measured = np.max(np.abs(quad_distance_errors(name, table, distances)))
        assert abs(row.max_distance_error - measured) <= slack, row.label
        assert abs(row.length_error - abs(table.length - true.length)) <= slack
        assert abs(row.length - true.length) <= REFERENCE_TOLERANCE * true.length
        # a chord is never longer than its arc: the point moves by at most the distance error
        assert row.max_position_error <= row.max_distance_error + slack
        assert row.max_distance_error <= row.max_error  # the table's own bound holds
        assert row.n_intervals == table.n_intervals
        assert math.isnan(row.build_seconds)
        assert math.isnan(row.query_seconds)
    chord, finer, certified = rows
    assert chord.max_distance_error > 10 * finer.max_distance_error
    assert certified.max_distance_error <= 1e-6 * certified.length


def test_chord_errors_fall_like_k_to_the_minus_two():
    rows = error_table(track(), [8, 16, 32, 64, 128], tolerances=[], queries=501, timing=False)
    assert -2.1 <= decay_order(rows) <= -1.9
    errors = [row.max_distance_error for row in rows]
    assert all(a > 3.5 * b for a, b in itertools.pairwise(errors))


def test_certified_rows_keep_their_tolerance():
    tolerances = [1e-4, 1e-6, 1e-8, 1e-10, 1e-12]
    rows = error_table(track(), [], tolerances=tolerances, queries=501, timing=False)
    assert [row.tolerance for row in rows] == tolerances
    assert [row.samples_per_segment for row in rows] == [None] * 5
    for row in rows:
        assert row.max_distance_error <= row.tolerance * row.length, row.label
        assert row.label == f"certified, {row.tolerance:g}"


def test_a_straight_line_with_uniform_speed_is_exact():
    # equal steps and alpha=0 make P(u) = (u, 2u): the chord table is exact at any k
    line = catmull_rom([[0.0, 0.0], [1.0, 2.0], [2.0, 4.0], [3.0, 6.0]], alpha=0.0)
    np.testing.assert_allclose(line(np.linspace(0, 3, 7), nu=1), [[1.0, 2.0]] * 7, atol=1e-14)
    rows = error_table(line, [1, 2, 7], tolerances=[1e-8], queries=201, timing=False)
    length = 3.0 * math.sqrt(5.0)
    for row in rows:
        assert row.length == pytest.approx(length, rel=1e-14)
        assert row.length_error <= 1e-14 * length
        assert row.max_distance_error <= 1e-14 * length
        assert row.max_position_error <= 1e-14 * length
    assert math.isnan(decay_order(rows))  # nothing above the reference's reach to fit
    assert fewest_samples(line, 1e-10, queries=201) == 1


def test_a_straight_line_with_varying_speed_has_the_exact_length_but_not_the_exact_distances():
    # collinear, monotone: every chord lies on the curve, so the chord sum is the length
    line = catmull_rom([[0.0], [1.0], [4.0], [5.0]], alpha=0.5)
    rows = error_table(line, [2, 8], tolerances=[], queries=401, timing=False)
    for row in rows:
        assert row.length == pytest.approx(5.0, rel=1e-14)
        assert row.length_error <= 1e-14 * 5.0
        # linear interpolation of u where the speed varies: a real distance error
        assert row.max_distance_error > 1e-4
        assert row.max_position_error == pytest.approx(row.max_distance_error, rel=1e-9)


def test_timing_fills_the_time_columns():
    (row,) = error_table(catmull_rom(SMALL), [4], tolerances=[], queries=11)
    assert row.build_seconds > 0.0
    assert row.query_seconds > 0.0


def test_error_table_is_deterministic():
    first = error_table(catmull_rom(SMALL), [5], tolerances=[1e-7], queries=101, timing=False)
    second = error_table(catmull_rom(SMALL), [5], tolerances=[1e-7], queries=101, timing=False)
    assert first == second


def test_format_table_aligns_columns_with_units():
    rows = error_table(track(), [4, 1000], tolerances=[1e-9], queries=101, timing=False)
    lines = format_table(rows).splitlines()
    assert len(lines) == 4
    assert len({len(line) for line in lines}) == 1  # every column right-aligned to one width
    assert lines[0].split("  ")[0] == "table"
    assert "build ms" in lines[0]
    assert "query ns" in lines[0]
    assert lines[2].startswith("chord, k=1000 ")
    assert lines[3].startswith("certified, 1e-09 ")
    assert lines[1].split()[-2:] == ["-", "-"]  # no timing


# -- fewest_samples ------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "tolerance"), [("small", 1e-4), ("small", 3e-6), ("track", 1e-5)])
def test_fewest_samples_meets_the_tolerance_and_one_fewer_does_not(name, tolerance):
    spline = catmull_rom(SMALL) if name == "small" else track()
    k = fewest_samples(spline, tolerance, queries=501)
    below, at = error_table(spline, [k - 1, k], tolerances=[], queries=501, timing=False)
    assert at.max_distance_error <= tolerance * at.length < below.max_distance_error
    # and measured with quad, against the true length
    true = Truth(spline)
    distances = np.linspace(0.0, at.length, 501)
    for count, meets in ((k, True), (k - 1, False)):
        table = ArcLengthTable(spline, samples_per_segment=count)
        error = np.array([true.s(u) for u in table.param_at(distances)]) - distances
        if spline.closed:
            error = (error + 0.5 * true.length) % true.length - 0.5 * true.length
        bound = tolerance * true.length + 3 * REFERENCE_TOLERANCE * true.length + true.uncertainty
        assert bool(np.max(np.abs(error)) <= bound) is meets


def test_fewest_samples_follows_the_k_squared_law_roughly():
    spline = catmull_rom(SMALL)
    coarse, fine = (fewest_samples(spline, t, queries=501) for t in (1e-4, 1e-6))
    assert 8.0 <= fine / coarse <= 12.0  # 100 times smaller error: about 10 times the samples


# -- load_curve ----------------------------------------------------------------------------------


def test_csv_with_header_comments_blanks_and_blank_separators(tmp_path):
    path = tmp_path / "points.txt"
    path.write_text("# my path\n\n x , y \n0, 0  # start\n\n1 2\n3,2.5\n4.0,5e-1\n")
    assert load_curve(path) == catmull_rom(SMALL)
    assert load_curve(path, alpha=0.0, closed=True) == catmull_rom(SMALL, alpha=0.0, closed=True)


def test_json_list_and_saved_spline(tmp_path):
    listed = tmp_path / "points.json"
    listed.write_text(json.dumps(SMALL))
    assert load_curve(listed, tension=0.5) == catmull_rom(SMALL, tension=0.5)
    saved_spline = catmull_rom(SMALL, alpha=1.0, closed=True)
    saved = tmp_path / "spline.JSON"
    body = {"points": SMALL, "tangents": saved_spline.segment_tangents.tolist(), "closed": True}
    saved.write_text(json.dumps(body))
    assert load_curve(saved) == saved_spline
    per_point = tmp_path / "per_point.json"
    per_point.write_text(json.dumps({"points": SMALL, "tangents": SMALL}))
    assert load_curve(per_point) == HermiteSpline(SMALL, SMALL)


def test_clamped_ends(tmp_path):
    path = tmp_path / "points.csv"
    path.write_text("\n".join(",".join(map(str, p)) for p in SMALL))
    ends = [[1.0, 0.0], [0.0, -1.0]]
    assert load_curve(path, end="clamped", end_tangents=ends) == catmull_rom(
        SMALL, end="clamped", end_tangents=ends
    )


# -- the command ---------------------------------------------------------------------------------


def run(argv: list[str], where: Path, *, code: str | None = None) -> subprocess.CompletedProcess:
    environment = os.environ | {"NUMBA_DISABLE_JIT": "1", "MPLBACKEND": "Agg"}
    command = ["-m", "hermite", *argv] if code is None else ["-c", code]
    return subprocess.run(
        [sys.executable, *command],
        cwd=where,
        env=environment,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_the_command_on_the_sample_file(tmp_path):
    argv = ["error", str(SAMPLE_FILE), "--alpha", "0", "--samples", "8", "--certified", "1e-4"]
    argv += ["--queries", "201", "--tolerance", "1e-3", "--plot", "plots/error.png"]
    completed = run(argv, tmp_path)
    assert completed.returncode == 0, completed.stderr
    assert completed.stderr == ""
    lines = completed.stdout.splitlines()
    assert lines[0].startswith(f"{SAMPLE_FILE}: 50 points, 49 segments, open, 3-D; length 317.87")
    assert lines[1].startswith("errors in the curve's units")
    expected = error_table(benchmark(), [8], tolerances=[1e-4], queries=201, timing=False)
    assert lines[2] == format_table(expected).splitlines()[0]  # the header
    for line, row in zip(lines[3:5], expected, strict=True):
        assert line.startswith(row.label)
        cells = line[len(row.label) :].split()
        assert cells[:6] == [
            str(row.n_intervals), f"{row.length_error:.3e}", f"{row.max_distance_error:.3e}",
            f"{row.max_distance_error / row.length:.1e}", f"{row.max_position_error:.3e}",
            f"{row.max_error:.3e}",
        ]  # fmt: skip
        assert float(cells[-1]) > 0.0  # timed (never compared)
    k = fewest_samples(benchmark(), 1e-3, queries=201)
    assert lines[5] == (
        f"--tolerance 0.001: fewest samples per segment with max distance error <= 0.001 x "
        f"length = {1e-3 * expected[0].length:.3e}: {k} (measured: {k} meets it, {k - 1} does not)"
    )
    assert lines[6:] == ["wrote plots/error.png"]
    with Image.open(tmp_path / "plots" / "error.png") as image:
        assert image.format == "PNG"
        assert image.size[0] > 400


def test_the_command_on_a_closed_json_spline(tmp_path):
    spline = catmull_rom(SMALL, closed=True)
    body = {"points": SMALL, "tangents": spline.segment_tangents.tolist(), "closed": True}
    (tmp_path / "loop.json").write_text(json.dumps(body))
    argv = ["error", "loop.json", "--samples", "4", "--certified", "", "--queries", "101"]
    completed = run(argv, tmp_path)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.startswith("loop.json: 4 points, 4 segments, closed, 2-D; length ")
    (row,) = error_table(spline, [4], tolerances=[], queries=101, timing=False)
    assert f"{row.max_distance_error:.3e}" in completed.stdout.splitlines()[3]


# file name, contents (bytes; None: no such file, "dir": a directory), what the line must say
BAD_FILES = [
    pytest.param("nope.csv", None, "cannot read 'nope.csv': No such file or directory",
                 id="missing"),
    pytest.param("folder.csv", "dir", "cannot read 'folder.csv': Is a directory", id="directory"),
    pytest.param("binary.csv", b"\xff\xfe\x00\x01", "'binary.csv': not UTF-8 text",
                 id="not-text"),
    pytest.param("empty.csv", b"", "'empty.csv': 0 points (the file is empty), at least 2",
                 id="empty"),
    pytest.param("header.csv", b"x,y\n# nothing\n", "'header.csv': 0 points, at least 2",
                 id="only-a-header"),
    pytest.param("one.csv", b"x,y\n1,2\n", "'one.csv': 1 point, at least 2", id="one-point"),
    pytest.param("ragged.csv", b"0,0\n1,1\n\n2,2,2\n",
                 "'ragged.csv', line 4: 3 coordinates, but the points before have 2",
                 id="ragged"),
    pytest.param("word.csv", b"x,y\n0,0\n1,east\n", "'word.csv', line 3: 'east' is not a number",
                 id="not-a-number"),
    pytest.param("gap.csv", b"0,0\n1,,1\n", "'gap.csv', line 2: '' is not a number",
                 id="empty-field"),
    pytest.param("late.csv", b"0,0\nx,y\n", "'late.csv', line 2: 'x' is not a number",
                 id="header-after-data"),
    pytest.param("nan.csv", b"0,0\nnan,1\n", "'nan.csv', line 2: nan is not a finite number",
                 id="nan"),
    pytest.param("inf.csv", b"0 0\n1 -inf\n", "'inf.csv', line 2: -inf is not a finite number",
                 id="infinity"),
    pytest.param("broken.json", b'[[0, 0],\n [1, ', "'broken.json', line 2: not JSON",
                 id="json-broken"),
    pytest.param("number.json", b"42", "'number.json': the file must hold a list of points or "
                 "an object with 'points'", id="json-number"),
    pytest.param("keys.json", b'{"pts": [[0, 0], [1, 1]]}', "got ['pts']", id="json-no-points"),
    pytest.param("extra.json", b'{"points": [[0, 0], [1, 1]], "knots": [0, 1]}',
                 "got ['knots', 'points']", id="json-unknown-key"),
    pytest.param("flat.json", b'{"points": 7}', "'flat.json': 'points' must be a list of points, "
                 "got a number", id="json-points-not-a-list"),
    pytest.param("word.json", b'[[0, 0], [1, "a"]]', "'word.json', points[1]: a point must be "
                 'a list of numbers, got [1, "a"]', id="json-not-a-number"),
    pytest.param("bool.json", b"[[0, 0], [true, 1]]", "'bool.json', points[1]: a point must be",
                 id="json-boolean"),
    pytest.param("bare.json", b"[[0, 0], 1]", "'bare.json', points[1]: a point must be",
                 id="json-point-not-a-list"),
    pytest.param("ragged.json", b"[[0, 0], [1, 1, 1]]",
                 "'ragged.json', points[1]: 3 coordinates, but the points before have 2",
                 id="json-ragged"),
    pytest.param("nan.json", b"[[0, 0], [NaN, 1]]",
                 "'nan.json', points[1]: nan is not a finite number", id="json-nan"),
    pytest.param("one.json", b"[[0, 0]]", "'one.json': 1 point, at least 2", id="json-one-point"),
    pytest.param("closed.json", b'{"points": [[0, 0], [1, 1]], "closed": "yes"}',
                 "'closed.json': 'closed' must be true or false, got 'yes'", id="json-closed"),
    pytest.param("tangents.json", b'{"points": [[0, 0], [1, 1]], "tangents": [[1, 0]]}',
                 "'tangents.json': 'tangents': `tangents` must have shape (2, 2)",
                 id="json-tangents"),
    pytest.param("same.csv", b"1,1\n1,1\n", "`spline` has length zero", id="zero-length"),
]  # fmt: skip


def make(where: Path, name: str, contents: bytes | str | None) -> None:
    if contents == "dir":
        (where / name).mkdir()
    elif contents is not None:
        (where / name).write_bytes(contents)


@pytest.mark.parametrize(("name", "contents", "phrase"), BAD_FILES)
def test_a_bad_file_is_one_line_and_status_2(tmp_path, name, contents, phrase):
    make(tmp_path, name, contents)
    argv = ["error", name, "--samples", "2", "--certified", "", "--queries", "11"]
    completed = run(argv, tmp_path)
    out, err = completed.stdout, completed.stderr
    assert "Traceback" not in out + err, err
    assert completed.returncode == 2, err
    assert out == ""
    assert err.count("\n") == 1, err
    assert err.startswith("python -m hermite error: error: "), err
    assert phrase in err
    assert name in err


@pytest.mark.parametrize(("name", "contents", "phrase"), BAD_FILES)
def test_a_bad_file_stops_main_with_status_2(tmp_path, monkeypatch, capsys, name, contents, phrase):
    make(tmp_path, name, contents)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:
        main(["error", name, "--samples", "2", "--queries", "11"])
    assert stop.value.code == 2
    output = capsys.readouterr()
    assert output.out == ""
    assert output.err.count("\n") == 1
    assert phrase in output.err


# argv after "error FILE", the phrase of the one error line (after argparse's usage lines)
BAD_OPTIONS = [
    pytest.param(["--samples", "8,x"], "--samples: must be whole numbers", id="samples-word"),
    pytest.param(["--samples", "0,8"], "--samples: each must lie in [1, 1000000]", id="samples-0"),
    pytest.param(["--samples", ""], "--samples: each must lie in", id="samples-empty"),
    pytest.param(["--tolerance", "0.5"], "--tolerance: must lie in [1e-11, 0.1]", id="tolerance"),
    pytest.param(["--tolerance", "nan"], "--tolerance: must lie in", id="tolerance-nan"),
    pytest.param(["--certified", "1e-6,x"], "--certified: must be numbers", id="certified-word"),
    pytest.param(["--certified", "1"], "--certified: each must lie in [1e-14, 0.1]",
                 id="certified"),
    pytest.param(["--queries", "1"], "--queries: must lie in [2, 1000000], got 1", id="queries"),
    pytest.param(["--plot", "out.xyz"], "--plot: must end in one of .avif", id="plot-format"),
    pytest.param(["--plot", "points.csv/out.png"], "--plot: 'points.csv' is a file, not a "
                 "directory", id="plot-under-a-file"),
    pytest.param(["--end-tangents", "1,a"], "--end-tangents: must be numbers", id="tangents-word"),
]  # fmt: skip

# option values that catmull_rom refuses: one line, the option named as on the command line
REFUSED_OPTIONS = [
    pytest.param(["--alpha", "2"], "--alpha must lie in [0, 1], got 2.0", id="alpha"),
    pytest.param(["--end", "clamped"], "--end-tangents is required with end='clamped'",
                 id="clamped-without-tangents"),
    pytest.param(["--end", "clamped", "--end-tangents", "1,0,1"],
                 "--end-tangents must have shape (2, 2)", id="clamped-odd"),
    pytest.param(["--closed", "--end", "natural"], "--end and --end-tangents do not apply to "
                 "closed splines", id="closed-with-end"),
]  # fmt: skip


@pytest.fixture
def points_file(tmp_path, monkeypatch):
    (tmp_path / "points.csv").write_text("\n".join(",".join(map(str, p)) for p in SMALL))
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize(("argv", "phrase"), BAD_OPTIONS)
def test_a_bad_option_is_a_usage_error(points_file, capsys, argv, phrase):
    with pytest.raises(SystemExit) as stop:
        main(["error", "points.csv", *argv])
    assert stop.value.code == 2
    output = capsys.readouterr()
    assert output.out == ""  # found before any work
    lines = output.err.splitlines()
    assert lines[-1].startswith(f"python -m hermite error: error: {phrase}"), output.err
    assert all(line.startswith(("usage: ", " ")) for line in lines[:-1])
    assert sorted(p.name for p in points_file.iterdir()) == ["points.csv"]


@pytest.mark.parametrize(("argv", "phrase"), REFUSED_OPTIONS)
def test_an_option_the_curve_refuses_is_one_line(points_file, capsys, argv, phrase):
    with pytest.raises(SystemExit) as stop:
        main(["error", "points.csv", "--queries", "11", *argv])
    assert stop.value.code == 2
    output = capsys.readouterr()
    assert output.out == ""
    assert output.err == f"python -m hermite error: error: {phrase}" + output.err.split(phrase)[1]
    assert output.err.count("\n") == 1


def test_plot_without_matplotlib_says_what_to_install(points_file):
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "from hermite.__main__ import main\n"
        "main(['error', 'points.csv', '--plot', 'out.png'])\n"
    )
    completed = run([], points_file, code=code)
    assert completed.returncode == 2
    assert "Traceback" not in completed.stderr
    assert completed.stderr.splitlines()[-1] == (
        "python -m hermite error: error: --plot: needs matplotlib: pip install 'hermite[demo]'"
    )
    assert not (points_file / "out.png").exists()


def test_help_describes_the_formats(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["error", "--help"])
    assert stop.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "CSV (one point a line, commas or blanks, optional header, # comments)" in text
    assert '{"points": ..., "tangents": ..., "closed": ...}' in text
    assert "Exit status: 2 for a bad argument" in text


@pytest.mark.skipif(sys.platform != "linux", reason="uses /dev/full")
def test_a_plot_that_cannot_be_written_is_status_1(points_file, capsys):
    (points_file / "full.png").symlink_to("/dev/full")  # every write fails with ENOSPC
    with pytest.raises(SystemExit) as stop:
        main(["error", "points.csv", "--samples", "2", "--certified", "", "--queries", "11",
              "--plot", "full.png"])  # fmt: skip
    assert stop.value.code == 1
    output = capsys.readouterr()
    assert output.err.count("\n") == 1
    assert output.err.startswith("python -m hermite error: error: --plot: writing 'full.png' ")
    assert "No space left on device" in output.err
    assert "wrote" not in output.out
