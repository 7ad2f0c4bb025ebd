"""A structure-exploiting interior-point solve of the Bernstein program (``accuracy: fast``).

The program is the loose one of :mod:`.bernstein` (no position rows; the LP of :mod:`.polish`
imposes them afterwards): minimize the sum of the piece durations ``T`` subject to every rate
control-point row ``|sum_c C[r, c] T_i^(p_c) x_c| <= L T_i^k`` (knot states ``x``) and the
variable bounds. Each row touches ONE piece and ONE joint: the duration ``T_i`` and that joint's
states at the two knots of the piece. So once the row slacks and multipliers are eliminated, the
Newton system of a primal-dual interior-point method is an n x n matrix (n = durations + knot
states: 689 at W = 20, 3649 at W = 100) that is BANDED when the variables are ordered knot by
knot (the duration of piece i between the states of knots i and i + 1: bandwidth 29 for 7 joints),
factorized by a banded Cholesky (LAPACK ``pbtrf``) in O(n) — where IPOPT factorizes the full
KKT system of n + 2m rows (m = 4256 rows at W = 20, 22176 at W = 100) with MUMPS, 74-83 % of its
time. Every row, its gradient and its Hessian are evaluated for all pieces and joints in a few
batched numpy expressions (no loop over pieces, nothing to build per structure: cold = warm).

The method follows IPOPT's (docs: :func:`solve_ipm`): slacks for the rows, a monotone then
Mehrotra-probing barrier parameter, a diagonal shift when the condensed matrix is not positive
definite (the bilinear ``T x`` terms make the Lagrangian's Hessian indefinite; a positive
definite condensed matrix is IPOPT's inertia condition), the fraction-to-the-boundary rule and a
filter-type line search. Measured on the bench family (docs/dev/waypoints_history.md, issue 29):
32-56 iterations (IPOPT: 22-61) at 1 ms (W = 20) to 3.5 ms (W = 100) each, durations 0.0-0.6 %
shorter than IPOPT's ``fast`` ones. Its answer is not trusted: the LP polish gives the states
that satisfy every row for its durations, the exact certificate runs after it, and when it
fails the chain hands over to IPOPT (:func:`.bernstein.fallback_chain`).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded

from ...interior_point import filter_accepts
from ...status import Status
from .polish import _columns, _local_rows

IPM_MAX_ITER = 150  # (the bench problems take 32-56 iterations; a failed run hands over to IPOPT)


class Structure:
    """Index maps of one problem structure: the local data of every (piece, joint) and where
    each variable sits in the banded order.

    Parameters
    ----------
    K, n, m, pieces : int
        Pieces, joints, derivatives per knot state, pieces per segment.
    q, b0, b1 : arrays
        Waypoints (M+1, n), start / end derivatives (m, n).
    C, row_k : arrays
        One piece's stacked rate control-point maps (R, 2m+2) and the order of each row.
    """

    def __init__(self, K, n, m, pieces, q, b0, b1, C, row_k):
        self.K, self.n, self.m, self.C, self.row_k = K, n, m, C, row_k
        col, fix, F = _columns(K, m, pieces, q, b0, b1)
        self.col, self.F = col, F
        self.nv = F + (K - 1) * m  # variables per joint (polish.py's numbering)
        free = np.array([kn % pieces != 0 for kn in range(K + 1)])
        bs = np.array([(n if free[kn] else 0) + m * n if 0 < kn < K else 0 for kn in range(K + 1)])
        self.pos_T = np.arange(K) + np.cumsum(bs)[:K]  # T_i after the block of knot i
        start = np.zeros(K + 1, int)
        start[1:K] = self.pos_T[:K - 1] + 1
        self.N = K + n * self.nv
        # band position of joint j's variable v
        pv = np.zeros(self.nv, int)
        free_q = [kn for kn in range(1, K) if free[kn]]
        for f, kn in enumerate(free_q):
            pv[f] = start[kn]
        for v in range(F, self.nv):
            kn, r = (v - F) // m + 1, (v - F) % m
            pv[v] = start[kn] + (n if free[kn] else 0) + r * n
        self.pos_v = pv[:, None] + np.arange(n)[None, :]  # (nv, n)
        ok = col >= 0
        self.mask = ok.astype(float)  # (K, D)
        pos_ext = np.vstack([self.pos_v, np.full((1, n), self.N)])  # (a fixed column: the dummy N)
        self.idx = pos_ext[np.where(ok, col, self.nv)].transpose(0, 2, 1)  # (K, n, D)
        self.fixT = fix.transpose(0, 2, 1)  # (K, n, D)
        self.p = np.tile(np.arange(m + 1), 2).astype(float)
        loc = np.concatenate([np.broadcast_to(self.pos_T[:, None, None], (K, n, 1)), self.idx], axis=2)
        self.loc = loc  # (K, n, 1 + D)
        rr, cc = loc[:, :, :, None], loc[:, :, None, :]
        keep = (rr >= cc) & (rr < self.N) & (cc < self.N)
        self.band_keep = keep
        self.bw = int(np.max(np.where(keep, rr - cc, 0)))
        self.band_flat = np.where(keep, (rr - cc) * self.N + cc, 0)

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T (K,), free knot positions (F, n), interior knot derivatives (K-1, m, n))."""
        T = x[self.pos_T]
        V = x[self.pos_v]  # (nv, n)
        return T, V[:self.F], V[self.F:].reshape(self.K - 1, self.m, self.n)

    def join(self, T, qf, dv) -> np.ndarray:
        x = np.zeros(self.N)
        x[self.pos_T] = T
        x[self.pos_v] = np.concatenate([np.asarray(qf).reshape(self.F, self.n),
                                        np.asarray(dv).reshape(-1, self.n)])
        return x


