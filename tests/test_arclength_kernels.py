"""The arc-length kernels, their uncompiled source and their NumPy twins, on the same inputs.

Every behaviour test runs once per implementation (:mod:`twins`) of the build kernels
(:mod:`hermite._arclength_build_kernels`) and of the queries (:mod:`hermite._arclength_kernels`):
against ground truth (quadrature of the speed, :mod:`arclength_truth`; chord sums at 40 digits;
the spline's own evaluation; brute-force searches) and, with the tolerances at which the kernels
and their twins agree, against the NumPy reference. The query tests share tables built once per
curve by the compiled kernels, with the buckets of both the kernel and the reference.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import mpmath
import numpy as np
import pytest

import twins
from arclength_truth import Truth
from hermite import HermiteSpline, catmull_rom
from hermite import _arclength_build_kernels as build_kernels
from hermite import _arclength_kernels as kernels
from hermite import _arclength_reference as reference
from hermite import _closest_kernels as closest_kernels
from hermite import _closest_near_kernels as near_kernels
from hermite import _interval_kernels as interval_kernels
from hermite import _table_layout as layout
from hermite._quadrature import CHEB_FROM_VALUES, EPS, INVERSE_ORDER, ROUGH_CHORDS
from hermite._spline_reference import locate_segments
from hermite.closest import search_arguments

TOLERANCES = (1e-6, 1e-10, 1e-12)
SEEDS = range(8)

IMPLEMENTATIONS = twins.implementations(
    [build_kernels, kernels, near_kernels],
    reference,
    ["chord_nodes", "build_certified", "bucket_starts", "param_at", "sample", "sample_one",
     "distance_at", "closest_near", "closest_near_one"],
)  # fmt: skip
implementation = twins.fixture(IMPLEMENTATIONS)


def test_the_implementations_are_what_their_names_say():
    """kernel: compiled (unless JIT is off); py_func: its Python source; reference: the twin."""
    twins.check_implementations(IMPLEMENTATIONS, reference)


def random_spline(seed):
    """Catmull-Rom through 3-8 random points (1-3-D, alpha 0 / 0.5 / 1, open or closed), or
    for every fourth seed a spline with random tangents (cusps and loops included)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9))
    dim = int(rng.integers(1, 4))
    closed = bool(seed % 2)
    points = rng.uniform(-5.0, 5.0, (n, dim))
    if seed % 4 == 3:
        return HermiteSpline(points, rng.uniform(-8.0, 8.0, (n, dim)), closed=closed)
    return catmull_rom(points, alpha=(0.0, 0.5, 1.0)[seed % 3], closed=closed)


def open_curve():
    return catmull_rom([[0.0, 0.0], [2.0, 1.0], [3.0, -1.0], [5.0, 0.0]], alpha=0.5)


@functools.cache
def spline_of(key):
    """The curve of a seed, or of the key "open" (a fixed open curve); built once."""
    return open_curve() if key == "open" else random_spline(key)


@functools.cache
def truth_of(key):
    """Quadrature arc length of :func:`spline_of`'s curve (cached: quad is slow)."""
    return Truth(spline_of(key))


def speed_bound(coefficients):
    """max |P'| over all segments: |c1| + 2 |c2| + 3 |c3| per coordinate."""
    c = np.abs(coefficients)
    return float(np.max(np.linalg.norm(c[:, 1] + 2 * c[:, 2] + 3 * c[:, 3], axis=1)))


def segment_first(u_nodes, n_segments):
    return np.searchsorted(u_nodes[:-1], np.arange(n_segments + 1.0)).astype(np.float64)


def read_only(*arrays):
    for array in arrays:
        array.flags.writeable = False
    return arrays


@functools.cache
def kernel_certified(key, tolerance):
    """The compiled kernel's certified build of a curve (read-only, built once)."""
    return read_only(*build_kernels.build_certified(spline_of(key).coefficients, tolerance))


@functools.cache
def reference_certified(key, tolerance):
    """The NumPy reference's certified build of a curve (read-only, built once)."""
    return read_only(*reference.build_certified(spline_of(key).coefficients, tolerance))


def chord_buffer(spline, samples, buckets):
    c = spline.coefficients
    u_nodes, s_nodes = build_kernels.chord_nodes(c, samples)
    first = np.arange(spline.n_segments + 1, dtype=np.float64) * samples
    inverse = np.zeros((u_nodes.size - 1, 0))
    return layout.pack(
        c, u_nodes, s_nodes, inverse, first, spline.closed, certified=False, bucket_starts=buckets
    )


def certified_buffer(key, tolerance, buckets):
    spline = spline_of(key)
    c = spline.coefficients
    u_nodes, s_nodes, inverse, _ = kernel_certified(key, tolerance)
    first = segment_first(u_nodes, spline.n_segments)
    return layout.pack(
        c, u_nodes, s_nodes, inverse, first, spline.closed, certified=True, bucket_starts=buckets
    )


