"""Exact extrema of every piece of a piecewise polynomial, all derivative orders in one pass.

For one polynomial ``p`` of degree ``D`` on ``u in [0, 1]`` (a piece in normalized time), the
extrema of ``p^(m)`` lie at ``u = 0``, ``u = 1`` or at real roots of ``p^(m+1)``. The roots of
every derivative are found by one CASCADE from the top: ``p^(D)`` is constant; on each interval
between consecutive roots of ``p^(k+1)`` (and the ends), ``p^(k)`` is monotone, so it has at
most one root there, and a sign change brackets it. A bracketed root is refined by safeguarded
Newton (bisection whenever a Newton step leaves the bracket or converges too slowly), to the
last bits of ``u``. One cascade per (piece, joint) gives the candidates of every order at once.

Why this and not companion eigenvalues (the reference implementation in
:func:`optitraj.verify._poly_extrema_reference`): the same candidate set, but no eigenvalue
solve per polynomial, no division by a leading coefficient (a tiny or zero leading
coefficient is just a polynomial of lower degree here), and a compiled loop over pieces.

Why the candidate set is safe: evaluating the polynomial at extra points inside the interval
never raises its maximum above the true one, so the roots of ``p^(m+2)`` are candidates of
order ``m`` too. A root of ``p^(m+1)`` of even multiplicity (no sign change) is not an extremum
of ``p^(m)``; a pair of roots so close that round-off hides their sign change lies within
round-off of a root of ``p^(m+2)``, which is a candidate: the peak cannot be missed by more
than the round-off of one evaluation.

Compiled by numba when it is installed (``OPTITRAJ_NO_JIT=1`` disables it); without it the
same functions run as Python (correct, slow).
"""

from __future__ import annotations

import os

import numpy as np

try:  # optional compiled path
    import numba as _nb
except ImportError:  # pragma: no cover - exercised where numba is absent
    _nb = None

COMPILED = _nb is not None and os.environ.get("OPTITRAJ_NO_JIT", "") in ("", "0")
MAX_ITER = 200  # per bracketed root; bisection alone halves [0, 1] to 1e-60 in 200 steps


def _njit(f):
    """``numba.njit(cache=True)`` or the identity: one source for both paths."""
    return _nb.njit(cache=True, error_model="numpy", nogil=True)(f) if COMPILED else f


def _njit_inline(f):
    """As :func:`_njit`, inlined into its callers by numba."""
    return _nb.njit(cache=True, error_model="numpy", nogil=True, inline="always")(f) if COMPILED else f


def _njit_parallel(f):
    """As :func:`_njit`, with numba's ``prange`` spread over its threads."""
    return _nb.njit(cache=True, error_model="numpy", nogil=True, parallel=True)(f) \
        if COMPILED else f


_prange = _nb.prange if COMPILED else range


def writable(a) -> np.ndarray:
    """A C-contiguous float array that is writable (a copy of a read-only one).

    Why: numba's fast dispatch types only writable arrays; a read-only argument (every
    ``Trajectory`` keeps its arrays read-only) takes its slow path, ~40 us a call, more than
    the kernel on a one-piece motion. The kernels never write their inputs.
    """
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()
CHUNK = 256  # pieces per parallel task (each task has its own workspace)


@_njit_inline
def _eval(d, k, n, u):
    """Value at ``u`` of row ``k`` of ``d`` (ascending, first ``n`` entries)."""
    v = 0.0
    for i in range(n - 1, -1, -1):
        v = v * u + d[k, i]
    return v


@_njit_inline
def _low_root(d, k, n, a, b, x):
    """The root in (a, b) of row ``k`` of degree 1 or 2 in closed form (cancellation-free),
    or ``x`` when none falls strictly inside (round-off: Newton then starts from ``x``)."""
    left, right = min(a, b), max(a, b)
    if n == 2:
        r = -d[k, 0] / d[k, 1] if d[k, 1] != 0.0 else x
        return r if left < r < right else x
    c0, c1, c2 = d[k, 0], d[k, 1], d[k, 2]
    if c2 == 0.0:
        r = -c0 / c1 if c1 != 0.0 else x
        return r if left < r < right else x
    disc = c1 * c1 - 4.0 * c2 * c0
    if disc < 0.0:
        return x
    q = -0.5 * (c1 + (np.sqrt(disc) if c1 >= 0.0 else -np.sqrt(disc)))
    r1 = q / c2
    if left < r1 < right:
        return r1
    if q != 0.0:
        r2 = c0 / q
        if left < r2 < right:
            return r2
    return x