class Rows:
    """The rate rows at one point: slacks (normalized by the limit at the warm start's
    durations) and their first and second derivatives, per (piece, joint, row) and sign."""

    def __init__(self, st: Structure, x: np.ndarray, Lk: np.ndarray, w: np.ndarray, derivs: bool = True):
        C, p = st.C, st.p
        T = x[st.pos_T]
        X = np.where(st.idx < st.N, np.append(x, 0.0)[st.idx], st.fixT)  # (K, n, D)
        k = st.row_k.astype(float)
        Tp = T[:, None] ** p[None, :]  # (K, D)
        ctrl = (X * Tp[:, None, :]) @ C.T  # (K, n, R)
        bnd = Lk[None] * (T[:, None] ** k[None, :])[:, None, :]  # (K, n, R)
        self.sp, self.sm = (bnd - ctrl) * w, (bnd + ctrl) * w  # slacks of the rows +ctrl / -ctrl
        self._at = (st, T, X, Tp, Lk, w)
        if derivs:
            self.derivatives()

    def derivatives(self) -> Rows:
        """Add the first and second derivatives (after a line search accepted this point)."""
        st, T, X, Tp, Lk, w = self._at
        C, p, k = st.C, st.p, st.row_k.astype(float)
        dTp = p[None, :] * T[:, None] ** np.maximum(p - 1, 0)[None, :]
        d2Tp = (p * (p - 1))[None, :] * T[:, None] ** np.maximum(p - 2, 0)[None, :]
        b = ((X * dTp[:, None, :]) @ C.T) * w
        e = Lk[None] * (k * T[:, None] ** np.maximum(k - 1, 0))[:, None, :] * w
        self.b, self.e = b, e  # d ctrl / dT, d bound / dT (scaled)
        self.b2 = ((X * d2Tp[:, None, :]) @ C.T) * w
        self.e2 = Lk[None] * (k * (k - 1) * T[:, None] ** np.maximum(k - 2, 0))[:, None, :] * w
        self.a = (C[None] * Tp[:, None, :] * st.mask[:, None, :])[:, None] * w[..., None]  # (K, n, R, D)
        self.aT = (C[None] * dTp[:, None, :] * st.mask[:, None, :])[:, None] * w[..., None]  # d2 ctrl / dT dx
        return self

    def jt(self, st: Structure, yp: np.ndarray, ym: np.ndarray) -> np.ndarray:
        """J^T y for row weights y (of the rows c = -slack; shapes (K, n, R) per sign)."""
        gT = (yp * (self.b - self.e) - ym * (self.b + self.e)).sum(axis=(1, 2))
        gX = ((yp - ym)[:, :, None, :] @ self.a)[:, :, 0, :]
        out = np.bincount(st.idx.reshape(-1), gX.reshape(-1), minlength=st.N + 1)[:st.N]
        out[st.pos_T] += gT
        return out

    def jdx(self, st: Structure, dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The change of the slacks (+, -) along dx (first order)."""
        dT = dx[st.pos_T][:, None, None]
        dX = np.append(dx, 0.0)[st.idx]  # (K, n, D)
        ax = (self.a @ dX[..., None])[..., 0]
        return (self.e - self.b) * dT - ax, (self.e + self.b) * dT + ax


def _condensed(st: Structure, rw: Rows, lp, lm, dsum: np.ndarray, s_p, s_m) -> np.ndarray:
    """Banded lower storage of H + J^T diag(lambda / s) J + diag(dsum)."""
    sp, sm = lp / s_p, lm / s_m
    gTp, gTm = rw.b - rw.e, -rw.b - rw.e  # d c / dT of the rows +, - (c = -slack)
    TT = (sp * gTp ** 2 + sm * gTm ** 2).sum(axis=2)  # (K, n)
    TT += ((lp - lm) * rw.b2 - (lp + lm) * rw.e2).sum(axis=2)
    TX = ((sp * gTp - sm * gTm)[:, :, None, :] @ rw.a + (lp - lm)[:, :, None, :] @ rw.aT)[:, :, 0, :]
    XX = ((sp + sm)[..., None] * rw.a).swapaxes(-1, -2) @ rw.a
    K, n, D = TX.shape
    Mloc = np.zeros((K, n, D + 1, D + 1))
    Mloc[:, :, 0, 0] = TT
    Mloc[:, :, 1:, 0] = TX
    Mloc[:, :, 0, 1:] = TX
    Mloc[:, :, 1:, 1:] = XX
    ab = np.bincount(st.band_flat.reshape(-1), np.where(st.band_keep, Mloc, 0.0).reshape(-1),
                     minlength=(st.bw + 1) * st.N)[:(st.bw + 1) * st.N].reshape(st.bw + 1, st.N)
    ab[0] += dsum
    return ab


def _factor(ab: np.ndarray, last: float):
    """Cholesky of the banded matrix, shifted by delta I if needed (as IPOPT's inertia
    correction: no shift first, then max(1e-8, last / 3), growing 8-fold); (factor, delta), or
    (None, delta) if no shift up to 1e10 makes it positive definite."""
    if not np.all(np.isfinite(ab)):
        return None, 0.0
    delta = 0.0
    while delta <= 1e10:
        a = ab.copy()
        a[0] += delta
        try:
            return cholesky_banded(a, lower=True, check_finite=False), delta
        except LinAlgError:
            delta = max(1e-8, last / 3.0) if delta == 0.0 else delta * 8.0
    return None, delta


def _max_step(v: np.ndarray, dv: np.ndarray, tau: float) -> float:
    neg = dv < 0
    if not np.any(neg):
        return 1.0
    return float(min(1.0, tau * np.min(-v[neg] / dv[neg])))


def solve_ipm(st: Structure, x0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, Lk: np.ndarray, w: np.ndarray,
              max_iter: int = IPM_MAX_ITER, mu0: float = 1e-3, mu_switch: float = 1e-4, mu_min: float = 1e-9,
              gap_tol: float = 1e-4, viol_tol: float = 1e-2, kappa: float = 1e10, deadline=None) -> dict:
    """The interior-point iterations from ``x0`` (rows ``c(x) + s = 0`` with slacks ``s > 0``;
    ``x0`` need not satisfy the rows).

    The barrier parameter: monotone (Fiacco-McCormick: the barrier problem of ``mu`` solved to
    10 ``mu``, then ``mu <- min(0.2 mu, mu^1.5)``) from ``mu0`` down to ``mu_switch``, then
    Mehrotra's probing (the affine direction's complementarity, cubed) every iteration.
    The step: the primal-dual direction for that ``mu`` (the condensed matrix shifted until
    positive definite), the fraction-to-the-boundary rule (``max(0.99, 1 - mu)``, as IPOPT),
    then backtracking with a filter-type test (IPOPT's, without its memory) on the constraint
    violation ``|c + s|_1`` and the barrier function; if no step is accepted the shift grows 100-fold (at most twice).
    Multipliers take the largest step that keeps them positive and stay within
    [1/kappa, kappa] x mu / slack. Stops when the complementarity gap is below ``gap_tol`` x
    the objective, the rows are violated by at most ``viol_tol`` (in units of their limit)
    and the objective changed by less than 3e-4 (relative) over the last 2 iterations
    ("converged"); "acceptable" when no step is found at a point that meets the gap 10x looser
    and the violation; else "no_step", "singular", "time_limit" or "max_iter".
    Why these choices (measured on the bench family, docs/dev/waypoints_history.md): Mehrotra's
    rule from the first iteration drove some problems to another local optimum 0.4-0.6 %
    longer; a slack reset to the row's actual slack after each step (the usual trick of
    feasible methods) stalled 3 of 4 problems at W = 100; kappa 1e3 instead of 1e10 left one
    W = 20 problem without a step; a feasible method (every row kept satisfied) crawled (steps
    of 1e-4 along the curved rows); the l1 merit function rejected every step of length > 1e-5
    (the second-order error of 8512 rows).

    Returns a dict: x, iterations, status, objective."""
    # inside the variable bounds (IPOPT's bound_push and bound_frac, both 1e-2)
    width = np.where(np.isfinite(lbx) & np.isfinite(ubx), ubx - lbx, np.inf)
    push_l = np.minimum(1e-2 * np.maximum(1.0, np.abs(lbx)), 1e-2 * width)
    push_u = np.minimum(1e-2 * np.maximum(1.0, np.abs(ubx)), 1e-2 * width)
    x = x0.copy()
    fl, fu = np.isfinite(lbx), np.isfinite(ubx)
    x[fl] = np.maximum(x[fl], lbx[fl] + push_l[fl])
    x[fu] = np.minimum(x[fu], ubx[fu] - push_u[fu])
    isT = np.zeros(st.N, bool)
    isT[st.pos_T] = True
    gf = isT.astype(float)
    hasl, hasu = np.isfinite(lbx), np.isfinite(ubx)
    rw = Rows(st, x, Lk, w)
    mrows = 2 * rw.sp.size
    sp, sm = rw.sp.copy(), rw.sm.copy()
    lp, lm = mu0 / sp, mu0 / sm

    def gaps(x):
        return np.where(hasl, x - lbx, 1.0), np.where(hasu, ubx - x, 1.0)

    wl, wu = gaps(x)
    zl, zu = np.where(hasl, mu0 / wl, 0.0), np.where(hasu, mu0 / wu, 0.0)
    nb = int(hasl.sum() + hasu.sum())
    theta_max, theta_min = 1e4 * max(1.0, mrows * 1e-2), 1e-4 * max(1.0, mrows * 1e-2)

    def barrier(x, sp, sm, wl, wu, mu):
        if np.any(sp <= 0) or np.any(sm <= 0) or np.any(wl[hasl] <= 0) or np.any(wu[hasu] <= 0):
            return np.inf
        bar = np.log(sp).sum() + np.log(sm).sum() + np.log(wl[hasl]).sum() + np.log(wu[hasu]).sum()
        return float(x[isT].sum() - mu * bar)

    def direction(L, tp, tm, tl, tu):
        """Newton step of the perturbed KKT conditions (complementarity targets t), condensed:
        (H + J^T S J + Z) dx = -grad f - J^T ((t + lambda r) / s) + t_l / w_l - t_u / w_u."""
        rhs = -gf - rw.jt(st, (tp + lp * rp) / sp, (tm + lm * rm) / sm)
        rhs += np.where(hasl, tl / wl, 0.0) - np.where(hasu, tu / wu, 0.0)
        dx = cho_solve_banded((L, True), rhs, check_finite=False)
        gp, gm = rw.jdx(st, dx)  # first-order change of the rows' slacks
        dsp, dsm = -rp + gp, -rm + gm
        return (dx, dsp, dsm, (tp - lp * sp - lp * dsp) / sp, (tm - lm * sm - lm * dsm) / sm,
                np.where(hasl, (tl - zl * wl - zl * dx) / wl, 0.0), np.where(hasu, (tu - zu * wu + zu * dx) / wu, 0.0))

    def steps(d, tau):  # the largest primal / dual steps within tau of the boundary
        dx, dsp, dsm, dlp, dlm, dzl, dzu = d
        ap = _max_step(np.concatenate([sp.ravel(), sm.ravel(), wl[hasl], wu[hasu]]),
                       np.concatenate([dsp.ravel(), dsm.ravel(), dx[hasl], -dx[hasu]]), tau)
        ad = _max_step(np.concatenate([lp.ravel(), lm.ravel(), zl[hasl], zu[hasu]]),
                       np.concatenate([dlp.ravel(), dlm.ravel(), dzl[hasl], dzu[hasu]]), tau)
        return ap, ad

    hist, delta, steps_taken, status, mu_t = [], 0.0, 0, "max_iter", mu0
    for _ in range(max_iter):
        f = float(x[isT].sum())
        rp, rm = sp - rw.sp, sm - rw.sm  # c + s
        viol = float(max(np.abs(rp).max(), np.abs(rm).max()))
        gap = float((lp * sp).sum() + (lm * sm).sum() + (zl * wl)[hasl].sum() + (zu * wu)[hasu].sum())
        mu = gap / (mrows + nb)
        hist.append(f)
        if gap < gap_tol * f and viol < viol_tol and len(hist) > 2 and abs(hist[-3] - f) < 3e-4 * f:
            status = "converged"
            break
        if deadline is not None and deadline.passed:
            status = "time_limit"
            break
        dsum = np.where(hasl, zl / wl, 0.0) + np.where(hasu, zu / wu, 0.0)
        ab = _condensed(st, rw, lp, lm, dsum, sp, sm)
        L, delta = _factor(ab, delta)
        if L is None:
            status = "singular"
            break
        if mu_t > mu_switch:  # monotone phase
            rd = gf + rw.jt(st, lp, lm) - zl + zu
            scale = max(1.0, float(lp.mean() + lm.mean()) * 0.5)
            while mu_t > mu_switch:
                comp = max(np.abs(lp * sp - mu_t).max(), np.abs(lm * sm - mu_t).max())
                if max(np.abs(rd).max() / scale, viol, comp) > 10.0 * mu_t:
                    break
                mu_t = max(mu_min, min(0.2 * mu_t, mu_t ** 1.5))
        else:  # Mehrotra's probing: the affine-scaling direction's complementarity
            z0, zN = np.zeros_like(sp), np.zeros(st.N)
            aff = direction(L, z0, z0, zN, zN)
            ap, ad = steps(aff, 1.0)
            dx, dsp, dsm, dlp, dlm, dzl, dzu = aff
            gap_aff = float(((lp + ad * dlp) * (sp + ap * dsp)).sum() + ((lm + ad * dlm) * (sm + ap * dsm)).sum()
                            + ((zl + ad * dzl) * (wl + ap * dx))[hasl].sum()
                            + ((zu + ad * dzu) * (wu - ap * dx))[hasu].sum())
            mu_t = max(min(1.0, (gap_aff / gap) ** 3) * mu, mu_min)
        t = mu_t
        theta0 = float(np.abs(rp).sum() + np.abs(rm).sum())
        phi0 = barrier(x, sp, sm, wl, wu, t)
        ok = False
        for attempt in range(3):
            if attempt:  # no step accepted: a more regularized (more gradient-like) direction
                delta = max(delta * 100.0, 1e-4)
                a = ab.copy()
                a[0] += delta
                try:
                    L = cholesky_banded(a, lower=True, check_finite=False)
                except LinAlgError:
                    continue
            d = direction(L, np.full_like(sp, t), np.full_like(sm, t), np.where(hasl, t, 0.0), np.where(hasu, t, 0.0))
            ap, ad = steps(d, max(0.99, 1.0 - t))
            dx, dsp, dsm, dlp, dlm, dzl, dzu = d
            Dphi = float(dx[isT].sum() - t * ((dsp / sp).sum() + (dsm / sm).sum() + (dx / wl)[hasl].sum()
                                              - (dx / wu)[hasu].sum()))
            for _ in range(25):
                xn = x + ap * dx
                rn = Rows(st, xn, Lk, w, derivs=False)
                wln, wun = gaps(xn)
                spn, smn = sp + ap * dsp, sm + ap * dsm
                th = float(np.abs(spn - rn.sp).sum() + np.abs(smn - rn.sm).sum())
                ph = barrier(xn, spn, smn, wln, wun, t)
                ok = filter_accepts(th, ph, theta0, phi0, Dphi, ap, theta_max, theta_min)
                if ok:
                    break
                ap *= 0.5
            if ok:
                break
        if not ok:
            # no step accepted: the point goes to the LP (which decides) if it is close to an
            # optimum already (gap and violation small), else the chain moves on
            status = "acceptable" if gap < 10 * gap_tol * f and viol < viol_tol else "no_step"
            break
        x, sp, sm, wl, wu = xn, spn, smn, wln, wun
        steps_taken += 1
        rw = rn.derivatives()
        lp = np.clip(lp + ad * dlp, t / (kappa * sp), kappa * t / sp)
        lm = np.clip(lm + ad * dlm, t / (kappa * sm), kappa * t / sm)
        zl = np.where(hasl, np.clip(zl + ad * dzl, t / (kappa * wl), kappa * t / wl), 0.0)
        zu = np.where(hasu, np.clip(zu + ad * dzu, t / (kappa * wu), kappa * t / wu), 0.0)
    return {"x": x, "iterations": steps_taken, "status": status, "objective": float(x[isT].sum())}


def run_ipm(case, lim, q, b0, b1, S: int, start: tuple, backoff_rate: float, deadline=None, **opts) -> dict:
    """The fast program of :mod:`.bernstein` (no position rows; the knot positions keep their
    bounds) solved by :func:`solve_ipm` from the same chained warm start as IPOPT (``start``:
    :func:`.bernstein._start_point`'s x0, lbx, ubx and piece durations, in IPOPT's variable
    order; ``backoff_rate``: the NLP's relative back-off of the rate limits); the same dict as
    :func:`.bernstein.run_program` (T, qf, dv, status, stats, ok)."""
    t0 = time.perf_counter()
    M, n = q.shape[0] - 1, q.shape[1]
    pieces, deg = case.pieces_per_segment, case.degree
    m, K = (deg - 1) // 2, M * pieces
    orders = [1, 2] + ([3] if lim.jerk is not None else [])
    C, row_k = _local_rows(deg, S, orders)
    st = Structure(K, n, m, pieces, q, b0, b1, C, row_k)
    x0i, lbi, ubi, Tp = start
    nq = st.F * n

    def mine(v):  # IPOPT's variable order -> the banded one
        return st.join(v[:K], v[K:K + nq], v[K + nq:])

    caps = np.vstack([lim.velocity, lim.acceleration, lim.jerk if lim.jerk is not None else lim.acceleration])
    Lk = caps[row_k - 1].T * (1.0 - backoff_rate)  # (n, R): the NLP's backed-off limits
    # rows in units of the limit at the warm start's durations (as the NLP's 1 / T0^k scaling)
    w = 1.0 / (Lk[None] * (Tp[:, None] ** row_k[None, :])[:, None, :])
    t1 = time.perf_counter()
    opts.setdefault("max_iter", min(IPM_MAX_ITER, int(case.ipopt_max_iter)))  # (the case's cap holds here too)
    r = solve_ipm(st, mine(x0i), mine(lbi), mine(ubi), Lk, w, deadline=deadline, **opts)
    T, qf, dv = st.split(r["x"])
    ok = r["status"] in ("converged", "acceptable")
    stats = {"bounds": f"bernstein S={S} ipm", "return_status": r["status"], "iterations": r["iterations"],
             "time_s": time.perf_counter() - t0, "setup_s": t1 - t0, "build_s": 0.0, "cached_structure": True,
             "constraints": 2 * C.shape[0] * K * n, "variables": st.N, "bandwidth": st.bw}
    status = Status.OPTIMAL if r["status"] == "converged" else Status.FEASIBLE if ok else Status.SOLVER_FAILED
    return {"T": T, "qf": qf, "dv": dv, "status": status, "stats": stats,
            "ok": bool(np.all(T > 0) and np.all(np.isfinite(r["x"])))}


def failed(S: int, why: str) -> dict:
    """The :func:`run_ipm` dict of a run that raised (the chain moves on to IPOPT)."""
    return {"T": np.zeros(0), "qf": np.zeros((0, 1)), "dv": np.zeros((0, 1, 1)), "status": Status.SOLVER_FAILED, "ok": False,
            "stats": {"bounds": f"bernstein S={S} ipm", "return_status": why, "iterations": 0, "time_s": 0.0,
                      "build_s": 0.0, "cached_structure": True, "constraints": 0, "variables": 0}}
