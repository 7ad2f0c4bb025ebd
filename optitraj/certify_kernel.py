"""The exact certificate of many one-piece motions in one compiled pass (``optitraj.many``).

For P problems of n joints, each a single polynomial piece on ``[0, T_p]`` (ascending powers
of the local time), :func:`certify_single_pieces` computes what
:func:`optitraj.many.certify_arrays` computes with numpy, per (problem, joint) in one loop:
the exact extrema of position..jerk (the certificate's own cascade,
:func:`optitraj.extrema_kernel._one`, on the piece normalized to ``u in [0, 1]`` exactly as
:func:`optitraj.extrema_kernel.piece_extrema` normalizes it), the peak/limit ratios, the
boundary-state errors at ``t = 0`` and ``t = T`` and the verdict.

Why a kernel of its own: in numpy the ratios, the Horner evaluations of the boundary states
and the temporaries of every step cost as much per problem as the extrema themselves
(~1 us of a ~3.5 us certificate); fused they cost ~0.1 us. The numpy implementation stays as
the reference (used without numba, and compared in ``tests/test_solve_many.py``).
:func:`_certify_one` (one problem) is also the certificate of the one-pass search of
``ot.solve_arrays`` (:mod:`optitraj.methods.min_time.fastpath.jit_batch`).
"""

from __future__ import annotations

import numpy as np

from .extrema_kernel import (
    COMPILED,
    _nb,
    _njit,
    _njit_inline,
    _njit_parallel,
    _one,
    _prange,
    writable,
)

RTOL = ATOL = 1e-9  # as optitraj.verify.verify: limit tolerance, condition tolerance
CHUNK = 64  # problems per parallel task (each task has its own workspace)

# The same cascade, inlined into the quintic's certificate (:func:`_certify6`) with K = 6
# spelled out: numba compiles every loop of it for those sizes (the same operations in the
# same order, so the same bits). Not cached on its own (only its callers are).
_one6 = _nb.njit(error_model="numpy", nogil=True, inline="always")(_one.py_func) if COMPILED else _one


@_njit
def _work(K):
    """Workspace of the certificate of polynomials with K coefficients:
    (d, roots, nroot, brk, cu, res, dc)."""
    return (np.zeros((K, K)), np.zeros((K + 1, K + 1)), np.zeros(K + 1, np.int64), np.zeros(K + 2),
            np.zeros(K), np.zeros((4, 4, 1)), np.zeros(K))


@_njit_inline
def _certify_one(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
                 ratios, peaks, worst, cond, ok):
    """Problem ``p``: extrema into ``ext[:, :, pe]`` ((4, 4, *, n) = (vmin, tmin, vmax, tmax)
    per order), ratios and peaks (4, P, n), worst ratio, boundary error and verdict (P,) at
    ``p``; ``d .. dc`` the workspace of :func:`_work`. Quintics (K = 6) go to
    :func:`_certify6`, other degrees to :func:`_certify_any`. Why two compiled functions and
    only this dispatch inlined: the body is compiled once each instead of once per caller
    (the one-pass batch of ``solve_arrays`` has four), for ~0.05 us per call."""
    if C.shape[2] == 6:
        _certify6(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
                  ratios, peaks, worst, cond, ok)
    else:
        _certify_any(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
                     ratios, peaks, worst, cond, ok)


@_njit
def _certify_any(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
                 ratios, peaks, worst, cond, ok):
    """The certificate's body for any K (the generic cascade)."""
    _body_any(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
              ratios, peaks, worst, cond, ok, C.shape[2])


@_njit
def _certify6(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
              ratios, peaks, worst, cond, ok):
    """The certificate's body compiled for K = 6 (a quintic: every loop for its sizes, the
    cascade inlined). Why: the same operations in the same order as the generic code (the
    same bits), 10-15 % less time (1.76-1.78 -> 1.51-1.61 us per 7-joint problem, one
    process)."""
    _body6(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
           ratios, peaks, worst, cond, ok, 6)


