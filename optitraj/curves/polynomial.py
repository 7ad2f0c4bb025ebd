"""Normalized-time boundary-value polynomials of odd degree (paper 000 §3, paper 002 §4).

The unique polynomial of degree ``2m+1`` that matches ``m`` derivatives at both ends of an
interval of length ``T``. It is built in normalized time ``u = (t - t0)/T`` in ``[0, 1]``:
with ``y(u) = x(t0 + uT)`` the boundary conditions become ``y^(k)(0) = T^k x0^(k)`` and
``y^(k)(1) = T^k xf^(k)``. The shape in ``u`` therefore depends only on the boundary states and
``T`` -- never on the absolute start time (paper 000, fig. 6-7) -- and the linear system in ``u``
is the same for every motion of that degree, so it is factorized once and reused.

Why normalized time: solving in ``u`` keeps the system matrix independent of ``T`` (no
``T^7`` entries for septics), which is both better conditioned and cacheable.

Why not ``scipy.interpolate.BPoly.from_derivatives`` (measured, scipy 1.17, degrees 3-11,
random states): it builds the same polynomial (coefficients agree to 3e-15 for quintics) and
in its own Bernstein basis evaluates more accurately, but trajectories here are power-basis
pieces (the exact root-based certificate works on them), and after
``PPoly.from_bernstein_basis`` its derivatives were 1.5-7x LESS accurate than ours against
exact rationals (quintic velocity 1e-13 vs 2e-14 of the peak; degree 11 7e-11 vs 1e-11).
It is also 10x slower for 6 joints (580 vs 60 us), and the exact inverse below is needed
anyway by the CasADi NLPs, the compiled kernels and the batched fast path. It is the
independent oracle in tests/test_polynomial.py.
"""

from __future__ import annotations

import math
from fractions import Fraction
from functools import lru_cache
from math import factorial, sqrt

import numpy as np

from ..trajectory import Trajectory


def _check_degree(degree: int) -> int:
    if int(degree) != degree or degree < 1 or degree % 2 == 0:
        raise ValueError(f"degree must be an odd integer >= 1, got {degree}")
    return (int(degree) - 1) // 2


@lru_cache(maxsize=16)
def _normalized_inverse(degree: int) -> np.ndarray:
    """Inverse of the boundary-condition matrix in normalized time, shape (D+1, D+1).

    Rows 0..m: k-th derivative at u=0; rows m+1..2m+1: k-th derivative at u=1.
    """
    m = _check_degree(degree)
    n = degree + 1
    A = np.zeros((n, n))
    for k in range(m + 1):
        A[k, k] = factorial(k)  # d^k/du^k u^k at 0
        for p in range(k, n):  # d^k/du^k u^p at 1 = p!/(p-k)!
            A[m + 1 + k, p] = factorial(p) / factorial(p - k)
    inv = np.array(_exact_inverse([[Fraction(int(x)) for x in row] for row in A]), dtype=float)
    inv.setflags(write=False)
    return inv


def _exact_inverse(A: list[list[Fraction]]) -> list[list[Fraction]]:
    """Gauss-Jordan inverse in rational arithmetic.

    Why: the boundary matrix has integer entries; inverting it exactly leaves only the final
    rounding of each entry, so high degrees (9, 11, ...) keep 1e-12 boundary accuracy.
    """
    n = len(A)
    M = [row[:] + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(A)]
    for col in range(n):
        piv = next(r for r in range(col, n) if M[r][col] != 0)
        M[col], M[piv] = M[piv], M[col]
        p = M[col][col]
        M[col] = [x / p for x in M[col]]
        for r in range(n):
            if r != col and M[r][col] != 0:
                f = M[r][col]
                M[r] = [a - f * b for a, b in zip(M[r], M[col])]
    return [row[n:] for row in M]


def _pad_state(state: np.ndarray, m: int) -> np.ndarray:
    """(n, r) boundary derivatives -> (n, m+1); missing orders are zero, extra ones dropped."""
    s = np.asarray(state, dtype=float)
    if s.ndim == 1:
        s = s[None, :]
    out = np.zeros((s.shape[0], m + 1))
    r = min(m + 1, s.shape[1])
    out[:, :r] = s[:, :r]
    return out


