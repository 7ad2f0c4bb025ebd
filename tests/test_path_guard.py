"""The wall-clock guard of the fatrop solves (a daemon thread and a deadline).

Oracles: a call that sleeps past its deadline (must come back as NoAnswer in about that time,
and its still-running thread must be at nice 19, read from /proc), a value and an exception
carried back from the thread, and a real fatrop solve given a deadline it cannot meet: the
plan must fall back to IPOPT, certify, and never reuse the abandoned solver. Why a forced
deadline and not a solve that never returns: such a solve was measured on a paper-004 Bezier
plan (plan 10 of bench_bezier.py's replanning states, seed 3: fatrop's restoration phase, no
output after iteration 88r) with the earlier form of the rows; with the shared-basis rows fatrop fails on that plan at once (status 1; IPOPT
certifies it), so the hang depended on round-off and cannot be a stable test case.
"""

from __future__ import annotations

import sys
import threading

import pytest

from optitraj.methods.path_timing import guard


def test_value_and_exception_come_back_from_the_thread():
    assert guard.call_with_timeout(lambda: {"x": [1.0, 2.0]}, 5.0)["x"] == [1.0, 2.0]
    assert guard.call_with_timeout(threading.get_ident, 5.0) != threading.get_ident()

    def boom():
        raise ValueError("bad input 42")

    with pytest.raises(ValueError, match="bad input 42"):
        guard.call_with_timeout(boom, 5.0)


def test_a_call_past_its_deadline_is_abandoned_in_time():
    release, finished = threading.Event(), []

    def slow():
        release.wait(30)
        finished.append(True)

    with pytest.raises(guard.NoAnswer, match="no answer within 0.3 s"):
        guard.call_with_timeout(slow, 0.3)
    assert not finished  # (the answer came back without the call: not a wall-clock bound)
    release.set()


def _nice(tid: int) -> int:
    """Field 19 of /proc/self/task/<tid>/stat: the thread's nice value."""
    with open(f"/proc/self/task/{tid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[16])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread nice is Linux's")
def test_an_abandoned_thread_runs_at_the_weakest_priority():
    done = threading.Event()
    with pytest.raises(guard.NoAnswer):
        guard.call_with_timeout(lambda: done.wait(10), 0.2)
    tid = guard.ABANDONED[-1]
    try:
        assert _nice(tid) == 19  # still alive (waiting), lowered
    finally:
        done.set()


def test_a_fatrop_solve_past_its_deadline_falls_back_to_ipopt(monkeypatch):
    import optitraj
    from optitraj.methods.path_timing import jerk_fatrop, jerk_nlp
    from optitraj.spec.loader import parse_spec

    # a 3-joint spline path that fatrop solves when it has the time (tests/test_path_jerk_solvers.py)
    raw = {"name": "c", "kind": "path_min_time",
           "positions": [[0.0, -0.3, 0.0], [0.4, -0.1, 0.2], [0.8, 0.2, 0.1], [0.5, 0.5, -0.3]],
           "limits": {"velocity": 2.0, "acceleration": 4.0, "jerk": 20.0},
           "jerk_nlp_solver": "fatrop"}  # (the default, the banded interior point, has no deadline to miss)
    case = parse_spec({"name": "t", "cases": [raw]}).cases[0]
    monkeypatch.setattr(jerk_nlp, "_SOLVERS", {})
    monkeypatch.setattr(jerk_fatrop, "DEADLINE", (1e-4, 0.0))  # no real solve answers so fast
    r = optitraj.solve(case)
    assert any("no answer within" in f for f in r.solver_stats["nlp_fallback"]), r.solver_stats
    assert r.solver_stats["nlp_solver"] == "ipopt" and r.certified
    broken = [s for s in jerk_nlp._SOLVERS.values() if getattr(s, "broken", False)]
    assert broken  # the abandoned solver is marked and ...
    monkeypatch.setattr(jerk_fatrop, "DEADLINE", (60.0, 0.0))
    r2 = optitraj.solve(case)
    assert "nlp_fallback" not in r2.solver_stats and r2.solver_stats["nlp_solver"] == "fatrop"
    assert r2.certified  # ... a new one is built: fatrop answers when it has the time
    assert all(s not in jerk_nlp._SOLVERS.values() for s in broken)