@_njit_inline
def _root(d, k, n, a, b, fa, fb, tol):
    """The root of row ``k`` (monotone on [a, b], ``fa * fb < 0``) by safeguarded Newton:
    a Newton step when it stays inside the bracket and halves the step at least as fast as
    bisection would, else bisection; stops when the bracket is one floating-point step or the
    value is within ``tol``, the rounding error of evaluating the row (Why: near a multiple
    root Newton converges linearly and ~50 more steps only move x inside the noise; a value
    of the order above at such an x differs from its value at the true root by less than
    ``tol`` times the distance, i.e. by less than its own rounding error)."""
    if abs(fb) <= tol:  # an end within round-off of a root (a multiple root at a rest end,
        return b        # whose value's sign is noise): the same stop as below, ~40 steps fewer
    if abs(fa) <= tol:
        return a
    lo, hi = (a, b) if fa < 0.0 else (b, a)  # f(lo) < 0 < f(hi)
    dx_old = abs(b - a)
    x = 0.5 * (a + b)
    if n <= 3:  # a line or a parabola: its closed-form root as Newton's start (Why: ~4 steps
        x = _low_root(d, k, n, a, b, x)  # fewer on a quadratic row; Newton only checks it)
    for _ in range(MAX_ITER):
        f = d[k, n - 1]  # value and slope in one Horner pass (the value as _eval computes it)
        df = 0.0
        for i in range(n - 2, -1, -1):
            df = df * x + f
            f = f * x + d[k, i]
        if abs(f) <= tol:
            return x
        if f < 0.0:
            lo = x
        else:
            hi = x
        x_new = x - f / df if df != 0.0 else lo
        left, right = min(lo, hi), max(lo, hi)
        if not (left < x_new < right) or abs(2.0 * f) > abs(dx_old * df):
            x_new = 0.5 * (lo + hi)
            if x_new == lo or x_new == hi:
                return x_new
        dx_old = abs(x_new - x)
        if x_new == x:
            return x
        x = x_new
    return x


@_njit_inline
def _level_roots(d, k, n, brk, nb, out):
    """Roots in (0, 1) of row ``k`` (``n`` coefficients) between the sorted breakpoints
    ``brk[:nb]`` (0, the roots of row ``k + 1``, 1); written to ``out``, count returned."""
    cnt = 0
    tol = 0.0  # the rounding error bound of Horner on [0, 1]: ~2 n eps sum |coefficients|
    for i in range(n):
        tol += abs(d[k, i])
    tol *= 4.0 * n * 2.220446049250313e-16
    fa = _eval(d, k, n, brk[0])
    for i in range(nb - 1):
        a, b = brk[i], brk[i + 1]
        fb = _eval(d, k, n, b)
        if fa == 0.0:
            if i > 0:
                out[cnt] = a
                cnt += 1
        elif fb != 0.0 and (fa < 0.0) != (fb < 0.0):
            out[cnt] = _root(d, k, n, a, b, fa, fb, tol)
            cnt += 1
        fa = fb
    return cnt


@_njit
def _one(c, K, max_order, d, roots, nroot, brk, res, p):
    """Extrema of orders 0..max_order of one polynomial ``c`` (K ascending, normalized time)
    into ``res[:, :, p]`` = (min, u_min, max, u_max) per order."""
    for i in range(K):
        d[0, i] = c[i]
    for k in range(1, K):
        for i in range(K - k):
            d[k, i] = d[k - 1, i + 1] * (i + 1)
    nroot[K - 1] = 0  # the top derivative is a constant: no isolated root
    for k in range(K - 2, 0, -1):
        n = K - k
        brk[0] = 0.0
        m = nroot[k + 1]
        for i in range(m):
            brk[1 + i] = roots[k + 1, i]
        brk[m + 1] = 1.0
        nroot[k] = _level_roots(d, k, n, brk, m + 2, roots[k])
    for m in range(min(max_order + 1, K)):
        n = K - m
        v0 = _eval(d, m, n, 0.0)
        v1 = _eval(d, m, n, 1.0)
        mn, un, mx, ux = v0, 0.0, v0, 0.0
        if v1 < mn:
            mn, un = v1, 1.0
        if v1 > mx:
            mx, ux = v1, 1.0
        for lev in range(m + 1, min(m + 3, K)):
            for i in range(nroot[lev]):
                u = roots[lev, i]
                v = _eval(d, m, n, u)
                if v < mn:
                    mn, un = v, u
                if v > mx:
                    mx, ux = v, u
        res[m, 0, p], res[m, 1, p], res[m, 2, p], res[m, 3, p] = mn, un, mx, ux


