"""The numba arc-length kernels against their NumPy references, on the same inputs."""

from __future__ import annotations

import numpy as np
import pytest

from hermite import HermiteSpline, catmull_rom
from hermite import _arclength_kernels as kernels
from hermite import _arclength_reference as reference

EPS = float(np.finfo(np.float64).eps)
TOLERANCES = (1e-6, 1e-10, 1e-12)
SEEDS = range(8)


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


def speed_bound(coefficients):
    """max |P'| over all segments: |c1| + 2 |c2| + 3 |c3| per coordinate."""
    c = np.abs(coefficients)
    return float(np.max(np.linalg.norm(c[:, 1] + 2 * c[:, 2] + 3 * c[:, 3], axis=1)))


def segment_first(u_nodes, n_segments):
    return np.searchsorted(u_nodes[:-1], np.arange(n_segments + 1.0)).astype(np.float64)


def chord_buffer(spline, samples, buckets):
    c = spline.coefficients
    u_nodes, s_nodes = kernels.chord_nodes(c, samples)
    first = np.arange(spline.n_segments + 1, dtype=np.float64) * samples
    inverse = np.zeros((u_nodes.size - 1, 0))
    return reference.pack(
        c, u_nodes, s_nodes, inverse, first, spline.closed, certified=False, bucket_starts=buckets
    )


def certified_buffer(spline, tolerance, buckets):
    c = spline.coefficients
    u_nodes, s_nodes, inverse, _ = kernels.build_certified(c, tolerance)
    first = segment_first(u_nodes, spline.n_segments)
    return reference.pack(
        c, u_nodes, s_nodes, inverse, first, spline.closed, certified=True, bucket_starts=buckets
    )


BUILDERS = {"kernel-buckets": kernels.bucket_starts, "reference-buckets": reference.bucket_starts}


def buffers(spline):
    """Chord (2 and 16 samples) and certified (1e-6, 1e-12) buffers, with both bucket builders."""
    out = []
    for name, builder in BUILDERS.items():
        for samples in (2, 16):
            out.append((f"chord{samples}-{name}", chord_buffer(spline, samples, builder)))
        for tolerance in (1e-6, 1e-12):
            out.append(
                (f"certified{tolerance}-{name}", certified_buffer(spline, tolerance, builder))
            )
    return out


def query_distances(buffer, rng, closed):
    """Random distances, the interval boundaries exactly and one ulp either side, 0 and L;
    on a loop also laps away (negative, beyond L, 1e6 L); never outside an open curve."""
    _, _, s_nodes, _, _, _ = reference.unpack(buffer)
    length = float(buffer[6])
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


# -- table building ------------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("samples", [1, 2, 7, 64])
def test_chord_nodes(seed, samples):
    c = random_spline(seed).coefficients
    u_fast, s_fast = kernels.chord_nodes(c, samples)
    u_slow, s_slow = reference.chord_nodes(c, samples)
    assert u_fast.shape == u_slow.shape == (c.shape[0] * samples + 1,)
    np.testing.assert_allclose(u_fast, u_slow, rtol=0, atol=1e-13 * c.shape[0])
    np.testing.assert_allclose(s_fast, s_slow, rtol=0, atol=1e-13 * s_slow[-1])
    assert s_fast[0] == u_fast[0] == 0.0
    assert np.all(np.diff(s_fast) >= 0.0)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("tolerance", TOLERANCES)
