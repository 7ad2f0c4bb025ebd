"""The batch of ``ot.solve_arrays`` in one compiled pass: search, coefficients, certificate.

Per problem (one synchronized group), in one loop: the exchange search of :mod:`.jit` from
the necessary lower bound, the polynomial at the time found (:func:`.proven._coeffs_into`)
and the exact certificate of :mod:`optitraj.certify_kernel` (:func:`_certify_one`: the
extrema of position..jerk from the roots of the next derivative, the ratios to the limits,
the boundary states), written straight into the arrays of the result.

Two ways to accept the time (``fused``):

- ``fused=False`` (independent): as :func:`.proven.search_many`: the search accepts
  ``T = Ts (1 + rtol / 2)`` on its own exact margin (:func:`.jit_quintic._margin5`, closed-form
  roots), then the certificate checks the polynomial at T from its coefficients.
- ``fused=True`` (default of ``solve_arrays``): the search's one exact evaluation IS the
  certificate: the exchange method stops where it would evaluate its margin
  (``_exchange(defer=True)``), the certificate runs at that time, and its exact extrema give
  the margin (:func:`_cert_margin`, the same acceptance threshold :data:`.jit.SAFE`). Where it
  passes, T is minimal as before (nothing below the proven bound Ts is feasible, T is exactly
  feasible); where it does not (the samples missed the peak), the exchange goes on from
  that evaluation exactly as with ``fused=False`` (:func:`.jit._exchange_loop`, ``resume``)
  and the certificate runs again at its answer. Why: the margin at T was ~1 us of a ~5 us
  problem and the certificate computes the same extrema anyway. Two kinds of rows take the
  independent route: those that require no overshoot (the certificate has no overshoot
  margin), and those whose binding sampled constraint is a jerk one (its cubic root is
  taken 1e-13 low, so the first exact check fails by design and the certificate there would
  be wasted).

Where every joint starts and ends at rest, the minimum has a closed form
(:func:`_rest_to_rest`) and the exchange is skipped: the certificate checks the closed-form
time exactly as it checks the exchange's (the exchange runs where it does not pass).

The certificate's results do not depend on the route (it reads only the coefficients, the
limits and the boundary states); the time is the same (bit for bit wherever both exact
checks agree at the first evaluation, which is where the certificate's margin passes by more
than round-off; in any case both are within rtol above the same proven bound).
"""

from __future__ import annotations

import numpy as np

from ....certify_kernel import _certify_one
from ....certify_kernel import _work as _cert_work
from .jit import _CHUNK, SAFE, _exchange, _exchange_loop, _njit, _solve, _work
from .jit_margin import _nb
from .proven import _coeffs_into, batch_inputs


@_njit(error_model="numpy", inline="always")
def _cert_margin(ext, ratios, LO, HI, p, n):
    """The exact margin of problem p from the certificate's extrema (``ext[:, :, 0]``) and
    ratios: min over joints of ``1 - peak / limit`` (rates) and of the position margin as
    :func:`.jit_quintic._margin5` (distance to the range over its span)."""
    mg = np.inf
    for j in range(n):
        for m in range(1, 4):
            r = ratios[m, p, j]
            if r == r:  # (NaN: no such limit)
                mg = min(mg, 1.0 - r)
        lo, hi = LO[p, j], HI[p, j]
        if np.isfinite(lo) or np.isfinite(hi):
            span = hi - lo if np.isfinite(hi - lo) else 1.0
            if np.isfinite(lo):
                mg = min(mg, (ext[0, 0, 0, j] - lo) / span)
            if np.isfinite(hi):
                mg = min(mg, (hi - ext[2, 0, 0, j]) / span)
    return mg if mg == mg else -np.inf


@_njit(error_model="numpy", inline="always")
def _nan_row(p, C, T, ratios, peaks, worst, cond, ok):
    T[p], worst[p], cond[p], ok[p] = np.nan, np.nan, np.nan, False
    for j in range(C.shape[1]):
        for i in range(C.shape[2]):
            C[p, j, i] = np.nan
        for m in range(4):
            ratios[m, p, j], peaks[m, p, j] = np.nan, np.nan


