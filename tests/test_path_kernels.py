"""The compiled kernels of the no-jerk path planner against their references (issue 28):

- the path's evaluation (``GeometricPath.__call__``) against scipy's ``PPoly``: bit for bit;
- the exact composition ``p(s(t))`` against the array expansion it replaced: bit for bit;
- the grid law's exact peaks against the array version, and both against dense sampling;
- the path's range per joint (position limits) against scipy's ``PPoly`` roots and the array
  version;
- the station grid against ``np.unique`` of ``np.linspace`` per piece: bit for bit;
- issue 28: the station derivatives and the collocated rows, the composition of a law (and of
  its slowed-down copy), the grid law and the on-path check against their array versions, bit
  for bit.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import optitraj.curves.composition as comp
import optitraj.methods.path_timing.collocation as colloc
import optitraj.methods.path_timing.planner as planner
import optitraj.methods.path_timing.topp as topp
from optitraj.extrema import extrema
from optitraj.extrema_kernel import COMPILED
from optitraj.methods.path_timing.geometry import (
    GeometricPath,
    _cubic_piece_range,
    _ppoly_range,
    path_range,
    spline_path,
)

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


def test_path_range_kernel_is_the_array_version_bit_for_bit():
    rng = np.random.default_rng(8)
    for _ in range(40):
        p = _random_path(rng, int(rng.integers(2, 12)), int(rng.integers(1, 7)), 10.0 ** rng.integers(-3, 4))
        ref = _cubic_piece_range(p.ascending(), np.diff(p.knots)[:, None])
        got = path_range(p)
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 12), n=st.integers(1, 7),
       per=st.integers(1, 30), thetas=st.sampled_from([(0.0,), (0.0, 1.0), (0.0, 0.5, 1.0),
                                                      (0.0, 0.3, 0.7, 1.0)]))
def test_station_derivatives_and_rows_are_the_arrays_bit_for_bit(seed, m, n, per, thetas):
    rng = np.random.default_rng(seed)
    p = _random_path(rng, m, n, 10.0 ** rng.integers(-2, 3))
    g = topp.path_grid(p, per)
    vmax, amax = rng.uniform(0.1, 3.0, n), rng.uniform(0.1, 30.0, n)
    ps, pss, p3 = colloc.station_derivatives(p, g, thetas)
    ds = np.diff(g)
    s = np.minimum(g[:-1, None] + (2 * (ds[:, None] * np.array(thetas)[None, :])) / 2, g[-1])
    assert np.array_equal(ps, p._d[1](s.ravel()).reshape(ps.shape))  # scipy's own evaluation
    assert np.array_equal(pss, p._d[2](s.ravel()).reshape(ps.shape))
    assert np.array_equal(p3, p._d[3](g[:-1]))
    got = colloc.collocated_rows(p, g, vmax, amax, thetas, stations=(ps, pss, p3))
    ref = colloc.collocated_rows_numpy(p, g, vmax, amax, thetas)
    assert all(np.array_equal(x, y) for x, y in zip(got, ref))


def _law(rng, P, d, knots):
    """A law of P pieces of degree d, each starting inside the path (at its knots too)."""
    law = rng.normal(size=(P, d + 1))
    law[:, 0] = np.sort(np.concatenate([knots[:-1], rng.uniform(0, 1, P)]))[:P]
    return law, np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 1.0, P))])


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 10), n=st.integers(1, 7),
       P=st.integers(1, 40), dp=st.integers(1, 5), d=st.integers(1, 3),
       lam=st.sampled_from([None, 1.0, 1.0002, 3.7]))
def test_composed_law_is_compose_bit_for_bit(seed, m, n, P, dp, d, lam):
    """The written-out cubic-path / quadratic-law kernel and the general one, with and without
    the slow-down, against the shared composition (itself checked against the array expansion
    above) and its coefficients over lam^k."""
    rng = np.random.default_rng(seed)
    knots = np.concatenate([[0.0], np.sort(rng.uniform(0.05, 0.95, m - 1)), [1.0]])
    from scipy.interpolate import PPoly
    path = GeometricPath(PPoly(rng.normal(size=(dp + 1, m, n)), knots))
    law, br = _law(rng, P, d, knots)
    seg = np.clip(np.searchsorted(knots, law[:, 0], side="right") - 1, 0, m - 1)
    ref = comp.compose(path.ascending(), knots, seg, law, br)
    got = topp.compose_on_path(path, br, law, lam=lam)
    scale = 1.0 if lam is None else lam ** np.arange(ref.coeffs.shape[2])
    assert np.array_equal(got.coeffs, ref.coeffs / scale)
    assert np.array_equal(got.breaks, ref.breaks * (1.0 if lam is None else lam))


def test_lazy_and_eager_slow_down_are_the_same_motion_bit_for_bit():
    """:func:`topp._stretched` composing the slowed-down law itself (no trajectory yet) gives
    the coefficients of the composed law's own slow-down."""
    rng = np.random.default_rng(2)
    p = _random_path(rng, 6, 7, 1.0)
    g = topp.path_grid(p, 12)
    sd = np.abs(rng.normal(size=g.size)) + 0.1
    breaks, law = topp.const_accel_law(g, sd)
    eager = topp.compose_on_path(p, breaks, law)
    a = topp._stretched(None, p, eager, breaks, law, 1.0003, {"sd": sd}, ())
    b = topp._stretched(None, p, None, breaks, law, 1.0003, {"sd": sd}, ())
    assert np.array_equal(a.coeffs, b.coeffs) and np.array_equal(a.breaks, b.breaks)


def _array_version(module, fn, *args):
    try:
        module.COMPILED = False
        return fn(*args)
    finally:
        module.COMPILED = True


def test_grid_law_kernels_are_the_array_versions_bit_for_bit():
    """The compiled grid law, the grid peaks read from the station derivatives and the on-path
    check of a quadratic law (monotone or not) against their array versions."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        p = _random_path(rng, int(rng.integers(2, 10)), 7, 1.0)
        g = topp.path_grid(p, int(rng.integers(2, 30)))
        sd = np.abs(rng.normal(size=g.size)) + 0.05
        got, ref = topp.const_accel_law(g, sd), _array_version(topp, topp.const_accel_law, g, sd)
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])
        st3 = colloc.station_derivatives(p, g, topp.THETAS)
        for x, y in zip(topp.grid_law_peaks(p, g, sd, st3), topp.grid_law_peaks(p, g, sd)):
            assert np.array_equal(x, y)
        breaks, law = got
        for lw in (law, law * np.array([1.0, -1.0, 1.0])):  # a negative speed: the exact path
            dev = planner.law_stays_on_path(p, breaks, lw)
            assert dev == _array_version(planner, planner.law_stays_on_path, p, breaks, lw)
