"""Exact (root-based) feasibility margins of given motion times, many problems at once."""

from __future__ import annotations

import numpy as np

from .poly import JointLimits, _grid_extrema, coeffs_at, deriv, unit_extrema

NAMES = ("position", "velocity", "acceleration", "jerk", "overshoot")
OVERSHOOT_TOL = 1e-12  # relative to the peak |y'|: round-off at a touching end (v0 = 0)


def margins(Y: np.ndarray, T, lim: JointLimits, sgn: np.ndarray, exact: bool = True,
            Yr: np.ndarray | None = None, ends=None):
    """Relative feasibility margin of motion time(s) ``T``: >= 0 means feasible.

    Parameters
    ----------
    Y : array, shape (N, D+1, m+1)
    T : array, shape (N,)
    lim : JointLimits with arrays of shape (N,)
    sgn : array, shape (N,)
        ``sign(xf - x0)`` where no overshoot is required, else 0.
    exact : bool
        Root-based extrema (True) or a u-grid pre-screen (False; never smaller than exact).
    Yr : array, shape (N, D+1, m+1), optional
        :func:`~optitraj.methods.min_time.fastpath.poly.reverse_tensor` of the same problems: the no-overshoot
        margin on u in [1/2, 1] is then evaluated from the end data (full relative accuracy
        near u = 1); without it both halves use ``Y``.
    ends : tuple (k0, k1, ok) of arrays (N,), optional
        :func:`end_data` of these rows (T-independent; pass it to avoid recomputing it).

    Returns
    -------
    margin : array (N,), worst : array (N,) of indices into :data:`NAMES`, u_worst : (N,)
    """
    T = np.asarray(T, float)
    c = coeffs_at(Y, T)
    ext = unit_extrema if exact else _grid_extrema
    cols, where = [], []
    zeros = np.zeros_like(T)
    if np.any(np.isfinite(lim.lo) | np.isfinite(lim.hi)):
        mn0, u0n, mx0, u0x = ext(c)
        span = np.where(np.isfinite(lim.hi - lim.lo), lim.hi - lim.lo, 1.0)
        pos = np.minimum((mn0 - lim.lo) / span, (lim.hi - mx0) / span)
        cols.append(np.where(np.isnan(pos), np.inf, pos))
        where.append(np.where((mn0 - lim.lo) < (lim.hi - mx0), u0n, u0x) if exact else None)
    else:  # Why skip: the extrema are the costliest part and no joint has a range here
        cols.append(np.full_like(T, np.inf))
        where.append(zeros if exact else None)
    peak_v = None
    cr = c
    for r, L in ((1, lim.vmax), (2, lim.amax), (3, lim.jmax)):
        cr = deriv(cr, 1)
        if r > 1 and not np.any(np.isfinite(L)):
            cols.append(np.full_like(T, np.inf))
            where.append(zeros if exact else None)
            continue
        if cr.shape[1] == 0:
            cols.append(np.ones_like(T))
            where.append(np.zeros_like(T) if exact else None)
            continue
        mn, un, mx, ux = ext(cr)
        peak = np.maximum(np.abs(mn), np.abs(mx))
        if r == 1:
            peak_v, vmin, vmax, uvn, uvx = peak, mn, mx, un, ux
        with np.errstate(divide="ignore", invalid="ignore"):
            cols.append(np.where(np.isfinite(L), 1.0 - peak / (L * T ** r), np.inf))
        where.append(np.where(np.abs(mn) > np.abs(mx), un, ux) if exact else None)
    cols.append(np.where(sgn != 0, _overshoot_margin(Y, deriv(c, 1), sgn, peak_v,
                                                         None if Yr is None else (Yr, T),
                                                         np.where(sgn > 0, vmin, -vmax), ends)
                         if exact else
                         # pre-screen: optimistic tolerance, so it never rejects an exactly feasible T
                         np.where(sgn > 0, vmin, -vmax) / np.maximum(peak_v, 1e-300) + 1e-6, np.inf))
    where.append(np.where(sgn > 0, uvn, uvx) if exact else None)
    M = np.stack(cols, axis=-1)
    worst = np.argmin(M, axis=-1)
    u_w = (np.take_along_axis(np.stack(where, -1), worst[:, None], -1)[:, 0] if exact
           else np.zeros_like(T))
    return np.min(M, axis=-1), worst, u_w