@_njit
def _all(cu, max_order, res):
    P, K = cu.shape
    d = np.zeros((K, K))
    roots = np.zeros((K + 1, K + 1))
    nroot = np.zeros(K + 1, np.int64)
    brk = np.zeros(K + 2)
    for p in range(P):
        _one(cu[p], K, max_order, d, roots, nroot, brk, res, p)


@_njit
def _all_time(c, h, max_order, vmin, tmin, vmax, tmax, lo, hi):
    """Per piece ``lo:hi`` and joint of ``c`` (S, n, K; local time), normalized to u in
    [0, 1], the extrema of each time derivative written to the (max_order + 1, S, n) outputs.

    Why no default arguments: numba's fast dispatch does not take omitted arguments; a call
    relying on a default goes through its slow path (~60 us)."""
    S, n, K = c.shape
    d = np.zeros((K, K))
    roots = np.zeros((K + 1, K + 1))
    nroot = np.zeros(K + 1, np.int64)
    brk = np.zeros(K + 2)
    cu = np.zeros(K)
    res = np.zeros((max_order + 1, 4, 1))
    for s in range(lo, hi):
        hs = h[s]
        for j in range(n):
            f = 1.0
            for k in range(K):
                cu[k] = c[s, j, k] * f
                f *= hs
            _one(cu, K, max_order, d, roots, nroot, brk, res, 0)
            f = 1.0
            for m in range(max_order + 1):
                vmin[m, s, j] = res[m, 0, 0] / f
                tmin[m, s, j] = res[m, 1, 0] * hs
                vmax[m, s, j] = res[m, 2, 0] / f
                tmax[m, s, j] = res[m, 3, 0] * hs
                f *= hs


@_njit_parallel
def _all_time_parallel(c, h, max_order, vmin, tmin, vmax, tmax):
    S = c.shape[0]
    nc = (S + CHUNK - 1) // CHUNK
    for k in _prange(nc):
        _all_time(c, h, max_order, vmin, tmin, vmax, tmax, k * CHUNK, min(S, (k + 1) * CHUNK))


def unit_extrema(cu: np.ndarray, max_order: int = 3) -> np.ndarray:
    """Extrema over ``u in [0, 1]`` of the derivatives d^m/du^m, m = 0..max_order, of many
    polynomials.

    Parameters
    ----------
    cu : array, shape (P, K)
        Ascending coefficients in ``u``.
    max_order : int

    Returns
    -------
    array, shape (max_order + 1, 4, P)
        Per order: minimum, its ``u``, maximum, its ``u`` (the first candidate among
        ``0, 1, roots...`` on ties). Orders above the degree give zeros.
    """
    cu = writable(cu)
    P, K = cu.shape
    res = np.zeros((max_order + 1, 4, P))
    if K == 0 or P == 0:
        return res
    _all(cu, int(max_order), res)
    return res


def piece_extrema(coeffs: np.ndarray, durations: np.ndarray, max_order: int = 3,
                  parallel: bool = False):
    """Exact extrema of the k-th TIME derivative of every piece and joint, k = 0..max_order.

    Parameters
    ----------
    coeffs : array, shape (S, n, K)
        Ascending powers of the local time ``tau = t - breaks[s]``.
    durations : array, shape (S,)
        Piece durations (> 0).
    max_order : int
    parallel : bool
        Spread chunks of pieces over numba's threads (the result does not depend on it).

    Returns
    -------
    vmin, tmin, vmax, tmax : arrays, shape (max_order + 1, S, n)
        Minimum and maximum of each derivative over each piece's continuous interval, and the
        local time ``tau`` where they occur.
    """
    c, h = writable(coeffs), writable(durations)
    out = np.zeros((4, max_order + 1) + c.shape[:2])
    if c.size:
        if parallel and c.shape[0] > CHUNK:
            _all_time_parallel(c, h, int(max_order), out[0], out[1], out[2], out[3])
        else:
            _all_time(c, h, int(max_order), out[0], out[1], out[2], out[3], 0, c.shape[0])
    return out[0], out[1], out[2], out[3]


