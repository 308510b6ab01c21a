"""hermite: typed cubic Hermite splines for paths in games, animation and simulation.

Layers, in order; every module imports only modules before it (``tests/test_layers.py``
checks each import, also those inside functions):

0. Foundations, private: validation, deprecations, a bounded cache, threads, the numba
   ``kernel`` decorator, shared numeric constants (``_quadrature``), the arc-length table's
   buffer layout (``_table_layout``), frame arithmetic (``_frame_math``) and small kernel
   helpers (``_kernel_tools``), small SVG pictures for notebooks (``_pictures``), and a
   spline's knots, the parameter values of its points (``_knots``).
1. :mod:`hermite.basis`: the Hermite basis functions and their matrix form.
2. :mod:`hermite.spline`: :class:`HermiteSpline`, piecewise cubics in any dimension;
   :mod:`hermite.svg`: SVG path data in (the ``svg`` extra).
3. :mod:`hermite.tangents`: Catmull-Rom and Kochanek-Bartels tangent generation;
   :mod:`hermite.closest`: the parameter of the nearest point of a spline.
4. :mod:`hermite.arclength`: :class:`ArcLengthTable` and :func:`sample_by_distance`;
   :mod:`hermite.accuracy`: how a chord table's samples per segment trade against its error
   (``python -m hermite error FILE``).
5. :mod:`hermite.quaternion`, :mod:`hermite.frames`, :mod:`hermite.orientation` and
   :mod:`hermite.engines`: scalar-first quaternions, orientation frames along 3D paths
   (:class:`FrameTable`), orientation by distance in one call (:func:`orientation_by_distance`),
   positions and orientations in the axes of Unity, Godot, glTF and Blender (:func:`to_unity`);
   :mod:`hermite.gltf`: baked glTF animation out (the ``gltf`` extra).
6. :mod:`hermite.follower`: :class:`Follower` and :class:`DistanceProfile`, objects moving
   along paths frame by frame; :mod:`hermite.edit`: :class:`EditablePath`, a Catmull-Rom path
   and its table that edits rebuild only locally.
7. Batches of paths: :mod:`hermite.batch`, many Catmull-Rom paths and their arc-length
   tables in shared buffers (:class:`SplineBatch`, :class:`BatchTable`), built and queried in
   one call each; :mod:`hermite.distributed`, a batch's tables in shards on Dask workers (the
   ``dask`` extra; the package itself never imports Dask).
8. The programs behind ``python -m hermite``: :mod:`hermite.car` (the car on the 3D track),
   :mod:`hermite.explainer` (the explainer, a web page served on this machine, answering
   from ``_explainer_api``) and :mod:`hermite.demo` (its figures as image files). Drawing with
   matplotlib (the car's animation, ``demo``) needs the ``demo`` extra.

Each layer's numba kernels are in ``_<layer>_kernels`` modules (``_arclength_build_kernels``
for table builds, ``_rmf_kernels`` for rotation-minimizing frames), each with a plain NumPy
twin of the same signatures in ``_<layer>_reference`` that only the tests import.
"""

from collections.abc import Callable
from typing import Any

from hermite import _compat, _jit, quaternion
from hermite.arclength import ArcLengthTable, sample_by_distance
from hermite.basis import HERMITE_MATRIX, hermite_basis, hermite_matrix
from hermite.batch import BatchTable, SplineBatch
from hermite.closest import closest_parameter
from hermite.edit import EditablePath
from hermite.engines import (
    ENGINES,
    EngineConvention,
    engine_convention,
    godot_basis,
    to_blender,
    to_engine,
    to_gltf,
    to_godot,
    to_unity,
)
from hermite.follower import DistanceProfile, Follower
from hermite.frames import FrameTable
from hermite.orientation import frame_table, orientation_by_distance, transform_by_distance
from hermite.spline import HermiteSpline
from hermite.tangents import catmull_rom, keyframes, kochanek_bartels

