"""The passes over the rows inside the fused interior-point loop (:mod:`.jerk_ipm_fused`).

Each is the arithmetic of the Python loop's steps in :func:`.jerk_ipm.solve_ipm` (row kernels of
:mod:`.jerk_ipm_kernel`, element-wise passes of :mod:`.jerk_ipm_loop`, the stage-order gradient
products of :mod:`.jerk_ipm_rows`), several of them in one pass where the loop needs them together:
the same operations in the same order, so the same numbers, fewer passes over the ~70,000 rows of
a 100-waypoint law (docs/path_timing.md, issue 28, session 8).
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import _njit
from . import jerk_ipm_kernel as kernel

TINY = 1e-290  # (see _step_rows: a step below it in magnitude counts as not negative)
SURE = 1e-12  # (see _step_rows: a ratio is computed unless v + r dv >= SURE v)


@_njit
def _grad_rows2(P, N, G, Jy, u, lS, yE, u2, lS2, yE2, ms):  # pragma: no cover - compiled
    """:func:`.jerk_ipm_rows.grad_rows` (the gradient of ``sum u q - sum lS s' + yE . e`` in the
    stage order, summed in loop order; ``u`` (P, K, n, 3), ``lS`` (P, K), ``yE`` (P, 3)) of two
    weightings in one pass over ``G``, each summed exactly as alone: the dual residual's and the
    Newton right-hand side's at the current mu."""
    K, n = G.shape[1], G.shape[2]
    out, out2 = np.zeros(N), np.zeros(N)
    g, g2 = np.zeros(4), np.zeros(4)
    for p in range(P):
        loc, loc2 = np.zeros(5), np.zeros(5)
        for k in range(K):
            for a in range(4):
                acc, acc2 = 0.0, 0.0
                for i in range(n):
                    for r in range(3):
                        ga = G[p, k, i, r, a]
                        acc += u[p, k, i, r] * ga
                        acc2 += u2[p, k, i, r] * ga
                g[a], g2[a] = acc, acc2
            g[1] -= lS[p, k] * ms[k]
            g2[1] -= lS2[p, k] * ms[k]
            for c in range(5):
                acc, acc2 = 0.0, 0.0
                for a in range(4):
                    acc += g[a] * Jy[p, k, a, c]
                    acc2 += g2[a] * Jy[p, k, a, c]
                loc[c] += acc
                loc2[c] += acc2
        for c in range(5):
            acc, acc2 = 0.0, 0.0
            for a in range(3):
                acc += yE[p, a] * Jy[p, K - 1, a, c]
                acc2 += yE2[p, a] * Jy[p, K - 1, a, c]
            out[5 * p + c] += loc[c] - acc
            out2[5 * p + c] += loc2[c] - acc2
        for a in range(3):
            out[5 * (p + 1) + a] += yE[p, a]
            out2[5 * (p + 1) + a] += yE2[p, a]
    return out, out2


