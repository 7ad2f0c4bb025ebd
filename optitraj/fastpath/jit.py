"""Optional numba-compiled fast path: the search of :mod:`.scalar`, compiled (beyond the paper).

The same mathematics as :func:`.scalar.min_time_one` (exact extrema from the roots of the
derivative -- closed forms up to degree 3, companion eigenvalues above, Newton-polished; two-sided
no-overshoot margin with the T-independent end roots divided out; geometric scan from the
necessary lower bound, narrow-window golden search, safeguarded secant / exact-slope Newton
with a closing probe pair), with the state tensors, end data and scan base computed inside
the compiled code too, so one call costs a few microseconds instead of hundreds.

Used automatically by :func:`.scalar.min_time_one` and :func:`.search.min_time_batch` when
numba imports (set ``OPTITRAJ_NO_JIT=1`` to disable); without numba :data:`AVAILABLE` is
False and those fall back to their numpy / plain-Python code. Degenerate scales (a scan base
outside ``(1e-60, 1e60)``) are handed to the numpy batched path, as
:func:`.scalar.min_time_one` does. The compiled code uses numpy's floating-point semantics
(inf/nan, no ZeroDivisionError), as the numpy batched path. The exact margin kernels live in
:mod:`.jit_margin`; this module holds the search and the Python entry points.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..curves.polynomial import _check_degree, _normalized_inverse
from .jit_margin import _margin, _nb, _njit, _prep, _slope

AVAILABLE = _nb is not None and os.environ.get("OPTITRAJ_NO_JIT", "") in ("", "0")
SAFE = 1e-13  # as .scalar.SAFE: every returned T must also pass the batched exact check


# ----------------------------------------------------------------------- the search
@_njit(error_model="numpy")
def _mg(G, T):
    return _margin(G[0], G[1], G[2], G[3], G[4], G[5], G[6], G[7], G[8], G[9], G[10], G[11], T)


@_njit(error_model="numpy")
def _golden(G, a, b, iters=40):
    gr = (math.sqrt(5.0) - 1) / 2
    x1, x2 = b - gr * (b - a), a + gr * (b - a)
    f1, f2 = _mg(G, x1), _mg(G, x2)
    for _ in range(iters):
        if max(f1[0], f2[0]) >= SAFE:
            break
        if f1[0] > f2[0]:
            b, x2, f2 = x2, x1, f1
            x1 = b - gr * (b - a)
            f1 = _mg(G, x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + gr * (b - a)
            f2 = _mg(G, x2)
    if max(f1[0], f2[0]) < SAFE:
        return False, 0.0, f1
    return (True, x1, f1) if f1[0] >= f2[0] else (True, x2, f2)


@_njit(error_model="numpy")
def _secant(G, lo, hi, fl, best, rtol, max_iter=100):
    """Compiled twin of :func:`.scalar._secant`: (T, (margin, worst, joint, info), rounds)."""
    Y = G[0]
    xp, fp_, xc, fc = lo, fl, hi, best[0]
    dc = _slope(Y, hi, best[3])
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
        f_dn = _mg(G, dn)
        f_up = f_dn
        has_up = pair and up < hi  # (hi itself is known feasible)
        if has_up:
            f_up = _mg(G, up)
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
            dc = _slope(Y, xc, f_up[3])
        else:
            xc, fc = dn, f_dn[0]
            dc = _slope(Y, xc, f_dn[3])
        new_w = hi - lo
        if new_w <= 0.5 * width or age >= 3:
            width, age = new_w, 0
        else:
            age += 1
    return hi, best, it


@_njit(error_model="numpy")
def _search(G, base, span, n_scan, rtol):
    """Compiled twin of :func:`.scalar._min_time_one` after the group data: (T, margin, worst, joint, rounds)."""
    ratio = span ** (1.0 / (n_scan - 1))
    ms = np.empty(n_scan)
    k, cnt = n_scan, 0
    last = (np.inf, 0, 0, (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0))  # (typed placeholder)
    for col in range(n_scan):
        last = _mg(G, base * ratio ** col)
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
    for i in range(1, min(k, n_scan) - 1):  # narrow window before the first feasible column
        if ms[i] > -0.25 and ms[i] >= ms[i - 1] and ms[i] >= ms[i + 1] and ms[i] > mj:
            jj, mj = i, ms[i]
    if jj > 0:
        ok, x, f = _golden(G, base * ratio ** (jj - 1), base * ratio ** (jj + 1))
        if ok:
            hi_T, best, lo_T = x, f, base * ratio ** (jj - 1)
            k = jj
    if k >= n_scan:
        return np.nan, last[0], last[1], last[2], 0
    if k == 0:
        return hi_T, best[0], best[1], best[2], 0
    if lo_i < cnt and lo_T == base * ratio ** lo_i:
        fl = ms[lo_i]
    else:
        fl = _mg(G, lo_T)[0]
    T, b, it = _secant(G, lo_T, hi_T, fl, best, rtol)
    return T, b[0], b[1], b[2], it


@_njit(error_model="numpy")
def _one(s0, s1, inv, m, sgn, lo, hi, vm, am, jm, base, span, n_scan, rtol):
    """One group: (status, T, margin, worst, joint, lower bound, rounds); status 1 = use numpy."""
    Y, Yr, k0, k1, bad, b0, L = _prep(s0, s1, inv, m, sgn, vm, am, jm)
    if base <= 0:
        base = b0
    if bad:  # a wrong-way start or arrival: infeasible for every T
        return 0, np.nan, -1.0, 4, 0, L, 0
    if not 1e-60 < base < 1e60:  # T^k would under/overflow
        return 1, np.nan, np.nan, 0, 0, L, 0
    G = (Y, Yr, k0, k1, lo, hi, vm, am, jm, sgn, np.empty(16 * Y.shape[1] + 16), np.empty((5, 6)))
    T, mg, w, j, it = _search(G, base, span, n_scan, rtol)
    return 0, T, mg, w, j, L, it


@_njit(error_model="numpy")
def _batch(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol):
    """P groups, one after the other (single thread); status 1 marks a numpy fallback.

    Why numpy error semantics everywhere (inf/nan, no ZeroDivisionError): as the numpy batched
    path; Python-style checked division cost ~40 % of a margin evaluation."""
    P = S0.shape[0]
    T, M, L = np.empty(P), np.empty(P), np.empty(P)
    W, J, st = np.zeros(P, np.int64), np.zeros(P, np.int64), np.zeros(P, np.int64)
    it = 0
    for p in range(P):
        s, T[p], M[p], W[p], J[p], L[p], i = _one(S0[p], S1[p], inv, m, SGN[p], LO[p], HI[p], VM[p],
                                                 AM[p], JM[p], -1.0, span, n_scan, rtol)
        st[p] = s
        it = max(it, i)
    return T, M, W, J, L, st, it


# ----------------------------------------------------------------------- Python entry points
def _f(a):
    return np.ascontiguousarray(a, dtype=np.float64)


_INV: dict = {}


def _inv(degree):
    """(m, normalized inverse) of a degree, cached (Why: ~0.3 us per call otherwise)."""
    r = _INV.get(degree)
    if r is None:
        r = _INV[degree] = (_check_degree(degree), _normalized_inverse(degree))
    return r


def min_time_one(start, end, lim, sgn, degree: int = 5, base: float | None = None,
                 span: float = 1e4, n_scan: int = 64, rtol: float = 1e-13):
    """Compiled :func:`.scalar.min_time_one` (same arguments and result:
    ``(T or nan, margin, worst, joint)``); degenerate scales go to the numpy batched path."""
    m, inv = _inv(degree)
    try:
        st, T, mg, w, j, _, _ = _one(_f(start), _f(end), inv, m, _f(sgn),
                                      _f(lim.lo), _f(lim.hi), _f(lim.vmax), _f(lim.amax), _f(lim.jmax),
                                      -1.0 if base is None else float(base), float(span), int(n_scan),
                                      float(rtol))
    except (ZeroDivisionError, OverflowError, ValueError):
        st = 1
    if st == 0:
        return T, mg, w, j
    from .scalar import _numpy_one

    return _numpy_one(start, end, lim, sgn, degree, span, n_scan, rtol)


def min_time_batch(start, end, lim, no_overshoot=True, degree: int = 5, span: float = 1e4,
                   n_scan: int = 64, rtol: float = 1e-13):
    """Compiled :func:`.search.min_time_batch`: each group searched as :func:`min_time_one`.

    Same arguments and result type (``iterations`` is the largest number of bracket rounds of
    any group; ``margin`` of a group without a feasible time is the one at the last scanned T).
    """
    from .poly import JointLimits
    from .search import MinTimeBatch, _numpy_batch

    s0, s1 = _f(start), _f(end)
    P, n = s0.shape[:2]
    sgn = np.where(np.broadcast_to(no_overshoot, (P, n)), np.sign(s1[..., 0] - s0[..., 0]), 0.0)
    shp = lambda a: _f(np.broadcast_to(np.asarray(a, float), (P, n)))  # noqa: E731
    lims = [shp(getattr(lim, k)) for k in ("lo", "hi", "vmax", "amax", "jmax")]
    T, M, W, J, L, st, it = _batch(s0, s1, _normalized_inverse(degree), _check_degree(degree), _f(sgn),
                                   *lims, float(span), int(n_scan), float(rtol))
    fb = np.nonzero(st)[0]
    if fb.size:  # degenerate scales: the numpy search for those groups
        r = _numpy_batch(s0[fb], s1[fb], JointLimits(*(a[fb] for a in lims)), sgn[fb] != 0, degree, span,
                         n_scan, rtol)
        T[fb], M[fb], W[fb], J[fb], L[fb] = r.T, r.margin, r.worst, r.joint, r.lower
        it = max(it, r.iterations)
    return MinTimeBatch(T, np.isfinite(T), W, J, M, int(it), L)
