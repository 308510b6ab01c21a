"""Deprecated methods of lower layers that need a higher one, attached by the package on import.

``ArcLengthTable.frames``, ``.orientation_by_distance`` and ``.transform_by_distance`` made the
arc-length layer import the frames layer above it. They moved to the frames layer, as the
functions of :mod:`hermite.orientation` (:func:`hermite.frame_table`,
:func:`hermite.orientation_by_distance`, :func:`hermite.transform_by_distance`). The old
methods keep working until hermite 0.3, with a ``DeprecationWarning``. The table itself never
imports frames: this module, at the top of the package, attaches them.
"""

from __future__ import annotations

from typing import Any

import numpy.typing as npt

from hermite import orientation
from hermite._deprecation import warn_renamed
from hermite._validation import FloatArray
from hermite.arclength import ArcLengthTable
from hermite.frames import FrameTable

__all__ = ["attach"]


def _frames(self: ArcLengthTable, **options: Any) -> FrameTable:
    """Deprecated: use :func:`hermite.frame_table` ``(table, **options)``."""
    warn_renamed("ArcLengthTable.frames(...)", "hermite.frame_table(table, ...)")
    return orientation.frame_table(self, **options)


def _orientation_by_distance(self: ArcLengthTable, d: npt.ArrayLike, **options: Any) -> FloatArray:
    """Deprecated: use :func:`hermite.orientation_by_distance` ``(table, d, **options)``."""
    warn_renamed(
        "ArcLengthTable.orientation_by_distance(d, ...)",
        "hermite.orientation_by_distance(table, d, ...)",
    )
    return orientation.orientation_by_distance(self, d, **options)


def _transform_by_distance(
    self: ArcLengthTable, d: npt.ArrayLike, **options: Any
) -> tuple[FloatArray, FloatArray]:
    """Deprecated: use :func:`hermite.transform_by_distance` ``(table, d, **options)``."""
    warn_renamed(
        "ArcLengthTable.transform_by_distance(d, ...)",
        "hermite.transform_by_distance(table, d, ...)",
    )
    return orientation.transform_by_distance(self, d, **options)


def attach() -> None:
    """Give :class:`ArcLengthTable` its deprecated frame methods (done once, on import)."""
    for name, method in (
        ("frames", _frames),
        ("orientation_by_distance", _orientation_by_distance),
        ("transform_by_distance", _transform_by_distance),
    ):
        setattr(ArcLengthTable, name, method)
