"""Compiled exact feasible window of one synchronized group (numba): :func:`.window.feasible_window`.

The method of the numpy reference :func:`.window.feasible_window_numpy` (the positive roots of
``g(0, T)``, ``g(1, T)`` and of a T-polynomial vanishing where g has a double root in u, for every
trimmed constraint polynomial g, and the same log grid, are the candidates; one exact margin
classifies each gap; each edge is polished on the exact margin) with: ``Disc_u(g)(T)`` expanded
exactly (:func:`_resultant`; Why: each coefficient's rounding error is relative to its own
terms, so roots decades apart need no interpolation circle near each, as the reference's
``Res_u(g, g_u)`` does); its positive roots found without eigenvalues (:func:`_pos_roots`),
near-double ones kept (liberal, as the reference keeps roots with ``|imag| <= 1e-3 |root|``:
extra candidates are harmless, a missed one would be a bug); the gaps classified by a cheap
sound screen (:func:`_screen`), the exact margin of :mod:`.jit` where it cannot decide.
Called by :func:`.window.feasible_window_compiled` (workspaces: :func:`.window._kernel_work`).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import _mg
from .jit_margin import _njit, _prep_into

EPS = 2.220446049250313e-16
NC = 9  # constraints per joint at most: lo, hi, +-v, +-a, +-j, overshoot
MAXR = 8  # rows in u of a constraint (degree 7)
CAP = 96  # roots of one level of the cascade at most (degree 42: <= 42 roots + 42 touches)
LIB = 1e-5  # near-double roots kept: |p(c)| <= LIB c^2 |p''(c)| at a critical point c


# ----------------------------------------------------------------------- constraint polynomials
@_njit(error_model="numpy", inline="always")
def _axpy(G, c, rows, sg, H, add, r):
    """G[c, :rows] = sg H[:rows]; G[c, 0, r] += add (loops: array expressions compiled ~10x slower)."""
    for i in range(rows):
        for k in range(4):
            G[c, i, k] = sg * H[i, k]
    G[c, 0, r] += add


@_njit(error_model="numpy")
def _constraints(Y, j, PK, G, nr):
    """:func:`.window.constraint_polys` of joint j into G[c, :nr[c], :4]; returns the count."""
    D1, m1 = Y.shape[1], Y.shape[2]
    H = G[NC]  # scratch block: y, then its u-derivatives
    for i in range(D1):
        for k in range(4):
            H[i, k] = Y[j, i, k] if k < m1 else 0.0
    nc, s = 0, PK[j, 7]
    for q in range(2):  # y - lo >= 0, hi - y >= 0
        bound, sg = PK[j, 2 + q], 1.0 - 2.0 * q
        if np.isfinite(bound):
            _axpy(G, nc, D1, sg, H, -sg * bound, 0)
            nr[nc], nc = D1, nc + 1
    for r in range(1, 4):  # L T^r -+ y^(r) >= 0
        rows, L = D1 - r, PK[j, 3 + r]
        for i in range(rows):
            for k in range(4):
                H[i, k] = H[i + 1, k] * (i + 1)
        for sg in (1.0, -1.0):
            if np.isfinite(L) and rows > 0:
                _axpy(G, nc, rows, sg, H, L, r)
                nr[nc], nc = rows, nc + 1
        if r == 1 and s != 0:  # s y' >= 0
            _axpy(G, nc, rows, s, H, 0.0, 1)
            nr[nc], nc = rows, nc + 1
    return nc


@_njit(error_model="numpy")
def _trim(G, c, n, C, Qw):
    """:func:`.window._trim` of G[c, :n] into C; returns (rows, degree in T)."""
    tol = 1e-300
    for i in range(n):
        for k in range(4):
            tol = max(tol, abs(G[c, i, k]))
    tol *= 1e-13
    for i in range(n):
        for k in range(4):
            C[i, k] = G[c, i, k] if abs(G[c, i, k]) > tol else 0.0
    while n > 1 and C[n - 1, 0] == 0 and C[n - 1, 1] == 0 and C[n - 1, 2] == 0 and C[n - 1, 3] == 0:
        n -= 1
    while n > 1 and C[0, 0] == 0 and C[0, 1] == 0 and C[0, 2] == 0 and C[0, 3] == 0:  # factor u out
        for i in range(n * 4 - 4):
            C[i // 4, i % 4] = C[i // 4 + 1, i % 4]
        n -= 1
    while True:  # factor (1 - u) out (synthetic division); Qw[-1] = the column sums, g(1, T)
        for k in range(4):
            Qw[MAXR - 1, k] = 0.0
            for i in range(n):
                Qw[MAXR - 1, k] += C[i, k]
        if n <= 1 or not (abs(Qw[MAXR - 1, 0]) <= tol * n and abs(Qw[MAXR - 1, 1]) <= tol * n
                          and abs(Qw[MAXR - 1, 2]) <= tol * n and abs(Qw[MAXR - 1, 3]) <= tol * n):
            break
        n -= 1
        for k in range(4):
            Qw[n - 1, k] = -C[n, k]
            for i in range(n - 1, 0, -1):
                Qw[i - 1, k] = Qw[i, k] - C[i, k]
            for i in range(n):
                C[i, k] = Qw[i, k]
    dT = 0
    for i in range(n):
        for k in range(4):
            dT = k if C[i, k] != 0 and k > dT else dT
    return n, dT


@_njit(error_model="numpy")
def _resultant(C, n, dT, B, M, a):
    """``+- du^(du - 2) Disc_u(g)(T)`` of g = C[:n] (u-degree du = n - 1 >= 2) into a[:deg + 1];
    returns deg = (du - 1) 2 dT. The determinant of the Bezout matrix of p = g_u and
    q = du g - u g_u (both of u-degree du - 1; common roots: the double roots of g)."""
    du, e = n - 1, 2 * dT
    N = du - 1
    for i in range(N):
        for j in range(N):
            for q in range(e + 1):
                B[i, j, q] = 0.0
            for k in range(min(i, N - 1 - j) + 1):
                x, y = j + k + 1, i - k  # p_x q_y - q_x p_y
                for r in range(dT + 1):
                    px, qx = (x + 1) * C[x + 1, r], (du - x) * C[x, r]
                    for w in range(dT + 1):
                        B[i, j, r + w] += px * ((du - y) * C[y, w]) - qx * ((y + 1) * C[y + 1, w])
    M[0, 0] = 1.0
    for mask in range(1, 1 << N):  # minors of rows ``mask`` and the first popcount columns
        k = 0
        for r in range(N):
            k += (mask >> r) & 1
        col, dm, ds = k - 1, k * e, (k - 1) * e
        for p in range(dm + 1):
            M[mask, p] = 0.0
        t = 0
        for r in range(N):
            if not (mask >> r) & 1:
                continue
            sub = mask ^ (1 << r)
            sg = 1.0 if t % 2 == 0 else -1.0
            t += 1
            for p in range(ds + 1):
                x = sg * M[sub, p]
                if x == 0.0:
                    continue
                for q in range(e + 1):
                    M[mask, p + q] += B[r, col, q] * x
    full, deg = (1 << N) - 1, N * e
    for p in range(deg + 1):
        a[p] = M[full, p]
    return deg


# ----------------------------------------------------------------------- positive real roots
@_njit(error_model="numpy")
def _root(D, k, nk, lo, hi, flo):
    """Root in (lo, hi) of row k of D (nk coefficients, a sign change, flo = value at lo) by
    Newton, safeguarded by bisection (geometric while hi > 4 lo), to a bracket of a few ulps."""
    x = math.sqrt(lo * hi) if hi > 4 * lo else 0.5 * (lo + hi)
    dx_old, neg = hi - lo, flo < 0
    for _ in range(300):
        f, df = D[k, nk - 1], 0.0
        for i in range(nk - 2, -1, -1):
            df = df * x + f
            f = f * x + D[k, i]
        if f == 0:
            return x
        lo, hi = (x, hi) if (f < 0) == neg else (lo, x)
        if hi - lo <= 4 * EPS * hi:
            return 0.5 * (lo + hi)
        xn = x - f / df if df != 0 else lo
        if not (lo < xn < hi) or abs(2 * f) > abs(dx_old * df):
            xn = math.sqrt(lo * hi) if hi > 4 * lo else 0.5 * (lo + hi)
        dx_old = abs(xn - x)
        if xn == x:
            return x
        x = xn
    return x


@_njit(error_model="numpy")
def _ev(D, k, nk, x):
    v = 0.0
    for i in range(nk - 1, -1, -1):
        v = v * x + D[k, i]
    return v


@_njit(error_model="numpy")
def _cascade(m, tlo, thi, D, P, Qr):
    """Real roots in (tlo, thi) of p(t) = sum D[0, i] t^i (degree m >= 1): (count, array).

    A derivative cascade (as :mod:`optitraj.extrema_kernel`): row k of D holds p^(k) / k!, monotone
    between consecutive roots of row k + 1, so a sign change brackets its one root there. Level
    0 also keeps critical points c with ``|p(c)| <= LIB c^2 |p''(c)|`` (a pair ``c +- i y``,
    ``y <~ 4e-3 c``: near-double roots, kept as the reference keeps near-real ones)."""
    for k in range(1, m + 1):
        for i in range(m - k + 1):
            D[k, i] = D[k - 1, i + 1] * ((i + 1) / k)
    npt = 0  # the constant row m has no root
    for k in range(m - 1, -1, -1):
        nk = m - k + 1
        cnt = 0
        x0, f0 = tlo, _ev(D, k, nk, tlo)
        for i in range(npt + 1):
            x1 = P[i] if i < npt else thi
            f1 = _ev(D, k, nk, x1)
            if f0 != 0 and f1 != 0 and (f0 < 0) != (f1 < 0):
                Qr[cnt] = _root(D, k, nk, x0, x1, f0)
                cnt += 1
            if i < npt and (f1 == 0 or (k == 0 and m >= 2 and
                                        abs(f1) <= 2 * LIB * x1 * x1 * abs(_ev(D, 2, m - 1, x1)))):
                Qr[cnt] = x1
                cnt += 1
            x0, f0 = x1, f1
        P, Qr, npt = Qr, P, cnt
    return npt, P


@_njit(error_model="numpy")
def _pos_roots(a, n, lq, D, P, Qr, out, no):
    """Positive real roots of sum a[k] T^k (k <= n) and near-double ones (:func:`_cascade`),
    appended to out[no:]; returns the new count (-1: out is full)."""
    nl, nh = -1, -1
    for k in range(n + 1):
        nl, nh = (k if nl < 0 else nl, k) if a[k] != 0 else (nl, nh)
    if nl < 0 or nh == nl:
        return no
    m = nh - nl
    for k in range(m + 1):
        lq[k] = math.log(abs(a[nl + k])) if a[nl + k] != 0 else -np.inf
    lu, ll = -np.inf, -np.inf  # Fujiwara bounds of the roots and of the reversed polynomial's
    for k in range(1, m + 1):
        lu, ll = max(lu, (lq[m - k] - lq[m]) / k), max(ll, (lq[k] - lq[0]) / k)
    logU, logL = math.log(2.0) + lu, -math.log(2.0) - ll
    if not (np.isfinite(logU) and np.isfinite(logL)):
        return -1
    half = min(46.0, 645.0 / m)  # |t| <= e^half in a chunk: t^m stays finite
    c0 = logL
    while c0 < logU:
        c1 = min(c0 + 2 * half, logU)
        ls = 0.5 * (c0 + c1)
        top = -np.inf
        for k in range(m + 1):
            top = max(top, lq[k] + k * ls)
        for k in range(m + 1):
            D[0, k] = math.copysign(math.exp(lq[k] + k * ls - top), a[nl + k]) if a[nl + k] != 0 else 0.0
        cnt, R = _cascade(m, math.exp(c0 - ls), math.exp(c1 - ls), D, P, Qr)
        if no + cnt > out.size:
            return -1
        for i in range(cnt):
            out[no + i] = R[i] * math.exp(ls)
        no, c0 = no + cnt, c1 - 1e-3 if c1 < logU else c1  # (overlap: no root lost at a seam)
    return no


# ----------------------------------------------------------------------- the window
@_njit(error_model="numpy")
def _grid_range(S0, S1, LO, VM, AM, JM):
    """(lo, hi) of :func:`.window.scale_radii` (0.1x the smallest and 10x the largest
    :func:`.poly.char_scales` of the group; (1, 1) when none is defined)."""
    smin, smax = np.inf, -np.inf  # (S0, S1 padded to >= 3 orders)
    for j in range(S0.shape[1]):
        D = abs(S1[0, j, 0] - S0[0, j, 0])
        v, ac, tiny = max(abs(S0[0, j, 1]), abs(S1[0, j, 1])), max(abs(S0[0, j, 2]), abs(S1[0, j, 2])), 1e-12
        v, ac = (v if v > tiny * max(1.0, D) else 0.0), (ac if ac > tiny * max(1.0, D) else 0.0)
        cs = (D / VM[0, j], math.sqrt(D / AM[0, j]), np.cbrt(D / JM[0, j]), v / AM[0, j],
              D / v if v > 0 else 0.0, math.sqrt(D / ac) if ac > 0 else 0.0, v / ac if ac > 0 else 0.0)
        for c in cs:
            if np.isfinite(c) and c > 0:
                smin, smax = min(smin, c), max(smax, c)
    return (1.0, 1.0) if smin == np.inf else (0.1 * smin, 10.0 * smax)


@_njit(error_model="numpy")
def _bern(w, o, n, BT, sc):
    """(min, max) of the Bernstein coefficients on [0, 1] of sum w[o + i] (sc u)^i, i < n."""
    mn, mx = np.inf, -np.inf
    for k in range(n):
        b, f = 0.0, 1.0
        for i in range(k + 1):
            b += BT[n - 1, k, i] * (w[o + i] * f)
            f *= sc
        mn, mx = min(mn, b), max(mx, b)
    return mn, mx


@_njit(error_model="numpy")
def _samples(w, o, n):
    """(sum |w[o + i]|, min, max over u = 0, 1/4, ..., 1) of sum w[o + i] u^i, i < n."""
    sig, mn, mx = 0.0, np.inf, -np.inf
    for i in range(n):
        sig += abs(w[o + i])
    for q in range(5):
        v = 0.0
        for i in range(n - 1, -1, -1):
            v = v * (0.25 * q) + w[o + i]
        mn, mx = min(mn, v), max(mx, v)
    return sig, mn, mx


@_njit(error_model="numpy")
def _screen(Y, Yr, PK, T, w, BT):
    """Cheap sign of the exact margin at T: -1 when a constraint fails clearly at one of the
    samples u = 0, 1/4, ..., 1 (the margin is then < 0), +1 when Bernstein bounds prove every
    constraint with room (it is then > 0; the no-overshoot one on the two halves with the end
    roots divided out, as the margin evaluates it), 0 undecided. Why: the general exact margin
    finds extrema of degree > 4 by eigenvalues (~15 us a joint at degree 7)."""
    n, D1, m1 = Y.shape
    res = 1
    for j in range(n):
        lo, hi, s = PK[j, 2], PK[j, 3], PK[j, 7]
        for i in range(D1):  # coefficients of y and of z(w) = y(1 - w) at T
            t, tr = 0.0, 0.0
            for k in range(m1 - 1, -1, -1):
                t, tr = t * T + Y[j, i, k], tr * T + Yr[j, i, k]
            w[i], w[D1 + i] = t, tr
        for r in range(4):
            nq, L = D1 - r, PK[j, 3 + r] if r > 0 else np.nan
            for i in range(nq if r > 0 else 0):
                w[i], w[D1 + i] = w[i + 1] * (i + 1), (w[D1 + i + 1] * (i + 1) if r == 1 else w[D1 + i])
            if nq <= 0 or not ((np.isfinite(lo) or np.isfinite(hi)) if r == 0 else (np.isfinite(L) or r == 1 and s != 0)):
                continue
            sig, smn, smx = _samples(w, 0, nq)
            bmn, bmx = _bern(w, 0, nq, BT, 1.0) if res != 0 and (r == 0 or np.isfinite(L)) else (0.0, 0.0)
            if r == 0:
                for bd, sg in ((lo, 1.0), (hi, -1.0)):
                    if np.isfinite(bd):
                        tl = 1e-9 * (sig + abs(bd))
                        if sg * ((smn if sg > 0 else smx) - bd) < -tl:
                            return -1
                        res = res if sg * ((bmn if sg > 0 else bmx) - bd) >= tl else 0
                continue
            if np.isfinite(L):
                LT = L * T ** r
                tl = 1e-9 * (LT + sig)
                if max(abs(smn), abs(smx)) > LT + tl:
                    return -1
                res = res if max(abs(bmn), abs(bmx)) <= LT - tl else 0
            if r == 1 and s != 0:
                if min(s * smn, s * smx) < -1e-6 * sig:
                    return -1
                if res == 0:  # (undecided already: the certificate cannot help)
                    continue
                a0, a1, P = int(PK[j, 0]), int(PK[j, 1]), max(abs(smn), abs(smx))
                f0, f1 = _bern(w, a0, nq - a0, BT, 0.5)  # s y' / u^k0 on [0, 1/2]
                r0, r1 = _bern(w, D1 + a1, nq - a1, BT, 0.5)  # s y'(1 - w) = -s z'(w), / w^k1
                sr = 0.0
                for i in range(nq):
                    sr += abs(w[D1 + i])
                if not (min(s * f0, s * f1) >= 0 and min(-s * r0, -s * r1) >= 0 and max(sig, sr) <= 1e3 * P):
                    res = 0
    return res


@_njit(error_model="numpy")
def _m(Y, Yr, PK, S, T, stop):
    """:func:`.jit._mg`'s margin, not inlined (Why: one compiled copy of it, not three)."""
    return _mg(Y, Yr, PK, S, T, stop)[0]


