"""The LP steps' collocated rows and their Jacobian, compiled (:func:`piece_rows`).

The same rows as :func:`.jerk_rows._piece_function` (the joint velocity and acceleration at the
first four collocation points of a piece, the jerk at all five, the path speed at the three
interior ones; in that order) and their derivatives with respect to the piece's ``(h, s0, v0,
a0, j)``, written out by hand in the same normalized variable (``w (s - knot)``, coefficients
``c_m / w^m``) instead of CasADi's expression graph mapped over the pieces. Why: at 693 time
pieces (100 waypoints) CasADi's mapped function took ~7 ms per LP step, ~3 % of the jerk law's
time; this loop ~0.3 ms (docs/path_timing.md, issue 28, session 9). The numbers agree with
CasADi's to round-off, not to the bit (tests/test_path_jerk_lp.py); without numba the LP steps
keep CasADi's function.
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import _njit


@_njit
def piece_rows(h, s0, v0, a0, j, kn, cs, w, taus, n, D):  # pragma: no cover - compiled
    """Rows ``g`` (rows, P) and Jacobian ``jac`` (rows, P, 5; columns ``h, s0, v0, a0, j``) of
    the P pieces; ``cs`` (n, D P): piece p's ascending coefficients in ``s - kn[p]`` in columns
    ``D p .. D p + D - 1``; ``taus`` the collocation points (both ends included)."""
    P, K = h.size, taus.size
    ns, nsp = K - 1, K - 2  # points of the v / a rows, of the s' rows
    nrow = 2 * ns * n + K * n + nsp
    g = np.zeros((nrow, P))
    jac = np.zeros((nrow, P, 5))
    C = np.empty((n, D))
    b = np.zeros((5, D))  # b[r, m] = d^r (S^m) / dS^r
    dS, dV, dA = np.empty(5), np.empty(5), np.empty(5)
    for p in range(P):
        wp = w[p]
        for i in range(n):
            f = 1.0
            for m in range(D):
                C[i, m] = cs[i, D * p + m] / f
                f *= wp
        for k in range(K):
            th = taus[k]
            t = th * h[p]
            sg = s0[p] - kn[p] + v0[p] * t + a0[p] * t * t / 2 + j[p] * t * t * t / 6
            sd = v0[p] + a0[p] * t + j[p] * t * t / 2
            sdd = a0[p] + j[p] * t
            S, V, A, Jn = wp * sg, wp * sd, wp * sdd, wp * j[p]
            # d(S, V, A) / d(h, s0, v0, a0, j); dJn / dj = w
            dS[0], dS[1], dS[2], dS[3], dS[4] = wp * th * sd, wp, wp * t, wp * t * t / 2, wp * t * t * t / 6
            dV[0], dV[1], dV[2], dV[3], dV[4] = wp * th * sdd, 0.0, wp, wp * t, wp * t * t / 2
            dA[0], dA[1], dA[2], dA[3], dA[4] = wp * th * j[p], 0.0, 0.0, wp, wp * t
            for m in range(D):  # b[r, m] = m! / (m - r)! S^(m - r); 0 for r > m (never written)
                fac = 1.0
                for r in range(min(m, 4) + 1):
                    b[r, m] = fac * S ** (m - r) if m > r else fac
                    fac *= m - r
            V2 = V * V
            for i in range(n):
                # the basis sums of the module docstring: v = sum C_m b1 V, a = sum C_m (b1 A + b2 V^2),
                # jerk = sum C_m (b1 Jn + 3 b2 V A + b3 V^3); c1 .. c4 = sum C_m b_r
                c1 = c2 = c3 = c4 = 0.0
                for m in range(1, D):
                    cm = C[i, m]
                    c1 += cm * b[1, m]
                    c2 += cm * b[2, m]
                    c3 += cm * b[3, m]
                    c4 += cm * b[4, m]
                qv = c1 * V
                qa = c1 * A + c2 * V2
                qj = c1 * Jn + 3 * c2 * V * A + c3 * V2 * V
                # partials in (S, V, A, Jn)
                vS, vV = c2 * V, c1
                aS, aV, aA = c2 * A + c3 * V2, 2 * c2 * V, c1
                jS, jV, jA, jJ = c2 * Jn + 3 * c3 * V * A + c4 * V2 * V, 3 * c2 * A + 3 * c3 * V2, 3 * c2 * V, c1
                rj = 2 * ns * n + k * n + i
                g[rj, p] = qj
                for c in range(5):
                    jac[rj, p, c] = jS * dS[c] + jV * dV[c] + jA * dA[c]
                jac[rj, p, 4] += jJ * wp
                if k < ns:
                    rv, ra = k * n + i, ns * n + k * n + i
                    g[rv, p] = qv
                    g[ra, p] = qa
                    for c in range(5):
                        jac[rv, p, c] = vS * dS[c] + vV * dV[c]
                        jac[ra, p, c] = aS * dS[c] + aV * dV[c] + aA * dA[c]
            if 0 < k < K - 1:
                rs = 2 * ns * n + K * n + k - 1
                g[rs, p] = sd
                jac[rs, p, 0], jac[rs, p, 1], jac[rs, p, 2] = th * sdd, 0.0, 1.0
                jac[rs, p, 3], jac[rs, p, 4] = t, t * t / 2
    return g, jac
