"""numba-compiled fast path (optitraj.methods.min_time.fastpath.jit) vs the numpy / plain-Python paths.

Oracles: the vectorized numpy search (``min_time_batch(jit=False)``), the plain-Python scalar
search (``min_time_one(jit=False)``), the batched exact root-based margin
(:func:`optitraj.methods.min_time.fastpath.group_margin`) and the independent :func:`optitraj.verify.verify`
of the resulting polynomial. Skipped when numba is not installed.
"""

import numpy as np
import pytest

pytest.importorskip("numba")

from optitraj.curves.polynomial import boundary_polynomial  # noqa: E402
from optitraj.methods.min_time import MinTimeCase  # noqa: E402
from optitraj.methods.min_time import fastpath as fp  # noqa: E402
from optitraj.methods.min_time.fastpath import jit  # noqa: E402
from optitraj.spec.loader import load_spec  # noqa: E402
from optitraj.verify import Limits, verify  # noqa: E402

SPEC = "problems/power_cable_min_time.yaml"
KEYS = ("lo", "hi", "vmax", "amax", "jmax")


def random_batch(rng, P, n, degree, jerk, pos):
    """P random groups of n joints (boundary states with nonzero v/a, v/a limits)."""
    D = rng.choice([-1, 1], (P, n)) * rng.uniform(0.5, 5, (P, n))
    s = np.sign(D)
    x0 = rng.uniform(-1, 1, (P, n))
    v0, vf = s * rng.uniform(0, 2, (P, n)), s * rng.uniform(0, 2, (P, n))
    a0, af = rng.uniform(-2, 2, (P, n)), rng.uniform(-2, 2, (P, n))
    s0, s1 = np.stack([x0, v0, a0], -1), np.stack([x0 + D, vf, af], -1)
    vm = np.maximum(abs(v0), abs(vf)) * 1.1 + rng.uniform(0.5, 3, (P, n))
    am = np.maximum(abs(a0), abs(af)) * 1.1 + rng.uniform(0.5, 5, (P, n))
    jm = rng.uniform(5, 50, (P, n)) if jerk else np.full((P, n), np.inf)
    lo = np.minimum(x0, x0 + D) - 0.3 if pos else np.full((P, n), np.nan)
    hi = np.maximum(x0, x0 + D) + 0.3 if pos else np.full((P, n), np.nan)
    return s0, s1, fp.JointLimits(lo, hi, vm, am, jm)


def exact_margin(s0, s1, lim, sgn, T, degree):
    """Batched exact (root-based) margin of groups s0, s1 (P, n, r) at T (P,)."""
    return fp.group_margin(fp.state_tensor(s0, s1, degree), T, lim, sgn,
                           Yr=fp.reverse_tensor(s0, s1, degree))[0]


def test_jit_is_available_and_is_the_default():
    assert jit.AVAILABLE
    assert hasattr(jit._one, "signatures")  # a numba dispatcher, not the Python fallback


@pytest.mark.parametrize("degree, jerk, pos, no_ov", [
    (5, False, False, True), (5, True, False, True), (5, False, True, True), (5, True, True, False),
    (7, False, False, True), (7, True, True, True), (7, False, True, False), (5, False, False, False),
])
def test_jit_batch_agrees_with_numpy_batch_and_is_certified(degree, jerk, pos, no_ov):
    # 8 x 80 = 640 random problems, 1-2 synchronized joints
    rng = np.random.default_rng(hash((degree, jerk, pos, no_ov)) % 2**32)
    n = 1 + int(jerk and pos)
    s0, s1, lim = random_batch(rng, 80, n, degree, jerk, pos)
    J = fp.min_time_batch(s0, s1, lim, no_overshoot=no_ov, degree=degree, jit=True)
    N = fp.min_time_batch(s0, s1, lim, no_overshoot=no_ov, degree=degree, jit=False)
    sgn = np.sign(s1[..., 0] - s0[..., 0]) * no_ov
    both = J.found & N.found
    assert both.sum() >= 40
    assert np.all(np.abs(J.T[both] - N.T[both]) <= 1e-9), np.max(np.abs(J.T[both] - N.T[both]))
    # every JIT answer passes the exact batched check; where the two searches disagree on
    # feasibility (a window narrower than one scan step), the other one's time is certified
    ok = J.found
    assert np.all(exact_margin(s0[ok], s1[ok], fp.take_limits(lim, ok), sgn[ok], J.T[ok], degree) >= 0)
    only_n = N.found & ~J.found
    assert only_n.sum() <= 2
    # minimality: 1 - 1e-9 below the answer is infeasible
    m_lo = exact_margin(s0[ok], s1[ok], fp.take_limits(lim, ok), sgn[ok], J.T[ok] * (1 - 1e-9), degree)
    assert np.all((m_lo < 0) | (J.T[ok] <= J.lower[ok] * (1 + 1e-9)))


