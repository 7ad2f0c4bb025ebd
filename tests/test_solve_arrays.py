"""ot.solve_arrays (arrays in, ManyResult out) and the compiled certificate behind it.

Oracles: ``ot.solve`` on each problem's ``min_time_p2p`` case (the per-case planner and
``verify``), the numpy certificate (``certify_arrays_numpy``) on the same polynomials, and
dense sampling of the returned coefficients.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import optitraj as ot
from optitraj.certify_kernel import certify_single_pieces
from optitraj.many import certify_arrays_numpy
from optitraj.methods.min_time import MinTimeCase
from optitraj.methods.min_time import fastpath as fp
from optitraj.status import Status


def problems(P, seed=0, n=7):
    """Random boundary states as the benchmark suite draws them (moving start, rest at the end)."""
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(-1, 1, (P, n))
    xf = x0 + rng.choice([-1, 1], (P, n)) * rng.uniform(0.3, 1.5, (P, n))
    vmax = rng.uniform(0.8, 2.0, (P, n))
    v0 = np.sign(xf - x0) * rng.uniform(0.0, 0.4, (P, n)) * vmax
    z = np.zeros((P, n))
    return np.stack([x0, v0, z], -1), np.stack([xf, z, z], -1), vmax, 2.5 * vmax


def as_case(s0, s1, v, a, no_overshoot=False, degree=5, **lim):
    return MinTimeCase(name="c", start=s0.tolist(), end=s1.tolist(), method="min_time_fast",
                       limits={"velocity": v.tolist(), "acceleration": a.tolist(), **lim},
                       no_overshoot=no_overshoot, degree=degree)


@pytest.mark.parametrize("no_overshoot", [False, True])
def test_rows_are_what_ot_solve_gives(no_overshoot):
    s0, s1, v, a = problems(25, seed=2)
    A = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, no_overshoot=no_overshoot)
    assert A.names[3] == "problem_3" and A.duration_s.shape == (25,)
    for i in range(25):
        ref = ot.solve(as_case(s0[i], s1[i], v[i], a[i], no_overshoot), "min_time_fast")
        assert A.status[i] == ref.status and bool(A.certified[i]) == ref.certified, ref.message
        if ref.trajectory is None:
            assert np.isnan(A.duration_s[i]) and A.messages[i] == ref.message and i in A.results
            continue
        assert A.duration_s[i] == pytest.approx(ref.duration_s, rel=1e-9, abs=0)
        assert A.worst_ratio[i] == pytest.approx(ref.verification.worst_ratio, rel=1e-9)
        np.testing.assert_allclose(A.peaks[2, i], ref.verification.peaks["acceleration"], rtol=1e-9)
        np.testing.assert_allclose(A.coeffs[i], ref.trajectory.coeffs[0], rtol=1e-12, atol=1e-12)
    assert A.certified.all() or no_overshoot


def test_position_range_jerk_and_the_rows_solved_one_by_one():
    s0, s1, v, a = problems(6, seed=4, n=3)
    lo, hi = np.minimum(s0[..., 0], s1[..., 0]) - 0.5, np.maximum(s0[..., 0], s1[..., 0]) + 0.5
    A = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, jerk=40.0, position=(lo, hi))
    for i in range(6):
        ref = ot.solve(as_case(s0[i], s1[i], v[i], a[i], jerk=40.0,
                               position=np.c_[lo[i], hi[i]].tolist()), "min_time_fast")
        assert A.duration_s[i] == pytest.approx(ref.duration_s, rel=1e-9) and A.certified[i] == ref.certified
        assert A.ratios[0, i] == pytest.approx(ref.verification.ratios["position"], rel=1e-9)
    # septics: the batched search does not prove them; every row goes through ot.solve
    s0, s1 = (np.concatenate([x, np.zeros(x.shape[:2] + (1,))], -1) for x in (s0, s1))
    B = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, degree=7)
    assert sorted(B.results) == list(range(6))
    for i in range(6):
        assert B.duration_s[i] == B.results[i].duration_s and B.certified[i] == B.results[i].certified


@pytest.mark.parametrize("limits", ["va", "jerk", "position", "no_overshoot", "rest"])
def test_the_certificate_as_the_search_check_gives_the_independent_answer(limits):
    # default: the search's exact check at its time is the certificate itself; independent:
    # the search's own margin first, then the certificate. Same rows, same certificate.
    # Seed 4 has rows whose sampled bound misses the peak (the certificate's check fails
    # there and the search goes on); jerk-bound rows and no-overshoot rows take the
    # independent route in both; rest-to-rest rows take the closed form (with jerk and a
    # position range that excludes the end of two rows: infeasible)
    s0, s1, v, a = problems(60, seed=4)
    lo, hi = np.minimum(s0[..., 0], s1[..., 0]) - 0.05, np.maximum(s0[..., 0], s1[..., 0]) + 0.05
    kw = {"va": {}, "jerk": {"jerk": 12.0}, "position": {"position": (lo, hi)},
          "no_overshoot": {"no_overshoot": True}, "rest": {"jerk": 12.0, "position": (lo, hi)}}[limits]
    if limits == "rest":
        s0[..., 1] = 0.0
        s0[:40:2, 3] = s1[:40:2, 3]  # (joints that do not move)
        hi[[5, 9], 2] = np.maximum(s0[[5, 9], 2, 0], s1[[5, 9], 2, 0]) - 1e-3
    F = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, **kw)
    I = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, independent=True, **kw)
    assert sorted(F.results) == sorted(I.results) and F.status == I.status
    np.testing.assert_array_equal(F.certified, I.certified)
    np.testing.assert_allclose(F.duration_s, I.duration_s, rtol=1e-12, atol=0)
    for k in ("worst_ratio", "ratios", "peaks", "coeffs"):
        np.testing.assert_allclose(getattr(F, k), getattr(I, k), rtol=1e-11, atol=1e-14, err_msg=k)
    # the times are feasible by the numpy exact margin (an implementation of its own)
    ok = np.isfinite(F.duration_s)
    assert ok.sum() >= 20
    nan = np.full((ok.sum(), 7), np.nan)
    pos, jerk = "position" in kw, "jerk" in kw
    lim = fp.JointLimits(lo[ok] if pos else nan, hi[ok] if pos else nan, v[ok], a[ok],
                         np.full(nan.shape, 12.0 if jerk else np.inf))
    sgn = np.sign(s1[ok, :, 0] - s0[ok, :, 0]) * (limits == "no_overshoot")
    if limits == "rest":
        assert not ok[[5, 9]].any() and not F.certified[[5, 9]].any()
    m = fp.group_margin(fp.state_tensor(s0[ok], s1[ok]), F.duration_s[ok], lim, sgn,
                        Yr=fp.reverse_tensor(s0[ok], s1[ok]))[0]
    assert np.all(m >= 0), m.min()


def test_an_infeasible_row_gets_its_status_and_reason():
    # arriving at rest from a start moving away from the target, no overshoot allowed
    s0 = np.array([[[0.0, 0.0, 0.0]], [[0.0, -1.0, 0.0]]])
    s1 = np.array([[[1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]]])
    A = ot.solve_arrays(s0, s1, velocity=2.0, acceleration=5.0, no_overshoot=True)
    assert A.status[0] == Status.OPTIMAL and A.certified[0]
    assert A.status[1] == Status.INFEASIBLE and not A.certified[1] and A.messages[1]
    assert np.isnan(A.duration_s[1])


@pytest.mark.parametrize("kw, match", [
    ({"start": np.zeros((2, 7, 2))}, r"start has shape \(2, 7, 2\); expected \(P, n, 3\)"),
    ({"end": np.zeros((3, 7, 3))}, r"end has shape \(3, 7, 3\), start \(2, 7, 3\)"),
    ({"start": np.full((2, 7, 3), np.nan)}, "start has values that are not finite"),
    ({"velocity": -1.0}, "velocity must be finite and > 0"),
    ({"acceleration": np.ones(5)}, r"acceleration has shape \(5,\); expected a scalar, \(7,\) or \(2, 7\)"),
    ({"velocity": None, "acceleration": None}, "at least one of velocity, acceleration, jerk"),
    ({"position": (1.0, 0.0)}, "position lower bound must be < upper bound"),
    ({"position": (0.0,)}, r"position must be a pair \(lower, upper\)"),
    ({"no_overshoot": np.ones(3, bool)}, r"no_overshoot has shape \(3,\); expected a bool or \(2,\)"),
    ({"degree": 4}, "degree:"),
])
def test_bad_arguments_name_the_argument(kw, match):
    args = {"start": np.zeros((2, 7, 3)), "end": np.ones((2, 7, 3)) * [1, 0, 0], "velocity": 1.0,
            "acceleration": 2.0, **kw}
    with pytest.raises(ValueError, match=match):
        ot.solve_arrays(args.pop("start"), args.pop("end"), **args)


def test_no_problems():
    A = ot.solve_arrays(np.zeros((0, 7, 3)), np.zeros((0, 7, 3)), velocity=1.0)
    assert A.duration_s.size == 0 and A.names == ()


# ---------------------------------------------------------------- the compiled certificate
def _random_polys(rng, P, n, K):
    c = rng.normal(size=(P, n, K)) * 10.0 ** rng.uniform(-3, 3, (P, n, 1))
    T = 10.0 ** rng.uniform(-2, 1, P)
    return c, T


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 4, 6, 8]), st.booleans(), st.booleans())
def test_compiled_certificate_equals_the_numpy_one(seed, K, with_pos, with_jerk):
    rng = np.random.default_rng(seed)
    P, n = 9, 3
    c, T = _random_polys(rng, P, n, K)
    c[0, 0] = 0.0  # a constant zero piece
    c[1, 1, 2:] = 0.0  # a lower degree
    m1 = K // 2  # boundary orders 0..(degree - 1) / 2, as the problems carry
    s0 = np.zeros((P, n, m1))
    s1 = np.zeros((P, n, m1))
    for k in range(m1):  # the polynomial's own boundary states, some of them perturbed
        d = np.polynomial.polynomial.polyder(np.moveaxis(c, -1, 0), k)
        s0[..., k] = d[0]
        s1[..., k] = np.polynomial.polynomial.polyval(T[:, None], d, tensor=False)
    s1[2, 0, 0] += 1e-6
    nan = np.full((P, n), np.nan)
    lo, hi = (c[..., 0] - rng.uniform(0.1, 5, (P, n)), c[..., 0] + rng.uniform(0.1, 5, (P, n))) if with_pos \
        else (nan, nan)
    rate = lambda: 10.0 ** rng.uniform(-2, 3, (P, n))  # noqa: E731
    jl = fp.JointLimits(lo, hi, rate(), rate(), rate() if with_jerk else np.full((P, n), np.inf))
    got = certify_single_pieces(c, T, s0, s1, jl)
    ref = certify_arrays_numpy(c, T, s0, s1, jl)
    for k in ("ratios", "peaks", "worst_ratio", "condition_error"):
        np.testing.assert_allclose(got[k], ref[k], rtol=1e-14, atol=0, err_msg=k)
    np.testing.assert_array_equal(got["certified"], ref["certified"])
    for x, y in zip(got["extrema"], ref["extrema"]):
        np.testing.assert_array_equal(x, y)
    assert not got["certified"][2]  # the perturbed boundary state is caught


def test_compiled_certificate_flips_at_the_peak():
    s0, s1, v, a = problems(4, seed=8)
    A = ot.solve_arrays(s0, s1, velocity=v, acceleration=a)
    peak_v = A.peaks[1]
    for f, want in ((1 + 1e-7, True), (1 - 1e-7, False)):
        jl = fp.JointLimits(np.full((4, 7), np.nan), np.full((4, 7), np.nan), peak_v * f,
                            np.full((4, 7), np.inf), np.full((4, 7), np.inf))
        out = certify_single_pieces(A.coeffs, A.duration_s, s0, s1, jl)
        assert (out["certified"] == want).all()
    # dense sampling never exceeds the certified peaks
    t = np.linspace(0.0, 1.0, 20_001)
    for i in range(4):
        tt = t * A.duration_s[i]
        for k in range(4):
            d = np.polynomial.polynomial.polyder(A.coeffs[i].T, k)
            vals = np.polynomial.polynomial.polyval(tt, d, tensor=True)
            assert np.all(np.max(np.abs(vals), axis=-1) <= A.peaks[k, i] * (1 + 1e-12) + 1e-12)
