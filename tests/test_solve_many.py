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


def _alike_group(field, value, n=3):
    """n cases alike in every field but the states, one field set to ``value`` in all."""
    lim = {"velocity": [3.0, 2.0], "acceleration": 4.0}
    kw = {"no_overshoot": False, field: value} if field else {"no_overshoot": False}
    return [MinTimeCase(name=f"a{i}", start=[[0.1 * i, 0.2, 0], [0, 0, 0]], end=[[1 + i, 0, 0], [2, 0, 0]],
                        limits=lim, **kw) for i in range(n)]


def test_alike_cases_share_the_verdict_of_each_case():
    # oracle: _batchable_one asked of every case (the per-case path)
    from optitraj.many import _alike, _batchable, _batchable_one
    from optitraj.methods.min_time.cases import window_skip_reason
    from optitraj.solving import get_planner

    groups = [_alike_group(None, None), _alike_group("no_overshoot", True), _alike_group("energy_weight", 0.5),
              _alike_group("baselines", ["ruckig"]), _alike_group("paper", {"no_overshoot_window_hi": 1.0}),
              _alike_group("paper", {"min_time_s": 1.0}), _alike_group("solver_options", {"max_iter": 5}),
              _alike_group("time_limit_s", 1.0), _alike_group("sync", "independent"),
              _alike_group("groups", [["q1"], ["q2"]])]
    p = get_planner("min_time_fast", groups[0][0])
    verdicts = set()
    for g in groups:
        al = _alike(g)
        assert al is not None
        ref = [i for i, c in enumerate(g) if _batchable_one(c, p, window_skip_reason)]
        assert _batchable(g, p, al) == ref
        verdicts.add(len(ref))
    assert verdicts == {0, 3}
    mixed = _alike_group(None, None) + _alike_group("no_overshoot", True)
    assert _alike(mixed) is None and _batchable(mixed, p) == [0, 1, 2]


@pytest.mark.parametrize("limits", [{"velocity": [3.0, 2.0], "acceleration": 4.0, "jerk": 20.0},
                                    {"velocity": 3.0, "acceleration": [4.0, 5.0]},
                                    {"velocity": [3.0, 2.0], "acceleration": [4.0, 5.0], "jerk": [20.0, 30.0]}])
def test_bulk_reading_of_alike_cases_gives_the_general_paths_arrays(limits):
    # oracle: the general path (per-case verdicts, per-shape rows, one case's limits at a time)
    from optitraj.many import _alike, _alike_arrays, _many_arrays
    from optitraj.solving import get_planner

    rng = np.random.default_rng(4)
    cases = [MinTimeCase(name=f"b{i}", start=rng.uniform(-1, 1, (2, 3)).tolist(),
                         end=np.c_[rng.uniform(-2, 2, 2), np.zeros((2, 2))].tolist(), limits=limits,
                         no_overshoot=False) for i in range(12)]
    cases[5] = MinTimeCase(name="b5", start=[[0, 5.0, 0], [0, 0, 0]], end=[[2, 0, 0], [1, 0, 0]], limits=limits,
                           no_overshoot=False)  # (infeasible: solved one by one)
    p = get_planner("min_time_fast", cases[0])
    p.warm_up()
    fast = _alike_arrays(cases, p, False, _alike(cases))
    ref = _many_arrays(cases, p, list(range(12)), False)
    assert fast is not None and sorted(fast.results) == sorted(ref.results) == [5]
    for k in ("duration_s", "certified", "worst_ratio", "ratios", "peaks", "condition_error", "coeffs"):
        np.testing.assert_array_equal(getattr(fast, k), getattr(ref, k), err_msg=k)
    assert fast.status == ref.status and fast.messages == ref.messages and fast.names == ref.names
    assert fast.status[5] == Status.INFEASIBLE and fast.certified[:5].all()


def test_alike_cases_outside_the_bulk_form_take_the_general_path():
    # short state rows, degrees and a position range: each as ot.solve
    from optitraj.many import _alike, _alike_arrays
    from optitraj.solving import get_planner

    lim = {"velocity": 3.0, "acceleration": 4.0}
    short = [MinTimeCase(name=f"s{i}", start=[[0.1 * i, 0.2]], end=[[1.0 + i]], limits=lim, no_overshoot=False)
             for i in range(3)]
    deg = [MinTimeCase(name=f"d{i}", units="deg", start=[[10.0 * i, 20, 0]], end=[[100.0, 0, 0]],
                       limits={"velocity": 90.0, "acceleration": 200.0}, no_overshoot=False) for i in range(3)]
    pos = [MinTimeCase(name=f"p{i}", start=[[0.1 * i, 0.2, 0]], end=[[1.0, 0, 0]],
                       limits={"position": [-5, 5], **lim}, no_overshoot=False) for i in range(3)]
    p = get_planner("min_time_fast", short[0])
    for cases in (short, deg, pos):
        assert _alike(cases) is not None and _alike_arrays(cases, p, False, _alike(cases)) is None
        A = solve_many(cases, as_arrays=True)
        ref = [ot.solve(c, "min_time_fast") for c in cases]
        assert A.duration_s.tolist() == [r.duration_s for r in ref]
        assert A.certified.tolist() == [r.certified for r in ref]


def test_trajectory_input_checks_agree_with_numpy():
    # the checks behind every solve's Trajectory (few values as Python floats, many in numpy),
    # oracle: numpy's isfinite / diff on the same arrays, for both sizes of input
    from optitraj.trajectory import Trajectory

    rng = np.random.default_rng(2)
    for S in (1, 3, 15, 16, 40):
        for trial in range(30):
            b = np.cumsum(rng.uniform(0.1, 1.0, S + 1))
            c = rng.normal(size=(S, 2, 4))
            if trial % 3 == 1:
                b[rng.integers(S + 1)] = rng.choice([np.nan, np.inf, -np.inf, b[0], b[-1] + 1])
            if trial % 3 == 2:
                c.flat[rng.integers(c.size)] = rng.choice([np.nan, np.inf, 1e308])
            ok_b = np.all(np.isfinite(b)) and not np.any(np.diff(b) <= 0)
            ok_c = np.all(np.isfinite(c))
            if ok_b and ok_c:
                assert Trajectory(b, c).breaks.tolist() == b.tolist()
            else:
                with pytest.raises(ValueError, match="breaks must be finite" if not ok_b else "coeffs must be finite"):
                    Trajectory(b, c)


def test_every_case_field_is_either_compared_by_the_alike_shortcut_or_known_not_to_matter():
    """solve_many's shortcut for cases that agree (many._alike) compares the fields in
    ``_SAME`` and reads ``_DATA``; a field added to the case model must be placed in one of
    them or in the list below (fields the batched fast path does not read) -- on purpose."""
    from optitraj.many import _DATA, _SAME
    from optitraj.methods.min_time.cases import MinTimeCase

    unread = {"description", "grid", "joints", "known_limitation", "max_refinements", "method",
              "torque_check_resolution_s"}
    assert set(MinTimeCase.model_fields) == set(_SAME) | set(_DATA) | unread
