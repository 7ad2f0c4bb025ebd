"""min_time_p2p without the exact windows: only when the case does not need them, and then the
same answer as with them. Oracles: the window path itself (today's planner, forced), the
exact batched margin, dense sampling by ``_assert_within_case_limits``-style checks."""

import numpy as np
import pytest
from test_solve_many import suite_cases  # (tests/ is on the path under pytest)

import optitraj as ot
from optitraj.methods.min_time import MinTimeCase, MinTimeFast
from optitraj.methods.min_time import fastpath as fp
from optitraj.methods.min_time.cases import joint_limits
from optitraj.spec.loader import load_spec

LIM = {"velocity": 3.0, "acceleration": 4.0}
PAPER = dict(start=[[1.0, 0.5, 0.52]], end=[[6.4, 2.3, 1.22]], limits=LIM)


class WindowAlways(MinTimeFast):
    """The fast planner as it was: the exact windows for every case, cross-checked."""

    window_always = True


def test_no_overshoot_true_still_gets_the_window():
    r = ot.solve(MinTimeCase(name="w", **PAPER), "min_time_fast")
    assert r.ok
    lo, hi = r.metrics["no_overshoot_window_s"]
    assert lo == 0.0 and 9.40 < hi < 9.41
    assert r.metrics["feasible_window_s"][0][0] == pytest.approx(r.duration_s, rel=1e-9)
    assert "no_overshoot_window_note" not in r.metrics


def test_without_no_overshoot_the_window_is_none_with_the_reason():
    r = ot.solve(MinTimeCase(name="f", **PAPER, no_overshoot=False), "min_time_fast")
    assert r.ok and r.certified
    m = r.metrics
    assert m["no_overshoot_window_s"] is None and m["no_overshoot_windows_s"] is None
    assert m["feasible_window_s"] is None and m["min_feasible_time_s"] is None
    assert "no_overshoot is false" in m["no_overshoot_window_note"]
    assert "not computed either" in m["no_overshoot_window_note"]
    assert "proven" in r.solver_stats["group0"]["certificate"]
    assert m["binding"]["joint"] == "q1" and m["binding"]["margin"] >= 0


def test_unproven_search_falls_back_to_the_window():
    # degree 7: no exchange bound, so the exact window decides, as before
    c = MinTimeCase(name="s", start=[[0, 0.2, 0, 0]], end=[[1, 0, 0, 0]], limits=LIM, degree=7,
                    no_overshoot=False)
    r = ot.solve(c, "min_time_fast")
    assert r.ok and r.metrics["feasible_window_s"][0][0] == pytest.approx(r.duration_s, rel=1e-9)
    assert r.metrics["no_overshoot_window_s"] is None
    assert "not computed either" not in r.metrics["no_overshoot_window_note"]


def test_durations_equal_the_window_path():
    # the skipped window changes nothing: identical durations and verdicts on random 7-joint
    # problems (the benchmark's generator) and on mixed 1-3 joint ones
    cases = suite_cases(25, seed=21)
    cases += suite_cases(15, seed=22, joints=int(2))
    for c in cases:
        a, b = ot.solve(c, "min_time_fast"), ot.solve(c, WindowAlways())
        assert a.status == b.status and a.certified == b.certified, (c.name, a.message, b.message)
        if b.duration_s is not None:
            assert a.duration_s == pytest.approx(b.duration_s, rel=1e-9, abs=0)
            assert a.metrics["binding"]["constraint"] == b.metrics["binding"]["constraint"]
            assert a.metrics["binding"]["joint"] == b.metrics["binding"]["joint"]


def test_bundled_spec_durations_unchanged_by_the_window_rule():
    spec = load_spec("problems/power_cable_min_time.yaml")
    for c in spec.cases:
        if c.kind != "min_time_p2p":
            continue
        a, b = ot.solve(c, "min_time_fast"), ot.solve(c, WindowAlways())
        assert a.certified and b.certified
        assert a.duration_s == pytest.approx(b.duration_s, rel=1e-9, abs=0)
        drop = lambda m: {k: v for k, v in m.items() if k != "baselines"}  # noqa: E731 (timings)
        assert drop(a.metrics) == drop(b.metrics)  # (no_overshoot: true: the same windows)


def test_proven_search_matches_the_compiled_search_and_the_exact_check():
    rng = np.random.default_rng(4)
    for c in suite_cases(20, seed=int(rng.integers(1 << 30))):
        s0, s1 = c.states()
        jl = joint_limits(c.numeric_limits(), c.n_joints)
        sgn = np.zeros(c.n_joints)
        T, m, w, j, u, proven = fp.proven.search_one(s0, s1, jl, sgn)
        assert proven and T == fp.min_time_one(s0, s1, jl, sgn)[0]
        lim1 = fp.JointLimits(*(getattr(jl, k)[None] for k in ("lo", "hi", "vmax", "amax", "jmax")))
        mn, wn, jn, _ = fp.group_margin(fp.state_tensor(s0, s1)[None], np.array([T]), lim1, sgn[None],
                                        Yr=fp.reverse_tensor(s0, s1)[None])
        assert mn[0] >= 0 and abs(mn[0] - m) < 1e-12 and (wn[0], jn[0]) == (w, j)
        assert 0.0 <= u <= 1.0
