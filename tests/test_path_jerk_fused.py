"""The banded interior point's iterations in one compiled loop (optitraj.methods.path_timing.jerk_ipm_fused).

Oracles: scipy's LAPACK banded Cholesky and solve (``cholesky_banded``, ``cho_solve_banded``) for
this module's own, on random positive definite band matrices and on indefinite ones (refused
alike); the Python loop of :func:`.jerk_ipm.solve_ipm` (``FUSED`` off, the same row kernels) on
whole first rounds of bench paths: the same status, the same iterations up to the round-off the
interior point amplifies, the same objective; and the planner's laws through either loop.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded
from test_path_jerk_ipm import bench_case, first_round

import optitraj
from optitraj.methods.path_timing import jerk_ipm
from optitraj.methods.path_timing.jerk_ipm_kernel import COMPILED

pytestmark = pytest.mark.skipif(not COMPILED, reason="numba absent or OPTITRAJ_NO_JIT set")


def _band(rng, N, bw, shift):
    """Lower band storage of ``A = R R^T + shift I`` with R banded lower (bandwidth ``bw``)."""
    R = np.tril(rng.standard_normal((N, N)))
    R = np.triu(R, -bw)
    A = R @ R.T
    A = np.triu(np.tril(A, bw), -bw)  # R R^T has bandwidth 2 bw: keep bw (then shift to be PD)
    A += shift * np.eye(N)
    ab = np.zeros((bw + 1, N))
    for d in range(bw + 1):
        ab[d, :N - d] = np.diag(A, -d)
    return A, ab


@pytest.mark.parametrize("seed, N", [(0, 8), (1, 23), (2, 123)])
def test_banded_cholesky_and_solve_are_lapacks(seed, N):
    from optitraj.methods.path_timing.jerk_ipm_fused import band_cholesky, band_solve

    rng = np.random.default_rng(seed)
    A, ab = _band(rng, N, 7, 3.0 * N)
    want = cholesky_banded(ab, lower=True)
    got = ab.copy()
    assert band_cholesky(got)
    assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()
    b = rng.standard_normal(N)
    x = band_solve(got, b)
    assert np.abs(x - cho_solve_banded((want, True), b)).max() <= 1e-12 * np.abs(x).max()
    assert np.abs(A @ x - b).max() <= 1e-10 * np.abs(b).max()
    bad = ab.copy()
    bad[0, N // 2] = -1.0  # a negative diagonal entry: not positive definite
    with pytest.raises(LinAlgError):
        cholesky_banded(bad, lower=True)
    assert not band_cholesky(bad.copy())


@pytest.mark.parametrize("W, seed", [(6, 12), (10, 21), (14, 5)])
def test_the_fused_loop_reaches_the_python_loops_optimum(monkeypatch, W, seed):
    """A whole first round through both loops (the default stopping rule, tolerances 1e-5): both
    succeed, at the same objective within 5e-5 (relative), both meeting the rows. The iteration counts are NOT compared:
    the interior point amplifies round-off -- the Python loop with this module's Cholesky alone
    went from 66 to 88 iterations on the first case (objectives equal to 1e-7), and the fused
    loop took 56 -- so only the optimum is the oracle's."""
    prob, args = first_round(bench_case(W, seed))
    runs = []
    for fused in (True, False):
        monkeypatch.setattr(jerk_ipm, "FUSED", fused)
        s = jerk_ipm.IpmSolver(prob.n, prob.P, prob.D)
        x = s(**args)["x"]
        runs.append((np.asarray(x).ravel(), s.stats()))
    (x1, st1), (x0, st0) = runs
    # (either may end "acceptable": with 7 pieces per path piece the Python loop did on the
    # second case, 8e-6 from the fused loop's converged objective)
    assert st1["ipm_status"] in ("converged", "acceptable") and st0["ipm_status"] in ("converged", "acceptable")
    assert x1[:prob.P].sum() == pytest.approx(x0[:prob.P].sum(), rel=5e-5)
    # and the fused answer meets the rows as the Python loop's does (node equations, bounds)
    pb = jerk_ipm.JerkData(prob.n, prob.P, prob.D, args["p"], args["lbg"], args["ubg"])
    for x in (x1, x0):
        rw = jerk_ipm.Rows(pb, x[jerk_ipm.stage_index(prob.P)])
        assert np.abs(rw.e).max() <= 1e-4 and min(rw.dp.min(), rw.dm.min()) >= -1e-4


@pytest.mark.parametrize("W, seed", [(10, 21), (20, 4)])
def test_the_planner_gives_the_same_certified_law_through_either_loop(monkeypatch, W, seed):
    out = []
    for fused in (True, False):
        monkeypatch.setattr(jerk_ipm, "FUSED", fused)
        r = optitraj.solve(bench_case(W, seed), "path_topp")
        assert r.certified and r.solver_stats["nlp_solver"] == "ipm"
        out.append(r.duration_s)
    assert out[0] == pytest.approx(out[1], rel=3e-3)  # (local optima: the Python loop's round-off)