class Table(NamedTuple):
    name: str
    buffer: np.ndarray
    tolerance: float | None  # None for a chord table


BUILDERS = {
    "kernel-buckets": build_kernels.bucket_starts,
    "reference-buckets": reference.bucket_starts,
}


@functools.cache
def tables(key):
    """Chord (2 and 16 samples) and certified (1e-6, 1e-12) tables of a curve, with both
    bucket builders: read-only buffers, built once and shared by every implementation."""
    spline = spline_of(key)
    out = []
    for name, builder in BUILDERS.items():
        for samples in (2, 16):
            buffer = chord_buffer(spline, samples, builder)
            out.append(Table(f"chord{samples}-{name}", *read_only(buffer), None))
        for tolerance in (1e-6, 1e-12):
            buffer = certified_buffer(key, tolerance, builder)
            out.append(Table(f"certified{tolerance}-{name}", *read_only(buffer), tolerance))
    return tuple(out)


def length_of(buffer):
    return float(buffer[layout.LENGTH])


def query_distances(buffer, rng, closed):
    """Random distances, the interval boundaries exactly and one ulp either side, 0 and L;
    on a loop also laps away (negative, beyond L, 1e6 L); never outside an open curve."""
    s_nodes = layout.unpack(buffer).s_nodes
    length = length_of(buffer)
    inside = np.concatenate(
        [
            rng.uniform(0.0, length, 64),
            s_nodes,
            np.nextafter(s_nodes, np.inf),
            np.nextafter(s_nodes, -np.inf),
            [0.0, -0.0, length, 0.5 * length],
        ]
    )
    inside = np.clip(inside, 0.0, length)
    if closed:
        laps = np.concatenate(
            [rng.uniform(-3, 4, 16) * length, [-length, 2 * length, 1e6 * length + 0.3]]
        )
        inside = np.concatenate([inside, laps, [-1e-300, -(2.0**-60) * length]])
    return np.ascontiguousarray(inside)


def beyond(length):
    return np.array([-1.0, -1e-300, length * (1 + 1e-12) + 1e-300, 2.0 * length + 1.0, 1e300])


def wrapped(d, length, closed):
    """Distances wrapped onto a loop or clamped to an open curve, as the queries take them."""
    if closed:
        return np.array([min(x % length, length) if length > 0.0 else 0.0 for x in d])
    return np.clip(d, 0.0, length)


def loop_error(error, length, closed):
    """``error`` as a distance on the loop (distances L and 0 are the same point when closed)."""
    error = np.asarray(error, dtype=float)
    if closed and length > 0.0:
        return error - length * np.round(error / length)
    return error


def polyline_distance(buffer, u):
    """Distance at parameters ``u`` (in [0, n_segments]) along a chord table's polyline."""
    views = layout.unpack(buffer)
    u_nodes, s_nodes = views.u_nodes, views.s_nodes
    j = np.clip(np.searchsorted(u_nodes, u, side="right") - 1, 0, s_nodes.size - 2)
    fraction = (u - u_nodes[j]) / (u_nodes[j + 1] - u_nodes[j])
    return s_nodes[j] + fraction * (s_nodes[j + 1] - s_nodes[j])


def polyline_rounding(buffer, spline):
    """Rounding allowed between a chord table's distances and its parameters: a few eps of
    the length and of the parameter range times the fastest chord."""
    return 8.0 * EPS * (length_of(buffer) + spline.n_segments * speed_bound(spline.coefficients))


def every(values, count):
    """About ``count`` entries of ``values``, evenly spread (always the first and the last)."""
    values = np.asarray(values)
    if values.size <= count:
        return values
    return values[np.unique(np.linspace(0, values.size - 1, count).round().astype(int))]


# -- table building ------------------------------------------------------------------------


@functools.cache
def exact_chords(key, samples):
    """Cumulative chord lengths at ``samples`` equal steps of every segment, at 40 digits."""
    c = spline_of(key).coefficients
    with mpmath.workdps(40):
        total, out = mpmath.mpf(0), [0.0]
        for i in range(c.shape[0]):
            rows = [[mpmath.mpf(float(x)) for x in c[i, :, j]] for j in range(c.shape[2])]

            def position(t, rows=rows):
                return [((a3 * t + a2) * t + a1) * t + a0 for a0, a1, a2, a3 in rows]

            previous = position(mpmath.mpf(0))
            for k in range(1, samples + 1):
                current = position(mpmath.mpf(k) / samples)
                gaps = zip(current, previous, strict=True)
                total += mpmath.sqrt(sum((x - y) ** 2 for x, y in gaps))
                previous = current
                out.append(float(total))
    return np.array(out)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("samples", [1, 2, 7, 64])
