"""The jerk-limited path timing solved by fatrop (stage-ordered NLP) and by IPOPT.

Oracles: the stage permutation checked against the layout it claims (index arithmetic), the
two solvers' durations on the same case (independent interior-point codes), scipy PPoly root
finding of the composed motion's jerk (not the planner's own peak finder), and a forced fatrop
failure that must be reported and repaired by the IPOPT fallback.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PPoly

import optitraj
from optitraj.methods.path_timing import jerk_nlp as jerk_mod
from optitraj.methods.path_timing.exact import compose
from optitraj.methods.path_timing.jerk_fatrop import StageSolver
from optitraj.methods.path_timing.jerk_rows import TAU, TAU_SPEED, TAU_STATE, _piece_function
from optitraj.spec.loader import parse_spec

Q = [[0.0, -0.3, 0.0], [0.4, -0.1, 0.2], [0.8, 0.2, 0.1], [0.5, 0.5, -0.3]]
LIM = {"velocity": 2.0, "acceleration": 4.0, "jerk": 20.0}


def case(**kw):
    base = {"name": "c", "kind": "path_min_time", "positions": Q, "limits": LIM}
    base.update(kw)
    return parse_spec({"name": "t", "cases": [base]}).cases[0]


def scipy_jerk_peak(traj) -> float:
    """Max |q'''| per the exact piecewise polynomial, by scipy's roots of q''''."""
    c = np.asarray(traj.coeffs)[:, :, ::-1]  # descending powers
    pp = PPoly(np.transpose(c, (2, 0, 1)), traj.breaks)
    jerk = pp.derivative(3)
    worst = 0.0
    for j in range(c.shape[1]):
        one = PPoly(jerk.c[:, :, j], jerk.x)
        cand = np.concatenate([jerk.x, one.derivative().roots(extrapolate=False)])
        worst = max(worst, float(np.max(np.abs(one(cand)))))
    return worst


@pytest.fixture(scope="module")
def both():
    return {b: optitraj.solve(case(jerk_nlp_solver=b)) for b in ("fatrop", "ipopt")}


