"""Compiled inner loops of :mod:`.jerk_ipm` (numba; the numpy expressions there are the
reference and the path without numba, ``OPTITRAJ_NO_JIT=1``).

Why: the banded interior point's work per iteration is small (P pieces x 5 points x 4 x 4
blocks), so numpy's per-call overhead on the many small batched products dominated: the
condensed matrix cost ~0.6 ms per iteration at 117 pieces in numpy, the step-length and
merit reductions ~0.5 ms more (docs/path_timing.md, issue 28).
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import COMPILED, _njit, _njit_inline

NLOC = 8


SHIFT_FLOOR = 1e-8  # the smallest nonzero diagonal shift (IPOPT's delta_w_min is 1e-20; its first 1e-4)


@_njit
def first_shift(last):  # pragma: no cover - compiled (also called from Python)
    """The first diagonal shift to try: ``last / 3`` after a shifted iteration, else 0.

    IPOPT's inertia rule tries 0 first at every iteration, then ``max(1e-8, last / 3)``, then
    8x that until positive definite. Here the unshifted matrix is tried only once the shift has
    decayed to its floor: on the nine seed-17 bench paths (10-40 waypoints) it was positive
    definite at 0-4 % of the iterations, so the try at 0 cost a Cholesky at ~all of them (2.6
    per iteration, docs/path_timing.md, issue 28, session 8)."""
    return 0.0 if last / 3.0 < SHIFT_FLOOR else last / 3.0


@_njit_inline
def _piece_band(Jy, Mp, H5p, JeL, p, inv_delta, K8, T, ab):  # pragma: no cover - compiled
    """Piece ``p``'s 8 x 8 block of :func:`assemble` (``Mp`` (K, 4, 4), ``H5p`` (5, 5); ``K8``
    (8, 8) and ``T`` (4, 5) work arrays), added into the band ``ab``."""
    K = Mp.shape[0]
    K8[:, :] = 0.0
    for k in range(K):
        for a in range(4):
            for c in range(5):
                acc = 0.0
                for b in range(4):
                    acc += Mp[k, a, b] * Jy[p, k, b, c]
                T[a, c] = acc
        for c in range(5):
            for d in range(c, 5):
                acc = 0.0
                for a in range(4):
                    acc += Jy[p, k, a, c] * T[a, d]
                K8[d, c] += acc
    for c in range(5):
        for d in range(c, 5):
            acc = 0.0
            for q in range(3):
                acc += JeL[p, q, c] * JeL[p, q, d]
            K8[d, c] += H5p[d, c] + acc * inv_delta
        for q in range(3):
            K8[5 + q, c] += JeL[p, q, c] * inv_delta
    for q in range(3):
        K8[5 + q, 5 + q] += inv_delta
    base = 5 * p
    for c in range(NLOC):
        for d in range(c, NLOC):
            ab[d - c, base + c] += K8[d, c]


@_njit_inline
def _finish_band(ab, dsum, keep, fixed):  # pragma: no cover - compiled
    """The bound terms on the diagonal, pinned rows and columns replaced by the identity."""
    N = dsum.shape[0]
    for i in range(N):
        ab[0, i] += dsum[i]
    for d in range(NLOC):
        for i in range(N):
            ab[d, i] *= keep[d, i]
    for i in range(N):
        if fixed[i]:
            ab[0, i] = 1.0


@_njit
def assemble(Jy, M, H5, JeL, dsum, keep, fixed, inv_delta):  # pragma: no cover - compiled
    """Banded lower storage (8, N) of ``sum_k Jy^T M Jy + H5 + Je^T Je / delta + diag(dsum)``
    (``Je = [JeL, I3]`` per piece), pinned rows and columns replaced by the identity."""
    P = M.shape[0]
    ab = np.zeros((NLOC, dsum.shape[0]))
    K8, T = np.zeros((NLOC, NLOC)), np.zeros((4, 5))
    for p in range(P):
        _piece_band(Jy, M[p], H5[p], JeL, p, inv_delta, K8, T, ab)
    _finish_band(ab, dsum, keep, fixed)
    return ab


@_njit
def newton_band(Pk, st, J, B, G, u, w, wS, lS, yE, th, mv, ms, Jy, JeL, dsum, keep, fixed,
                inv_delta):  # pragma: no cover - compiled
    """``assemble(Jy, *lagrangian_blocks(...), JeL, dsum, keep, fixed, inv_delta)`` piece by piece
    (the same numbers; the point blocks never stored)."""
    P, K = G.shape[0], G.shape[1]
    ab = np.zeros((NLOC, dsum.shape[0]))
    K8, T = np.zeros((NLOC, NLOC)), np.zeros((4, 5))
    Hp, H5p = np.empty((K, 4, 4)), np.empty((5, 5))
    for p in range(P):
        H5p[:, :] = 0.0
        _piece_hessian(Pk, st, J, B, G, u, w, wS, lS, yE, th, mv, ms, p, Hp, H5p)
        _piece_band(Jy, Hp, H5p, JeL, p, inv_delta, K8, T, ab)
    _finish_band(ab, dsum, keep, fixed)
    return ab


@_njit
def rows(Z, Xn, kn, c, B, th, mv, ms):  # pragma: no cover - compiled
    """The rows at one point and their first derivatives, all pieces (see ``jerk_ipm.Rows``).

    ``Z`` (P, 5) piece variables ``(s, s', s'', h, j)``, ``Xn`` (P, 3) the next node's states,
    ``kn`` (P,) the knot of each piece's path piece, ``c`` (P, n, D) its coefficients
    ascending in ``sigma = s - knot``, ``B`` (P, K, n, 3) row bounds, ``th`` (K,) points,
    ``mv`` (K, 3) / ``ms`` (K,) masks of the v/a/j and s' rows. Returns ``dp, dm, ds, e, Jy,
    G, Pk, st`` (``Pk`` (P, K, n, 6) the path derivatives at sigma, ``st`` (P, K, 4) = sigma,
    s', s'', t)."""
    P, n, D = c.shape[0], c.shape[1], c.shape[2]
    K = th.shape[0]
    dp, dm = np.empty((P, K, n, 3)), np.empty((P, K, n, 3))
    ds, e = np.empty((P, K)), np.empty((P, 3))
    Jy, G = np.zeros((P, K, 4, 5)), np.empty((P, K, n, 3, 4))
    Pk, st = np.empty((P, K, n, 6)), np.empty((P, K, 4))
    pw = np.empty(D)
    fac = np.zeros((6, D))  # d! / (d - m)!, the m-th derivative's factor of sigma^d
    for m in range(6):
        for d in range(m, D):
            f = 1.0
            for r in range(d - m + 1, d + 1):
                f *= r
            fac[m, d] = f
    for p in range(P):
        S, V, A, H, J = Z[p, 0], Z[p, 1], Z[p, 2], Z[p, 3], Z[p, 4]
        for k in range(K):
            q = th[k]
            t = q * H
            sig = S - kn[p] + V * t + A * t * t / 2 + J * t * t * t / 6
            sd = V + A * t + J * t * t / 2
            sdd = A + J * t
            st[p, k, 0], st[p, k, 1], st[p, k, 2], st[p, k, 3] = sig, sd, sdd, t
            Jy[p, k, 0, 0], Jy[p, k, 0, 1], Jy[p, k, 0, 2] = 1.0, t, t * t / 2
            Jy[p, k, 0, 3], Jy[p, k, 0, 4] = q * sd, t * t * t / 6
            Jy[p, k, 1, 1], Jy[p, k, 1, 2], Jy[p, k, 1, 3], Jy[p, k, 1, 4] = 1.0, t, q * sdd, t * t / 2
            Jy[p, k, 2, 2], Jy[p, k, 2, 3], Jy[p, k, 2, 4] = 1.0, q * J, t
            Jy[p, k, 3, 4] = 1.0
            ds[p, k] = sd if ms[k] != 0.0 else 1.0
            pw[0] = 1.0
            for d in range(1, D):
                pw[d] = pw[d - 1] * sig
            vk, ak, jk = mv[k, 0] != 0.0, mv[k, 1] != 0.0, mv[k, 2] != 0.0
            for i in range(n):
                for m in range(6):
                    acc = 0.0
                    for d in range(m, D):
                        acc += c[p, i, d] * fac[m, d] * pw[d - m]
                    Pk[p, k, i, m] = acc
                P1, P2, P3, P4 = Pk[p, k, i, 1], Pk[p, k, i, 2], Pk[p, k, i, 3], Pk[p, k, i, 4]
                phi0 = P1 * sd
                phi1 = P1 * sdd + P2 * sd * sd
                phi2 = P1 * J + 3 * P2 * sd * sdd + P3 * sd * sd * sd
                Gi = G[p, k, i]
                Gi[:, :] = 0.0
                if vk:
                    x = phi0 / B[p, k, i, 0]
                    dp[p, k, i, 0], dm[p, k, i, 0] = 1.0 - x, 1.0 + x
                    b = 1.0 / B[p, k, i, 0]
                    Gi[0, 0], Gi[0, 1] = P2 * sd * b, P1 * b
                else:
                    dp[p, k, i, 0], dm[p, k, i, 0] = 1.0, 1.0
                if ak:
                    x = phi1 / B[p, k, i, 1]
                    dp[p, k, i, 1], dm[p, k, i, 1] = 1.0 - x, 1.0 + x
                    b = 1.0 / B[p, k, i, 1]
                    Gi[1, 0], Gi[1, 1] = (P2 * sdd + P3 * sd * sd) * b, 2 * P2 * sd * b
                    Gi[1, 2] = P1 * b
                else:
                    dp[p, k, i, 1], dm[p, k, i, 1] = 1.0, 1.0
                if jk:
                    x = phi2 / B[p, k, i, 2]
                    dp[p, k, i, 2], dm[p, k, i, 2] = 1.0 - x, 1.0 + x
                    b = 1.0 / B[p, k, i, 2]
                    Gi[2, 0] = (P2 * J + 3 * P3 * sd * sdd + P4 * sd * sd * sd) * b
                    Gi[2, 1] = (3 * P2 * sdd + 3 * P3 * sd * sd) * b
                    Gi[2, 2], Gi[2, 3] = 3 * P2 * sd * b, P1 * b
                else:
                    dp[p, k, i, 2], dm[p, k, i, 2] = 1.0, 1.0
        e[p, 0] = Xn[p, 0] - (st[p, K - 1, 0] + kn[p])
        e[p, 1] = Xn[p, 1] - st[p, K - 1, 1]
        e[p, 2] = Xn[p, 2] - st[p, K - 1, 2]
    return dp, dm, ds, e, Jy, G, Pk, st


@_njit_inline
def _piece_hessian(Pk, st, J, B, G, u, w, wS, lS, yE, th, mv, ms, p, Hp, H5p):  # pragma: no cover
    """:func:`lagrangian_blocks` of piece ``p`` into ``Hp`` (K, 4, 4) and ``H5p`` (5, 5, zeros
    on entry)."""
    K, n = G.shape[1], G.shape[2]
    Jp = J[p]
    for k in range(K):
        sd, sdd, t = st[p, k, 1], st[p, k, 2], st[p, k, 3]
        g0 = g1 = g2 = g3 = 0.0
        h00 = h01 = h02 = h03 = h11 = h12 = 0.0
        m00 = m01 = m02 = m03 = m10 = m11 = m12 = m13 = 0.0
        m20 = m21 = m22 = m23 = m30 = m31 = m32 = m33 = 0.0
        vk, ak, jk = mv[k, 0] != 0.0, mv[k, 1] != 0.0, mv[k, 2] != 0.0
        for i in range(n):
            P2, P3, P4, P5 = Pk[p, k, i, 2], Pk[p, k, i, 3], Pk[p, k, i, 4], Pk[p, k, i, 5]
            uv = u[p, k, i, 0] / B[p, k, i, 0] if vk else 0.0
            ua = u[p, k, i, 1] / B[p, k, i, 1] if ak else 0.0
            uj = u[p, k, i, 2] / B[p, k, i, 2] if jk else 0.0
            h00 += (uv * P3 * sd + ua * (P3 * sdd + P4 * sd * sd)
                    + uj * (P3 * Jp + 3 * P4 * sd * sdd + P5 * sd * sd * sd))
            h01 += uv * P2 + ua * 2 * P3 * sd + uj * (3 * P3 * sdd + 3 * P4 * sd * sd)
            h02 += ua * P2 + uj * 3 * P3 * sd
            h03 += uj * P2
            h11 += ua * 2 * P2 + uj * 6 * P3 * sd
            h12 += uj * 3 * P2
            if vk:
                ur, wr = u[p, k, i, 0], w[p, k, i, 0]
                a0, a1 = G[p, k, i, 0, 0], G[p, k, i, 0, 1]
                g0 += ur * a0
                g1 += ur * a1
                x0, x1 = wr * a0, wr * a1
                m00 += x0 * a0
                m01 += x0 * a1
                m10 += x1 * a0
                m11 += x1 * a1
            if ak:
                ur, wr = u[p, k, i, 1], w[p, k, i, 1]
                a0, a1, a2 = G[p, k, i, 1, 0], G[p, k, i, 1, 1], G[p, k, i, 1, 2]
                g0 += ur * a0
                g1 += ur * a1
                g2 += ur * a2
                x0, x1, x2 = wr * a0, wr * a1, wr * a2
                m00 += x0 * a0
                m01 += x0 * a1
                m02 += x0 * a2
                m10 += x1 * a0
                m11 += x1 * a1
                m12 += x1 * a2
                m20 += x2 * a0
                m21 += x2 * a1
                m22 += x2 * a2
            if jk:
                ur, wr = u[p, k, i, 2], w[p, k, i, 2]
                a0, a1, a2, a3 = G[p, k, i, 2, 0], G[p, k, i, 2, 1], G[p, k, i, 2, 2], G[p, k, i, 2, 3]
                g0 += ur * a0
                g1 += ur * a1
                g2 += ur * a2
                g3 += ur * a3
                x0, x1, x2, x3 = wr * a0, wr * a1, wr * a2, wr * a3
                m00 += x0 * a0
                m01 += x0 * a1
                m02 += x0 * a2
                m03 += x0 * a3
                m10 += x1 * a0
                m11 += x1 * a1
                m12 += x1 * a2
                m13 += x1 * a3
                m20 += x2 * a0
                m21 += x2 * a1
                m22 += x2 * a2
                m23 += x2 * a3
                m30 += x3 * a0
                m31 += x3 * a1
                m32 += x3 * a2
                m33 += x3 * a3
        H = Hp[k]
        H[0, 0], H[0, 1], H[0, 2], H[0, 3] = m00 + h00, m01 + h01, m02 + h02, m03 + h03
        H[1, 0], H[1, 1], H[1, 2], H[1, 3] = m10 + h01, m11 + (h11 + wS[p, k] * ms[k]), m12 + h12, m13
        H[2, 0], H[2, 1], H[2, 2], H[2, 3] = m20 + h02, m21 + h12, m22, m23
        H[3, 0], H[3, 1], H[3, 2], H[3, 3] = m30 + h03, m31, m32, m33
        g1 -= lS[p, k] * ms[k]
        if k == K - 1:
            g0 -= yE[p, 0]
            g1 -= yE[p, 1]
            g2 -= yE[p, 2]
        q = th[k]
        H5p[1, 3] += g0 * q
        H5p[2, 3] += g0 * q * t + g1 * q
        H5p[3, 3] += g0 * q * q * sdd + g1 * q * q * Jp
        H5p[3, 4] += g0 * q * t * t / 2 + g1 * q * t + g2 * q
    H5p[3, 1], H5p[3, 2], H5p[4, 3] = H5p[1, 3], H5p[2, 3], H5p[3, 4]


@_njit
def lagrangian_blocks(Pk, st, J, B, G, u, w, wS, lS, yE, th, mv, ms):  # pragma: no cover - compiled
    """Per point, ``Hy = sum u d2q/dy2 + G^T diag(w) G`` (P, K, 4, 4) and, per piece, the
    y-gradient times the second derivatives of y (P, 5, 5) (see ``jerk_ipm._condensed``).
    The sums run over (joint, row) in that order in scalar accumulators, over each row's
    nonzero pattern of ``G`` (velocity: y0, y1; acceleration: y0-y2; jerk: y0-y3)."""
    P, K = G.shape[0], G.shape[1]
    Hy, H5 = np.zeros((P, K, 4, 4)), np.zeros((P, 5, 5))
    for p in range(P):
        _piece_hessian(Pk, st, J, B, G, u, w, wS, lS, yE, th, mv, ms, p, Hy[p], H5[p])
    return Hy, H5


@_njit
def ratio(v, dv):  # pragma: no cover - compiled
    """``min(-v / dv)`` over ``dv < 0`` (inf if none); flat arrays."""
    out = np.inf
    for i in range(v.shape[0]):
        if dv[i] < 0.0:
            r = -v[i] / dv[i]
            if r < out:
                out = r
    return out


@_njit
def slack_step(lam, s, r, dc, t):  # pragma: no cover - compiled
    """The slack and multiplier steps of one row group (flat arrays): ``ds = dc - r``,
    ``dl = (t - lam s - lam ds) / s``, and ``min(-s / ds)``, ``min(-lam / dl)`` over the
    negative steps (inf if none). Two passes: the steps (no branch: vectorized), then the
    ratios (selects instead of branches); the same numbers as one branching pass, ~2x faster."""
    n = s.shape[0]
    ds, dl = np.empty(n), np.empty(n)
    for i in range(n):
        a = dc[i] - r[i]
        ds[i] = a
        dl[i] = (t - lam[i] * s[i] - lam[i] * a) / s[i]
    rp, rd = np.inf, np.inf
    for i in range(n):
        a, b = ds[i], dl[i]
        rp = min(rp, -s[i] / a if a < 0.0 else np.inf)
        rd = min(rd, -lam[i] / b if b < 0.0 else np.inf)
    return ds, dl, rp, rd


@_njit
def merit(s, d, mk):  # pragma: no cover - compiled
    """``(sum mk |s - d|, sum mk log s, min s)`` over flat arrays."""
    th, lg, lo, prod, cnt = 0.0, 0.0, np.inf, 1.0, 0
    for i in range(s.shape[0]):
        if mk[i] != 0.0:
            th += abs(s[i] - d[i])
            if s[i] > 0.0:
                prod *= s[i]  # one log per 8 slacks (in (1e-30, 1e3): no under- or overflow)
                cnt += 1
                if cnt == 8 or not 1e-200 < prod < 1e200:
                    lg += np.log(prod)
                    prod, cnt = 1.0, 0
        if s[i] < lo:
            lo = s[i]
    return th, lg + np.log(prod), lo


def keep_mask(fixed: np.ndarray) -> np.ndarray:
    """(8, N) 0/1: band entries whose row and column are both free."""
    N = fixed.size
    keep = np.zeros((NLOC, N))
    for d in range(NLOC):
        r = np.arange(N) + d
        ok = r < N
        keep[d, ok] = (~fixed[ok] & ~fixed[r[ok]]).astype(float)
    return keep


__all__ = ["COMPILED", "SHIFT_FLOOR", "assemble", "first_shift", "keep_mask", "lagrangian_blocks", "merit",
           "newton_band", "ratio", "rows", "slack_step"]
