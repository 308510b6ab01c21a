"""The closest-point kernels, their uncompiled source and their NumPy twin, on the same inputs.

Every test runs once per implementation (:mod:`twins`): against dense sampling with bounded
refinement (``brute_force``, which only evaluates the spline) and against the public
:func:`hermite.closest.closest_parameter`; the cross-checks with the NumPy twin keep the
tolerances at which the kernel and its twin agree.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import twins
from hermite import HermiteSpline, catmull_rom
from hermite import _closest_kernels as kernels
from hermite import _closest_reference as reference
from hermite.closest import bounding_boxes, closest_parameter
from test_closest import brute_force, random_curve

IMPLEMENTATIONS = twins.implementations(
    [kernels], reference, ["closest_on_curve", "closest_in_windows", "segment_nearest"]
)
implementation = twins.fixture(IMPLEMENTATIONS)


def test_the_implementations_are_what_their_names_say():
    """kernel: compiled (unless JIT is off); py_func: its Python source; reference: the twin."""
    twins.check_implementations(IMPLEMENTATIONS, reference)


def gaps(spline, u, points):
    return np.linalg.norm(spline(u) - points, axis=1)


# -- the whole curve -------------------------------------------------------------------------


@functools.cache
def whole_curve_case(closed):
    """A 12-segment curve in 3-D, 300 random points, and the twin's answers (computed once)."""
    rng = np.random.default_rng(5 + closed)
    spline = random_curve(rng, 3, closed, n=12)
    points = rng.normal(size=(300, 3)) * 4.0
    boxes, starts = bounding_boxes(spline)
    twin = np.full(points.shape[0], np.nan)
    assert reference.closest_on_curve(spline.coefficients, boxes, starts, points, twin) == -1
    # ground truth for the first few points
    truth = [brute_force(spline, point) for point in points[:12]]
    return spline, points, twin, truth


@pytest.mark.parametrize("closed", [False, True])
def test_closest_on_curve(implementation, closed):
    spline, points, twin, truth = whole_curve_case(closed)
    boxes, starts = bounding_boxes(spline)
    u = np.full(points.shape[0], np.nan)
    assert implementation.closest_on_curve(spline.coefficients, boxes, starts, points, u) == -1
    assert np.all((u >= 0.0) & (u <= spline.n_segments))
    gap = gaps(spline, u, points)
    # against dense sampling: never farther (it can only overestimate), and the same place
    # along the curve unless another place is as near
    for u_q, gap_q, (u_ref, gap_ref) in zip(u, gap, truth, strict=False):
        assert gap_q <= gap_ref + 1e-12 * (1.0 + gap_ref)
        if abs(u_q - u_ref) > 1e-6:
            assert gap_q == pytest.approx(gap_ref, abs=1e-9)
    # against the public function (the kernel behind box pruning and threads) and the twin
    public = closest_parameter(spline, points)
    np.testing.assert_allclose(gap, gaps(spline, public, points), rtol=0, atol=1e-12)
    twin_gap = gaps(spline, twin, points)
    np.testing.assert_allclose(gap, twin_gap, rtol=0, atol=1e-12)
    unique = np.abs(u - twin) < 1e-6
    assert unique.mean() > 0.95  # ties are rare for random points
    np.testing.assert_allclose(u[unique], twin[unique], rtol=0, atol=1e-10)


def test_closest_on_curve_equals_every_segment_solved(implementation):
    """The kernel's pruning loses nothing: each result is the best of all segments' bests."""
    rng = np.random.default_rng(4)
    spline = catmull_rom(rng.normal(size=(41, 3)).cumsum(axis=0))
    points = spline(rng.uniform(0, 40, 24)) + rng.normal(size=(24, 3))
    boxes, starts = bounding_boxes(spline)
    u = np.empty(points.shape[0])
    assert implementation.closest_on_curve(spline.coefficients, boxes, starts, points, u) == -1
    chain, roots = np.empty((6, 6)), np.empty((2, 6))
    for point, u_q in zip(points, u, strict=True):
        every = [
            implementation.segment_nearest(spline.coefficients, k, point, 0.0, 1.0, chain, roots)
            for k in range(spline.n_segments)
        ]
        best = min(every)
        assert np.sum((spline(u_q) - point) ** 2) == pytest.approx(best[0], rel=1e-12, abs=1e-24)


