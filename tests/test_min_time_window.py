"""The exact tm windows (no overshoot; with limits) against dense-sampling brute force."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from optitraj.curves.polynomial import boundary_polynomial
from optitraj.methods.min_time import fastpath as fp

# uniform plus geometric refinement at both ends: a wrong-way start (v0 = 0, s*a0 < 0) only
# shows in a region of width ~T^2 near u = 0
_G = np.geomspace(1e-12, 1e-3, 300)
U = np.unique(np.concatenate([np.linspace(0.0, 1.0, 8001), _G, 1.0 - _G]))


def leaves_and_arrives_toward_target(s0, s1, sgn):
    """Analytic end condition, independent of T (Taylor at the ends): with v0 = 0,
    y'(u) = T^2 a0 u + O(u^2), so s*a0 < 0 moves AWAY from the target first, however short
    the motion (the reversal shrinks like T^4 and drops below any sampling tolerance for
    small T); likewise y'(1 - e) = -T^2 af e + O(e^2) when vf = 0."""
    for v, a, out in ((s0[:, 1], s0[:, 2], 1.0), (s1[:, 1], s1[:, 2], -1.0)):
        lead = np.where(v != 0, v, out * a)
        if np.any((sgn != 0) & (sgn * lead < 0)):
            return False
    return True


def brute_ok(s0, s1, T, degree, sgn, vmax=None, amax=None):
    """Dense sampling of the polynomial: monotone toward the target, and within v/a limits."""
    if not leaves_and_arrives_toward_target(s0, s1, sgn):
        return False
    tr = boundary_polynomial(s0, s1, T, degree)
    t = U * T
    v = tr.sample(t, 1)
    peak = np.max(np.abs(v), axis=0)
    ok = np.all((sgn[None, :] * v) >= -1e-12 * np.maximum(peak, 1e-300)[None, :])
    if vmax is not None:
        ok &= np.all(peak <= vmax * (1 + 1e-9))
    if amax is not None:
        ok &= np.all(np.max(np.abs(tr.sample(t, 2)), axis=0) <= amax * (1 + 1e-9))
    return bool(ok)


def states(draw_vals, degree):
    x0, D, v0, vf, a0, af = draw_vals
    s = np.sign(D)
    s0 = np.array([[x0, s * abs(v0), a0]])
    s1 = np.array([[x0 + D, s * abs(vf), af]])
    return s0, s1


def inside(w, T):
    return any(a * (1 - 1e-12) <= T <= b * (1 + 1e-12) for a, b in w)


def far_from(w, T, rel=2e-3):
    return all(abs(T - e) > rel * e for a, b in w for e in (a, b) if 0 < e < np.inf)


vals = st.tuples(st.floats(-2, 2), st.floats(0.2, 5).map(lambda x: x) | st.floats(-5, -0.2),
                 st.floats(0, 3), st.floats(0, 3), st.floats(-3, 3), st.floats(-3, 3))


@settings(max_examples=20, deadline=None)
@given(vals, st.sampled_from([5, 7]))
def test_no_overshoot_window_matches_dense_brute_force(v, degree):
    s0, s1 = states(v, degree)
    sgn = np.sign(s1[:, 0] - s0[:, 0])
    none = fp.JointLimits(np.array([np.nan]), np.array([np.nan]), *(np.array([np.inf]),) * 3)
    w = fp.feasible_window(s0, s1, none, sgn, degree)
    Tc = float(fp.char_time(s0, s1, none)[0])
    for T in Tc * np.geomspace(1e-2, 1e2, 25):
        if far_from(w, T):
            assert inside(w, T) == brute_ok(s0, s1, T, degree, sgn), (T, w)
    Y, Yr = fp.state_tensor(s0, s1, degree)[None], fp.reverse_tensor(s0, s1, degree)[None]
    for a, b in w:  # each boundary is real: feasible just inside, infeasible just outside
        for e, d in ((a, -1), (b, +1)):
            if 0 < e < np.inf:
                for f, want in ((1 - d * 1e-3, True), (1 + d * 1e-3, False)):
                    # a probe whose exact margin is below the tolerance itself (1e-12 of the
                    # peak) cannot be decided by a sampled oracle: such a boundary is set by
                    # round-off-sized data (e.g. vf = 1.2e-7 with T = 1e-3)
                    m = fp.group_margin(Y, np.array([e * f]), none.reshape((1, 1)), sgn[None], Yr=Yr)[0][0]
                    if abs(m) > 1e-12:
                        assert brute_ok(s0, s1, e * f, degree, sgn) == want, (e, f, m)


