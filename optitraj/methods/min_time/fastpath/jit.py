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
- **any odd degree**: the search of :mod:`.scalar`, compiled (:mod:`.jit_scan`: geometric
  scan from the necessary lower bound, narrow-window golden search, safeguarded secant /
  exact-slope Newton with a closing probe pair).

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
from .jit_margin import _nb, _njit, _prep_into
from .jit_quintic import _mg
from .jit_sampled import N_CON, N_EXTRA, N_FIXED, SAFE, _add_row, _fixed_rows, _jump, _peak_bound
from .jit_scan import _search, _secant
from .poly import MinTimeBatch

AVAILABLE = _nb is not None and os.environ.get("OPTITRAJ_NO_JIT", "") in ("", "0")
# SAFE (.jit_sampled), as .scalar.SAFE: every returned T must also pass the batched exact check
NOT_KEPT = (-2.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # _solve's info when the search did not keep it


# ----------------------------------------------------------------------- the search
@_njit(error_model="numpy")
def _exchange(Y, Yr, PK, S, SB, Q, base, rtol, defer=False):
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

    Returns (status, T, (margin, worst, joint, info) at T, Ts, state): status 0 = solved,
    2 = proven infeasible above base, 1 = undecided (no instant to add, or round-off); the
    scan then takes over from Ts. ``defer``: stop at the first exact evaluation instead, with
    status 3, T the time it would check (``Ts (1 + rtol / 2)``; the margin data empty) and
    ``state`` = (round, rows, constraints, z of the binding sampled constraint), for a caller
    that checks that time exactly itself (:mod:`.jit_batch`); :func:`_exchange_loop` with
    ``resume`` goes on from there exactly as without ``defer``.
    """
    nrow, nq = _fixed_rows(Y, PK, SB, Q)
    Ts, never, br, bz = _jump(Q, nq, base, -1, 0)
    if never:
        return 2, np.nan, _mg(Y, Yr, PK, S, Ts), Ts, (0, nrow, nq, bz)
    return _exchange_loop(Y, Yr, PK, S, SB, Q, rtol, Ts, br, bz, nrow, nq, 0, False, defer)


@_njit(error_model="numpy")
def _exchange_loop(Y, Yr, PK, S, SB, Q, rtol, Ts, br, bz, nrow, nq, it0, resume, defer):
    """The rounds of :func:`_exchange` from round ``it0`` (``resume``: straight to that
    round's exact evaluation at ``Ts (1 + rtol / 2)``, as after a deferred return)."""
    g = (np.nan, 0, 0, (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    for it in range(it0, 12):
        if not resume:
            zb = bz
            if br >= 0 and nrow < SB.shape[0]:
                j = int(SB[br, 0])
                # Why stop at steps of 1e-8: convergence is quadratic, the next would be ~1e-16
                Tn, u, never = _peak_bound(Y, PK, j, SB[br, 1], bz, Ts, 1e-8)
                if never:
                    return 2, np.nan, _mg(Y, Yr, PK, S, Ts), Ts, (it, nrow, nq, zb)
                Ts = max(Ts, Tn)
                nrow, nq = _add_row(Y, PK, SB, Q, nrow, nq, j, u)
                Tn, never, br, bz = _jump(Q, nq, Ts, -1, 0)  # all samples must hold too
                if never:
                    return 2, np.nan, _mg(Y, Yr, PK, S, Ts), Ts, (it, nrow, nq, zb)
                if Tn > Ts * (1 + 0.1 * rtol):  # another sampled constraint binds above: refine it
                    Ts = Tn
                    continue
            if defer:
                return 3, Ts * (1 + 0.5 * rtol), g, Ts, (it, nrow, nq, zb)
        resume = False
        hi = Ts * (1 + 0.5 * rtol)
        g = _mg(Y, Yr, PK, S, hi)
        if g[0] >= SAFE:
            return 0, hi, g, Ts, (it, nrow, nq, bz)
        info = g[3]
        if info[0] < 0 or nrow >= SB.shape[0]:  # no instant to add
            return 1, np.nan, g, Ts, (it, nrow, nq, bz)
        nrow, nq = _add_row(Y, PK, SB, Q, nrow, nq, int(info[0]), info[2])  # the exact check's worst instant
        Tn, never, br, bz = _jump(Q, nq, Ts, -1, 0)
        if never:
            return 2, np.nan, g, Ts, (it, nrow, nq, bz)
        if not Tn > Ts * (1 + 0.1 * rtol):  # it adds nothing: converged within round-off
            break
        Ts = Tn
    fl, step = g[0], 5 * rtol
    for _ in range(4):  # a feasible point a little further up, then the closing secant
        hi = Ts * (1 + step)
        g = _mg(Y, Yr, PK, S, hi)
        if g[0] >= SAFE:
            T, b, _ = _secant(Y, Yr, PK, S, Ts, hi, fl, g, rtol)
            return 0, T, b, Ts, (12, nrow, nq, bz)
        step *= 30.0
    return 1, np.nan, g, Ts, (12, nrow, nq, bz)  # the samples cannot decide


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
        st, T, f, Ts, _ = _exchange(Y, Yr, PK, S, SB, Q, base, rtol)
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
    an upper bound when it is below :data:`.jit_scan.SCAN_STOP`). ``parallel``: spread the groups over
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
