"""Minimum-time no-overshoot polynomials (paper 000): IPOPT vs exact fast path, limit activity,
the spec, bad input. Oracles: two independent formulations, optitraj.verify, dense sampling."""

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from optitraj.curves.polynomial import boundary_polynomial
from optitraj.errors import SpecError
from optitraj.methods.min_time import MinTimeCase
from optitraj.methods.min_time import fastpath as fp
from optitraj.metrics import acceleration_energy
from optitraj.solving import solve, solve_case
from optitraj.spec.loader import load_spec, parse_spec
from optitraj.status import Status
from optitraj.verify import Limits, verify

SPEC = "problems/power_cable_min_time.yaml"
PAPER = dict(start=[[1.0, 0.5, 0.52]], end=[[6.4, 2.3, 1.22]])


def rand_case(rng, n=1, degree=5, jerk=False, pos=False, name="r"):
    start, end, vm, am = [], [], [], []
    for _ in range(n):
        D = rng.choice([-1, 1]) * rng.uniform(0.5, 5)
        s = np.sign(D)
        x0 = rng.uniform(-1, 1)
        v0, vf = s * rng.uniform(0, 2), s * rng.uniform(0, 2)
        a0, af = rng.uniform(-2, 2), rng.uniform(-2, 2)
        start.append([x0, v0, a0])
        end.append([x0 + D, vf, af])
        vm.append(max(abs(v0), abs(vf)) * 1.1 + rng.uniform(0.5, 3))
        am.append(max(abs(a0), abs(af)) * 1.1 + rng.uniform(0.5, 5))
    lim = {"velocity": vm, "acceleration": am}
    if jerk:
        lim["jerk"] = [float(rng.uniform(5, 50))] * n
    if pos:
        lim["position"] = [[min(a[0], b[0]) - 0.3, max(a[0], b[0]) + 0.3] for a, b in zip(start, end)]
    return MinTimeCase(name=name, start=start, end=end, limits=lim, degree=degree)


@pytest.fixture(scope="module")
def spec_results():
    return solve(load_spec(SPEC))


def test_every_spec_case_solves_and_is_certified(spec_results):
    for r in spec_results:
        assert r.ok, (r.name, r.status, r.message)


def test_spec_min_time_cases_ipopt_agrees_with_fast_path(spec_results):
    spec = load_spec(SPEC)
    for r in spec_results:
        if r.kind != "min_time_p2p":
            continue
        other = "min_time_fast" if r.method == "min_time_ipopt" else "min_time_ipopt"
        o = solve_case(spec.case(r.name), other)
        assert o.ok
        np.testing.assert_allclose(np.atleast_1d(o.metrics["min_time_s"]),
                                   np.atleast_1d(r.metrics["min_time_s"]), atol=1e-6, rtol=0)
        # and both agree with the exact window's lower end
        w = r.metrics["feasible_window_s"]
        lows = [w[0][0]] if r.metrics.get("groups") is None else [g[0][0] for g in w]
        np.testing.assert_allclose(np.atleast_1d(r.metrics["min_time_s"]), lows, atol=1e-6)


def test_randomized_ipopt_fast_agreement():
    rng = np.random.default_rng(7)
    solved = 0
    for i in range(14):
        c = rand_case(rng, n=int(rng.integers(1, 4)), degree=int(rng.choice([5, 7])),
                      jerk=bool(i % 2), pos=bool(i % 3 == 0))
        a, b = solve_case(c, "min_time_fast"), solve_case(c, "min_time_ipopt")
        assert a.status == b.status, (i, a.message, b.message)
        if a.ok:
            solved += 1
            assert b.ok and abs(a.duration_s - b.duration_s) < 1e-6, (i, a.duration_s, b.duration_s)
    assert solved >= 8


