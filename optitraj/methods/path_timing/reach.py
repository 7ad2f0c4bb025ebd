"""TOPP-RA's reachability analysis on the collocated rows, compiled: no Python per stage.

The problem (Pham & Pham 2018, "A new approach to time-optimal path parameterization based on
reachability analysis"): grid ``s_0 < ... < s_N``, state ``x_i = s'^2`` at ``s_i``, control
``u_i = s''`` constant on interval ``i`` (``x_{i+1} = x_i + 2 ds_i u_i``), and per stage the
rows ``lo_k <= a_k u + b_k x <= hi_k`` of :func:`.collocation.collocated_rows` with
``0 <= x <= xmax_i``. Like toppra's Seidel solver, ``|u| <= UMAX`` and ``x <= XMAX``.

Per stage, at a fixed ``x`` the rows leave ``u`` an interval ``[L(x), U(x)]``: ``L`` is the
max of the lower lines ``u >= p + q x`` (rows with ``a != 0``), so convex; ``U`` the min of the
upper lines, concave. Rows with ``a ~ 0`` bound ``x`` alone. Then:

* the stage's maximum-velocity set ``{x : L(x) <= U(x)}`` is an interval (``L - U`` is
  convex), independent of the other stages: its ends are found by Newton's method on the
  convex piecewise-linear ``f = L - U`` from outside (the active pair of lines is a
  supporting line of ``f``, so each step lands on a new piece or on the root; finitely many
  steps, typically 1-3);
* backward pass: ``K_N = {sd1^2}`` and ``K_i = {x in MVC_i : exists u in [L(x), U(x)] with
  x + 2 ds u in K_{i+1}}``. The coupling is separable per line: every lower line ``l`` must
  satisfy ``x + 2 ds l(x) <= max K_{i+1}`` and every upper line ``m`` ``x + 2 ds m(x) >=
  min K_{i+1}``, each a linear bound on ``x``: O(rows) per stage, no LP solver;
* forward greedy pass from ``x_0 = sd0^2``: ``u_i = min(U(x_i), (max K_{i+1} - x_i) / 2 ds)``.

This is the optimum toppra's per-stage 2-D LPs reach (``tests/test_path_reach.py`` checks it
against toppra's own solver). toppra's forward pass lowers each ``x_{i+1}`` by
``min(1e-8, 1e-4 x_{i+1})`` before clamping it into ``K_{i+1}``; ``margin`` does the same by
default. Why keep it: the law is then TOPP-RA's (speeds within ~1e-9 relative of toppra's),
and each next state has slack inside its controllable set. It costs duration: up to 2.4e-5
relative at 40 waypoints (the path parameter is normalized, so ``x`` is small there);
``margin=0`` gives the exact greedy optimum (the state clamped into ``K_{i+1}``).

Compiled by numba when it is installed (``OPTITRAJ_NO_JIT=1`` disables it), as in
:mod:`optitraj.extrema_kernel`.
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import _njit

UMAX = 1e8  # |u| bound, toppra's Seidel VAR_MAX (never active on a sane path)
XMAX = 1e8  # x bound, likewise
A_TINY = 1e-12  # |a| <= A_TINY |b| (or a == 0): the row bounds x alone
F_RTOL = 1e-12  # L(x) <= U(x) accepted within this relative round-off
GAP_RTOL = 1e-9  # a forward step whose u-interval is empty by more than this: trouble
START_ATOL = 1e-5  # toppra's SMALL: a start speed^2 outside K_0 by more is infeasible
MAX_NEWTON = 100
TOPPRA_MARGIN = 1e-8  # toppra's forward pass: x_{i+1} = max(x - TINY, 0.9999 x), TINY = 1e-8
MARGIN_REL = 1e-4
CUT_RTOL = 1e-12  # a coupling line whose r exceeds bound * c by more cannot move the bound

OK, INFEASIBLE, TROUBLE = 0, 1, 2


@_njit
def _lines(a, b, lo, hi, i, xmax, pl, ql, pu, qu):
    """Lower lines ``u >= pl + ql x`` and upper lines ``u <= pu + qu x`` of stage ``i`` into
    the scratch arrays (the |u| bounds first), and the interval the x-only rows leave.

    Returns ``(nl, nu, xa, xb, ok, L0, U0)``; ``ok`` is False when an x-only row cannot hold;
    ``L0, U0``: ``L(0), U(0)`` (the largest lower and the smallest upper ``p``: the lines' values
    at ``x = 0``, what :func:`_interval` finds there).
    """
    m = a.shape[1]
    pl[0], ql[0], pu[0], qu[0] = -UMAX, 0.0, UMAX, 0.0
    nl, nu = 1, 1
    L0, U0 = -UMAX, UMAX
    xa, xb = 0.0, min(xmax[i], XMAX)
    for k in range(m):
        ak, bk, lk, hk = a[i, k], b[i, k], lo[i, k], hi[i, k]
        if ak == 0.0 or abs(ak) <= A_TINY * abs(bk):
            # Why: with a ~ 0 the row is lo <= b x <= hi up to a u term below round-off; as a
            # line its p, q would be huge and L - U would cancel catastrophically.
            if bk > 0.0:
                xb = min(xb, hk / bk)
                xa = max(xa, lk / bk)
            elif bk < 0.0:
                xa = max(xa, hk / bk)
                xb = min(xb, lk / bk)
            elif lk > 0.0 or hk < 0.0:
                return nl, nu, xa, xb, False, L0, U0
            continue
        r = 1.0 / ak
        q = -bk * r
        if ak > 0.0:
            if hk < np.inf:
                pu[nu], qu[nu] = hk * r, q
                U0 = min(U0, pu[nu])
                nu += 1
            if lk > -np.inf:
                pl[nl], ql[nl] = lk * r, q
                L0 = max(L0, pl[nl])
                nl += 1
        else:
            if lk > -np.inf:
                pu[nu], qu[nu] = lk * r, q
                U0 = min(U0, pu[nu])
                nu += 1
            if hk < np.inf:
                pl[nl], ql[nl] = hk * r, q
                L0 = max(L0, pl[nl])
                nl += 1
    return nl, nu, xa, xb, True, L0, U0


@_njit
def _interval(x, pl, ql, nl, pu, qu, nu):
    """``L(x), slope of its active line, U(x), slope of its active line``."""
    L, sL = pl[0] + ql[0] * x, ql[0]
    for k in range(1, nl):  # (selects, not branches: the first largest line, as before)
        v = pl[k] + ql[k] * x
        g = v > L
        sL = ql[k] if g else sL
        L = v if g else L
    U, sU = pu[0] + qu[0] * x, qu[0]
    for k in range(1, nu):
        v = pu[k] + qu[k] * x
        g = v < U
        sU = qu[k] if g else sU
        U = v if g else U
    return L, sL, U, sU


@_njit
def _mvc_end(x, bound, upper, pl, ql, nl, pu, qu, nu):
    """Newton on ``f = L - U`` from ``x`` towards ``bound`` (down if ``upper``): the first
    ``x`` with ``f <= 0``. Returns ``(x, status)``."""
    for _ in range(MAX_NEWTON):
        L, sL, U, sU = _interval(x, pl, ql, nl, pu, qu, nu)
        f = L - U
        # Why the slopes in the tolerance: a steep line (a small) has large p and q, and
        # p + q x carries their round-off
        if f <= F_RTOL * (1.0 + abs(L) + abs(U) + (abs(sL) + abs(sU)) * abs(x)):
            return x, OK
        s = sL - sU
        if (upper and s <= 0.0) or (not upper and s >= 0.0):
            return x, INFEASIBLE  # f >= its supporting line > 0 on the whole way to bound
        step = f / s
        if abs(step) <= 4e-16 * abs(x):
            return x, OK  # the root is within round-off of x: f > 0 by round-off only
        x = x - step
        if (upper and x < bound) or (not upper and x > bound):
            return x, INFEASIBLE
    return x, TROUBLE


@_njit
def _cut(p, q, n, d2, k, side, xlo, xhi):
    """``[xlo, xhi]`` cut by ``side * (x + d2 (p + q x) - k) <= 0`` for each of ``n`` lines
    (``side`` +1: an upper bound on the next state, -1: a lower one). ``(xlo, xhi, ok)``.

    Why the test before each division: ``r / c`` moves the bound only if ``r < bound c``; a
    line whose ``r`` exceeds ``bound c`` by more than its round-off (``CUT_RTOL``) cannot move
    it, so most lines cost a product instead of a division, and the bounds are the same."""
    for i in range(n):
        c = side * (1.0 + d2 * q[i])
        r = side * (k - d2 * p[i])
        if c > 0.0:
            t = xhi * c
            if not r > t + CUT_RTOL * abs(t):
                xhi = min(xhi, r / c)
        elif c < 0.0:
            t = xlo * c
            if not r > t + CUT_RTOL * abs(t):
                xlo = max(xlo, r / c)
        elif r < 0.0:
            return xlo, xhi, False
    return xlo, xhi, True


@_njit
def _couple(pl, ql, nl, pu, qu, nu, d2, klo, khi, xlo, xhi):
    """``[xlo, xhi]`` cut by ``x + d2 l(x) <= khi`` (lower lines) and ``x + d2 m(x) >= klo``
    (upper lines), ``d2 = 2 ds``. Returns ``(xlo, xhi, ok)``."""
    xlo, xhi, ok = _cut(pl, ql, nl, d2, khi, 1.0, xlo, xhi)
    if not ok:
        return xlo, xhi, False
    return _cut(pu, qu, nu, d2, klo, -1.0, xlo, xhi)


@_njit
def _backward(a, b, lo, hi, xmax, ds, x1, K, pl, ql, pu, qu):
    """Controllable sets ``K`` (N + 1, 2) in place; returns a status and the failing stage."""
    N = ds.size
    K[N, 0], K[N, 1] = x1, x1
    for i in range(N - 1, -1, -1):
        nl, nu, xa, xb, ok, L0, U0 = _lines(a, b, lo, hi, i, xmax, pl, ql, pu, qu)
        if not ok or xa > xb * (1.0 + F_RTOL) + F_RTOL:
            return INFEASIBLE, i
        xa = min(xa, xb)
        top, st = _mvc_end(xb, xa, True, pl, ql, nl, pu, qu, nu)
        if st != OK:
            return st, i
        if xa == 0.0 and L0 - U0 <= F_RTOL * (1.0 + abs(L0) + abs(U0)):
            bot = 0.0  # (what _mvc_end's first test decides at x = 0, without its scan)
        else:
            bot, st = _mvc_end(xa, top, False, pl, ql, nl, pu, qu, nu)
            if st != OK:
                return st, i
        xlo, xhi, ok = _couple(pl, ql, nl, pu, qu, nu, 2.0 * ds[i], K[i + 1, 0], K[i + 1, 1],
                               bot, top)
        tol = F_RTOL * (1.0 + abs(xhi))
        if not ok or xlo > xhi + tol:
            return INFEASIBLE, i
        if xlo > xhi:  # empty by round-off only: the set is a point
            xlo = xhi
        K[i, 0], K[i, 1] = xlo, xhi
    return OK, -1


@_njit
def _forward(a, b, lo, hi, xmax, ds, x0, K, xs, pl, ql, pu, qu, margin):
    """Greedy pass: ``xs`` (N + 1,) in place; returns a status and the failing stage."""
    N = ds.size
    xs[0] = min(max(x0, K[0, 0]), K[0, 1])
    for i in range(N):
        nl, nu, xa, xb, ok, _, _ = _lines(a, b, lo, hi, i, xmax, pl, ql, pu, qu)
        x = xs[i]
        L, sL, U, sU = _interval(x, pl, ql, nl, pu, qu, nu)
        scale = 1.0 + abs(L) + abs(U) + (abs(sL) + abs(sU)) * x
        d2 = 2.0 * ds[i]
        klo, khi = K[i + 1, 0], K[i + 1, 1]
        if d2 > 0.0:
            U = min(U, (khi - x) / d2)
            L = max(L, (klo - x) / d2)
        if U < L - GAP_RTOL * scale:
            return TROUBLE, i
        xn = x + d2 * U
        if margin > 0.0:
            xn = max(xn - margin, (1.0 - MARGIN_REL) * xn)
        xs[i + 1] = min(max(xn, klo), khi)
    return OK, -1


@_njit
def _reach(a, b, lo, hi, xmax, ds, x0, x1, K, xs, margin):
    """Both passes; returns ``(status, stage)`` (stage -1 when OK)."""
    m = a.shape[1] + 1
    pl, ql, pu, qu = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    st, i = _backward(a, b, lo, hi, xmax, ds, x1, K, pl, ql, pu, qu)
    if st != OK:
        return st, i
    if x0 > K[0, 1] + START_ATOL or x0 < K[0, 0] - START_ATOL:
        return INFEASIBLE, 0
    tol = GAP_RTOL * (1.0 + K[0, 1])
    if x0 > K[0, 1] + tol or x0 < K[0, 0] - tol:
        return TROUBLE, 0  # toppra accepts it within its SMALL: let it decide
    return _forward(a, b, lo, hi, xmax, ds, x0, K, xs, pl, ql, pu, qu, margin)


def reachability(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, xmax: np.ndarray,
                 ds: np.ndarray, x0: float, x1: float, margin: float = TOPPRA_MARGIN):
    """Time-optimal grid profile under the stage rows (see the module notes).

    Parameters
    ----------
    a, b, lo, hi : arrays, shape (N, m)
        Stage rows ``lo <= a u + b x <= hi`` (``lo``/``hi`` may be infinite).
    xmax : array, shape (N,)
        Bound ``x <= xmax`` per stage.
    ds : array, shape (N,)
        Grid intervals (``> 0``).
    x0, x1 : float
        Squared path speeds at both ends.
    margin : float
        Each forward step lowers ``x_{i+1}`` by ``min(margin, 1e-4 x_{i+1})`` (toppra's rule),
        then clamps it into ``K_{i+1}``; 0 gives the exact greedy optimum.

    Returns
    -------
    status : int
        ``OK``, ``INFEASIBLE`` (a controllable set is empty, or the start outside ``K_0``) or
        ``TROUBLE`` (round-off beyond the tolerances: ask another solver).
    xs : array, shape (N + 1,)
        Squared path speeds at the grid (meaningful when OK).
    K : array, shape (N + 1, 2)
        The controllable sets.
    """
    N = ds.size
    K = np.zeros((N + 1, 2))
    xs = np.zeros(N + 1)
    # (lo, hi may be read-only views of one row, as collocated_rows gives them: kept as views)
    args = [v if isinstance(v, np.ndarray) and v.dtype == float and v.ndim == 2 and
            (v.flags.c_contiguous or v.strides[0] == 0) else np.ascontiguousarray(v, dtype=float)
            for v in (a, b, lo, hi)]
    st, _ = _reach(*args, np.ascontiguousarray(xmax, dtype=float),
                   np.ascontiguousarray(ds, dtype=float), float(x0), float(x1), K, xs,
                   float(margin))
    return int(st), xs, K
