"""Ground truth for the explainer's numbers, independent of the tables it checks.

Positions come from the basis functions and the page's own arrays (the segment i cubic of
points i, i+1, the leaving tangent of i and the arriving tangent of i+1); arc lengths from
``scipy.integrate.quad`` (:class:`arclength_truth.Truth`); chord tables are plain NumPy
(cumulative chords and ``np.interp``).
"""

from __future__ import annotations

import numpy as np

from arclength_truth import Truth
from hermite import HermiteSpline, hermite_basis


class TruthCurve:
    """The page's curve (points, arriving and leaving tangents), evaluated from the basis."""

    def __init__(self, points, tangents_in, tangents_out, closed=False):
        self.points = np.asarray(points, dtype=float)
        self.tangents_in = np.asarray(tangents_in, dtype=float)
        self.tangents_out = np.asarray(tangents_out, dtype=float)
        self.closed = closed
        n = len(self.points)
        self.n_segments = n if closed else n - 1
        ends = (np.arange(self.n_segments) + 1) % n
        # per segment: P0, T0, P1, T1
        self.parts = np.stack(
            [
                self.points[: self.n_segments],
                self.tangents_out[: self.n_segments],
                self.points[ends],
                self.tangents_in[ends],
            ],
            axis=1,
        )
        segment_tangents = self.parts[:, [1, 3]]
        self._quad = Truth(HermiteSpline(self.points, segment_tangents, closed=closed))
        self.length = self._quad.length

    @classmethod
    def from_json(cls, curve):
        return cls(curve["points"], curve["tangents_in"], curve["tangents_out"], curve["closed"])

    def _split(self, u):
        u = np.asarray(u, dtype=float)
        segment = np.minimum(np.floor(u).astype(int), self.n_segments - 1)
        return segment, u - segment

    def __call__(self, u, nu=0):
        segment, t = self._split(u)
        return np.einsum("...k,...kd->...d", hermite_basis(t, nu=nu), self.parts[segment])

    def distance(self, u):
        """s(u) by quad, for each ``u``."""
        return np.array([self._quad.s(x) for x in np.atleast_1d(u)])


def chord_table(truth, samples):
    """A NumPy chord table: parameters and cumulative chord lengths at ``samples`` per segment."""
    u = np.linspace(0.0, truth.n_segments, truth.n_segments * samples + 1)
    points = truth(u)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    return u, s


def chord_errors(truth, samples, per_segment=400):
    """Length error and largest distance error of a NumPy chord table, against quad.

    The distance error is measured as the explainer states it: at ``per_segment`` distances per
    segment, evenly over the chord table's own length, ``|s(param(d)) - d|``.
    """
    u, s = chord_table(truth, samples)
    d = np.linspace(0.0, s[-1], per_segment * truth.n_segments + 1)
    param = np.interp(d, s, u)
    return abs(s[-1] - truth.length), float(np.max(np.abs(truth.distance(param) - d)))