def test_limit_is_active_at_the_optimum():
    rng = np.random.default_rng(3)
    checked = 0
    for i in range(6):
        c = rand_case(rng, n=2, jerk=bool(i % 2))
        r = solve_case(c, "min_time_fast")
        if not r.ok:  # an honest non-ok status is allowed; it must match the NLP's verdict
            assert solve_case(c, "min_time_ipopt").status == r.status, (i, r.message)
            continue
        checked += 1
        v = r.verification
        worst = max(float(np.max(x)) for x in v.ratios.values())
        # some rate or position limit is exactly active: peak / limit = 1
        # (or the optimum sits at the no-overshoot window's end: then velocity touches 0)
        if r.metrics["binding"]["constraint"] == "overshoot":
            assert r.metrics["binding"]["margin"] < 1e-9
        else:
            assert abs(worst - 1.0) < 1e-6, (i, worst)
        # 0.1 % faster is infeasible (exact check): the optimum is a true minimum
        s0, s1 = c.states()
        faster = boundary_polynomial(s0, s1, r.duration_s * 0.999, c.degree)
        lim = c.numeric_limits()
        bad = (not verify(faster, lim).certified) or r.metrics["binding"]["constraint"] == "overshoot"
        assert bad
    assert checked == 6  # every case was checked, none skipped (all 6 solve)


def test_batched_fast_path_matches_single_problems_and_windows():
    rng = np.random.default_rng(11)
    cases = [rand_case(rng, n=1) for _ in range(30)]
    s0 = np.stack([c.states()[0] for c in cases])
    s1 = np.stack([c.states()[1] for c in cases])
    lims = [c.numeric_limits().for_joints(1) for c in cases]
    jl = fp.JointLimits(np.full((30, 1), np.nan), np.full((30, 1), np.nan),
                        np.array([l.velocity for l in lims]), np.array([l.acceleration for l in lims]),
                        np.full((30, 1), np.inf))
    batch = fp.min_time_batch(s0, s1, jl, no_overshoot=True)
    for i in range(30):
        w = fp.feasible_window(s0[i], s1[i], fp.JointLimits(*(getattr(jl, k)[i] for k in ("lo", "hi", "vmax", "amax", "jmax"))),
                               np.sign(s1[i, :, 0] - s0[i, :, 0]))
        if not w:
            assert not batch.found[i] or batch.margin[i] < 0
            continue
        assert batch.found[i]
        assert abs(batch.T[i] - w[0][0]) < 1e-9 * max(1, w[0][0])
        assert batch.margin[i] >= 0


def test_paper_case_window_and_min_time(spec_results):
    r = next(x for x in spec_results if x.name == "paper_case")
    lo, hi = r.metrics["no_overshoot_window_s"]
    assert lo == 0.0 and 9.40 < hi < 9.41
    # brute force: monotone just inside, not just outside (dense sampling)
    s0, s1 = np.array(PAPER["start"]), np.array(PAPER["end"])
    for T, mono in ((hi * (1 - 1e-4), True), (hi * (1 + 1e-4), False), (1.0, True), (0.5, True)):
        tr = boundary_polynomial(s0, s1, T)
        v = tr.sample(np.linspace(0, T, 200_001), 1)
        assert (v.min() >= -1e-12) == mono
    assert r.metrics["binding"]["constraint"] == "velocity"
    assert abs(r.verification.ratios["velocity"][0] - 1.0) < 1e-6


def test_endpoint_shift_is_identical_in_normalized_time(spec_results):
    r = next(x for x in spec_results if x.name == "endpoint_shift")
    assert r.metrics["shift_max_abs_difference"] < 1e-9
    assert r.trajectory.t0 == 0.0


