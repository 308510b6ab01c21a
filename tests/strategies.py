"""Hypothesis strategies and small independent helpers shared by the layer 1-2 tests."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

# Bounded, well-scaled coordinates: no NaN, no infinities, no subnormals.
coordinates = st.floats(
    min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False, allow_subnormal=False
)
dimensions = st.integers(min_value=1, max_value=5)


@st.composite
def float_arrays(draw: st.DrawFn, shape: tuple[int, ...]) -> np.ndarray:
    """A float64 array of ``shape`` with entries from :data:`coordinates`."""
    size = int(np.prod(shape))
    values = draw(st.lists(coordinates, min_size=size, max_size=size))
    return np.array(values, dtype=np.float64).reshape(shape)


@st.composite
def spline_data(
    draw: st.DrawFn,
    closed: bool = False,
    per_segment: bool = False,
    min_points: int = 2,
    max_points: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """``(points, tangents)`` for a HermiteSpline: per-knot or per-segment tangents."""
    n = draw(st.integers(min_value=min_points, max_value=max_points))
    dim = draw(dimensions)
    n_segments = n if closed else n - 1
    points = draw(float_arrays((n, dim)))
    shape = (n_segments, 2, dim) if per_segment else (n, dim)
    tangents = draw(float_arrays(shape))
    return points, tangents


@st.composite
def separated_points(
    draw: st.DrawFn,
    min_points: int = 2,
    max_points: int = 8,
    min_chord: float = 0.5,
    closed: bool = False,
    dims: st.SearchStrategy[int] = dimensions,
) -> np.ndarray:
    """Points whose consecutive chords (and the closing chord, if closed) are >= ``min_chord``.

    Built as a start point plus steps of length in ``[min_chord, 3]``, so knot spacings
    ``|chord|^alpha`` stay within a factor of about 6 of each other: no near-degenerate knots.
    """
    n = draw(st.integers(min_value=min_points, max_value=max_points))
    dim = draw(dims)
    start = draw(float_arrays((dim,))) / 2.0
    rows = [start]
    for _ in range(n - 1):
        direction = draw(float_arrays((dim,)))
        norm = float(np.linalg.norm(direction))
        if norm < 1.0:
            direction, norm = np.eye(dim)[0], 1.0
        length = draw(st.floats(min_value=min_chord, max_value=3.0))
        rows.append(rows[-1] + length * direction / norm)
    points = np.array(rows)
    if closed:
        assume(float(np.linalg.norm(points[0] - points[-1])) >= min_chord)
    return points


def segment_polynomial(p0, t0, p1, t1, t, nu=0):
    """The Hermite cubic h1 P0 + h2 T0 + h3 P1 + h4 T1 (or a derivative) at local ``t``.

    Written out from the basis formulas h1 = 2t^3 - 3t^2 + 1, h2 = t^3 - 2t^2 + t,
    h3 = -2t^3 + 3t^2, h4 = t^3 - t^2 and their derivatives, independent of the library.
    """
    t = np.asarray(t, dtype=np.float64)[..., np.newaxis]
    if nu == 0:
        h = (2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2)
    elif nu == 1:
        h = (6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, 3 * t**2 - 2 * t)
    elif nu == 2:
        h = (12 * t - 6, 6 * t - 4, -12 * t + 6, 6 * t - 2)
    else:
        one = np.ones_like(t)
        h = (12 * one, 6 * one, -12 * one, 6 * one)
    return h[0] * p0 + h[1] * t0 + h[2] * p1 + h[3] * t1


def polyline_self_intersects(curve: np.ndarray) -> bool:
    """Whether two non-adjacent edges of the 2-D polyline ``curve`` (shape (m, 2)) cross."""
    a, b = curve[:-1], curve[1:]
    m = a.shape[0]

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (
            r[..., 0] - p[..., 0]
        )

    i, j = np.triu_indices(m, k=2)
    p1, p2, q1, q2 = a[i], b[i], a[j], b[j]
    d1, d2 = orient(p1, p2, q1), orient(p1, p2, q2)
    d3, d4 = orient(q1, q2, p1), orient(q1, q2, p2)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    return bool(proper.any())


def cached_tables(spline):
    """The arc-length tables ``hermite.sample_by_distance`` keeps for ``spline``, by options."""
    return {
        key[1:]: value
        for key, value in spline._memo.items()
        if isinstance(key, tuple) and key[0] == "ArcLengthTable"
    }