def test_chord_nodes(implementation, seed, samples):
    c = random_spline(seed).coefficients
    n = c.shape[0]
    u_nodes, s_nodes = implementation.chord_nodes(c, samples)
    u_slow, s_slow = reference.chord_nodes(c, samples)
    assert u_nodes.shape == s_nodes.shape == u_slow.shape == (n * samples + 1,)
    np.testing.assert_allclose(u_nodes, u_slow, rtol=0, atol=1e-13 * n)
    np.testing.assert_allclose(s_nodes, s_slow, rtol=0, atol=1e-13 * s_slow[-1])
    assert s_nodes[0] == u_nodes[0] == 0.0
    assert np.all(np.diff(s_nodes) >= 0.0)
    # against exact arithmetic: u = i + k / samples, s the sum of exact chords; each of the
    # N chords carries a few eps of the coordinates' scale (and of |P'| for the rounding of
    # t), and their running sum N eps of the length.
    count = n * samples
    np.testing.assert_allclose(u_nodes, np.arange(count + 1) / samples, rtol=0, atol=2 * EPS * n)
    exact = exact_chords(seed, samples)
    scale = float(np.abs(c).sum(axis=1).max())
    chord_rounding = 8.0 * EPS * math.sqrt(c.shape[2]) * scale + EPS * speed_bound(c)
    np.testing.assert_allclose(
        s_nodes, exact, rtol=0, atol=count * (chord_rounding + EPS * exact[-1])
    )


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("tolerance", TOLERANCES)
def test_build_certified(implementation, seed, tolerance):
    spline = random_spline(seed)
    c = spline.coefficients
    n = spline.n_segments
    u_nodes, s_nodes, inverse, stats = implementation.build_certified(c, tolerance)
    u_slow, s_slow, inv_slow, stats_slow = reference_certified(seed, tolerance)
    # the same accept/split decisions as the reference, hence the same intervals
    assert u_nodes.shape == s_nodes.shape == u_slow.shape
    assert inverse.shape == inv_slow.shape == (u_nodes.size - 1, INVERSE_ORDER)
    np.testing.assert_allclose(u_nodes, u_slow, rtol=0, atol=1e-13 * n)
    np.testing.assert_allclose(s_nodes, s_slow, rtol=0, atol=1e-13 * s_slow[-1])
    # The inverse maps an interval's normalised distance to u = u_j + h_j (x + 1): compare the
    # Chebyshev coefficients in parameter units, like the nodes.
    half = 0.5 * np.diff(u_slow)[:, None]
    np.testing.assert_allclose(inverse * half, inv_slow * half, rtol=0, atol=1e-13 * n)
    assert stats.shape == stats_slow.shape == (n, 3)
    np.testing.assert_array_equal(stats[:, 2], stats_slow[:, 2])
    # The quadrature estimate sums |tail coefficients| of the speed's interpolant over all
    # intervals; computed in different orders, each coefficient carries rounding up to
    # 17 eps ||row||_1 max|P'|, times the interval's length (which sum to n), both sides.
    rows = float(np.abs(CHEB_FROM_VALUES[-2:]).sum())
    rounding = 2 * 2 * 17 * EPS * rows * speed_bound(c) * n
    assert abs(stats[:, 1].sum() - stats_slow[:, 1].sum()) <= rounding
    # The worst inversion error is measured with each build's own inverse: its difference is
    # bounded by the coefficient difference plus Clenshaw rounding, in distance units.
    spread = np.abs(inverse - inv_slow).sum(axis=1) + 40 * EPS * np.abs(inv_slow).sum(axis=1)
    allowed = float(np.max(half[:, 0] * spread)) * speed_bound(c) + 4 * EPS * s_slow[-1]
    assert np.max(np.abs(stats[:, 0] - stats_slow[:, 0])) <= allowed
    # the build met its own target on every segment: a quarter of tolerance * rough length
    budgets = tolerance * reference.rough_lengths(c)
    assert np.all(stats[:, 0] <= 0.25 * budgets)
    assert np.all(np.diff(u_nodes) > 0.0)
    assert np.all(np.diff(s_nodes) >= 0.0)
    # every interval lies inside one segment: the knots are nodes
    assert u_nodes[0] == 0.0
    assert np.all(np.isin(np.arange(n + 1.0), u_nodes))
    # against quadrature: the distances at the knots and at some nodes inside segments
    truth = truth_of(seed)
    budget = tolerance * truth.length + truth.uncertainty
    knots = np.searchsorted(u_nodes, np.arange(n + 1.0))
    np.testing.assert_allclose(s_nodes[knots], truth.starts, rtol=0, atol=budget)
    inner = every(np.setdiff1d(np.arange(u_nodes.size), knots), 12)
    np.testing.assert_allclose(s_nodes[inner], truth.s_many(u_nodes[inner]), rtol=0, atol=budget)


def bucket_truth(s_nodes, scale, count):
    """``out[b]``: last ``j`` with ``s_nodes[j] <= b / scale``, clipped to [0, m - 1], by search."""
    m = s_nodes.size - 1
    out = []
    for b in range(count):
        edge = b / scale if scale > 0.0 else 0.0
        last = max((j for j in range(m + 1) if s_nodes[j] <= edge), default=0)
        out.append(min(max(last, 0), max(m - 1, 0)))
    return np.array(out, dtype=float)


