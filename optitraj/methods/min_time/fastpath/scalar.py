"""The fast path for ONE synchronized group with plain Python floats (no per-call numpy).

Same mathematics as :mod:`.margins` / :mod:`.search` (exact extrema from the roots of the
derivative, Newton-polished; two-sided no-overshoot margin; geometric scan, narrow-window
search, safeguarded secant with a closing probe pair), but a numpy call costs ~1 us whatever
its size, and the batched margin makes ~200 of them: for a single problem, scalar code is
several times faster. Roots: closed forms up to degree 3, ``numpy.roots`` above (degree 7
polynomials, position limits). The result is checked by :func:`.margins.group_margin`, so the
returned T carries the same exact certificate as the batched path.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit as _jit
from .margins import OVERSHOOT_TOL, end_multiplicity, end_signs_ok
from .poly import JointLimits, char_time, lower_bound, reverse_tensor, state_tensor
from .search import _numpy_batch

# Why a small positive acceptance threshold: this module's arithmetic differs from the batched
# check's in round-off (seen: 4e-15), and every returned T must pass THAT check too; the
# shift of T it causes is ~1e-13 relative, far below the 1e-6 s agreement required.
SAFE = 1e-13


def _ev(c, u):
    out = 0.0
    for x in reversed(c):
        out = out * u + x
    return out


def _d(c):
    return [i * c[i] for i in range(1, len(c))]


def _quad(a, b, c):
    disc = b * b - 4 * a * c
    if disc < 0:
        return [-b / (2 * a)]
    sq = math.sqrt(disc)
    q = -0.5 * (b + (sq if b >= 0 else -sq))
    return [q / a] + ([c / q] if q != 0 else [])


def _cubic(a, b, c, d):
    B, C, D = b / a, c / a, d / a
    p = C - B * B / 3.0
    q = (2.0 * B * B / 27.0 - C / 3.0) * B + D
    disc = 0.25 * q * q + p * p * p / 27.0
    if disc > 0:
        A = -math.copysign(1.0, q) * np.cbrt(0.5 * abs(q) + math.sqrt(disc))
        t = A + (-p / (3.0 * A) if A != 0 else 0.0)
        return [t - B / 3.0, -0.5 * t - B / 3.0]
    if p >= 0:
        return [-B / 3.0]
    m = 2.0 * math.sqrt(-p / 3.0)
    phi = math.acos(max(-1.0, min(1.0, 1.5 * q / p * math.sqrt(-3.0 / p)))) / 3.0
    return [m * math.cos(phi - 2.0 * math.pi * k / 3.0) - B / 3.0 for k in range(3)]


def _crit(d):
    """Candidate roots in [0, 1] of d (ascending), as :func:`.poly.unit_extrema` finds them."""
    deg = len(d) - 1
    if deg < 1:
        return []
    scale = max(max(abs(x) for x in d), 1e-300)
    lead = d[-1] if abs(d[-1]) >= 1e-14 * scale else 1e-14 * scale
    if deg == 1:
        r = [-d[0] / lead]
    elif deg == 2:
        r = _quad(lead, d[1], d[0])
    elif deg == 3:
        r = _cubic(lead, d[2], d[1], d[0])
        if abs(d[3]) < 1e-6 * scale and d[2] != 0:  # near-quadratic: its roots as well
            r += _quad(d[2], d[1], d[0])
    else:
        r = list(np.roots(np.array(d[:-1] + [lead])[::-1]).real)
    dd = _d(d)
    out = []
    # Why skip roots outside [0, 1]: clipped they only repeat the end points, which are
    # candidates anyway (a root within round-off of an end changes the value at 2nd order)
    for x in r:
        if not -1e-9 <= x <= 1 + 1e-9:  # (also drops NaN)
            continue
        for _ in range(2 if deg > 3 else 1):  # closed forms are accurate: one step squares the error
            g = _ev(dd, x)
            if abs(g) > 1e-300:
                x = x - _ev(d, x) / g
        out.append(min(max(x, 0.0), 1.0))
    return out


def _extrema(c):
    """(min, u_min, max, u_max) of c on [0, 1], exact up to round-off."""
    us = [0.0, 1.0] + _crit(_d(c))
    vals = [c[0], sum(c)] + [_ev(c, u) for u in us[2:]]
    i, j = min(range(len(us)), key=vals.__getitem__), max(range(len(us)), key=vals.__getitem__)
    return vals[i], us[i], vals[j], us[j]


class _Group:
    """Precomputed data of one group: coefficients as lists, limits, end data."""

    def __init__(self, s0, s1, lim: JointLimits, sgn, degree):
        Y, Yr = state_tensor(s0, s1, degree), reverse_tensor(s0, s1, degree)
        k0, k1 = end_multiplicity(Y, Yr)
        self.bad = bool(np.any(~end_signs_ok(Y, k0, k1, np.asarray(sgn, float), Yr)))
        self.Y, self.Yr = Y.tolist(), Yr.tolist()
        self.k0, self.k1 = k0.tolist(), k1.tolist()
        self.lim = [tuple(float(getattr(lim, k)[j]) for k in ("lo", "hi", "vmax", "amax", "jmax"))
                    for j in range(len(self.Y))]
        self.sgn = [float(x) for x in sgn]
        # u-derivatives of the rows (for dm/dT): Yu[j][r][i][k], c_r = sum_k Yu[..][k] T^k
        self.Yu = []
        for Yj in self.Y:
            rows, out = Yj, [Yj]
            for _ in range(3):
                rows = [[(i + 1) * x for x in rows[i + 1]] for i in range(len(rows) - 1)]
                out.append(rows)
            self.Yu.append(out)

    def slope(self, T: float, info) -> float:
        """dm/dT of the binding RATE constraint (envelope theorem: the peak's location u* is
        stationary or an end, so only the explicit T-dependence counts); NaN when unknown."""
        if info is None:
            return math.nan
        j, r, u, sig, P, L = info
        dc = [sum(k * x * T ** (k - 1) for k, x in enumerate(row) if k) for row in self.Yu[j][r]]
        dP = sig * _ev(dc, u)
        return -dP / (L * T ** r) + r * P / (L * T ** (r + 1))

    def margin(self, T: float):
        """(margin, worst constraint index, joint, slope info) at T, as
        :func:`.margins.group_margin` (the 4th item feeds :meth:`slope`)."""
        best = (math.inf, 0, 0, None)
        pw = [T ** k for k in range(len(self.Y[0][0]))]
        for j, Yj in enumerate(self.Y):
            lo, hi, vm, am, jm = self.lim[j]
            c = [sum(a * p for a, p in zip(row, pw)) for row in Yj]
            cols = [math.inf] * 5
            info = [None] * 5
            if math.isfinite(lo) or math.isfinite(hi):
                mn, _, mx, _ = _extrema(c)
                span = hi - lo if math.isfinite(hi - lo) else 1.0
                pos = min((mn - lo) / span, (hi - mx) / span)
                cols[0] = math.inf if pos != pos else pos
            cr, peak_v, low_v = c, 1e-300, 0.0
            for r, L in ((1, vm), (2, am), (3, jm)):
                cr = _d(cr)
                if r > 1 and not math.isfinite(L):
                    continue
                if not cr:
                    cols[r] = 1.0
                    continue
                mn, un, mx, ux = _extrema(cr)
                peak = max(abs(mn), abs(mx))
                if r == 1:
                    peak_v, low_v = peak, (mn if self.sgn[j] > 0 else -mx)
                if math.isfinite(L):
                    cols[r] = 1.0 - peak / (L * T ** r)
                    info[r] = (j, r, un, -1.0, peak, L) if abs(mn) > abs(mx) else (j, r, ux, 1.0, peak, L)
            if self.sgn[j] != 0:
                cols[4] = self._overshoot(j, c, pw, peak_v, low_v)
            w = min(range(5), key=cols.__getitem__)
            if cols[w] < best[0]:
                best = (cols[w], w, j, info[w])
        return best

    def _overshoot(self, j, c, pw, peak, low_v):
        if self.bad:
            return -1.0  # (vectorized: min(value, -1); only the sign is used here)
        a, b, s = self.k0[j], self.k1[j], self.sgn[j]
        if a == 0 and b == 0 and low_v > 1e-6 * peak:
            return low_v / max(peak, 1e-300) + OVERSHOOT_TOL
        d = _d(c)[a:]
        dr = _d([sum(x * p for x, p in zip(row, pw)) for row in self.Yr[j]])[b:]
        half = lambda q: [x * 0.5 ** i for i, x in enumerate(q)]  # noqa: E731
        ext = lambda q: _extrema(q) if len(q) > 1 else (q[0], 0, q[0], 0)  # noqa: E731
        mn0, _, mx0, _ = ext(half(d))
        mn1, _, mx1, _ = ext(half(dr))
        low = min(mn0, -mx1) if s > 0 else min(-mx0, mn1)
        return low / max(peak, 1e-300) + OVERSHOOT_TOL


def min_time_one(start, end, lim: JointLimits, sgn, degree: int = 5, base: float | None = None,
                 span: float = 1e4, n_scan: int = 64, rtol: float = 1e-13, *, jit: bool | None = None):
    """Minimum feasible T of one group (n joints): ``(T or nan, margin, worst, joint)``.

    ``start, end`` (n, r); ``lim`` arrays (n,); ``sgn`` (n,); ``base``: the scan start
    (default as :func:`.search.min_time_batch`: the necessary lower bound L, or 1e-3 times
    the characteristic time when L = 0). ``jit``: use the numba-compiled twin
    (:mod:`.jit`, same search); default: when numba is available.
    """
    if _jit.AVAILABLE if jit is None else jit:
        r = _jit.min_time_one(start, end, lim, sgn, degree, base, span, n_scan, rtol)
        return r if r is not None else _numpy_one(start, end, lim, sgn, degree, span, n_scan, rtol)
    if base is None:
        L = float(np.max(lower_bound(start, end, lim)))
        base = L if L > 0 else 1e-3 * float(np.max(char_time(start, end, lim)))
    try:
        if not 1e-60 < base < 1e60:  # Why: T^k would under/overflow in plain floats
            raise OverflowError
        return _min_time_one(start, end, lim, sgn, degree, base, span, n_scan, rtol)
    except (ZeroDivisionError, OverflowError, ValueError):
        return _numpy_one(start, end, lim, sgn, degree, span, n_scan, rtol)


def _numpy_one(start, end, lim, sgn, degree, span, n_scan, rtol):
    """Degenerate scales (e.g. |D| = 3e-256): numpy's inf/nan semantics handle them."""
    lim1 = JointLimits(*(np.asarray(getattr(lim, k), float)[None] for k in ("lo", "hi", "vmax", "amax", "jmax")))
    r = _numpy_batch(np.asarray(start, float)[None], np.asarray(end, float)[None], lim1,
                     no_overshoot=(np.asarray(sgn) != 0)[None], degree=degree, span=span,
                     n_scan=n_scan, rtol=rtol)
    return float(r.T[0]), float(r.margin[0]), int(r.worst[0]), int(r.joint[0])


