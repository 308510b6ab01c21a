"""``python -m hermite``: the explainer, the car, the samples-versus-error table, or a path.

- ``python -m hermite demo [--port N] [--no-browser] [--save DIR]``: the interactive
  explainer, a web page served on ``127.0.0.1`` (:mod:`hermite.explainer`; a free port unless
  ``--port``). It prints the address as ``http://127.0.0.1:PORT/`` on its own line, opens it
  in the default browser unless ``--no-browser`` (or there is no display), and stops on
  Ctrl-C. With ``--save`` it serves nothing and writes the explainer's figures (PNG and GIF,
  :mod:`hermite.demo`) to ``DIR`` instead; ``DIR`` and any missing parent directories are
  created.
- ``python -m hermite car [--out FILE] [--mode up_vector] [--frames N] [--speed V]``: the car
  on the 3D track (:mod:`hermite.car`), live in a window or written to ``FILE``, a ``.gif`` or
  an ``.mp4`` (which needs ffmpeg); missing parent directories of ``FILE`` are created.
  ``N`` is at most ``MAX_FRAMES`` (100,000), and at most ``MAX_GIF_FRAMES`` (1,000) for a GIF;
  ``V`` lies in ``SPEED_RANGE`` (0.01 to 10,000 m/s).
- ``python -m hermite warm-up``: compile every kernel into numba's cache now, with a progress
  bar, so that no later first call pauses (see :func:`hermite.warm_up`).
- ``python -m hermite error FILE [--alpha A] [--tension T] [--closed] [--end E]
  [--end-tangents LIST] [--samples LIST] [--certified LIST] [--tolerance T] [--queries N]
  [--plot OUT]``: how many samples per segment a chord arc-length table needs on the curve
  through the points in ``FILE`` (CSV, or JSON: a list of points or a saved spline; formats
  in :mod:`hermite.accuracy`). Prints chord tables of 2 to 1024 samples per segment (or
  ``--samples``, e.g. ``8,64,512``) and certified tables of tolerance 1e-6 to 1e-12 (or
  ``--certified``) against the reference, in the curve's units, measured at ``--queries``
  distances (10001); ``--tolerance T`` adds the fewest samples per segment whose max distance
  error is at most ``T`` times the length (measured); ``--plot OUT`` saves the log-log plot
  (PNG, SVG, PDF, ... by its extension; matplotlib). ``--end clamped`` takes its start and
  end tangents from ``--end-tangents`` (``2 * dim`` numbers). A file that cannot be read or
  holds no curve stops it with one line naming the file and its line (CSV) or point (JSON).
- ``python -m hermite`` or ``python -m hermite path``: print points along a Catmull-Rom path.

Drawing with matplotlib (``demo --save``, ``car`` and ``error --plot``) needs
``pip install 'hermite[demo]'``; the explainer page needs nothing beyond hermite's own
dependencies.

Errors never show a traceback: the program prints one line naming the argument and the
problem, ``python -m hermite car: error: --out: ...``, on standard error, and exits with

- status 2 for a usage error: a bad argument value, found before any work is done (for
  ``demo``, a port out of range or one already taken). Besides
  argparse's own checks (which also print the usage line first), these are frame counts and
  speeds out of range, output names that are neither ``.gif`` nor ``.mp4``, an MP4 without
  ffmpeg, and output places that cannot be written: the output directory is created and a
  probe file made and removed in it before anything is computed or drawn, so a path under a
  regular file, an existing file given as ``--save``, an existing directory given as
  ``--out`` or a place the system refuses (read-only, ``/sys``) fails at once;
- status 1 when writing fails after the work has begun (a full disk, a device that refuses the
  data, ffmpeg failing).
"""

from __future__ import annotations

import argparse
import errno
import os
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np

from hermite import HermiteSpline, accuracy, catmull_rom
from hermite.frames import FrameMode

# Window and MP4 output draw frame by frame in constant memory, so this bounds time: at about
# 0.1 s per frame drawn it is hours of drawing, and at the default speed 10,000 frames a second,
# past any screen's rate.
MAX_FRAMES = 100_000
# matplotlib's GIF writer keeps every frame (about 2 MB each at the car's 803 x 512 pixels) in
# memory until it writes the file at the end: 1,000 frames (a 60 fps lap at the default speed
# fits) is about 2 GB.
MAX_GIF_FRAMES = 1_000
# metres per second: the lap time (147 m / speed) and frame rate stay far from overflow
SPEED_RANGE = (0.01, 10_000.0)
_EXIT_STATUS = (
    "Errors print one line and no traceback. Exit status: 2 for a bad argument, found before "
    "any work (the output place is checked, and its missing directories created, before the "
    "first frame is drawn); 1 when writing fails after the work has begun."
)