def test_sweep_agrees_with_exact_window(spec_results):
    r = next(x for x in spec_results if x.name == "overshoot_sweep")
    m = r.metrics
    assert m["sweep_window_agreement"] == 1.0
    pct = np.array(m["sweep_overshoot_percent"])
    assert pct[0] == 0.0 and pct[-1] > 100.0
    # independently: each swept tm's quintic densely sampled (monotone? overshoot %), and the
    # exact window's membership, without the planner's own numbers
    s0, s1 = np.array(PAPER["start"]), np.array(PAPER["end"])
    tms = np.array(m["sweep_tm_s"])
    np.testing.assert_allclose(tms, np.geomspace(0.1, 100.0, 300), rtol=1e-15)
    lo, hi = m["no_overshoot_window_s"]
    D = s1[0, 0] - s0[0, 0]
    u = np.linspace(0.0, 1.0, 20_001)
    for T, mono, p in zip(tms, m["sweep_monotone"], pct):
        tr = boundary_polynomial(s0, s1, T)
        x, v = tr.sample(u * T, 0)[:, 0], tr.sample(u * T, 1)[:, 0]
        dense_pct = 100 * max(0.0, x.max() - s1[0, 0], s0[0, 0] - x.min()) / D
        assert p >= dense_pct - 1e-9 and p == pytest.approx(dense_pct, abs=1e-6 * max(1, p))
        if abs(T - hi) > 1e-3 * hi:  # (away from the window's end, where v touches 0)
            assert mono == bool(v.min() >= -1e-9 * np.abs(v).max()), T
            assert mono == (lo <= T <= hi), T
    agree = np.mean([(lo <= T <= hi) == mono for T, mono in zip(tms, m["sweep_monotone"])])
    assert agree == m["sweep_window_agreement"]
    assert 0 < sum(m["sweep_monotone"]) < len(tms)  # both sides of the window are swept


def test_plain_quintic_overshoots_where_the_optimized_one_does_not(spec_results):
    plain = next(x for x in spec_results if x.name == "dual_manipulator_plain_quintic")
    opt = next(x for x in spec_results if x.name == "dual_manipulator")
    assert max(plain.metrics["overshoot_percent"]) > 1.0
    assert max(opt.metrics["overshoot_percent"]) == 0.0 and all(opt.metrics["monotone"])
    # per manipulator: each group has its own tm; the first to finish holds at rest
    t1, t2 = opt.metrics["min_time_s"]
    assert t1 < t2 and abs(opt.duration_s - t2) < 1e-12


def test_energy_weight_trades_time_for_energy():
    base = dict(PAPER, name="e", limits={"velocity": 3.0, "acceleration": 4.0})
    r0 = solve_case(MinTimeCase(**base), "min_time_ipopt")
    r1 = solve_case(MinTimeCase(**base, energy_weight=0.2), "min_time_ipopt")
    assert r0.ok and r1.ok
    assert r1.duration_s > r0.duration_s + 1e-3
    e0, e1 = (float(np.sum(acceleration_energy(r.trajectory))) for r in (r0, r1))
    assert e1 < e0
    # the optimum of tm + w*E is stationary: compare with the exact objective on a T grid
    s0, s1 = np.array(PAPER["start"]), np.array(PAPER["end"])
    Ts = r1.duration_s * np.array([0.99, 1.0, 1.01])
    J = [T + 0.2 * float(np.sum(acceleration_energy(boundary_polynomial(s0, s1, T)))) for T in Ts]
    assert J[1] <= min(J[0], J[2])
    assert solve_case(MinTimeCase(**base, energy_weight=0.2), "min_time_fast").status == Status.UNSUPPORTED


def test_independent_sync_and_non_rest_early_group():
    c = MinTimeCase(name="i", start=[[0, 0, 0], [0, 0, 0]], end=[[1, 0, 0], [3, 0, 0]],
                    limits={"velocity": 1.0, "acceleration": 2.0}, sync="independent")
    r = solve_case(c, "min_time_fast")
    assert r.ok and len(r.metrics["min_time_s"]) == 2
    t1, t2 = r.metrics["min_time_s"]
    assert t1 < t2
    # rest-to-rest quintic, velocity bound: T = 1.875 D / v_max if accel not binding
    c2 = MinTimeCase(name="i2", start=[[0, 0, 0], [0, 0.5, 0]], end=[[1, 0.5, 0], [3, 0, 0]],
                     limits={"velocity": 1.0, "acceleration": 2.0}, sync="independent")
    r2 = solve_case(c2, "min_time_fast")
    assert r2.status == Status.INVALID and "rest" in r2.message