def _min_time_one(start, end, lim, sgn, degree, base, span, n_scan, rtol):
    g = _Group(start, end, lim, sgn, degree)
    if g.bad:  # a wrong-way start or arrival: infeasible for every T (margins.end_signs_ok)
        return math.nan, -1.0, 4, 0
    ratio = span ** (1.0 / (n_scan - 1))
    ms, k = [], n_scan
    for col in range(n_scan):
        m = g.margin(base * ratio ** col)
        ms.append(m)
        if m[0] >= SAFE:
            k = col
            break
    lo_i = k - 1
    hi_T = base * ratio ** k if k < n_scan else math.nan
    best = ms[-1] if k < n_scan else None
    lo_T = base * ratio ** lo_i if k > 0 else base
    # narrow window before the first feasible column (see search._narrow_windows)
    cand = [i for i in range(1, min(k, n_scan) - 1) if ms[i][0] > -0.25
            and ms[i][0] >= ms[i - 1][0] and ms[i][0] >= ms[i + 1][0]]
    if cand:
        jj = max(cand, key=lambda i: ms[i][0])
        hit = _golden(g, base * ratio ** (jj - 1), base * ratio ** (jj + 1))
        if hit is not None:
            hi_T, best, lo_T = hit[0], hit[1], base * ratio ** (jj - 1)
            k = jj
    if k >= n_scan:
        return math.nan, ms[-1][0], ms[-1][1], ms[-1][2]
    if k == 0:
        return hi_T, best[0], best[1], best[2]
    fl = ms[lo_i][0] if lo_i < len(ms) and lo_T == base * ratio ** lo_i else g.margin(lo_T)[0]
    return _secant(g, lo_T, hi_T, fl, best, rtol)