@_njit(error_model="numpy")
def _polish(Y, Yr, PK, S, lo, hi, left, rtol):
    """Bracket [lo, hi] of a feasibility edge (``left``: lo is feasible) shrunk to rtol.

    Regula falsi on the exact margin, bisection (geometric while hi > 4 lo) when the bracket
    does not halve in 3 steps. Why not the bisection of :func:`.jit.bisect_edges`: ~8 margins an
    edge instead of ~45, the same answer (the feasible end of a bracket of width rtol)."""
    flo, fhi = _m(Y, Yr, PK, S, lo, -np.inf), _m(Y, Yr, PK, S, hi, -np.inf)
    wid, age, side = hi - lo, 0, 0
    for _ in range(200):
        if hi - lo <= rtol * hi:
            break
        if age >= 3 or hi > 4 * lo or not (np.isfinite(flo) and np.isfinite(fhi)) or flo == fhi:
            x = math.sqrt(lo * hi) if hi > 4 * lo else 0.5 * (lo + hi)
        else:
            d = 0.25 * rtol * hi
            x = min(max((lo * fhi - hi * flo) / (fhi - flo), lo + d), hi - d)
        f = _m(Y, Yr, PK, S, x, -np.inf)
        if (f >= 0) == left:  # Illinois: halve the value at an end kept twice
            lo, flo, fhi, side = x, f, fhi * 0.5 if side == 1 else fhi, 1
        else:
            hi, fhi, flo, side = x, f, flo * 0.5 if side == -1 else flo, -1
        wid, age = (hi - lo, 0) if hi - lo <= 0.5 * wid else (wid, age + 1)
    return lo, hi


