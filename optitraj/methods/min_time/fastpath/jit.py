"""Optional numba-compiled fast path (beyond the paper).

Two searches for the minimum feasible motion time of a synchronized group, both certified by
the same exact root-based margin (every returned T passes it; the numpy check agrees):

- **quintics** (the default degree): an exchange method on sampled constraints
  (:func:`_exchange`). At any instant u the position, velocity, acceleration and
  no-overshoot constraints are quadratic inequalities in T (jerk: cubic), each NECESSARY for
  feasibility; jumping T to the next root of whichever is violated gives a proven lower
  bound (nothing below it is feasible, so no feasible window can be skipped). Newton on the
  binding constraint's peak instant (:mod:`.jit_sampled`) raises the bound about
  quadratically, and ONE exact evaluation just above it (``T (1 + rtol / 2)``) certifies the
  minimum. Typically 1-2 exact evaluations and ~2 bound updates per problem instead of ~16
  evaluations; in the rare case the samples cannot decide (round-off) it hands over to the
  scan below from its proven bound.
- **any odd degree**: the search of :mod:`.scalar`, compiled (geometric scan from the
  necessary lower bound, narrow-window golden search, safeguarded secant / exact-slope Newton
  with a closing probe pair).

Exact extrema from the roots of the derivative (closed forms up to degree 3, companion
eigenvalues above, Newton-polished); two-sided no-overshoot margin with the T-independent end
roots divided out; degree 5 uses the scalar-register kernel :func:`.jit_quintic._margin5`
(same operations as the general :func:`.jit_margin._margin`). Batches can spread over numba's
threads (:func:`min_time_batch`, ``parallel``); the result does not depend on it.

Used automatically by :func:`.scalar.min_time_one` and :func:`.search.min_time_batch` when
numba imports (set ``OPTITRAJ_NO_JIT=1`` to disable); without numba :data:`AVAILABLE` is
False and those fall back to their numpy / plain-Python code. Degenerate scales (a scan base
outside ``(1e-60, 1e60)``) are handed to the numpy batched path, as
:func:`.scalar.min_time_one` does. The compiled code uses numpy's floating-point semantics
(inf/nan, no ZeroDivisionError), as the numpy batched path.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ....curves.polynomial import _check_degree, _normalized_inverse
from .jit_margin import _margin, _nb, _njit, _prep_into, _slope
from .jit_quintic import _margin5, _slope5
from .jit_sampled import N_CON, N_EXTRA, N_FIXED, _add_row, _fixed_rows, _jump, _peak_bound
from .poly import MinTimeBatch

AVAILABLE = _nb is not None and os.environ.get("OPTITRAJ_NO_JIT", "") in ("", "0")
SAFE = 1e-13  # as .scalar.SAFE: every returned T must also pass the batched exact check
NOT_KEPT = (-2.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # _solve's info when the search did not keep it


# ----------------------------------------------------------------------- the search
SCAN_STOP = -0.25  # scan margins below this need not be exact (see _search)


# Why the group's arrays (Y, Yr, PK, S) are passed one by one and not as a tuple: a tuple of
# arrays cost ~45 ns per margin evaluation in reference counting (measured), a third of one.
@_njit(error_model="numpy", inline="always")
def _mg(Y, Yr, PK, S, T, stop=-np.inf):
    """Exact margin at T of one group: the quintic kernel for degree 5, else the general one."""
    if Y.shape[1] == 6 and Y.shape[2] == 3:
        return _margin5(Y, Yr, PK, S, T, stop)
    return _margin(Y, Yr, PK, S, T)


@_njit(error_model="numpy", inline="always")
def _sl(Y, T, info):
    if Y.shape[1] == 6 and Y.shape[2] == 3:
        return _slope5(Y, T, info)
    return _slope(Y, T, info)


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


@_njit(error_model="numpy")
def _exchange(Y, Yr, PK, S, SB, Q, base, rtol):
    """Minimum time of one quintic group by an exchange method on sampled constraints.

    :func:`.jit_sampled._jump` gives Ts, a proven lower bound (nothing in [base, Ts) is
    feasible) from a few fixed samples (:func:`.jit_sampled._constraint` lists the sampled
    constraints). Newton on the binding sampled constraint
    (:func:`.jit_sampled._peak_bound`: its peak instant, then its next root) raises the bound
    about quadratically; that instant joins the samples, which must all hold (else the one
    that binds next is refined). Then one exact evaluation at ``Ts (1 + rtol / 2)`` certifies
    it: feasible there and nothing below Ts is, so that time is minimal to rtol, with no scan
    and no narrow window to miss. When the exact check binds elsewhere, its worst instant is
    added and the loop goes on; once that adds nothing (round-off), probes a little higher and
    the safeguarded secant (:func:`_secant`) close the bracket [Ts, T].

    Returns (status, T, (margin, worst, joint, info) at T, Ts): status 0 = solved,
    2 = proven infeasible above base, 1 = undecided (no instant to add, or round-off); the
    scan then takes over from Ts.
    """
    nrow, nq = _fixed_rows(Y, PK, SB, Q)
    Ts, never, br, bz = _jump(Q, nq, base, -1, 0)
    if never:
        return 2, np.nan, _mg(Y, Yr, PK, S, Ts), Ts
    g = (np.nan, 0, 0, (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    for _ in range(12):
        if br >= 0 and nrow < SB.shape[0]:
            j = int(SB[br, 0])
            # Why stop at steps of 1e-8: convergence is quadratic, the next would be ~1e-16
            Tn, u, never = _peak_bound(Y, PK, j, SB[br, 1], bz, Ts, 1e-8)
            if never:
                return 2, np.nan, _mg(Y, Yr, PK, S, Ts), Ts
            Ts = max(Ts, Tn)
            nrow, nq = _add_row(Y, PK, SB, Q, nrow, nq, j, u)
            Tn, never, br, bz = _jump(Q, nq, Ts, -1, 0)  # all samples must hold too
            if never:
                return 2, np.nan, _mg(Y, Yr, PK, S, Ts), Ts
            if Tn > Ts * (1 + 0.1 * rtol):  # another sampled constraint binds above: refine it
                Ts = Tn
                continue
        hi = Ts * (1 + 0.5 * rtol)
        g = _mg(Y, Yr, PK, S, hi)
        if g[0] >= SAFE:
            return 0, hi, g, Ts
        info = g[3]
        if info[0] < 0 or nrow >= SB.shape[0]:  # no instant to add
            return 1, np.nan, g, Ts
        nrow, nq = _add_row(Y, PK, SB, Q, nrow, nq, int(info[0]), info[2])  # the exact check's worst instant
        Tn, never, br, bz = _jump(Q, nq, Ts, -1, 0)
        if never:
            return 2, np.nan, g, Ts
        if not Tn > Ts * (1 + 0.1 * rtol):  # it adds nothing: converged within round-off
            break
        Ts = Tn
    fl, step = g[0], 5 * rtol
    for _ in range(4):  # a feasible point a little further up, then the closing secant
        hi = Ts * (1 + step)
        g = _mg(Y, Yr, PK, S, hi)
        if g[0] >= SAFE:
            T, b, _ = _secant(Y, Yr, PK, S, Ts, hi, fl, g, rtol)
            return 0, T, b, Ts
        step *= 30.0
    return 1, np.nan, g, Ts  # the samples cannot decide


@_njit(error_model="numpy")
def _work(n, D1, m1):
    """Workspace of one group of n joints: (Y, Yr, k0, k1, PK, S, SB, Q)."""
    return (np.empty((n, D1, m1)), np.empty((n, D1, m1)), np.zeros(n, np.int64), np.zeros(n, np.int64),
            np.empty((n, 8)), np.empty(16 * D1 + 48), np.empty((n * N_FIXED + N_EXTRA, 2)),
            np.empty((N_CON * (n * N_FIXED + N_EXTRA), 10)))


@_njit(error_model="numpy")
def _solve(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, base, span, n_scan, rtol, W, sampled=True):
    """Group p of the batch arrays (S0, S1: (P, n, r); limits and signs (P, n)) in the
    workspace W: (status, T, margin, worst, joint, lower bound, rounds, info); status 1 = use
    numpy. ``rounds = -1`` marks the exchange method's answer: minimal to rtol above ``base``
    (proven, see :func:`_exchange`), so minimal over all T > 0 when the lower bound L is > 0.
    ``info``: the exact margin's instant data at T when the search has it (the exchange
    method's last evaluation), else :data:`NOT_KEPT` (Why: re-evaluating the margin at T for
    it was a fifth of a batched problem)."""
    Y, Yr, k0, k1, PK, S, SB, Q = W
    proven = False
    bad, b0, L = _prep_into(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, Y, Yr, k0, k1, PK)
    if base <= 0:
        base = b0
    if bad:  # a wrong-way start or arrival: infeasible for every T
        return 0, np.nan, -1.0, 4, 0, L, 0, NOT_KEPT
    if not 1e-60 < base < 1e60:  # T^k would under/overflow
        return 1, np.nan, np.nan, 0, 0, L, 0, NOT_KEPT
    if Y.shape[1] == 6 and Y.shape[2] == 3 and sampled:
        st, T, f, Ts = _exchange(Y, Yr, PK, S, SB, Q, base, rtol)
        if st == 0:  # minimal to rtol: T feasible, nothing below Ts feasible
            return 0, T, f[0], f[1], f[2], L, -1, f[3]
        if st == 2:  # some necessary condition fails for every T >= base
            return 0, np.nan, f[0], f[1], f[2], L, 0, NOT_KEPT
        if not Ts < 1e60:
            return 1, np.nan, np.nan, 0, 0, L, 0, NOT_KEPT
        base, proven = Ts, True  # st == 1: the scan below, from the proven lower bound
    T, mg, w, j, it = _search(Y, Yr, PK, S, base, span, n_scan, rtol, proven)
    return 0, T, mg, w, j, L, it, NOT_KEPT


@_njit(error_model="numpy")
def _one(s0, s1, inv, m, sgn, lo, hi, vm, am, jm, base, span, n_scan, rtol, W):
    """One group (s0, s1: (n, r); the rest (n,)) in the workspace W (:func:`_work`):
    (status, T, margin, worst, joint, lower bound, rounds, info); status 1 = use numpy."""
    n, r = s0.shape
    return _solve(s0.reshape((1, n, r)), s1.reshape((1, n, r)), 0, inv, m, sgn.reshape((1, n)),
                  lo.reshape((1, n)), hi.reshape((1, n)), vm.reshape((1, n)), am.reshape((1, n)),
                  jm.reshape((1, n)), base, span, n_scan, rtol, W)


@_njit(error_model="numpy")
def _batch_range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, a, b, T, M, W_, J, L, st):
    """Groups a..b-1 into the output arrays; returns the largest number of rounds."""
    W = _work(S0.shape[1], inv.shape[0], m + 1)  # Why one workspace per range: no per-group allocation
    it = 0
    for p in range(a, b):
        s, T[p], M[p], W_[p], J[p], L[p], i, _ = _solve(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, -1.0, span,
                                                    n_scan, rtol, W)
        st[p] = s
        it = max(it, i)
    return it


@_njit(error_model="numpy")
def _batch(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol):
    """P groups, one after the other (single thread); status 1 marks a numpy fallback.

    Why numpy error semantics everywhere (inf/nan, no ZeroDivisionError): as the numpy batched
    path; Python-style checked division cost ~40 % of a margin evaluation."""
    P = S0.shape[0]
    T, M, L = np.empty(P), np.empty(P), np.empty(P)
    W, J, st = np.zeros(P, np.int64), np.zeros(P, np.int64), np.zeros(P, np.int64)
    it = _batch_range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, 0, P, T, M, W, J, L, st)
    return T, M, W, J, L, st, it


_CHUNK = 64  # groups per parallel task: amortizes the workspace, balances the threads


@_njit(error_model="numpy", parallel=True)
def _batch_par(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol):
    """As :func:`_batch`, chunks of groups spread over numba's threads (``prange``)."""
    P = S0.shape[0]
    T, M, L = np.empty(P), np.empty(P), np.empty(P)
    W, J, st = np.zeros(P, np.int64), np.zeros(P, np.int64), np.zeros(P, np.int64)
    nc = (P + _CHUNK - 1) // _CHUNK
    its = np.zeros(nc, np.int64)
    for c in _nb.prange(nc):
        its[c] = _batch_range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, c * _CHUNK,
                              min(P, (c + 1) * _CHUNK), T, M, W, J, L, st)
    return T, M, W, J, L, st, its.max() if nc else 0


