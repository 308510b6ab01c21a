"""NumPy twin of :mod:`hermite._closest_kernels`, by another method and with no pruning.

The functions have the kernels' names and signatures and write into ``out`` as they do, so the
tests run the same suite on both. The quintic's roots come from its companion matrix's
eigenvalues (``numpy.roots``), polished by Newton steps; :func:`closest_on_curve` solves every
segment and :func:`closest_in_ranges` every segment of each window (they take the box hierarchy
only to share the kernels' signatures). Only the tests import this module.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hermite._validation import FloatArray

__all__ = [
    "closest_in_ranges",
    "closest_in_windows",
    "closest_on_curve",
    "segment_nearest",
    "stationary_quintic",
]


def stationary_quintic(coefficients: FloatArray, point: FloatArray) -> FloatArray:
    """Coefficients (t^0..t^5) of ``(P(t) - X) . P'(t)`` for every segment, shape (n, 6)."""
    shifted = coefficients.copy()
    shifted[:, 0] -= point
    velocity = coefficients[:, 1:] * np.array([1.0, 2.0, 3.0])[:, None]  # (n, 3, dim)
    quintic = np.zeros((coefficients.shape[0], 6))
    for i in range(4):
        for j in range(3):
            quintic[:, i + j] += np.sum(shifted[:, i] * velocity[:, j], axis=-1)
    return quintic


def _real_roots(quintic: FloatArray, low: float, high: float) -> FloatArray:
    """The real roots of one quintic (coefficients t^0..t^5) strictly inside (low, high)."""
    nonzero = np.flatnonzero(quintic)
    if not nonzero.size or nonzero[-1] == 0:  # zero or a nonzero constant: no roots
        return np.empty(0)
    roots = np.roots(quintic[: nonzero[-1] + 1][::-1])
    real = roots.real[np.abs(roots.imag) <= 1e-7 * (1.0 + np.abs(roots))]
    derivative = np.polynomial.polynomial.polyder(quintic)
    for _ in range(3):  # polish: eigenvalues of a companion matrix lose digits
        value = np.polynomial.polynomial.polyval(real, quintic)
        slope = np.polynomial.polynomial.polyval(real, derivative)
        step = np.divide(value, slope, out=np.zeros_like(value), where=slope != 0.0)
        real = real - step
    inside: FloatArray = np.sort(real[(real > low) & (real < high)])
    return inside


def _nearest_t(coefficients: FloatArray, segment: int, point: FloatArray, quintic: FloatArray,
               low: float, high: float) -> tuple[float, float]:  # fmt: skip
    """Squared distance and ``t`` of the nearest point of ``segment`` with t in [low, high]."""
    ts = np.concatenate([[low, high], _real_roots(quintic, low, high)])
    c = coefficients[segment]
    positions = ((c[3] * ts[:, None] + c[2]) * ts[:, None] + c[1]) * ts[:, None] + c[0]
    squared = np.sum((positions - point) ** 2, axis=1)
    k = int(np.argmin(squared))  # the first of equals: low, then high, then the roots
    return float(squared[k]), float(ts[k])


def segment_nearest(coefficients: FloatArray, segment: int, point: FloatArray, low: float,
                    high: float, chain: FloatArray, roots: FloatArray
                    ) -> tuple[float, float]:  # fmt: skip
    """Squared distance and parameter of the nearest point of ``segment`` with t in [low, high].

    ``chain`` and ``roots`` are the kernel's scratch space, unused here.
    """
    quintic = stationary_quintic(coefficients[segment : segment + 1], point)[0]
    return _nearest_t(coefficients, segment, point, quintic, low, high)


def _nearest(coefficients: FloatArray, point: FloatArray, segments: npt.NDArray[np.intp],
             low: FloatArray, high: FloatArray, fallback: float) -> float:  # fmt: skip
    """Parameter ``u`` of the nearest of the pieces ``(segments, low, high)``.

    The first of equals wins; ``fallback`` is the answer when there are no pieces.
    """
    quintics = stationary_quintic(coefficients[segments], point)
    best, best_u = np.inf, fallback
    for segment, quintic, a, b in zip(segments, quintics, low, high, strict=True):
        squared, t = _nearest_t(coefficients, int(segment), point, quintic, float(a), float(b))
        if squared < best:
            best, best_u = squared, float(segment) + t
    return best_u


def closest_on_curve(coefficients: FloatArray, boxes: FloatArray,
                     level_starts: npt.NDArray[np.int64], points: FloatArray,
                     out: FloatArray) -> int:  # fmt: skip
    """Parameter of the nearest point of the whole curve to each point into ``out``; -1.

    Every segment is solved; ``boxes`` and ``level_starts`` (the kernel's pruning hierarchy)
    are not used. Ties go to the lowest segment.
    """
    n = coefficients.shape[0]
    segments = np.arange(n)
    for q in range(points.shape[0]):
        out[q] = _nearest(coefficients, points[q], segments, np.zeros(n), np.ones(n), 0.0)
    return -1


def closest_in_windows(coefficients: FloatArray, points: FloatArray, windows: FloatArray,
                       periodic: bool, out: FloatArray) -> int:  # fmt: skip
    """Parameter of the nearest point with u in ``windows[q] = (low, high)`` for each point; -1.

    On a periodic curve ``high`` may exceed ``n_segments`` (the window wraps past the start);
    results lie in ``[0, n_segments]``. Ties go to the lowest parameter in the window; a window
    holding no segment (an open curve's ``[n_segments, n_segments]``) gives its ``low``.
    """
    n = coefficients.shape[0]
    for q in range(points.shape[0]):
        low, high = float(windows[q, 0]), float(windows[q, 1])
        first = int(np.floor(low))
        laps = np.arange(first, max(int(np.ceil(high)), first + 1))
        t_low = np.maximum(low - laps, 0.0)
        t_high = np.minimum(high - laps, 1.0)
        segments = laps % n if periodic else laps
        keep = segments < n
        out[q] = _nearest(
            coefficients, points[q], segments[keep], t_low[keep], t_high[keep], fallback=low
        )
    return -1


def closest_in_ranges(coefficients: FloatArray, boxes: FloatArray,
                      level_starts: npt.NDArray[np.int64], slack: float, points: FloatArray,
                      windows: FloatArray, periodic: bool, out: FloatArray) -> int:  # fmt: skip
    """:func:`closest_in_windows`, with the kernel's signature: nothing is pruned here; -1.

    ``boxes``, ``level_starts`` and ``slack`` (the kernel's pruning) are not used.
    """
    return closest_in_windows(coefficients, points, windows, periodic, out)
