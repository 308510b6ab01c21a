"""SVG path data in: a vector editor's ``<path d="...">`` as 2D Hermite splines (``hermite[svg]``).

Being written (issue 16).
"""

from __future__ import annotations

__all__: list[str] = []