def normalized_coefficients(start, end, T, degree: int = 5) -> np.ndarray:
    """Coefficients of ``y(u)``, ascending powers of normalized time ``u``.

    Parameters
    ----------
    start, end : array, shape (n, r) or (r,)
        Boundary derivatives ``[x, x', x'', ...]`` per joint (SI units, per second). Orders
        beyond ``m = (degree-1)/2`` are ignored; missing ones are taken as zero.
    T : float or array, shape (n,)
        Motion time(s) in seconds, > 0.
    degree : int
        Odd polynomial degree (1, 3, 5, 7, ...).

    Returns
    -------
    array, shape (n, degree+1)
    """
    m = _check_degree(degree)
    s0 = _pad_state(start, m)
    s1 = _pad_state(end, m)
    if s0.shape != s1.shape:
        raise ValueError(f"start has {s0.shape[0]} joints, end has {s1.shape[0]}")
    T = np.broadcast_to(np.asarray(T, dtype=float), (s0.shape[0],))
    if np.any(~np.isfinite(T)) or np.any(T <= 0):
        raise ValueError("motion time T must be finite and > 0")
    scale = T[:, None] ** np.arange(m + 1)[None, :]
    rhs = np.hstack([s0 * scale, s1 * scale])  # (n, 2m+2)
    return rhs @ _normalized_inverse(degree).T


def boundary_polynomial(start, end, T, degree: int = 5, t0: float = 0.0,
                        joint_names: tuple[str, ...] = ()) -> Trajectory:
    """Single-segment trajectory matching ``start`` at ``t0`` and ``end`` at ``t0 + T``.

    All joints share the motion time ``T`` (synchronized). See :func:`normalized_coefficients`
    for the argument shapes.
    """
    T = float(T)
    b = normalized_coefficients(start, end, T, degree)
    coeffs = b / T ** np.arange(degree + 1)[None, :]  # local time tau = u*T
    return Trajectory(np.array([t0, t0 + T]), coeffs[None, :, :], joint_names)


def max_normalized_derivatives(degree: int, orders=(1, 2, 3)) -> dict[int, float]:
    """max_u |y^(k)(u)| on [0, 1] for the rest-to-rest unit step of the given degree.

    For a rest-to-rest move of amplitude ``D`` in time ``T`` the peak of the k-th derivative is
    ``factor_k * |D| / T^k``: this is the closed form used by minimum-time sizing.
    """
    m = _check_degree(degree)
    y = normalized_coefficients(np.r_[0.0, np.zeros(m)], np.r_[1.0, np.zeros(m)], 1.0, degree)[0]
    out = {}
    for k in orders:
        p = np.polynomial.Polynomial(y).deriv(k)
        crit = p.deriv(1).roots()
        cand = np.concatenate([[0.0, 1.0], crit.real[(crit.real >= 0) & (crit.real <= 1)]])
        out[k] = float(np.max(np.abs(p(cand))))
    return out


def rest_to_rest_peak_factors(degree: int) -> tuple[float, float, float]:
    """(velocity, acceleration, jerk) peak factors of the rest-to-rest law of ``degree``.

    Cubic: (3/2, 6, 12); quintic: (15/8, 10/sqrt(3), 60); septic: (35/16, 7.513..., 52.5...).
    Why exact constants for 3 and 5: a limiting joint is certified to touch its limit to 1e-9,
    so the factors should not carry the round-off of a numerical root.
    """
    if degree == 3:
        return 1.5, 6.0, 12.0
    if degree == 5:
        return 15.0 / 8.0, 10.0 / sqrt(3.0), 60.0
    f = max_normalized_derivatives(degree, (1, 2, 3))
    return f[1], f[2], f[3]


def min_time_rest_to_rest(displacement, vmax=None, amax=None, jmax=None, degree: int = 5) -> np.ndarray:
    """Smallest motion time of the rest-to-rest law of ``degree`` under |v|, |a|, |j| limits.

    The law's peaks are ``f_k |D| / T^k`` (see :func:`rest_to_rest_peak_factors`), so the
    smallest feasible ``T`` for one joint is ``max(f1|D|/v, sqrt(f2|D|/a), cbrt(f3|D|/j))``;
    the binding limit is then touched exactly.

    Parameters
    ----------
    displacement : array, shape (n,) or (N, n)
    vmax, amax, jmax : array broadcastable to ``displacement``, or None (unconstrained)

    Returns
    -------
    array of the same shape as ``displacement``: per-joint minimum times (0 for D = 0).
    """
    D = np.abs(np.asarray(displacement, dtype=float))
    fv, fa, fj = rest_to_rest_peak_factors(degree)
    T = np.zeros_like(D)
    if vmax is not None:
        T = np.maximum(T, fv * D / np.asarray(vmax, float))
    if amax is not None:
        T = np.maximum(T, np.sqrt(fa * D / np.asarray(amax, float)))
    if jmax is not None:
        T = np.maximum(T, np.cbrt(fj * D / np.asarray(jmax, float)))
    return T


def taylor_shift(c: np.ndarray, a: float) -> np.ndarray:
    """Coefficients of ``p(tau + a)`` from those of ``p(tau)`` (ascending powers, rows = joints).

    Parameters
    ----------
    c : (n, K) array
    a : float

    Returns
    -------
    (n, K) array
    """
    K = c.shape[1]
    out = np.zeros_like(c, dtype=float)
    for i in range(K):
        for k in range(i, K):
            out[:, i] += c[:, k] * math.comb(k, i) * a ** (k - i)
    return out
