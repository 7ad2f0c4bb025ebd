"""A banded interior-point solve of the jerk-limited path-timing NLP (``jerk_nlp_solver: ipm``).

The NLP of :mod:`.jerk` (collocated rows, no torque): every row touches ONE time piece -- its
duration ``h``, its path jerk ``j`` and the node states ``(s, s', s'')`` at its two ends. In the
stage order ``(s_0, s'_0, s''_0, h_0, j_0, s_1, ...)`` a piece's variables are 8 consecutive
ones, so once the row slacks and multipliers are eliminated (and the node equations' multipliers
by a small dual regularization ``delta``: ``dy = (J_e dx + e) / delta``, a proximal method of
multipliers, exact at convergence), the primal-dual Newton matrix
``H + J^T diag(lambda / s) J + J_e^T J_e / delta + Z`` is BANDED with bandwidth 7, factorized by
LAPACK's banded Cholesky in O(P). Nothing is built per size: cold = warm.

Rows, their gradients and the Lagrangian's Hessian are hand-derived (:mod:`.jerk_ipm_rows`)
and evaluated for all pieces at once by compiled loops (:mod:`.jerk_ipm_kernel`; numpy without
numba); the element-wise algebra of each iteration (residuals, row weights, trial slacks,
multiplier updates) runs in compiled passes too (:mod:`.jerk_ipm_loop`, the same numbers).

The method is that of :mod:`optitraj.methods.waypoints.ipm` (IPOPT's in outline): slacks for
the two-sided rows ``1 -+ q / bound >= 0`` and ``s' >= 0``, a MONOTONE barrier parameter
(Fiacco-McCormick, IPOPT's default), a diagonal shift until the Cholesky succeeds (the inertia
condition; in variables scaled by their typical size at the start), fraction to the boundary, a
filter-type line search. Its answer is never trusted: the exact repair, the exact peaks and the
certificate follow as after fatrop, and when it fails the round goes to fatrop, then IPOPT
(:func:`.jerk_nlp.nlp_round`). Measurements and what lost: docs/path_timing.md (issue 28).
"""


from __future__ import annotations

import time

import numpy as np
from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded

from ...interior_point import filter_accepts
from . import jerk_ipm_kernel as kernel
from . import jerk_ipm_loop as loop
from .jerk_ipm_kernel import COMPILED, SHIFT_FLOOR, first_shift
from .jerk_ipm_rows import (
    DELTA,
    MASK,
    MASK_S,
    JerkData,
    Rows,
    _condensed,
    _jdz,
    grad_rows,
    stage_index,
)

IPM_MAX_ITER = 300  # (the bench paths take 40-170 iterations; a failed run hands over to fatrop)
# A run that ends without a step, with a Cholesky that fails at every shift, or at the iteration
# limit returns its least violating iterate
# with complementarity gap < LOOSE[0] * objective if that violation is < LOOSE[1]: the answer is
# never trusted (exact repair, exact peaks, LP steps and the slow-down follow). Why: on
# paper 000's `seven_dof_jerk` with the path perturbed by 1e-12 (issue 28, item 4) the barrier
# parameter reached its floor before feasibility on 2 of 5 draws; the run had passed a point
# with violation 1.2e-4, and fatrop's fallback law was 0.4 % longer than the others. Both
# 20-waypoint bench paths of seed 5 that ended "singular" (mu at its floor at a violation of
# 1e-2) went to fatrop in 0.74 / 0.23 s; from their best iterate: 0.14 / 0.12 s, laws 0.04 /
# 0.05 % shorter, certified.
LOOSE = (1e-4, 1e-3)
FUSED = True  # the iterations in one compiled loop (jerk_ipm_fused); False: this module's loop