def test_build_certified(seed, tolerance):
    spline = random_spline(seed)
    c = spline.coefficients
    n = spline.n_segments
    u_fast, s_fast, inv_fast, stats_fast = kernels.build_certified(c, tolerance)
    u_slow, s_slow, inv_slow, stats_slow = reference.build_certified(c, tolerance)
    # the same accept/split decisions, hence the same intervals
    assert u_fast.shape == u_slow.shape
    assert inv_fast.shape == inv_slow.shape == (u_fast.size - 1, reference.INVERSE_ORDER)
    np.testing.assert_allclose(u_fast, u_slow, rtol=0, atol=1e-13 * n)
    np.testing.assert_allclose(s_fast, s_slow, rtol=0, atol=1e-13 * s_slow[-1])
    # The inverse maps an interval's normalised distance to u = u_j + h_j (x + 1): compare the
    # Chebyshev coefficients in parameter units, like the nodes.
    half = 0.5 * np.diff(u_slow)[:, None]
    np.testing.assert_allclose(inv_fast * half, inv_slow * half, rtol=0, atol=1e-13 * n)
    assert stats_fast.shape == stats_slow.shape == (n, 3)
    np.testing.assert_array_equal(stats_fast[:, 2], stats_slow[:, 2])
    # The quadrature estimate sums |tail coefficients| of the speed's interpolant over all
    # intervals; computed in different orders, each coefficient carries rounding up to
    # 17 eps ||row||_1 max|P'|, times the interval's length (which sum to n), both sides.
    rows = float(np.abs(reference.CHEB_FROM_VALUES[-2:]).sum())
    rounding = 2 * 2 * 17 * EPS * rows * speed_bound(c) * n
    assert abs(stats_fast[:, 1].sum() - stats_slow[:, 1].sum()) <= rounding
    # The worst inversion error is measured with each build's own inverse: its difference is
    # bounded by the coefficient difference plus Clenshaw rounding, in distance units.
    spread = np.abs(inv_fast - inv_slow).sum(axis=1) + 40 * EPS * np.abs(inv_slow).sum(axis=1)
    allowed = float(np.max(half[:, 0] * spread)) * speed_bound(c) + 4 * EPS * s_slow[-1]
    assert np.max(np.abs(stats_fast[:, 0] - stats_slow[:, 0])) <= allowed
    # the build met its own target on every segment: a quarter of tolerance * rough length
    budgets = tolerance * reference.rough_lengths(c)
    assert np.all(stats_fast[:, 0] <= 0.25 * budgets)
    assert np.all(np.diff(u_fast) > 0.0)
    assert np.all(np.diff(s_fast) >= 0.0)


@pytest.mark.parametrize("seed", SEEDS)
def test_bucket_starts(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 40))
    steps = rng.uniform(0.0, 2.0, m) * (rng.uniform(size=m) > 0.2)  # some zero-length intervals
    s_nodes = np.concatenate([[0.0], np.cumsum(steps)])
    for scale in (m / s_nodes[-1] if s_nodes[-1] > 0 else 0.0, 0.0, 3.7, 1e-3):
        fast, slow = np.full(m + 1, -7.0), np.full(m + 1, -7.0)
        kernels.bucket_starts(s_nodes, scale, fast)
        reference.bucket_starts(s_nodes, scale, slow)
        np.testing.assert_array_equal(fast, slow)
        assert np.all((slow >= 0) & (slow <= max(m - 1, 0)))
    # the two builders give the same packed buffers
    spline = random_spline(seed)
    for samples in (2, 16):
        np.testing.assert_array_equal(
            chord_buffer(spline, samples, kernels.bucket_starts),
            chord_buffer(spline, samples, reference.bucket_starts),
        )
    np.testing.assert_array_equal(
        certified_buffer(spline, 1e-10, kernels.bucket_starts),
        certified_buffer(spline, 1e-10, reference.bucket_starts),
    )


def test_pack_unpack_round_trip():
    spline = random_spline(5)
    c = spline.coefficients
    u_nodes, s_nodes, inverse, _ = kernels.build_certified(c, 1e-8)
    first = segment_first(u_nodes, spline.n_segments)
    buffer = reference.pack(c, u_nodes, s_nodes, inverse, first, spline.closed, certified=True)
    views = reference.unpack(buffer)
    for view, original in zip(views[:4], [c, u_nodes, s_nodes, inverse], strict=True):
        np.testing.assert_array_equal(view, original)
    np.testing.assert_array_equal(views[5], first)
    assert buffer[6] == s_nodes[-1]
    assert buffer[7] == float(spline.closed)


# -- queries -------------------------------------------------------------------------------


def _scale(coefficients):
    return float(np.abs(coefficients).max())