@pytest.mark.parametrize("seed", SEEDS)
def test_bucket_starts(implementation, seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 40))
    steps = rng.uniform(0.0, 2.0, m) * (rng.uniform(size=m) > 0.2)  # some zero-length intervals
    s_nodes = np.concatenate([[0.0], np.cumsum(steps)])
    for scale in (m / s_nodes[-1] if s_nodes[-1] > 0 else 0.0, 0.0, 3.7, 1e-3):
        got, slow = np.full(m + 1, -7.0), np.full(m + 1, -7.0)
        implementation.bucket_starts(s_nodes, scale, got)
        reference.bucket_starts(s_nodes, scale, slow)
        np.testing.assert_array_equal(got, slow)
        np.testing.assert_array_equal(got, bucket_truth(s_nodes, scale, m + 1))
        assert np.all((got >= 0) & (got <= max(m - 1, 0)))
    # the implementation and the reference give the same packed buffers
    spline = spline_of(seed)
    for samples in (2, 16):
        np.testing.assert_array_equal(
            chord_buffer(spline, samples, implementation.bucket_starts),
            chord_buffer(spline, samples, reference.bucket_starts),
        )
    np.testing.assert_array_equal(
        certified_buffer(seed, 1e-10, implementation.bucket_starts),
        certified_buffer(seed, 1e-10, reference.bucket_starts),
    )


def test_pack_unpack_round_trip(implementation):
    spline = spline_of(5)
    c = spline.coefficients
    u_nodes, s_nodes, inverse, _ = kernel_certified(5, 1e-8)
    first = segment_first(u_nodes, spline.n_segments)
    buffer = layout.pack(c, u_nodes, s_nodes, inverse, first, spline.closed, certified=True,
                         bucket_starts=implementation.bucket_starts)  # fmt: skip
    views = layout.unpack(buffer)
    assert isinstance(views, layout.TableViews)
    for view, original in zip(views[:4], [c, u_nodes, s_nodes, inverse], strict=True):
        np.testing.assert_array_equal(view, original)
    np.testing.assert_array_equal(views.coefficients, c)
    np.testing.assert_array_equal(views.u_nodes, u_nodes)
    np.testing.assert_array_equal(views.s_nodes, s_nodes)
    np.testing.assert_array_equal(views.inverse, inverse)
    np.testing.assert_array_equal(views[5], first)
    np.testing.assert_array_equal(views.segment_first, first)
    buckets = np.empty(views.buckets.size)
    implementation.bucket_starts(s_nodes, float(buffer[layout.BUCKET_SCALE]), buckets)
    np.testing.assert_array_equal(views.buckets, buckets)
    assert buffer[6] == buffer[layout.LENGTH] == s_nodes[-1]
    assert buffer[7] == buffer[layout.CLOSED] == float(spline.closed)
    assert buffer[layout.CERTIFIED] == 1.0
    assert buffer[layout.N_SEGMENTS] == spline.n_segments
    assert buffer[layout.DIM] == spline.dim
    assert buffer[layout.N_INTERVALS] == inverse.shape[0]
    assert buffer[layout.ORDER] == INVERSE_ORDER


def test_rough_lengths_match_the_kernels_budgets(implementation):
    spline = random_spline(3)
    c = spline.coefficients
    rough = reference.rough_lengths(c)
    _, chords = implementation.chord_nodes(c, ROUGH_CHORDS)
    per_segment = np.diff(chords[::ROUGH_CHORDS])
    np.testing.assert_allclose(rough, per_segment, rtol=1e-13)


def test_segments_are_built_independently(implementation):
    """A segment's intervals depend on that segment only: chunks give the same table."""
    spline = random_spline(4)
    c = spline.coefficients
    whole = implementation.build_certified(c, 1e-10)
    first = implementation.build_certified(np.ascontiguousarray(c[:3]), 1e-10)
    rest = implementation.build_certified(np.ascontiguousarray(c[3:]), 1e-10)
    np.testing.assert_array_equal(whole[2], np.concatenate([first[2], rest[2]]))
    np.testing.assert_array_equal(whole[3], np.concatenate([first[3], rest[3]]))
    np.testing.assert_array_equal(whole[0], np.concatenate([first[0], rest[0][1:] + 3]))


# -- queries -------------------------------------------------------------------------------


def _scale(coefficients):
    return float(np.abs(coefficients).max())


def _same_segment(u, v, spline):
    """Where parameters ``u`` and ``v`` lie in the same segment (wrapped on a loop)."""
    first, _ = locate_segments(u, spline.n_segments, spline.closed)
    second, _ = locate_segments(v, spline.n_segments, spline.closed)
    return first == second


