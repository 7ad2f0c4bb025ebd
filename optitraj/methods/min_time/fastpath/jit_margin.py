"""Compiled exact margin of one synchronized group (numba), used by :mod:`.jit`.

Compiled twins of :mod:`.scalar`'s ``_crit``, ``_extrema`` and ``_Group`` (state tensors and
end data, exact margin of a motion time, slope of the binding rate constraint). Without numba
the decorator is the identity (plain Python, slow but correct).
"""

from __future__ import annotations

import math

import numpy as np

from .margins import OVERSHOOT_TOL

try:  # Why optional: numba is a large dependency; everything works without it, only slower
    import numba as _nb
except ImportError:  # pragma: no cover - exercised where numba is absent
    _nb = None


def _njit(**kw):
    """``numba.njit(cache=True, **kw)``, or the identity without numba."""
    if _nb is None:
        return lambda f: f
    return _nb.njit(cache=True, **kw)


# ----------------------------------------------------------------------- polynomial helpers
# Why (array, offset, length) arguments instead of slices: every slice is a reference-counted
# view, and their creation was most of the cost of a small polynomial's extrema.
@_njit(error_model="numpy", inline="always")
def _ev(a, o, n, u):
    """sum_i a[o + i] u^i, i < n (Horner)."""
    out = 0.0
    for i in range(n - 1, -1, -1):
        out = out * u + a[o + i]
    return out


@_njit(error_model="numpy", inline="always")
def _der(a, o, n, b, ob):
    """Derivative of a[o: o + n] written to b[ob: ob + n - 1] (in place when b, ob = a, o)."""
    for i in range(1, n):
        b[ob + i - 1] = i * a[o + i]


# ----------------------------------------------------------------------- scalar root helpers
@_njit(error_model="numpy", inline="always")
def _quad_s(a, b, c):
    """Real roots of a u^2 + b u + c (numerically stable form; a complex pair gives its real
    part): (count, r0, r1)."""
    disc = b * b - 4 * a * c
    if disc < 0:
        return 1, -b / (2 * a), 0.0
    sq = math.sqrt(disc)
    q = -0.5 * (b + (sq if b >= 0 else -sq))
    if q != 0:
        return 2, q / a, c / q
    return 1, q / a, 0.0


@_njit(error_model="numpy", inline="always")
def _cubic_s(a, b, c, d):
    """Real roots of a u^3 + b u^2 + c u + d (closed form; two for a positive discriminant:
    the real root and the complex pair's real part): (count, r0, r1, r2)."""
    B, C, D = b / a, c / a, d / a
    p = C - B * B / 3.0
    q = (2.0 * B * B / 27.0 - C / 3.0) * B + D
    disc = 0.25 * q * q + p * p * p / 27.0
    if disc > 0:
        A = -math.copysign(1.0, q) * np.cbrt(0.5 * abs(q) + math.sqrt(disc))
        t = A + (-p / (3.0 * A) if A != 0 else 0.0)
        return 2, t - B / 3.0, -0.5 * t - B / 3.0, 0.0
    if p >= 0:
        return 1, -B / 3.0, 0.0, 0.0
    m = 2.0 * math.sqrt(-p / 3.0)
    phi = math.acos(max(-1.0, min(1.0, 1.5 * q / p * math.sqrt(-3.0 / p)))) / 3.0
    # Why cos/sin and the rotation by 2 pi / 3 instead of three cosines: two trig calls fewer
    # (the cubic was the costliest step of a margin); the Newton polish absorbs the round-off
    cp, sp = m * math.cos(phi), m * (0.8660254037844386 * math.sin(phi))
    return 3, cp - B / 3.0, -0.5 * cp + sp - B / 3.0, -0.5 * cp - sp - B / 3.0


@_njit(error_model="numpy", inline="always")
def _quad(a, b, c, out, n):
    """:func:`_quad_s`, the roots written to out[n:]; returns n + count."""
    k, r0, r1 = _quad_s(a, b, c)
    out[n] = r0
    if k > 1:
        out[n + 1] = r1
    return n + k


@_njit(error_model="numpy", inline="always")
def _cubic(a, b, c, d, out, n):
    """:func:`_cubic_s`, the roots written to out[n:]; returns n + count."""
    k, r0, r1, r2 = _cubic_s(a, b, c, d)
    out[n] = r0
    if k > 1:
        out[n + 1] = r1
    if k > 2:
        out[n + 2] = r2
    return n + k


