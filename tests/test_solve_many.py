"""ot.solve_many: the batched pass against ot.solve one by one, and its exact certificate.

Oracles: ``ot.solve`` of each case (the per-case planner + verify), dense sampling of the
returned polynomials, and the exact batched margin of the fast path at the answers.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import optitraj as ot
from optitraj.bench.suite import gen_point_to_point
from optitraj.many import ManyResult, certify_arrays, solve_many
from optitraj.methods.min_time import MinTimeCase
from optitraj.methods.min_time import fastpath as fp
from optitraj.spec.loader import parse_spec
from optitraj.status import Status


def suite_cases(n_cases, seed=0, joints=7, no_overshoot=False):
    """Random 7-joint p2p cases of the benchmark suite (moving start, rest at the end)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_cases):
        d = {**gen_point_to_point(joints, rng), "name": f"p{i}", "no_overshoot": no_overshoot}
        out.append(parse_spec({"name": "s", "cases": [d]}).cases[0])
    return out


def mixed_cases():
    """Batched cases plus every kind that solve_many hands to solve_case one by one."""
    cases = suite_cases(40, seed=3)
    lim = {"velocity": 3.0, "acceleration": 4.0}
    cases += [
        MinTimeCase(name="window", start=[[1.0, 0.5, 0.52]], end=[[6.4, 2.3, 1.22]], limits=lim),
        MinTimeCase(name="bad", start=[[0, 5.0, 0]], end=[[2, 0, 0]], limits=lim, no_overshoot=False),
        MinTimeCase(name="still", start=[[0, 0, 0]], end=[[0, 0, 0]], limits=lim, no_overshoot=False),
        MinTimeCase(name="two", start=[[0, 0, 0], [0, 0, 0]], end=[[1, 0, 0], [3, 0, 0]], limits=lim,
                    sync="independent", no_overshoot=False),
        MinTimeCase(name="septic", start=[[0, 0.2, 0, 0]], end=[[1, 0, 0, 0]], limits=lim, degree=7,
                    no_overshoot=False),
    ]
    return cases


@pytest.fixture(scope="module")
def mixed():
    cases = mixed_cases()
    return cases, [ot.solve(c, "min_time_fast") for c in cases]


def test_results_agree_with_solve_one_by_one(mixed):
    cases, ref = mixed
    got = solve_many(cases)
    assert [r.name for r in got] == [c.name for c in cases]
    for a, b in zip(got, ref):
        assert a.status == b.status and a.certified == b.certified, (a.name, a.message, b.message)
        assert a.message == b.message
        if b.duration_s is None:
            assert a.duration_s is None
            continue
        assert a.duration_s == pytest.approx(b.duration_s, rel=1e-9, abs=0)
        assert a.verification.worst_ratio == pytest.approx(b.verification.worst_ratio, rel=1e-9)
        for q in ("position", "velocity", "acceleration", "jerk"):
            np.testing.assert_allclose(a.verification.peaks[q], b.verification.peaks[q], rtol=1e-9, atol=1e-12)
        assert a.metrics.keys() == b.metrics.keys()
        assert a.metrics["binding"] == pytest.approx(b.metrics["binding"]) if a.metrics.get("groups") is None \
            else a.metrics["binding"] == b.metrics["binding"]
        assert a.metrics["min_time_s"] == pytest.approx(b.metrics["min_time_s"], rel=1e-9)
    assert sum(r.certified for r in got) >= 40  # the batched ones and the window case


def test_array_form_carries_the_same_certificate(mixed):
    cases, ref = mixed
    A = solve_many(cases, as_arrays=True)
    assert isinstance(A, ManyResult) and A.names == tuple(c.name for c in cases)
    assert set(A.results) >= {40, 41, 42, 43, 44}  # the cases solved one by one
    for i, b in enumerate(ref):
        assert A.status[i] == b.status and bool(A.certified[i]) == b.certified, b.name
        if b.duration_s is None:
            assert np.isnan(A.duration_s[i])
            continue
        assert A.duration_s[i] == pytest.approx(b.duration_s, rel=1e-9, abs=0)
        assert A.worst_ratio[i] == pytest.approx(b.verification.worst_ratio, rel=1e-9)
        n = b.trajectory.n_joints  # (the joint axis is NaN-padded to the largest case)
        np.testing.assert_allclose(A.peaks[1, i, :n], b.verification.peaks["velocity"], rtol=1e-9)
        assert np.all(np.isnan(A.peaks[:, i, n:]))
        if b.trajectory.n_segments == 1:  # the coefficients ARE the trajectory
            K = b.trajectory.coeffs.shape[2]
            np.testing.assert_allclose(A.coeffs[i, :n, :K], b.trajectory.coeffs[0], rtol=1e-12, atol=1e-12)


