"""The wall-clock guard of the fatrop solves (a daemon thread and a deadline).

Oracles: a call that sleeps past its deadline (must come back as NoAnswer in about that time),
a value and an exception carried back from the thread, and a paper-004 Bezier plan on which
fatrop's restoration phase never returns (measured: no output after iteration 88r): the guarded
solve must fall back to IPOPT and certify. That one runs in its own interpreter: the abandoned
solve keeps a core busy until its process exits, which must not be this test session.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time

import pytest

from optitraj.methods.path_timing import guard

# plan 10 of benchmarks/bench_bezier.py's complete replanning states (random_states(20, seed=3))
BEZ = [[0.11013086551867135, 0.02833713527597581, 0.037481081650236],
       [0.12800528051714827, 0.10041525350397099, 0.031854726272157755],
       [0.17119909076785123, -0.2765625741683395, -0.18747319009745128],
       [0.17119909076785123, -0.2765625741683395, -0.18747319009745128]]


def test_value_and_exception_come_back_from_the_thread():
    assert guard.call_with_timeout(lambda: {"x": [1.0, 2.0]}, 5.0)["x"] == [1.0, 2.0]
    assert guard.call_with_timeout(threading.get_ident, 5.0) != threading.get_ident()

    def boom():
        raise ValueError("bad input 42")

    with pytest.raises(ValueError, match="bad input 42"):
        guard.call_with_timeout(boom, 5.0)


def test_a_call_past_its_deadline_is_abandoned_in_time():
    t = time.perf_counter()
    with pytest.raises(guard.NoAnswer, match="no answer within 0.3 s"):
        guard.call_with_timeout(lambda: time.sleep(3), 0.3)
    assert time.perf_counter() - t < 2.0


SCRIPT = """
import json, sys, time
import optitraj
from optitraj.spec.loader import parse_spec
raw = json.loads(sys.argv[1])
c = parse_spec({"name": "t", "cases": [raw]}).cases[0]
t = time.perf_counter()
r = optitraj.solve(c)
from optitraj.methods.path_timing import guard
nice = []
for tid in guard.ABANDONED:  # field 19 of /proc/<pid>/task/<tid>/stat: the thread's nice value
    with open(f"/proc/self/task/{tid}/stat") as f:
        nice.append(int(f.read().rsplit(")", 1)[1].split()[16]))
print(json.dumps({"s": time.perf_counter() - t, "certified": r.certified,
                  "fallback": r.solver_stats.get("nlp_fallback", []),
                  "nlp": r.solver_stats.get("nlp_solver"), "nice": nice}), flush=True)
import os
os._exit(0)  # the abandoned solve's thread would keep the interpreter busy at shutdown
"""


def test_a_fatrop_solve_that_never_returns_falls_back_to_ipopt():
    raw = {"name": "bez", "kind": "path_min_time", "units": "m", "bezier": BEZ,
           "start_path_velocity": 0.6349206349206351, "end_path_velocity": 0.0,
           "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0}}
    out = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps(raw)], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert any("no answer within" in f for f in r["fallback"]), r
    assert r["nlp"] == "ipopt" and r["certified"]
    assert r["s"] < 60
    # the abandoned solve's thread is still alive, at the weakest priority
    assert r["nice"] and all(x == 19 for x in r["nice"]), r