# ------------------------------------------------------------------------- bad input
# per bad input: the reason the exact planners give, and what each baseline does with it
# (status, message fragment); Ruckig plans against the case's jerk limit when there is one
_BAD = [
    (dict(start=[[0, -1.0, 0]], end=[[2, 0, 0]]), "away from the target",
     (Status.INVALID, "the start velocity -1 points away from the target"),
     (Status.INVALID, "the start velocity -1 points away from the target")),
    (dict(start=[[0, 0.5, 0]], end=[[0, 0.5, 0]]), "zero displacement",
     (Status.INVALID, "zero displacement with nonzero boundary velocity"),
     (Status.INVALID, "zero displacement with nonzero boundary velocity")),
    (dict(start=[[0, 5.0, 0]], end=[[2, 0, 0]]), "exceeds its limit",
     (Status.UNSUPPORTED, "a boundary velocity exceeds its limit; Ruckig rejects such inputs"),
     (Status.INVALID, "start velocity 5 exceeds its limit 3")),
    (dict(**PAPER, limits={"velocity": 3.0, "acceleration": 4.0, "jerk": 0.5}), "do not intersect",
     (Status.OPTIMAL, "position limits and no-overshoot are not enforced by community Ruckig (measured)"),
     (Status.UNSUPPORTED, "TOPP-RA cannot enforce a jerk limit")),
    (dict(**PAPER, limits={"velocity": 3.0, "acceleration": 4.0, "jerk": 0.05}), "even allowing overshoot",
     (Status.SOLVER_FAILED, "will inevitably have reached a velocity"),
     (Status.UNSUPPORTED, "TOPP-RA cannot enforce a jerk limit")),
]


@pytest.mark.parametrize("planner", ["min_time_fast", "min_time_ipopt", "ruckig", "toppra"])
@pytest.mark.parametrize("kw, word, ruckig_expect, toppra_expect", _BAD)
def test_infeasible_inputs_give_a_reason_not_a_crash(planner, kw, word, ruckig_expect, toppra_expect):
    kw = {"limits": {"velocity": 3.0, "acceleration": 4.0}, **kw}
    case = MinTimeCase(name="bad", **kw)
    r = solve_case(case, planner)
    if planner in ("ruckig", "toppra"):
        status, text = ruckig_expect if planner == "ruckig" else toppra_expect
        assert r.status == status and text in r.message, (r.status, r.message)
        if status.ok:  # a trajectory: certified exactly against the CASE's limits
            assert r.certified and r.verification.method == "exact", r.message
            _assert_within_case_limits(r.trajectory, case)
        else:
            assert r.trajectory is None and not r.certified
        return
    assert r.status == Status.INFEASIBLE, r.message
    assert word in r.message


def _assert_within_case_limits(traj, case):
    """Independent of optitraj.verify: dense sampling of every order vs the case's limits."""
    lim = case.numeric_limits().for_joints(case.n_joints)
    t = np.linspace(traj.t0, traj.tf, 200_001)
    for k, key in ((1, "velocity"), (2, "acceleration"), (3, "jerk")):
        L = getattr(lim, key)
        if L is not None:
            # jerk is piecewise constant: sample just inside every piece, not at the jumps
            tt = t if k < 3 else 0.5 * (traj.breaks[:-1] + traj.breaks[1:])
            peak = np.max(np.abs(traj.sample(tt, k)), axis=0)
            assert np.all(peak <= L * (1 + 1e-9)), (key, peak, L)


@pytest.mark.parametrize("yaml_case, field", [
    ({"start": [[0, float("nan"), 0]]}, "start"),
    ({"end": [[float("inf"), 0, 0]]}, "end"),
    ({"limits": {"velocity": -1.0}}, "limits.velocity"),
    ({"limits": {"position": [0, 1]}}, "limits"),
    ({"degree": 4}, "degree"),
    ({"start": [[0, 0, 0, 0]]}, "start"),
    ({"groups": [["q9"]]}, "groups"),
])
def test_spec_errors_name_the_field(yaml_case, field):
    case = {"name": "x", "kind": "min_time_p2p", "start": [[0, 0, 0]], "end": [[1, 0, 0]],
            "limits": {"velocity": 1.0}, **yaml_case}
    with pytest.raises(SpecError) as e:
        parse_spec({"name": "s", "cases": [case]})
    assert field in str(e.value)