def check_param_truth(table, d, u, key):
    """``u = param_at(d)`` against ground truth: a chord table's polyline, or quadrature."""
    spline = spline_of(key)
    length = length_of(table.buffer)
    target = wrapped(d, length, spline.closed)
    if table.tolerance is None:  # the polyline through the table's nodes reaches d at u
        error = loop_error(polyline_distance(table.buffer, u) - target, length, spline.closed)
        assert np.abs(error).max() <= polyline_rounding(table.buffer, spline), table.name
        return
    truth = truth_of(key)
    picked = every(np.arange(d.size), 16)
    error = loop_error(truth.s_many(u[picked]) - target[picked], truth.length, spline.closed)
    budget = table.tolerance * truth.length + truth.uncertainty
    assert np.abs(error).max() <= budget, table.name


@pytest.mark.parametrize("seed", SEEDS)
def test_param_at(implementation, seed):
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)
    for name, buffer, tolerance in tables(seed):
        d = query_distances(buffer, rng, spline.closed)
        for clamp in (True, False):
            got, slow = np.full(d.size, np.nan), np.full(d.size, np.nan)
            assert implementation.param_at(buffer, d, clamp, got) == -1
            assert reference.param_at(buffer, d, clamp, slow) == -1
            np.testing.assert_allclose(
                got, slow, rtol=0, atol=1e-12 * spline.n_segments, err_msg=name
            )
            assert np.all((got >= 0.0) & (got <= spline.n_segments))
            if clamp:  # (d is on the curve: both answer the same)
                check_param_truth(Table(name, buffer, tolerance), d, got, seed)


def one_at_a_time(buffer, d):
    """Parameters and points at distances on the curve, one distance per call: the functions
    a batch's blocks must equal bit for bit."""
    views = layout.unpack(buffer)
    scale = float(buffer[layout.BUCKET_SCALE])
    args = (views.buckets, scale, views.u_nodes, views.s_nodes)
    if views.inverse.shape[1] == 0:
        u = [kernels._param_linear(*args, float(x)) for x in d]
    else:
        u = [kernels._param_chebyshev(*args, views.inverse, float(x)) for x in d]
    points = np.empty((d.size, int(buffer[layout.DIM])))
    for q, x in enumerate(d):
        kernels.sample_one(buffer, float(x), 0, points[q])
    return np.array(u), points


@pytest.mark.parametrize("seed", [*SEEDS[:4], "repeated"])
def test_blocks_equal_one_distance_at_a_time(implementation, seed):
    """param_at and sample work in blocks (sorted runs within one interval read its inverse
    row once); every answer equals the one-distance functions' bit for bit, in any order."""
    if implementation.param_at is reference.param_at:
        pytest.skip("the NumPy twin is checked against the kernels to rounding, not bits")
    spline = spline_of(seed) if seed != "repeated" else catmull_rom(
        [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0], [2.0, 1.0], [0.0, 3.0]]
    )  # fmt: skip
    rng = np.random.default_rng(7)
    builders = [(name, buffer) for name, buffer, _ in tables(seed)] if seed != "repeated" else [
        ("chord16", chord_buffer(spline, 16, build_kernels.bucket_starts)),
        ("certified", layout.pack(spline.coefficients, *_certified_parts(spline),
                                  spline.closed, True, build_kernels.bucket_starts)),
    ]  # fmt: skip
    for name, buffer in builders:
        length = length_of(buffer)
        s_nodes = layout.unpack(buffer).s_nodes
        scattered = np.clip(np.concatenate([rng.uniform(0, length, 300), s_nodes]), 0, length)
        narrow = np.sort(rng.uniform(0.3, 0.30001, 600)) * length  # blocks in one interval
        d = np.concatenate([scattered, np.sort(scattered), narrow, narrow[::-1], [length] * 300])
        wrapped = np.minimum(d % length, length) if spline.closed else d  # as the batch wraps
        u_one, points_one = one_at_a_time(buffer, wrapped)
        u, points = np.empty(d.size), np.empty((d.size, spline.dim))
        assert implementation.param_at(buffer, d, True, u) == -1
        assert implementation.sample(buffer, d, 0, True, points) == -1
        np.testing.assert_array_equal(u, u_one, err_msg=name)
        np.testing.assert_array_equal(points, points_one, err_msg=name)


def test_blocks_of_large_tables_equal_one_distance_at_a_time(implementation):
    """Sections over a mebibyte are loaded ahead in passes of their own: the same answers.

    A table of 16400 segments, its intervals with a linear inverse row (x = y), so that both
    the coefficients and the inverse are large without a long certified build."""
    if implementation.param_at is reference.param_at:
        pytest.skip("the NumPy twin is checked against the kernels to rounding, not bits")
    angles = np.linspace(0.0, 40.0, 16401)
    spline = catmull_rom(np.column_stack([np.cos(angles), np.sin(angles)]) * (1 + angles)[:, None])
    u_nodes, s_nodes = build_kernels.chord_nodes(spline.coefficients, 1)
    inverse = np.zeros((u_nodes.size - 1, INVERSE_ORDER))
    inverse[:, 1] = 1.0
    first = segment_first(u_nodes, spline.n_segments)
    buffer = layout.pack(spline.coefficients, u_nodes, s_nodes, inverse, first, False, True,
                         build_kernels.bucket_starts)  # fmt: skip
    views = layout.unpack(buffer)
    assert views.coefficients.size > interval_kernels.LARGE < views.inverse.size
    d = np.random.default_rng(3).uniform(0.0, length_of(buffer), 1500)
    u_one, points_one = one_at_a_time(buffer, d)
    u, points = np.empty(d.size), np.empty((d.size, 2))
    assert implementation.param_at(buffer, d, True, u) == -1
    assert implementation.sample(buffer, d, 0, True, points) == -1
    np.testing.assert_array_equal(u, u_one)
    np.testing.assert_array_equal(points, points_one)