def _factor(ab: np.ndarray, last: float, dsc: np.ndarray):
    """Banded Cholesky, shifted by delta diag(dsc) until positive definite (IPOPT's inertia
    rule, in the scaled variables: ``dsc`` = 1 / scale^2 per variable; the first shift tried:
    :func:`first_shift`)."""
    if not np.all(np.isfinite(ab)):
        return None, 0.0
    delta = first_shift(last)
    while delta <= 1e10:
        a = ab.copy()
        a[0] += delta * dsc
        try:
            return cholesky_banded(a, lower=True, check_finite=False), delta
        except LinAlgError:
            delta = max(SHIFT_FLOOR, last / 3.0) if delta == 0.0 else delta * 8.0
    return None, delta


def _max_step(pairs, tau: float) -> float:
    """The largest step in (0, 1] that keeps every ``v + a dv`` within ``tau`` of 0."""
    if COMPILED:
        r = min(kernel.ratio(v.ravel(), dv.ravel()) for v, dv in pairs)
    else:
        v = np.concatenate([v.ravel() for v, _ in pairs])
        dv = np.concatenate([d.ravel() for _, d in pairs])
        r = float(np.min(-v[dv < 0] / dv[dv < 0])) if np.any(dv < 0) else np.inf
    return float(min(1.0, tau * r))


