"""Vectorized search for the minimum feasible motion time of many problems (:func:`min_time_batch`)."""

from __future__ import annotations

import numpy as np

from . import jit as _jit
from .margins import group_end_data, group_margin, take_ends
from .poly import (
    JointLimits,
    MinTimeBatch,
    _sub,
    char_time,
    lower_bound,
    reverse_tensor,
    state_tensor,
)


def min_time_batch(start, end, lim: JointLimits, no_overshoot=True, degree: int = 5,
                   span: float = 1e4, n_scan: int = 64, rtol: float = 1e-13, *,
                   jit: bool | None = None, parallel: bool | None = None) -> MinTimeBatch:
    """Minimum feasible motion time of P synchronized groups of n joints, all at once.

    ``jit``: search each group with the numba-compiled :func:`.jit.min_time_batch` (the
    scalar search, compiled; default: when numba is available) instead of the vectorized
    numpy search below (:func:`_numpy_batch`). Both return the minimum to ``rtol``.

    Parameters
    ----------
    start, end : array, shape (P, n, r)
    lim : JointLimits with arrays of shape (P, n)
    no_overshoot : bool or array (P, n)
    span : float
        The scan covers ``[L, L * span]`` (L: necessary lower bound; a characteristic time
        when L = 0) with ``n_scan`` geometric steps.
    rtol : float
        Relative width of the final bracket; the FEASIBLE end is returned.
    parallel : bool, optional
        Compiled search only: spread the groups over numba's threads (see
        :func:`.jit.min_time_batch`); the result does not depend on it.
    """
    if not (_jit.AVAILABLE if jit is None else jit):
        return _numpy_batch(start, end, lim, no_overshoot, degree, span, n_scan, rtol)
    r, fb, sgn, lims = _jit.min_time_batch(start, end, lim, no_overshoot, degree, span, n_scan,
                                           rtol, parallel)
    if not fb.size:
        return r
    # degenerate scales (a scan base outside (1e-60, 1e60)): the numpy search for those groups
    s0, s1 = np.asarray(start, float), np.asarray(end, float)
    q = _numpy_batch(s0[fb], s1[fb], JointLimits(*(a[fb] for a in lims)), sgn[fb] != 0, degree,
                     span, n_scan, rtol)
    T, M, W, J, L = r.T.copy(), r.margin.copy(), r.worst.copy(), r.joint.copy(), r.lower.copy()
    T[fb], M[fb], W[fb], J[fb], L[fb] = q.T, q.margin, q.worst, q.joint, q.lower
    return MinTimeBatch(T, np.isfinite(T), W, J, M, max(r.iterations, q.iterations), L)


