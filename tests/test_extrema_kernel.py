"""The compiled exact extrema (one cascade per piece and joint, all orders at once) against
three oracles: today's per-piece companion-eigenvalue implementation, scipy ``PPoly`` roots of
the next derivative, and dense sampling; on hypothesis-drawn piecewise polynomials of degree
1-9 with the hard inputs (double roots, roots at piece ends, flat and constant pieces,
durations from 1e-9 to 1e6 s, huge coefficient ranges).

Tolerances: a polynomial's value is computed to about ``eps * sum_i |c_i|`` (its terms), so
every comparison is within ``TOL`` times that bound for the derivative compared.
"""

from math import factorial

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.polynomial import polynomial as npoly

from optitraj.extrema_kernel import COMPILED, piece_extrema, unit_extrema
from optitraj.extrema_reference import _poly_extrema_reference
from optitraj.metrics import acceleration_energy, jerk_integral, overshoot
from optitraj.trajectory import Trajectory
from optitraj.verify import Limits, extrema, verify

TOL = 1e-12


def _bound(cu: np.ndarray, order: int) -> np.ndarray:
    """Sum of |terms| of the order-th u-derivative of each row of cu (P, K): its value scale."""
    K = cu.shape[-1]
    w = np.array([factorial(i) / factorial(i - order) if i >= order else 0.0 for i in range(K)])
    return np.abs(cu) @ w