def run_warm_up() -> None:
    """Compile every kernel, one progress line per kernel, then the total time."""
    import time

    import hermite

    start = time.perf_counter()
    width = 30

    def show(done: int, total: int, name: str) -> None:
        filled = width * done // total
        bar = "#" * filled + "." * (width - filled)
        print(f"[{bar}] {done:>3}/{total} {name}", flush=True)

    hermite.warm_up(progress=show)
    print(f"warm: every kernel compiled or loaded in {time.perf_counter() - start:.1f} s")


def print_path() -> None:
    """Print a centripetal Catmull-Rom path sampled at quarter steps of its parameter."""
    waypoints = np.array([[0.0, 0.0, 0.0], [4.0, 1.0, 0.5], [5.0, 5.0, 1.0], [1.0, 6.0, 0.0]])
    path = catmull_rom(waypoints, alpha=0.5, closed=True)
    u = np.linspace(0.0, path.n_segments, 4 * path.n_segments + 1)
    points = path(u)
    print(f"{path!r}: centripetal Catmull-Rom through {len(waypoints)} waypoints")
    print(f"{'u':>6} {'x':>9} {'y':>9} {'z':>9}")
    for param, (x, y, z) in zip(u, points, strict=True):
        print(f"{param:6.2f} {x:9.4f} {y:9.4f} {z:9.4f}")


def _use_window(wanted: bool) -> bool:
    """Pick matplotlib's backend: a window if wanted and possible, else files (Agg)."""
    import matplotlib as mpl

    from hermite.car import has_display

    if wanted and has_display():
        return True
    mpl.use("Agg")
    return False


def output_problem(directory: str | Path, names: Sequence[str]) -> str | None:
    """Why the files ``names`` cannot be written in ``directory``, or ``None`` if they can.

    Creates ``directory`` and its missing parents, then makes and removes a probe file in it
    and opens (without truncating) those of ``names`` that exist, so that what the system
    refuses shows before any work rather than after it. The problem is a phrase such as
    ``"'notes.txt' is a file, not a directory"``.
    """
    folder = Path(directory)
    try:
        for place in (folder, *folder.parents):
            if place.is_dir():
                break
            if place.is_file():
                return f"{str(place)!r} is a file, not a directory"
            if place.is_symlink() or place.exists():
                return f"{str(place)!r} is not a directory"
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        return f"cannot create the directory {str(folder)!r}: {error.strerror or error}"
    targets = [folder / name for name in names]
    for target in targets:
        if target.is_dir():
            return f"{str(target)!r} is a directory"
    try:
        handle, probe = tempfile.mkstemp(prefix=".hermite-probe-", dir=folder)
        os.close(handle)
        os.remove(probe)
    except OSError as error:
        return f"cannot write in {str(folder)!r}: {error.strerror or error}"
    for target in targets:
        try:
            if target.exists():
                os.close(os.open(target, os.O_WRONLY | os.O_APPEND | os.O_NONBLOCK))
        except OSError as error:
            return f"cannot write {str(target)!r}: {error.strerror or error}"
    return None


def _fail(parser: argparse.ArgumentParser, message: str) -> NoReturn:
    """Exit with status 1 and one line: a failure while writing, not a usage error."""
    parser.exit(1, f"{parser.prog}: error: {message}\n")


def run_demo(
    parser: argparse.ArgumentParser,
    save: str | None,
    port: int,
    open_browser: bool,
) -> None:
    """Serve the explainer page on ``127.0.0.1`` until Ctrl-C, or write its figures to ``save``."""
    if save is not None:
        save_figures(parser, save)
        return
    if not 0 <= port <= 65535:
        parser.error(f"--port: must lie in [0, 65535] (0 picks a free port), got {port}")
    from hermite.explainer import serve

    try:
        serve(port, open_browser=open_browser)
    except OSError as error:
        if error.errno not in (errno.EADDRINUSE, errno.EACCES, errno.EADDRNOTAVAIL):
            raise
        parser.error(f"--port: cannot listen on 127.0.0.1:{port}: {error.strerror or error}")