def _certified_parts(spline):
    u_nodes, s_nodes, inverse, _ = build_kernels.build_certified(spline.coefficients, 1e-10)
    return u_nodes, s_nodes, inverse, segment_first(u_nodes, spline.n_segments)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("nu", [0, 1, 2])
def test_sample(implementation, seed, nu):
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)
    scale_of_curve = _scale(spline.coefficients)
    for name, buffer, _ in tables(seed):
        d = query_distances(buffer, rng, spline.closed)
        got = np.full((d.size, spline.dim), np.nan)
        slow = np.full((d.size, spline.dim), np.nan)
        assert implementation.sample(buffer, d, nu, True, got) == -1
        assert reference.sample(buffer, d, nu, True, slow) == -1
        # The curvature jumps at knots (the splines are C1): where the two parameters,
        # equal to rounding, fall on either side of a knot, only nu < 2 must agree.
        u, u_slow = np.empty(d.size), np.empty(d.size)
        implementation.param_at(buffer, d, True, u)
        reference.param_at(buffer, d, True, u_slow)
        same = _same_segment(u, u_slow, spline) if nu == 2 else np.ones(d.size, dtype=bool)
        assert same.mean() > 0.8
        scale = scale_of_curve if nu == 0 else float(np.abs(slow[same]).max(initial=1.0))
        np.testing.assert_allclose(got[same], slow[same], rtol=0, atol=1e-12 * scale,
                                   err_msg=name)  # fmt: skip
        # sample is param_at followed by evaluation at that parameter: the spline's own
        # point, unit tangent and curvature vector there (away from zero speed, where the
        # tangent is a limit direction and the curvature is zero)
        if nu == 0:
            np.testing.assert_allclose(got, spline(u), rtol=0, atol=1e-12 * scale, err_msg=name)
            continue
        first = spline(u, nu=1)
        speed = np.linalg.norm(first, axis=1, keepdims=True)
        moving = speed[:, 0] > 1e-6 * scale_of_curve
        assert moving.any()
        first, speed, got = first[moving], speed[moving], got[moving]
        unit = first / speed
        if nu == 1:
            np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0, rtol=0, atol=1e-14)
            np.testing.assert_allclose(got, unit, rtol=0, atol=1e-12, err_msg=name)
            continue
        second = spline(u[moving], nu=2)
        along = np.sum(second * unit, axis=1, keepdims=True)
        expected = (second - along * unit) / speed**2
        magnitude = np.linalg.norm(second, axis=1, keepdims=True) / speed**2
        np.testing.assert_allclose(
            got, expected, rtol=0, atol=1e-12 * magnitude.max(), err_msg=name
        )


@functools.cache
def sample_one_cases(seed, nu):
    """Per table: validated distances (inside [0, L]) and the reference's answers, one by one."""
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)
    cases = []
    for name, buffer, _ in tables(seed):
        d = query_distances(buffer, rng, closed=False)[::3]
        slow = np.empty((d.size, spline.dim))
        for q, x in enumerate(d):
            reference.sample_one(buffer, float(x), nu, slow[q])
        cases.append((name, buffer, d, read_only(slow)[0]))
    return cases


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("nu", [0, 1, 2])
def test_sample_one(implementation, seed, nu):
    spline = spline_of(seed)
    for name, buffer, d, slow in sample_one_cases(seed, nu):
        length = length_of(buffer)
        got = np.empty((d.size, spline.dim))
        for q, x in enumerate(d):
            assert 0.0 <= x <= length
            implementation.sample_one(buffer, float(x), nu, got[q])
        scale = _scale(spline.coefficients) if nu == 0 else float(np.abs(slow).max(initial=1.0))
        np.testing.assert_allclose(got, slow, rtol=0, atol=1e-12 * scale, err_msg=name)
        # the scalar fast path of sample: the same answers as the batch
        batch = np.empty((d.size, spline.dim))
        assert implementation.sample(buffer, np.ascontiguousarray(d), nu, True, batch) == -1
        np.testing.assert_allclose(got, batch, rtol=0, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("seed", SEEDS)
def test_distance_at(implementation, seed):
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)
    n = spline.n_segments
    u = np.concatenate(
        [rng.uniform(0, n, 64), np.arange(n + 1.0), np.nextafter(np.arange(n + 1.0), -1)]
    )
    u = np.clip(u, 0.0, n)
    if spline.closed:
        u = np.concatenate([u, rng.uniform(-3 * n, 4 * n, 16), [-1e-300, 1e6 * n + 0.25]])
    u = np.ascontiguousarray(u)
    # the parameters the queries measure to: wrapped onto a loop
    on_curve = np.array([x % n if spline.closed else x for x in u])
    truth = truth_of(seed)
    picked = every(np.arange(u.size), 16)
    exact = truth.s_many(on_curve[picked])
    for name, buffer, tolerance in tables(seed):
        got, slow = np.full(u.size, np.nan), np.full(u.size, np.nan)
        assert implementation.distance_at(buffer, u, got) == -1
        assert reference.distance_at(buffer, u, slow) == -1
        length = length_of(buffer)
        np.testing.assert_allclose(got, slow, rtol=0, atol=1e-12 * length, err_msg=name)
        if tolerance is None:  # a chord table: along its polyline
            error = loop_error(got - polyline_distance(buffer, on_curve), length, spline.closed)
            assert np.abs(error).max() <= polyline_rounding(buffer, spline), name
        else:  # within the table's tolerance of the length's integral, twice over (the
            # nodes' distances and the integral from the interval's start), and clamped to
            # the interval's own distances, hence to [0, L]
            assert np.all((got >= 0.0) & (got <= length)), name
            error = loop_error(got[picked] - exact, truth.length, spline.closed)
            budget = tolerance * truth.length + truth.uncertainty
            assert np.abs(error).max() <= 2.0 * budget, name