def test_jit_single_agrees_with_plain_python_scalar():
    # min_time_one compiled vs plain floats, on the same 120 random groups: same search
    rng = np.random.default_rng(11)
    compared = 0
    for i in range(120):
        degree, jerk, pos = (5, 7)[i % 2], bool(i % 3 == 0), bool(i % 4 == 0)
        n = 1 + i % 3
        s0, s1, lim = random_batch(rng, 1, n, degree, jerk, pos)
        lim1 = lim.reshape((n,))
        sgn = np.sign(s1[0, :, 0] - s0[0, :, 0]) * (i % 5 != 0)
        Tj, mj, wj, jj = fp.min_time_one(s0[0], s1[0], lim1, sgn, degree, jit=True)
        Tp, mp, wp, jp = fp.min_time_one(s0[0], s1[0], lim1, sgn, degree, jit=False)
        assert np.isfinite(Tj) == np.isfinite(Tp), i
        if np.isfinite(Tj):
            compared += 1
            assert abs(Tj - Tp) <= 1e-9 * Tp, (i, Tj, Tp)
            assert (wj, jj) == (wp, jp) or abs(mj) < 1e-6
            assert exact_margin(s0, s1, lim, sgn[None], np.array([Tj]), degree)[0] >= 0
    assert compared >= 60


def test_spec_cases_jit_matches_numpy_and_verify_certifies():
    spec = load_spec(SPEC)
    checked = 0
    for c in spec.cases:
        if not isinstance(c, MinTimeCase):
            continue
        s0, s1 = c.states()
        lim = c.numeric_limits()
        if lim.velocity is None and lim.acceleration is None:
            continue  # unlimited: T_min = 0, nothing to search
        jl = fp.JointLimits.from_limits(lim.for_joints(c.n_joints), (c.n_joints,))
        sgn = np.sign(s1[:, 0] - s0[:, 0]) if c.no_overshoot else np.zeros(c.n_joints)
        for idx in c.group_index():
            idx = np.asarray(idx)
            if np.all(s0[idx] == s1[idx]):
                continue
            gl = fp.JointLimits(*(getattr(jl, k)[idx] for k in KEYS))
            Tj = fp.min_time_one(s0[idx], s1[idx], gl, sgn[idx], c.degree, jit=True)[0]
            Tp = fp.min_time_one(s0[idx], s1[idx], gl, sgn[idx], c.degree, jit=False)[0]
            lim1 = fp.JointLimits(*(getattr(gl, k)[None] for k in KEYS))
            B = fp.min_time_batch(s0[idx][None], s1[idx][None], lim1, no_overshoot=c.no_overshoot,
                                  degree=c.degree, jit=False)
            assert np.isfinite(Tj), c.name
            assert abs(Tj - Tp) <= 1e-9 and abs(Tj - B.T[0]) <= 1e-9, (c.name, Tj, Tp, B.T[0])
            traj = boundary_polynomial(s0[idx], s1[idx], Tj, c.degree)
            sub = Limits(position=None if lim.position is None else np.asarray(lim.for_joints(c.n_joints).position)[idx],
                         velocity=jl.vmax[idx], acceleration=jl.amax[idx],
                         jerk=None if np.all(np.isinf(jl.jmax[idx])) else jl.jmax[idx])
            v = verify(traj, sub)
            assert v.certified, (c.name, v)
            checked += 1
    assert checked >= 3


