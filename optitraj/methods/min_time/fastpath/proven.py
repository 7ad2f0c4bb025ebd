"""The compiled search with the data that proves its answer (numba; beyond the paper).

:func:`search_one` and :func:`search_many` run the compiled search of :mod:`.jit` from the
necessary lower bound and return, per synchronized group, the minimum time ``T`` with the
exact root-based margin at ``T`` (the binding constraint, joint and instant) and a flag
``proven``: the exchange method's bound (:func:`.jit._exchange`) shows that nothing below
``T (1 - rtol)`` is feasible AND that bound starts from a strictly positive necessary lower
bound ``L`` (mean-value bounds), so ``T`` is the global minimum over every ``T > 0``.

Why: the exact feasible window (:func:`.window.feasible_window`) was the planners' guard
against a search that steps over a narrow feasible window; it costs ~30 ms per group. Where
the minimum is proven, that guard adds nothing, and a caller that does not need the window
for its own sake (``no_overshoot: false``) can skip it. Where it is not proven (other degrees,
the scan fallback, ``L = 0``, degenerate scales) the caller computes the window as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import jit as _jit
from .jit import _CHUNK, _f, _inv, _mg, _njit, _solve, _work
from .jit_margin import _nb


@dataclass(frozen=True)
class ProvenSearch:
    """Result of :func:`search_many` (arrays of shape (P,)).

    Attributes
    ----------
    T : float array -- minimum time found (NaN: none, or ``status`` 1)
    margin : float array -- exact relative margin at ``T`` (>= :data:`.jit.SAFE` when found)
    worst, joint : int arrays -- binding constraint (index into ``NAMES``) and joint at ``T``
    u : float array -- normalized instant where it binds (NaN when the kernel does not say)
    proven : bool array -- ``T`` is the global minimum (see the module notes)
    status : int array -- 0 computed here, 1 degenerate scales (use the numpy search)
    """

    T: np.ndarray
    margin: np.ndarray
    worst: np.ndarray
    joint: np.ndarray
    u: np.ndarray
    proven: np.ndarray
    status: np.ndarray


@_njit(error_model="numpy")
def _at(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, W, out):
    """Group p into ``out[p]`` = (status, T, margin, worst, joint, u, proven) (floats)."""
    st, T, mg, w, j, L, it, info = _solve(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, -1.0, span,
                                          n_scan, rtol, W)
    u = np.nan
    if st == 0 and T == T:
        if info[0] == -2.0:  # not kept by the search: the workspace still holds this group's
            f = _mg(W[0], W[1], W[4], W[5], T)  # tensors, the margin data at T from them
            mg, w, j, info = f[0], f[1], f[2], f[3]
        if info[0] >= 0:
            u = info[2]
    out[p, 0], out[p, 1], out[p, 2], out[p, 3], out[p, 4], out[p, 5] = st, T, mg, w, j, u
    out[p, 6] = 1.0 if (st == 0 and T == T and it < 0 and L > 0) else 0.0


@_njit(error_model="numpy", inline="always")
def _coeffs_into(S0, S1, p, inv, m, T, C, tk, ti):
    """The polynomial of group p at its time T into ``C[p]`` (n, D+1), ascending powers of the
    local time (as :func:`optitraj.curves.polynomial.normalized_coefficients` / T^k); NaN
    where no time was found. ``tk`` (m+1,), ``ti`` (D+1,): workspace."""
    n, r = S0.shape[1], S0.shape[2]
    D1 = inv.shape[0]
    if not (T > 0 and T < np.inf):
        for j in range(n):
            for i in range(D1):
                C[p, j, i] = np.nan
        return
    # Why the powers of T once per group (same products, same pow, same bits as per entry):
    # the pow per coefficient was a sixth of a batched problem
    f = 1.0
    for k in range(m + 1):
        tk[k] = f
        f *= T
    ti[0] = 1.0
    for i in range(1, D1):  # (T ** 1.0 == T exactly)
        ti[i] = T ** float(i) if i > 1 else T
    if m == 2 and D1 == 6 and r == 3:  # the quintic with full rows: the sums for its sizes
        _sums_into(S0, S1, p, inv, 2, 6, 3, C, tk, ti)
    else:
        _sums_into(S0, S1, p, inv, m, D1, r, C, tk, ti)


@_njit(error_model="numpy", inline="always")
def _sums_into(S0, S1, p, inv, m, D1, r, C, tk, ti):
    """The sums of :func:`_coeffs_into` (sizes as arguments: spelled out for the quintic, numba
    compiles its loops for them; the same operations in the same order, the same bits).
    Why: ~a third of the coefficients' time on 7-joint quintics."""
    for j in range(S0.shape[1]):
        for i in range(D1):
            acc = 0.0
            for k in range(m + 1):
                a0 = S0[p, j, k] if k < r else 0.0
                acc += (a0 * tk[k]) * inv[i, k]
            for k in range(m + 1):
                a1 = S1[p, j, k] if k < r else 0.0
                acc += (a1 * tk[k]) * inv[i, m + 1 + k]
            C[p, j, i] = acc / ti[i]


