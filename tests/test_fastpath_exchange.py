"""The compiled quintic search (fastpath.jit_quintic, jit_sampled, jit._exchange) against oracles.

Oracles: the general compiled margin kernel (:func:`optitraj.methods.min_time.fastpath.jit_margin._margin`),
the vectorized numpy exact margin (:func:`optitraj.methods.min_time.fastpath.group_margin`, an independent
implementation) evaluated by brute force on dense grids of motion times, and the numpy search
(``min_time_batch(jit=False)``). Skipped when numba is not installed.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("numba")

from optitraj.curves.polynomial import _normalized_inverse  # noqa: E402
from optitraj.methods.min_time import fastpath as fp  # noqa: E402
from optitraj.methods.min_time.fastpath import jit  # noqa: E402
from optitraj.methods.min_time.fastpath.jit_margin import _margin, _prep_into, _slope  # noqa: E402
from optitraj.methods.min_time.fastpath.jit_quintic import _margin5, _slope5  # noqa: E402
from optitraj.methods.min_time.fastpath.jit_sampled import _add_row, _fixed_rows, _jump  # noqa: E402

INV = _normalized_inverse(5)


def groups(rng, P, n, zero_frac=0.3, pos=False, jerk=False, toward=False):
    """P random groups of n joints; a fraction of the boundary velocities/accelerations is 0;
    ``toward``: boundary velocities point toward the target (else random signs)."""
    s0, s1 = rng.normal(size=(P, n, 3)) * [2, 1, 1], rng.normal(size=(P, n, 3)) * [2, 1, 1]
    if toward:
        D = np.sign(s1[..., 0] - s0[..., 0])
        s0[..., 1], s1[..., 1] = D * abs(s0[..., 1]), D * abs(s1[..., 1])
    for s in (s0, s1):
        z = rng.random((P, n)) < zero_frac
        s[z, 1] = 0
        s[z & (rng.random((P, n)) < 0.6), 2] = 0
    vm = np.maximum(abs(s0[..., 1]), abs(s1[..., 1])) * 1.05 + rng.uniform(0.2, 3, (P, n))
    am = np.maximum(abs(s0[..., 2]), abs(s1[..., 2])) * 1.05 + rng.uniform(0.2, 4, (P, n))
    jm = rng.uniform(3, 40, (P, n)) if jerk else np.full((P, n), np.inf)
    lo = np.minimum(s0[..., 0], s1[..., 0]) - rng.uniform(0, 0.5, (P, n)) if pos else np.full((P, n), np.nan)
    hi = np.maximum(s0[..., 0], s1[..., 0]) + rng.uniform(0, 0.5, (P, n)) if pos else np.full((P, n), np.nan)
    return s0, s1, fp.JointLimits(lo, hi, vm, am, jm)


def exact(s0, s1, lim, sgn, T):
    """Numpy exact margin of groups (P, n, r) at times T (P,)."""
    return fp.group_margin(fp.state_tensor(s0, s1), T, lim, sgn, Yr=fp.reverse_tensor(s0, s1))[0]


def prepared(s0, s1, lim, sgn):
    """The compiled workspace of one group (arrays of shape (1, n, ...)), prepared."""
    W = jit._work(s0.shape[1], 6, 3)
    Y, Yr, k0, k1, PK, S, SB, Q = W
    bad, base, L = _prep_into(s0, s1, 0, INV, 2, sgn, lim.lo, lim.hi, lim.vmax, lim.amax, lim.jmax,
                              Y, Yr, k0, k1, PK)
    return W, bad, base


def test_quintic_kernel_equals_the_general_kernel():
    rng = np.random.default_rng(3)
    n_cmp = ties = 0
    for trial in range(300):
        n = 1 + trial % 3
        s0, s1, lim = groups(rng, 1, n, pos=trial % 2 == 0, jerk=trial % 3 == 0)
        sgn = np.sign(s1[..., 0] - s0[..., 0]) * (rng.random((1, n)) < 0.8)
        (Y, Yr, k0, k1, PK, S, SB, Q), bad, base = prepared(s0, s1, lim, sgn)
        S2 = np.empty_like(S)
        for T in np.geomspace(1e-2, 1e2, 25):
            g = _margin(Y, Yr, PK, S, T)
            q = _margin5(Y, Yr, PK, S2, T, -np.inf)
            assert abs(q[0] - g[0]) <= 1e-12 * max(1.0, abs(g[0])), (trial, T, q[0], g[0])
            if (q[1], q[2]) != (g[1], g[2]):  # a tie between joints / constraints (round-off)
                ties += 1
                continue
            if g[3][0] >= 0:  # a binding rate constraint: same instant, same slope
                assert abs(q[3][2] - g[3][2]) <= 1e-9
                sg, sq = _slope(Y, T, g[3]), _slope5(Y, T, q[3])
                assert abs(sq - sg) <= 1e-8 * max(1.0, abs(sg)), (trial, T, sq, sg)
            n_cmp += 1
    assert n_cmp + ties == 300 * 25 and ties <= 0.02 * n_cmp


def test_early_exit_margin_is_an_upper_bound_below_the_stop():
    rng = np.random.default_rng(5)
    for _ in range(100):
        s0, s1, lim = groups(rng, 1, 2)
        sgn = np.sign(s1[..., 0] - s0[..., 0])
        (Y, Yr, k0, k1, PK, S, SB, Q), bad, base = prepared(s0, s1, lim, sgn)
        for T in np.geomspace(base, 20 * base, 12):
            full = _margin5(Y, Yr, PK, S, T, -np.inf)[0]
            early = _margin5(Y, Yr, PK, S, T, -0.25)[0]
            assert early >= full - 1e-15
            assert (early < -0.25) == (full < -0.25) or early == full


def sampled_bound(s0, s1, lim, sgn, extra_u=()):
    (Y, Yr, k0, k1, PK, S, SB, Q), bad, base = prepared(s0, s1, lim, sgn)
    nrow, nq = _fixed_rows(Y, PK, SB, Q)
    for j, u in extra_u:
        nrow, nq = _add_row(Y, PK, SB, Q, nrow, nq, j, u)
    Ts, never, _, _ = _jump(Q, nq, base, -1, 0)
    return base, Ts, never


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 3), zeros=st.floats(0.0, 1.0),
       pos=st.booleans(), jerk=st.booleans(), no_ov=st.booleans(),
       extra=st.lists(st.tuples(st.integers(0, 2), st.floats(0.0, 1.0)), max_size=6))
def test_sampled_bound_never_skips_a_feasible_time(seed, n, zeros, pos, jerk, no_ov, extra):
    # the bound's claim: nothing in [base, Ts) is feasible (brute force: 600 exact checks),
    # and when it says "never", nothing above base is feasible either (up to 1e4 base)
    rng = np.random.default_rng(seed)
    s0, s1, lim = groups(rng, 1, n, zero_frac=zeros, toward=seed % 2 == 0, pos=pos, jerk=jerk)
    sgn = np.sign(s1[..., 0] - s0[..., 0]) * no_ov
    base, Ts, never = sampled_bound(s0, s1, lim, sgn, [(j % n, u) for j, u in extra])
    assert Ts >= base
    hi = base * 1e4 if never else Ts
    grid = np.geomspace(base, hi, 600)[:-1] if hi > base else np.array([base])
    m = exact(np.repeat(s0, grid.size, 0), np.repeat(s1, grid.size, 0), fp.repeat_limits(lim, grid.size),
              np.repeat(sgn, grid.size, 0), grid)
    assert np.all(m < 1e-9), (base, Ts, never, grid[np.argmax(m)], m.max())


@pytest.mark.parametrize("pos, jerk, no_ov", [(False, False, True), (True, True, True), (True, False, False)])
def test_minimum_is_global_by_dense_brute_force_and_never_above_the_numpy_search(pos, jerk, no_ov):
    # windows (nonzero boundary v, a) and rest ends mixed; 2 synchronized joints; position and
    # jerk limits (sampled too), overshoot allowed (position limits then bind inside)
    rng = np.random.default_rng(8 + 2 * pos + jerk)
    s0, s1, lim = groups(rng, 160, 2, zero_frac=0.3, toward=True, pos=pos, jerk=jerk)
    sgn = np.sign(s1[..., 0] - s0[..., 0]) * no_ov
    J = fp.min_time_batch(s0, s1, lim, no_overshoot=no_ov, jit=True, parallel=False)
    N = fp.min_time_batch(s0, s1, lim, no_overshoot=no_ov, jit=False)
    both = J.found & N.found
    assert both.sum() >= 40, both.sum()
    assert np.all(J.T[both] <= N.T[both] * (1 + 1e-9))  # the exchange never does worse
    ok = np.nonzero(J.found)[0]
    assert np.all(exact(s0[ok], s1[ok], fp.take_limits(lim, ok), sgn[ok], J.T[ok]) >= 0)
    # nothing feasible below the answer: 800 exact checks per problem on [L, T (1 - 1e-9)]
    G = 800
    for i in ok:
        grid = np.geomspace(max(J.lower[i], 1e-9), J.T[i] * (1 - 1e-9), G)
        m = exact(np.repeat(s0[i:i + 1], G, 0), np.repeat(s1[i:i + 1], G, 0), fp.repeat_limits(fp.take_limits(lim, slice(i, i + 1)), G),
                  np.repeat(sgn[i:i + 1], G, 0), grid)
        assert np.all(m < 0), (i, J.T[i], grid[np.argmax(m)], m.max())
    # and where it finds nothing, the brute force finds nothing either
    for i in np.nonzero(~J.found)[0][:20]:
        grid = np.geomspace(max(J.lower[i], 1e-9), max(J.lower[i], 1e-9) * 1e4, G)
        m = exact(np.repeat(s0[i:i + 1], G, 0), np.repeat(s1[i:i + 1], G, 0), fp.repeat_limits(fp.take_limits(lim, slice(i, i + 1)), G),
                  np.repeat(sgn[i:i + 1], G, 0), grid)
        assert np.all(m < 0), (i, grid[np.argmax(m)], m.max())


def test_parallel_batch_equals_the_serial_batch():
    rng = np.random.default_rng(13)
    s0, s1, lim = groups(rng, 700, 1, pos=True)
    a = fp.min_time_batch(s0, s1, lim, jit=True, parallel=False)
    b = fp.min_time_batch(s0, s1, lim, jit=True, parallel=True)
    assert np.array_equal(a.T, b.T, equal_nan=True)
    assert np.array_equal(a.worst, b.worst) and np.array_equal(a.joint, b.joint)


def test_start_faster_than_the_limit_is_proven_infeasible():
    # |v0| > v_max: the sampled constraint at u = 0 fails for every T
    s0, s1 = np.array([[[0.0, 2.0, 0.0]]]), np.array([[[1.0, 0.0, 0.0]]])
    lim = fp.JointLimits(np.full((1, 1), np.nan), np.full((1, 1), np.nan), np.ones((1, 1)), np.full((1, 1), 5.0),
                         np.full((1, 1), np.inf))
    base, Ts, never = sampled_bound(s0, s1, lim, np.ones((1, 1)))
    assert never
    J = fp.min_time_batch(s0, s1, lim, jit=True)
    N = fp.min_time_batch(s0, s1, lim, jit=False)
    assert not J.found[0] and not N.found[0]
    # overshoot allowed: the fixed rows carry no end constraint of v (it does not depend on
    # T); the exact check binds at u = 0, that instant is added and fails for every T
    J = fp.min_time_batch(s0, s1, lim, no_overshoot=False, jit=True)
    N = fp.min_time_batch(s0, s1, lim, no_overshoot=False, jit=False)
    assert not J.found[0] and not N.found[0]


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 3), pos=st.booleans(), jerk=st.booleans(),
       no_ov=st.booleans())
def test_a_deferred_exchange_goes_on_exactly_as_one_that_was_not(seed, n, pos, jerk, no_ov):
    # _exchange(defer=True) stops at its first exact check (fastpath.jit_batch checks that
    # time with the certificate); _exchange_loop(resume=True) from there must give what the
    # undeferred exchange gives, bit for bit
    rng = np.random.default_rng(seed)
    s0, s1, lim = groups(rng, 1, n, toward=seed % 2 == 0, pos=pos, jerk=jerk)
    sgn = np.sign(s1[..., 0] - s0[..., 0]) * no_ov
    (Y, Yr, k0, k1, PK, S, SB, Q), bad, base = prepared(s0, s1, lim, sgn)
    ref = jit._exchange(Y, Yr, PK, S, SB, Q, base, 1e-13)
    (Y, Yr, k0, k1, PK, S, SB, Q), bad, base = prepared(s0, s1, lim, sgn)
    got = jit._exchange(Y, Yr, PK, S, SB, Q, base, 1e-13, True)
    if got[0] == 3:
        assert got[1] == got[3] * (1 + 0.5e-13)  # the time the exact check would take
        it, nrow, nq, _ = got[4]
        got = jit._exchange_loop(Y, Yr, PK, S, SB, Q, 1e-13, got[3], -1, 0, nrow, nq, it, True, False)
    assert got[0] == ref[0] and got[3] == ref[3] and got[4][1:3] == ref[4][1:3]
    assert np.array_equal([got[1], got[2][0]], [ref[1], ref[2][0]], equal_nan=True)


def test_exchange_agrees_with_the_compiled_scan_on_quintics():
    # _solve(sampled=False) runs the scan + secant search (the one other degrees use) on the
    # same quintic: two algorithms, one answer wherever both find one
    rng = np.random.default_rng(17)
    s0, s1, lim = groups(rng, 300, 1, zero_frac=0.3, toward=True, pos=True, jerk=True)
    sgn = np.sign(s1[..., 0] - s0[..., 0])
    W = jit._work(1, 6, 3)
    both = same = 0
    for p in range(300):
        args = (s0, s1, p, INV, 2, sgn, lim.lo, lim.hi, lim.vmax, lim.amax, lim.jmax, -1.0, 1e4, 64, 1e-13, W)
        a = jit._solve(*args)
        b = jit._solve(*args, False)
        assert np.isfinite(a[1]) or not np.isfinite(b[1]), (p, a, b)  # the scan never finds more
        if np.isfinite(a[1]) and np.isfinite(b[1]):
            both += 1
            assert a[1] <= b[1] * (1 + 1e-9), (p, a, b)  # ... nor a shorter time
            same += a[1] == pytest.approx(b[1], rel=1e-9)
    assert both >= 100 and same >= 0.95 * both, (both, same)