def _numpy_batch(start, end, lim: JointLimits, no_overshoot=True, degree: int = 5,
                 span: float = 1e4, n_scan: int = 64, rtol: float = 1e-13) -> MinTimeBatch:
    """The vectorized numpy search of :func:`min_time_batch`."""
    s0, s1 = np.asarray(start, float), np.asarray(end, float)
    P, n = s0.shape[:2]
    Y, Yr = state_tensor(s0, s1, degree), reverse_tensor(s0, s1, degree)
    D = s1[..., 0] - s0[..., 0]
    sgn = np.where(np.broadcast_to(no_overshoot, (P, n)), np.sign(D), 0.0)
    E = group_end_data(Y, sgn, Yr)  # T-independent: once, not in every margin evaluation
    L = np.max(lower_bound(s0, s1, lim), axis=1)
    Tc = np.max(char_time(s0, s1, lim), axis=1)
    base = np.where(L > 0, L, Tc * 1e-3)
    grid = base[:, None] * span ** (np.arange(n_scan) / (n_scan - 1))[None, :]
    # Why in chunks: most problems become feasible within a few steps of L; scanning the
    # remaining columns only for the others cuts the pre-screen cost several times.
    approx = np.full((P, n_scan), -np.inf)
    cand = np.ones((P, n_scan), bool)  # unscanned columns stay optimistic (confirmed exactly)
    todo = np.arange(P)
    for c0 in range(0, n_scan, 8):
        if todo.size == 0:
            break
        cols = slice(c0, min(c0 + 8, n_scan))
        a_ = group_margin(Y[todo], grid[todo, cols], _sub(lim, todo), sgn[todo], exact=False)[0]
        approx[todo, cols] = a_
        cand[todo, cols] = a_ >= 0
        todo = todo[~np.any(a_ >= 0, axis=1)]
    rows = np.arange(P)
    k = np.where(cand.any(axis=1), np.argmax(cand, axis=1), n_scan)
    found = k < n_scan
    hi = np.where(found, grid[rows, np.minimum(k, n_scan - 1)], np.nan)
    mh, wh, jh = np.full(P, -np.inf), np.zeros(P, int), np.zeros(P, int)
    idx = np.nonzero(found)[0]  # confirm exactly
    mh[idx], wh[idx], jh[idx], _ = group_margin(Y[idx], hi[idx], _sub(lim, idx), sgn[idx], Yr=Yr[idx], ends=take_ends(E, idx))
    bad = idx[mh[idx] < 0]
    while bad.size:  # rare: the pre-screen over-estimated that point; next 8 columns per call
        cols = np.minimum(k[bad, None] + 1 + np.arange(8)[None, :], n_scan - 1)
        mb, wb, jb, _ = group_margin(Y[bad], grid[bad[:, None], cols], _sub(lim, bad), sgn[bad], Yr=Yr[bad],
                                     ends=take_ends(E, bad))
        valid = cand[bad[:, None], cols] & (k[bad, None] + 1 + np.arange(8)[None, :] < n_scan)
        ok = (mb >= 0) & valid
        hit = ok.any(axis=1)
        q = np.argmax(ok, axis=1)
        r_ = np.arange(bad.size)
        h = bad[hit]
        k[h], hi[h] = cols[r_, q][hit], grid[h, cols[r_, q][hit]]
        mh[h], wh[h], jh[h] = mb[r_, q][hit], wb[r_, q][hit], jb[r_, q][hit]
        end = ~hit & (k[bad] + 9 >= n_scan)
        found[bad[end]], hi[bad[end]], k[bad[end]] = False, np.nan, n_scan
        k[bad[~hit & ~end]] += 8
        bad = bad[~hit & ~end]
    lo = np.where(k > 0, grid[rows, np.maximum(k - 1, 0)], base)
    # Why the pre-screen value as the first secant seed at lo: lo is known to be infeasible
    # (its optimistic pre-screen margin is < 0), and the seed only shapes the first step.
    ml = np.where(k > 0, approx[rows, np.maximum(k - 1, 0)], -1.0)
    hi0 = hi.copy()
    _narrow_windows(Y, Yr, grid, approx, k, found, lo, hi, mh, lim, sgn, E)
    moved = found & (hi != hi0)
    if moved.any():  # a narrow window was found: its bracket ends get exact values
        idx = np.nonzero(moved)[0]
        ml[idx] = group_margin(Y[idx], lo[idx], _sub(lim, idx), sgn[idx], Yr=Yr[idx], ends=take_ends(E, idx))[0]
        mh[idx], wh[idx], jh[idx], _ = group_margin(Y[idx], hi[idx], _sub(lim, idx), sgn[idx], Yr=Yr[idx], ends=take_ends(E, idx))
    at_bound = found & (k == 0)  # L itself is feasible, and L is a lower bound: T_min = L
    it = _secant_bracket(Y, Yr, lim, sgn, lo, hi, ml, mh, wh, jh, found & ~at_bound, rtol, E)
    T = np.where(found, hi, np.nan)
    m, w, j = mh.copy(), wh.copy(), jh.copy()
    if not found.all():  # margin of the lower bound, for the record
        idx = np.nonzero(~found)[0]
        m[idx], w[idx], j[idx], _ = group_margin(Y[idx], base[idx], _sub(lim, idx), sgn[idx], Yr=Yr[idx], ends=take_ends(E, idx))
    return MinTimeBatch(T, found, w, j, m, it, L)


