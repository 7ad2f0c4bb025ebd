"""The banded interior point of the jerk-limited path timing (``jerk_nlp_solver: ipm``).

Oracles: the NLP's own CasADi rows (``jerk_rows._piece_function``, an independent derivation of
the same rows), central finite differences of the hand-derived gradients and Hessian, the numpy
reference against the compiled kernels, fatrop's law on the same cases (an independent
interior-point code), the exact certificate of ``optitraj.solve``, and forced failures that
must hand over to fatrop.
"""

from __future__ import annotations

import numpy as np
import pytest

import optitraj
from optitraj.bench.suite import gen_path
from optitraj.methods.path_timing import jerk, jerk_ipm, jerk_ipm_rows
from optitraj.methods.path_timing.jerk_ipm_kernel import COMPILED
from optitraj.methods.path_timing.jerk_nlp import _bounds
from optitraj.methods.path_timing.jerk_rows import _piece_function
from optitraj.spec.loader import parse_spec


def bench_case(W: int, seed: int, **kw):
    raw = gen_path(W, np.random.default_rng(seed), 7, jerk=True)
    return parse_spec({"name": "x", "cases": [{**raw, "name": f"p{W}_{seed}", **kw}]}).cases[0]


def first_round(case):
    """(problem, solver arguments) of the first jerk round that ``optitraj.solve`` gives its NLP
    solver on ``case`` (also used by tests/test_path_jerk_speed.py)."""
    got = {}
    orig = jerk.nlp_round

    def spy(prob, rows, rnd, xk, factors, state, label):
        got.setdefault("prob", prob)
        got.setdefault("args", {"x0": xk, **_bounds(prob, rows, factors)})
        return orig(prob, rows, rnd, xk, factors, state, label)

    mp = pytest.MonkeyPatch()
    mp.setattr(jerk, "nlp_round", spy)
    try:
        optitraj.solve(case, "path_topp")
    finally:
        mp.undo()
    return got["prob"], got["args"]


@pytest.fixture(scope="module")
def nlp():
    """(problem, solver arguments) of the first jerk round of a 5-waypoint bench-like case."""
    prob, args = first_round(bench_case(5, 3))
    pb = jerk_ipm_rows.JerkData(prob.n, prob.P, prob.D, args["p"], args["lbg"], args["ubg"])
    z = args["x0"][jerk_ipm_rows.stage_index(prob.P)]
    return prob, args, pb, z


def test_rows_are_the_nlp_rows(nlp):
    prob, args, pb, z = nlp
    n, P, D = prob.n, prob.P, prob.D
    par, x = prob.par, args["x0"]
    cs, kn, w = par[:D * n * P].reshape((n, D * P), order="F"), par[D * n * P:D * n * P + P], par[D * n * P + P:]
    H, S, V, A, J = x[:P], x[P:2 * P + 1], x[2 * P + 1:3 * P + 2], x[3 * P + 2:4 * P + 3], x[4 * P + 3:]
    ref = np.array(_piece_function(n, D).map(P)(H, S[:-1], V[:-1], A[:-1], J, kn, cs, w)).T  # (P, rows)
    for compiled in (False, True) if COMPILED else (False,):
        rw = jerk_ipm_rows.Rows(pb, z, compiled=compiled)
        q = (1 - rw.dp) * pb.B  # the rows q (v, a at 4 points, j at 5)
        got = np.hstack([q[:, :4, :, 0].reshape(P, -1), q[:, :4, :, 1].reshape(P, -1),
                         q[:, :, :, 2].reshape(P, -1), rw.ds[:, 1:4]])
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-9 * np.abs(ref).max())
        s, v, a, h, j = (z[:5 * P].reshape(P, 5)[:, i] for i in range(5))
        nxt = np.vstack([z[5:5 * P].reshape(P - 1, 5)[:, :3], z[5 * P:]])
        F = np.stack([s + v * h + a * h**2 / 2 + j * h**3 / 6, v + a * h + j * h**2 / 2, a + j * h], 1)
        assert np.allclose(rw.e, nxt - F, atol=1e-12)