def save_figures(parser: argparse.ArgumentParser, save: str) -> None:
    """Write the explainer's figures (PNG and GIF, drawn by matplotlib) into ``save``."""
    if save == "":
        parser.error("--save: must not be empty: name a directory")
    try:
        import matplotlib as mpl
    except ImportError:
        parser.error("--save: needs matplotlib: pip install 'hermite[demo]'")
    mpl.use("Agg")
    from hermite.demo import SAVED_FILES

    problem = output_problem(save, SAVED_FILES)
    if problem is not None:
        parser.error(f"--save: {problem}")
    from hermite.demo import save as save_files

    try:
        written = save_files(save)
    except (OSError, subprocess.CalledProcessError) as error:
        _fail(parser, f"--save: writing to {save!r} failed: {error}")
    for path in written:
        print(f"wrote {path}")


def _stop(parser: argparse.ArgumentParser, message: str) -> NoReturn:
    """Exit with status 2 and one line, no usage: the command line was fine, the file is not."""
    parser.exit(2, f"{parser.prog}: error: {message}\n")


def _entries(text: str) -> list[str]:
    """The entries of a list option: ``"8, 64,512"`` or ``"8 64 512"``."""
    return text.replace(",", " ").split()


def run_error(parser: argparse.ArgumentParser, arguments: argparse.Namespace) -> None:
    """Print the samples-versus-error table for the curve in ``arguments.file``."""
    try:
        samples = [int(entry) for entry in _entries(arguments.samples)]
    except ValueError:
        parser.error(
            f"--samples: must be whole numbers, such as 8,64,512, got {arguments.samples!r}"
        )
    if not samples or not all(1 <= k <= 1_000_000 for k in samples):
        parser.error(f"--samples: each must lie in [1, 1000000], got {arguments.samples!r}")
    try:
        certified = [float(entry) for entry in _entries(arguments.certified)]
    except ValueError:
        parser.error(
            f"--certified: must be numbers, such as 1e-6,1e-10, got {arguments.certified!r}"
        )
    if not all(1e-14 <= t <= 0.1 for t in certified):
        parser.error(f"--certified: each must lie in [1e-14, 0.1], got {arguments.certified!r}")
    tolerance = arguments.tolerance
    if tolerance is not None and not 1e-11 <= tolerance <= 0.1:
        parser.error(
            f"--tolerance: must lie in [1e-11, 0.1] (relative to the length), got {tolerance}"
        )
    if not 2 <= arguments.queries <= 1_000_000:
        parser.error(f"--queries: must lie in [2, 1000000], got {arguments.queries}")
    if arguments.plot is not None:
        _check_plot(parser, arguments.plot)
    end_tangents = None
    if arguments.end_tangents is not None:
        try:
            end_tangents = np.array([float(x) for x in _entries(arguments.end_tangents)])
        except ValueError:
            parser.error(f"--end-tangents: must be numbers, got {arguments.end_tangents!r}")
        end_tangents = end_tangents.reshape(2, -1) if end_tangents.size % 2 == 0 else end_tangents
    options = {"alpha": arguments.alpha, "tension": arguments.tension, "end": arguments.end}
    try:
        curve = accuracy.load_curve(
            arguments.file, closed=arguments.closed, end_tangents=end_tangents, **options
        )
    except OSError as error:
        _stop(parser, f"cannot read {arguments.file!r}: {error.strerror}")
    except ValueError as error:
        message = str(error).removeprefix("`path` ")
        for name in ("alpha", "tension", "end", "end_tangents"):  # catmull_rom's arguments
            message = message.replace(f"`{name}`", "--" + name.replace("_", "-"))
        _stop(parser, message)
    try:
        rows = accuracy.error_table(curve, samples, tolerances=certified, queries=arguments.queries)
        fewest = None if tolerance is None else accuracy.fewest_samples(
            curve, tolerance, queries=arguments.queries
        )  # fmt: skip
    except ValueError as error:  # a curve of length zero
        _stop(parser, f"{arguments.file!r}: {error}")
    _print_error_table(arguments.file, curve, rows)
    if fewest is not None:
        _print_fewest(tolerance, rows[0].length, fewest)
    if arguments.plot is not None:
        _save_plot(parser, arguments.plot, arguments.file, rows)


