"""The back-off re-solve as LP steps on the linearized jerk NLP (optitraj.methods.path_timing.jerk_lp).

Oracles: central finite differences of the node equations and of the collocated rows (the
Jacobians the LP is built from), scipy PPoly roots of the composed motion's jerk (not the
planner's peak finder), and the NLP re-solve on the same case (an independent formulation of
the same step): both must certify and agree on the duration. The step loop: the documented
acceptance rule (certified duration ``T * max(r_v, sqrt(r_a), cbrt(r_j), 1)``, MIN_GAIN, the
trust region halved after a rejected trial) replayed on the recorded trials of a real round,
peak ratios and exchange points against dense sampling of the exact motion, and one step's
move against the rows linearized by central differences.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from test_path_jerk_solvers import LIM, case, scipy_jerk_peak  # the 3-joint path, shared

import optitraj
from optitraj.methods.path_timing import jerk, jerk_lp, jerk_nlp, planner
from optitraj.methods.path_timing.jerk_rows import _piece_function


def test_node_equation_jacobian_matches_finite_differences():
    rng = np.random.default_rng(4)
    P = 5
    x = rng.uniform(0.2, 1.0, 5 * P + 3)
    res, J = jerk_lp._dyn_jacobian(x, P)
    eps = 1e-6
    fd = np.empty((3 * P, x.size))
    for i in range(x.size):
        e = np.zeros(x.size)
        e[i] = eps
        fd[:, i] = (jerk_lp._dyn_jacobian(x + e, P)[0] - jerk_lp._dyn_jacobian(x - e, P)[0]) / (2 * eps)
    assert res.shape == (3 * P,)
    assert np.allclose(J.toarray(), fd, atol=1e-8)


@pytest.mark.parametrize("D", [4, 6])
def test_row_jacobian_matches_finite_differences(D):
    rng = np.random.default_rng(D)
    n, P = 3, 4
    f = _piece_function(n, D, None, jerk_lp.LP_TAU)
    x = np.vstack([rng.uniform(0.3, 0.8, P), rng.uniform(0, 1, P), rng.uniform(0.2, 1, P),
                   rng.normal(size=P), rng.normal(size=P)])  # (h, s0, v0, a0, j) per piece
    kn, w = rng.uniform(0, 0.5, P), rng.uniform(1, 3, P)
    c = rng.normal(size=(n, D * P))
    g, jac = jerk_lp._piece_jacobian(n, D, P)(*x[:, None, :], kn[None], c, w[None])
    g, jac = np.asarray(g), np.asarray(jac).reshape(-1, P, 5)
    eps = 1e-6
    for k in range(P):
        for i in range(5):
            e = np.zeros(5)
            e[i] = eps
            hi = np.asarray(f(*(x[:, k] + e), kn[k], c[:, D * k: D * (k + 1)], w[k])).ravel()
            lo = np.asarray(f(*(x[:, k] - e), kn[k], c[:, D * k: D * (k + 1)], w[k])).ravel()
            assert np.allclose(jac[:, k, i], (hi - lo) / (2 * eps), rtol=1e-6, atol=1e-6)
        assert np.allclose(g[:, k], np.asarray(f(*x[:, k], kn[k], c[:, D * k: D * (k + 1)], w[k])).ravel())


@pytest.mark.parametrize("D", [4, 6])
def test_the_compiled_rows_are_casadis_to_round_off(D):
    """The LP steps' rows and Jacobian by the hand-written loop (jerk_lp_rows) against CasADi's
    mapped function of the same rows (itself checked against finite differences above)."""
    from optitraj.methods.path_timing.jerk_lp_rows import piece_rows

    rng = np.random.default_rng(10 + D)
    n, P = 7, 6
    x = np.vstack([rng.uniform(0.01, 0.5, P), rng.uniform(0, 1, P), rng.uniform(0, 1, P),
                   rng.normal(size=P), rng.normal(size=P)])  # (h, s0, v0, a0, j) per piece
    kn, w = rng.uniform(0, 0.5, P), rng.uniform(1, 30, P)
    c = rng.normal(size=(n, D * P))
    want_g, want_j = jerk_lp._piece_jacobian(n, D, P)(*x[:, None, :], kn[None], c, w[None])
    want_j = want_j.reshape(want_g.shape[0], P, 5)
    g, jac = piece_rows(*x, kn, c, w, np.asarray(jerk_lp.LP_TAU), n, D)
    assert g.shape == want_g.shape and jac.shape == want_j.shape
    assert np.abs(g - want_g).max() <= 1e-13 * np.abs(want_g).max()
    assert np.abs(jac - want_j).max() <= 1e-13 * np.abs(want_j).max()


@pytest.fixture()
def fresh(monkeypatch):
    """Solver caches of this test only (the steps and the NLP re-solve are compared)."""
    monkeypatch.setattr(jerk_nlp, "_SOLVERS", {})
    monkeypatch.setattr(jerk_lp, "_JAC", {})
    return monkeypatch


def test_rest_to_rest_law_is_refined_by_lp_steps_and_agrees_with_the_nlp_resolve(fresh):
    r = optitraj.solve(case(jerk_nlp_solver="fatrop"))  # (the fatrop path of the rounds)
    st = r.solver_stats
    assert st["jerk_round_solvers"] == ["nlp", "lp"] and st["jerk_lp_steps"] >= 1
    assert r.solver == "fatrop + LP steps (HiGHS) (after toppra-reachability warm start)"
    assert r.certified and r.status.value == "optimal"
    assert scipy_jerk_peak(r.trajectory) <= LIM["jerk"] * (1 + 1e-9)
    # the same case with solve_jerk's option resolve="nlp" (the NLP re-solve)
    fresh.setattr(planner, "solve_jerk", functools.partial(jerk.solve_jerk, resolve="nlp"))
    n = optitraj.solve(case(jerk_nlp_solver="fatrop"))
    assert n.solver_stats["jerk_round_solvers"] == ["nlp", "nlp"] and n.certified
    assert "LP" not in n.solver
    assert r.duration_s == pytest.approx(n.duration_s, rel=0.01)


def test_without_a_kept_step_the_nlp_resolves(fresh):
    fresh.setattr(jerk_lp, "STEPS", 0)  # no LP step can be kept
    r = optitraj.solve(case())
    assert r.solver_stats["jerk_round_solvers"] == ["nlp", "nlp"]
    assert "jerk_lp_steps" not in r.solver_stats and r.certified


def test_a_moving_end_keeps_the_nlp_resolve(fresh):
    r = optitraj.solve(case(end_path_velocity=0.5, jerk_resolves=1))
    assert "lp" not in r.solver_stats["jerk_round_solvers"]


def test_a_step_keeps_the_pinned_states_and_the_trust_region():
    c = case()
    path = c.path()
    # a law through the spline's knots: the first NLP round's answer on this case
    r = optitraj.solve(c)
    breaks, law = r.artifacts["time_law"].breaks, r.artifacts["time_law"].coeffs[:, 0, :]
    P = law.shape[0]
    h = np.diff(breaks)
    s = np.append(law[:, 0], 1.0)
    v = np.append(law[:, 1], 0.0)
    a = np.append(2 * law[:, 2], 0.0)
    xk = np.concatenate([h, s, v, a, 6 * law[:, 3]])
    m = P // (path.knots.size - 1)
    lbx = np.concatenate([np.full(P, 1e-6), np.zeros(P + 1), np.zeros(P + 1),
                          np.full(P + 1, -np.inf), np.full(P, -np.inf)])
    ubx = np.concatenate([np.full(P, np.inf), np.ones(P + 1), np.full(P + 1, np.inf),
                          np.full(P + 1, np.inf), np.full(P, np.inf)])
    pins = np.concatenate([P + np.arange(0, P + 1, m), [2 * P + 1, 3 * P + 1, 3 * P + 2, 4 * P + 2]])
    lbx[pins] = ubx[pins] = xk[pins]
    seg = np.repeat(np.arange(path.knots.size - 1), m)
    C = path.ascending()
    cs = np.transpose(C[seg], (1, 0, 2)).reshape(C.shape[1], -1)
    par = np.concatenate([cs.ravel(order="F"), path.knots[seg], 1.0 / np.diff(path.knots)[seg]])
    nrow = _piece_function(3, 4, None, jerk_lp.LP_TAU).size1_out(0)
    hi = np.full(P * nrow, 10.0)  # any bounds: the pins hold whatever the rows ask
    lo = -hi
    x = jerk_lp.lp_step(3, 4, P, par, xk, lo, hi, lbx, ubx)
    assert x is not None
    assert np.allclose(x[pins], xk[pins], rtol=0, atol=1e-12)
    assert np.all(np.abs(x[:P] - h) <= jerk_lp.TR_H * h * (1 + 1e-9))
    for a_, b_ in ((2 * P + 1, 3 * P + 2), (3 * P + 2, 4 * P + 3), (4 * P + 3, 5 * P + 3)):
        r = jerk_lp.TR_STATE * np.abs(xk[a_:b_]).max()  # path speed, acceleration, jerk
        assert np.all(np.abs(x[a_:b_] - xk[a_:b_]) <= r * (1 + 1e-9))
    # rows far from any bound: the LP only shortens the law (its objective), by at most TR_H
    far = np.full(P * nrow, 1e9)
    loose = jerk_lp.lp_step(3, 4, P, par, xk, -far, far, lbx, ubx)
    assert (1 - jerk_lp.TR_H) * h.sum() * (1 - 1e-9) <= loose[:P].sum() < h.sum()
    half = jerk_lp.lp_step(3, 4, P, par, xk, -far, far, lbx, ubx, tr=0.5)
    assert np.all(np.abs(half[:P] - h) <= 0.5 * jerk_lp.TR_H * h * (1 + 1e-9))


@pytest.mark.parametrize("D", [4, 6])
def test_exchange_rows_match_the_casadi_rows_and_finite_differences(D):
    """The rows at the peaks (hand-derived, numpy) against the NLP's own CasADi rows at the same
    fraction of the piece, and their gradients against central finite differences."""
    rng = np.random.default_rng(10 + D)
    n, P, M = 3, 4, 12
    x = np.concatenate([rng.uniform(0.3, 0.8, P), rng.uniform(0, 1, P + 1), rng.uniform(0.2, 1, P + 1),
                        rng.normal(size=P + 1), rng.normal(size=P)])  # (h, s, s', s'', s''')
    C, kn = rng.normal(size=(P, n, D)), rng.uniform(0, 0.5, P)
    pts = (rng.integers(0, P, M), rng.uniform(0, 1, M), rng.integers(0, n, M), np.arange(M) % 3,
           rng.choice([-1.0, 1.0], M), rng.uniform(0.5, 2.0, M))
    g, jac = jerk_lp.exchange_rows(x, P, C, kn, pts)
    for m in range(M):
        k, th, i, q, sign, lim = (p[m] for p in pts)
        f = _piece_function(n, D, None, (float(th), 1.0))  # rows: v, a at th; jerk at th, 1
        out = np.asarray(f(x[k], x[P + k], x[2 * P + 1 + k], x[3 * P + 2 + k], x[4 * P + 3 + k],
                           kn[k], C[k], 1.7)).ravel()
        assert g[m] == pytest.approx(sign * out[q * n + i] / lim, rel=1e-10, abs=1e-10)
        cols = [k, P + k, 2 * P + 1 + k, 3 * P + 2 + k, 4 * P + 3 + k]
        for c, col in enumerate(cols):
            e = np.zeros(x.size)
            e[col] = 1e-6
            fd = (jerk_lp.exchange_rows(x + e, P, C, kn, pts)[0][m]
                  - jerk_lp.exchange_rows(x - e, P, C, kn, pts)[0][m]) / 2e-6
            assert jac[m, c] == pytest.approx(fd, rel=1e-6, abs=1e-6)


def test_exchange_points_are_the_certificates_peaks(fresh):
    """Each point sits at its piece's largest |derivative| (never below dense sampling of the
    exact motion), and steps with and without the points both certify."""
    r = optitraj.solve(case())
    traj = r.trajectory
    lims = (np.full(3, LIM["velocity"]), np.full(3, LIM["acceleration"]), np.full(3, LIM["jerk"]))
    h = np.diff(traj.breaks)
    k, th, i, q, sign, lim = jerk_lp.exchange_points(traj, lims, h)
    assert k.size >= 3 and set(q.tolist()) <= {0, 1, 2} and np.all((th >= 0) & (th <= 1))
    for m in range(k.size):  # piece k's own polynomial (the motion's derivatives jump at its ends)
        poly = np.polynomial.Polynomial(np.asarray(traj.coeffs)[k[m], i[m]]).deriv(q[m] + 1)
        dense = poly(np.linspace(0.0, h[k[m]], 4001))
        val = sign[m] * poly(th[m] * h[k[m]])
        assert val >= np.abs(dense).max() * (1 - 1e-9) and val >= 0.97 * lim[m] * (1 - 1e-9)
    fresh.setattr(jerk_lp, "EXCHANGE", None)  # the back-off steps alone
    b = optitraj.solve(case())
    assert b.certified and r.certified and scipy_jerk_peak(traj) <= LIM["jerk"] * (1 + 1e-9)


# --- the step loop (lp_round) on the recorded steps of a real re-solve ---------------------------

@pytest.fixture(scope="module")
def round_inputs():
    """The arguments ``optitraj.solve`` gives :func:`jerk_lp.lp_round` on the 3-joint case (the
    law of the first NLP round, its motion and peak ratios, the back-off factors)."""
    got = []
    orig = jerk.lp_round

    def spy(*args):
        got.append(args)
        return orig(*args)

    mp = pytest.MonkeyPatch()
    mp.setattr(jerk, "lp_round", spy)
    try:
        optitraj.solve(case())
    finally:
        mp.undo()
    return got[0]


def _dense_ratios(traj, lims):
    """Peak |q'|, |q''|, |q'''| / limit per (piece, joint), by dense sampling of each piece."""
    coeffs, h = np.asarray(traj.coeffs), np.diff(traj.breaks)
    out = [np.empty(coeffs.shape[:2]) for _ in range(3)]
    for k in range(coeffs.shape[0]):
        t = np.linspace(0.0, h[k], 801)
        for i in range(coeffs.shape[1]):
            poly = np.polynomial.Polynomial(coeffs[k, i])
            for q in range(3):
                out[q][k, i] = np.abs(poly.deriv(q + 1)(t)).max() / lims[q][i]
    return out


def _record_round(monkeypatch, inputs):
    """Run :func:`jerk_lp.lp_round` on ``inputs``, recording each LP trial: its trust-region
    scale, row bounds and exchange points, then the certified duration and ratios of the law
    it gave (None when it gave none). Returns ``(round, certified duration of the input, trials)``."""
    trials, first = [], []
    step, cert = jerk_lp.lp_step, jerk_lp.certified_duration

    def lp_step(n, D, P, par, xk, lo, hi, lbx, ubx, tr=1.0, extra=None, basis=None):
        trials.append({"tr": tr, "lo": lo.copy(), "hi": hi.copy(), "law": None,
                       "pts": None if extra is None else [np.array(p) for p in extra[2]]})
        return step(n, D, P, par, xk, lo, hi, lbx, ubx, tr, extra, basis)

    def certified_duration(traj, ratios):
        value = cert(traj, ratios)
        # the certificate's rule, by hand: T * max(r_v, sqrt(r_a), cbrt(r_j), 1)
        lam = max(ratios[0].max(), np.sqrt(ratios[1].max()), np.cbrt(ratios[2].max()), 1.0)
        assert value == pytest.approx(traj.duration * lam, rel=1e-12)
        if trials:
            trials[-1]["law"] = (traj, ratios, value)
        else:  # the input law's, before any LP
            first.append(value)
        return value

    monkeypatch.setattr(jerk_lp, "lp_step", lp_step)
    monkeypatch.setattr(jerk_lp, "certified_duration", certified_duration)
    rnd = jerk_lp.lp_round(*inputs)
    return rnd, first[0], trials


@pytest.mark.parametrize("min_gain, exchange", [(1e-3, 0.97), (0.0, 0.97), (3e-3, 0.97),
                                                (1e-2, 0.97), (1e-3, None), (0.0, None)])
def test_lp_round_keeps_only_steps_that_shorten_the_certified_duration(round_inputs, monkeypatch,
                                                                       min_gain, exchange):
    """The rule of the module docstring replayed on the recorded trials: a step is kept only if
    its certified duration is below ``(1 - MIN_GAIN)`` of the best so far (or, after a kept step,
    below the best at all: then it is the last); a rejected trial halves the trust region, a
    kept step keeps it; at most ``TRIES + STEPS - 1`` LP solves and ``STEPS`` kept steps; the
    round returns the last kept step's law (none: ``x`` None). The gains and row kinds chosen
    reach the branches: no kept step and the limit on solves (1e-2), a smaller last gain (1e-3),
    the limit on kept steps (0), a step after a kept one that does not help (1e-3, no exchange)."""
    monkeypatch.setattr(jerk_lp, "MIN_GAIN", min_gain)
    monkeypatch.setattr(jerk_lp, "EXCHANGE", exchange)
    rnd, best0, trials = _record_round(monkeypatch, round_inputs)
    prob = round_inputs[0]
    best, tr, kept, last, i = best0, 1.0, 0, None, 0
    while kept < jerk_lp.STEPS and i < jerk_lp.TRIES + jerk_lp.STEPS - 1:
        assert i < len(trials), "the rule asks for another LP trial"
        assert trials[i]["tr"] == tr
        law, i = trials[i]["law"], i + 1
        if law is not None:
            cd, worst = law[2], max(r.max() for r in law[1])
            if cd < best * (1 - min_gain):  # kept
                best, last, kept = cd, i - 1, kept + 1
                if worst <= 1 + 1e-9:
                    break
                continue
            if last is not None and cd < best:  # a smaller gain: kept, and the last step
                last = i - 1
                break
            if exchange is not None:
                tr /= 2
                continue
        if last is not None:
            break
        tr /= 2
    assert len(trials) == i and rnd.lp_steps == i
    if last is None:
        assert rnd.x is None
        return
    traj, ratios, cd = trials[last]["law"]
    assert rnd.traj is traj and rnd.x is not None and cd < best0 * (1 - min_gain)
    # the round's law: its own breaks, ratios that dense sampling of its motion confirms
    assert np.allclose(np.cumsum(rnd.x[:prob.P]), traj.breaks[1:], rtol=1e-12)
    dense = _dense_ratios(traj, prob.lims)
    for q in range(3):
        assert np.all(rnd.ratios[q] >= dense[q] * (1 - 1e-9))
        assert np.allclose(rnd.ratios[q], dense[q], rtol=1e-4)


def test_steps_back_off_the_rows_or_add_the_peaks_as_rows(round_inputs, monkeypatch):
    """Without exchange rows, the next step's collocated bounds are the last kept law's limits
    divided by its own excess (slightly more), per piece, joint and order; with them, the bounds
    stay the limits themselves and the next trial's points include every (piece, joint, order)
    whose dense-sampled peak of the last trial clearly reaches ``EXCHANGE`` of its limit, and
    every earlier point (the exchange method's memory)."""
    prob = round_inputs[0]
    n, P = prob.n, prob.P
    counts = (4, 4, 5)  # velocity, acceleration, jerk rows per piece and joint (LP_TAU: 5 points)
    monkeypatch.setattr(jerk_lp, "EXCHANGE", None)
    _, _, trials = _record_round(monkeypatch, round_inputs)
    assert len(trials) >= 2 and trials[0]["law"] is not None
    for a, b in zip(trials, trials[1:]):
        excess = [np.where(r > 1 + 1e-9, (1 - 1e-6) / r, 1.0) for r in a["law"][1]]
        col = 0
        for q, cnt in enumerate(counts):
            ha = a["hi"].reshape(P, -1)[:, col: col + cnt * n].reshape(P, cnt, n)
            hb = b["hi"].reshape(P, -1)[:, col: col + cnt * n].reshape(P, cnt, n)
            assert np.allclose(hb, ha * excess[q][:, None, :], rtol=1e-12)
            col += cnt * n
    monkeypatch.setattr(jerk_lp, "EXCHANGE", 0.97)
    monkeypatch.setattr(jerk_lp, "MIN_GAIN", 1e-2)  # (rejected trials too)
    _, _, trials = _record_round(monkeypatch, round_inputs)
    assert len(trials) >= 3
    kin = np.concatenate([np.tile(prob.lims[q], cnt) for q, cnt in enumerate(counts)])
    for t in trials:
        hi, lo = t["hi"].reshape(P, -1), t["lo"].reshape(P, -1)
        assert np.array_equal(hi[:, :kin.size], np.tile(kin, (P, 1)))
        assert np.array_equal(lo[:, :kin.size], -hi[:, :kin.size])
        assert np.all(lo[:, kin.size:] == 0) and np.all(np.isinf(hi[:, kin.size:]))
    for a, b in zip(trials, trials[1:]):
        have = set(zip(*(b["pts"][c].tolist() for c in (0, 2, 3))))
        assert set(zip(*(a["pts"][c].tolist() for c in (0, 2, 3)))) <= have
        dense = _dense_ratios(a["law"][0], prob.lims)
        for q in range(3):
            for k, i in zip(*np.nonzero(dense[q] >= 0.97 * (1 + 1e-6))):
                assert (k, i, q) in have


def test_an_lp_step_meets_every_collocated_row_to_first_order(round_inputs):
    """With the limits 5 % above the current law's, one step shortens it and its move ``d``
    meets every collocated row to first order, ``lo <= g + J d <= hi``, with ``g`` and ``J``
    from the rows' own CasADi function by central differences in each piece's
    ``(h, s0, v0, a0, j)`` (the LP builds its Jacobian and its column map itself), and the
    node equations to first order (a central difference of their residual along ``d``)."""
    from optitraj.methods.path_timing.jerk_rows import row_bounds, row_counts

    prob, xk = round_inputs[:2]
    n, P, D = prob.n, prob.P, prob.D
    b = [1.05 * np.tile(prob.lims[q], (P, 1)) for q in range(3)]
    lo, hi = (r.ravel() for r in row_bounds(b, row_counts(D, False, "collocation", jerk_lp.LP_TAU)))
    x = jerk_lp.lp_step(n, D, P, prob.par, xk, lo, hi, prob.lbx, prob.ubx)
    d = x - xk
    assert d[:P].sum() < -0.01 * xk[:P].sum()  # the room the rows left is used
    f = _piece_function(n, D, None, jerk_lp.LP_TAU)
    cs = prob.par[: D * n * P].reshape(n, D * P, order="F")
    kn, w = prob.par[D * n * P: D * n * P + P], prob.par[D * n * P + P:]
    lin = []
    for k in range(P):
        cols = [k, P + k, 2 * P + 1 + k, 3 * P + 2 + k, 4 * P + 3 + k]  # (h, s0, v0, a0, j)

        def rows(y, k=k):
            return np.asarray(f(*y, kn[k], cs[:, D * k: D * (k + 1)], w[k])).ravel()

        y, eps = xk[cols], 1e-6
        J = np.stack([(rows(y + eps * e) - rows(y - eps * e)) / (2 * eps) for e in np.eye(5)], axis=1)
        lin.append(rows(y) + J @ d[cols])
    lin = np.concatenate(lin)
    fin = np.isfinite(hi)
    assert np.all(lin[fin] <= hi[fin] * (1 + 1e-7)) and np.all(lin[fin] >= lo[fin] * (1 + 1e-7))
    assert np.all(lin[~fin] >= -1e-7 * np.abs(xk[2 * P + 1: 3 * P + 2]).max())  # s' >= 0
    eps = 1e-4
    res = jerk_lp._dyn_jacobian(xk, P)[0]
    along = (jerk_lp._dyn_jacobian(xk + eps * d, P)[0] - jerk_lp._dyn_jacobian(xk - eps * d, P)[0]) / (2 * eps)
    # (to HiGHS's primal feasibility tolerance, 1e-7: the LP meets its equality rows to that)
    assert np.abs(res + along).max() <= 1e-7


def test_warm_started_lps_reach_the_cold_optimum_in_fewer_simplex_iterations(round_inputs, monkeypatch):
    """Each LP of a round started from the last one's basis (jerk_highs.Basis) against the same
    LP solved cold by scipy's ``linprog`` (HiGHS dual simplex, no presolve): the same optimal
    objective (to HiGHS's tolerances, 1e-7 of the objective's scale), the warm start used on every
    LP after the first, and the round's simplex iterations below the cold solves' total."""
    from scipy.optimize import linprog

    from optitraj.methods.path_timing import jerk_highs

    calls = []
    orig = jerk_highs.highs_lp

    def spy(c, A_ub, b_ub, A_eq, b_eq, bounds, basis=None, keys=None, n_struct=0):
        before = None if basis is None or basis.keys is None else basis.iterations
        x = orig(c, A_ub, b_ub, A_eq, b_eq, bounds, basis, keys, n_struct)
        cold = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs-ds",
                       options={"presolve": False})
        warm_its = None if basis is None else basis.iterations - (before or 0)
        calls.append((x, cold, c, warm_its, before is not None))
        return x

    monkeypatch.setattr(jerk_lp, "highs_lp", spy)
    monkeypatch.setattr(jerk_lp, "WARM_BASIS", True)
    jerk_lp.lp_round(*round_inputs)
    assert len(calls) >= 2
    assert all(started for *_, started in calls[1:]) and not calls[0][4]
    for x, cold, c, _, _ in calls:
        assert x is not None and cold.status == 0
        scale = np.abs(c).sum() * max(np.abs(cold.x).max(), 1e-12)
        assert abs(c @ x - cold.fun) <= 1e-7 * scale
    assert sum(w for *_, w, _ in calls[1:]) < sum(cold.nit for _, cold, *_ in calls[1:])