@_njit
def _step_rows(P, G, Jy, dz, ms, lp, sp, rp, lm, sm, rm, lS, sS, rS, t, mkf, mkSf):  # pragma: no cover
    """The first-order change of the rows along ``dz`` (:func:`.jerk_ipm_rows._jdz`, summed in
    loop order), the three ``kernel.slack_step`` calls and ``loop.barrier_slope``: the same
    operations in the same order as those calls, the rows' changes ``dq`` not stored. Three
    passes over the ~70,000 rows of a 100-waypoint law instead of five (session 8): the slack
    steps, then the dual steps and slope terms (element-wise: vectorized), then the ratios and the
    slope's sum (session 9). Returns ``dsp, dlp, dsm, dlm, dsS, dlS, de``, the primal and dual
    step ratios ``(min over the three groups)`` and the barrier's slope along the step."""
    K, n = G.shape[1], G.shape[2]
    N3 = P * K * n * 3
    dsp, dlp, dsm, dlm = np.empty(N3), np.empty(N3), np.empty(N3), np.empty(N3)
    qs = np.empty(N3)  # dsp / sp + dsm / sm (the barrier's slope terms)
    dsS, dlS = np.empty(P * K), np.empty(P * K)
    de = np.empty((P, 3))
    dy = np.empty(4)
    rpr, rdr = np.inf, np.inf
    slope = 0.0
    for p in range(P):
        base = 5 * p
        for k in range(K):
            for a in range(4):
                acc = 0.0
                for c in range(5):
                    acc += Jy[p, k, a, c] * dz[base + c]
                dy[a] = acc
            for i in range(n):
                for r in range(3):
                    acc = 0.0
                    for a in range(4):
                        acc += G[p, k, i, r, a] * dy[a]
                    j = ((p * K + k) * n + i) * 3 + r
                    dsp[j] = -acc - rp[j]  # the p side: d(slack) = -dq - rp
                    dsm[j] = acc - rm[j]  # the m side: dq - rm
            q = p * K + k
            x = dy[1] * ms[k] - rS[q]
            y = (t - lS[q] * sS[q] - lS[q] * x) / sS[q]
            dsS[q], dlS[q] = x, y
            if k == K - 1:
                for a in range(3):
                    de[p, a] = dz[base + 5 + a] - dy[a]
    for j in range(N3):  # element by element: numba vectorizes the divisions
        x, x2 = dsp[j], dsm[j]
        dlp[j] = (t - lp[j] * sp[j] - lp[j] * x) / sp[j]
        dlm[j] = (t - lm[j] * sm[j] - lm[j] * x2) / sm[j]
        qs[j] = x / sp[j] + x2 / sm[j]
    for j in range(N3):
        x, x2, y, y2 = dsp[j], dsm[j], dlp[j], dlm[j]
        # the step ratios: -v / min(dv, -TINY) is -v / dv for dv < -TINY and >= v /
        # TINY (~inf: the step is 1 anyway) otherwise. Divided only where the ratio
        # can be below the smallest so far r: skipped where v + r dv >= SURE v, which
        # (its rounding ~1e-16 v) puts -v / dv above r by ~1e-12 relative, so the
        # minimum is the one of dividing every row, to the bit; the divisions were
        # ~half of this pass's time at 100 waypoints (session 9: the IPM 0.915x)
        if sp[j] + rpr * x < SURE * sp[j]:
            rpr = min(rpr, -sp[j] / min(x, -TINY))
        if sm[j] + rpr * x2 < SURE * sm[j]:
            rpr = min(rpr, -sm[j] / min(x2, -TINY))
        if lp[j] + rdr * y < SURE * lp[j]:
            rdr = min(rdr, -lp[j] / min(y, -TINY))
        if lm[j] + rdr * y2 < SURE * lm[j]:
            rdr = min(rdr, -lm[j] / min(y2, -TINY))
        slope += qs[j] if mkf[j] != 0.0 else 0.0
    rps, rds = np.inf, np.inf
    for q in range(P * K):
        x, y = dsS[q], dlS[q]
        rps = min(rps, -sS[q] / x if x < 0.0 else np.inf)
        rds = min(rds, -lS[q] / y if y < 0.0 else np.inf)
        slope += x / sS[q] if mkSf[q] != 0.0 else 0.0
    return dsp, dlp, dsm, dlm, dsS, dlS, de, min(rpr, rps), min(rdr, rds), slope


@_njit
def _rows(z, P, kn, c, B, th, mv, ms):  # pragma: no cover - compiled
    """The rows at ``z`` (:class:`.jerk_ipm_rows.Rows`, compiled)."""
    Z = np.ascontiguousarray(z[:5 * P].reshape(P, 5))
    Xn = np.empty((P, 3))
    for p in range(P - 1):
        Xn[p, 0], Xn[p, 1], Xn[p, 2] = Z[p + 1, 0], Z[p + 1, 1], Z[p + 1, 2]
    Xn[P - 1, 0], Xn[P - 1, 1], Xn[P - 1, 2] = z[5 * P], z[5 * P + 1], z[5 * P + 2]
    return kernel.rows(Z, Xn, kn, c, B, th, mv, ms)


@_njit
def _merit(z, isH, dp, dm, ds, e, sp, sm, sS, wl, wu, hasl, hasu, mkf, mkSf):  # pragma: no cover
    """``(violation |c + s|_1, objective, log-barrier sum, all slacks and gaps positive)``: the
    parts of ``merit`` in :func:`.jerk_ipm.solve_ipm` (barrier function = objective - mu x
    log-barrier sum, inf where not positive). Why parts: the accepted trial point's are the next
    iteration's current ones, for any mu (one pass per iteration instead of two)."""
    a = kernel.merit(sp, dp.ravel(), mkf)
    b = kernel.merit(sm, dm.ravel(), mkf)
    c = kernel.merit(sS, ds.ravel(), mkSf)
    th, lg, lo = a[0] + b[0] + c[0], a[1] + b[1] + c[1], min(a[2], b[2], c[2])
    th += np.abs(e).sum()
    bar = lg
    for i in range(z.shape[0]):
        if hasl[i]:
            if wl[i] <= 0.0:
                return th, 0.0, 0.0, False
            bar += np.log(wl[i])
    for i in range(z.shape[0]):
        if hasu[i]:
            if wu[i] <= 0.0:
                return th, 0.0, 0.0, False
            bar += np.log(wu[i])
    if lo <= 0.0:
        return th, 0.0, 0.0, False
    f = 0.0
    for i in range(z.shape[0]):
        if isH[i]:
            f += z[i]
    return th, f, bar, True


@_njit
def _phi(parts, mu):  # pragma: no cover - compiled
    """The barrier function from :func:`_merit`'s parts."""
    return parts[1] - mu * parts[2] if parts[3] else np.inf


__all__ = ["_grad_rows2", "_merit", "_phi", "_rows", "_step_rows"]