@_njit(error_model="numpy")
def _bisect(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, a, b, left, rtol, W):
    """Feasibility boundaries of group 0 (arrays as :func:`_solve`): each bracket [a[e], b[e]]
    (``left[e]``: a's side is feasible, i.e. margin >= 0) is bisected in place to rtol."""
    Y, Yr, k0, k1, PK, S, SB, Q = W
    _prep_into(S0, S1, 0, inv, m, SGN, LO, HI, VM, AM, JM, Y, Yr, k0, k1, PK)
    for e in range(a.size):
        lo, hi = a[e], b[e]
        for _ in range(200):
            if hi - lo <= rtol * hi:
                break
            c = math.sqrt(lo * hi) if hi > 4 * lo else 0.5 * (lo + hi)
            if (_mg(Y, Yr, PK, S, c)[0] >= 0) == left[e]:
                lo = c
            else:
                hi = c
        a[e], b[e] = lo, hi


def bisect_edges(start, end, lim, sgn, degree, a, b, left, rtol):
    """Compiled bisection of feasibility boundaries of ONE group (used by
    :func:`.window.feasible_window`): ``a, b`` (E,) brackets, ``left`` (E,) bool (feasible at
    a); returns the polished (a, b). Exact margin >= 0 as in the numpy check."""
    m, inv = _inv(degree)
    s0 = _f(start)
    n = s0.shape[0]
    row = lambda x: _f(np.broadcast_to(np.asarray(x, float), (n,)))[None]  # noqa: E731
    a, b = _f(a).copy(), _f(b).copy()
    _bisect(s0[None], _f(end)[None], inv, m, row(sgn), row(lim.lo), row(lim.hi), row(lim.vmax), row(lim.amax),
            row(lim.jmax), a, b, np.asarray(left, np.bool_), float(rtol), _work(n, inv.shape[0], m + 1))
    return a, b


