"""Baked glTF animation out: a node moving along a path at constant speed (``hermite[gltf]``).

Being written (issue 16).
"""

from __future__ import annotations

__all__: list[str] = []
