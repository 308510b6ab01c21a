"""``python -m hermite``: the explainer, the car, or a printed path.

- ``python -m hermite demo [--save DIR]``: the interactive explainer (:mod:`hermite.demo`);
  with ``--save``, or where no window can open, it writes images to ``DIR`` instead.
- ``python -m hermite car [--out car.gif] [--mode up_vector]``: the car on the 3D track
  (:mod:`hermite.car`), live in a window or written to a GIF or MP4.
- ``python -m hermite`` or ``python -m hermite path``: print points along a Catmull-Rom path.

The first two need matplotlib: ``pip install 'hermite[demo]'``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from hermite import catmull_rom
from hermite.frames import FrameMode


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

    from hermite.demo import has_display

    if wanted and has_display():
        return True
    mpl.use("Agg")
    return False


def run_demo(save: str | None) -> None:
    """Open the explainer, or write it to ``save`` (or where no window can open)."""
    window = _use_window(save is None)
    import matplotlib.pyplot as plt

    from hermite.demo import Explainer

    explainer = Explainer()
    if window:
        timer = explainer.start_animation()
        plt.show()
        timer.stop()
        return
    if save is None:
        save = "hermite-demo"
        print("no display: writing the explainer to image files instead")
    for path in explainer.save(save):
        print(f"wrote {path}")


def run_car(out: str | None, mode: FrameMode, n_frames: int, speed: float) -> None:
    """Drive the car for a lap, in a window or into the animation file ``out``."""
    window = _use_window(out is None)
    import matplotlib.pyplot as plt

    from hermite.car import CarRide, animate, animation_writer

    ride = CarRide(speed=speed, mode=mode)
    if not window and out is None:
        out = "car.gif"
        print("no display: writing the animation to a file instead")
    # real time: the lap takes as long on screen as at `speed`
    writer = None if out is None else animation_writer(out, max(1, round(n_frames / ride.lap_time)))
    animation = animate(ride, n_frames=n_frames)
    if out is None:
        plt.show()
    else:
        animation.save(out, writer=writer)
    print(f"wrote {out}: {n_frames} frames, one {ride.table.length:.1f} m lap at {speed} m/s")


def main(argv: Sequence[str] | None = None) -> None:
    """Parse the command line and run the chosen program."""
    parser = argparse.ArgumentParser(prog="python -m hermite", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command")
    demo = commands.add_parser("demo", help="the interactive Hermite spline explainer")
    demo.add_argument("--save", metavar="DIR", help="write images to DIR instead of a window")
    car = commands.add_parser("car", help="a car driving along a closed 3D track")
    car.add_argument("--out", metavar="FILE", help="write the lap to FILE (.gif or .mp4)")
    car.add_argument(
        "--mode", choices=["rotation_minimizing", "up_vector"], default="rotation_minimizing"
    )
    car.add_argument("--frames", type=int, default=150, help="frames per lap (default 150)")
    car.add_argument("--speed", type=float, default=15.0, help="metres per second (default 15)")
    commands.add_parser("path", help="print points along a Catmull-Rom path (the default)")
    arguments = parser.parse_args(argv)
    if arguments.command == "demo":
        run_demo(arguments.save)
    elif arguments.command == "car":
        if arguments.frames < 1:
            parser.error(f"--frames must be at least 1, got {arguments.frames}")
        if not 0.0 < arguments.speed < float("inf"):
            parser.error(f"--speed must be positive and finite, got {arguments.speed}")
        run_car(arguments.out, arguments.mode, arguments.frames, arguments.speed)
    else:
        print_path()


if __name__ == "__main__":
    main()