def test_certificate_is_the_exact_extrema_of_the_polynomials():
    # independent of the planner: dense sampling of the returned coefficients never exceeds
    # the certified peaks, and the peaks are reached (within the sampling step)
    A = solve_many(suite_cases(12, seed=5), as_arrays=True)
    assert A.certified.all() and not A.results
    for i in range(12):
        T = A.duration_s[i]
        t = np.linspace(0.0, T, 20_001)
        c = A.coeffs[i]
        for k in range(4):
            vals = np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(c.T, k).T.T)
            peak = np.max(np.abs(vals), axis=-1)
            assert np.all(peak <= A.peaks[k, i] * (1 + 1e-12) + 1e-12)
            assert np.all(peak >= A.peaks[k, i] * (1 - 1e-6) - 1e-9)
    # a limit lowered just below the certified peak flips the verdict
    i = 0
    jl = fp.JointLimits(np.full((1, 7), np.nan), np.full((1, 7), np.nan), A.peaks[1, i][None] * (1 - 1e-7),
                        np.full((1, 7), np.inf), np.full((1, 7), np.inf))
    s0, s1 = (np.array([getattr(suite_cases(12, seed=5)[i], k)]) for k in ("start", "end"))
    out = certify_arrays(A.coeffs[i:i + 1], A.duration_s[i:i + 1], s0, s1, jl)
    assert not out["certified"][0] and out["worst_ratio"][0] == pytest.approx(1 / (1 - 1e-7), rel=1e-9)


def test_batched_answers_pass_the_numpy_exact_check():
    # the cross-check the planner no longer runs per solve: the batched numpy margin at every
    # proven answer is >= 0 (the same certificate as the window path)
    cases = suite_cases(60, seed=9)
    from optitraj.many import case_arrays, plan_arrays

    s0, s1, jl = case_arrays(cases)
    r, _ = plan_arrays(s0, s1, jl, np.zeros(60, bool))
    assert r.proven.all()
    m = fp.group_margin(fp.state_tensor(s0, s1), r.T, jl, np.zeros((60, 7)), Yr=fp.reverse_tensor(s0, s1))[0]
    assert np.all(m >= 0)
    np.testing.assert_allclose(r.margin, m, atol=1e-12)


def test_parallel_search_equals_the_serial_one():
    cases = suite_cases(300, seed=11)
    a = solve_many(cases, as_arrays=True, parallel=False)
    b = solve_many(cases, as_arrays=True, parallel=True)
    np.testing.assert_array_equal(a.duration_s, b.duration_s)
    np.testing.assert_array_equal(a.certified, b.certified)


def test_other_planners_and_kinds_and_bad_calls():
    cases = suite_cases(2, seed=1, joints=2)
    r = solve_many(cases, "min_time_ipopt")
    ref = [ot.solve(c, "min_time_ipopt") for c in cases]
    assert [x.duration_s for x in r] == pytest.approx([x.duration_s for x in ref], rel=1e-6)
    with pytest.raises(ValueError, match="as_arrays"):
        solve_many(cases, "min_time_ipopt", as_arrays=True)
    assert solve_many([]) == [] and solve_many([], as_arrays=True).duration_s.size == 0
    fixed = parse_spec({"name": "s", "cases": [{"name": "f", "kind": "fixed_time_p2p", "start": [[0, 0, 0]],
                                                "end": [[1, 0, 0]], "tm": 1.0}]}).cases[0]
    with pytest.raises(ValueError, match="one kind"):
        solve_many([cases[0], fixed])


def _case_from(u, no_ov):
    """A 1-3 joint case from numbers in [0, 1]: arbitrary boundary states and limits."""
    n = 1 + int(u[0] * 2.999)
    vals = [-5 + 10 * x for x in u[1:1 + 6 * n]]
    start = [vals[6 * j: 6 * j + 3] for j in range(n)]
    end = [vals[6 * j + 3: 6 * j + 6] for j in range(n)]
    lim = {"velocity": 0.2 + 6 * u[19], "acceleration": 0.2 + 9 * u[20]}
    if u[21] > 0.7:
        lim["jerk"] = 1 + 40 * u[22]
    return MinTimeCase(name="h", start=start, end=end, limits=lim, no_overshoot=no_ov)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.lists(st.floats(0, 1), min_size=23, max_size=23), min_size=1, max_size=6),
       st.booleans())
def test_random_boundary_states_never_crash(us, no_ov):
    cases = [_case_from(u, no_ov and i % 2 == 0) for i, u in enumerate(us)]
    got = solve_many(cases)
    for c, r in zip(cases, got):
        assert r.status in (Status.OPTIMAL, Status.INFEASIBLE, Status.INVALID), r.message
        if r.status.ok:
            assert r.certified, r.message
            ref = ot.solve(c, "min_time_fast")
            assert ref.certified and r.duration_s == pytest.approx(ref.duration_s, rel=1e-9)
        else:
            assert r.message and r.trajectory is None
