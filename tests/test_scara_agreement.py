"""Paper 003's closed-form minimum time agrees with paper 000's CasADi/IPOPT formulation (and
the exact fast path) on the same synchronized rest-to-rest quintic."""

import numpy as np
import pytest

import optitraj as ot

ROOT = __import__("pathlib").Path(__file__).parent.parent


def test_closed_form_equals_ipopt_and_fast_path():
    scara = ot.load_spec(ROOT / "problems" / "scara_lab.yaml").case("p2p_min_time")
    closed = ot.solve(scara)
    assert closed.certified
    d = np.pi / 180
    q0, qf = np.array([100.0, 100.0]) * d, np.array([6.0, 60.0]) * d
    case = ot.parse_spec({"name": "s", "cases": [{
        "name": "s", "kind": "min_time_p2p",
        "start": [[q0[0], 0, 0], [q0[1], 0, 0]], "end": [[qf[0], 0, 0], [qf[1], 0, 0]],
        "limits": {"velocity": [50 * d, 40 * d], "acceleration": [100 * d, 60 * d]}}]}).cases[0]
    for planner in ("min_time_ipopt", "min_time_fast"):
        r = ot.solve(case, planner)
        assert r.certified, r.message
        assert r.duration_s == pytest.approx(closed.duration_s, abs=1e-6)
    # the closed form: joint 1 velocity binds, 15/8 * 94 deg / 50 deg/s
    assert closed.duration_s == pytest.approx(15 / 8 * 94 / 50, rel=1e-12)