# -- windows ---------------------------------------------------------------------------------


def _clipped(windows, n, closed):
    if closed:
        return windows
    return np.clip(windows, 0.0, n)


@functools.cache
def windows_case(closed):
    """A 2-D curve, 30 points with windows, the twin's answers and the dense-sampling truth."""
    rng = np.random.default_rng(21 + closed)
    spline = random_curve(rng, 2, closed, n=10)
    n = spline.n_segments
    points = rng.normal(size=(30, 2)) * 3.0
    lows = rng.uniform(-0.5 if not closed else 0.0, n, 30)
    spans = rng.uniform(0.1, 3.0, 30)
    windows = np.column_stack([lows, lows + spans])
    clipped = np.ascontiguousarray(_clipped(windows, n, closed))
    twin = np.full(points.shape[0], np.nan)
    assert reference.closest_in_windows(spline.coefficients, points, clipped, closed, twin) == -1
    truth = []
    for point, (low, high) in zip(points, windows, strict=True):
        if not closed:
            low, high = max(low, 0.0), min(high, n)
        truth.append(brute_force(spline, point, low, high)[1])
    return spline, points, windows, clipped, twin, truth


def _check_in_window(u_q, low, high, n, closed):
    if not closed:
        low, high = max(low, 0.0), min(high, n)
        assert low - 1e-12 <= u_q <= high + 1e-12
    else:
        assert (u_q - low) % n <= high - low + 1e-12


@pytest.mark.parametrize("closed", [False, True])
def test_windows_search_only_their_stretch(implementation, closed):
    spline, points, windows, clipped, twin, truth = windows_case(closed)
    n = spline.n_segments
    u = np.full(points.shape[0], np.nan)
    assert implementation.closest_in_windows(spline.coefficients, points, clipped, closed, u) == -1
    assert np.all((u >= 0.0) & (u <= n))
    public = closest_parameter(spline, points, windows)  # unclipped: it clips them itself
    rows = zip(points, windows, u, public, twin, truth, strict=True)
    for point, (low, high), u_q, u_public, u_twin, gap_ref in rows:
        gap = np.linalg.norm(spline(u_q) - point)
        public_gap = np.linalg.norm(spline(u_public) - point)
        for found, found_gap in ((u_q, gap), (u_public, public_gap)):
            _check_in_window(found, low, high, n, closed)
            assert found_gap <= gap_ref + 1e-12
        assert gap == pytest.approx(public_gap, abs=1e-12)
        assert gap == pytest.approx(np.linalg.norm(spline(u_twin) - point), abs=1e-12)


def test_windows_without_a_segment_give_their_low_end(implementation):
    """An open curve's window [n, n] holds no segment start: the answer is its end, n."""
    spline = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    n = spline.n_segments
    points = np.array([[9.0, 9.0], [0.0, 0.0], [3.0, 2.0]])
    windows = np.array([[n, n], [0.0, 0.0], [1.5, 1.5]], dtype=float)
    u = np.full(3, np.nan)
    assert implementation.closest_in_windows(spline.coefficients, points, windows, False, u) == -1
    np.testing.assert_array_equal(u, [n, 0.0, 1.5])


# -- one segment -----------------------------------------------------------------------------