@settings(max_examples=15, deadline=None)
@given(vals, st.floats(0.5, 5), st.floats(0.5, 10))
def test_feasible_window_with_limits_matches_brute_force(v, vm, am):
    s0, s1 = states(v, 5)
    vm = max(vm, 1.05 * abs(s0[0, 1]), 1.05 * abs(s1[0, 1]))
    am = max(am, 1.05 * abs(s0[0, 2]), 1.05 * abs(s1[0, 2]))
    sgn = np.sign(s1[:, 0] - s0[:, 0])
    lim = fp.JointLimits(np.array([np.nan]), np.array([np.nan]), np.array([vm]), np.array([am]),
                         np.array([np.inf]))
    w = fp.feasible_window(s0, s1, lim, sgn)
    Tc = float(fp.char_time(s0, s1, lim)[0])
    for T in Tc * np.geomspace(1e-2, 1e2, 25):
        if far_from(w, T):
            assert inside(w, T) == brute_ok(s0, s1, T, 5, sgn, vm, am), (T, w)
    # the batched search finds the window's minimum
    r = fp.min_time_batch(s0[None], s1[None], lim.reshape((1, 1)))
    if w and w[0][1] > 1.2 * w[0][0]:
        # windows wider than one scan step (ratio 1.157) cannot be missed; narrower ones may be
        # (documented blind spot of the scan; the planners then use the exact window)
        assert r.found[0] and abs(r.T[0] - w[0][0]) <= 1e-9 * w[0][0]
    if r.found[0]:
        assert inside(w, r.T[0]) and r.margin[0] >= 0


def test_window_found_when_scales_differ_by_decades():
    # regression (hypothesis): x0=0, v0=2, a0=0 -> xf=1, vf=2, af=2e-4. The largest
    # characteristic time is v/a = 1e4 s, the feasible window lies near 0.5 s: with the
    # resultant interpolated on the single circle |T| = 1e4 its roots were lost and the window
    # came back empty (vm=5) or as [0, 0.52] (vm=2.1). Brute force on a dense T grid.
    s0, s1 = np.array([[0.0, 2.0, 0.0]]), np.array([[1.0, 2.0, 2e-4]])
    sgn = np.array([1.0])
    Ts = np.linspace(0.3, 1.2, 181)
    for vm in (5.0, 2.1):
        lim = fp.JointLimits(np.array([np.nan]), np.array([np.nan]), np.array([vm]),
                             np.array([1.0]), np.array([np.inf]))
        w = fp.feasible_window(s0, s1, lim, sgn)
        assert len(w) == 1 and 0.47 < w[0][0] < 0.5 and 0.52 < w[0][1] < 0.53, w
        for T in Ts:
            if far_from(w, T):
                assert inside(w, T) == brute_ok(s0, s1, T, 5, sgn, vm, 1.0), (vm, T, w)
        r = fp.min_time_batch(s0[None], s1[None], lim.reshape((1, 1)))
        if r.found[0]:  # (vm=2.1: the window is narrower than one scan step)
            assert abs(r.T[0] - w[0][0]) <= 1e-9 * w[0][0] and r.margin[0] >= 0
    # vm = 5 is wide enough for the scan: it must find the same minimum
    assert fp.min_time_batch(s0[None], s1[None], fp.JointLimits(
        np.array([[np.nan]]), np.array([[np.nan]]), np.array([[5.0]]), np.array([[1.0]]),
        np.array([[np.inf]]))).found[0]


@pytest.mark.parametrize("v, degree", [
    ((0.0, 1.0, 1.1095558976978783e-56, 0.0, -1.0, 0.0), 5),  # v0 = 1e-56, wrong-way a0
    ((0.0, -1.0, 0.0, 0.0, 1.9587660850790358e-194, 0.0), 5),  # a0 = 2e-194 wrong way: exact
    ((0.0, -4.0, 0.0, 0.0, 1e-11, 0.0), 5),  # a0 = 1e-11 wrong way: reverses visibly at T = 6e3 s
    ((0.0, 4.0, 0.0, 1.192092896e-07, 0.0, 2.0), 7),  # tiny vf: end evaluated from end data
    ((1.873278918799183, 0.2, 1.0, 0.0, 0.0, 0.0), 7),  # tiny T: window starts at 0, not 5e-13
    ((0.0, -1.0, 0.0, 0.0, 0.125, 1.0), 5),  # wrong-way a0 with v0 = 0: infeasible for all T
])
def test_round_off_sized_boundary_data(v, degree):
    # regressions found by hypothesis with more examples (see the module docstring of
    # optitraj.methods.min_time.fastpath.margins): checked exactly like the property test
    test_no_overshoot_window_matches_dense_brute_force.hypothesis.inner_test(v, degree)


def test_bounded_window_example_has_both_ends():
    # start fast toward the target, end at rest: long motions must overshoot (hi bounded)
    s0, s1 = np.array([[0.0, 1.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    none = fp.JointLimits(np.array([np.nan]), np.array([np.nan]), *(np.array([np.inf]),) * 3)
    w = fp.feasible_window(s0, s1, none, np.array([1.0]))
    assert len(w) == 1 and w[0][0] == 0.0 and np.isfinite(w[0][1])
    # analytic: y'(u) = 30 u^2 (1-u)^2 + T (1-u)^2 (1 + 2u - 15u^2); double root of the
    # quadratic factor q(u) = (30 - 15T) u^2 + 2T u + T: its double root lies at u < 0, so the
    # window closes where q(1) = 30 - 12 T = 0 -> T = 2.5 s (a triple root of y at u = 1)
    assert abs(w[0][1] - 2.5) < 1e-12


def test_rest_to_rest_window_is_unbounded():
    s0, s1 = np.array([[0.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    none = fp.JointLimits(np.array([np.nan]), np.array([np.nan]), *(np.array([np.inf]),) * 3)
    assert fp.feasible_window(s0, s1, none, np.array([1.0])) == [(0.0, np.inf)]