@_njit(error_model="numpy")
def _window(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, rtol, W, X):
    """Feasible window of group 0 (arrays as :func:`.jit._solve`): (status, lo, hi) with the
    intervals [lo[i], hi[i]]; status 1: not decided here (use the numpy reference)."""
    Y, Yr, k0, k1, PK, S, SB, Qs = W
    G, nr, C, Qw, B, M, a, lq, D, P, Qr, BT = X
    none = np.empty(0)
    bad, _, _ = _prep_into(S0, S1, 0, inv, m, SGN, LO, HI, VM, AM, JM, Y, Yr, k0, k1, PK)
    if bad:  # a wrong-way start or arrival: every T overshoots (every margin is -1)
        return 0, none, none
    n = Y.shape[0]
    r0, r1 = _grid_range(S0, S1, LO, VM, AM, JM)
    ng = 30 * (int(math.log10(r1 / r0)) + 6) + 1
    cand = np.empty(ng + n * NC * (8 + 4 * CAP))
    g0, g1 = math.log(r0 * 1e-3), math.log(r1 * 1e3)
    for i in range(ng):  # the reference's log grid (extra candidates are harmless)
        cand[i] = math.exp(g0 + (g1 - g0) * (i / (ng - 1)))
    cnt = ng
    for j in range(n):
        nc = _constraints(Y, j, PK, G, nr)
        for c in range(nc):
            rows, dT = _trim(G, c, nr[c], C, Qw)
            for side in range(3):  # g(0, T), g(1, T) (the column sums), Disc_u(g)(T) if du >= 2
                for k in range(4 if side < 2 else 0):
                    a[k] = C[0, k] if side == 0 else Qw[MAXR - 1, k]
                if side < 2 or (rows >= 3 and dT > 0):
                    cnt = _pos_roots(a, 3 if side < 2 else _resultant(C, rows, dT, B, M, a), lq, D, P, Qr, cand, cnt)
                if cnt < 0:
                    return 1, none, none
    cs = np.sort(cand[:cnt])
    u = 0
    for i in range(cnt):  # unique, finite, positive
        x = cs[i]
        if x > 0 and np.isfinite(x) and (u == 0 or x != cs[u - 1]):
            cs[u], u = x, u + 1
    if u == 0:
        cs[0], u = 1.0, 1
    nt = u + 1
    tests = np.empty(nt)
    ok = np.empty(nt, np.bool_)
    for i in range(nt):
        tests[i] = T = 0.5 * cs[0] if i == 0 else (2.0 * cs[u - 1] if i == u else math.sqrt(cs[i - 1] * cs[i]))
        sc = _screen(Y, Yr, PK, T, a, BT)  # (Why first: 1.5x faster at degree 5, 10x at 7)
        ok[i] = sc > 0 or (sc == 0 and _m(Y, Yr, PK, S, T, 0.0) >= 0)
    lo_o, hi_o = np.empty(nt), np.empty(nt)
    k, start = 0, 0.0 if ok[0] else np.nan
    for i in range(nt - 1):
        if ok[i] != ok[i + 1]:
            lo, hi = _polish(Y, Yr, PK, S, tests[i], tests[i + 1], ok[i], rtol)
            if ok[i]:
                lo_o[k], hi_o[k], k = start, lo, k + 1
            else:
                start = hi
    if ok[nt - 1]:
        lo_o[k], hi_o[k], k = start, np.inf, k + 1
    return 0, lo_o[:k], hi_o[:k]
