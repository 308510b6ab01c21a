"""``python -m hermite demo`` and ``car`` fail in one line, never with a traceback.

Each bad ``--save``, ``--out``, ``--frames`` or ``--speed`` is run twice: as a real
``python -m hermite`` process (what a user sees: no traceback, the exit status, one error line
naming the argument) and in this process (the same message, and the lines count for coverage).

The subprocesses run with ``NUMBA_DISABLE_JIT=1``: they stop before any kernel runs, or after
two frames, and importing the package with the JIT off takes about half as long here (about
0.8-1.3 s a run against 1.5-2 s).

Root ignores permission bits, so the places that cannot be written are ones the system refuses
to anyone: ``/sys`` (sysfs makes no new files or directories, even for root), a path under a
regular file, an existing directory where a file should go, and ``/dev/full`` (every write
fails with ENOSPC), which lets the output checks pass and the writing itself fail.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import matplotlib as mpl
import matplotlib.pyplot as plt
import pytest
from PIL import Image

from hermite.__main__ import MAX_FRAMES, MAX_GIF_FRAMES, main

linux = pytest.mark.skipif(sys.platform != "linux", reason="uses /sys and /dev/full")
NO_FFMPEG = "/nonexistent/ffmpeg"

# argv, exit status, the argument the message names, a phrase of the message
USAGE_ERRORS = [
    pytest.param(
        ["demo", "--save", "notes.txt"], "--save", "'notes.txt' is a file, not a directory",
        id="save-is-a-file",
    ),
    pytest.param(
        ["demo", "--save", "notes.txt/images"], "--save", "'notes.txt' is a file, not a directory",
        id="save-under-a-file",
    ),
    pytest.param(
        ["demo", "--save", "/sys/hermite-demo"], "--save",
        "cannot create the directory '/sys/hermite-demo': Operation not permitted",
        id="save-unwritable", marks=linux,
    ),
    pytest.param(["demo", "--save", ""], "--save", "must not be empty", id="save-empty"),
    pytest.param(
        ["car", "--out", "car.png"], "--out", "must end in .gif or .mp4, got 'car.png'",
        id="out-png",
    ),
    pytest.param(
        ["car", "--out", "car"], "--out", "must end in .gif or .mp4, got 'car'",
        id="out-no-extension",
    ),
    pytest.param(["car", "--out", ""], "--out", "must not be empty", id="out-empty"),
    pytest.param(
        ["car", "--out", "car.mp4"], "--out", "asks for an MP4, but ffmpeg is not installed",
        id="out-mp4-without-ffmpeg",
    ),
    pytest.param(
        ["car", "--out", "/sys/car.gif"], "--out", "cannot write in '/sys': Permission denied",
        id="out-unwritable-directory", marks=linux,
    ),
    pytest.param(
        ["car", "--out", "notes.txt/car.gif"], "--out", "'notes.txt' is a file, not a directory",
        id="out-under-a-file",
    ),
    pytest.param(
        ["car", "--out", "taken.gif"], "--out", "'taken.gif' is a directory",
        id="out-is-a-directory",
    ),
    pytest.param(
        ["car", "--frames", str(MAX_FRAMES + 1)], "--frames",
        f"at most {MAX_FRAMES} frames a lap, got {MAX_FRAMES + 1}", id="frames-over-the-cap",
    ),
    pytest.param(
        ["car", "--out", "big.gif", "--frames", "1000000000"], "--frames",
        f"at most {MAX_FRAMES} frames a lap, got 1000000000", id="frames-a-billion",
    ),
    pytest.param(
        ["car", "--out", "big.gif", "--frames", str(MAX_GIF_FRAMES + 1)], "--frames",
        f"at most {MAX_GIF_FRAMES} frames for a GIF", id="frames-over-the-gif-cap",
    ),
]  # fmt: skip

# checked in this process only: the same code paths as above, other inputs
MORE_USAGE_ERRORS = [
    pytest.param(
        ["car", "--out", "/dev/null/car.gif"], "--out", "'/dev/null' is not a directory",
        id="out-under-a-device", marks=linux,
    ),
    pytest.param(
        ["car", "--out", "pipe.gif"], "--out", "cannot write 'pipe.gif': No such device",
        id="out-is-a-fifo-nobody-reads", marks=linux,
    ),
    pytest.param(["car", "--frames", "0"], "--frames", "must be at least 1, got 0", id="frames-0"),
    pytest.param(
        ["car", "--speed", "1e-320"], "--speed", "must lie in [0.01, 10000] m/s", id="speed-tiny",
    ),
    pytest.param(
        ["car", "--speed", "nan"], "--speed", "must lie in [0.01, 10000] m/s", id="speed-nan",
    ),
    # the caps themselves are allowed: these get as far as the output's name
    pytest.param(
        ["car", "--out", "car.avi", "--frames", str(MAX_FRAMES)], "--out", "must end in",
        id="frames-at-the-cap",
    ),
    pytest.param(
        ["car", "--out", "notes.txt/car.gif", "--frames", str(MAX_GIF_FRAMES)], "--out",
        "'notes.txt' is a file", id="frames-at-the-gif-cap",
    ),
]  # fmt: skip

WRITE_FAILURES = [
    pytest.param(
        ["car", "--out", "full.gif", "--frames", "2"], "--out",
        "writing 'full.gif' failed: [Errno 28] No space left on device", id="out-disk-full",
        marks=linux,
    ),
    pytest.param(
        ["demo", "--save", "full"], "--save",
        "writing to 'full' failed: [Errno 28] No space left on device", id="save-disk-full",
        marks=linux,
    ),
]  # fmt: skip


@pytest.fixture
def workspace(tmp_path, monkeypatch):
    """A directory to run in: a regular file, a directory named like a GIF, and dead ends."""
    (tmp_path / "notes.txt").write_text("not a directory\n", encoding="utf-8")
    (tmp_path / "taken.gif").mkdir()
    if sys.platform == "linux":
        os.mkfifo(tmp_path / "pipe.gif")
        (tmp_path / "full.gif").symlink_to("/dev/full")
        (tmp_path / "full").mkdir()
        (tmp_path / "full" / "explainer.png").symlink_to("/dev/full")
    # matplotlib looks for ffmpeg where this says: nowhere, so an MP4 cannot be written
    rc = tmp_path / "matplotlibrc"
    rc.write_text(f"animation.ffmpeg_path: {NO_FFMPEG}\n", encoding="utf-8")
    monkeypatch.setitem(mpl.rcParams, "animation.ffmpeg_path", NO_FFMPEG)
    monkeypatch.chdir(tmp_path)
    yield tmp_path
    plt.close("all")


def _listing(directory: Path) -> list[str]:
    return sorted(str(path.relative_to(directory)) for path in directory.rglob("*"))


def _run(argv: list[str], where: Path) -> subprocess.CompletedProcess[str]:
    environment = os.environ | {
        "NUMBA_DISABLE_JIT": "1",
        "MATPLOTLIBRC": str(where / "matplotlibrc"),
        "MPLBACKEND": "Agg",
    }
    return subprocess.run(
        [sys.executable, "-m", "hermite", *argv],
        cwd=where,
        env=environment,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _check_error_line(stderr: str, argv: list[str], flag: str, phrase: str) -> str:
    """The one error line: the program and command, the argument, then the problem."""
    lines = stderr.splitlines()
    errors = [line for line in lines if "error:" in line]
    assert len(errors) == 1, stderr
    assert lines[-1] == errors[0], stderr
    assert errors[0].startswith(f"python -m hermite {argv[0]}: error: {flag}: "), stderr
    assert phrase in errors[0], stderr
    return errors[0]


@pytest.mark.parametrize(("argv", "flag", "phrase"), USAGE_ERRORS)
def test_a_bad_argument_is_one_line_and_status_2(workspace, argv, flag, phrase):
    before = _listing(workspace)
    run = _run(argv, workspace)
    assert "Traceback" not in run.stdout + run.stderr, run.stderr
    assert run.returncode == 2, run.stderr
    _check_error_line(run.stderr, argv, flag, phrase)
    # argparse's usage lines come first, and nothing else
    assert all(line.startswith(("usage: ", " ")) for line in run.stderr.splitlines()[:-1])
    assert _listing(workspace) == before  # found before any work: nothing was written


@pytest.mark.parametrize(("argv", "flag", "phrase"), USAGE_ERRORS + MORE_USAGE_ERRORS)
def test_a_bad_argument_stops_main_with_status_2(workspace, capsys, argv, flag, phrase):
    before = _listing(workspace)
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    output = capsys.readouterr()
    _check_error_line(output.err, argv, flag, phrase)
    assert output.out == ""
    assert _listing(workspace) == before


@pytest.mark.parametrize(("argv", "flag", "phrase"), WRITE_FAILURES[:1])
def test_a_failure_while_writing_is_one_line_and_status_1(workspace, argv, flag, phrase):
    run = _run(argv, workspace)
    assert "Traceback" not in run.stdout + run.stderr, run.stderr
    assert run.returncode == 1, run.stderr
    assert run.stderr.count("\n") == 1  # not a usage error: no usage line
    _check_error_line(run.stderr, argv, flag, phrase)
    assert "wrote" not in run.stdout


@pytest.mark.parametrize(("argv", "flag", "phrase"), WRITE_FAILURES)
def test_a_failure_while_writing_stops_main_with_status_1(workspace, capsys, argv, flag, phrase):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 1
    output = capsys.readouterr()
    assert output.err.count("\n") == 1
    _check_error_line(output.err, argv, flag, phrase)
    assert "wrote" not in output.out


def test_car_out_creates_missing_directories(workspace):
    run = _run(["car", "--out", "new/deeper/car.gif", "--frames", "2"], workspace)
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
    assert run.stdout.startswith("wrote new/deeper/car.gif: 2 frames")
    with Image.open(workspace / "new" / "deeper" / "car.gif") as gif:
        assert gif.n_frames == 2
    # the writability probe leaves nothing behind
    assert _listing(workspace / "new") == ["deeper", "deeper/car.gif"]


def test_help_documents_the_rules(capsys):
    for command in ("demo", "car"):
        with pytest.raises(SystemExit) as stop:
            main([command, "--help"])
        assert stop.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "DIR and missing parents are created" in text
    assert "missing parents are created" in text.split("--out FILE")[-1]
    assert f"at most {MAX_FRAMES}; {MAX_GIF_FRAMES} for a GIF" in text
    assert text.count("Exit status: 2 for a bad argument") == 2
