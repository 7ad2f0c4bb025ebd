"""The exact feasible window in T: candidates from boundary roots and resultants, classified exactly."""

from __future__ import annotations

import math

import numpy as np

from . import jit, jit_window
from .margins import group_margin
from .poly import JointLimits, _pad, _rep, char_scales, reverse_tensor, state_tensor


# ------------------------------------------------------------------------- exact window
def constraint_polys(Y: np.ndarray, lim_j: dict, s: float) -> list[np.ndarray]:
    """Bivariate constraint polynomials ``g[i, k]`` (u^i T^k), each required ``>= 0`` on [0, 1].

    Parameters
    ----------
    Y : array, shape (D+1, m+1) of one joint
    lim_j : dict with scalar ``lo, hi, vmax, amax, jmax`` (NaN / inf = none)
    s : float, ``sign(xf - x0)`` when no overshoot is required, else 0
    """
    Kt = max(Y.shape[1], 4)
    y = np.zeros((Y.shape[0], Kt))
    y[:, : Y.shape[1]] = Y
    du = lambda c: c[1:] * np.arange(1, c.shape[0])[:, None]  # noqa: E731
    out = []
    if np.isfinite(lim_j["lo"]):
        g = y.copy()
        g[0, 0] -= lim_j["lo"]
        out.append(g)
    if np.isfinite(lim_j["hi"]):
        g = -y
        g[0, 0] += lim_j["hi"]
        out.append(g)
    c = y
    for r, key in ((1, "vmax"), (2, "amax"), (3, "jmax")):
        c = du(c)
        if not np.isfinite(lim_j[key]) or c.shape[0] == 0:
            continue
        for sign in (1.0, -1.0):
            g = sign * c
            g[0, r] += lim_j[key]
            out.append(g)
    if s != 0:
        out.append(s * du(y))
    return out


def _trim(C: np.ndarray) -> np.ndarray:
    tol = 1e-13 * max(np.max(np.abs(C)), 1e-300)
    C = np.where(np.abs(C) > tol, C, 0.0)
    while C.shape[0] > 1 and not C[-1].any():
        C = C[:-1]
    while C.shape[0] > 1 and not C[0].any():  # factor u out: same sign on (0, 1]
        C = C[1:]
    while C.shape[0] > 1 and np.all(np.abs(C.sum(axis=0)) <= tol * C.shape[0]):
        # factor (1 - u) out: synthetic division, column by column
        d = C.shape[0] - 1
        Q = np.zeros((d, C.shape[1]))
        Q[d - 1] = -C[d]
        for i in range(d - 1, 0, -1):
            Q[i - 1] = Q[i] - C[i]
        C = Q
    return C


def _troots(p: np.ndarray) -> np.ndarray:
    """Positive real-ish roots of an ascending polynomial in T (liberal: extra ones are harmless)."""
    p = np.trim_zeros(np.asarray(p, float), "b")
    if p.size < 2 or not np.all(np.isfinite(p)):
        return np.empty(0)
    r = np.roots(p[::-1])
    keep = (np.abs(r.imag) <= 1e-3 * np.abs(r) + 1e-300) & (r.real > 0)
    return r.real[keep]


def _resultant_roots(C: np.ndarray, rho: float) -> np.ndarray:
    """Candidate T where g(., T) has a double root: roots of Res_u(g, g_u)(T).

    Evaluated at N points on the circle |T| = rho (Sylvester determinants) and interpolated by
    FFT, in the scaled variable T/rho for balanced coefficients.
    """
    du_, dT = C.shape[0] - 1, C.shape[1] - 1
    if du_ < 2:
        return np.empty(0)
    Cs = C * rho ** np.arange(dT + 1)[None, :]
    Cs = Cs / np.max(np.abs(Cs))
    N = 1 << int(np.ceil(np.log2((2 * du_ - 1) * dT + 2)))
    tau = np.exp(2j * np.pi * np.arange(N) / N)
    g = Cs @ (tau[None, :] ** np.arange(dT + 1)[:, None])  # (du+1, N) ascending in u
    gu = g[1:] * np.arange(1, du_ + 1)[:, None]
    n1, n2 = du_, du_ - 1  # degrees of g, g_u
    S = np.zeros((N, n1 + n2, n1 + n2), complex)
    for i in range(n2):
        S[:, i, i: i + n1 + 1] = g[::-1].T
    for i in range(n1):
        S[:, n2 + i, i: i + n2 + 1] = gu[::-1].T
    R = np.linalg.det(S)
    a = np.fft.fft(R) / N
    a = np.where(np.abs(a) > 1e-11 * np.max(np.abs(a)), a.real, 0.0)
    return rho * _troots(a)


