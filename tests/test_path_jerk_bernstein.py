"""Jerk-limited path timing with the limits on Bernstein coefficients (by construction).

Oracles: the rows of the NLP against the Bernstein coefficients of the exactly composed motion
computed independently (``exact.compose`` + ``curves.bernstein.bernstein_matrix``), the convex
hull property checked against scipy's roots of the composed motion, and a paper-004 Bezier plan
with moving ends whose collocated law stays uncertified (so the rescue has work to do).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PPoly

import optitraj
from optitraj.curves.bernstein import bernstein_matrix
from optitraj.methods.path_timing.exact import compose
from optitraj.methods.path_timing.jerk_rows import _bernstein_piece_function, row_counts
from optitraj.spec.loader import parse_spec

Q = [[0.0, -0.3, 0.0], [0.4, -0.1, 0.2], [0.8, 0.2, 0.1], [0.5, 0.5, -0.3]]
LIM = {"velocity": 2.0, "acceleration": 4.0, "jerk": 20.0}
# plan 7 of benchmarks/bench_bezier.py's complete replanning (seed 3): both ends moving; the
# collocated law's back-off re-solves left an acceleration excess of 1.0065x (measured)
BEZ = [[0.038951, 0.278889, -0.299311], [0.036218, 0.25964, -0.239998],
       [-0.335691, -0.148811, 0.142576], [-0.275791, -0.075189, 0.181839]]
BEZ_SPEED = 0.634921


def case(**kw):
    base = {"name": "c", "kind": "path_min_time", "positions": Q, "limits": LIM}
    base.update(kw)
    return parse_spec({"name": "t", "cases": [base]}).cases[0]


def peaks_scipy(traj) -> list[np.ndarray]:
    """Max |q^(k)| per joint, k = 1..3, by scipy's roots of q^(k+1) on the exact pieces."""
    c = np.asarray(traj.coeffs)[:, :, ::-1]
    pp = PPoly(np.transpose(c, (2, 0, 1)), traj.breaks)
    out = []
    for k in (1, 2, 3):
        d = pp.derivative(k)
        row = []
        for j in range(c.shape[1]):
            one = PPoly(d.c[:, :, j], d.x)
            cand = np.concatenate([d.x, one.derivative().roots(extrapolate=False)])
            row.append(float(np.max(np.abs(one(cand)))))
        out.append(np.array(row))
    return out


@pytest.mark.parametrize("D", [4, 6])
def test_rows_are_the_bernstein_coefficients_of_the_composed_motion(D):
    rng = np.random.default_rng(D)
    n = 3
    f = _bernstein_piece_function(n, D)
    h, s0, v0, a0, j, kn = 0.7, 0.3, 0.5, -0.2, 1.1, 0.1
    c = rng.normal(size=(n, D))
    got = np.array(f(h, s0, v0, a0, j, kn, c, 1 / 0.8)).ravel()
    tr = compose(c[None], np.array([kn, 2.0]), np.array([0]), np.array([[s0, v0, a0 / 2, j / 6]]),
                 np.array([0.0, h]))
    cu = tr.coeffs[0] * h ** np.arange(tr.coeffs.shape[2])  # normalized time on [0, 1]
    deg = cu.shape[1] - 1
    ref = []
    for order in (1, 2, 3):
        b = bernstein_matrix(deg, order, 1) @ cu.T / h**order  # (R, n)
        ref.append((b[:-1] if order < 3 else b).ravel())
    nv, na, nj, nsp, _ = row_counts(D, False, "bernstein")
    assert got.size == (nv + na + nj) * n + nsp
    assert np.allclose(got[:-1], np.concatenate(ref), rtol=1e-12, atol=1e-12)
    assert got[-1] == pytest.approx(v0 + a0 * h / 2)  # middle coefficient of s'(t)


def test_bernstein_law_is_certified_in_one_solve_without_a_slow_down():
    r = optitraj.solve(case(jerk_constraints="bernstein"))
    assert r.certified
    assert r.solver_stats["jerk_constraints"] == "bernstein"
    assert r.solver_stats["jerk_rounds"] == 1
    assert r.metrics["time_stretch"] == 1.0
    pk = peaks_scipy(r.trajectory)
    for p, lim in zip(pk, (2.0, 4.0, 20.0)):
        assert p.max() <= lim * (1 + 1e-9)
    # the hull bound is conservative but the law still uses its limits (none is slack)
    assert max(p.max() / lim for p, lim in zip(pk, (2.0, 4.0, 20.0))) > 0.95
    # against the collocated formulation on the same case: both are local optima of the same
    # problem (one with a conservative constraint): within 10 % of each other
    r0 = optitraj.solve(case())
    assert r0.certified and abs(r.duration_s / r0.duration_s - 1) < 0.10


def test_moving_ends_uncertified_collocation_is_rescued_by_bernstein_rows():
    # 3 time pieces (the default before short paths got 6): the collocated law is then not
    # certified and the Bernstein rows rescue it (with 6 it certifies at once, ~10 % shorter)
    raw = {"name": "bez", "kind": "path_min_time", "units": "m", "bezier": BEZ,
           "start_path_velocity": BEZ_SPEED, "end_path_velocity": BEZ_SPEED,
           "pieces_per_segment": 3, "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0}}
    c = parse_spec({"name": "t", "cases": [raw]}).cases[0]
    r = optitraj.solve(c)
    assert r.solver_stats.get("bernstein_rescue") == "certified"
    assert r.certified
    assert r.metrics["time_stretch"] == 1.0  # no slow-down: the ends move
    pk = peaks_scipy(r.trajectory)
    for p, lim in zip(pk, (1.0, 2.0, 10.0)):
        assert p.max() <= lim * (1 + 1e-9)
    # the end path speeds are those asked for (the rescue does not trade them away)
    v = r.trajectory(np.array([0.0, r.trajectory.tf]), 1)
    B = np.asarray(BEZ)
    assert np.allclose(v[0], 3 * (B[1] - B[0]) * BEZ_SPEED, atol=1e-9)
    assert np.allclose(v[1], 3 * (B[3] - B[2]) * BEZ_SPEED, atol=1e-9)


def test_a_failed_bernstein_nlp_falls_back_to_the_collocated_law(monkeypatch):
    """When the NLP with Bernstein rows finds no law (measured: the Panda path, IPOPT at its
    iteration limit), the collocated law answers, certified, and both the record and the
    message say so. The failure is forced on the Bernstein rounds only (the solvers are real)."""
    from optitraj.methods.path_timing import jerk

    real = jerk._rounds

    def rounds(prob, rows, *a, **k):
        if rows == "bernstein":
            return None, [np.ones((prob.P, prob.n)) for _ in prob.lims], {
                **a[-1], "nlp_solver": "fatrop", "ipopt_status": "forced failure"}
        return real(prob, rows, *a, **k)

    monkeypatch.setattr(jerk, "_rounds", rounds)
    r = optitraj.solve(case(jerk_constraints="bernstein"))
    assert r.status.value == "optimal" and r.certified
    st = r.solver_stats
    assert st["jerk_constraints"] == "collocation"
    assert st["bernstein_fallback"] == ("the NLP with Bernstein rows failed (fatrop forced failure): "
                                        "collocated rows instead")
    assert "jerk_constraints: bernstein: the NLP with Bernstein rows failed" in r.message