def segment_brute_force(coefficients, segment, point, low, high, samples=400):
    """Smallest squared distance from ``point`` to the segment over t in [low, high]."""
    c = coefficients[segment]

    def squared(t):
        position = ((c[3] * t + c[2]) * t + c[1]) * t + c[0]
        return float(np.sum((position - point) ** 2))

    t = np.linspace(low, high, samples + 1)
    values = np.array([squared(x) for x in t])
    best = float(values.min())
    if high > low:
        step = t[1] - t[0]
        for k in np.argsort(values)[:4]:
            a, b = max(low, t[k] - step), min(high, t[k] + step)
            found = minimize_scalar(squared, bounds=(a, b), method="bounded",
                                    options={"xatol": 1e-14})  # fmt: skip
            best = min(best, squared(found.x))
    return best


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_segment_nearest_matches_dense_sampling(implementation, dim):
    rng = np.random.default_rng(30 + dim)
    spline = HermiteSpline(rng.normal(size=(6, dim)) * 3.0, rng.normal(size=(6, dim)) * 4.0)
    c = spline.coefficients
    chain, roots = np.empty((6, 6)), np.empty((2, 6))
    for _ in range(24):
        segment = int(rng.integers(0, spline.n_segments))
        low, high = np.sort(rng.uniform(0.0, 1.0, 2))
        if rng.uniform() < 0.3:
            low, high = 0.0, 1.0
        point = rng.normal(size=dim) * 4.0
        squared, t = implementation.segment_nearest(c, segment, point, low, high, chain, roots)
        assert low <= t <= high
        at_t = float(np.sum((spline(segment + t) - point) ** 2))
        assert squared == pytest.approx(at_t, rel=1e-12, abs=1e-24)
        best = segment_brute_force(c, segment, point, low, high)
        assert squared <= best + 1e-12 * (1.0 + best)
        # and as the twin finds it
        twin, twin_t = reference.segment_nearest(c, segment, point, low, high, chain, roots)
        assert squared == pytest.approx(twin, rel=1e-12, abs=1e-12)
        if abs(t - twin_t) > 1e-6:  # another place as near
            assert squared == pytest.approx(twin, abs=1e-9)


def test_segment_nearest_on_a_point_segment_and_an_empty_window(implementation):
    """A segment that does not move, and a window of one parameter: the window's low end."""
    still = HermiteSpline([[1.0, 2.0], [1.0, 2.0], [4.0, 2.0]], [[0.0, 0.0]] * 3)
    chain, roots = np.empty((6, 6)), np.empty((2, 6))
    point = np.array([0.0, 6.0])
    squared, t = implementation.segment_nearest(
        still.coefficients, 0, point, 0.25, 0.75, chain, roots
    )
    assert (squared, t) == (17.0, 0.25)
    squared, t = implementation.segment_nearest(
        still.coefficients, 1, point, 0.5, 0.5, chain, roots
    )
    assert t == 0.5
    assert squared == pytest.approx(float(np.sum((still(1.5) - point) ** 2)), rel=1e-15)


# -- ranges pruned by the box hierarchy -------------------------------------------------------

RANGES = twins.implementations([kernels], reference, ["closest_in_ranges"])
RANGE_KINDS = [name for name in twins.NAMES if not (twins.JIT_DISABLED and name == "py_func")]


def test_the_range_implementations_are_what_their_names_say():
    twins.check_implementations(RANGES, reference)


def _scan(spline, points, windows):
    """The plain scan of every segment in each window (the compiled kernel): the definition."""
    out = np.full(points.shape[0], np.nan)
    assert (
        kernels.closest_in_windows(spline.coefficients, points, windows, spline.closed, out) == -1
    )
    return out


def _pruned(kind, spline, points, windows, slack=None):
    boxes, starts = bounding_boxes(spline)
    if slack is None:
        slack = 1e-12 * float(np.abs(spline.coefficients).sum(axis=1).max())
    out = np.full(points.shape[0], np.nan)
    found = RANGES[kind].closest_in_ranges(
        spline.coefficients, boxes, starts, slack, points, windows, spline.closed, out
    )
    assert found == -1
    return out


