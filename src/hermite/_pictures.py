"""Small SVG pictures of curves for notebooks (``_repr_svg_``), drawn without matplotlib.

Being written (issue 16).
"""

from __future__ import annotations

__all__: list[str] = []
