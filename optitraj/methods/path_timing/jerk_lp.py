"""The back-off re-solve of the jerk NLP as linear programs on its linearization (SLP steps).

After the first NLP solve (:mod:`.jerk`), the exact peaks show where the law exceeds a limit
between collocation points; the limits there are backed off by the measured ratio and the law
is corrected. The NLP re-solve does that with a full interior-point solve from the first
answer (fatrop: 40-50 iterations at 50 waypoints, ~1/3 of the jerk plan). Here instead: the
rows and the node equations are linearized at the current law and ONE linear program finds the
shortest law within a trust region that meets the backed-off rows to first order:

    min  sum(h + dh)
    s.t. node equations + J_dyn d = 0 (linearized exact integration)
         lo <= g + J_g d <= hi        (collocated rows near their bounds; elastic, see below)
         |dh| <= TR_H h,  |d(s', s'', s''')| <= TR_STATE max|.|,  pinned states stay pinned

Then, as after an NLP round: the exact repair (:func:`.exact.exact_law`: the node equations
exactly, for the new durations), the exact peaks, and the exact slow-down by the caller. A
step is kept only if the law it gives is shorter once slowed down to its own certificate
(``T * lam``, ``lam = max(r_v, sqrt(r_a), cbrt(r_j), 1)``): otherwise the trust region is
halved and the LP solved again (at most ``TRIES`` times); when no step is kept the caller
re-solves the NLP as before.

Why the elastic rows: the linearized backed-off rows can be infeasible together with the trust
region (measured: 2 of 3 paths at 50 waypoints); a slack per row with a large penalty keeps
the LP feasible and the result is judged by the exact peaks anyway. Why only the rows within
``ACTIVE`` of their bound: the others cannot reach it within the trust region to first order,
and dropping them made the LP 5-6x faster (0.47 s -> 0.07-0.09 s at 50 waypoints, HiGHS).

Used for rest-to-rest laws with the collocated rows and no torque rows (where the exact slow-down
finishes the job); other cases keep the NLP re-solve.
"""

from __future__ import annotations

import numpy as np

from .jerk_nlp import Round

TR_H = 0.1  # trust region on every duration, relative
TR_STATE = 0.2  # trust region on s', s'', s''', relative to their largest magnitude in the law
ACTIVE = 0.7  # rows whose value is at least this fraction of their bound enter the LP
ELASTIC = 10.0  # penalty per unit of scaled row violation, in units of the law's duration
TRIES = 3  # LP solves until a first step is kept (the trust region halves after a rejected one)
STEPS = 3  # kept steps at most (each from the previous one, limits backed off again)
MIN_GAIN = 1e-3  # a step that shortens the certified duration by less ends the steps

LP_TAU = tuple(np.linspace(0.0, 1.0, 5))  # collocation points of the LP's rows (as jerk_rows.TAU)

_JAC: dict = {}


def _piece_jacobian(n: int, D: int, P: int):
    """``(h, s0, v0, a0, j, kn, c, w) -> (rows, d rows / d(h, s0, v0, a0, j))`` of the collocated
    rows (:func:`.jerk_rows._piece_function`), mapped over P pieces; cached (building it costs
    about as much as an LP)."""
    import casadi as ca

    from .jerk_rows import _piece_function

    key = (n, D, P, LP_TAU)
    if key not in _JAC:
        if len(_JAC) >= 16:
            _JAC.pop(next(iter(_JAC)))
        piece = _piece_function(n, D, None, LP_TAU)
        xs = [ca.SX.sym(x) for x in ("h", "s0", "v0", "a0", "j")]
        kn, w = ca.SX.sym("kn"), ca.SX.sym("w")
        c = ca.SX.sym("c", n, D)
        out = piece(*xs, kn, c, w)
        f = ca.Function("piece_jac", [*xs, kn, c, w], [out, ca.densify(ca.jacobian(out, ca.vertcat(*xs)))])
        _JAC[key] = f.map(P)
    return _JAC[key]