def window_candidates(start, end, lim: JointLimits, sgn, degree: int = 5) -> np.ndarray:
    """Every T at which feasibility can change (see the module notes), sorted, shape (M,).

    Why several radii: the resultant's coefficients in T are interpolated on a circle
    ``|T| = rho``; a root many decades below ``rho`` drowns in the round-off of the larger
    terms (seen: v/a = 1e4 s with a window near 0.5 s, whose ends were lost). The circles
    step by one decade over every characteristic scale of the group (:func:`char_scales`),
    so each root is within about a decade of some circle.
    """
    s0, s1 = np.asarray(start, float), np.asarray(end, float)
    Y = state_tensor(s0, s1, degree)
    radii = scale_radii(s0, s1, lim)
    cands = [np.geomspace(radii[0] * 1e-3, radii[-1] * 1e3, 30 * (int(np.log10(radii[-1] / radii[0])) + 6) + 1)]
    for j in range(Y.shape[0]):
        lj = {k: float(getattr(lim, k)[j]) for k in ("lo", "hi", "vmax", "amax", "jmax")}
        for C in constraint_polys(Y[j], lj, float(sgn[j])):
            C = _trim(C)
            cands += [_troots(C[0]), _troots(C.sum(axis=0))]
            cands += [_resultant_roots(C, rho) for rho in radii]
    c = np.unique(np.concatenate(cands))
    return c[np.isfinite(c) & (c > 0)]


def scale_radii(start, end, lim: JointLimits, max_circles: int = 24) -> np.ndarray:
    """Geometric radii one decade apart from 0.1x the smallest to 10x the largest scale."""
    c = char_scales(start, end, lim)
    c = c[np.isfinite(c)]
    if c.size == 0:
        return np.array([1.0])
    lo, hi = float(np.min(c)) * 0.1, float(np.max(c)) * 10.0
    k = int(np.clip(np.ceil(np.log10(hi / lo)), 1, max_circles - 1))
    return np.geomspace(lo, hi, k + 1)


def feasible_window(start, end, lim: JointLimits, sgn, degree: int = 5,
                    rtol: float = 1e-14) -> list[tuple[float, float]]:
    """The exact set of motion times T > 0 satisfying every constraint, as closed intervals.

    Parameters
    ----------
    start, end : array, shape (n, r) -- one synchronized group of joints
    lim : JointLimits with arrays of shape (n,)
    sgn : array (n,) -- sign(xf - x0) where no overshoot is required, else 0

    Returns
    -------
    list of (lo, hi): ``lo = 0`` means open at 0 (the constraint holds for every small T);
    ``hi = inf`` means unbounded. Boundaries are returned on their feasible side within
    ``rtol`` (relative).

    Compiled (:func:`feasible_window_compiled`: the same candidates-then-classify method, the
    discriminants expanded exactly and solved without eigenvalues, ~100x faster) when numba
    imports; :func:`feasible_window_numpy` is the numpy reference it is tested against, and the
    fallback where the compiled kernel does not apply (degree above 7).
    """
    with np.errstate(all="ignore"):
        if jit.AVAILABLE:
            w = feasible_window_compiled(start, end, lim, sgn, degree, rtol)
            if w is not None:
                return w
        return _feasible_window(start, end, lim, sgn, degree, rtol)


_WORK: dict = {}  # (joints, degree) -> workspaces (Why cached: allocating them was ~10 % of a call)


def _kernel_work(n: int, degree: int):
    """Workspaces of :func:`.jit_window._window` for n joints: (:func:`.jit._work`, its own; the
    last entry of which is BT[d, k, i] = C(k, i) / C(d, i), monomial to Bernstein coefficients)."""
    key = (n, degree)
    if key not in _WORK:
        m, inv = jit._inv(degree)
        K, R, C = 43, jit_window.MAXR, jit_window.CAP  # (43 >= 37: the largest discriminant, du = 7)
        BT = np.array([[[math.comb(k, i) / math.comb(d, i) if i <= k <= d else 0.0 for i in range(R)]
                        for k in range(R)] for d in range(R)])
        _WORK[key] = (jit._work(n, inv.shape[0], m + 1),
                      (np.empty((jit_window.NC + 1, R, 4)), np.zeros(jit_window.NC + 1, np.int64), np.empty((R, 4)),
                       np.empty((R, 4)), np.empty((6, 6, 7)), np.empty((64, K)), np.empty(K), np.empty(K),
                       np.empty((K, K)), np.empty(C), np.empty(C), BT))
    return _WORK[key]