@_njit(error_model="numpy", inline="always")
def _upd(v, u, mn, un, mx, ux):
    if v < mn:
        mn, un = v, u
    if v > mx:
        mx, ux = v, u
    return mn, un, mx, ux


@_njit(error_model="numpy")
def _crit(a, do, nd, to):
    """Candidate roots in [0, 1] of d = a[do: do + nd] (ascending), as :func:`.scalar._crit`.

    Workspace a[to:] (>= 3 deg + 2 entries): the roots are left at ``a[to + deg + q]``,
    q < count (returned)."""
    deg = nd - 1
    if deg < 1:
        return 0
    scale = 1e-300
    for i in range(nd):
        scale = max(scale, abs(a[do + i]))
    top = a[do + deg]
    lead = top if abs(top) >= 1e-14 * scale else 1e-14 * scale
    _der(a, do, nd, a, to)  # dd at a[to: to + deg]
    ro = to + deg
    d0 = a[do]
    if deg == 1:
        a[ro] = -d0 / lead
        nr = 1
    elif deg == 2:
        nr = _quad(lead, a[do + 1], d0, a, ro) - ro
    elif deg == 3:
        nr = _cubic(lead, a[do + 2], a[do + 1], d0, a, ro) - ro
        if abs(top) < 1e-6 * scale and a[do + 2] != 0:
            nr = _quad(a[do + 2], a[do + 1], d0, a, ro + nr) - ro
    else:  # companion eigenvalues as np.roots (complex: numba's real eigvals rejects complex pairs)
        A = np.zeros((deg, deg), np.complex128)
        for i in range(deg):
            A[0, i] = -a[do + deg - 1 - i] / lead
        for i in range(1, deg):
            A[i, i - 1] = 1.0
        rr = np.linalg.eigvals(A)
        nr = deg
        for i in range(nr):
            a[ro + i] = rr[i].real
    no = 0
    for i in range(nr):
        x = a[ro + i]
        if not (-1e-9 <= x <= 1 + 1e-9):  # (also drops NaN)
            continue
        for _ in range(2 if deg > 3 else 1):
            g = _ev(a, to, deg, x)
            if abs(g) > 1e-300:
                x = x - _ev(a, do, nd, x) / g
        a[ro + no] = min(max(x, 0.0), 1.0)  # (no <= i: compaction in place)
        no += 1
    return no


@_njit(error_model="numpy")
def _extrema(a, o, n, to):
    """(min, u_min, max, u_max) of c = a[o: o + n] on [0, 1], first extremal candidate as in
    Python; workspace a[to:] (>= 4 n entries)."""
    s = 0.0
    for i in range(n):
        s += a[o + i]
    c0 = a[o]
    mn, un, mx, ux = _upd(s, 1.0, c0, 0.0, c0, 0.0)
    if n > 2:
        _der(a, o, n, a, to)
        nr = _crit(a, to, n - 1, to + n - 1)
        ro = to + n - 1 + n - 2
        for q in range(nr):
            u = a[ro + q]
            mn, un, mx, ux = _upd(_ev(a, o, n, u), u, mn, un, mx, ux)
    return mn, un, mx, ux


@_njit(error_model="numpy", inline="always")
def _pmin(a, b):  # Python's min(a, b): b only if b < a (NaN in a is kept)
    return b if b < a else a