# -- bad-index codes -----------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_bad_distance_codes(implementation, seed):
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)

    def sample_tangents(b, x, c, o):
        return implementation.sample(b, x, 1, c, o)

    for name, buffer, _ in tables(seed):
        length = length_of(buffer)
        for k in (0, 3, 9):
            for bad in (np.nan, np.inf, -np.inf):
                d = rng.uniform(0.0, length, 10)
                d[k] = bad
                d[-1] = np.nan if k < 9 else d[-1]  # a later bad value must not win
                for clamp in (True, False):
                    for query, out_shape in (
                        (implementation.param_at, (10,)),
                        (sample_tangents, (10, spline.dim)),
                    ):
                        assert query(buffer, d, clamp, np.empty(out_shape)) == k, name
                u = rng.uniform(0.0, spline.n_segments, 10)
                u[k] = bad
                assert implementation.distance_at(buffer, u, np.empty(10)) == k, name
        # outside an open curve without clamping: the index of the first such distance
        for k, outside in zip((0, 4, 9, 2, 7), beyond(length), strict=True):
            d = rng.uniform(0.0, length, 10)
            d[k] = outside
            expected = -1 if spline.closed else k
            for nu in (0, 2):
                got = implementation.sample(buffer, d, nu, False, np.empty((10, spline.dim)))
                assert got == expected, (name, outside)
            assert implementation.param_at(buffer, d, False, np.empty(10)) == expected, name
            # with clamping (or on a loop) every distance is answered
            assert implementation.param_at(buffer, d, True, np.empty(10)) == -1, name


def test_clamped_ends_on_open_curve(implementation):
    spline = spline_of("open")
    for name, buffer, tolerance in tables("open"):
        length = length_of(buffer)
        d = np.ascontiguousarray(np.concatenate([beyond(length), [0.0, length]]))
        got, slow = np.empty(d.size), np.empty(d.size)
        assert implementation.param_at(buffer, d, True, got) == -1
        assert reference.param_at(buffer, d, True, slow) == -1
        np.testing.assert_allclose(got, slow, rtol=0, atol=1e-12 * spline.n_segments, err_msg=name)
        np.testing.assert_allclose(got[:2], got[5], atol=0)  # below 0: as at 0
        np.testing.assert_allclose(got[2:5], got[6], atol=0)  # beyond L: as at L
        assert got[5] == 0.0, name  # the ends' parameters exactly
        assert got[6] == spline.n_segments, name
        check_param_truth(Table(name, buffer, tolerance), d, got, "open")


# -- the nearest point near a distance: a follower's frame in one call ------------------------


def near_case(seed, buffer, rng, count=40):
    """Points around the curve, window starts (off an open curve, laps away on a loop, on the
    ends and the seam) and reaches, short and long (less than half a loop)."""
    spline = spline_of(seed)
    length = length_of(buffer)
    n = spline.n_segments
    points = spline(rng.uniform(0.0, n, count)) + rng.normal(scale=0.3, size=(count, spline.dim))
    far = 3.0 * length if spline.closed else 0.2 * length
    starts = rng.uniform(-far, length + far, count)
    starts[:5] = [0.0, length, np.nextafter(length, 0.0), 0.5 * length, -0.0]
    reaches = (0.01 * length, 0.2 * length, 0.49 * length if spline.closed else 2.0 * length)
    return np.ascontiguousarray(points), starts, reaches