@_njit
def _evaluate(c, breaks, t, order, fall, out):
    """``out[i] = d^order[i] q / dt^order[i]`` at ``t[i]``, as :func:`optitraj.extrema.evaluate`
    computes it in numpy (the same segment rule, derivative coefficients and Horner steps)."""
    S, n, K = c.shape
    for i in range(t.shape[0]):
        s = np.searchsorted(breaks, t[i], side="right") - 1
        s = min(max(s, 0), S - 1)
        x = t[i] - breaks[s]
        m = order[i]
        for j in range(n):
            if m >= K:
                out[i, j] = 0.0
                continue
            v = c[s, j, K - 1] * fall[m, K - 1 - m]
            for k in range(K - m - 2, -1, -1):
                v = v * x + c[s, j, k + m] * fall[m, k]
            out[i, j] = v


def evaluate_at(coeffs, breaks, t, order, fall) -> np.ndarray | None:
    """Compiled values of :func:`optitraj.extrema.evaluate` (C, n), or None without numba."""
    if not COMPILED:
        return None
    out = np.empty((t.shape[0], coeffs.shape[1]))
    _evaluate(writable(coeffs), writable(breaks), writable(t),
              np.ascontiguousarray(order, dtype=np.int64), writable(fall), out)
    return out


@_njit
def _continuity(c, h, orders, fall):
    """Largest relative jump of derivatives 0..orders[s] at each interior breakpoint s, as
    :func:`optitraj.verify._continuity_error` computes it (the end value by Horner)."""
    S, n, K = c.shape
    err = 0.0
    for s in range(S - 1):
        hs = h[s]
        for k in range(min(orders[s], K - 1) + 1):
            for j in range(n):
                v = c[s, j, K - 1] * fall[k, K - 1 - k]
                for i in range(K - k - 2, -1, -1):
                    v = v * hs + c[s, j, i + k] * fall[k, i]
                right = c[s + 1, j, k] * fall[k, 0]
                e = abs(v - right) / max(1.0, abs(right))
                if e > err or e != e:
                    err = e if e == e else np.inf
    return err


def continuity_error(coeffs, durations, orders, fall) -> float | None:
    """Compiled :func:`optitraj.verify._continuity_error` of a piecewise polynomial, or None
    without numba."""
    if not COMPILED:
        return None
    return float(_continuity(writable(coeffs), writable(durations),
                             np.ascontiguousarray(orders, dtype=np.int64), writable(fall)))


@_njit
def _motion_samples(c, breaks, m, start, t, q, qd, qdd, seg):
    S, n, K = c.shape
    for s in range(S):
        h = breaks[s + 1] - breaks[s]
        step = 1.0 / m[s]
        for i in range(m[s] + 1):
            r = start[s] + i
            x = (i * step if i < m[s] else 1.0) * h  # (np.linspace's values: the end exact)
            t[r] = breaks[s] + x
            seg[r] = s
            for j in range(n):
                v = c[s, j, K - 1]
                d1 = 0.0
                d2 = 0.0
                for k in range(K - 2, -1, -1):  # value, first and second derivative, one pass
                    d2 = d2 * x + 2.0 * d1
                    d1 = d1 * x + v
                    v = v * x + c[s, j, k]
                q[r, j], qd[r, j], qdd[r, j] = v, d1, d2


def motion_samples(coeffs, breaks, m):
    """``t, q, q', q'', piece`` at ``m[s] + 1`` equally spaced instants of every piece s (both
    ends included; values by Horner in one pass), or None without numba (the numpy reference
    :func:`optitraj.extrema_reference.motion_samples_numpy`: the same instants, values to
    round-off). Why compiled: ~0.8 ms in numpy for the 1,800 samples of a 1.8 s motion, more
    than its RNEA."""
    if not COMPILED:
        return None
    c = writable(coeffs)
    S, n, _ = c.shape
    m = np.ascontiguousarray(m, dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(m + 1)[:-1]]).astype(np.int64)
    M = int(np.sum(m + 1))
    t, seg = np.empty(M), np.empty(M, np.int64)
    q, qd, qdd = np.empty((M, n)), np.empty((M, n)), np.empty((M, n))
    _motion_samples(c, writable(breaks), m, start, t, q, qd, qdd, seg)
    return t, q, qd, qdd, seg