def test_degenerate_scale_falls_back_to_numpy():
    # |D| = 3e-256: the scan base is outside (1e-60, 1e60); the compiled path hands it over
    s0, s1 = np.array([[3.002655009473941e-256, 0, 0]]), np.zeros((1, 3))
    lim = fp.JointLimits(np.full(1, np.nan), np.full(1, np.nan), np.ones(1), np.ones(1), np.full(1, np.inf))
    with np.errstate(all="ignore"):
        a = fp.min_time_one(s0, s1, lim, np.zeros(1), jit=True)
        b = fp.min_time_one(s0, s1, lim, np.zeros(1), jit=False)
    assert (np.isnan(a[0]) and np.isnan(b[0])) or a[0] == b[0]


def test_wrong_way_start_is_infeasible_for_every_T():
    # v0 points away from the target: no T avoids overshoot (T-independent end condition)
    s0, s1 = np.array([[0.0, -1.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    lim = fp.JointLimits(np.full(1, np.nan), np.full(1, np.nan), np.full(1, 5.0), np.full(1, 5.0),
                         np.full(1, np.inf))
    T, m, w, j = fp.min_time_one(s0, s1, lim, np.ones(1), jit=True)
    assert np.isnan(T) and fp.NAMES[w] == "overshoot"
    T2 = fp.min_time_one(s0, s1, lim, np.zeros(1), jit=True)[0]  # overshoot allowed: feasible
    assert np.isfinite(T2) and T2 > 0


def test_compiled_window_bisection_matches_the_numpy_one(monkeypatch):
    # feasible_window polishes its boundaries with jit.bisect_edges; the numpy loop is the oracle
    rng = np.random.default_rng(21)
    compared = 0
    for i in range(40):
        s0, s1, lim = random_batch(rng, 1, 1 + i % 2, 5, i % 3 == 0, i % 4 == 0)
        n = s0.shape[1]
        lim1 = lim.reshape((n,))
        sgn = np.sign(s1[0, :, 0] - s0[0, :, 0])
        w_jit = fp.feasible_window(s0[0], s1[0], lim1, sgn)
        monkeypatch.setattr(jit, "AVAILABLE", False)
        w_np = fp.feasible_window(s0[0], s1[0], lim1, sgn)
        monkeypatch.setattr(jit, "AVAILABLE", True)
        assert len(w_jit) == len(w_np), (i, w_jit, w_np)
        for (a, b), (c, d) in zip(w_jit, w_np):
            assert a == pytest.approx(c, rel=1e-12, abs=1e-300) and b == pytest.approx(d, rel=1e-12)
            compared += 1
    assert compared >= 30


def test_solve_time_excludes_the_baselines_and_one_time_loading():
    """Structure of the split, not a race: the planner's own stamps bound the reported time.

    The planner (the real fast path) records perf_counter stamps at the end of ``warm_up``
    and at the start and end of ``plan``; solve_case's clock starts after warm_up and stops
    after plan; the baselines run after it (composed by solve_case, not by the method). Those
    orderings hold on any machine at any load.
    """
    import time

    from optitraj.methods.min_time import MinTimeFast
    from optitraj.solving import solve_case

    calls = []

    class Stamped(MinTimeFast):
        name = "min_time_fast"

        def warm_up(self):
            super().warm_up()
            calls.append(("warm_up", time.perf_counter()))

        def plan(self, case):
            calls.append(("plan_in", time.perf_counter()))
            out = super().plan(case)
            calls.append(("plan_out", time.perf_counter()))
            return out

    case = [c for c in load_spec(SPEC).cases if c.name == "paper_case"][0]  # (runs the baselines)
    r = solve_case(case, Stamped())
    t_end = time.perf_counter()
    assert [c[0] for c in calls] == ["warm_up", "plan_in", "plan_out"]
    st = dict(calls)
    base = r.solver_stats["baselines_s"]
    blk = r.metrics["baselines"]
    assert set(blk) == {"ruckig", "toppra"} and all("solve_time_s" in e for e in blk.values())
    # the baselines' time covers each baseline's own timed run
    assert base >= sum(e["solve_time_s"] for e in blk.values()) > 0
    # lower bound: the timed window contains the whole of plan() (the baselines are not in it)
    assert r.solve_time_s >= st["plan_out"] - st["plan_in"]
    # upper bound: it starts after warm_up ended (one-time loading is outside)
    assert r.solve_time_s <= t_end - st["warm_up"] - base
    assert r.solve_time_s > 0