def _golden(g, a, b, iters: int = 40):
    gr = (math.sqrt(5.0) - 1) / 2
    x1, x2 = b - gr * (b - a), a + gr * (b - a)
    f1, f2 = g.margin(x1), g.margin(x2)
    for _ in range(iters):
        if max(f1[0], f2[0]) >= SAFE:
            break
        if f1[0] > f2[0]:
            b, x2, f2 = x2, x1, f1
            x1 = b - gr * (b - a)
            f1 = g.margin(x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + gr * (b - a)
            f2 = g.margin(x2)
    if max(f1[0], f2[0]) < SAFE:
        return None
    return (x1, f1) if f1[0] >= f2[0] else (x2, f2)


def _secant(g, lo, hi, fl, best, rtol, max_iter: int = 100):
    """Scalar twin of :func:`.search._secant_bracket`; returns (T, margin, worst, joint).

    Where a rate limit binds, Newton with its exact slope (:meth:`_Group.slope`) replaces
    the secant: quadratic convergence. Steps aim at margin ``2 SAFE`` (iterates then land
    on the feasible side); once a step is below 1e-9 (relative), the closing pair straddles
    the predicted crossing of ``SAFE`` at ``x* (1 +- rtol/4)``.
    """
    xp, fp_, xc, fc = lo, fl, hi, best[0]
    dc = g.slope(hi, best[3])
    width, age, close, step = hi - lo, 0, False, math.inf
    for _ in range(max_iter):
        if hi - lo <= rtol * hi:
            break
        newton = dc == dc and dc != 0
        den = fc - fp_
        if newton:
            c = xc - (fc - 2 * SAFE) / dc
            close = close or abs(c - xc) < 1e-9 * xc  # converged: straddle the crossing now
            if close:
                c = xc - (fc - SAFE) / dc
        else:
            c = xc - (fc - SAFE) * (xc - xp) / den if den != 0 else math.nan
        # bisect when the step leaves the bracket, or when the bracket has not halved in three
        # steps AND the steps stopped shrinking (a one-sided but converging sequence is fine)
        bis = not (lo < c < hi) or (age >= 3 and abs(c - xc) > 0.5 * step)
        if bis:
            c = math.sqrt(lo * hi) if hi > 4 * lo else 0.5 * (lo + hi)
        step = abs(c - xc)
        pair = close and not bis
        up = min(c * (1 + 0.25 * rtol), hi)
        dn = max(c * (1 - 0.25 * rtol), lo) if pair else c
        f_dn = g.margin(dn)
        f_up = g.margin(up) if pair and up < hi else None  # (hi itself is known feasible)
        pair = f_up is not None
        for x, f in ((dn, f_dn), (up, f_up)):
            if f is None:
                continue
            if f[0] >= SAFE and x < hi:
                hi, best = x, f
            elif f[0] < SAFE and x > lo:
                lo = x
        close = abs(c - xc) < 1e-9 * c
        use_up = pair and f_dn[0] < SAFE
        xp, fp_ = xc, fc
        xc, fc = (up, f_up[0]) if use_up else (dn, f_dn[0])
        dc = g.slope(xc, (f_up if use_up else f_dn)[3])
        new_w = hi - lo
        if new_w <= 0.5 * width or age >= 3:
            width, age = new_w, 0
        else:
            age += 1
    return hi, best[0], best[1], best[2]
