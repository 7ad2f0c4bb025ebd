"""The compiled feasible window (fastpath.jit_window) against the numpy reference and an oracle."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from optitraj.methods.min_time import fastpath as fp
from optitraj.methods.min_time.fastpath import jit, jit_window, window

pytestmark = pytest.mark.skipif(not jit.AVAILABLE, reason="numba not available")

NAN, INF = np.nan, np.inf


def make_case(seed, n, degree, scale_exp, rest, tight, kind, sgn_kind):
    """Random boundary states of n joints at length scale 10^scale_exp, limits ``tight``
    (0.5: about the characteristic rates, up to 30x looser), no-overshoot signs."""
    rng = np.random.default_rng(seed)
    sc, tsc = 10.0 ** scale_exp, 10.0 ** rng.uniform(-1, 1)
    x0 = rng.uniform(-1, 1, n) * sc
    D = rng.choice([-1, 1], n) * rng.uniform(0.05, 2, n) * sc
    v0, a0 = (np.zeros(n), np.zeros(n)) if rest else (rng.normal(size=n) * sc / tsc, rng.normal(size=n) * sc / tsc ** 2)
    vf = np.zeros(n) if rng.random() < 0.5 else rng.normal(size=n) * sc / tsc
    af = np.zeros(n) if rng.random() < 0.5 else rng.normal(size=n) * sc / tsc ** 2
    if rng.random() < 0.6:  # moving toward the target (else some joints must overshoot)
        v0, vf = np.sign(D) * np.abs(v0), np.sign(D) * np.abs(vf)
    s0, s1 = np.c_[x0, v0, a0], np.c_[x0 + D, vf, af]
    f = 10.0 ** (1.5 * tight)
    vm = f * 1.05 * np.maximum(np.abs(D) / tsc, np.maximum(np.abs(v0), np.abs(vf)))
    am = f * 1.05 * np.maximum(np.abs(D) / tsc ** 2, np.maximum(np.abs(a0), np.abs(af)))
    jm = f * 10 * np.abs(D) / tsc ** 3
    nan, inf = np.full(n, NAN), np.full(n, INF)
    if kind == 0:
        lim = fp.JointLimits(nan, nan, inf, inf, inf)
    elif kind == 1:
        lim = fp.JointLimits(nan, nan, vm, am, inf)
    elif kind == 2:
        lim = fp.JointLimits(nan, nan, vm, am, jm)
    else:
        lo = np.minimum(s0[:, 0], s1[:, 0]) - rng.uniform(0, 0.3, n) * np.abs(D)
        hi = np.maximum(s0[:, 0], s1[:, 0]) + rng.uniform(0, 0.3, n) * np.abs(D)
        lim = fp.JointLimits(lo, hi, vm, am, jm if rng.random() < 0.5 else inf)
    sgn = np.sign(D) if sgn_kind == 1 else (np.zeros(n) if sgn_kind == 0 else np.sign(D) * (rng.random(n) < 0.5))
    return s0, s1, lim, sgn, degree


def assert_same(w, ref, rel=1e-12):
    assert len(w) == len(ref), (w, ref)
    for (a, b), (c, d) in zip(w, ref):
        for x, y in ((a, c), (b, d)):
            assert x == y or abs(x - y) <= rel * max(abs(x), abs(y)), (w, ref)


cases = st.tuples(st.integers(0, 2 ** 32 - 1), st.integers(1, 7), st.sampled_from([5, 7]), st.floats(-3, 3),
                  st.booleans(), st.floats(0, 1), st.integers(0, 3), st.integers(0, 2))


@settings(max_examples=60, deadline=None)
@given(cases)
def test_compiled_window_equals_the_numpy_reference(c):
    s0, s1, lim, sgn, degree = make_case(*c)
    w = window.feasible_window_compiled(s0, s1, lim, sgn, degree)
    assert w is not None  # the compiled path decided (no silent numpy fallback)
    assert_same(w, window.feasible_window_numpy(s0, s1, lim, sgn, degree))
    assert fp.feasible_window(s0, s1, lim, sgn, degree) == w  # the public entry uses it


def test_compiled_window_on_many_random_cases_has_nontrivial_windows():
    # not vacuous: many bounded windows (finite edges on both sides), each equal to the reference
    rng, bounded = np.random.default_rng(7), 0
    for i in range(60):
        c = make_case(int(rng.integers(2 ** 32)), int(rng.integers(1, 8)), 5 if i % 3 else 7,
                      rng.uniform(-3, 3), bool(rng.random() < 0.3), rng.uniform(0, 1), i % 4, int(rng.integers(3)))
        w = fp.feasible_window(*c)
        assert_same(w, window.feasible_window_numpy(*c))
        bounded += any(0 < a and np.isfinite(b) for a, b in w)
    assert bounded >= 15


def dense_oracle(s0, s1, lim, sgn, degree, w, K=600, rel=1e-6):
    """Dense log sampling of T with the exact numpy margin: inside the intervals exactly where
    feasible, away from the edges. Returns the number of decided samples."""
    edges = [e for ab in w for e in ab if 0 < e < np.inf]
    Tc = float(np.max(fp.char_time(s0, s1, lim)))
    lo, hi = min(edges + [Tc]) / 100, max(edges + [Tc]) * 100
    T = np.geomspace(lo, hi, K)
    T = T[[all(abs(t - e) > rel * e for e in edges) for t in T]]
    Y, Yr = fp.state_tensor(s0, s1, degree)[None], fp.reverse_tensor(s0, s1, degree)[None]
    P = T.size
    rep = lambda A: np.repeat(A, P, 0)  # noqa: E731
    lim1 = fp.JointLimits(*(getattr(lim, k)[None] for k in ("lo", "hi", "vmax", "amax", "jmax")))
    with np.errstate(all="ignore"):
        m = fp.group_margin(rep(Y), T, fp.repeat_limits(lim1, P), rep(np.asarray(sgn, float)[None]), Yr=rep(Yr))[0]
    inside = np.array([any(a * (1 - 1e-12) <= t <= b * (1 + 1e-12) for a, b in w) for t in T])
    bad = np.nonzero(inside != (m >= 0))[0]
    assert bad.size == 0, (w, T[bad][:5], m[bad][:5])
    return P


@settings(max_examples=25, deadline=None)
@given(cases)
def test_window_agrees_with_dense_sampling_of_the_exact_margin(c):
    s0, s1, lim, sgn, degree = make_case(*c)
    assert dense_oracle(s0, s1, lim, sgn, degree, fp.feasible_window(s0, s1, lim, sgn, degree)) > 300


def test_the_oracle_rejects_a_wrong_window():
    # the oracle can fail: a window cut short (or a window invented) is caught
    s0, s1 = np.array([[0.0, 1.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    none = fp.JointLimits(np.array([NAN]), np.array([NAN]), *(np.array([INF]),) * 3)
    w = fp.feasible_window(s0, s1, none, np.array([1.0]))
    assert len(w) == 1 and w[0][1] == pytest.approx(2.5, rel=1e-12)
    dense_oracle(s0, s1, none, np.array([1.0]), 5, w)
    for wrong in ([(0.0, 2.0)], [(0.0, 2.5), (3.0, 4.0)], []):
        with pytest.raises(AssertionError):
            dense_oracle(s0, s1, none, np.array([1.0]), 5, wrong)


# the existing cases of tests/test_min_time_window.py
ROUND_OFF = [((0.0, 1.0, 1.1095558976978783e-56, 0.0, -1.0, 0.0), 5),
             ((0.0, -1.0, 0.0, 0.0, 1.9587660850790358e-194, 0.0), 5),
             ((0.0, -4.0, 0.0, 0.0, 1e-11, 0.0), 5),
             ((0.0, 4.0, 0.0, 1.192092896e-07, 0.0, 2.0), 7),
             ((1.873278918799183, 0.2, 1.0, 0.0, 0.0, 0.0), 7),
             ((0.0, -1.0, 0.0, 0.0, 0.125, 1.0), 5)]


@pytest.mark.parametrize("v, degree", ROUND_OFF)
def test_round_off_cases_of_the_window_tests(v, degree):
    x0, D, v0, vf, a0, af = v
    s = np.sign(D)
    s0, s1 = np.array([[x0, s * abs(v0), a0]]), np.array([[x0 + D, s * abs(vf), af]])
    none = fp.JointLimits(np.array([NAN]), np.array([NAN]), *(np.array([INF]),) * 3)
    sgn = np.array([s])
    w = window.feasible_window_compiled(s0, s1, none, sgn, degree)
    assert w is not None
    assert_same(w, window.feasible_window_numpy(s0, s1, none, sgn, degree))


@pytest.mark.parametrize("s0, s1, vm, am", [
    ([[0.0, 2.0, 0.0]], [[1.0, 2.0, 2e-4]], 5.0, 1.0),  # scales four decades apart
    ([[0.0, 2.0, 0.0]], [[1.0, 2.0, 2e-4]], 2.1, 1.0),  # ... and a window narrower than a scan step
    ([[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]], INF, INF),  # bounded no-overshoot window (hi = 2.5 s)
    ([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], INF, INF),  # rest to rest: unbounded
])
def test_regression_cases_of_the_window_tests(s0, s1, vm, am):
    s0, s1 = np.array(s0), np.array(s1)
    lim = fp.JointLimits(np.array([NAN]), np.array([NAN]), np.array([vm]), np.array([am]), np.array([INF]))
    w = window.feasible_window_compiled(s0, s1, lim, np.array([1.0]), 5)
    assert_same(w, window.feasible_window_numpy(s0, s1, lim, np.array([1.0]), 5))
    if vm == 5.0:
        assert len(w) == 1 and 0.47 < w[0][0] < 0.5 and 0.52 < w[0][1] < 0.53


# ----------------------------------------------------------------------- the root finder alone
def pos_roots(a):
    lq, D, P, Qr = window._kernel_work(1, 5)[1][7:11]
    out = np.zeros(400)
    k = jit_window._pos_roots(np.asarray(a, float), len(a) - 1, lq, D, P, Qr, out, 0)
    assert k >= 0
    return np.sort(out[:k])


@pytest.mark.parametrize("roots", [
    [1e-6, 1.0, 1e6], [1e-30, 1e-29, 2.0, 1e40], [0.5, 0.5 * (1 + 1e-9), 3.0, 7.0, 11.0],
    list(np.geomspace(1e-3, 1e3, 12)), [2.0, 2.0, 5.0]])
def test_positive_roots_are_never_lost(roots):
    # roots many decades apart, close pairs and a double root; negative and complex ones mixed in
    p = np.poly1d(np.r_[roots, [-1.0, -1e3]], r=True) * np.poly1d([1.0, -2.0, 2.0])  # (x^2 - 2x + 2): 1 +- i
    r = pos_roots(p.coeffs[::-1])
    for x in roots:
        assert np.min(np.abs(r - x)) <= 1e-6 * x, (x, r)
    assert np.all(r > 0) and r.size <= len(roots) + 2


def test_near_double_roots_are_kept():
    # a complex pair 3 +- 1e-4 i (no real root near 3): liberal, its real part is a candidate,
    # as the reference keeps roots with |imag| <= 1e-3 |root|
    p = np.poly1d([1.0, -6.0, 9.0 + 1e-8]) * np.poly1d([1.0, 5.0])
    assert np.min(np.abs(pos_roots(p.coeffs[::-1]) - 3.0)) < 1e-6
    q = np.poly1d([1.0, -6.0, 9.0 + 1.0]) * np.poly1d([1.0, 5.0])  # 3 +- i: far from real
    assert pos_roots(q.coeffs[::-1]).size == 0