def near_by_three_kernels(buffer, spline, points, starts, reach):
    """The definition: the windows' ends by param_at, the ranges searched by closest_in_ranges,
    the parameters found measured by distance_at (the compiled kernels, one after another)."""
    length = length_of(buffer)
    if spline.closed:
        starts = np.mod(starts, length)
    ends = np.column_stack([starts - reach, starts + reach])
    if not spline.closed:
        ends = np.clip(ends, 0.0, length)
    ranges = np.empty_like(ends)
    assert kernels.param_at(buffer, ends.ravel(), True, ranges.reshape(-1)) == -1
    if spline.closed:
        ranges[ranges[:, 1] < ranges[:, 0], 1] += spline.n_segments
    boxes, level_starts, slack, _, _ = search_arguments(spline, points)
    u, d = np.empty(len(points)), np.empty(len(points))
    assert closest_kernels.closest_in_ranges(spline.coefficients, boxes, level_starts, slack,
                                             points, ranges, spline.closed, u) == -1  # fmt: skip
    assert kernels.distance_at(buffer, u, d) == -1
    return u, d


@pytest.mark.parametrize("seed", SEEDS)
def test_closest_near_is_the_three_kernels_in_one_call(implementation, seed):
    """Bit for bit the three kernels in turn (the NumPy twin, which finds roots another way:
    points as near, to rounding, and their distances as distance_at measures them)."""
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)
    for name, buffer, _ in tables(seed)[:: 1 if implementation.name == "kernel" else 3]:
        points, starts, reaches = near_case(seed, buffer, rng)
        boxes, level_starts, slack, factor, _ = search_arguments(spline, points)
        for reach in reaches:
            out = np.vstack([starts, np.full(starts.size, np.nan)])
            assert implementation.closest_near(buffer, boxes, level_starts, slack, factor, points,
                                               reach, out) == -1  # fmt: skip
            u, d = near_by_three_kernels(buffer, spline, points, starts, reach)
            if implementation.name != "reference":
                np.testing.assert_array_equal(out, np.vstack([u, d]), err_msg=name)
                continue
            gaps = np.linalg.norm(spline(out[0]) - points, axis=1)
            exact = np.linalg.norm(spline(u) - points, axis=1)
            np.testing.assert_allclose(gaps, exact, rtol=0, atol=1e-9, err_msg=name)
            measured = np.empty(u.size)
            reference.distance_at(buffer, out[0], measured)
            np.testing.assert_array_equal(out[1], measured, err_msg=name)


@pytest.mark.parametrize("seed", SEEDS[:4])
def test_closest_near_with_rescaled_search_gives_the_same_answers(implementation, seed):
    """The search may run on coordinates scaled by a power of two (extreme curves): exact, so
    the parameters and distances are those of the unscaled search, bit for bit."""
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)
    name, buffer, _ = tables(seed)[-1]
    points, starts, (_, reach, _) = near_case(seed, buffer, rng)
    boxes, level_starts, slack, factor, _ = search_arguments(spline, points)
    assert factor == 1.0
    plain = np.vstack([starts, starts])
    implementation.closest_near(buffer, boxes, level_starts, slack, 1.0, points, reach, plain)
    for factor in (2.0**-40, 2.0**50):  # within range: squares neither overflow nor underflow
        scaled = np.vstack([starts, starts])
        found = implementation.closest_near(buffer, boxes * factor, level_starts, slack * factor,
                                            factor, points * factor, reach, scaled)  # fmt: skip
        assert found == -1
        np.testing.assert_array_equal(scaled, plain, err_msg=name)


@pytest.mark.parametrize("seed", SEEDS[::2])
def test_closest_near_one_is_closest_near_for_one_point(implementation, seed):
    """The follower's scalar call answers as the batch does, bit for bit, scaled or not (the
    twin's distances to an ulp: its matrix product rounds differently for one row)."""
    spline = spline_of(seed)
    rng = np.random.default_rng(seed)

    def same(one, column):
        if implementation.name != "reference":
            return one == tuple(column)
        return one[0] == column[0] and one[1] == pytest.approx(column[1], rel=4 * EPS, abs=0)

    for name, buffer, _ in tables(seed)[::3]:
        points, starts, reaches = near_case(seed, buffer, rng, count=12)
        boxes, level_starts, slack, factor, _ = search_arguments(spline, points)
        for reach in reaches:
            batch = np.vstack([starts, starts])
            implementation.closest_near(buffer, boxes, level_starts, slack, factor, points,
                                        reach, batch)  # fmt: skip
            for q, start in enumerate(starts):
                one = implementation.closest_near_one(buffer, boxes, level_starts, slack, factor,
                                                      points[q], reach, float(start))  # fmt: skip
                assert same(one, batch[:, q]), name
            tiny = 2.0**-30
            one = implementation.closest_near_one(
                buffer,
                boxes * tiny,
                level_starts,
                slack * tiny,
                tiny,
                points[0] * tiny,
                reach,
                float(starts[0]),
            )
            assert same(one, batch[:, 0]), name