# ----------------------------------------------------------------------- Python entry points
def _f(a):
    return np.ascontiguousarray(a, dtype=np.float64)


_INV: dict = {}
_WORK: dict = {}  # (joints, degree) -> workspace of min_time_one (single-threaded use)


def _inv(degree):
    """(m, normalized inverse) of a degree, cached (Why: ~0.3 us per call otherwise)."""
    r = _INV.get(degree)
    if r is None:
        r = _INV[degree] = (_check_degree(degree), _normalized_inverse(degree))
    return r


def min_time_one(start, end, lim, sgn, degree: int = 5, base: float | None = None,
                 span: float = 1e4, n_scan: int = 64, rtol: float = 1e-13):
    """Compiled :func:`.scalar.min_time_one` (same arguments and result:
    ``(T or nan, margin, worst, joint)``), or ``None`` for degenerate scales, which the caller
    (:func:`.scalar.min_time_one`) hands to the numpy batched path."""
    m, inv = _inv(degree)
    s0 = _f(start)
    key = (s0.shape[0], degree)
    W = _WORK.get(key)
    if W is None:  # Why cached: allocating the workspace was a fifth of a call
        W = _WORK[key] = _work(s0.shape[0], inv.shape[0], m + 1)
    try:
        st, T, mg, w, j, _, _, _ = _one(s0, _f(end), inv, m, _f(sgn),
                                      _f(lim.lo), _f(lim.hi), _f(lim.vmax), _f(lim.amax), _f(lim.jmax),
                                      -1.0 if base is None else float(base), float(span), int(n_scan),
                                      float(rtol), W)
    except (ZeroDivisionError, OverflowError, ValueError):
        st = 1
    return (T, mg, w, j) if st == 0 else None