def _print_fewest(tolerance: float, length: float, fewest: int) -> None:
    """The answer to ``--tolerance``."""
    below = f", {fewest - 1} does not" if fewest > 1 else ""
    print(
        f"--tolerance {tolerance:g}: fewest samples per segment with max distance error <= "
        f"{tolerance:g} x length = {tolerance * length:.3e}: {fewest} (measured: {fewest} "
        f"meets it{below})"
    )


def _print_error_table(file: str, curve: HermiteSpline, rows: Sequence[accuracy.ErrorRow]) -> None:
    shape = "closed" if curve.closed else "open"
    segments = f"{curve.n_segments} segment{'s' * (curve.n_segments != 1)}"
    print(f"{file}: {curve.points.shape[0]} points, {segments}, {shape}, "
          f"{curve.dim}-D; length {rows[0].length:.10g} (certified table at "
          f"{accuracy.REFERENCE_TOLERANCE:g}, the reference)")  # fmt: skip
    print("errors in the curve's units, the largest over evenly spread distances; relative ="
          " max dist err / length; times for information")  # fmt: skip
    print(accuracy.format_table(rows))
    order = accuracy.decay_order(rows)
    if not np.isnan(order):
        print(f"chord tables: max distance error ~ k^{order:.2f} (fitted over k >= 8)")