def test_gradient_and_hessian_against_finite_differences(nlp):
    prob, args, pb, z = nlp
    rng = np.random.default_rng(0)
    u = rng.standard_normal(jerk_ipm_rows.Rows(pb, z).dp.shape) * jerk_ipm_rows.MASK
    lS, yE = rng.standard_normal((pb.P, 5)), rng.standard_normal((pb.P, 3))

    def lag(x):  # sum u q - sum lS s' + yE . e
        r = jerk_ipm_rows.Rows(pb, x, derivs=False, compiled=False)
        return (u * (1 - r.dp)).sum() - (lS * jerk_ipm_rows.MASK_S * r.ds).sum() + (yE * r.e).sum()

    def grad(x):
        return jerk_ipm_rows.grad_rows(pb, jerk_ipm_rows.Rows(pb, x, compiled=False), u, lS, yE)

    eps = 1e-6 * np.maximum(1.0, np.abs(z))
    E = np.diag(eps)
    g_fd = np.array([(lag(z + E[i]) - lag(z - E[i])) / (2 * eps[i]) for i in range(pb.N)])
    assert np.abs(grad(z) - g_fd).max() <= 1e-7 * np.abs(g_fd).max()
    H_fd = np.array([(grad(z + E[i]) - grad(z - E[i])) / (2 * eps[i]) for i in range(pb.N)]).T
    # the Hessian block of the condensed matrix: all slacks huge (no J^T S J), node equations off
    big, fixed = np.full(u.shape, 1e300), np.zeros(pb.N, bool)
    lp, lm = np.maximum(u, 0), np.maximum(-u, 0)

    def band(lp, lm, lS, yE):
        return jerk_ipm_rows._condensed(pb, jerk_ipm_rows.Rows(pb, z, compiled=False), lp, lm, lS, yE, big, big,
                                        np.full((pb.P, 5), 1e300), np.zeros(pb.N), fixed, compiled=False)

    ab = band(lp, lm, lS, yE) - band(0 * lp, 0 * lm, 0 * lS, 0 * yE)
    Hd = np.zeros((pb.N, pb.N))
    for d in range(ab.shape[0]):
        i = np.arange(pb.N - d)
        Hd[i + d, i] = Hd[i, i + d] = ab[d, :pb.N - d]
    assert np.abs(Hd - H_fd).max() <= 1e-6 * np.abs(H_fd).max()
    # first-order change of the rows and node equations along a direction
    rw = jerk_ipm_rows.Rows(pb, z, compiled=False)
    dz = rng.standard_normal(pb.N) * eps
    dq, dsd, de = jerk_ipm_rows._jdz(pb, rw, dz)
    rp, rm = jerk_ipm_rows.Rows(pb, z + dz, compiled=False), jerk_ipm_rows.Rows(pb, z - dz, compiled=False)
    assert np.allclose((rm.dp - rp.dp) / 2 * jerk_ipm_rows.MASK, dq, atol=1e-6 * np.abs(dq).max())
    assert np.allclose((rp.e - rm.e) / 2, de, atol=1e-6 * np.abs(de).max())


@pytest.mark.skipif(not COMPILED, reason="numba absent or OPTITRAJ_NO_JIT set")
def test_compiled_newton_matrix_is_the_numpy_one(nlp):
    prob, args, pb, z = nlp
    rng = np.random.default_rng(1)
    sh = jerk_ipm_rows.Rows(pb, z).dp.shape
    lp, lm, sp, sm = rng.random(sh), rng.random(sh), rng.random(sh) + 0.1, rng.random(sh) + 0.1
    lS, sS, yE = rng.random((pb.P, 5)), rng.random((pb.P, 5)) + 0.1, rng.standard_normal((pb.P, 3))
    fixed = args["lbx"][jerk_ipm_rows.stage_index(pb.P)] == args["ubx"][jerk_ipm_rows.stage_index(pb.P)]
    dsum = rng.random(pb.N)
    got = [jerk_ipm_rows._condensed(pb, jerk_ipm_rows.Rows(pb, z, compiled=c), lp, lm, lS, yE, sp, sm, sS, dsum,
                                    fixed, compiled=c) for c in (True, False)]
    assert np.abs(got[0] - got[1]).max() <= 1e-12 * np.abs(got[1]).max()
    assert np.all(got[0][:, fixed] * (np.arange(8)[:, None] > 0) == 0) and np.all(got[0][0, fixed] == 1)


def test_ipm_solves_the_first_round_like_fatrop(nlp):
    prob, args, pb, z = nlp
    s = jerk_ipm.IpmSolver(prob.n, prob.P, prob.D)
    x = s(**args)["x"]
    assert s.stats()["success"], s.stats()
    from optitraj.methods.path_timing.jerk_nlp import _solver

    fat = _solver(prob.n, prob.P, D=prob.D, backend="fatrop")
    xf = np.asarray(fat(**args)["x"]).ravel()
    assert abs(x[:prob.P].sum() / xf[:prob.P].sum() - 1) < 5e-3