def min_time_batch(start, end, lim, no_overshoot=True, degree: int = 5, span: float = 1e4,
                   n_scan: int = 64, rtol: float = 1e-13, parallel: bool | None = None):
    """Compiled search of :func:`.search.min_time_batch` (call that: it dispatches here):
    each group searched as :func:`min_time_one`.

    Returns ``(MinTimeBatch, fallback, sgn, limits)``: ``fallback`` indexes the groups with
    degenerate scales, left for the numpy search (their entries are not meaningful), with the
    broadcast ``sgn`` and limit arrays it needs. Otherwise as the numpy search (``iterations`` is the largest number of bracket rounds of
    any group; ``margin`` of a group without a feasible time is the one at the last scanned T,
    an upper bound when it is below :data:`SCAN_STOP`). ``parallel``: spread the groups over
    numba's threads (``numba.set_num_threads`` / ``NUMBA_NUM_THREADS``; default: for 256 groups
    or more when numba has more than one thread). The result does not depend on it. Caveat of
    numba's OpenMP threading layer (measured here): a process that has run a parallel batch
    must not ``fork()`` and go on computing in the child (the child is terminated); start
    worker processes with ``spawn`` (optitraj's own executors do) or pass ``parallel=False``.
    """
    s0, s1 = _f(start), _f(end)
    P, n = s0.shape[:2]
    sgn = np.where(np.broadcast_to(no_overshoot, (P, n)), np.sign(s1[..., 0] - s0[..., 0]), 0.0)
    shp = lambda a: _f(np.broadcast_to(np.asarray(a, float), (P, n)))  # noqa: E731
    lims = [shp(getattr(lim, k)) for k in ("lo", "hi", "vmax", "amax", "jmax")]
    if parallel is None:
        parallel = P >= 4 * _CHUNK and _nb.get_num_threads() > 1
    m, inv = _inv(degree)
    T, M, W, J, L, st, it = (_batch_par if parallel else _batch)(s0, s1, inv, m, _f(sgn), *lims, float(span),
                                                                 int(n_scan), float(rtol))
    return MinTimeBatch(T, np.isfinite(T), W, J, M, int(it), L), np.nonzero(st)[0], sgn, lims
