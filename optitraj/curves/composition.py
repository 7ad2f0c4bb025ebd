"""Exact composition ``q(t) = p(s(t))`` of a piecewise-polynomial path and a time law.

On a time piece whose ``s(t)`` stays inside one piece ``k`` of the path,
``p_k(sigma) = sum_m c_km sigma^m`` with ``sigma(tau) = s(tau) - knot_k`` a polynomial in local
time, so ``q`` is the polynomial ``sum_m c_km sigma(tau)^m`` (degree ``d_p deg(s)``), expanded
here exactly for all pieces and joints at once. Used by path timing (our law) and by the
exact conversion of TOPP-RA's output (its law), so both are composed by the same code.
"""

from __future__ import annotations

import numpy as np

from ..extrema_kernel import COMPILED, _njit
from ..trajectory import Trajectory


def polymul_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise product of ascending polynomials a (P, ka), b (P, kb) -> (P, ka + kb - 1)."""
    P, ka = a.shape
    kb = b.shape[1]
    out = np.zeros((P, ka + kb - 1))
    for i in range(ka):
        out[:, i: i + kb] += a[:, i: i + 1] * b
    return out


def compose(path_coeffs: np.ndarray, knots: np.ndarray, seg: np.ndarray, law: np.ndarray,
            breaks: np.ndarray, names: tuple[str, ...] = ()) -> Trajectory:
    """Exact ``p(s(t))`` for time pieces that each stay inside one path piece.

    Parameters
    ----------
    path_coeffs : array, shape (K, n, d_p+1)
        Ascending coefficients of the path pieces in ``s - knot``.
    knots : array, shape (K+1,)
    seg : array, shape (P,)
        Index of the path piece each time piece lies in.
    law : array, shape (P, d+1)
        Ascending coefficients of ``s`` in local time on each piece.
    breaks : array, shape (P+1,)
        Time breaks.
    """
    sig = np.array(law, float)
    sig[:, 0] -= knots[seg]
    c = np.ascontiguousarray(path_coeffs[seg], float)  # (P, n, d_p + 1)
    deg = (c.shape[2] - 1) * (sig.shape[1] - 1)
    P, n = sig.shape[0], c.shape[1]
    out = np.zeros((P, n, deg + 1))
    if COMPILED:
        _expand(c, sig, out)
        return Trajectory(np.asarray(breaks, float), out, names)
    pw = np.ones((P, 1))
    for m in range(c.shape[2]):
        out[:, :, : pw.shape[1]] += c[:, :, m, None] * pw[:, None, :]
        pw = polymul_rows(pw, sig)
    return Trajectory(np.asarray(breaks, float), out, names)


@_njit
def _expand(c, sig, out):
    """The loop of :func:`compose` compiled: the same products, added in the same order (the
    same coefficients bit for bit), without the (P, ...) temporaries."""
    P, n, K = c.shape
    ks = sig.shape[1]
    pw = np.zeros(out.shape[2] + ks)
    nxt = np.zeros(out.shape[2] + ks)
    for p in range(P):
        pw[0] = 1.0
        length = 1
        for m in range(K):
            for j in range(n):
                cm = c[p, j, m]
                for k in range(length):
                    out[p, j, k] += cm * pw[k]
            if m == K - 1:
                break
            for k in range(length + ks - 1):
                nxt[k] = 0.0
            for i in range(length):
                for k in range(ks):
                    nxt[i + k] += pw[i] * sig[p, k]
            length += ks - 1
            for k in range(length):
                pw[k] = nxt[k]


def knot_crossings(s0: np.ndarray, v0: np.ndarray, u: np.ndarray, T: np.ndarray,
                   knots: np.ndarray, eps: float = 1e-15):
    """Where a piecewise-quadratic ``s(t) = s0 + v0 t + u t^2 / 2`` (on pieces of length ``T``)
    crosses path knots strictly inside each piece.

    Returns
    -------
    piece, time : arrays, shape (C,)
        The piece index and the local time of every crossing in (0, T). ``s`` is
        non-decreasing on each piece (a path speed is never negative), so each knot is
        crossed at most once, at the smaller positive root.
    """
    s1 = s0 + v0 * T + u * T * T / 2
    piece = np.searchsorted(s0, knots, side="right") - 1
    ok = (piece >= 0) & (piece < s0.size)
    piece, k = piece[ok], knots[ok]
    inside = (k > s0[piece] + eps) & (k < s1[piece] - eps)
    piece, k = piece[inside], k[inside]
    a, b, c = u[piece] / 2, v0[piece], s0[piece] - k
    disc = np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))
    # stable form of the smaller positive root: 2c / (-b - sqrt(disc)), c < 0 here
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (2 * c) / (-b - disc)
    good = np.isfinite(r) & (r > 0) & (r < T[piece])
    return piece[good], r[good]