def solve_ipm(pb: JerkData, z0: np.ndarray, lb: np.ndarray, ub: np.ndarray, max_iter: int = IPM_MAX_ITER,
              mu0: float = 1e-3, mu_min: float = 1e-11, gap_tol: float = 1e-5, viol_tol: float = 1e-5,
              obj_tol: float = 1e-5, kappa: float = 1e10, delta_c: float = DELTA, push: float = 1e-2,
              trace=None, kappa_eps: float = 10.0, kappa_mu: float = 0.2, stall: tuple = (1e-5, 1e-3)) -> dict:
    """The interior-point iterations from ``z0`` (stage order; it need not meet the rows).

    As :func:`optitraj.methods.waypoints.ipm.solve_ipm`, but the barrier parameter stays
    monotone from ``mu0``: ``mu <- min(kappa_mu mu, mu^1.5)`` once the barrier problem is
    solved to ``kappa_eps mu`` (dual residual in the scaled variables, violation,
    centrality) or has stalled (``stall = (rel, viol)``: the objective moved by less than
    ``rel`` over 4 iterations at a violation below ``viol``; at 100 waypoints the rows' curvature
    kept the violation bouncing for ~60 iterations at one mu); the condensed step shifted until positive definite; fraction to the boundary
    ``max(0.99, 1 - mu)``; a filter-type test on the violation (rows, node equations) and the
    barrier function. Slacks start at ``max(row slack, push)``. Stops when the
    complementarity gap is below ``gap_tol`` x the objective, the violation below ``viol_tol``
    and the objective changed by less than ``obj_tol`` (relative) over 2 iterations
    ("converged"); "acceptable" when no step is found at a point 10x looser; else "no_step",
    "singular" or "max_iter". ``trace``: a list that gets one tuple per iteration.
    Why monotone (measured on the bench paths, docs/path_timing.md): Mehrotra's probing
    after mu = 1e-4 (the waypoint IPM's rule) drove mu to ~1e-9 while the law was still
    changing, and the steps were then cut short by the boundary: up to 2x the iterations.
    Returns a dict: z, iterations, status, objective."""
    fixed = lb == ub
    width = np.where(np.isfinite(lb) & np.isfinite(ub), ub - lb, np.inf)
    hasl, hasu = np.isfinite(lb) & ~fixed, np.isfinite(ub) & ~fixed
    push_l = np.minimum(1e-2 * np.maximum(1.0, np.abs(lb)), 1e-2 * width)
    push_u = np.minimum(1e-2 * np.maximum(1.0, np.abs(ub)), 1e-2 * width)
    z = np.asarray(z0, float).copy()
    z[hasl] = np.maximum(z[hasl], lb[hasl] + push_l[hasl])
    z[hasu] = np.minimum(z[hasu], ub[hasu] - push_u[hasu])
    z[fixed] = lb[fixed]
    gf = pb.isH.astype(float)
    Zt = z[:5 * pb.P].reshape(pb.P, 5)
    typ = np.sqrt(np.mean(np.vstack([Zt[:, 3] * np.abs(Zt[:, 1]), Zt[:, 1], Zt[:, 2], Zt[:, 3], Zt[:, 4]]) ** 2, axis=1))
    typ = np.maximum(typ, 1e-12)
    zsc = np.append(np.tile(typ, pb.P), typ[:3])
    dsc = 1.0 / zsc**2
    rw = Rows(pb, z)
    sp, sm, sS = np.maximum(rw.dp, push), np.maximum(rw.dm, push), np.maximum(rw.ds, push)
    lp, lm, lS = mu0 / sp, mu0 / sm, mu0 / sS
    yE = np.zeros((pb.P, 3))
    mk, mkS = np.broadcast_to(MASK, sp.shape), np.broadcast_to(MASK_S, sS.shape)
    nrows = int(mk.sum() * 2 + mkS.sum())
    mkf, mkSf = np.ascontiguousarray(mk).ravel(), np.ascontiguousarray(mkS).ravel()
    keep = kernel.keep_mask(fixed)

    def gaps(z):
        return np.where(hasl, z - lb, 1.0), np.where(hasu, ub - z, 1.0)

    wl, wu = gaps(z)
    zl, zu = np.where(hasl, mu0 / wl, 0.0), np.where(hasu, mu0 / wu, 0.0)

    def merit(rw, z, sp, sm, sS, wl, wu, mu):
        """(violation |c + s|_1, barrier function)"""
        if COMPILED:
            parts = [kernel.merit(sp.ravel(), rw.dp.ravel(), mkf), kernel.merit(sm.ravel(), rw.dm.ravel(), mkf),
                     kernel.merit(sS.ravel(), rw.ds.ravel(), mkSf)]
            th, lg, lo = (sum(p[0] for p in parts), sum(p[1] for p in parts), min(p[2] for p in parts))
        else:
            th = float((np.abs(sp - rw.dp) * mk).sum() + (np.abs(sm - rw.dm) * mk).sum()
                       + (np.abs(sS - rw.ds) * mkS).sum())
            lo = min(sp.min(), sm.min(), sS.min())
            lg = float((np.log(np.maximum(sp, 1e-300)) * mk).sum() + (np.log(np.maximum(sm, 1e-300)) * mk).sum()
                       + (np.log(np.maximum(sS, 1e-300)) * mkS).sum())
        th += float(np.abs(rw.e).sum())
        if lo <= 0 or np.any(wl[hasl] <= 0) or np.any(wu[hasu] <= 0):
            return th, np.inf
        bar = lg + np.log(wl[hasl]).sum() + np.log(wu[hasu]).sum()
        return th, float(z[pb.isH].sum() - mu * bar)

    def direction(L, t, tb, rp, rm, rS):
        if COMPILED:
            uv, vS = loop.newton_weights(t, lp.ravel(), rp.ravel(), sp.ravel(), lm.ravel(), rm.ravel(), sm.ravel(),
                                         lS.ravel(), rS.ravel(), sS.ravel(), mkf, mkSf)
            uv, vS = uv.reshape(sp.shape), vS.reshape(sS.shape)
        else:
            vp, vm, vS = (t + lp * rp) / sp, (t + lm * rm) / sm, (t + lS * rS) / sS
            uv, vS = (vp - vm) * mk, vS * mkS
        rhs = -gf - grad_rows(pb, rw, uv, vS, yE + rw.e / delta_c)
        rhs += np.where(hasl, tb / wl, 0.0) - np.where(hasu, tb / wu, 0.0)
        rhs[fixed] = 0.0
        dz = cho_solve_banded((L, True), rhs, check_finite=False)
        dz[fixed] = 0.0
        dq, dsd, de = _jdz(pb, rw, dz)
        if COMPILED:  # the slack algebra and its step lengths in one pass per row group
            out = [kernel.slack_step(lam.ravel(), s.ravel(), r.ravel(), c.ravel(), t)
                   for lam, s, r, c in ((lp, sp, rp, -dq), (lm, sm, rm, dq), (lS, sS, rS, dsd))]
            (dsp, dlp), (dsm, dlm), (dsS, dlS) = ((o[0].reshape(x.shape), o[1].reshape(x.shape))
                                                  for o, x in zip(out, (sp, sm, sS)))
            rat = (min(o[2] for o in out), min(o[3] for o in out))
        else:
            dsp, dsm, dsS = -dq - rp, dq - rm, dsd - rS
            dlp, dlm, dlS = ((t - lp * sp - lp * dsp) / sp, (t - lm * sm - lm * dsm) / sm,
                             (t - lS * sS - lS * dsS) / sS)
            rat = None
        return (dz, dsp, dsm, dsS, dlp, dlm, dlS, (de + rw.e) / delta_c,
                np.where(hasl, (tb - zl * wl - zl * dz) / wl, 0.0),
                np.where(hasu, (tb - zu * wu + zu * dz) / wu, 0.0), rat)

    def steps(d, tau):
        dz, dsp, dsm, dsS, dlp, dlm, dlS, _, dzl, dzu, rat = d
        bp, bd = [(wl, np.where(hasl, dz, 0.0)), (wu, np.where(hasu, -dz, 0.0))], \
            [(zl, np.where(hasl, dzl, 0.0)), (zu, np.where(hasu, dzu, 0.0))]
        if rat is None:
            return (_max_step([(sp, dsp), (sm, dsm), (sS, dsS)] + bp, tau),
                    _max_step([(lp, dlp), (lm, dlm), (lS, dlS)] + bd, tau))
        return min(_max_step(bp, tau), tau * rat[0]), min(_max_step(bd, tau), tau * rat[1])

    def complementarity(lp, sp, lm, sm, lS, sS, zl, wl, zu, wu):
        return float(((lp * sp + lm * sm) * mk).sum() + (lS * sS * mkS).sum()
                     + (zl * wl)[hasl].sum() + (zu * wu)[hasu].sum())

    if COMPILED and FUSED and trace is None:  # the same loop, compiled (jerk_ipm_fused)
        from .jerk_ipm_fused import STATUS, ipm_loop
        from .jerk_ipm_rows import MS, MV, TH

        st_rel, st_viol = (float(stall[0]), float(stall[1])) if stall else (0.0, 0.0)
        z, taken, code = ipm_loop(z, np.asarray(lb, float), np.asarray(ub, float), fixed, hasl, hasu, pb.isH,
                                  pb.kn, pb.c, pb.B, TH, MV, MS, mkf, mkSf, keep, dsc, zsc, sp.ravel(), sm.ravel(),
                                  sS.ravel(), lp.ravel(), lm.ravel(), lS.ravel(), yE, zl, zu, float(nrows),
                                  int(max_iter), float(mu0), float(mu_min), float(gap_tol), float(viol_tol),
                                  float(obj_tol), float(kappa), float(delta_c), float(kappa_eps), float(kappa_mu),
                                  st_rel, st_viol, LOOSE[0], LOOSE[1])
        return {"z": z, "iterations": int(taken), "status": STATUS[code], "objective": float(z[pb.isH].sum())}
    hist, delta, taken, status, mu_t, since = [], 0.0, 0, "max_iter", mu0, 0
    best = None  # (violation, z) of the least violating iterate near complementarity
    for _ in range(max_iter):
        f = float(z[pb.isH].sum())
        if COMPILED:  # residuals, violation, complementarity, row weights: one pass (jerk_ipm_loop)
            rp, rm, rS, viol, gap, u, um, w, _ = loop.row_state(
                sp.ravel(), rw.dp.ravel(), sm.ravel(), rw.dm.ravel(), sS.ravel(), rw.ds.ravel(), lp.ravel(), lm.ravel(),
                lS.ravel(), mkf, mkSf, mu_t)
            rp, rm, rS = rp.reshape(sp.shape), rm.reshape(sp.shape), rS.reshape(sS.shape)
            u, um, w = u.reshape(sp.shape), um.reshape(sp.shape), w.reshape(sp.shape)
            viol = float(max(viol, np.abs(rw.e).max()))
            gap += float((zl * wl)[hasl].sum() + (zu * wu)[hasu].sum())
        else:
            rp, rm, rS = sp - rw.dp, sm - rw.dm, sS - rw.ds
            viol = float(max((np.abs(rp) * mk).max(), (np.abs(rm) * mk).max(), (np.abs(rS) * mkS).max(),
                             np.abs(rw.e).max()))
            gap = complementarity(lp, sp, lm, sm, lS, sS, zl, wl, zu, wu)
        if gap < LOOSE[0] * f and (best is None or viol < best[0]):
            best = (viol, z)
        hist.append(f)
        if gap < gap_tol * f and viol < viol_tol and len(hist) > 2 and abs(hist[-3] - f) < obj_tol * f:
            status = "converged"
            break
        dsum = np.where(hasl, zl / wl, 0.0) + np.where(hasu, zu / wu, 0.0)
        if not COMPILED:
            u, w = lp - lm, (lp / sp + lm / sm) * MASK
            um = u * mk
        ab = _condensed(pb, rw, lp, lm, lS, yE, sp, sm, sS, dsum, fixed, delta_c, keep, uw=(u, w))
        L, delta = _factor(ab, delta, dsc)
        if L is None:
            status = "singular"
            break
        if mu_t > mu_min:  # monotone: the barrier problem solved to 10 mu, then mu decreases
            rd = gf + grad_rows(pb, rw, um, lS * mkS, yE) - zl + zu
            rd[fixed] = 0.0
            scale = max(1.0, float((lp * mk).sum() + (lm * mk).sum()) / nrows)
            stalled = (bool(stall) and len(hist) - since > 3 and viol < stall[1]
                       and max(hist[-4:]) - min(hist[-4:]) < stall[0] * f)
            while mu_t > mu_min:
                comp = (loop.centrality(lp.ravel(), sp.ravel(), lm.ravel(), sm.ravel(), mkf, mu_t) if COMPILED else
                        max(float((np.abs(lp * sp - mu_t) * mk).max()), float((np.abs(lm * sm - mu_t) * mk).max())))
                if max(np.abs(rd * zsc).max() / scale, viol, comp) > kappa_eps * mu_t and not stalled:
                    break
                mu_t, stalled, since = max(mu_min, min(kappa_mu * mu_t, mu_t ** 1.5)), False, len(hist)
        t = mu_t
        theta0, phi0 = merit(rw, z, sp, sm, sS, wl, wu, t)
        tmax, tmin = 1e4 * max(1.0, theta0), 1e-4 * max(1.0, theta0)
        ok = False
        for attempt in range(3):
            if attempt:
                delta = max(delta * 100.0, 1e-4)
                a = ab.copy()
                a[0] += delta * dsc
                try:
                    L = cholesky_banded(a, lower=True, check_finite=False)
                except LinAlgError:
                    continue
            d = direction(L, t, t, rp, rm, rS)
            ap, ad = steps(d, max(0.99, 1.0 - t))
            ap0 = ap
            dz, dsp, dsm, dsS, dlp, dlm, dlS, dyE, dzl, dzu, _ = d
            if COMPILED:
                rows_slope = loop.barrier_slope(dsp.ravel(), sp.ravel(), dsm.ravel(), sm.ravel(), dsS.ravel(),
                                                sS.ravel(), mkf, mkSf)
            else:
                rows_slope = (dsp / sp * mk).sum() + (dsm / sm * mk).sum() + (dsS / sS * mkS).sum()
            Dphi = float(dz[pb.isH].sum() - t * (rows_slope + (dz / wl)[hasl].sum() - (dz / wu)[hasu].sum()))
            for _ls in range(25):
                zn = z + ap * dz
                rn = Rows(pb, zn, derivs=False)
                wln, wun = gaps(zn)
                if COMPILED:
                    spn, smn, sSn = (loop.moved(x.ravel(), dx.ravel(), ap).reshape(x.shape)
                                     for x, dx in ((sp, dsp), (sm, dsm), (sS, dsS)))
                else:
                    spn, smn, sSn = sp + ap * dsp, sm + ap * dsm, sS + ap * dsS
                th, ph = merit(rn, zn, spn, smn, sSn, wln, wun, t)
                ok = filter_accepts(th, ph, theta0, phi0, Dphi, ap, tmax, tmin)
                if ok:
                    break
                ap *= 0.5
            if ok:
                break
        if not ok:
            status = "acceptable" if gap < 10 * gap_tol * f and viol < 10 * viol_tol else "no_step"
            break
        if trace is not None:
            trace.append((f, viol, gap / f, mu_t, ap0, ap, ad, delta, attempt, _ls))
        z, sp, sm, sS, wl, wu = zn, spn, smn, sSn, wln, wun
        taken += 1
        rw = rn.derivatives(pb)
        if COMPILED:
            lp, lm, lS = (loop.multiplier(x.ravel(), dx.ravel(), s_.ravel(), ad, t, kappa).reshape(x.shape)
                          for x, dx, s_ in ((lp, dlp, sp), (lm, dlm, sm), (lS, dlS, sS)))
        else:
            lp = np.clip(lp + ad * dlp, t / (kappa * sp), kappa * t / sp)
            lm = np.clip(lm + ad * dlm, t / (kappa * sm), kappa * t / sm)
            lS = np.clip(lS + ad * dlS, t / (kappa * sS), kappa * t / sS)
        yE = yE + ap * dyE
        zl = np.where(hasl, np.clip(zl + ad * dzl, t / (kappa * wl), kappa * t / wl), 0.0)
        zu = np.where(hasu, np.clip(zu + ad * dzu, t / (kappa * wu), kappa * t / wu), 0.0)
    if status in ("no_step", "max_iter", "singular") and best is not None and best[0] < LOOSE[1]:
        z, status = best[1], "acceptable"  # (see LOOSE)
    return {"z": z, "iterations": taken, "status": status, "objective": float(z[pb.isH].sum())}


