"""The benchmarks' baselines: the explainer's chord table in plain NumPy, and in plain numba.

Written independently of hermite's kernels: ``np.searchsorted`` into the cumulative chord
lengths, linear interpolation of the parameter, Horner evaluation of the segment cubic.
``NumbaChordTable`` is the same table with its queries in a jitted loop (a binary search per
distance), the "just use numba" version a user would write in an afternoon.
"""

from __future__ import annotations

import numba
import numpy as np

import hermite


class NumpyChordTable:
    """Cumulative chord lengths at ``samples`` equal parameter steps per segment."""

    def __init__(self, spline: hermite.HermiteSpline, samples: int) -> None:
        self.coefficients = np.asarray(spline.coefficients)
        n_segments = self.coefficients.shape[0]
        self.u = np.arange(n_segments * samples + 1) / samples
        points = spline(self.u)
        chords = np.sqrt(np.sum(np.diff(points, axis=0) ** 2, axis=1))
        self.s = np.concatenate([[0.0], np.cumsum(chords)])
        self.length = float(self.s[-1])

    def sample_by_distance(self, d: np.ndarray) -> np.ndarray:
        d = np.clip(d, 0.0, self.length)
        j = np.clip(np.searchsorted(self.s, d, side="right") - 1, 0, self.s.size - 2)
        fraction = (d - self.s[j]) / (self.s[j + 1] - self.s[j])
        u = self.u[j] + fraction * (self.u[j + 1] - self.u[j])
        segment = np.minimum(u.astype(np.intp), self.coefficients.shape[0] - 1)
        t = (u - segment)[:, np.newaxis]
        a = self.coefficients[segment]
        return ((a[:, 3] * t + a[:, 2]) * t + a[:, 1]) * t + a[:, 0]


class NumbaChordTable(NumpyChordTable):
    """The NumPy chord table's cumulative lengths, queried by a plain numba loop.

    The table is built in NumPy exactly as :class:`NumpyChordTable` builds it; each query is a
    binary search into the cumulative lengths (no buckets, no walking forward through sorted
    input), linear interpolation of the parameter and Horner evaluation, one distance after
    another on the calling thread. Same arithmetic as the NumPy version, so the same points.
    """

    def sample_by_distance(self, d: np.ndarray) -> np.ndarray:
        d = np.ascontiguousarray(d, dtype=np.float64).reshape(-1)
        out = np.empty((d.size, self.coefficients.shape[2]))
        _chord_queries(self.s, self.u, self.coefficients, d, out)
        return out


@numba.njit(cache=True)
def _chord_queries(s, u_nodes, coefficients, distances, out):
    last = s.size - 1
    length = s[last]
    n_segments = coefficients.shape[0]
    for i in range(distances.size):
        d = min(max(distances[i], 0.0), length)
        # the last j with s[j] <= d (np.searchsorted(s, d, side="right") - 1), kept in [0, last - 1]
        low = 0
        high = last
        while high - low > 1:
            middle = (low + high) >> 1
            if s[middle] <= d:
                low = middle
            else:
                high = middle
        j = low
        fraction = (d - s[j]) / (s[j + 1] - s[j])
        u = u_nodes[j] + fraction * (u_nodes[j + 1] - u_nodes[j])
        segment = min(int(u), n_segments - 1)
        t = u - segment
        for k in range(coefficients.shape[2]):
            out[i, k] = (
                (coefficients[segment, 3, k] * t + coefficients[segment, 2, k]) * t
                + coefficients[segment, 1, k]
            ) * t + coefficients[segment, 0, k]


class NumpyClosestPoint:
    """Brute-force closest point: every dense sample of the curve, then Newton refinement.

    The reference a user would write without hermite: sample ``samples`` points per segment,
    take the nearest sample to each query (all pairs, in chunks), then polish its parameter
    with Newton steps on ``(P(u) - X) . P'(u) = 0`` within the neighbouring sample steps.
    """

    def __init__(self, spline: hermite.HermiteSpline, samples: int = 16, chunk: int = 256) -> None:
        self.coefficients = np.asarray(spline.coefficients)
        self.n_segments = self.coefficients.shape[0]
        self.samples = samples
        self.u = np.arange(self.n_segments * samples + 1) / samples
        self.points = spline(self.u)
        self.squared_norms = np.sum(self.points**2, axis=1)
        self.chunk = chunk

    def _evaluate(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        segment = np.minimum(u.astype(int), self.n_segments - 1)
        t = (u - segment)[:, None]
        c = self.coefficients[segment]
        position = c[:, 0] + t * (c[:, 1] + t * (c[:, 2] + t * c[:, 3]))
        velocity = c[:, 1] + t * (2.0 * c[:, 2] + t * 3.0 * c[:, 3])
        acceleration = 2.0 * c[:, 2] + 6.0 * t * c[:, 3]
        return position, velocity, acceleration

    def closest_parameter(self, queries: np.ndarray) -> np.ndarray:
        nearest = np.empty(len(queries), dtype=int)
        for start in range(0, len(queries), self.chunk):
            block = queries[start : start + self.chunk]
            # |p - x|^2 without the |x|^2 term, which does not change the argmin
            scores = self.squared_norms[None, :] - 2.0 * block @ self.points.T
            nearest[start : start + self.chunk] = np.argmin(scores, axis=1)
        step = 1.0 / self.samples
        low = np.maximum(self.u[nearest] - step, 0.0)
        high = np.minimum(self.u[nearest] + step, float(self.n_segments))
        u = self.u[nearest]
        for _ in range(8):
            position, velocity, acceleration = self._evaluate(u)
            gap = position - queries
            slope = np.sum(velocity**2, axis=1) + np.sum(gap * acceleration, axis=1)
            value = np.sum(gap * velocity, axis=1)
            safe = np.where(slope > 0.0, slope, 1.0)
            u = np.clip(np.where(slope > 0.0, u - value / safe, u), low, high)
        return u
