"""The scan search of a synchronized group, compiled (numba), used by :mod:`.jit`.

Compiled twin of :func:`.scalar._min_time_one` after the group data (any odd degree): a
geometric scan from the necessary lower bound, a golden search in a narrow window before the
first feasible column, then the safeguarded secant / exact-slope Newton with a closing probe
pair (:func:`_secant`, also the exchange method's closing step, :func:`.jit._exchange_loop`).
"""

from __future__ import annotations

import math

import numpy as np

from .jit_margin import _njit
from .jit_quintic import _mg, _sl
from .jit_sampled import SAFE

SCAN_STOP = -0.25  # scan margins below this need not be exact (see _search)


@_njit(error_model="numpy")
def _golden(Y, Yr, PK, S, a, b, iters=40):
    gr = (math.sqrt(5.0) - 1) / 2
    x1, x2 = b - gr * (b - a), a + gr * (b - a)
    f1, f2 = _mg(Y, Yr, PK, S, x1), _mg(Y, Yr, PK, S, x2)
    for _ in range(iters):
        if max(f1[0], f2[0]) >= SAFE:
            break
        if f1[0] > f2[0]:
            b, x2, f2 = x2, x1, f1
            x1 = b - gr * (b - a)
            f1 = _mg(Y, Yr, PK, S, x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + gr * (b - a)
            f2 = _mg(Y, Yr, PK, S, x2)
    if max(f1[0], f2[0]) < SAFE:
        return False, 0.0, f1
    return (True, x1, f1) if f1[0] >= f2[0] else (True, x2, f2)


@_njit(error_model="numpy")
def _secant(Y, Yr, PK, S, lo, hi, fl, best, rtol, max_iter=100):
    """Compiled twin of :func:`.scalar._secant`: (T, (margin, worst, joint, info), rounds)."""
    xp, fp_, xc, fc = lo, fl, hi, best[0]
    dc = _sl(Y, hi, best[3])
    width, age, close, step = hi - lo, 0, False, np.inf
    it = 0
    for _ in range(max_iter):
        if hi - lo <= rtol * hi:
            break
        it += 1
        newton = dc == dc and dc != 0
        den = fc - fp_
        if newton:
            c = xc - (fc - 2 * SAFE) / dc
            close = close or abs(c - xc) < 1e-9 * xc
            if close:
                c = xc - (fc - SAFE) / dc
        else:
            c = xc - (fc - SAFE) * (xc - xp) / den if den != 0 else np.nan
        bis = not (lo < c < hi) or (age >= 3 and abs(c - xc) > 0.5 * step)
        if bis:
            c = math.sqrt(lo * hi) if hi > 4 * lo else 0.5 * (lo + hi)
        step = abs(c - xc)
        pair = close and not bis
        up = min(c * (1 + 0.25 * rtol), hi)
        dn = max(c * (1 - 0.25 * rtol), lo) if pair else c
        f_dn = _mg(Y, Yr, PK, S, dn)
        f_up = f_dn
        has_up = pair and up < hi  # (hi itself is known feasible)
        if has_up:
            f_up = _mg(Y, Yr, PK, S, up)
        if f_dn[0] >= SAFE and dn < hi:
            hi, best = dn, f_dn
        elif f_dn[0] < SAFE and dn > lo:
            lo = dn
        if has_up:
            if f_up[0] >= SAFE and up < hi:
                hi, best = up, f_up
            elif f_up[0] < SAFE and up > lo:
                lo = up
        close = abs(c - xc) < 1e-9 * c
        use_up = has_up and f_dn[0] < SAFE
        xp, fp_ = xc, fc
        if use_up:
            xc, fc = up, f_up[0]
            dc = _sl(Y, xc, f_up[3])
        else:
            xc, fc = dn, f_dn[0]
            dc = _sl(Y, xc, f_dn[3])
        new_w = hi - lo
        if new_w <= 0.5 * width or age >= 3:
            width, age = new_w, 0
        else:
            age += 1
    return hi, best, it


@_njit(error_model="numpy")
def _search(Y, Yr, PK, S, base, span, n_scan, rtol, proven=False):
    """Compiled twin of :func:`.scalar._min_time_one` after the group data: (T, margin, worst, joint, rounds)."""
    ratio = span ** (1.0 / (n_scan - 1))
    ms = np.empty(n_scan)
    k, cnt = n_scan, 0
    last = (np.inf, 0, 0, (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0))  # (typed placeholder)
    for col in range(n_scan):
        # Why an early exit below SCAN_STOP: only margins above it enter the narrow-window test
        # below, and a value below it stays below it (it is an upper bound of the margin)
        last = _mg(Y, Yr, PK, S, base * ratio ** col, SCAN_STOP)
        ms[col] = last[0]
        cnt = col + 1
        if last[0] >= SAFE:
            k = col
            break
    lo_i = k - 1
    hi_T = base * ratio ** k if k < n_scan else np.nan
    best = last
    lo_T = base * ratio ** lo_i if k > 0 else base
    jj, mj = -1, -np.inf
    # narrow window before the first feasible column; from a PROVEN lower bound (nothing below
    # base is feasible) the first column counts too: a window may start right above it
    for i in range(0 if proven else 1, min(k, n_scan) - 1):
        if ms[i] > SCAN_STOP and (i == 0 or ms[i] >= ms[i - 1]) and ms[i] >= ms[i + 1] and ms[i] > mj:
            jj, mj = i, ms[i]
    if jj >= 0:
        a = base * ratio ** (jj - 1) if jj > 0 else base
        ok, x, f = _golden(Y, Yr, PK, S, a, base * ratio ** (jj + 1))
        if ok:
            hi_T, best, lo_T = x, f, a
            k = max(jj, 1)  # (jj = 0: base is infeasible, the bracket is [base, x])
    if k >= n_scan:
        return np.nan, last[0], last[1], last[2], 0
    if k == 0:
        return hi_T, best[0], best[1], best[2], 0
    if lo_i < cnt and lo_T == base * ratio ** lo_i:
        fl = ms[lo_i]
    else:
        fl = _mg(Y, Yr, PK, S, lo_T)[0]
    T, b, it = _secant(Y, Yr, PK, S, lo_T, hi_T, fl, best, rtol)
    return T, b[0], b[1], b[2], it