def _check_plot(parser: argparse.ArgumentParser, plot: str) -> None:
    """Before any work: matplotlib is there, the format is known, the place can be written."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        parser.error("--plot: needs matplotlib: pip install 'hermite[demo]'")
    formats = Figure().canvas.get_supported_filetypes()
    suffix = Path(plot).suffix.lower().lstrip(".")
    if suffix not in formats:
        parser.error(f"--plot: must end in one of .{', .'.join(sorted(formats))}, got {plot!r}")
    target = Path(plot)
    problem = output_problem(target.parent, [target.name])
    if problem is not None:
        parser.error(f"--plot: {problem}")


def _save_plot(
    parser: argparse.ArgumentParser, plot: str, file: str, rows: Sequence[accuracy.ErrorRow]
) -> None:
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.6, 4.2), layout="tight")
    axes = figure.add_subplot()
    accuracy.draw_error_table(rows, axes)
    axes.set_title(f"{Path(file).name}: length {rows[0].length:.6g}", fontsize=9)
    try:
        figure.savefig(plot, dpi=120)
    except OSError as error:
        _fail(parser, f"--plot: writing {plot!r} failed: {error}")
    print(f"wrote {plot}")


def run_car(
    parser: argparse.ArgumentParser, out: str | None, mode: FrameMode, n_frames: int, speed: float
) -> None:
    """Drive the car for a lap, in a window or into the animation file ``out``."""
    from hermite.car import animation_problem

    if out is not None:
        problem = animation_problem(out)
        if problem is not None:
            parser.error(f"--out: {problem}")
    window = _use_window(out is None)
    if not window and out is None:
        out = "car.gif"
        print("no display: writing the animation to a file instead")
    if out is not None:
        if out.lower().endswith(".gif") and n_frames > MAX_GIF_FRAMES:
            parser.error(
                f"--frames: at most {MAX_GIF_FRAMES} frames for a GIF, which holds every frame "
                f"in memory until it is written, got {n_frames} (an .mp4 takes {MAX_FRAMES})"
            )
        target = Path(out)
        problem = output_problem(target.parent, [target.name])
        if problem is not None:
            parser.error(f"--out: {problem}")
    import matplotlib.pyplot as plt

    from hermite.car import CarRide, animate, animation_writer

    ride = CarRide(speed=speed, mode=mode)
    # real time: the lap takes as long on screen as at `speed`
    writer = None if out is None else animation_writer(out, max(1, round(n_frames / ride.lap_time)))
    animation = animate(ride, n_frames=n_frames)
    if out is None:
        plt.show()
        return
    try:
        animation.save(out, writer=writer)
    except (OSError, subprocess.CalledProcessError) as error:
        _fail(parser, f"--out: writing {out!r} failed: {error}")
    print(f"wrote {out}: {n_frames} frames, one {ride.table.length:.1f} m lap at {speed} m/s")


def main(argv: Sequence[str] | None = None) -> None:
    """Parse the command line and run the chosen program."""
    parser = argparse.ArgumentParser(
        prog="python -m hermite", description=__doc__.splitlines()[0], epilog=_EXIT_STATUS
    )
    commands = parser.add_subparsers(dest="command")
    demo = commands.add_parser(
        "demo",
        help="the interactive Hermite spline explainer, a page in the browser",
        epilog=_EXIT_STATUS,
    )
    demo.add_argument(
        "--port", type=int, default=0, help="serve on this port (default: a free one)"
    )
    demo.add_argument(
        "--no-browser",
        dest="open_browser",
        action="store_false",
        help="print the URL but do not open a browser",
    )
    demo.add_argument(
        "--save",
        metavar="DIR",
        help="write the figures (PNG, GIF) to DIR instead, with no browser or server; "
        "DIR and missing parents are created; needs matplotlib",
    )
    car = commands.add_parser(
        "car", help="a car driving along a closed 3D track", epilog=_EXIT_STATUS
    )
    car.add_argument(
        "--out",
        metavar="FILE",
        help="write the lap to FILE (.gif, or .mp4 with ffmpeg); missing parents are created",
    )
    car.add_argument(
        "--mode", choices=["rotation_minimizing", "up_vector"], default="rotation_minimizing"
    )
    car.add_argument(
        "--frames",
        type=int,
        default=150,
        help=f"frames per lap (default 150, at most {MAX_FRAMES}; {MAX_GIF_FRAMES} for a GIF)",
    )
    car.add_argument(
        "--speed",
        type=float,
        default=15.0,
        help=f"metres per second (default 15, from {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g})",
    )
    error = commands.add_parser(
        "error",
        help="samples per segment against arc-length error, for the curve through FILE's points",
        epilog="Errors print one line and no traceback. Exit status: 2 for a bad argument (found "
        "before any work) or a FILE that cannot be read or holds no curve (naming FILE and the "
        "line or point); 1 when writing the plot fails.",
    )
    error.add_argument(
        "file",
        metavar="FILE",
        help="CSV (one point a line, commas or blanks, optional header, # comments) or .json "
        '(a list of points, or {"points": ..., "tangents": ..., "closed": ...})',
    )
    error.add_argument("--alpha", type=float, default=0.5, help="Catmull-Rom alpha (0.5)")
    error.add_argument("--tension", type=float, default=0.0, help="Catmull-Rom tension (0)")
    error.add_argument("--closed", action="store_true", help="a closed loop")
    error.add_argument(
        "--end",
        choices=["extrapolate", "natural", "clamped"],
        help="end condition of an open curve (extrapolate)",
    )
    error.add_argument(
        "--end-tangents", metavar="LIST", help="start and end tangent for --end clamped"
    )
    error.add_argument(
        "--samples",
        metavar="LIST",
        default=",".join(map(str, accuracy.DEFAULT_SAMPLES)),
        help="chord samples per segment to measure (default 2,4,...,1024)",
    )
    error.add_argument(
        "--certified",
        metavar="LIST",
        default=",".join(f"{t:g}" for t in accuracy.CERTIFIED_TOLERANCES),
        help="certified tables to measure, by relative tolerance (default 1e-06,...,1e-12; "
        "empty for none)",
    )
    error.add_argument(
        "--tolerance",
        type=float,
        metavar="T",
        help="also find the fewest samples per segment with max distance error <= T x length",
    )
    error.add_argument(
        "--queries", type=int, default=10_001, help="distances measured (default 10001)"
    )
    error.add_argument("--plot", metavar="OUT", help="save the log-log plot (needs matplotlib)")
    commands.add_parser(
        "warm-up", help="compile every kernel now (numba's cache), with a progress bar"
    )
    commands.add_parser("path", help="print points along a Catmull-Rom path (the default)")
    arguments = parser.parse_args(argv)
    if arguments.command == "demo":
        run_demo(demo, arguments.save, arguments.port, arguments.open_browser)
    elif arguments.command == "car":
        if arguments.frames < 1:
            car.error(f"--frames: must be at least 1, got {arguments.frames}")
        if arguments.frames > MAX_FRAMES:
            car.error(f"--frames: at most {MAX_FRAMES} frames a lap, got {arguments.frames}")
        low, high = SPEED_RANGE
        if not low <= arguments.speed <= high:
            car.error(f"--speed: must lie in [{low:g}, {high:g}] m/s, got {arguments.speed}")
        run_car(car, arguments.out, arguments.mode, arguments.frames, arguments.speed)
    elif arguments.command == "error":
        run_error(error, arguments)
    elif arguments.command == "warm-up":
        run_warm_up()
    else:
        print_path()


if __name__ == "__main__":
    main()
