"""The compiled kernels of the no-jerk path planner against their references (issue 28):

- the path's evaluation (``GeometricPath.__call__``) against scipy's ``PPoly``: bit for bit;
- the exact composition ``p(s(t))`` against the array expansion it replaced: bit for bit;
- the grid law's exact peaks against the array version, and both against dense sampling;
- the path's range per joint (position limits) against scipy's ``PPoly`` roots;
- the station grid against ``np.unique`` of ``np.linspace`` per piece: bit for bit.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import optitraj.curves.composition as comp
import optitraj.methods.path_timing.topp as topp
from optitraj.extrema import extrema
from optitraj.extrema_kernel import COMPILED
from optitraj.methods.path_timing.geometry import _ppoly_range, path_range, spline_path

pytestmark = pytest.mark.skipif(not COMPILED, reason="the compiled kernels are off (OPTITRAJ_NO_JIT)")


def _random_path(rng, m, n, scale):
    ss = np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 1.0, m - 1))])
    return spline_path(ss / ss[-1], rng.normal(size=(m, n)) * scale)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 15), n=st.integers(1, 7),
       scale=st.sampled_from([1e-6, 1.0, 1e5]))
def test_path_evaluation_is_scipys_bit_for_bit(seed, m, n, scale):
    rng = np.random.default_rng(seed)
    p = _random_path(rng, m, n, scale)
    s = np.concatenate([rng.uniform(-0.2, 1.2, 40), p.knots, [np.nan, 0.0, 1.0]])
    for k in range(4):
        assert np.array_equal(p(s, k), p._d[k](s), equal_nan=True)
        assert np.array_equal(p(0.3, k), p._d[k](0.3))
        assert p(s[:12].reshape(4, 3), k).shape == (4, 3, n)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), K=st.integers(1, 8), P=st.integers(1, 60),
       n=st.integers(1, 7), dp=st.integers(0, 5), d=st.integers(0, 3))
def test_composition_is_the_array_expansion_bit_for_bit(seed, K, P, n, dp, d):
    rng = np.random.default_rng(seed)
    pc = rng.normal(size=(K, n, dp + 1))
    knots = np.sort(rng.uniform(size=K + 1))
    seg = rng.integers(0, K, size=P)
    law = rng.normal(size=(P, d + 1))
    br = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 1.0, P))])
    fast = comp.compose(pc, knots, seg, law, br)
    try:
        comp.COMPILED = False
        ref = comp.compose(pc, knots, seg, law, br)
    finally:
        comp.COMPILED = True
    assert np.array_equal(fast.coeffs, ref.coeffs)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 10), per=st.integers(2, 40),
       rest=st.booleans())
def test_grid_law_peaks_compiled_equal_the_array_version_and_the_exact_extrema(seed, m, per, rest):
    rng = np.random.default_rng(seed)
    p = _random_path(rng, m, 3, 1.0)
    g = topp.path_grid(p, per)
    sd = np.abs(rng.normal(size=g.size)) + 0.05
    if rest:
        sd[0] = sd[-1] = 0.0
    pv, pa = topp.grid_law_peaks(p, g, sd)
    try:
        topp.COMPILED = False
        rv, ra = topp.grid_law_peaks(p, g, sd)
    finally:
        topp.COMPILED = True
    assert np.allclose(pv, rv, rtol=1e-14, atol=0) and np.allclose(pa, ra, rtol=1e-14, atol=0)
    # the exact certificate's extrema of the composed motion (the independent oracle)
    breaks, law = topp.const_accel_law(g, sd)
    ex = extrema(topp.compose_on_path(p, breaks, law)).peak
    assert np.allclose(pv, ex["velocity"], rtol=1e-9, atol=0)
    assert np.allclose(pa, ex["acceleration"], rtol=1e-9, atol=0)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 15), n=st.integers(1, 7),
       scale=st.sampled_from([1e-3, 1.0, 1e4]))
def test_path_range_equals_scipy_roots(seed, m, n, scale):
    rng = np.random.default_rng(seed)
    p = _random_path(rng, m, n, scale)
    lo, hi = path_range(p)
    rlo, rhi = _ppoly_range(p.cspl)
    tol = 1e-12 * scale
    assert np.allclose(lo, rlo, rtol=1e-12, atol=tol) and np.allclose(hi, rhi, rtol=1e-12, atol=tol)


def test_station_grid_is_linspace_per_piece_bit_for_bit():
    rng = np.random.default_rng(4)
    for _ in range(50):
        p = _random_path(rng, int(rng.integers(2, 30)), 2, 1.0)
        k = p.knots
        for per in (1, 2, 7, 40):
            ref = np.unique(np.concatenate([np.linspace(a, b, per + 1) for a, b in zip(k[:-1], k[1:])]))
            assert np.array_equal(topp.path_grid(p, per), ref)