@st.composite
def unit_polys(draw):
    """A polynomial on u in [0, 1] (ascending coefficients, K = degree + 1) of one hard kind."""
    deg = draw(st.integers(1, 9))
    kind = draw(st.sampled_from(["random", "ranges", "double", "end_root", "flat", "constant"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "random":
        c = rng.normal(size=deg + 1)
    elif kind == "ranges":  # huge coefficient ranges
        c = rng.normal(size=deg + 1) * 10.0 ** rng.uniform(-8, 8, deg + 1)
    elif kind in ("double", "end_root"):
        # the derivative gets a double root inside (or a root exactly at an end)
        r = rng.uniform(0.05, 0.95) if kind == "double" else float(rng.integers(0, 2))
        base = npoly.polyfromroots([r, r] if kind == "double" else [r])
        rest = rng.normal(size=max(deg - base.size + 1, 1))
        d = npoly.polymul(base, rest)[:deg]
        c = np.concatenate([[rng.normal()], npoly.polyint(d)[1:]])[: deg + 1]
    elif kind == "flat":  # a piece that barely moves on top of a large offset
        c = np.concatenate([[rng.normal() * 1e3], rng.normal(size=deg) * 1e-9])
    else:
        c = np.zeros(deg + 1)
        c[0] = rng.normal()
    return np.pad(c, (0, 10 - c.size))


def _dense(cu: np.ndarray, order: int, n: int = 20001):
    u = np.linspace(0.0, 1.0, n)
    d = npoly.polyder(cu, order) if order else cu
    v = npoly.polyval(u, d)
    return v.min(), v.max()


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(unit_polys(), min_size=1, max_size=4))
def test_unit_extrema_are_attained_and_never_below_dense_sampling(polys):
    cu = np.array(polys)
    res = unit_extrema(cu, 3)
    for m in range(4):
        b = _bound(cu, m)
        for p in range(cu.shape[0]):
            mn, un, mx, ux = res[m, :, p]
            lo, hi = _dense(cu[p], m)
            tol = TOL * max(b[p], 1e-300) + 1e-300
            assert mx >= hi - tol and mn <= lo + tol  # no peak missed
            d = npoly.polyder(cu[p], m) if m else cu[p]
            # attained: the value reported is the polynomial's value at the time reported
            assert 0.0 <= un <= 1.0 and 0.0 <= ux <= 1.0
            assert abs(npoly.polyval(ux, d) - mx) <= tol
            assert abs(npoly.polyval(un, d) - mn) <= tol


def _scipy_extrema(traj: Trajectory, order: int):
    """min/max per joint from scipy: PPoly roots of the next derivative plus the breakpoints."""
    pp = traj.to_ppoly()
    d = pp.derivative(order) if order else pp
    dd = d.derivative()
    vmin, vmax = [], []
    for j in range(traj.n_joints):
        from scipy.interpolate import PPoly

        pj = PPoly(dd.c[:, :, j], dd.x)
        r = pj.roots(discontinuity=False, extrapolate=False)
        t = np.concatenate([traj.breaks, r[np.isfinite(r)]])
        v = PPoly(d.c[:, :, j], d.x)(t)
        vmin.append(v.min())
        vmax.append(v.max())
    return np.array(vmin), np.array(vmax)


@st.composite
def trajectories(draw):
    S = draw(st.integers(1, 4))
    n = draw(st.integers(1, 3))
    polys = draw(st.lists(unit_polys(), min_size=S * n, max_size=S * n))
    h = 10.0 ** np.array(draw(st.lists(st.floats(-9, 6), min_size=S, max_size=S)))
    cu = np.array(polys).reshape(S, n, -1)
    coeffs = cu / h[:, None, None] ** np.arange(cu.shape[-1])  # local time tau = u h
    return Trajectory(np.concatenate([[0.0], np.cumsum(h)]), coeffs), cu, h


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trajectories())
def test_trajectory_extrema_agree_with_the_reference_and_scipy(data):
    traj, cu, h = data
    ex = extrema(traj)
    for m, name in enumerate(("position", "velocity", "acceleration", "jerk")):
        # value scale of this derivative per joint, in time units (d/dt = d/du / h)
        scale = np.max(_bound(cu.reshape(-1, cu.shape[-1]), m).reshape(cu.shape[:2])
                       / h[:, None] ** m, axis=0)
        tol = TOL * scale + 1e-300
        ref = _poly_extrema_reference(traj, m)
        # never below the reference (which may drop tiny leading terms) nor above the truth
        assert np.all(ex.maximum[name] >= ref[2] - tol)
        assert np.all(ex.minimum[name] <= ref[0] + tol)
        smin, smax = _scipy_extrema(traj, m)
        assert np.all(ex.maximum[name] >= smax - tol) and np.all(ex.minimum[name] <= smin + tol)
        # and not above the truth: scipy's candidates include the true extremum
        assert np.all(ex.maximum[name] <= np.maximum(smax, ref[2]) + tol)
        assert np.all(ex.minimum[name] >= np.minimum(smin, ref[0]) - tol)


def test_same_peaks_as_the_reference_on_ordinary_trajectories():
    """Outside round-off-dominated draws the two implementations agree to 1e-12 relative."""
    rng = np.random.default_rng(26)
    for deg in range(1, 10):
        S, n = 40, 7
        h = rng.uniform(0.01, 3.0, S)
        traj = Trajectory(np.concatenate([[0.0], np.cumsum(h)]), rng.normal(size=(S, n, deg + 1)))
        ex = extrema(traj)
        for m, name in enumerate(("position", "velocity", "acceleration", "jerk")):
            ref = _poly_extrema_reference(traj, m)
            np.testing.assert_allclose(ex.peak[name], ref[4], rtol=1e-12, atol=1e-300)
            np.testing.assert_allclose(ex.minimum[name], ref[0], rtol=1e-12, atol=1e-14)
            np.testing.assert_allclose(ex.maximum[name], ref[2], rtol=1e-12, atol=1e-14)


def test_verdict_flips_at_the_peak_within_1e_7():
    rng = np.random.default_rng(7)
    traj = Trajectory(np.array([0.0, 0.7, 1.9, 2.4]), rng.normal(size=(3, 4, 6)))
    pk = extrema(traj).peak
    for q in ("velocity", "acceleration", "jerk"):
        ok = verify(traj, Limits(**{q: pk[q] * (1 + 1e-7)}))
        # (random pieces do not join: under a jerk limit that alone is not certified)
        assert not ok.violations and ok.certified == (q != "jerk")
        v = verify(traj, Limits(**{q: pk[q] * (1 - 1e-7)}))
        assert not v.certified and {x.quantity for x in v.violations} == {q}
        assert len(v.violations) == traj.n_joints


def test_piece_extrema_kept_once_per_trajectory():
    """The extrema are found once and reused (verify, overshoot); the kept arrays are frozen."""
    from optitraj.verify import piece_extrema as kept

    rng = np.random.default_rng(3)
    traj = Trajectory(np.array([0.0, 1.0, 2.0]), rng.normal(size=(2, 2, 4)))
    a = kept(traj)
    assert kept(traj) is a and all(not x.flags.writeable for x in a)
    direct = piece_extrema(traj.coeffs, traj.durations)
    for x, y in zip(a, direct):
        np.testing.assert_array_equal(x, y)


def _integral_oracle(traj: Trajectory, order: int) -> np.ndarray:
    """Per joint int (q^(order))^2 dt by numpy polynomial integration, piece by piece."""
    out = np.zeros(traj.n_joints)
    for s, h in enumerate(traj.durations):
        for j in range(traj.n_joints):
            d = npoly.polyder(traj.coeffs[s, j], order)
            sq = npoly.polyint(npoly.polymul(d, d))
            out[j] += npoly.polyval(h, sq)
    return out


def test_integral_metrics_match_piecewise_integration():
    rng = np.random.default_rng(11)
    traj = Trajectory(np.array([0.0, 0.5, 1.7, 2.0]), rng.normal(size=(3, 3, 6)))
    np.testing.assert_allclose(jerk_integral(traj), _integral_oracle(traj, 3), rtol=1e-12)
    np.testing.assert_allclose(acceleration_energy(traj), _integral_oracle(traj, 2), rtol=1e-12)


def test_overshoot_from_the_kept_extrema_equals_the_per_segment_path():
    """Motion segments made of whole pieces use the kept extrema; a motion break inside a
    piece takes the exact per-segment path. Both give the same numbers on the same motion."""
    t = np.linspace(0.0, 3.0, 7)
    rng = np.random.default_rng(5)
    traj = Trajectory(t, rng.normal(size=(6, 2, 4)) * [1.0, 1.0, 0.3, 0.1])
    fast = overshoot(traj, breaks=t[::2])
    # the same segments, cut through the middle of no piece: re-derived piece by piece
    from optitraj.metrics import _segment_extrema

    lo, hi = _segment_extrema(traj, t[::2], 0)
    ex = [extrema(Trajectory(t[i:i + 3], traj.coeffs[i:i + 2]), 0) for i in (0, 2, 4)]
    np.testing.assert_allclose(lo[:, 0], [e.minimum["position"][0] for e in ex], rtol=1e-14)
    np.testing.assert_allclose(hi[:, 1], [e.maximum["position"][1] for e in ex], rtol=1e-14)
    ends = traj.sample(t[::2])
    d = ends[1:] - ends[:-1]
    beyond = np.where(d >= 0, hi - ends[1:], ends[1:] - lo)
    behind = np.where(d >= 0, ends[:-1] - lo, hi - ends[:-1])
    exc = np.maximum(0.0, np.maximum(beyond, behind))
    exc = np.where(exc > 1e-9 * np.maximum(1.0, np.abs(d)), exc, 0.0)
    np.testing.assert_allclose(fast.absolute, exc.max(axis=0), rtol=1e-12, atol=1e-15)
    inside = overshoot(traj, breaks=np.array([0.0, 1.25, 3.0]))  # 1.25 is inside a piece
    assert inside.absolute.shape == (2,) and np.all(np.isfinite(inside.percent))


@pytest.mark.skipif(not COMPILED, reason="numba not installed or OPTITRAJ_NO_JIT set")
def test_compiled_and_python_paths_agree(tmp_path):
    """The kernel run as plain Python (``OPTITRAJ_NO_JIT=1``, as without numba) and compiled
    give the same extrema."""
    import os
    import subprocess
    import sys

    rng = np.random.default_rng(2)
    cu = rng.normal(size=(30, 8))
    np.save(tmp_path / "cu.npy", cu)
    code = ("import numpy as np, optitraj.extrema_kernel as ek; assert not ek.COMPILED; "
            f"np.save({str(tmp_path / 'py.npy')!r}, ek.unit_extrema(np.load("
            f"{str(tmp_path / 'cu.npy')!r}), 3))")
    env = {**os.environ, "OPTITRAJ_NO_JIT": "1"}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=120)
    np.testing.assert_allclose(unit_extrema(cu, 3), np.load(tmp_path / "py.npy"),
                               rtol=1e-14, atol=1e-15)