# ----------------------------------------------------------------------- one group
@_njit(error_model="numpy")
def _prep_into(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, Y, Yr, k0, k1, PK):
    """State tensors, end data and scan base of group p: S0[p], S1[p] (n, r), written into the
    preallocated ``Y, Yr`` (n, D+1, m+1), ``k0, k1`` (n,) and ``PK`` (n, 8) = the joint's
    (k0, k1, lo, hi, vmax, amax, jmax, sgn) packed for :func:`.jit_quintic._margin5`.
    Returns (bad, base, L). Why no allocation and the batch arrays indexed here (not sliced
    by the caller): in a batch, array views and allocations cost as much as a margin."""
    n, r = S0.shape[1], S0.shape[2]
    D1 = inv.shape[0]
    bad = False
    L, Tc = 0.0, -np.inf
    for j in range(n):
        for i in range(D1):
            f = -1.0
            for k in range(m + 1):
                f = -f  # (-1)^k
                a0 = S0[p, j, k] if k < r else 0.0
                a1 = S1[p, j, k] if k < r else 0.0
                Y[j, i, k] = inv[i, k] * a0 + inv[i, m + 1 + k] * a1
                Yr[j, i, k] = inv[i, k] * (a1 * f) + inv[i, m + 1 + k] * (a0 * f)
        g0, g1 = True, True
        k0[j], k1[j] = 0, 0
        for k in range(1, m + 1):
            z0, z1 = True, True
            for q in range(m + 1):
                z0 = z0 and Y[j, k, q] == 0
                z1 = z1 and Yr[j, k, q] == 0
            g0, g1 = g0 and z0, g1 and z1
            k0[j] += g0
            k1[j] += g1
        if SGN[p, j] != 0:
            a, b = min(k0[j] + 1, m), min(k1[j] + 1, m)
            ok = (k0[j] + 1 >= m + 1) or (SGN[p, j] * Y[j, a, a] >= 0)
            ok = ok and ((k1[j] + 1 >= m + 1) or (-SGN[p, j] * Yr[j, b, b] >= 0))
            bad = bad or not ok
        for q, x in enumerate((float(k0[j]), float(k1[j]), LO[p, j], HI[p, j], VM[p, j], AM[p, j], JM[p, j], SGN[p, j])):
            PK[j, q] = x
        # lower bound (poly.lower_bound) and characteristic time (poly.char_time)
        x0, x1, x2 = S0[p, j, 0], (S0[p, j, 1] if r > 1 else 0.0), (S0[p, j, 2] if r > 2 else 0.0)
        y0, y1, y2 = S1[p, j, 0], (S1[p, j, 1] if r > 1 else 0.0), (S1[p, j, 2] if r > 2 else 0.0)
        b1, b2, b3 = abs(y0 - x0) / VM[p, j], abs(y1 - x1) / AM[p, j], abs(y2 - x2) / JM[p, j]
        lb = 0.0 if (b1 != b1 or b2 != b2 or b3 != b3) else max(b1, b2, b3)
        L = max(L, lb)
        if L > 0:  # Why: the characteristic time only serves as the scan base when L = 0
            continue
        D = abs(y0 - x0)
        v, ac = max(abs(x1), abs(y1)), max(abs(x2), abs(y2))
        tiny = 1e-12 * max(1.0, D)
        v = v if v > tiny else 0.0
        ac = ac if ac > tiny else 0.0
        cs = (D / VM[p, j], math.sqrt(D / AM[p, j]), np.cbrt(D / JM[p, j]), v / AM[p, j],
              D / v if v > 0 else 0.0, math.sqrt(D / ac) if ac > 0 else 0.0, v / ac if ac > 0 else 0.0)
        best = -1.0
        for c in cs:
            if np.isfinite(c) and c > 0:
                best = max(best, c)
        Tc = max(Tc, best if best > 0 else 1.0)
    base = L if L > 0 else 1e-3 * Tc
    return bad, base, L


@_njit(error_model="numpy")
def _overshoot(Yr, j, S, oc, D1, m1, peak, low_v, a, b, s, ow):
    """As :meth:`.scalar._Group._overshoot` for c = S[oc: oc + D1] (powers of T at S[:m1]);
    workspace S[ow:] (>= 6 D1 + 8 entries); a, b: the end multiplicities k0, k1 of joint j."""
    if a == 0 and b == 0 and low_v > 1e-6 * peak:
        return low_v / max(peak, 1e-300) + OVERSHOOT_TOL
    _der(S, oc, D1, S, ow)  # y'/u^a: S[ow + a: ow + D1 - 1]
    o0, n0 = ow + a, D1 - 1 - a
    orv = ow + D1
    for i in range(D1):
        t = 0.0
        for k in range(m1):
            t += Yr[j, i, k] * S[k]
        S[orv + i] = t
    _der(S, orv, D1, S, orv)  # z'/w^b: S[orv + b: orv + D1 - 1]
    o1, n1 = orv + b, D1 - 1 - b
    h = 1.0  # powers of 1/2: exact by repeated halving
    for i in range(n0):
        S[o0 + i] *= h
        h *= 0.5
    h = 1.0
    for i in range(n1):
        S[o1 + i] *= h
        h *= 0.5
    ws = ow + 2 * D1
    if n0 > 1:
        mn0, _, mx0, _ = _extrema(S, o0, n0, ws)
    else:
        mn0, mx0 = S[o0], S[o0]
    if n1 > 1:
        mn1, _, mx1, _ = _extrema(S, o1, n1, ws)
    else:
        mn1, mx1 = S[o1], S[o1]
    low = _pmin(mn0, -mx1) if s > 0 else _pmin(-mx0, mn1)
    return low / max(peak, 1e-300) + OVERSHOOT_TOL