def end_multiplicity(Y: np.ndarray, Yr: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Orders k0, k1 of the roots of y'(u; T) at u = 0 and u = 1 that hold for EVERY T.

    ``y^(k)(0) = T^k x0^(k)`` and ``y^(k)(1) = T^k xf^(k)``: a zero boundary velocity (and
    acceleration ...) is a root of y' at that end whatever T is. Detected from Y (N, D+1, m+1):
    its rows 1..m are the start data exactly, so the test is exact (== 0); with the reversed
    tensor ``Yr`` (rows = the end data exactly) the end side is exact too, else it is the end
    value computed from Y with a 1e-13 relative tolerance.
    Why exact: a boundary value's weight grows like T^k, so no T-independent threshold can
    call it negligible (seen: a0 = 1e-11 s-wrong with |D| = 4 reverses visibly at T = 6e3 s).
    """
    N, D1, m1 = Y.shape
    i = np.arange(D1, dtype=float)
    scale = np.maximum(np.max(np.abs(Y), axis=(1, 2)), 1e-300)
    k0, k1 = np.zeros(N, int), np.zeros(N, int)
    go0, go1 = np.ones(N, bool), np.ones(N, bool)
    fall = np.ones(D1)
    for k in range(1, m1):
        fall = fall * np.maximum(i - (k - 1), 0)  # i (i-1) ... (i-k+1): d^k/du^k u^i at 1
        z0 = np.all(Y[:, k, :] == 0, axis=1)
        if Yr is not None:
            z1 = np.all(Yr[:, k, :] == 0, axis=1)
        else:
            z1 = np.all(np.abs(np.einsum("i,nik->nk", fall, Y)) <= 1e-13 * scale[:, None], axis=1)
        go0 &= z0
        go1 &= z1
        k0 += go0
        k1 += go1
    return k0, k1


def _overshoot_margin(Y, d, sgn, peak, rev=None, low_v=None, ends=None):
    """min over [0,1] of s*q/peak, q = y' with the T-independent end roots divided out first.

    Why: a root of y' fixed at an end (vf = 0, ...) makes the true minimum near that end of
    order eps^3 when the window closes there; dividing out u^k0 (1-u)^k1 (>= 0 on [0, 1])
    leaves a polynomial of the same sign whose end value changes linearly with T.
    ``peak`` (N,) is max |y'| on [0, 1]: the tolerance is relative to it (not to max |q|,
    which can be ~16x larger and then admitted reversals 16x beyond the documented tolerance).

    With ``rev = (Yr, T)`` (z(w) = y(1 - w), see ``reverse_tensor``), [0, 1/2] uses ``y'/u^k0`` and
    [1/2, 1] uses ``z'/w^k1``: each factor is divided out where it is exact (dropping zero
    low-order coefficients) and the half near each end is evaluated from that end's data.
    Why: the synthetic division by (1-u) in the forward basis leaves an absolute error of
    round-off times the largest coefficient at u = 0, which swamps a start velocity
    ``T v0 ~ 1e-13`` (seen: windows starting at 5e-13 s instead of 0).

    ``low_v`` (N,): the exact min of s*y' on [0, 1] (already known from the velocity
    extrema). Where no end root is divided out (k0 = k1 = 0) q is y' itself, so when
    ``low_v`` is far above round-off (> 1e-6 of the peak) it is the answer and the two-sided
    evaluation (about a third of the cost of a margin) is skipped.
    """
    k0, k1, ok = end_data(Y, sgn, None if rev is None else rev[0]) if ends is None else ends
    out = np.empty(d.shape[0])
    bad = ~ok
    half = lambda q: q * 0.5 ** np.arange(q.shape[1])  # noqa: E731  (exact: powers of 2)
    ext = lambda q: unit_extrema(q) if q.shape[1] > 1 else (q[:, 0], None, q[:, 0], None)  # noqa: E731
    one = k0.size and k0.min() == k0.max() and k1.min() == k1.max()  # common: skip np.unique
    for a in ([k0[0]] if one else np.unique(k0)):
        for b in ([k1[0]] if one else np.unique(k1)):
            sel = np.arange(k0.size) if one else np.nonzero((k0 == a) & (k1 == b))[0]
            if sel.size == 0:
                continue
            if low_v is not None and a == 0 and b == 0:
                easy = low_v[sel] > 1e-6 * peak[sel]
                out[sel[easy]] = low_v[sel[easy]] / peak[sel[easy]] + OVERSHOOT_TOL
                sel = sel[~easy]
                if sel.size == 0:
                    continue
            s = sgn[sel]
            if rev is not None:
                Yr, T = rev
                dr = deriv(coeffs_at(Yr[sel], T[sel]), 1)
                mn0, _, mx0, _ = ext(half(d[sel, a:]))
                mn1, _, mx1, _ = ext(half(dr[:, b:]))  # s*y'(1-w) = -s*z'(w)
                low = np.minimum(np.where(s > 0, mn0, -mx0), np.where(s > 0, -mx1, mn1))
            else:
                mn, _, mx, _ = ext(_divide_one_minus_u(d[sel, a:], b))
                low = np.where(s > 0, mn, -mx)
            out[sel] = low / np.maximum(peak[sel], 1e-300) + OVERSHOOT_TOL
    return np.where(bad, np.minimum(out, -1.0), out)


def _divide_one_minus_u(q: np.ndarray, b: int) -> np.ndarray:
    """Quotient of q (N, K) by (1 - u)^b, synthetic division (remainders dropped)."""
    for _ in range(b):
        if q.shape[1] < 2:
            break
        n = q.shape[1] - 1
        Q = np.zeros((q.shape[0], n))
        Q[:, n - 1] = -q[:, n]
        for i in range(n - 1, 0, -1):
            Q[:, i - 1] = Q[:, i] - q[:, i]
        q = Q
    return q


def end_data(Y: np.ndarray, sgn: np.ndarray, Yr: np.ndarray | None = None):
    """T-independent end data of rows Y (N, D+1, m+1): ``(k0, k1, end_signs_ok)``, each (N,)."""
    k0, k1 = end_multiplicity(Y, Yr)
    return k0, k1, end_signs_ok(Y, k0, k1, sgn, Yr)


def end_signs_ok(Y, k0, k1, sgn, Yr=None) -> np.ndarray:
    """T-independent necessary condition: the motion leaves toward the target and arrives
    from the start side. The first nonzero start derivative x0^(k0+1) must have the sign s;
    near the end y'(1 - e) ~ (-e)^k1 xf^(k1+1), so (-1)^k1 xf^(k1+1) must have the sign s.
    Exact (no tolerance), which a relative tolerance on y' cannot be for tiny T.
    """
    N, D1, m1 = Y.shape
    rows = np.arange(N)
    i = np.arange(D1, dtype=float)
    a = np.minimum(k0 + 1, m1 - 1)
    lead0 = Y[rows, a, a]
    ok = (k0 + 1 >= m1) | (sgn * lead0 >= 0)
    b = np.minimum(k1 + 1, m1 - 1)
    if Yr is not None:  # z(w) = y(1 - w): s*y'(1 - w) = -s*z'(w) ~ -s*b*Yr[b, b]*T^b*w^(b-1)
        ok &= (k1 + 1 >= m1) | (-sgn * Yr[rows, b, b] >= 0)
        return ok | (sgn == 0)
    fall = np.ones((N, D1))
    for r in range(m1 - 1):
        fall = np.where((r < b)[:, None], fall * np.maximum(i - r, 0)[None, :], fall)
    lead1 = np.einsum("ni,ni->n", fall, Y[rows, :, b])
    ok &= (k1 + 1 >= m1) | (sgn * (-1.0) ** k1 * lead1 >= 0)
    return ok | (sgn == 0)


def group_margin(Y, T, lim, sgn, exact=True, Yr=None, ends=None):
    """:func:`margins` for groups of synchronized joints: Y (P, n, D+1, m+1), T (P,) or (P, K).

    ``Yr`` (optional, like ``Y``): the reversed tensors (see :func:`margins`); ``ends``
    (optional): :func:`group_end_data` of the same groups.

    Returns margin (P[, K]) = min over joints, worst constraint and the joint that binds.
    """
    P, n = Y.shape[:2]
    T = np.asarray(T, float)
    K = T.shape[1] if T.ndim == 2 else None
    TT = T[:, None, :] if K else None
    shape = (P, n, K) if K else (P, n)
    if K:
        flat = lambda A: np.broadcast_to(A[:, :, None], shape + A.shape[2:]).reshape((-1,) + A.shape[2:])  # noqa: E731
        Tf = np.broadcast_to(TT, shape).reshape(-1)
    else:  # Why: no broadcast needed; broadcast_to was a large part of a small call's cost
        flat = lambda A: A.reshape((-1,) + A.shape[2:])  # noqa: E731
        Tf = np.repeat(T, n) if n > 1 else T
    limf = JointLimits(*(flat(np.asarray(getattr(lim, k), float)) for k in ("lo", "hi", "vmax", "amax", "jmax")))
    m, w, u = margins(flat(Y), Tf, limf, flat(np.asarray(sgn, float)), exact,
                      None if Yr is None else flat(Yr),
                      None if ends is None else tuple(flat(np.asarray(e)) for e in ends))
    m, w, u = m.reshape(shape), w.reshape(shape), u.reshape(shape)
    j = np.argmin(m, axis=1)
    take = lambda a: np.take_along_axis(a, j[:, None], 1)[:, 0]  # noqa: E731
    return take(m), take(w), j, take(u)


def group_end_data(Y: np.ndarray, sgn: np.ndarray, Yr: np.ndarray | None = None):
    """:func:`end_data` for groups: Y (P, n, D+1, m+1), sgn (P, n) -> three arrays (P, n)."""
    P, n = Y.shape[:2]
    flat = lambda A: A.reshape((-1,) + A.shape[2:])  # noqa: E731
    e = end_data(flat(Y), np.asarray(sgn, float).reshape(-1), None if Yr is None else flat(Yr))
    return tuple(a.reshape(P, n) for a in e)


def take_ends(ends, idx):
    """Rows ``idx`` of :func:`group_end_data` (None passes through)."""
    return None if ends is None else tuple(a[idx] for a in ends)