def _dyn_jacobian(xk: np.ndarray, P: int):
    """Residuals and sparse Jacobian of the exact-integration node equations (:mod:`.jerk_nlp` layout)."""
    import scipy.sparse as sp

    h = xk[:P]
    s, v, a = xk[P: 2 * P + 1], xk[2 * P + 1: 3 * P + 2], xk[3 * P + 2: 4 * P + 3]
    j = xk[4 * P + 3:]
    k = np.arange(P)
    iH, iS, iV, iA, iJ = k, P + k, 2 * P + 1 + k, 3 * P + 2 + k, 4 * P + 3 + k
    res = np.concatenate([s[1:] - (s[:-1] + v[:-1] * h + a[:-1] * h**2 / 2 + j * h**3 / 6),
                          v[1:] - (v[:-1] + a[:-1] * h + j * h**2 / 2),
                          a[1:] - (a[:-1] + j * h)])
    one = np.ones(P)
    ent = [  # (row block, column index, value)
        (0, iS + 1, one), (0, iS, -one), (0, iV, -h), (0, iA, -h**2 / 2), (0, iJ, -h**3 / 6),
        (0, iH, -(v[:-1] + a[:-1] * h + j * h**2 / 2)),
        (1, iV + 1, one), (1, iV, -one), (1, iA, -h), (1, iJ, -h**2 / 2), (1, iH, -(a[:-1] + j * h)),
        (2, iA + 1, one), (2, iA, -one), (2, iJ, -h), (2, iH, -j)]
    r = np.concatenate([blk * P + k for blk, _, _ in ent])
    c = np.concatenate([col for _, col, _ in ent])
    val = np.concatenate([vv for _, _, vv in ent])
    return res, sp.csr_matrix((val, (r, c)), shape=(3 * P, 5 * P + 3))


def lp_step(n: int, D: int, P: int, par: np.ndarray, xk: np.ndarray, lo: np.ndarray,
            hi: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, tr: float = 1.0):
    """One LP step from ``xk`` (:mod:`.jerk_nlp` layout) toward the rows ``lo <= g <= hi`` (P x rows,
    piece-major, the backed-off limits); ``tr`` scales the trust region. Returns the new
    ``x`` (node equations to first order only: the caller repairs them exactly) or None."""
    import scipy.sparse as sp
    from scipy.optimize import linprog

    h = xk[:P]
    s, v, a = xk[P: 2 * P + 1], xk[2 * P + 1: 3 * P + 2], xk[3 * P + 2: 4 * P + 3]
    j = xk[4 * P + 3:]
    cs = par[: D * n * P].reshape(n, D * P, order="F")
    kn, w = par[D * n * P: D * n * P + P], par[D * n * P + P:]
    g, jac = _piece_jacobian(n, D, P)(h[None], s[None, :-1], v[None, :-1], a[None, :-1],
                                             j[None], kn[None], cs, w[None])
    g = np.asarray(g)  # (rows, P)
    jac = np.asarray(jac).reshape(g.shape[0], P, 5)  # d row / d (h, s0, v0, a0, j) of its piece
    nrow = g.shape[0]
    g = g.T.ravel()  # piece-major, as lo / hi
    jac = np.transpose(jac, (1, 0, 2)).reshape(P * nrow, 5)
    piece_of = np.repeat(np.arange(P), nrow)
    cols = np.stack([piece_of, P + piece_of, 2 * P + 1 + piece_of, 3 * P + 2 + piece_of,
                     4 * P + 3 + piece_of], axis=1)
    # rows near an upper bound (g >= 0) or a lower one; s' >= 0 rows (lo = 0) near zero
    up = np.isfinite(hi) & (g >= ACTIVE * np.where(np.isfinite(hi), hi, 0.0)) & (g >= 0)
    dn = np.isfinite(lo) & (lo < 0) & (g <= ACTIVE * np.where(np.isfinite(lo), lo, 0.0)) & (g <= 0)
    vscale = max(float(np.abs(v).max()), 1e-12)  # the s' >= 0 rows: near zero on this scale
    zero = (lo == 0) & (g <= (1 - ACTIVE) * vscale)
    keep_up, keep_dn = np.flatnonzero(up), np.flatnonzero(dn | zero)
    scale_up = 1.0 / np.abs(hi[keep_up])
    scale_dn = 1.0 / np.where(lo[keep_dn] < 0, np.abs(lo[keep_dn]), vscale)
    N, mu, md = xk.size, keep_up.size, keep_dn.size

    def rows_of(idx, sc, sign):
        r = np.repeat(np.arange(idx.size), 5)
        return sp.csr_matrix(((sign * sc[:, None] * jac[idx]).ravel(), (r, cols[idx].ravel())),
                             shape=(idx.size, N))

    A_ub = sp.vstack([sp.hstack([rows_of(keep_up, scale_up, 1.0), -sp.identity(mu), sp.csr_matrix((mu, md))]),
                      sp.hstack([rows_of(keep_dn, scale_dn, -1.0), sp.csr_matrix((md, mu)), -sp.identity(md)])])
    b_ub = np.concatenate([scale_up * (hi[keep_up] - g[keep_up]), -scale_dn * (lo[keep_dn] - g[keep_dn])])
    res_dyn, J_dyn = _dyn_jacobian(xk, P)
    A_eq = sp.hstack([J_dyn, sp.csr_matrix((3 * P, mu + md))])
    lb, ub = lbx - xk, ubx - xk
    lb[:P] = np.maximum(lb[:P], -tr * TR_H * h)
    ub[:P] = np.minimum(ub[:P], tr * TR_H * h)
    for a_, b_ in ((2 * P + 1, 3 * P + 2), (3 * P + 2, 4 * P + 3), (4 * P + 3, 5 * P + 3)):
        r = tr * TR_STATE * max(float(np.abs(xk[a_:b_]).max()), 1e-12)
        lb[a_:b_] = np.maximum(lb[a_:b_], -r)
        ub[a_:b_] = np.minimum(ub[a_:b_], r)
    lb = np.concatenate([np.minimum(lb, 0.0), np.zeros(mu + md)])  # 0 is always inside
    ub = np.concatenate([np.maximum(ub, 0.0), np.full(mu + md, np.inf)])
    c = np.zeros(N + mu + md)
    c[:P] = 1.0
    c[N:] = ELASTIC * h.sum()
    out = linprog(c, A_ub=A_ub.tocsr(), b_ub=b_ub, A_eq=A_eq.tocsr(), b_eq=-res_dyn,
                  bounds=np.stack([lb, ub], axis=1), method="highs")
    if out.x is None:
        return None
    return xk + out.x[:N]


