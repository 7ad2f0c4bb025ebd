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

Rows at the peaks (the exchange method, ``EXCHANGE``). Backing a collocated row off by the
measured excess aims at the peak only indirectly: the peak lies between collocation points,
and after three steps the law still exceeded by up to ~2 % (acceleration, near the end of long
pieces), which the final slow-down paid for on the WHOLE law (0.3-1.7 % of its duration on the
bench paths). Instead, every (piece, joint, order) whose exact peak reaches ``EXCHANGE`` of its
limit gets a row AT the peak's instant (the certificate's own extrema give it; the fraction of
the piece is kept fixed, first-order exact because the derivative of a row vanishes at its
maximum), with the limit itself, and the collocated rows keep the limits as given. The points
are kept from step to step (an exchange method's memory), and a rejected trial adds ITS peaks
before the trust region is halved (on paper 001's door path the velocity peak moved within its
piece from step to step: without that the steps stopped at a law 1 % over, slowed down). Measured (docs/path_timing.md,
issue 28): the slow-down left 0.05-0.25 %, laws 0.3-1.4 % shorter at equal solve time.

Used for rest-to-rest laws with the collocated rows and no torque rows (where the exact slow-down
finishes the job); other cases keep the NLP re-solve.
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import COMPILED
from .jerk_highs import Basis, highs_lp, row_keys  # noqa: F401  (highs_lp: also this module's name)
from .jerk_lp_rows import piece_rows
from .jerk_nlp import Round

TR_H = 0.1  # trust region on every duration, relative
TR_STATE = 0.2  # trust region on s', s'', s''', relative to their largest magnitude in the law
ACTIVE = 0.7  # rows whose value is at least this fraction of their bound enter the LP
ELASTIC = 10.0  # penalty per unit of scaled row violation, in units of the law's duration
TRIES = 3  # LP solves until a first step is kept (the trust region halves after a rejected one)
STEPS = 3  # kept steps at most (each from the previous one, limits backed off again)
MIN_GAIN = 1e-3  # a step that shortens the certified duration by less ends the steps

LP_TAU = tuple(np.linspace(0.0, 1.0, 5))  # collocation points of the LP's rows (as jerk_rows.TAU)
WARM_BASIS = True  # each LP of a round starts from the previous LP's basis (jerk_highs)
# the rows and their Jacobian by the compiled loop of jerk_lp_rows (CasADi's mapped function,
# _piece_jacobian, without numba: ~7 ms per LP step at 693 pieces against ~0.4 ms)
ROWS_COMPILED = COMPILED
_TAUS = np.asarray(LP_TAU)
EXCHANGE = 0.97  # a (piece, joint, order) whose exact peak reaches this fraction of its limit
# gets a row AT that peak (the exchange method); None: back-off factors only (the older steps)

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
        f = ca.Function("piece_jac", [*xs, kn, c, w], [ca.densify(out), ca.densify(ca.jacobian(out, ca.vertcat(*xs)))])
        _JAC[key] = Evaluator(f.map(P))
    return _JAC[key]


class Evaluator:
    """A CasADi function with dense inputs and outputs, evaluated straight into numpy arrays
    (casadi's ``Function.buffer()``); its outputs as numpy arrays, the same numbers as
    ``np.asarray`` of the plain call's.

    Why: at 40 waypoints the rows' Jacobian is 94 x 615 numbers; the plain call took ~1.2 ms and
    turning its DM outputs into numpy ~3-4 ms more (docs/path_timing.md, issue 28, session 5).
    The plain call is used when the buffer cannot be set up (another casadi), when it reports
    an error, or while another thread uses it (one buffer per function).
    """

    def __init__(self, f) -> None:
        import threading

        self.f, self.lock, self.buf = f, threading.Lock(), None
        try:
            if all(f.sparsity_in(i).is_dense() for i in range(f.n_in())) and all(
                    f.sparsity_out(i).is_dense() for i in range(f.n_out())):
                self.ins = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
                self.outs = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
                buf, self.run = f.buffer()
                for i, x in enumerate(self.ins):
                    buf.set_arg(i, memoryview(x))
                for i, x in enumerate(self.outs):
                    buf.set_res(i, memoryview(x))
                self.buf = buf
        except Exception:  # noqa: BLE001 - no buffer in this casadi: the plain call
            self.buf = None

    def __call__(self, *args) -> list:
        if self.buf is not None and self.lock.acquire(blocking=False):
            try:
                for i, x in enumerate(args):  # nonzeros in column-major order
                    self.ins[i][:] = np.broadcast_to(np.asarray(x, float), self.f.size_in(i)).ravel(order="F")
                self.run()
                if self.buf.ret() == 0:
                    return [o.reshape(self.f.size_out(i), order="F").copy() for i, o in enumerate(self.outs)]
            finally:
                self.lock.release()
        return [np.asarray(x) for x in self.f(*args)]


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


def exchange_points(traj, lims: tuple, h: np.ndarray, old=None):
    """Where the law's exact peaks reach ``EXCHANGE`` of their limits: ``(piece, fraction of the
    piece, joint, order 0..2 for v/a/j, sign of the binding side, limit)`` arrays, merged with
    the ``old`` points (an exchange method keeps the points it has met)."""
    from .exact import kept_extrema

    vmin, tmin, vmax, tmax = kept_extrema(traj)
    cols = [[] for _ in range(6)]
    for q in range(3):
        up = np.abs(vmax[q + 1]) >= np.abs(vmin[q + 1])
        peak = np.where(up, np.abs(vmax[q + 1]), np.abs(vmin[q + 1]))
        at = np.where(up, tmax[q + 1], tmin[q + 1])
        k, i = np.nonzero(peak >= EXCHANGE * lims[q][None, :])
        for col, val in zip(cols, (k, np.clip(at[k, i] / h[k], 0.0, 1.0), i, np.full(k.size, q),
                                    np.where(up[k, i], 1.0, -1.0), lims[q][i])):
            col.append(val)
    new = tuple(np.concatenate(c) for c in cols)
    if old is None:
        return new
    both = tuple(np.concatenate([a, b]) for a, b in zip(old, new))
    key = np.stack([both[0], np.round(both[1], 4), both[2], both[3]], axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    return tuple(b[np.sort(first)] for b in both)


def exchange_rows(xk: np.ndarray, P: int, C: np.ndarray, kn: np.ndarray, pts) -> tuple:
    """Values ``sign * q / limit`` at the exchange points and their gradients in the piece's
    ``(h, s0, v0, a0, j)``: ``(g (M,), jac (M, 5))``. ``C`` (P, n, D) ascending coefficients of
    each piece's path piece in ``s - kn``. Hand-derived (the IPM's rows, jerk_ipm_rows)."""
    k, th, i, q, sign, lim = pts
    h = xk[:P][k]
    s0, v0 = xk[P: 2 * P + 1][k], xk[2 * P + 1: 3 * P + 2][k]
    a0, j = xk[3 * P + 2: 4 * P + 3][k], xk[4 * P + 3:][k]
    t = th * h
    sg = s0 - kn[k] + v0 * t + a0 * t**2 / 2 + j * t**3 / 6
    sd, sdd = v0 + a0 * t + j * t**2 / 2, a0 + j * t
    c = C[k, i]  # (M, D)
    D = c.shape[1]
    Pm = np.zeros((5, k.size))
    for m in range(5):
        for d in range(m, D):
            Pm[m] += c[:, d] * float(np.prod(np.arange(d - m + 1, d + 1))) * sg ** (d - m)
    P1, P2, P3, P4 = Pm[1], Pm[2], Pm[3], Pm[4]
    zero = np.zeros(k.size)
    val = np.select([q == 0, q == 1], [P1 * sd, P1 * sdd + P2 * sd**2],
                    P1 * j + 3 * P2 * sd * sdd + P3 * sd**3)
    gy = np.where((q == 0)[:, None], np.stack([P2 * sd, P1, zero, zero], 1),
                  np.where((q == 1)[:, None], np.stack([P2 * sdd + P3 * sd**2, 2 * P2 * sd, P1, zero], 1),
                           np.stack([P2 * j + 3 * P3 * sd * sdd + P4 * sd**3,
                                     3 * P2 * sdd + 3 * P3 * sd**2, 3 * P2 * sd, P1], 1)))
    one = np.ones(k.size)
    # d y / d (h, s0, v0, a0, j), y = (sigma, s', s'', j)
    Jy = np.stack([np.stack([th * sd, one, t, t**2 / 2, t**3 / 6], 1),
                   np.stack([th * sdd, zero, one, t, t**2 / 2], 1),
                   np.stack([th * j, zero, zero, one, t], 1),
                   np.stack([zero, zero, zero, zero, one], 1)], 1)  # (M, 4, 5)
    f = (sign / lim)
    return f * val, f[:, None] * np.einsum("ma,mab->mb", gy, Jy)


def lp_step(n: int, D: int, P: int, par: np.ndarray, xk: np.ndarray, lo: np.ndarray,
            hi: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, tr: float = 1.0, extra=None,
            basis: Basis | None = None):
    """One LP step from ``xk`` (:mod:`.jerk_nlp` layout) toward the rows ``lo <= g <= hi`` (P x rows,
    piece-major, the backed-off limits); ``tr`` scales the trust region; ``basis``: the round's
    last LP basis to start from (:mod:`.jerk_highs`), updated. Returns the new ``x`` (node
    equations to first order only: the caller repairs them exactly) or None."""
    import scipy.sparse as sp
    from scipy.optimize import linprog

    h = xk[:P]
    s, v, a = xk[P: 2 * P + 1], xk[2 * P + 1: 3 * P + 2], xk[3 * P + 2: 4 * P + 3]
    j = xk[4 * P + 3:]
    cs = par[: D * n * P].reshape(n, D * P, order="F")
    kn, w = par[D * n * P: D * n * P + P], par[D * n * P + P:]
    if ROWS_COMPILED:  # (rows, P) and d row / d (h, s0, v0, a0, j) of its piece (rows, P, 5)
        g, jac = piece_rows(h, s[:-1], v[:-1], a[:-1], j, kn, np.ascontiguousarray(cs), w, _TAUS, n, D)
    else:
        g, jac = _piece_jacobian(n, D, P)(h[None], s[None, :-1], v[None, :-1], a[None, :-1],
                                          j[None], kn[None], cs, w[None])
        g = np.asarray(g)
        jac = np.asarray(jac).reshape(g.shape[0], P, 5)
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
    N = xk.size
    # the inequality rows, scaled, each with its elastic slack: the collocated rows near an upper
    # bound, near a lower one, then the rows at the exchange points -- built as ONE sparse matrix
    # (stacking blocks with scipy.sparse cost ~2 ms per LP at 20 waypoints)
    vals = [(scale_up[:, None] * jac[keep_up]), (-scale_dn[:, None] * jac[keep_dn])]
    colz = [cols[keep_up], cols[keep_dn]]
    rhs = [scale_up * (hi[keep_up] - g[keep_up]), -scale_dn * (lo[keep_dn] - g[keep_dn])]
    if extra is not None and extra[0].size:  # rows at the exchange points: g + J d <= 1 + slack
        C, knp, pts = extra
        ge, je = exchange_rows(xk, P, C, knp, pts)
        kk = pts[0]
        vals.append(je)
        colz.append(np.stack([kk, P + kk, 2 * P + 1 + kk, 3 * P + 2 + kk, 4 * P + 3 + kk], axis=1))
        rhs.append(1.0 - ge)
    b_ub = np.concatenate(rhs)
    ms = b_ub.size  # one elastic slack per row
    A_ub = sp.csr_matrix((np.concatenate([np.concatenate([v.ravel() for v in vals]), -np.ones(ms)]),
                          (np.concatenate([np.repeat(np.arange(ms), 5), np.arange(ms)]),
                           np.concatenate([np.concatenate([c.ravel() for c in colz]), N + np.arange(ms)]))),
                         shape=(ms, N + ms))
    res_dyn, J_dyn = _dyn_jacobian(xk, P)
    J_dyn.resize((3 * P, N + ms))
    A_eq = J_dyn
    lb, ub = lbx - xk, ubx - xk
    lb[:P] = np.maximum(lb[:P], -tr * TR_H * h)
    ub[:P] = np.minimum(ub[:P], tr * TR_H * h)
    for a_, b_ in ((2 * P + 1, 3 * P + 2), (3 * P + 2, 4 * P + 3), (4 * P + 3, 5 * P + 3)):
        r = tr * TR_STATE * max(float(np.abs(xk[a_:b_]).max()), 1e-12)
        lb[a_:b_] = np.maximum(lb[a_:b_], -r)
        ub[a_:b_] = np.minimum(ub[a_:b_], r)
    lb = np.concatenate([np.minimum(lb, 0.0), np.zeros(ms)])  # 0 is always inside
    ub = np.concatenate([np.maximum(ub, 0.0), np.full(ms, np.inf)])
    c = np.zeros(N + ms)
    c[:P] = 1.0
    c[N:] = ELASTIC * h.sum()
    bounds = np.stack([lb, ub], axis=1)
    try:
        keys = row_keys(keep_up, keep_dn, None if extra is None else extra[2])
        x = highs_lp(c, A_ub, b_ub, A_eq, -res_dyn, bounds, basis, keys, N)
    except Exception:  # noqa: BLE001 - scipy's private HiGHS module differs: linprog itself
        x = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=-res_dyn, bounds=bounds, method="highs-ds",
                    options={"presolve": False, "simplex_dual_edge_weight_strategy": "devex"}).x
        # (a few hundred rows: presolve cost more than it saved; devex: jerk_highs.EDGE_WEIGHT)
    return None if x is None else xk + x[:N]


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
    extra = None
    if EXCHANGE is not None and traj.n_segments == P:  # rows at the exact peaks (docstring)
        factors = [np.ones_like(f) for f in factors]
        C, knp = prob.path.ascending()[prob.seg], prob.path.knots[prob.seg]
        pts = exchange_points(traj, prob.lims, xk[:P])
        extra = (C, knp, pts)
    tr, out, kept, tries = 1.0, None, 0, 0
    basis = Basis() if WARM_BASIS else None  # each LP starts from the last one's (jerk_highs)
    while kept < STEPS and tries < TRIES + STEPS - 1:
        lo, hi = (x.ravel() for x in row_bounds([prob.lims[q][None, :] * factors[q] for q in range(3)],
                                               counts))
        tries += 1
        if extra is not None:
            extra = (C, knp, pts)
        x = lp_step(n, D, P, prob.par, xk, lo, hi, prob.lbx, prob.ubx, tr, extra, basis)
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
                if extra is not None:
                    pts = exchange_points(tj, prob.lims, x[:P], pts)
                else:
                    factors = [f * backoff(r) for f, r in zip(factors, rt)]
                continue
            if out is not None and cd < best:  # a smaller gain: kept, and the last step
                out = (x, tj, rt, law)
                break
            if extra is not None:  # a rejected trial's own peaks join the points; again, smaller
                pts = exchange_points(tj, prob.lims, x[:P], pts)
                tr /= 2
                continue
        if out is not None:  # the step after a kept one did not help: stop there
            break
        tr /= 2
    cost = dict(solve_s=time.perf_counter() - t0, lp_steps=tries)
    if out is None:
        return Round(**cost)
    x, tj, rt, law = out
    return Round(x, tj, rt, law, **cost)
