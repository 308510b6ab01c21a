"""NumPy twin of :mod:`hermite._closest_kernels`, by another method and with no pruning.

The quintic's roots come from its companion matrix's eigenvalues (``numpy.roots``), polished by
Newton steps, on every segment.
"""

from __future__ import annotations

import numpy as np

from hermite._validation import FloatArray

__all__ = ["closest_in_windows", "closest_on_curve", "stationary_quintic"]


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


def _candidates(quintic: FloatArray, low: FloatArray, high: FloatArray) -> list[FloatArray]:
    """Per segment: the interval's ends and the real roots of its quintic inside it."""
    found = []
    for row, a, b in zip(quintic, low, high, strict=True):
        nonzero = np.flatnonzero(row)
        ends = [a, b]
        if nonzero.size and nonzero[-1] > 0:
            roots = np.roots(row[: nonzero[-1] + 1][::-1])
            real = roots.real[np.abs(roots.imag) <= 1e-7 * (1.0 + np.abs(roots))]
            for _ in range(3):  # polish: eigenvalues of a companion matrix lose digits
                value = np.polynomial.polynomial.polyval(real, row)
                slope = np.polynomial.polynomial.polyval(
                    real, np.polynomial.polynomial.polyder(row)
                )
                step = np.divide(value, slope, out=np.zeros_like(value), where=slope != 0.0)
                real = real - step
            ends.extend(real[(real > a) & (real < b)])
        found.append(np.array(ends))
    return found


def _nearest(coefficients: FloatArray, point: FloatArray, segments: np.ndarray,
             low: FloatArray, high: FloatArray) -> float:  # fmt: skip
    quintic = stationary_quintic(coefficients[segments], point)
    best, best_u = np.inf, float(segments[0] + low[0]) if segments.size else 0.0
    for segment, ts in zip(segments, _candidates(quintic, low, high), strict=True):
        c = coefficients[segment]
        positions = c[0] + ts[:, None] * (c[1] + ts[:, None] * (c[2] + ts[:, None] * c[3]))
        squared = np.sum((positions - point) ** 2, axis=1)
        k = int(np.argmin(squared))
        if squared[k] < best:
            best, best_u = float(squared[k]), float(segment + ts[k])
    return best_u


def closest_on_curve(coefficients: FloatArray, points: FloatArray) -> FloatArray:
    """Parameter of the nearest point of the whole curve to each point, shape (m,)."""
    n = coefficients.shape[0]
    segments = np.arange(n)
    return np.array(
        [_nearest(coefficients, point, segments, np.zeros(n), np.ones(n)) for point in points]
    )


def closest_in_windows(
    coefficients: FloatArray, points: FloatArray, windows: FloatArray, periodic: bool
) -> FloatArray:
    """Parameter of the nearest point with u in each window ``(low, high)``, shape (m,)."""
    n = coefficients.shape[0]
    result = []
    for point, (low, high) in zip(points, windows, strict=True):
        laps = np.arange(int(np.floor(low)), max(int(np.ceil(high)), int(np.floor(low)) + 1))
        t_low = np.maximum(low - laps, 0.0)
        t_high = np.minimum(high - laps, 1.0)
        segments = laps % n if periodic else laps
        keep = segments < n
        result.append(_nearest(coefficients, point, segments[keep], t_low[keep], t_high[keep]))
    return np.array(result)