def feasible_window_compiled(start, end, lim: JointLimits, sgn, degree: int = 5, rtol: float = 1e-14):
    """:func:`feasible_window` by the compiled kernel :func:`.jit_window._window` (numba), or
    None where it does not apply (degree above 7, a full candidate list; numba absent)."""
    m, inv = jit._inv(degree)
    if m > 3 or not jit.AVAILABLE:
        return None
    s0, s1 = (jit._f(_pad(np.asarray(s, float), max(m, 2))) for s in (start, end))  # (>= 3 orders)
    n = s0.shape[0]
    row = lambda x: jit._f(np.broadcast_to(np.asarray(x, float), (n,)))[None]  # noqa: E731
    st, lo, hi = jit_window._window(s0[None], s1[None], inv, m, row(sgn), row(lim.lo), row(lim.hi), row(lim.vmax),
                                    row(lim.amax), row(lim.jmax), float(rtol), *_kernel_work(n, degree))
    return None if st != 0 else [(float(a), float(b)) for a, b in zip(lo, hi)]


def feasible_window_numpy(start, end, lim: JointLimits, sgn, degree: int = 5,
                          rtol: float = 1e-14) -> list[tuple[float, float]]:
    """The numpy reference of :func:`feasible_window` (resultants interpolated on circles,
    companion roots; the edge bisection compiled when numba imports)."""
    with np.errstate(all="ignore"):
        return _feasible_window(start, end, lim, sgn, degree, rtol)


def _feasible_window(start, end, lim, sgn, degree, rtol):
    s0, s1 = np.asarray(start, float), np.asarray(end, float)
    Y, Yb = state_tensor(s0, s1, degree)[None], reverse_tensor(s0, s1, degree)[None]
    cand = window_candidates(s0, s1, lim, sgn, degree)
    if cand.size == 0:
        cand = np.array([1.0])
    tests = np.concatenate([[cand[0] / 2], np.sqrt(cand[:-1] * cand[1:]), [cand[-1] * 2]])
    lim1 = JointLimits(*(getattr(lim, k)[None] for k in ("lo", "hi", "vmax", "amax", "jmax")))
    P = tests.size
    mt = group_margin(np.repeat(Y, P, 0), tests, _rep(lim1, P), np.repeat(np.asarray(sgn, float)[None], P, 0),
                      Yr=np.repeat(Yb, P, 0))[0]
    ok = mt >= 0
    # boundaries: between consecutive tests of different feasibility; polish by bisection
    edges = np.nonzero(ok[1:] != ok[:-1])[0]
    a, b = tests[edges].copy(), tests[edges + 1].copy()
    feas_left = ok[edges]
    E = edges.size
    if E and jit.AVAILABLE:  # the same bisection, compiled (Why: it was most of a fast solve)
        a, b = jit.bisect_edges(s0, s1, lim, sgn, degree, a, b, feas_left, rtol)
    elif E:
        Ye, Yre, lr, sr = (np.repeat(Y, E, 0), np.repeat(Yb, E, 0), _rep(lim1, E),
                           np.repeat(np.asarray(sgn, float)[None], E, 0))
        for _ in range(200):
            if np.all((b - a) <= rtol * b):
                break
            c = np.sqrt(a * b) if np.any(b / a > 4) else 0.5 * (a + b)
            fc = group_margin(Ye, c, lr, sr, Yr=Yre)[0] >= 0
            move_a = fc == feas_left  # c has a's feasibility: the boundary is in (c, b)
            a, b = np.where(move_a, c, a), np.where(move_a, b, c)
    bnd = np.where(feas_left, a, b)  # feasible side of each boundary
    out, start_t = [], (0.0 if ok[0] else None)
    for e, fl in zip(bnd, feas_left):
        if fl:
            out.append((start_t, float(e)))
            start_t = None
        else:
            start_t = float(e)
    if start_t is not None:
        out.append((start_t, np.inf))
    return out