def _secant_bracket(Y, Yr, lim, sgn, lo, hi, fl, fh, wh, jh, act, rtol, E=None, max_iter: int = 100) -> int:
    """Shrink the brackets ``[lo, hi]`` (infeasible, feasible ends) in place to ``rtol``.

    Safeguarded secant on the exact margin through the two LATEST iterates (order ~1.6 where
    the margin is smooth, i.e. one constraint binds), instead of regula falsi on the bracket
    ends, which converges from one side only. A step outside the bracket, or a bracket that
    did not halve in three steps, is replaced by bisection. Once the secant steps are below
    1e-9 (relative), the next estimate c is probed in ONE call at ``c (1 +- rtol/4)``: a
    feasible upper and an infeasible lower probe close the bracket (proof of minimality).
    ``fh, wh, jh`` (margin, worst constraint, joint at ``hi``) are kept up to date.
    Returns the number of rounds.
    """
    P = lo.size
    xp, fp_ = lo.copy(), fl.copy()  # previous iterate
    xc, fc_ = hi.copy(), fh.copy()  # latest iterate
    width = hi - lo
    age = np.zeros(P, int)
    close = np.zeros(P, bool)
    step = np.full(P, np.inf)
    it = 0
    while it < max_iter:
        todo = act & ((hi - lo) > rtol * hi)
        if not todo.any():
            break
        idx = np.nonzero(todo)[0]
        a, b = lo[idx], hi[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            c = xc[idx] - fc_[idx] * (xc[idx] - xp[idx]) / (fc_[idx] - fp_[idx])
        # bisect when the step leaves the bracket, or the bracket has not halved in three steps
        # AND the steps stopped shrinking (a one-sided but converging sequence is fine)
        bis = ~np.isfinite(c) | (c <= a) | (c >= b) | ((age[idx] >= 3) & (np.abs(c - xc[idx]) > 0.5 * step[idx]))
        c = np.where(bis, np.where(b > 4 * a, np.sqrt(a * b), 0.5 * (a + b)), c)
        step[idx] = np.abs(c - xc[idx])
        pair = close[idx] & ~bis
        up = np.minimum(c * (1 + 0.25 * rtol), b)
        dn = np.where(pair, np.maximum(c * (1 - 0.25 * rtol), a), c)
        rows = np.concatenate([idx, idx[pair]])  # paired problems get a second row
        x = np.concatenate([dn, up[pair]])
        f, w, j, _ = group_margin(Y[rows], x, _sub(lim, rows), sgn[rows], Yr=Yr[rows], ends=take_ends(E, rows))
        good = f >= 0
        for sel in (np.arange(idx.size), np.arange(idx.size, rows.size)):  # no duplicate rows
            r_, x_, f_, g_ = rows[sel], x[sel], f[sel], good[sel]
            h = g_ & (x_ < hi[r_])
            hi[r_[h]], fh[r_[h]], wh[r_[h]], jh[r_[h]] = x_[h], f_[h], w[sel][h], j[sel][h]
            lo_ = ~g_ & (x_ > lo[r_])
            lo[r_[lo_]] = x_[lo_]
        f_dn = f[: idx.size]
        f_up = np.full(idx.size, np.nan)
        f_up[pair] = f[idx.size:]
        use_up = pair & (f_dn < 0)
        close[idx] = np.abs(c - xc[idx]) < 1e-9 * c
        xp[idx], fp_[idx] = xc[idx], fc_[idx]
        xc[idx], fc_[idx] = np.where(use_up, up, dn), np.where(use_up, f_up, f_dn)
        new_w = hi[idx] - lo[idx]
        halved = new_w <= 0.5 * width[idx]
        width[idx] = np.where(halved | (age[idx] >= 3), new_w, width[idx])
        age[idx] = np.where(halved | (age[idx] >= 3), 0, age[idx] + 1)
        it += 1
    return it


def _narrow_windows(Y, Yr, grid, approx, k, found, lo, hi, mh, lim, sgn, E=None, iters: int = 40):
    """Look for a window narrower than one scan step before the first feasible scan point.

    Around the best scan point before ``k`` (if its pre-screen margin is > -0.25), maximize
    the exact margin by golden-section search over its two neighbouring steps; a feasible
    maximizer becomes the new upper end of the bracket (arrays are updated in place).
    Why only there: the margin is continuous in T, so a narrow window shows up as a local
    maximum of the margin that is close to zero at the scan points.
    """
    P, K = grid.shape
    cols = np.arange(K)[None, :]
    masked = np.where(cols < np.minimum(k, K)[:, None], approx, -np.inf)
    j = np.argmax(masked, axis=1)
    rows = np.arange(P)
    best = masked[rows, j]
    # only an interior local maximum of the margin can hide a window (a margin still rising
    # into the first feasible scan point cannot)
    right = approx[rows, np.minimum(j + 1, K - 1)]
    left = approx[rows, np.maximum(j - 1, 0)]
    local = (j + 1 < np.minimum(k, K)) & (best >= right) & (best >= left) & (j > 0)
    todo = np.nonzero((best > -0.25) & local)[0]
    if todo.size == 0:
        return
    a = grid[todo, np.maximum(j[todo] - 1, 0)]
    b = grid[todo, np.minimum(j[todo] + 1, K - 1)]
    g = (np.sqrt(5.0) - 1) / 2
    sub, Yt, Yrt, st, Et = _sub(lim, todo), Y[todo], Yr[todo], sgn[todo], take_ends(E, todo)
    x1, x2 = b - g * (b - a), a + g * (b - a)
    f1, f2 = (group_margin(Yt, x, sub, st, Yr=Yrt, ends=Et)[0] for x in (x1, x2))
    for _ in range(iters):
        # Why only the rows without a feasible point yet: one is all the bracket needs
        go = np.nonzero(np.maximum(f1, f2) < 0)[0]
        if go.size == 0:
            break
        left = f1[go] > f2[go]
        A, B, X1, X2, F1, F2 = a[go], b[go], x1[go], x2[go], f1[go], f2[go]
        A, B = np.where(left, A, X1), np.where(left, X2, B)
        x1n, x2n = B - g * (B - A), A + g * (B - A)
        fn = group_margin(Yt[go], np.where(left, x1n, x2n), _sub(sub, go), st[go], Yr=Yrt[go], ends=take_ends(Et, go))[0]
        a[go], b[go] = A, B
        f1[go], f2[go], x1[go], x2[go] = (np.where(left, fn, F2), np.where(left, F1, fn),
                                          np.where(left, x1n, X2), np.where(left, X1, x2n))
    xb, fb = np.where(f1 > f2, x1, x2), np.maximum(f1, f2)
    hit = fb >= 0
    for n_, x, f, jj in zip(todo[hit], xb[hit], fb[hit], j[todo][hit]):
        if not found[n_] or x < hi[n_]:
            found[n_], hi[n_], mh[n_] = True, x, f
            k[n_] = jj if grid[n_, jj] >= x else jj + 1
            lo[n_] = grid[n_, jj - 1] if grid[n_, jj] >= x and jj > 0 else (grid[n_, jj] if grid[n_, jj] < x else lo[n_])