@_njit(error_model="numpy", inline="always")
def _prep_plain(S0, S1, p, inv, m, D1, r, LO, HI, VM, AM, JM, Y, PK):
    """:func:`.jit_margin._prep_into` for a problem without overshoot constraints: the same
    state tensor ``Y`` and packed data ``PK`` (end multiplicities 0: only the overshoot margin
    reads them, and the reverse tensor ``Yr`` is not built), and the lower bound L. Why: the
    reverse tensor was about half of the preparation. The sizes (``m``, ``D1 = inv.shape[0]``,
    ``r = S0.shape[2]``) are arguments so that a caller spelling them out gets loops compiled
    for them (the same operations, the same bits)."""
    n = S0.shape[1]
    L = 0.0
    for j in range(n):
        for i in range(D1):
            for k in range(m + 1):
                a0 = S0[p, j, k] if k < r else 0.0
                a1 = S1[p, j, k] if k < r else 0.0
                Y[j, i, k] = inv[i, k] * a0 + inv[i, m + 1 + k] * a1
        PK[j, 0], PK[j, 1], PK[j, 2], PK[j, 3] = 0.0, 0.0, LO[p, j], HI[p, j]
        PK[j, 4], PK[j, 5], PK[j, 6], PK[j, 7] = VM[p, j], AM[p, j], JM[p, j], 0.0
        x0, x1, x2 = S0[p, j, 0], (S0[p, j, 1] if r > 1 else 0.0), (S0[p, j, 2] if r > 2 else 0.0)
        y0, y1, y2 = S1[p, j, 0], (S1[p, j, 1] if r > 1 else 0.0), (S1[p, j, 2] if r > 2 else 0.0)
        b1, b2, b3 = abs(y0 - x0) / VM[p, j], abs(y1 - x1) / AM[p, j], abs(y2 - x2) / JM[p, j]
        lb = 0.0 if (b1 != b1 or b2 != b2 or b3 != b3) else max(b1, b2, b3)
        L = max(L, lb)
    return L


@_njit(error_model="numpy", inline="always")
def _rest_to_rest(S0, S1, p, VM, AM, JM):
    """The minimum time of problem p when every joint starts and ends at rest (else -1): the
    rest-to-rest quintic ``x0 + d s(t / T)`` has peaks ``15/8 |d| / T`` (velocity),
    ``10/sqrt(3) |d| / T^2`` (acceleration), ``60 |d| / T^3`` (jerk), each falling with T, so a
    joint is feasible exactly for T at or above the largest of its three times (limits moved
    inward by :data:`.jit.SAFE`, as the sampled constraints), the group above the largest
    over its joints. Position limits are not read: the motion is monotone, its extremes are
    its ends (the certificate checks them)."""
    n, r = S0.shape[1], S0.shape[2]
    T = 0.0
    for j in range(n):
        for k in range(1, r):
            if S0[p, j, k] != 0.0 or S1[p, j, k] != 0.0:
                return -1.0
        d = abs(S1[p, j, 0] - S0[p, j, 0])
        if d == 0.0:
            continue
        tv = 1.875 * d / (VM[p, j] * (1 - SAFE))  # (an absent limit: inf, its time 0)
        ta = np.sqrt(5.773502691896258 * d / (AM[p, j] * (1 - SAFE)))
        tj = np.cbrt(60.0 * d / (JM[p, j] * (1 - SAFE)))
        T = max(T, tv, ta, tj)
    return T if T > 0 else -1.0


@_njit(error_model="numpy", inline="always")
def _plain(SGN, p, n):
    """No joint of problem p requires no overshoot."""
    for j in range(n):
        if SGN[p, j] != 0:
            return False
    return True


@_njit(error_model="numpy")
def _cert_at(S0, S1, p, inv, m, Tp, LO, HI, VM, AM, JM, C, T, tk, ti, d, roots, nroot, brk, cu, res, dc,
             ext, ratios, peaks, worst, cond, ok):
    """Row p at its time Tp: the coefficients, the certificate, and the exact margin from the
    certificate's extrema (:func:`_cert_margin`). Why one function called from every route
    and not inlined into each: the certificate is compiled once instead of four times, and
    the loop of :func:`_range` got smaller (with the calls: 5.13 -> 4.41 us per bench problem
    together with the quintic certificate of :mod:`optitraj.certify_kernel`, one process)."""
    T[p] = Tp
    _coeffs_into(S0, S1, p, inv, m, Tp, C, tk, ti)
    _certify_one(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, 0,
                 ratios, peaks, worst, cond, ok)
    return _cert_margin(ext, ratios, LO, HI, p, S0.shape[1])