@_njit(error_model="numpy")
def _range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, a, b, out, C, with_c):
    W = _work(S0.shape[1], inv.shape[0], m + 1)
    tk, ti = np.empty(m + 1), np.empty(inv.shape[0])
    for p in range(a, b):
        _at(S0, S1, p, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, W, out)
        if with_c:
            _coeffs_into(S0, S1, p, inv, m, out[p, 1], C, tk, ti)


@_njit(error_model="numpy", parallel=True)
def _range_par(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, out, C, with_c):
    P = S0.shape[0]
    nc = (P + _CHUNK - 1) // _CHUNK
    for c in _nb.prange(nc):
        _range(S0, S1, inv, m, SGN, LO, HI, VM, AM, JM, span, n_scan, rtol, c * _CHUNK,
               min(P, (c + 1) * _CHUNK), out, C, with_c)


def batch_inputs(start, end, lim, no_overshoot, degree: int, parallel):
    """The compiled batch passes' inputs (:func:`search_many`, :func:`.jit_batch.plan_certify`):
    ``(s0, s1, sgn, [lo, hi, vmax, amax, jmax], m, inv, parallel)`` -- the states as contiguous
    floats, the no-overshoot sign per row (0: none), the limits (P, n), the degree's inverse
    and whether to spread over numba's threads (default: large batches with threads free)."""
    s0, s1 = _f(start), _f(end)
    P, n = s0.shape[:2]
    no = np.broadcast_to(no_overshoot, (P, n))
    sgn = np.where(no, np.sign(s1[..., 0] - s0[..., 0]), 0.0) if no.any() else np.zeros((P, n))
    lims = [_f(np.broadcast_to(np.asarray(getattr(lim, k), float), (P, n)))
            for k in ("lo", "hi", "vmax", "amax", "jmax")]
    m, inv = _inv(degree)
    if parallel is None:
        parallel = P >= 4 * _CHUNK and _nb.get_num_threads() > 1
    return s0, s1, _f(sgn), lims, m, inv, parallel


def search_many(start, end, lim, no_overshoot=True, degree: int = 5, span: float = 1e4,
                n_scan: int = 64, rtol: float = 1e-13, parallel: bool | None = None,
                coefficients: bool = False):
    """Compiled minimum-time search of P groups with the proof data of each answer.

    Parameters
    ----------
    start, end : array, shape (P, n, r)
    lim : JointLimits with arrays broadcastable to (P, n)
    no_overshoot : bool or array (P, n)
    parallel : bool, optional
        Spread chunks of groups over numba's threads (default: 256 groups or more and more
        than one thread); the result does not depend on it. Same ``fork`` caveat as
        :func:`.jit.min_time_batch`.

    coefficients : bool
        Also return each group's polynomial at its time, (P, n, D+1) ascending powers of the
        local time (NaN where none was found), computed in the same compiled pass.

    Returns
    -------
    ProvenSearch, or (ProvenSearch, coefficients) with ``coefficients=True``
    """
    s0, s1, sgn, lims, m, inv, parallel = batch_inputs(start, end, lim, no_overshoot, degree, parallel)
    P, n = s0.shape[:2]
    out = np.empty((P, 7))
    args = (s0, s1, inv, m, sgn, *lims, float(span), int(n_scan), float(rtol))
    C = np.empty((P, n, inv.shape[0]) if coefficients else (0, 0, 0))
    if parallel:
        _range_par(*args, out, C, bool(coefficients))
    else:
        _range(*args, 0, P, out, C, bool(coefficients))
    return (_result(out), C) if coefficients else _result(out)


def _result(out: np.ndarray) -> ProvenSearch:
    return ProvenSearch(out[:, 1].copy(), out[:, 2].copy(), out[:, 3].astype(int),
                        out[:, 4].astype(int), out[:, 5].copy(), out[:, 6] > 0,
                        out[:, 0].astype(int))


_OUT1 = np.empty((1, 7))


def search_one(start, end, lim, sgn, degree: int = 5, span: float = 1e4, n_scan: int = 64,
               rtol: float = 1e-13) -> tuple[float, float, int, int, float, bool] | None:
    """:func:`search_many` for ONE group, lean: ``start, end`` (n, r), ``lim`` arrays (n,),
    ``sgn`` (n,) (``sign(D)`` where no overshoot is required, else 0).

    Returns ``(T, margin, worst, joint, u, proven)``, or None for degenerate scales (the
    caller then uses the numpy search) and where numba is not available.
    """
    if not _jit.AVAILABLE:
        return None
    m, inv = _inv(degree)
    s0 = _f(start)
    n, r = s0.shape
    W = _jit._WORK.get((n, degree))
    if W is None:
        W = _jit._WORK[(n, degree)] = _work(n, inv.shape[0], m + 1)
    row = lambda a: _f(a).reshape(1, n)  # noqa: E731
    _at(s0.reshape(1, n, r), _f(end).reshape(1, n, r), 0, inv, m, row(sgn), row(lim.lo), row(lim.hi),
        row(lim.vmax), row(lim.amax), row(lim.jmax), float(span), int(n_scan), float(rtol), W, _OUT1)
    o = _OUT1[0]
    if o[0] != 0:
        return None
    return float(o[1]), float(o[2]), int(o[3]), int(o[4]), float(o[5]), bool(o[6] > 0)
