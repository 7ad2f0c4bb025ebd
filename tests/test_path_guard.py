"""The wall-clock guard of the fatrop solves (a forked child, killed at its deadline).

Oracles: a call that sleeps past its deadline (must come back as NoAnswer in about that time,
the child gone), a value and an exception carried back from the child, and a paper-004 Bezier
plan on which fatrop's restoration phase never returns (measured: no output after iteration
88r): the guarded solve must fall back to IPOPT and certify.
"""

from __future__ import annotations

import os
import time

import pytest

import optitraj
from optitraj.methods.path_timing import guard
from optitraj.spec.loader import parse_spec

pytestmark = pytest.mark.skipif(not guard.available(), reason="the guard forks (Linux only)")

# plan 10 of benchmarks/bench_bezier.py's complete replanning states (random_states(20, seed=3))
BEZ = [[0.11013086551867135, 0.02833713527597581, 0.037481081650236],
       [0.12800528051714827, 0.10041525350397099, 0.031854726272157755],
       [0.17119909076785123, -0.2765625741683395, -0.18747319009745128],
       [0.17119909076785123, -0.2765625741683395, -0.18747319009745128]]


def test_value_and_exception_come_back_from_the_child():
    assert guard.call_with_timeout(lambda: {"x": [1.0, 2.0], "pid": os.getpid()}, 5.0)["x"] == [1.0, 2.0]
    assert guard.call_with_timeout(os.getpid, 5.0) != os.getpid()  # it did run in a child

    def boom():
        raise ValueError("bad input 42")

    with pytest.raises(RuntimeError, match="ValueError: bad input 42"):
        guard.call_with_timeout(boom, 5.0)


def _children() -> set[int]:
    out: set[int] = set()
    for task in os.listdir("/proc/self/task"):
        with open(f"/proc/self/task/{task}/children") as f:
            out |= {int(x) for x in f.read().split()}
    return out


def test_a_call_past_its_deadline_is_killed():
    before = _children()
    t = time.perf_counter()
    with pytest.raises(guard.NoAnswer, match="no answer within 0.3 s"):
        guard.call_with_timeout(lambda: time.sleep(30), 0.3)
    assert time.perf_counter() - t < 5.0
    assert _children() == before  # killed and reaped: no child (or zombie) left behind


def test_a_fatrop_solve_that_never_returns_falls_back_to_ipopt():
    raw = {"name": "bez", "kind": "path_min_time", "units": "m", "bezier": BEZ,
           "start_path_velocity": 0.6349206349206351, "end_path_velocity": 0.0,
           "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0}}
    c = parse_spec({"name": "t", "cases": [raw]}).cases[0]
    t = time.perf_counter()
    r = optitraj.solve(c)
    assert time.perf_counter() - t < 60
    fb = r.solver_stats.get("nlp_fallback", [])
    assert any("no answer within" in f for f in fb), fb
    assert r.solver_stats["nlp_solver"] == "ipopt"
    assert r.certified