def _body(cascade):
    """The body of :func:`_certify_one` for polynomials of K coefficients, the extrema from
    ``cascade`` (:func:`optitraj.extrema_kernel._one` or its inlined :data:`_one6`). Why a
    factory: each body names only its own cascade (a flag choosing between the two inlined
    the quintic's cascade into the generic body too, ~6 s more of cold compile)."""

    def body(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, pe,
             ratios, peaks, worst, cond, ok, K):
        n = C.shape[1]
        m1 = S0.shape[2]
        h = T[p]
        w = -np.inf
        err = 0.0
        for j in range(n):
            f = 1.0
            for k in range(K):
                cu[k] = C[p, j, k] * f
                f *= h
            for m in range(4):  # (orders above the degree: zeros, as piece_extrema)
                for q in range(4):
                    res[m, q, 0] = 0.0
            cascade(cu, K, 3, d, roots, nroot, brk, res, 0)
            f = 1.0
            for m in range(4):
                ext[0, m, pe, j] = res[m, 0, 0] / f
                ext[1, m, pe, j] = res[m, 1, 0] * h
                ext[2, m, pe, j] = res[m, 2, 0] / f
                ext[3, m, pe, j] = res[m, 3, 0] * h
                peaks[m, p, j] = max(abs(ext[0, m, pe, j]), abs(ext[2, m, pe, j]))
                f *= h
            c, half = 0.5 * (LO[p, j] + HI[p, j]), 0.5 * (HI[p, j] - LO[p, j])
            r0 = (ext[2, 0, pe, j] - c) / half
            r1 = (c - ext[0, 0, pe, j]) / half
            ratios[0, p, j] = r1 if r1 > r0 else r0  # (NaN without a position range)
            for m, L in ((1, VM[p, j]), (2, AM[p, j]), (3, JM[p, j])):
                ratios[m, p, j] = peaks[m, p, j] / L if abs(L) < np.inf else np.nan
            for m in range(4):
                if ratios[m, p, j] == ratios[m, p, j]:  # (NaN: no such limit)
                    w = max(w, ratios[m, p, j])
            # boundary states: derivative k at 0 and at h (Horner), relative to max(1, |want|)
            for k in range(K):
                dc[k] = C[p, j, k]
            for k in range(m1):
                nk = K - k
                if k:
                    for i in range(nk):
                        dc[i] = dc[i + 1] * (i + 1)
                at1 = 0.0
                for i in range(nk - 1, -1, -1):
                    at1 = at1 * h + dc[i]
                want0, want1 = S0[p, j, k], S1[p, j, k]
                err = max(err, abs(dc[0] - want0) / max(1.0, abs(want0)),
                          abs(at1 - want1) / max(1.0, abs(want1)))
        worst[p] = w if abs(w) < np.inf else 0.0  # (no limit at all: 0, as verify)
        cond[p] = err
        good = err <= ATOL
        for m in range(4):
            for j in range(n):
                if ratios[m, p, j] > 1.0 + RTOL:
                    good = False
        ok[p] = good

    return _njit_inline(body)


_body6, _body_any = _body(_one6), _body(_one)


@_njit
def _certify_range(C, T, S0, S1, LO, HI, VM, AM, JM, a, b, ext, ratios, peaks, worst, cond, ok):
    """Problems ``a..b-1`` (:func:`_certify_one`, ``ext`` (4, 4, P, n))."""
    d, roots, nroot, brk, cu, res, dc = _work(C.shape[2])
    for p in range(a, b):
        _certify_one(C, T, S0, S1, LO, HI, VM, AM, JM, p, d, roots, nroot, brk, cu, res, dc, ext, p,
                     ratios, peaks, worst, cond, ok)


@_njit_parallel
def _certify_parallel(C, T, S0, S1, LO, HI, VM, AM, JM, ext, ratios, peaks, worst, cond, ok):
    P = C.shape[0]
    nc = (P + CHUNK - 1) // CHUNK
    for c in _prange(nc):
        _certify_range(C, T, S0, S1, LO, HI, VM, AM, JM, c * CHUNK, min(P, (c + 1) * CHUNK),
                       ext, ratios, peaks, worst, cond, ok)


def certify_single_pieces(coeffs, T, s0, s1, jl, parallel: bool | None = None) -> dict | None:
    """The compiled twin of :func:`optitraj.many.certify_arrays` (same arguments, same dict),
    or None without numba (the caller then uses the numpy implementation).

    ``parallel``: spread chunks of problems over numba's threads (default: 512 problems or
    more); the result does not depend on it.
    """
    if not COMPILED:
        return None
    C, Tv = writable(coeffs), writable(T)
    S0, S1 = writable(s0), writable(s1)
    P, n, _ = C.shape
    lim = [writable(np.broadcast_to(np.asarray(getattr(jl, k), float), (P, n)))
           for k in ("lo", "hi", "vmax", "amax", "jmax")]
    ext = np.zeros((4, 4, P, n))
    ratios, peaks = np.empty((4, P, n)), np.empty((4, P, n))
    worst, cond, ok = np.empty(P), np.empty(P), np.zeros(P, np.bool_)
    if P:
        if parallel is None:
            parallel = P >= 512
        if parallel:
            _certify_parallel(C, Tv, S0, S1, *lim, ext, ratios, peaks, worst, cond, ok)
        else:
            _certify_range(C, Tv, S0, S1, *lim, 0, P, ext, ratios, peaks, worst, cond, ok)
    return {"ratios": ratios, "peaks": peaks, "worst_ratio": worst, "condition_error": cond,
            "certified": ok, "extrema": (ext[0], ext[1], ext[2], ext[3])}