def _random_windows(rng, n, count, closed):
    """Windows of every kind: short, long, across a closed curve's seam, a whole lap, at knots."""
    low = rng.uniform(0.0, n, count)
    span = np.exp(rng.uniform(np.log(1e-3), np.log(n), count))
    low[: count // 8] = np.floor(low[: count // 8])  # on knots
    span[count // 8 : count // 4] = np.round(span[count // 8 : count // 4])  # ending on knots
    span[count // 4 : count // 4 + 4] = [0.0, n, n - 1e-9, 2.0]
    high = low + span
    if not closed:
        low, high = np.clip(low, 0.0, n), np.clip(high, 0.0, n)
        high[-3:] = n
        low[-2:] = [n, n - 2.5]
    return np.ascontiguousarray(np.column_stack([low, high]))


@pytest.mark.parametrize("kind", RANGE_KINDS)
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_pruned_ranges_equal_the_scan_exactly(kind, closed, dim):
    """Bit for bit the parameter the scan of every segment in the window gives (the twin: as
    near, since it finds roots another way)."""
    rng = np.random.default_rng(100 + 10 * dim + closed)
    spline = random_curve(rng, dim, closed, n=37)
    n = spline.n_segments
    count = 60 if kind == "py_func" else 400
    windows = _random_windows(rng, n, count, closed)
    on_curve = spline(rng.uniform(0.0, n, count)) + rng.normal(scale=0.05, size=(count, dim))
    far = rng.normal(size=(count, dim)) * 20.0
    points = np.ascontiguousarray(np.where(rng.uniform(size=(count, 1)) < 0.7, on_curve, far))
    u, scan = _pruned(kind, spline, points, windows), _scan(spline, points, windows)
    if kind == "reference":  # another root finder: the same distances, to rounding
        np.testing.assert_allclose(gaps(spline, u, points), gaps(spline, scan, points), atol=1e-9)
    else:
        np.testing.assert_array_equal(u, scan)


@pytest.mark.parametrize("kind", RANGE_KINDS)
def test_pruned_ranges_break_exact_ties_as_the_scan_does(kind):
    """Every other segment of this loop is the same cubic, so their nearest points tie exactly.

    A window across the seam holds the high segment numbers first (its lowest parameters)
    and the low numbers, which the hierarchy visits first, after them: the tie must still go to
    the window's lowest parameter, as in the scan.
    """
    a, b = np.array([0.0, 0.0]), np.array([3.0, 1.0])
    points = np.array([a, b] * 12)
    tangents = np.array([[1.0, 2.0], [1.0, -2.0]] * 12)
    loop = HermiteSpline(points, tangents, closed=True)
    n = loop.n_segments
    c = loop.coefficients
    np.testing.assert_array_equal(c[0], c[2])
    query = np.array([[1.4, 1.7], [1.4, 1.7], [2.0, -0.5], [0.5, 3.0]])
    windows = np.array([[n - 5.5, n + 6.25], [n - 3.0, n + 3.0], [n - 7.0, n + 4.5], [3.0, 15.5]])
    expected = _scan(loop, query, windows)
    found = _pruned(kind, loop, query, windows)
    np.testing.assert_array_equal(found, expected)
    # and the rule itself: the first equally near segment of each window
    for u, (low, high) in zip(found, windows, strict=True):
        lap_position = (u - low) % n + low
        assert low <= lap_position <= high
        assert lap_position - low < 2.0  # the first or second segment of the window


@pytest.mark.parametrize("kind", RANGE_KINDS)
def test_pruned_ranges_with_no_slack_still_find_the_nearest(kind):
    """Slack only guards ties against rounding: without it the distances still agree."""
    rng = np.random.default_rng(3)
    spline = random_curve(rng, 3, True, n=25)
    windows = _random_windows(rng, spline.n_segments, 80, True)
    points = np.ascontiguousarray(rng.normal(size=(80, 3)) * 4.0)
    u = _pruned(kind, spline, points, windows, slack=0.0)
    scan = _scan(spline, points, windows)
    np.testing.assert_allclose(gaps(spline, u, points), gaps(spline, scan, points), atol=1e-12)