@_njit(error_model="numpy")
def _margin(Y, Yr, PK, S, T):
    """(margin, worst, joint, info) at T as :meth:`.scalar._Group.margin`;
    info = (joint or -1, r, u, sig, peak, L) feeds :func:`_slope`. ``S`` (workspace, size
    >= 16 (D+1) + 48; its last 30 entries hold the (5, 6) slope infos) is scratch: no allocation
    per call. ``PK`` (n, 8): the joints' (k0, k1, lo, hi, vmax, amax, jmax, sgn)."""
    n, D1, m1 = Y.shape
    io = S.shape[0] - 30  # infos[q, c] = S[io + 6 q + c]
    oc, orr, ocol = m1, m1 + D1, m1 + 2 * D1
    ow = ocol + 5
    S[0] = 1.0
    for k in range(1, m1):  # Why products, not pow: ~3x cheaper; differs from T**k by <= 1 ulp
        S[k] = S[k - 1] * T
    best_m, best_w, best_j = np.inf, 0, 0
    best_i = (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for j in range(n):
        lo, hi, vm, am, jm, sg = PK[j, 2], PK[j, 3], PK[j, 4], PK[j, 5], PK[j, 6], PK[j, 7]
        for i in range(D1):
            t = 0.0
            for k in range(m1):
                t += Y[j, i, k] * S[k]
            S[oc + i] = t
            S[orr + i] = t
        for q in range(5):
            S[ocol + q] = np.inf
            S[io + 6 * q] = -1.0
        if np.isfinite(lo) or np.isfinite(hi):
            mn, _, mx, _ = _extrema(S, oc, D1, ow)
            span = hi - lo if np.isfinite(hi - lo) else 1.0
            pos = _pmin((mn - lo) / span, (hi - mx) / span)
            S[ocol] = np.inf if pos != pos else pos
        nq = D1
        peak_v, low_v = 1e-300, 0.0
        for r in range(1, 4):
            L = vm if r == 1 else (am if r == 2 else jm)
            _der(S, orr, nq, S, orr)
            nq = max(nq - 1, 0)
            if r > 1 and not np.isfinite(L):
                continue
            if nq == 0:
                S[ocol + r] = 1.0
                continue
            mn, un, mx, ux = _extrema(S, orr, nq, ow)
            peak = abs(mx) if abs(mx) > abs(mn) else abs(mn)
            if r == 1:
                peak_v, low_v = peak, (mn if sg > 0 else -mx)
            if np.isfinite(L):
                S[ocol + r] = 1.0 - peak / (L * S[r] if r < m1 else L * T ** r)
                neg = abs(mn) > abs(mx)
                S[io + 6 * r], S[io + 6 * r + 1], S[io + 6 * r + 4], S[io + 6 * r + 5] = j, r, peak, L
                S[io + 6 * r + 2], S[io + 6 * r + 3] = (un, -1.0) if neg else (ux, 1.0)
        if sg != 0:
            S[ocol + 4] = _overshoot(Yr, j, S, oc, D1, m1, peak_v, low_v, int(PK[j, 0]), int(PK[j, 1]), sg, ow)
        w = 0
        for z in range(1, 5):
            if S[ocol + z] < S[ocol + w]:
                w = z
        if S[ocol + w] < best_m:
            best_m, best_w, best_j = S[ocol + w], w, j
            q = io + 6 * w
            best_i = (S[q], S[q + 1], S[q + 2], S[q + 3], S[q + 4], S[q + 5])
    return best_m, best_w, best_j, best_i


@_njit(error_model="numpy")
def _slope(Y, T, info):
    """dm/dT of the binding rate constraint (envelope theorem), NaN when unknown."""
    if info[0] < 0:
        return np.nan
    j, r, u, sig, P, L = int(info[0]), int(info[1]), info[2], info[3], info[4], info[5]
    D1, m1 = Y.shape[1], Y.shape[2]
    dP = 0.0
    for i in range(D1 - r - 1, -1, -1):  # Horner over u of the T-derivative of row i
        t = 0.0
        for k in range(1, m1):
            x = Y[j, i + r, k]
            for q in range(r, 0, -1):
                x = (i + q) * x
            t += k * x * T ** (k - 1)
        dP = dP * u + t
    dP = sig * dP
    return -dP / (L * T ** r) + r * P / (L * T ** (r + 1))