def test_the_fused_step_pass_is_the_separate_kernels():
    """``_step_rows`` (the rows' change, the slack and multiplier steps, their step ratios and
    the barrier's slope in one pass) against the separate kernels it replaces: ``_jdz``'s numpy
    products (to round-off: they sum in numpy's order), then ``kernel.slack_step`` and
    ``loop.barrier_slope`` on them."""
    from optitraj.methods.path_timing import jerk_ipm_kernel as kernel
    from optitraj.methods.path_timing import jerk_ipm_loop as loop
    from optitraj.methods.path_timing import jerk_ipm_rows as R
    from optitraj.methods.path_timing.jerk_ipm_passes import _step_rows

    prob, args = first_round(bench_case(6, 12))
    pb = R.JerkData(prob.n, prob.P, prob.D, args["p"], args["lbg"], args["ubg"])
    z = np.asarray(args["x0"])[R.stage_index(prob.P)]
    rw = R.Rows(pb, z)
    rng = np.random.default_rng(3)
    sh, shS = rw.dp.shape, rw.ds.shape
    lp, lm, lS = rng.random(sh) + 0.01, rng.random(sh) + 0.01, rng.random(shS) + 0.01
    sp, sm, sS = rng.random(sh) + 0.05, rng.random(sh) + 0.05, rng.random(shS) + 0.05
    rp, rm, rS = (rng.standard_normal(x.shape) * 0.1 for x in (sp, sm, sS))
    dz = rng.standard_normal(pb.N) * 1e-2
    mk = np.ascontiguousarray(np.broadcast_to(R.MASK, sh)).ravel()
    mkS = np.ascontiguousarray(np.broadcast_to(R.MASK_S, shS)).ravel()
    t = 1e-3
    f = [x.ravel() for x in (lp, sp, rp, lm, sm, rm, lS, sS, rS)]
    dsp, dlp, dsm, dlm, dsS, dlS, de, rpa, rda, slope = _step_rows(
        prob.P, rw.G, rw.Jy, dz, R.MS, *f, t, mk, mkS)
    dq, dsd, de_ref = R._jdz(pb, rw, dz)
    want = [kernel.slack_step(lam.ravel(), s_.ravel(), r.ravel(), c.ravel(), t)
            for lam, s_, r, c in ((lp, sp, rp, -dq), (lm, sm, rm, dq), (lS, sS, rS, dsd))]
    tol = 1e-12
    for got, ref in ((dsp, want[0][0]), (dlp, want[0][1]), (dsm, want[1][0]), (dlm, want[1][1]),
                     (dsS, want[2][0]), (dlS, want[2][1]), (de, de_ref)):
        assert np.abs(got - ref).max() <= tol * max(1.0, np.abs(ref).max())
    assert rpa == pytest.approx(min(w[2] for w in want), rel=1e-9)
    assert rda == pytest.approx(min(w[3] for w in want), rel=1e-9)
    ref_slope = loop.barrier_slope(want[0][0], sp.ravel(), want[1][0], sm.ravel(), want[2][0], sS.ravel(), mk, mkS)
    assert slope == pytest.approx(ref_slope, rel=1e-9)


def test_the_piecewise_newton_band_is_assemble_of_the_blocks():
    """``kernel.newton_band`` (the Lagrangian blocks and the band piece by piece) gives
    ``assemble(lagrangian_blocks(...))`` to the bit."""
    from optitraj.methods.path_timing import jerk_ipm_kernel as kernel
    from optitraj.methods.path_timing import jerk_ipm_rows as R

    prob, args = first_round(bench_case(6, 12))
    pb = R.JerkData(prob.n, prob.P, prob.D, args["p"], args["lbg"], args["ubg"])
    ix = R.stage_index(prob.P)
    z = np.asarray(args["x0"])[ix]
    rw = R.Rows(pb, z)
    rng = np.random.default_rng(9)
    sh, shS = rw.dp.shape, rw.ds.shape
    u, w = rng.standard_normal(sh), rng.random(sh) * R.MASK
    wS, lS, yE = rng.random(shS), rng.random(shS), rng.standard_normal((pb.P, 3))
    fixed = np.asarray(args["lbx"])[ix] == np.asarray(args["ubx"])[ix]
    keep, dsum = kernel.keep_mask(fixed), rng.random(pb.N)
    JeL = np.ascontiguousarray(-rw.Jy[:, -1, :3, :])
    blocks = (rw.Pkc, rw.st, rw.J, pb.B, rw.G, u, w, wS, lS, yE, R.TH, R.MV, R.MS)
    want = kernel.assemble(rw.Jy, *kernel.lagrangian_blocks(*blocks), JeL, dsum, keep, fixed, 1e9)
    got = kernel.newton_band(*blocks, rw.Jy, JeL, dsum, keep, fixed, 1e9)
    assert np.array_equal(got, want)