def test_python_api_rejects_nan_with_the_field():
    with pytest.raises(ValidationError) as e:
        MinTimeCase(name="x", start=[[0, float("nan"), 0]], end=[[1, 0, 0]], limits={"velocity": 1})
    assert "start" in str(e.value)


def _states(u, plannable):
    """One joint's (start, end, v_max, a_max) from 9 numbers in [0, 1].

    ``plannable=False``: arbitrary states (almost all infeasible: boundary speeds above the
    limits, starts pointing away). ``plannable=True``: boundary velocities towards the target
    and below the limits; whether the no-overshoot optimum exists is still open.
    Why both: the arbitrary ones alone leave the no-overshoot optimum itself untested.
    """
    if not plannable:
        vals = [-10 + 20 * x for x in u[:6]]
        return vals[:3], vals[3:], 0.1 + 9.9 * u[6], 0.1 + 9.9 * u[7]
    # (fast boundary states with a small velocity margin: about one free optimum in five
    # then overshoots, measured)
    D = (0.5 + 4.5 * u[0]) * (1.0 if u[1] < 0.5 else -1.0)
    x0, sg = -2 + 4 * u[2], np.sign(D)
    v0, vf = sg * 5.0 * u[3], sg * 5.0 * u[4]
    a0, af = -5.0 + 10.0 * u[5], -5.0 + 10.0 * u[6]
    vm = max(abs(v0), abs(vf)) * 1.1 + 0.3 + 0.5 * u[7]
    am = max(abs(a0), abs(af)) * 1.1 + 0.3 + 4.7 * u[8]
    return [x0, v0, a0], [x0 + D, vf, af], vm, am


def _reverses(traj, start, end):
    """Dense-sampling oracle: does the motion ever move against sign(end - start)?"""
    t = np.linspace(traj.t0, traj.tf, 20_001)
    v = traj.sample(t, 1)[:, 0] * np.sign(end[0] - start[0])
    return bool(np.min(v) < -1e-9 * max(1.0, float(np.max(np.abs(v)))))


def _check_random_case(start, end, vm, am, no_ov) -> str:
    """Solve, check the properties, return the outcome label."""
    c = MinTimeCase(name="h", start=[start], end=[end], no_overshoot=no_ov,
                    limits={"velocity": vm, "acceleration": am})
    r = solve_case(c, "min_time_fast")
    assert r.status in (Status.OPTIMAL, Status.INFEASIBLE, Status.INVALID), r.message
    if not r.ok:
        assert r.message  # every refusal carries its reason
        return r.status.value
    assert r.certified
    _assert_within_case_limits(r.trajectory, c)
    if no_ov:
        assert all(r.metrics["monotone"]) and not _reverses(r.trajectory, start, end)
        return "ok, no overshoot"
    return "ok, overshoots" if _reverses(r.trajectory, start, end) else "ok, free but monotone"


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=9, max_size=9), st.booleans(), st.booleans())
def test_random_states_never_crash(u, plannable, no_ov):
    start, end, vm, am = _states(u, plannable)
    event(_check_random_case(start, end, vm, am, no_ov))


def test_random_states_include_feasible_no_overshoot_optima():
    # a deterministic sample through the same generator and checks; each plannable state is
    # solved with and without the constraint: a real share exercises the constrained optimum,
    # and without the constraint some optimum does overshoot (the constraint is not idle)
    rng = np.random.default_rng(2024)
    counts: dict[str, int] = {}
    for i in range(60):
        plannable = i % 3 != 0
        start, end, vm, am = _states(rng.uniform(size=9), plannable)
        for no_ov in (True, False) if plannable else (i % 2 == 0,):
            out = _check_random_case(start, end, vm, am, no_ov)
            counts[out] = counts.get(out, 0) + 1
    assert counts.get("ok, no overshoot", 0) >= 25, counts  # measured 33 of 100 solves
    assert counts.get("ok, overshoots", 0) >= 3, counts  # measured 5


