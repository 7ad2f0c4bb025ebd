"""The cheaper jerk law (issue 28, session 5): the same arithmetic in fewer passes.

Oracles: the numpy expressions each compiled pass of :mod:`.jerk_ipm_loop` replaces (element-wise
results equal to the bit, sums to round-off), ``np.add.at`` for the stage-order scatter, a dense
minimum-norm least-squares solve (numpy's ``lstsq``) for the exact node repair, and the interior
point's own numpy path (``COMPILED`` off) on a whole first round.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_path_jerk_ipm import bench_case, first_round

from optitraj.methods.path_timing import jerk_ipm, jerk_ipm_rows
from optitraj.methods.path_timing import jerk_ipm_loop as loop
from optitraj.methods.path_timing.exact import exact_law


def _arrays(seed: int, n: int = 600, m: int = 130):
    rng = np.random.default_rng(seed)
    pos = [rng.random(n) + 0.05 for _ in range(6)]  # lp, sp, lm, sm, and two row values
    mk = (rng.random(n) < 0.8).astype(float)
    mkS = (rng.random(m) < 0.6).astype(float)
    sS, lS, ds = rng.random(m) + 0.05, rng.random(m), rng.standard_normal(m)
    return rng, pos, mk, mkS, sS, lS, ds


@pytest.mark.parametrize("seed", [0, 1])
def test_the_compiled_passes_are_the_numpy_expressions(seed):
    rng, (lp, sp, lm, sm, dp, dm), mk, mkS, sS, lS, ds = _arrays(seed)
    rp, rm, rS, viol, gap = loop.residuals(sp, dp, sm, dm, sS, ds, lp, lm, lS, mk, mkS)
    assert np.array_equal(rp, sp - dp) and np.array_equal(rm, sm - dm) and np.array_equal(rS, sS - ds)
    assert viol == max((np.abs(rp) * mk).max(), (np.abs(rm) * mk).max(), (np.abs(rS) * mkS).max())
    want = ((lp * sp + lm * sm) * mk).sum() + (lS * sS * mkS).sum()
    assert gap == pytest.approx(want, rel=1e-13)
    mu = 0.3
    assert loop.centrality(lp, sp, lm, sm, mk, mu) == max((np.abs(lp * sp - mu) * mk).max(),
                                                         (np.abs(lm * sm - mu) * mk).max())
    u, um, w = loop.weights(lp, lm, sp, sm, mk)
    assert np.array_equal(u, lp - lm) and np.array_equal(um, (lp - lm) * mk)
    assert np.array_equal(w, (lp / sp + lm / sm) * mk)
    t = 1e-3
    uv, vs = loop.newton_weights(t, lp, rp, sp, lm, rm, sm, lS, rS, sS, mk, mkS)
    assert np.array_equal(uv, ((t + lp * rp) / sp - (t + lm * rm) / sm) * mk)
    assert np.array_equal(vs, (t + lS * rS) / sS * mkS)
    dsp, dsm, dsS = rng.standard_normal(sp.size), rng.standard_normal(sp.size), rng.standard_normal(sS.size)
    want = (dsp / sp * mk).sum() + (dsm / sm * mk).sum() + (dsS / sS * mkS).sum()
    assert loop.barrier_slope(dsp, sp, dsm, sm, dsS, sS, mk, mkS) == pytest.approx(want, rel=1e-12, abs=1e-12)
    assert np.array_equal(loop.moved(sp, dsp, 0.37), sp + 0.37 * dsp)
    got = loop.multiplier(lp, dsp, sp, 0.8, t, 1e2)  # a small kappa: both clip sides are hit
    want = np.clip(lp + 0.8 * dsp, t / (1e2 * sp), 1e2 * t / sp)
    assert np.array_equal(got, want) and np.any(got != lp + 0.8 * dsp)


def test_the_stage_order_scatter_is_np_add_at():
    rng = np.random.default_rng(3)

    class Pb:
        P, N = 7, 5 * 7 + 3

    loc = rng.standard_normal((Pb.P, 8))
    want = np.zeros(Pb.N)
    np.add.at(want, (5 * np.arange(Pb.P)[:, None] + np.arange(8)[None, :]).ravel(), loc.ravel())
    assert np.array_equal(jerk_ipm_rows._scatter(Pb, loc), want)


def test_the_exact_repair_is_the_minimum_norm_correction():
    _check_exact_repair(h_tiny=None, rel=1e-10)


def test_the_exact_repair_meets_nearly_dependent_rows():
    # a piece of 1e-6 s between two pinned path positions (as on paper 001's door path): the
    # rows' condition number is ~2e8, the banded normal equations lose their accuracy there and
    # the KKT solve takes over; the oracle itself is good to ~cond x eps relative
    _check_exact_repair(h_tiny=1e-6, rel=1e-7)


def _check_exact_repair(h_tiny, rel):
    rng = np.random.default_rng(4)
    P = 6
    h = rng.random(P) + 0.2
    x = np.concatenate([h, rng.random(4 * P + 3)])
    lbx, ubx = np.full(x.size, -np.inf), np.full(x.size, np.inf)
    for i in (P, 2 * P, 2 * P + 1, 3 * P + 1, 3 * P + 2, 4 * P + 2):  # pins: s ends, s' and s'' ends
        lbx[i] = ubx[i] = rng.random()
    if h_tiny is not None:  # piece 2 tiny, the path position pinned at both of its ends
        h[2] = x[2] = h_tiny
        lbx[P + 2] = ubx[P + 2] = 0.3
        lbx[P + 3] = ubx[P + 3] = 0.3 + 1e-7
    got, dz = exact_law(x, P, lbx, ubx)
    # oracle: the same linear equations written densely, numpy's minimum-norm least squares
    nz = 4 * P + 3
    rows = []
    for k in range(P):
        r = np.zeros((3, nz))
        iS, iV, iA, iJ = k, P + 1 + k, 2 * P + 2 + k, 3 * P + 3 + k
        r[0, [iS + 1, iS, iV, iA, iJ]] = [1, -1, -h[k], -h[k] ** 2 / 2, -h[k] ** 3 / 6]
        r[1, [iV + 1, iV, iA, iJ]] = [1, -1, -h[k], -h[k] ** 2 / 2]
        r[2, [iA + 1, iA, iJ]] = [1, -1, -h[k]]
        rows.append(r)
    pinned = np.flatnonzero(lbx[P:] == ubx[P:])
    A = np.vstack([np.vstack([rows[k][j] for k in range(P)]) for j in range(3)] + [np.eye(nz)[pinned]])
    b = np.concatenate([np.zeros(3 * P), lbx[P:][pinned]])
    want = np.linalg.lstsq(A, b - A @ x[P:], rcond=None)[0]
    assert np.abs(dz - want).max() <= rel * max(1.0, np.abs(want).max())
    assert np.abs(A @ got[P:] - b).max() <= 1e-12
    assert np.array_equal(got[:P], h)


def test_the_compiled_loop_takes_the_numpy_loops_iterates(monkeypatch):
    """A whole first round with the compiled passes and with the numpy expressions: the same
    iterations and the same law (the passes change nothing but the order of two sums)."""
    prob, args = first_round(bench_case(6, 12))
    runs = []
    monkeypatch.setattr(jerk_ipm, "FUSED", False)  # (the passes inside the Python loop; the fused
    for compiled in (True, False):                 # loop: tests/test_path_jerk_fused.py)
        monkeypatch.setattr(jerk_ipm, "COMPILED", compiled)
        s = jerk_ipm.IpmSolver(prob.n, prob.P, prob.D)
        x = s(**args)["x"]
        runs.append((x, s.stats()))
    (x1, st1), (x0, st0) = runs
    assert st1["success"] and st0["success"]
    assert st1["iter_count"] == st0["iter_count"]
    assert x1[:prob.P].sum() == pytest.approx(x0[:prob.P].sum(), rel=1e-9)
    assert np.abs(x1 - x0).max() <= 1e-8 * max(1.0, np.abs(x0).max())


@pytest.mark.parametrize("seed", [5, 6])
def test_the_direct_highs_call_is_linprogs_solve(seed):
    """The LP steps' HiGHS call gives linprog's own answer to the bit (and does not fall back)."""
    import scipy.sparse as sps
    from scipy.optimize import linprog

    from optitraj.methods.path_timing.jerk_lp import highs_lp

    rng = np.random.default_rng(seed)
    n, mu, me = 60, 80, 20
    x0 = rng.uniform(-0.5, 0.5, n)
    A_ub = sps.random(mu, n, density=0.1, random_state=seed, format="csr")
    A_eq = sps.random(me, n, density=0.15, random_state=seed + 1, format="csr")
    b_ub, b_eq = A_ub @ x0 + rng.random(mu), A_eq @ x0
    bounds = np.stack([np.full(n, -1.0), np.where(rng.random(n) < 0.2, np.inf, 1.0)], axis=1)
    c = rng.standard_normal(n)
    want = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs-ds",
                   options={"presolve": False, "simplex_dual_edge_weight_strategy": "devex"})  # (jerk_highs.EDGE_WEIGHT)
    got = highs_lp(c, A_ub, b_ub, A_eq, b_eq, bounds)
    assert want.status == 0 and np.array_equal(got, want.x)
    # an infeasible LP: no answer (linprog says so too)
    bad = highs_lp(c, A_ub, b_ub, sps.vstack([A_eq, A_eq[:1]]), np.append(b_eq, b_eq[0] + 1.0), bounds)
    assert bad is None


def test_the_row_jacobian_through_casadis_buffer_is_the_plain_call():
    """The LP steps' rows and Jacobian, evaluated into numpy buffers: the plain CasADi call's
    numbers to the bit, call after call (the buffers are reused)."""
    from optitraj.methods.path_timing import jerk_lp

    n, D, P = 3, 4, 5
    ev = jerk_lp._piece_jacobian(n, D, P)
    assert ev.buf is not None  # the fast path is the one in use
    rng = np.random.default_rng(8)
    for _ in range(2):
        args = [rng.uniform(0.2, 1.0, (1, P)) for _ in range(5)] + [rng.uniform(0, 0.5, (1, P)),
                                                                   rng.normal(size=(n, D * P)),
                                                                   rng.uniform(1, 3, (1, P))]
        got = ev(*args)
        want = [np.asarray(x) for x in ev.f(*args)]
        assert all(g.shape == w.shape and np.array_equal(g, w) for g, w in zip(got, want))


def test_the_kept_basis_is_highs_own_basis(monkeypatch):
    """The LP steps' warm basis, rebuilt from the basic variables and the solution
    (:meth:`.jerk_highs.Basis.keep`), is HiGHS's own ``getBasis()``, status for status, on
    every LP of a bench path's round and on an LP with fixed, free and one-sided columns."""
    import scipy.sparse as sps

    import optitraj
    from optitraj.methods.path_timing import jerk_highs

    seen = []
    orig = jerk_highs.Basis.keep

    def spy(self, solver, keys, model, sol):
        orig(self, solver, keys, model, sol)
        b = solver.getBasis()
        seen.append((np.array_equal(self.cols, [int(v) for v in b.col_status]),
                     np.array_equal(self.rows, [int(v) for v in b.row_status])))

    monkeypatch.setattr(jerk_highs.Basis, "keep", spy)
    r = optitraj.solve(bench_case(8, 3), "path_topp")
    assert r.certified and len(seen) >= 2 and all(a and b for a, b in seen)
    rng = np.random.default_rng(4)
    n, mu, me = 50, 70, 15
    x0 = rng.uniform(-0.5, 0.5, n)
    A_ub = sps.random(mu, n, density=0.15, random_state=4, format="csr")
    A_eq = sps.random(me, n, density=0.2, random_state=5, format="csr")
    lo = np.where(rng.random(n) < 0.2, -np.inf, -1.0)
    up = np.where(rng.random(n) < 0.2, np.inf, 1.0)
    fix = rng.random(n) < 0.15
    lo[fix] = up[fix] = x0[fix]
    seen.clear()
    basis = jerk_highs.Basis()
    x = jerk_highs.highs_lp(rng.standard_normal(n), A_ub, A_ub @ x0 + rng.random(mu), A_eq, A_eq @ x0,
                            np.stack([lo, up], axis=1), basis, np.arange(mu), n)
    assert x is not None and seen == [(True, True)]