def certified_duration(traj, ratios) -> float:
    """The duration of ``traj`` once slowed down exactly to its own certificate (rest to rest)."""
    from .exact import stretch_factor

    return traj.duration * stretch_factor(ratios)


def lp_round(prob, xk: np.ndarray, traj, ratios, factors: list) -> Round:
    """The re-solve as LP steps (module docstring): the :class:`.jerk_nlp.Round` of the last
    kept step, or one with ``x`` None (no step made the certified duration shorter: the
    caller re-solves the NLP); either way with the LP solves' time and count.

    ``prob``: :class:`.jerk_nlp.Problem`; ``xk``, ``traj``, ``ratios``: the current law, its
    motion and exact peak ratios; ``factors``: the backed-off limits (per piece and joint) to
    aim at. After a kept step the limits are backed off again by the new law's own excess and
    the next step starts from it, at most ``STEPS`` kept steps.
    """
    import time

    from .exact import exact_law, law_to_trajectory, piece_peaks
    from .jerk_rows import row_bounds, row_counts
    from .topp import backoff

    t0 = time.perf_counter()
    n, P, D = prob.n, prob.P, prob.D
    counts = row_counts(D, False, "collocation", LP_TAU)
    best = certified_duration(traj, ratios)
    tr, out, kept, tries = 1.0, None, 0, 0
    while kept < STEPS and tries < TRIES + STEPS - 1:
        lo, hi = (x.ravel() for x in row_bounds([prob.lims[q][None, :] * factors[q] for q in range(3)],
                                               counts))
        tries += 1
        x = lp_step(n, D, P, prob.par, xk, lo, hi, prob.lbx, prob.ubx, tr)
        if x is not None:
            try:
                x, _dz = exact_law(x, P, prob.lbx, prob.ubx)
            except ValueError:
                x = None
        if x is not None and np.all(x[:P] > 0):
            tj, law = law_to_trajectory(x, P, prob.path, prob.seg, prob.names)
            pk = piece_peaks(tj, 3)
            rt = [pk[q] / prob.lims[q][None, :] for q in range(3)]
            cd = certified_duration(tj, rt)
            if cd < best * (1 - MIN_GAIN):
                best, out, kept, xk = cd, (x, tj, rt, law), kept + 1, x
                if max(r.max() for r in rt) <= 1 + 1e-9:
                    break
                factors = [f * backoff(r) for f, r in zip(factors, rt)]
                continue
            if out is not None and cd < best:  # a smaller gain: kept, and the last step
                out = (x, tj, rt, law)
                break
        if out is not None:  # the step after a kept one did not help: stop there
            break
        tr /= 2
    cost = dict(solve_s=time.perf_counter() - t0, lp_steps=tries)
    if out is None:
        return Round(**cost)
    x, tj, rt, law = out
    return Round(x, tj, rt, law, **cost)