def test_stationary_joint_and_unattained_infimum():
    c = MinTimeCase(name="s", start=[[0, 0, 0], [1, 0, 0]], end=[[0, 0, 0], [2, 0, 0]],
                    limits={"velocity": 1.0, "acceleration": 1.0}, sync="independent")
    for p in ("min_time_fast", "min_time_ipopt"):
        r = solve_case(c, p)
        assert r.ok and r.metrics["min_time_s"][0] == 0.0
    # D = 0 with v0 = vf = 1 and only a velocity bound: tm -> 0 is feasible, never attained
    c2 = MinTimeCase(name="s2", start=[[0, 1, 0]], end=[[0, 1, 0]], limits={"velocity": 2.0},
                     no_overshoot=False)
    r2 = solve_case(c2, "min_time_fast")
    assert r2.status == Status.INFEASIBLE and "not attained" in r2.message
    r3 = solve_case(MinTimeCase(name="s3", start=[[0, 0, 0]], end=[[0, 0, 0]], limits={"velocity": 2.0}))
    assert r3.status == Status.INVALID and "nothing to plan" in r3.message


def test_reusable_functions_agree():
    from optitraj.methods.min_time import min_time_fast, min_time_ipopt

    L = Limits(velocity=[3.0], acceleration=[4.0])
    Ti, si, _ = min_time_ipopt(PAPER["start"], PAPER["end"], L)
    Tf, sf, info = min_time_fast(PAPER["start"], PAPER["end"], L)
    assert si.ok and sf.ok and abs(Ti - Tf) < 1e-6
    assert info["feasible_window_s"][0][0] == pytest.approx(Tf, abs=1e-9)


def test_scalar_fast_path_matches_batched_and_passes_the_exact_check():
    # min_time_one (plain floats) vs min_time_batch (numpy) on random groups: degrees 5 and 7,
    # jerk and position limits, 1-3 synchronized joints; the batched exact margin at the scalar
    # answer must be >= 0 (same certificate)
    rng = np.random.default_rng(5)
    compared = 0
    for i in range(24):
        c = rand_case(rng, n=int(rng.integers(1, 4)), degree=int(rng.choice([5, 7])),
                      jerk=bool(i % 2), pos=bool(i % 3 == 0))
        s0, s1 = c.states()
        jl = fp.JointLimits.from_limits(c.numeric_limits().for_joints(c.n_joints), (c.n_joints,))
        sgn = np.sign(s1[:, 0] - s0[:, 0])
        T1 = fp.min_time_one(s0, s1, jl, sgn, c.degree, jit=False)[0]
        lim1 = fp.JointLimits(*(getattr(jl, k)[None] for k in ("lo", "hi", "vmax", "amax", "jmax")))
        B = fp.min_time_batch(s0[None], s1[None], lim1, degree=c.degree, jit=False)
        assert np.isfinite(T1) == bool(B.found[0]), i
        if np.isfinite(T1):
            compared += 1
            assert abs(T1 - B.T[0]) <= 1e-9 * T1, (i, T1, B.T[0])
            m = fp.group_margin(fp.state_tensor(s0, s1, c.degree)[None], np.array([T1]), lim1, sgn[None],
                                Yr=fp.reverse_tensor(s0, s1, c.degree)[None])[0][0]
            assert m >= 0, (i, m)
    assert compared >= 12


@pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning")  # T ~ 1e-256 in curves/
def test_degenerate_scale_does_not_crash_the_scalar_path():
    # regression (hypothesis): |D| = 3e-256 makes T^2 underflow in plain floats; the scalar
    # search hands such problems to the numpy path instead of raising ZeroDivisionError
    c = MinTimeCase(name="h", start=[[3.002655009473941e-256, 0, 0]], end=[[0.0, 0, 0]],
                    no_overshoot=False, limits={"velocity": 1.0, "acceleration": 1.0})
    r = solve_case(c, "min_time_fast")
    assert r.status in (Status.OPTIMAL, Status.INFEASIBLE, Status.INVALID), r.message
    jl = fp.JointLimits.from_limits(c.numeric_limits().for_joints(1), (1,))
    s0, s1 = c.states()
    T = fp.min_time_one(s0, s1, jl, np.zeros(1))[0]
    assert np.isnan(T) or T >= 0
