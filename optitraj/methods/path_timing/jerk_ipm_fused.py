"""The banded interior point's iterations in ONE compiled loop (:func:`.jerk_ipm.solve_ipm`).

Why: with the row algebra compiled (:mod:`.jerk_ipm_kernel`, :mod:`.jerk_ipm_loop`) an
iteration still cost ~0.22 ms plus ~5.5 us per time piece in Python and numpy glue (the
stage-order products of the row gradients, the bound terms, ~40 calls per iteration): 0.52 ms
at 54 pieces, 1.5 ms at 234 (docs/path_timing.md, issue 28, session 7). Here the loop of
:func:`.jerk_ipm.solve_ipm` -- the same method, step for step: residuals, the barrier update,
the condensed matrix, the shifted banded Cholesky, the direction, fraction to the boundary, the
filter line search, the multiplier updates, the least violating iterate -- runs in numba,
calling the same row kernels. Two things are not the same arithmetic: the banded Cholesky and
its solves are this module's (LAPACK's ``dpbtrf`` / ``dpbtrs`` in the Python loop), and the
stage-order gradient products sum in loop order, not numpy's. The interior point amplifies such
round-off (:mod:`.jerk_ipm_loop`'s docstring: laws up to 0.3 % apart), so the reference is the
Python loop's law on the bench paths to within local optima, and the answer is, as always,
repaired, LP-stepped and certified exactly afterwards (tests/test_path_jerk_fused.py).

Session 8 (the same arithmetic, less work per iteration: 0.78-0.79x the IPM's time on the
seed-17 40 / 100-waypoint first rounds, the same iterations and objectives): the passes that
the loop needs together run as one (:mod:`.jerk_ipm_passes`), and the accepted trial point's
merit parts are the next iteration's current ones (one merit pass per iteration, not two).
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import _njit
from ...interior_point import filter_accepts
from . import jerk_ipm_kernel as kernel
from . import jerk_ipm_loop as loop
from .jerk_ipm_passes import _grad_rows2, _merit, _phi, _rows, _step_rows

STATUS = ("converged", "acceptable", "no_step", "max_iter", "singular")


@_njit
def band_cholesky(a):  # pragma: no cover - compiled
    """In place: the lower banded Cholesky factor of ``a`` (lower band storage, ``a[d, j] =
    A[j + d, j]``); False when ``A`` is not positive definite (LAPACK's ``dpbtrf`` test)."""
    bw, N = a.shape[0] - 1, a.shape[1]
    for j in range(N):
        s = a[0, j]
        for k in range(max(0, j - bw), j):
            s -= a[j - k, k] * a[j - k, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        a[0, j] = d
        for i in range(j + 1, min(N, j + bw + 1)):
            s = a[i - j, j]
            for k in range(max(0, i - bw), j):
                s -= a[i - k, k] * a[j - k, k]
            a[i - j, j] = s / d
    return True


@_njit
def band_solve(L, b):  # pragma: no cover - compiled
    """``x`` of ``L L^T x = b`` for the factor of :func:`band_cholesky`."""
    bw, N = L.shape[0] - 1, L.shape[1]
    y = b.copy()
    for i in range(N):
        s = y[i]
        for k in range(max(0, i - bw), i):
            s -= L[i - k, k] * y[k]
        y[i] = s / L[0, i]
    for i in range(N - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, min(N, i + bw + 1)):
            s -= L[k - i, i] * y[k]
        y[i] = s / L[0, i]
    return y


@_njit
def _factor(ab, last, dsc):  # pragma: no cover - compiled
    """As :func:`.jerk_ipm._factor`: (factor, shift, ok)."""
    for v in ab.ravel():
        if not np.isfinite(v):
            return ab, 0.0, False
    delta = kernel.first_shift(last)
    while delta <= 1e10:
        a = ab.copy()
        for i in range(a.shape[1]):
            a[0, i] += delta * dsc[i]
        if band_cholesky(a):
            return a, delta, True
        delta = max(kernel.SHIFT_FLOOR, last / 3.0) if delta == 0.0 else delta * 8.0
    return ab, delta, False


_accepts = _njit(filter_accepts)  # the Python loop's acceptance test, compiled from the same source


@_njit
def _bound_ratio(w, dz, has, sign):  # pragma: no cover - compiled
    """``min(-w / (sign dz))`` over the entries of ``has`` where ``sign dz < 0`` (inf if none): the
    primal bounds' step limit (``w`` the gaps) and, with sign 1, the bound multipliers'."""
    out = np.inf
    for i in range(w.shape[0]):
        if has[i]:
            d = sign * dz[i]
            if d < 0.0 and -w[i] / d < out:
                out = -w[i] / d
    return out


@_njit
def ipm_loop(z, lb, ub, fixed, hasl, hasu, isH, kn, c, B, th, mv, ms, mkf, mkSf, keep, dsc, zsc,
             sp, sm, sS, lp, lm, lS, yE, zl, zu, nrows, max_iter, mu0, mu_min, gap_tol, viol_tol,
             obj_tol, kappa, delta_c, kappa_eps, kappa_mu, stall_rel, stall_viol, loose_gap,
             loose_viol):  # pragma: no cover - compiled
    """The iterations of :func:`.jerk_ipm.solve_ipm` from its starting point (every array flat
    except ``yE`` (P, 3); ``stall_rel`` <= 0: no stall rule). Returns ``(z, iterations, status
    index into STATUS)``."""
    P, K, n = B.shape[0], B.shape[1], B.shape[2]
    N = z.shape[0]
    gf = np.zeros(N)
    for i in range(N):
        if isH[i]:
            gf[i] = 1.0
    inv_d = 1.0 / delta_c
    dp, dm, ds, e, Jy, G, Pkc, st = _rows(z, P, kn, c, B, th, mv, ms)
    J = z[:5 * P].reshape(P, 5)[:, 4].copy()
    wl = np.where(hasl, z - lb, 1.0)
    wu = np.where(hasu, ub - z, 1.0)
    hist = np.empty(max_iter + 1)
    nh = 0
    delta, taken, status, mu_t, since = 0.0, 0, 3, mu0, 0
    best_viol, best_z, has_best = np.inf, z.copy(), False
    parts, has_parts = (0.0, 0.0, 0.0, False), False  # the current point's merit parts, once known
    for _ in range(max_iter):
        f = 0.0
        for i in range(N):
            if isH[i]:
                f += z[i]
        rp, rm, rS, viol, gap, u, um, w, comp0 = loop.row_state(sp, dp.ravel(), sm, dm.ravel(), sS, ds.ravel(), lp,
                                                            lm, lS, mkf, mkSf, mu_t)
        viol = max(viol, np.abs(e).max())
        for i in range(N):
            if hasl[i]:
                gap += zl[i] * wl[i]
            if hasu[i]:
                gap += zu[i] * wu[i]
        if gap < loose_gap * f and (not has_best or viol < best_viol):
            best_viol, best_z, has_best = viol, z.copy(), True
        hist[nh] = f
        nh += 1
        if gap < gap_tol * f and viol < viol_tol and nh > 2 and abs(hist[nh - 3] - f) < obj_tol * f:
            status = 0
            break
        dsum = np.zeros(N)
        for i in range(N):
            if hasl[i]:
                dsum[i] += zl[i] / wl[i]
            if hasu[i]:
                dsum[i] += zu[i] / wu[i]
        u4, w4 = u.reshape(P, K, n, 3), w.reshape(P, K, n, 3)
        lS2, sS2 = lS.reshape(P, K), sS.reshape(P, K)
        JeL = np.ascontiguousarray(-Jy[:, K - 1, :3, :])
        ab = kernel.newton_band(Pkc, st, J, B, G, u4, w4, lS2 / sS2, lS2, yE, th, mv, ms, Jy, JeL, dsum, keep,
                                fixed, inv_d)
        L, delta, ok_f = _factor(ab, delta, dsc)
        if not ok_f:
            status = 4
            break
        t_rhs = -1.0  # the mu of the Newton right-hand side's row gradient g_rhs, once computed
        g_rhs = gf
        if mu_t > mu_min:  # the dual residual, and the right-hand side's gradient at this mu
            uv, vS = loop.newton_weights(mu_t, lp, rp, sp, lm, rm, sm, lS, rS, sS, mkf, mkSf)
            g_rd, g_rhs = _grad_rows2(P, N, G, Jy, um.reshape(P, K, n, 3), (lS * mkSf).reshape(P, K), yE,
                                      uv.reshape(P, K, n, 3), vS.reshape(P, K), yE + e * inv_d, ms)
            t_rhs = mu_t
            rd = gf + g_rd - zl + zu
            for i in range(N):
                if fixed[i]:
                    rd[i] = 0.0
            scale = max(1.0, ((lp * mkf).sum() + (lm * mkf).sum()) / nrows)
            stalled = False
            if stall_rel > 0.0 and nh - since > 3 and viol < stall_viol:
                hi4, lo4 = hist[nh - 4:nh].max(), hist[nh - 4:nh].min()
                stalled = hi4 - lo4 < stall_rel * f
            rdn = np.abs(rd * zsc).max() / scale
            mu_c = mu_t  # (comp0 is the centrality at this mu)
            while mu_t > mu_min:
                comp = comp0 if mu_t == mu_c else loop.centrality(lp, sp, lm, sm, mkf, mu_t)
                if max(rdn, viol, comp) > kappa_eps * mu_t and not stalled:
                    break
                mu_t, stalled, since = max(mu_min, min(kappa_mu * mu_t, mu_t ** 1.5)), False, nh
        t = mu_t
        if not has_parts:
            parts = _merit(z, isH, dp, dm, ds, e, sp, sm, sS, wl, wu, hasl, hasu, mkf, mkSf)
        theta0, phi0 = parts[0], _phi(parts, t)
        tmax, tmin = 1e4 * max(1.0, theta0), 1e-4 * max(1.0, theta0)
        ok = False
        ap, ad = 0.0, 0.0
        zn, spn, smn, sSn, wln, wun = z, sp, sm, sS, wl, wu
        rn = (dp, dm, ds, e, Jy, G, Pkc, st)
        trial = parts
        dz = np.zeros(N)
        dlp, dlm, dlS = lp, lm, lS
        dzl, dzu, dyE = zl, zu, yE
        for attempt in range(3):
            if attempt:
                delta = max(delta * 100.0, 1e-4)
                a = ab.copy()
                for i in range(N):
                    a[0, i] += delta * dsc[i]
                if not band_cholesky(a):
                    continue
                L = a
            if t_rhs != t:  # mu changed above (or is at its floor): the gradient at this mu
                uv, vS = loop.newton_weights(t, lp, rp, sp, lm, rm, sm, lS, rS, sS, mkf, mkSf)
                uv4, vS2, yEe = uv.reshape(P, K, n, 3), vS.reshape(P, K), yE + e * inv_d
                _, g_rhs = _grad_rows2(P, N, G, Jy, uv4, vS2, yEe, uv4, vS2, yEe, ms)  # (rare: one is enough)
                t_rhs = t
            rhs = -gf - g_rhs
            for i in range(N):
                if hasl[i]:
                    rhs[i] += t / wl[i]
                if hasu[i]:
                    rhs[i] -= t / wu[i]
                if fixed[i]:
                    rhs[i] = 0.0
            dz = band_solve(L, rhs)
            for i in range(N):
                if fixed[i]:
                    dz[i] = 0.0
            dsp, dlp, dsm, dlm, dsS, dlS, de, rpa, rda, rows_slope = _step_rows(
                P, G, Jy, dz, ms, lp, sp, rp, lm, sm, rm, lS, sS, rS, t, mkf, mkSf)
            dyE = (de + e) * inv_d
            dzl = np.zeros(N)
            dzu = np.zeros(N)
            for i in range(N):
                if hasl[i]:
                    dzl[i] = (t - zl[i] * wl[i] - zl[i] * dz[i]) / wl[i]
                if hasu[i]:
                    dzu[i] = (t - zu[i] * wu[i] + zu[i] * dz[i]) / wu[i]
            tau = max(0.99, 1.0 - t)
            bpr = min(_bound_ratio(wl, dz, hasl, 1.0), _bound_ratio(wu, dz, hasu, -1.0))
            bdr = min(_bound_ratio(zl, dzl, hasl, 1.0), _bound_ratio(zu, dzu, hasu, 1.0))
            ap = min(min(1.0, tau * bpr), tau * rpa)
            ad = min(min(1.0, tau * bdr), tau * rda)
            dphi = 0.0
            for i in range(N):
                if isH[i]:
                    dphi += dz[i]
            bs = rows_slope
            for i in range(N):
                if hasl[i]:
                    bs += dz[i] / wl[i]
                if hasu[i]:
                    bs -= dz[i] / wu[i]
            dphi -= t * bs
            for _ls in range(25):
                zn = z + ap * dz
                rn = _rows(zn, P, kn, c, B, th, mv, ms)
                wln = np.where(hasl, zn - lb, 1.0)
                wun = np.where(hasu, ub - zn, 1.0)
                spn, smn, sSn = loop.moved(sp, dsp, ap), loop.moved(sm, dsm, ap), loop.moved(sS, dsS, ap)
                trial = _merit(zn, isH, rn[0], rn[1], rn[2], rn[3], spn, smn, sSn, wln, wun, hasl, hasu,
                               mkf, mkSf)
                ok = _accepts(trial[0], _phi(trial, t), theta0, phi0, dphi, ap, tmax, tmin)
                if ok:
                    break
                ap *= 0.5
            if ok:
                break
        if not ok:
            status = 1 if gap < 10 * gap_tol * f and viol < 10 * viol_tol else 2
            break
        z, sp, sm, sS, wl, wu = zn, spn, smn, sSn, wln, wun
        dp, dm, ds, e, Jy, G, Pkc, st = rn
        parts, has_parts = trial, True
        J = z[:5 * P].reshape(P, 5)[:, 4].copy()
        taken += 1
        lp = loop.multiplier(lp, dlp, sp, ad, t, kappa)
        lm = loop.multiplier(lm, dlm, sm, ad, t, kappa)
        lS = loop.multiplier(lS, dlS, sS, ad, t, kappa)
        yE = yE + ap * dyE
        zl2, zu2 = np.zeros(N), np.zeros(N)
        for i in range(N):
            if hasl[i]:
                zl2[i] = min(max(zl[i] + ad * dzl[i], t / (kappa * wl[i])), kappa * t / wl[i])
            if hasu[i]:
                zu2[i] = min(max(zu[i] + ad * dzu[i], t / (kappa * wu[i])), kappa * t / wu[i])
        zl, zu = zl2, zu2
    if status >= 2 and has_best and best_viol < loose_viol:
        z, status = best_z, 1
    return z, taken, status


__all__ = ["STATUS", "band_cholesky", "band_solve", "ipm_loop"]