class IpmSolver:
    """:func:`solve_ipm` called like a casadi nlpsol in :mod:`.jerk`'s layout (no build)."""

    def __init__(self, n: int, P: int, D: int, opts: dict | None = None) -> None:
        self.n, self.P, self.D, self.opts = n, P, D, dict(opts or {})
        self._ix = stage_index(P)
        self._stats: dict = {}

    def __call__(self, x0, p, lbx, ubx, lbg, ubg, **_ignored) -> dict:
        t0 = time.perf_counter()
        ix = self._ix
        x = np.asarray(x0, float).copy()
        try:
            pb = JerkData(self.n, self.P, self.D, p, lbg, ubg)
            with np.errstate(all="ignore"):
                r = solve_ipm(pb, x[ix], np.asarray(lbx, float)[ix], np.asarray(ubx, float)[ix], **self.opts)
        except Exception as e:  # noqa: BLE001 - never trusted: any failure hands over to fatrop
            r = {"z": x[ix], "iterations": 0, "status": f"ipm: {e}"}
        ok = r["status"] in ("converged", "acceptable") and bool(np.all(np.isfinite(r["z"])))
        self._stats = {"success": ok, "return_status": "Solve_Succeeded" if ok else str(r["status"]),
                       "iter_count": r["iterations"], "ipm_status": r["status"],
                       "t_wall_total": time.perf_counter() - t0}
        x[ix] = r["z"]
        return {"x": x, "lam_x": None, "lam_g": None}

    def stats(self) -> dict:
        return dict(self._stats)