def _same_segment(u, v, spline):
    """Where parameters ``u`` and ``v`` lie in the same segment (wrapped on a loop)."""
    from hermite._spline_reference import locate_segments

    first, _ = locate_segments(u, spline.n_segments, spline.closed)
    second, _ = locate_segments(v, spline.n_segments, spline.closed)
    return first == second


@pytest.mark.parametrize("seed", SEEDS)
def test_param_at(seed):
    spline = random_spline(seed)
    rng = np.random.default_rng(seed)
    for name, buffer in buffers(spline):
        d = query_distances(buffer, rng, spline.closed)
        for clamp in (True, False):
            fast, slow = np.full(d.size, np.nan), np.full(d.size, np.nan)
            assert kernels.param_at(buffer, d, clamp, fast) == -1
            assert reference.param_at(buffer, d, clamp, slow) == -1
            np.testing.assert_allclose(
                fast, slow, rtol=0, atol=1e-12 * spline.n_segments, err_msg=name
            )
            assert np.all((fast >= 0.0) & (fast <= spline.n_segments))


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("nu", [0, 1, 2])
def test_sample(seed, nu):
    spline = random_spline(seed)
    rng = np.random.default_rng(seed)
    for name, buffer in buffers(spline):
        d = query_distances(buffer, rng, spline.closed)
        fast = np.full((d.size, spline.dim), np.nan)
        slow = np.full((d.size, spline.dim), np.nan)
        assert kernels.sample(buffer, d, nu, True, fast) == -1
        assert reference.sample(buffer, d, nu, True, slow) == -1
        # The curvature jumps at knots (the splines are C1): where the two parameters,
        # equal to rounding, fall on either side of a knot, only nu < 2 must agree.
        u, u_slow = np.empty(d.size), np.empty(d.size)
        kernels.param_at(buffer, d, True, u)
        reference.param_at(buffer, d, True, u_slow)
        same = _same_segment(u, u_slow, spline) if nu == 2 else np.ones(d.size, dtype=bool)
        assert same.mean() > 0.8
        fast, slow = fast[same], slow[same]
        scale = _scale(spline.coefficients) if nu == 0 else float(np.abs(slow).max(initial=1.0))
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12 * scale, err_msg=name)
        # sample is param_at followed by evaluation at that parameter
        if nu == 0:
            np.testing.assert_allclose(fast, spline(u), rtol=0, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("nu", [0, 1, 2])
def test_sample_one(seed, nu):
    spline = random_spline(seed)
    rng = np.random.default_rng(seed)
    for name, buffer in buffers(spline):
        length = float(buffer[6])
        d = query_distances(buffer, rng, closed=False)[::3]  # validated: inside [0, L]
        fast, slow = np.empty((d.size, spline.dim)), np.empty((d.size, spline.dim))
        for q, x in enumerate(d):
            assert 0.0 <= x <= length
            kernels.sample_one(buffer, float(x), nu, fast[q])
            reference.sample_one(buffer, float(x), nu, slow[q])
        scale = _scale(spline.coefficients) if nu == 0 else float(np.abs(slow).max(initial=1.0))
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12 * scale, err_msg=name)
        batch = np.empty((d.size, spline.dim))
        kernels.sample(buffer, np.ascontiguousarray(d), nu, True, batch)
        np.testing.assert_allclose(fast, batch, rtol=0, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("seed", SEEDS)
def test_distance_at(seed):
    spline = random_spline(seed)
    rng = np.random.default_rng(seed)
    n = spline.n_segments
    u = np.concatenate(
        [rng.uniform(0, n, 64), np.arange(n + 1.0), np.nextafter(np.arange(n + 1.0), -1)]
    )
    u = np.clip(u, 0.0, n)
    if spline.closed:
        u = np.concatenate([u, rng.uniform(-3 * n, 4 * n, 16), [-1e-300, 1e6 * n + 0.25]])
    u = np.ascontiguousarray(u)
    for name, buffer in buffers(spline):
        fast, slow = np.full(u.size, np.nan), np.full(u.size, np.nan)
        assert kernels.distance_at(buffer, u, fast) == -1
        assert reference.distance_at(buffer, u, slow) == -1
        length = float(buffer[6])
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12 * length, err_msg=name)