@_njit(error_model="numpy")
def _range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, fused, a, b,
           C, T, ratios, peaks, worst, cond, ok, good):
    """Problems a..b-1 into the outputs; ``good[p]``: the minimum is proven (else the row is
    NaN, left for the one-by-one path)."""
    n = S0.shape[1]
    W = _work(n, inv.shape[0], m + 1)  # Why one workspace per range: no per-problem allocation
    Y, Yr, k0, k1, PK, S, SB, Q = W
    d, roots, nroot, brk, cu, res, dc = _cert_work(inv.shape[0])
    tk, ti = np.empty(m + 1), np.empty(inv.shape[0])
    ext = np.empty((4, 4, 1, n))
    quintic = inv.shape[0] == 6 and m == 2
    full_rows = quintic and S0.shape[2] == 3
    for p in range(a, b):
        good[p] = False
        if fused and quintic and _plain(SGN, p, n):
            Tr = _rest_to_rest(S0, S1, p, VM, AM, JM)
            if Tr > 0 and Tr < 1e60:  # (closed form: no search; the certificate checks it)
                if _cert_at(S0, S1, p, inv, m, Tr * (1 + 0.5 * rtol), LO, HI, VM, AM, JM, C, T, tk, ti, d,
                            roots, nroot, brk, cu, res, dc, ext, ratios, peaks, worst, cond, ok) >= SAFE:
                    good[p] = True
                    continue
            if full_rows:  # (the sizes spelled out: ~a third of the preparation's time)
                L = _prep_plain(S0, S1, p, inv, 2, 6, 3, LO, HI, VM, AM, JM, Y, PK)
            else:
                L = _prep_plain(S0, S1, p, inv, m, inv.shape[0], S0.shape[2], LO, HI, VM, AM, JM, Y, PK)
            if L > 0 and 1e-60 < L < 1e60:  # (the scan base is L when L > 0)
                st, Tp, f, Ts, state = _exchange(Y, Yr, PK, S, SB, Q, L, rtol, True)
                it, nrow, nq, zb = state
                if st == 3 and zb < 7:  # (jerk binds: see the module notes)
                    if _cert_at(S0, S1, p, inv, m, Tp, LO, HI, VM, AM, JM, C, T, tk, ti, d, roots, nroot,
                                brk, cu, res, dc, ext, ratios, peaks, worst, cond, ok) >= SAFE:
                        good[p] = True
                        continue
                if st == 3:  # on from the deferred evaluation, as the independent search
                    st, Tp, f, Ts, _ = _exchange_loop(Y, Yr, PK, S, SB, Q, rtol, Ts, -1, 0, nrow, nq, it,
                                                      True, False)
                # (as _solve: only the exchange's own answers are proven; status 1 hands over
                # to the scan, whose answer is not)
                if st == 0 and f[0] >= SAFE:
                    _cert_at(S0, S1, p, inv, m, Tp, LO, HI, VM, AM, JM, C, T, tk, ti, d, roots, nroot, brk,
                             cu, res, dc, ext, ratios, peaks, worst, cond, ok)
                    good[p] = True
                else:
                    _nan_row(p, C, T, ratios, peaks, worst, cond, ok)
                continue
        # independent: the search's own exact margin, as proven.search_many
        st, Tp, mg, _, _, L, it, _ = _solve(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, -1.0, span,
                                            n_scan, rtol, W)
        if st == 0 and Tp == Tp and it < 0 and L > 0 and mg >= SAFE:
            _cert_at(S0, S1, p, inv, m, Tp, LO, HI, VM, AM, JM, C, T, tk, ti, d, roots, nroot, brk, cu, res,
                     dc, ext, ratios, peaks, worst, cond, ok)
            good[p] = True
        else:
            _nan_row(p, C, T, ratios, peaks, worst, cond, ok)


@_njit(error_model="numpy", parallel=True)
def _range_par(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, fused,
               C, T, ratios, peaks, worst, cond, ok, good):
    P = S0.shape[0]
    nc = (P + _CHUNK - 1) // _CHUNK
    for c in _nb.prange(nc):
        _range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, fused, c * _CHUNK,
               min(P, (c + 1) * _CHUNK), C, T, ratios, peaks, worst, cond, ok, good)


def solve_certify_many(start, end, lim, no_overshoot, degree: int = 5, parallel: bool | None = None,
                       fused: bool = True, span: float = 1e4, n_scan: int = 64, rtol: float = 1e-13) -> dict:
    """Search and certify P groups in one compiled pass (module notes).

    Parameters
    ----------
    start, end : arrays (P, n, r); lim : JointLimits broadcastable to (P, n);
    no_overshoot : bool array (P, n) (or broadcastable)
    parallel : bool, optional
        Spread chunks of problems over numba's threads (default: 256 problems or more and more
        than one thread); the result does not depend on it.
    fused : bool
        The certificate is the search's exact check (default), or the search checks its time
        with its own exact margin first (``False``).

    Returns
    -------
    dict: ``good`` (P,) bool (the minimum is proven; the other rows are NaN), ``T`` (P,),
    ``coeffs`` (P, n, D+1), and the certificate's ``ratios``, ``peaks`` (4, P, n),
    ``worst_ratio``, ``condition_error``, ``certified`` (P,) as
    :func:`optitraj.many.certify_arrays`.
    """
    s0, s1, sgn, lims, m, inv, parallel = batch_inputs(start, end, lim, no_overshoot, degree, parallel)
    P, n = s0.shape[:2]
    out = {"T": np.empty(P), "coeffs": np.empty((P, n, inv.shape[0])), "ratios": np.empty((4, P, n)),
           "peaks": np.empty((4, P, n)), "worst_ratio": np.empty(P), "condition_error": np.empty(P),
           "certified": np.zeros(P, np.bool_), "good": np.zeros(P, np.bool_)}
    if P:
        args = (s0, s1, inv, m, sgn, *lims, float(span), int(n_scan), float(rtol), bool(fused))
        outs = (out["coeffs"], out["T"], out["ratios"], out["peaks"], out["worst_ratio"],
                out["condition_error"], out["certified"], out["good"])
        if parallel:
            _range_par(*args, *outs)
        else:
            _range(*args, 0, P, *outs)
    return out