@pytest.mark.parametrize("W, seed", [(4, 11), (6, 12), (8, 13)])
def test_plan_agrees_with_fatrop_and_certifies(W, seed):
    r = {b: optitraj.solve(bench_case(W, seed, jerk_nlp_solver=b), "path_topp") for b in ("ipm", "fatrop")}
    st = r["ipm"].solver_stats
    assert st["nlp_solver"] == "ipm" and "nlp_fallback" not in st
    assert r["ipm"].certified and r["fatrop"].certified
    assert r["ipm"].verification.worst_ratio <= 1 + 1e-9
    # the same law up to the spread of local optima: never 0.5 % longer (at most 1 % shorter)
    assert 0.99 < r["ipm"].duration_s / r["fatrop"].duration_s < 1.005


def test_failure_hands_over_to_fatrop(monkeypatch):
    """An IPM that stops without converging (1 iteration) and one that raises: the round goes
    to fatrop, the fallback is recorded, the law certifies."""
    real = jerk_ipm.solve_ipm

    def broken(*a, **k):
        raise FloatingPointError("injected")

    for fake in (lambda *a, **k: real(*a, **{**k, "max_iter": 1}), broken):
        monkeypatch.setattr(jerk_ipm, "solve_ipm", fake)
        r = optitraj.solve(bench_case(4, 21), "path_topp")
        st = r.solver_stats
        assert st["nlp_solver"] == "fatrop" and any(f.startswith("round 1: ipm") for f in st["nlp_fallback"])
        assert r.certified


def test_cases_the_ipm_does_not_handle_go_to_fatrop():
    r = optitraj.solve(bench_case(4, 31, jerk_constraints="bernstein"), "path_topp")
    assert r.solver_stats["nlp_solver"] == "fatrop" and "nlp_fallback" not in r.solver_stats
    r = optitraj.solve(bench_case(4, 31, solver_options={"max_iter": 500}), "path_topp")
    assert r.solver_stats["nlp_solver"] == "fatrop"
    r = optitraj.solve(bench_case(4, 31, start_path_velocity=0.02, end_path_velocity=0.01), "path_topp")
    assert r.solver_stats["nlp_solver"] == "fatrop" and "nlp_fallback" not in r.solver_stats


def test_the_default_allocation_falls_back_to_coarser_pieces_where_the_ipm_fails(monkeypatch):
    """A 10-waypoint path (9 pieces): by default 7 time pieces on every path piece (63), the IPM
    alone. An IPM that fails on those 63 pieces only: the planner solves the coarse allocation
    (3 per piece, 6 on the first and last: 33) and says so; one that fails everywhere: the
    coarse allocation goes down the fallback chain to fatrop. Every law certifies. A case that
    names pieces_per_segment gets no second allocation."""
    base = optitraj.solve(bench_case(10, 21), "path_topp")
    assert base.metrics["time_pieces"] == 63 and "jerk_allocation_fallback" not in base.solver_stats
    assert base.solver_stats["nlp_solver"] == "ipm" and base.certified
    real = jerk_ipm.solve_ipm

    def fails_on(P):
        def fake(pb, *a, **k):
            if P is None or pb.P == P:
                raise FloatingPointError("injected")
            return real(pb, *a, **k)
        return fake

    monkeypatch.setattr(jerk_ipm, "solve_ipm", fails_on(63))
    r = optitraj.solve(bench_case(10, 21), "path_topp")
    st = r.solver_stats
    assert r.metrics["time_pieces"] == 33 and st["nlp_solver"] == "ipm" and r.certified
    assert st["jerk_allocation_fallback"].startswith("no law on 7 time pieces per path piece (ipm")
    assert "3 per piece, 6 on the first and last" in st["jerk_allocation_fallback"]
    assert r.duration_s >= base.duration_s * (1 - 5e-3)  # coarser pieces: no shorter law (to local optima)
    monkeypatch.setattr(jerk_ipm, "solve_ipm", fails_on(None))
    r = optitraj.solve(bench_case(10, 21), "path_topp")
    st = r.solver_stats
    assert r.metrics["time_pieces"] == 33 and st["nlp_solver"] == "fatrop" and r.certified
    assert "jerk_allocation_fallback" in st and any(f.startswith("round 1: ipm") for f in st["nlp_fallback"])
    r = optitraj.solve(bench_case(10, 21, pieces_per_segment=7), "path_topp")
    st = r.solver_stats
    assert r.metrics["time_pieces"] == 63 and st["nlp_solver"] == "fatrop" and "jerk_allocation_fallback" not in st