# -- bad-index codes -----------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_bad_distance_codes(seed):
    spline = random_spline(seed)
    rng = np.random.default_rng(seed)
    for name, buffer in buffers(spline):
        length = float(buffer[6])
        for k in (0, 3, 9):
            for bad in (np.nan, np.inf, -np.inf):
                d = rng.uniform(0.0, length, 10)
                d[k] = bad
                d[-1] = np.nan if k < 9 else d[-1]  # a later bad value must not win
                for clamp in (True, False):
                    for fast_fn, slow_fn, out_shape in (
                        (kernels.param_at, reference.param_at, (10,)),
                        (
                            lambda b, x, c, o: kernels.sample(b, x, 1, c, o),
                            lambda b, x, c, o: reference.sample(b, x, 1, c, o),
                            (10, spline.dim),
                        ),
                    ):
                        got = fast_fn(buffer, d, clamp, np.empty(out_shape))
                        assert got == slow_fn(buffer, d, clamp, np.empty(out_shape)) == k, name
                u = rng.uniform(0.0, spline.n_segments, 10)
                u[k] = bad
                assert kernels.distance_at(buffer, u, np.empty(10)) == k
                assert reference.distance_at(buffer, u, np.empty(10)) == k
        # outside an open curve without clamping: the index of the first such distance
        for k, outside in zip((0, 4, 9, 2, 7), beyond(length), strict=True):
            d = rng.uniform(0.0, length, 10)
            d[k] = outside
            for nu in (0, 2):
                fast = kernels.sample(buffer, d, nu, False, np.empty((10, spline.dim)))
                slow = reference.sample(buffer, d, nu, False, np.empty((10, spline.dim)))
                expected = -1 if spline.closed else k
                assert fast == slow == expected, (name, outside)
            fast = kernels.param_at(buffer, d, False, np.empty(10))
            assert fast == reference.param_at(buffer, d, False, np.empty(10)) == expected
            # with clamping (or on a loop) every distance is answered
            assert kernels.param_at(buffer, d, True, np.empty(10)) == -1
            assert reference.param_at(buffer, d, True, np.empty(10)) == -1


def test_clamped_ends_match_reference_on_open_curve():
    spline = catmull_rom([[0.0, 0.0], [2.0, 1.0], [3.0, -1.0], [5.0, 0.0]], alpha=0.5)
    for name, buffer in buffers(spline):
        length = float(buffer[6])
        d = np.ascontiguousarray(np.concatenate([beyond(length), [0.0, length]]))
        fast, slow = np.empty(d.size), np.empty(d.size)
        assert kernels.param_at(buffer, d, True, fast) == -1
        assert reference.param_at(buffer, d, True, slow) == -1
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12 * spline.n_segments, err_msg=name)
        np.testing.assert_allclose(fast[:2], fast[5], atol=0)  # below 0: as at 0
        np.testing.assert_allclose(fast[2:5], fast[6], atol=0)  # beyond L: as at L


def test_rough_lengths_match_the_kernels_budgets():
    spline = random_spline(3)
    c = spline.coefficients
    rough = reference.rough_lengths(c)
    _, chords = reference.chord_nodes(c, reference.ROUGH_CHORDS)
    per_segment = np.diff(chords[:: reference.ROUGH_CHORDS])
    np.testing.assert_allclose(rough, per_segment, rtol=1e-13)


def test_segments_are_built_independently():
    """A segment's intervals depend on that segment only: chunks give the same table."""
    spline = random_spline(4)
    c = spline.coefficients
    whole = kernels.build_certified(c, 1e-10)
    first = kernels.build_certified(np.ascontiguousarray(c[:3]), 1e-10)
    rest = kernels.build_certified(np.ascontiguousarray(c[3:]), 1e-10)
    np.testing.assert_array_equal(whole[2], np.concatenate([first[2], rest[2]]))
    np.testing.assert_array_equal(whole[3], np.concatenate([first[3], rest[3]]))
    np.testing.assert_array_equal(whole[0], np.concatenate([first[0], rest[0][1:] + 3]))