def test_evaluate_and_continuity_agree_with_sampling_and_repeated_differentiation():
    """The one-pass evaluation of conditions equals Trajectory.sample; the continuity jumps
    equal those of derivative coefficients differentiated one order at a time (any order)."""
    from optitraj.trajectory import _derivative_coeffs, _horner
    from optitraj.verify import _continuity_error, evaluate

    rng = np.random.default_rng(8)
    for K in (1, 3, 6, 9):
        h = rng.uniform(0.1, 2.0, 5)
        traj = Trajectory(np.concatenate([[0.0], np.cumsum(h)]), rng.normal(size=(5, 3, K)))
        t = np.concatenate([traj.breaks, rng.uniform(traj.t0, traj.tf, 7)])
        for m in range(4):
            got = evaluate(traj, t, np.full(t.size, m))
            np.testing.assert_allclose(got, traj.sample(t, m, clip=False), rtol=1e-12, atol=1e-12)
        for o in range(K + 1):
            ref = 0.0
            for k in range(o + 1):
                c = _derivative_coeffs(traj.coeffs, k)
                left, right = _horner(c[:-1], h[:-1][:, None]), c[1:][..., 0]
                ref = max(ref, float(np.max(np.abs(left - right) / np.maximum(1, np.abs(right)))))
            assert _continuity_error(traj, o) == pytest.approx(ref, rel=1e-12, abs=1e-15)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 10), st.integers(1, 6))