@pytest.mark.parametrize("n, D", [(7, 4), (3, 6), (2, 8)])
def test_collocated_rows_are_the_composed_motion_at_the_collocation_points(n, D):
    """The rows (written on a basis the joints share) against the exactly composed motion
    ``p(s(t))`` differentiated by numpy at the same instants, for several path degrees."""
    rng = np.random.default_rng(10 * n + D)
    h, s0, v0, a0, j, kn = 0.7, 0.3, 0.5, -0.2, 1.1, 0.1
    c = rng.normal(size=(n, D))
    w = 1 / 0.8  # 1 / the path piece's length
    got = np.array(_piece_function(n, D)(h, s0, v0, a0, j, kn, c, w)).ravel()
    tr = compose(c[None], np.array([kn, 2.0]), np.array([0]), np.array([[s0, v0, a0 / 2, j / 6]]),
                 np.array([0.0, h]))
    poly = [np.polynomial.Polynomial(tr.coeffs[0, i]) for i in range(n)]

    def at(order, taus):  # (points, joints), point-major as the rows are
        return np.array([[p.deriv(order)(th * h) for p in poly] for th in taus]).ravel()

    sd = [v0 + a0 * th * h + j * (th * h) ** 2 / 2 for th in TAU_SPEED]
    ref = np.concatenate([at(1, TAU_STATE), at(2, TAU_STATE), at(3, TAU), sd])
    assert got.shape == ref.shape
    assert np.allclose(got, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_stage_permutation_matches_the_layout():
    P, n = 4, 2
    st = StageSolver(_piece_function(n), n, P, 4, {"expand": True, "print_time": False,
                                                     "fatrop.print_level": 0})
    assert sorted(st._ix) == list(range(5 * P + 3))
    assert sorted(st._ig) == list(range(len(st._ig)))
    # a vector in jerk.py's layout [h, s, v, a, j], each entry labelled by (name, index)
    lab = ([("h", k) for k in range(P)] + [("s", k) for k in range(P + 1)]
           + [("v", k) for k in range(P + 1)] + [("a", k) for k in range(P + 1)]
           + [("j", k) for k in range(P)])
    stage = [lab[i] for i in st._ix]
    for k in range(P):
        assert stage[5 * k: 5 * k + 5] == [("s", k), ("v", k), ("a", k), ("h", k), ("j", k)]
    assert stage[5 * P:] == [("s", P), ("v", P), ("a", P)]


def test_fatrop_and_ipopt_agree_and_certify(both):
    f, i = both["fatrop"], both["ipopt"]
    for r in (f, i):
        assert r.certified and r.status.value == "optimal"
        assert scipy_jerk_peak(r.trajectory) <= LIM["jerk"] * (1 + 1e-9)
    assert f.solver_stats["nlp_solver"] == "fatrop" and i.solver_stats["nlp_solver"] == "ipopt"
    # two local solvers of the same NLP: durations within a few per cent (measured: 0.6 %)
    assert f.duration_s == pytest.approx(i.duration_s, rel=0.03)


def test_fatrop_failure_falls_back_to_ipopt(monkeypatch):
    monkeypatch.setitem(jerk_mod.FATROP_OPTS, "fatrop.max_iter", 2)  # fatrop cannot converge
    monkeypatch.setattr(jerk_mod, "_SOLVERS", {})
    r = optitraj.solve(case(jerk_nlp_solver="fatrop"))  # (the default interior point: not fatrop)
    assert r.solver_stats["nlp_fallback"][0].startswith("round 1: fatrop")
    assert r.solver_stats["nlp_solver"] == "ipopt"
    assert r.certified and scipy_jerk_peak(r.trajectory) <= LIM["jerk"] * (1 + 1e-9)


def _consistent_law(rng, P):
    """A law that meets the node equations exactly (forward integration), in jerk.py's layout."""
    h = rng.uniform(0.1, 0.5, P)
    j = rng.uniform(-2, 2, P)
    s, v, a = [0.0], [0.0], [0.0]
    for k in range(P):
        s.append(s[-1] + v[-1] * h[k] + a[-1] * h[k] ** 2 / 2 + j[k] * h[k] ** 3 / 6)
        v.append(v[-1] + a[-1] * h[k] + j[k] * h[k] ** 2 / 2)
        a.append(a[-1] + j[k] * h[k])
    return np.concatenate([h, s, v, a, j])


def test_exact_law_meets_node_equations_and_is_a_minimal_correction():
    from optitraj.methods.path_timing.exact import exact_law

    rng = np.random.default_rng(3)
    P = 6
    x = _consistent_law(rng, P)
    lbx, ubx = np.full(x.size, -np.inf), np.full(x.size, np.inf)
    pins = [P, P + 3, 2 * P + 1]  # s at nodes 0 and 3, s' at node 0 (consistent with x)
    lbx[pins] = ubx[pins] = x[pins]
    noisy = x.copy()
    noisy[P:] += 1e-6 * rng.standard_normal(x.size - P)
    y, dz = exact_law(noisy, P, lbx, ubx)
    h, s, v, a, j = y[:P], y[P:2 * P + 1], y[2 * P + 1:3 * P + 2], y[3 * P + 2:4 * P + 3], y[4 * P + 3:]
    assert np.allclose(y[:P], x[:P], rtol=0, atol=0)  # durations untouched
    assert np.abs(s[1:] - (s[:-1] + v[:-1] * h + a[:-1] * h**2 / 2 + j * h**3 / 6)).max() < 1e-14
    assert np.abs(v[1:] - (v[:-1] + a[:-1] * h + j * h**2 / 2)).max() < 1e-14
    assert np.abs(a[1:] - (a[:-1] + j * h)).max() < 1e-14
    assert np.array_equal(y[pins], x[pins])
    # minimum-norm: no larger than the distance to the consistent law we perturbed
    assert np.linalg.norm(dz) <= np.linalg.norm(noisy[P:] - x[P:]) * (1 + 1e-9)


def test_exact_law_refuses_impossible_pins():
    from optitraj.methods.path_timing.exact import exact_law

    rng = np.random.default_rng(4)
    P = 2
    x = _consistent_law(rng, P)
    lbx, ubx = np.full(x.size, -np.inf), np.full(x.size, np.inf)
    idx = np.arange(P, x.size - P)  # every node state pinned, to values no law reaches
    lbx[idx] = ubx[idx] = x[idx] + 0.1 * np.arange(idx.size)
    with pytest.raises(ValueError, match="node equations"):
        exact_law(x, P, lbx, ubx)


def test_solver_options_reach_fatrop_and_a_bad_option_is_named():
    # fatrop stopped after 3 iterations fails, so the IPOPT fallback (its own defaults) solves
    r = optitraj.solve(case(solver_options={"max_iter": 3}))
    assert r.certified
    assert any("fatrop" in f for f in r.solver_stats["nlp_fallback"])
    bad = optitraj.solve(case(solver_options={"not_an_option": 1}))
    assert bad.status.value == "invalid" and bad.trajectory is None
    assert "solver_options: fatrop rejected an option" in bad.message
    assert "not_an_option" in bad.message
    # an ipopt.* name is for the IPOPT solver only: with fatrop chosen it changes nothing
    same = optitraj.solve(case(solver_options={"ipopt.max_iter": 3}))
    assert same.certified and "nlp_fallback" not in same.solver_stats


def test_time_limit_skips_the_re_solves_and_is_reported():
    r = optitraj.solve(case(time_limit_s=1e-6))
    assert r.solver_stats["jerk_rounds"] == 1
    assert "time limit of 1e-06 s reached after 1 solve(s)" in r.message
    assert r.certified  # at rest at both ends: the exact slow-down still certifies
    free = optitraj.solve(case(solver_options={"max_iter": 50}, limits={"velocity": 2.0, "acceleration": 4.0}))
    assert "solver_options / time_limit_s not used: without a jerk limit" in free.message