__all__ = [
    "ENGINES",
    "HERMITE_MATRIX",
    "ArcLengthTable",
    "BatchTable",
    "DistanceProfile",
    "EditablePath",
    "EngineConvention",
    "Follower",
    "FrameTable",
    "HermiteSpline",
    "SplineBatch",
    "catmull_rom",
    "closest_parameter",
    "engine_convention",
    "frame_table",
    "godot_basis",
    "hermite_basis",
    "hermite_matrix",
    "keyframes",
    "kochanek_bartels",
    "orientation_by_distance",
    "quaternion",
    "sample_by_distance",
    "to_blender",
    "to_engine",
    "to_gltf",
    "to_godot",
    "to_unity",
    "transform_by_distance",
    "warm_up",
]

__version__ = "0.2.0.dev0"

_compat.attach()  # the deprecated frame methods of ArcLengthTable, until 0.3


def warm_up(progress: Callable[[int, int, str], object] | None = None) -> None:
    """Compile every kernel now, so that no first call in a game loop pauses to compile.

    Importing hermite compiles nothing: each kernel is compiled (or, with a warm numba cache,
    loaded from it) the first time it is called, and only the kernels a program uses ever are.
    With an empty cache the first query of a kind costs seconds (a first certified table about
    10 s on a 2-core machine, a first frame table about 8 s more; everything about 25 s);
    later processes load the cache in milliseconds. This compiles every kernel's
    signatures ahead of time and then runs each code path once on a tiny curve, for programs
    that want no pause later (a game's loading screen). ``python -m hermite warm-up`` does the
    same with a progress bar. Where no numba cache directory is writable (a read-only install
    with no writable ``NUMBA_CACHE_DIR`` or user cache directory) the kernels are compiled
    again in every process, so set ``NUMBA_CACHE_DIR`` to a writable directory there.

    Parameters
    ----------
    progress : callable, optional
        Called as ``progress(done, total, name)`` after each kernel is compiled.

    Examples
    --------
    >>> warm_up()
    >>> from hermite import _jit
    >>> _jit.pending()  # every kernel compiled
    []
    """
    _jit.compile_all(progress)
    import numpy as np

    path = catmull_rom([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.5]])
    for nu in (0, 1):
        path(np.array([0.5, 2.0]), nu=nu)
    for table in (ArcLengthTable(path), ArcLengthTable(path, samples_per_segment=4)):
        for nu in (0, 1, 2):
            table.sample_by_distance(0.5, nu=nu)
            table.sample_by_distance(np.array([0.25, 0.5]), nu=nu)
        table.sample_by_distance(np.array([0.25, 0.5]), nu=(0, 1, 2))
        table.param_at([0.5])
        table.distance_at([0.5])
        table.closest_distance([0.5, 0.5, 0.0], near=0.5, window=0.5)
    for mode in ("rotation_minimizing", "up_vector"):  # the angle pieces; the node kernels
        frames = FrameTable(ArcLengthTable(path), mode=mode, roll=([0.0, 1.0], [0.0, 0.1]))
        frames.transform_by_distance([0.5, 1.0])
        frames.frames_by_distance([0.5, 1.0])
        frames.orientation_by_distance(0.5)
    table = ArcLengthTable(path)
    table.closest_distance([[0.5, 0.5, 0.0]])
    table.closest_distance([[0.5, 0.5, 0.0]], near=0.5, window=0.5)
    table.closest_distance([0.5, 0.5, 0.0], near=0.5, window=0.5)  # a follower's one point
    closest_parameter(path, [[0.5, 0.5, 0.0]], ranges=[[0.0, 1.5]])
    batch = SplineBatch([path.points, path.points[:2]])  # a batch's own kernels
    batch([0, 1], [0.5, 1.0], nu=1)
    for tables in (BatchTable(batch), BatchTable(batch, samples_per_segment=4)):
        tables.param_at([0, 1], [0.5, 0.25])
        for nu in (0, 1):
            tables.sample_by_distance([0, 1], [0.5, 0.25], nu=nu)
            tables.evenly_spaced(n=3, nu=nu)


# The file formats need their extras (``hermite[svg]``, ``hermite[gltf]``), so they load when
# first asked for: ``hermite.from_svg_path`` imports hermite.svg (and svgelements) then.
_OPTIONAL = {"from_svg_path": "svg", "read_svg": "svg", "export_gltf": "gltf"}


def __getattr__(name: str) -> Any:
    module = _OPTIONAL.get(name)
    if module is None:
        raise AttributeError(f"module 'hermite' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"hermite.{module}"), name)


def __dir__() -> list[str]:
    return sorted([*globals(), *_OPTIONAL])