def test_compiled_evaluate_is_the_numpy_one_bit_for_bit(seed, K, S):
    """The compiled boundary-value evaluation against its numpy reference: the same segment
    rule (right-continuous, extrapolating at both ends), coefficients and Horner steps."""
    from optitraj.extrema import _evaluate_numpy, _falling, evaluate

    rng = np.random.default_rng(seed)
    h = 10.0 ** rng.uniform(-6, 3, S)
    t0 = rng.uniform(-5, 5)
    traj = Trajectory(t0 + np.concatenate([[0.0], np.cumsum(h)]),
                      rng.normal(size=(S, 2, K)) * 10.0 ** rng.uniform(-8, 8, (S, 1, K)))
    t = np.concatenate([traj.breaks, rng.uniform(traj.t0 - 1, traj.tf + 1, 9), [np.nextafter(traj.tf, 0)]])
    order = rng.integers(0, 4, t.size)
    got = evaluate(traj, t, order)
    ref = _evaluate_numpy(traj, t, order, _falling(K))
    np.testing.assert_array_equal(got, ref)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 10), st.integers(2, 6), st.integers(-1, 9))
def test_compiled_continuity_equals_the_numpy_one(seed, K, S, order):
    """The compiled continuity check against its numpy reference (end values by Horner there,
    by powers here: equal to round-off), on jumps from 0 (an exact C^k join) to O(1)."""
    from optitraj.extrema_reference import continuity_error_numpy as _continuity_error_numpy
    from optitraj.verify import _continuity_error

    rng = np.random.default_rng(seed)
    h = 10.0 ** rng.uniform(-3, 1, S)
    c = rng.normal(size=(S, 2, K))
    for s in range(S - 1):  # some joins made continuous, so that both sides see zeros too
        if rng.random() < 0.5:
            end = [np.polynomial.polynomial.polyval(h[s], np.polynomial.polynomial.polyder(c[s, 0], k))
                   / factorial(k) if k < K else 0.0 for k in range(K)]
            c[s + 1, 0, : min(K, 3)] = end[: min(K, 3)]
    traj = Trajectory(np.concatenate([[0.0], np.cumsum(h)]), c)
    orders = rng.integers(-1, order + 1, S - 1) if order >= 0 else order
    got = _continuity_error(traj, orders)
    ref = _continuity_error_numpy(traj.coeffs, traj.durations[:-1],
                                  np.broadcast_to(np.asarray(orders, int), (S - 1,)))
    assert got == pytest.approx(ref, rel=1e-12, abs=1e-15)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 10), st.integers(1, 6))
def test_compiled_motion_samples_equal_the_numpy_ones(seed, K, S):
    """The samples of the sampled torque check: the same instants as the numpy reference (the
    piece ends exact) and the same q, q', q'' to round-off (Horner there, powers here)."""
    from optitraj.extrema_kernel import motion_samples
    from optitraj.extrema_reference import motion_samples_numpy

    rng = np.random.default_rng(seed)
    h = 10.0 ** rng.uniform(-4, 1, S)
    breaks = rng.uniform(-2, 2) + np.concatenate([[0.0], np.cumsum(h)])
    c = rng.normal(size=(S, 3, K)) * 10.0 ** rng.uniform(-3, 3, (S, 1, K))
    m = rng.integers(1, 60, S)
    got, ref = motion_samples(c, breaks, m), motion_samples_numpy(c, breaks, m)
    np.testing.assert_array_equal(got[4], ref[4])
    np.testing.assert_allclose(got[0], ref[0], rtol=1e-14, atol=1e-14)
    for k in (1, 2, 3):
        scale = np.abs(c).sum(axis=2).max() * max(1.0, h.max()) ** K * 10.0 ** (k - 1) * K ** k
        np.testing.assert_allclose(got[k], ref[k], rtol=0, atol=1e-13 * scale)
