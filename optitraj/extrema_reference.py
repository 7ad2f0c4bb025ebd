"""The per-piece reference implementation of the exact extrema: the test oracle.

Companion-matrix eigenvalues of the next derivative of each (piece, joint), the real part of
every root in [0, 1] kept as a candidate, one Python step per piece and joint. This was the
certificate until the compiled cascade of :mod:`optitraj.extrema_kernel` replaced it on the
hot path; it stays as an independent oracle of that kernel (tests/test_extrema_kernel.py).
"""

from __future__ import annotations

import numpy as np

from .trajectory import Trajectory, _derivative_coeffs, _horner


def real_roots_in_unit(coeffs: np.ndarray, rel_tol: float = 1e-13) -> list[np.ndarray]:
    """Candidate critical points in [0, 1] of many polynomials at once.

    Parameters
    ----------
    coeffs : array, shape (P, K)
        Ascending-power coefficients in normalized time.

    Returns
    -------
    list of P arrays: real parts of all roots lying in [0, 1].
    """
    P, K = coeffs.shape
    scale = np.max(np.abs(coeffs), axis=1)
    significant = np.abs(coeffs) > rel_tol * np.maximum(scale, 1e-300)[:, None]
    deg = np.where(significant.any(axis=1), K - 1 - np.argmax(significant[:, ::-1], axis=1), 0)
    out: list[np.ndarray] = [np.empty(0)] * P
    for d in np.unique(deg):
        if d < 1:
            continue
        idx = np.nonzero(deg == d)[0]
        c = coeffs[idx, : d + 1]
        monic = c[:, :d] / c[:, d : d + 1]
        comp = np.zeros((idx.size, d, d))
        comp[:, 0, :] = -monic[:, ::-1]
        if d > 1:
            comp[:, np.arange(1, d), np.arange(0, d - 1)] = 1.0
        roots = np.linalg.eigvals(comp)
        re = roots.real
        for row, i in enumerate(idx):
            r = re[row]
            out[i] = r[(r >= 0.0) & (r <= 1.0)]
    return out


def _poly_extrema_reference(traj: Trajectory, order: int):
    """Exact min/max and max-abs of the order-th derivative, per joint, with times.

    The per-piece reference implementation (companion eigenvalues, one Python step per piece
    and joint): kept as the test oracle of :func:`piece_extrema`, not used on a hot path.
    """
    S, n, K = traj.coeffs.shape
    h = traj.durations
    c = _derivative_coeffs(traj.coeffs, order)  # local time
    # normalized time u in [0,1]: coefficient k scales by h^k
    cu = c * (h[:, None, None] ** np.arange(K)[None, None, :])
    dcu = _derivative_coeffs(cu, 1).reshape(S * n, K)
    roots = real_roots_in_unit(dcu)
    vmax = np.full(n, -np.inf)
    vmin = np.full(n, np.inf)
    tmax = np.zeros(n)
    tmin = np.zeros(n)
    for s in range(S):
        for j in range(n):
            u = np.concatenate([[0.0, 1.0], roots[s * n + j]])
            vals = _horner(cu[s, j][None, :], u)
            imax, imin = int(np.argmax(vals)), int(np.argmin(vals))
            if vals[imax] > vmax[j]:
                vmax[j], tmax[j] = vals[imax], traj.breaks[s] + u[imax] * h[s]
            if vals[imin] < vmin[j]:
                vmin[j], tmin[j] = vals[imin], traj.breaks[s] + u[imin] * h[s]
    peak = np.maximum(np.abs(vmax), np.abs(vmin))
    tpeak = np.where(np.abs(vmax) >= np.abs(vmin), tmax, tmin)
    return vmin, tmin, vmax, tmax, peak, tpeak


def continuity_error_numpy(c, h, orders) -> float:
    """:func:`optitraj.verify._continuity_error` in numpy: the reference of the compiled one
    (:func:`optitraj.extrema_kernel.continuity_error`), used without numba."""
    from .extrema import _falling

    err = 0.0
    K = c.shape[-1]
    # the end values of pieces 0..S-2 and the start values of pieces 1..S-1, order by order
    powers = h[:, None] ** np.arange(K)[None, :]  # (S-1, K)
    top = min(int(orders.max()), K - 1)
    table = _falling(K, top)  # (i + k)! / i!
    for k in range(top + 1):
        fall = table[k, : K - k]
        at = orders >= k
        if not at.any():
            continue
        left = np.einsum("snk,sk->sn", c[:-1][at][..., k:] * fall, powers[at][:, : K - k])
        right = c[1:][at][..., k] * fall[0]
        err = max(err, float(np.max(np.abs(left - right) / np.maximum(1.0, np.abs(right)))))
    return err


def motion_samples_numpy(coeffs, breaks, m):
    """``t, q, q', q'', piece`` at ``m[s] + 1`` equally spaced instants of every piece s (both
    ends included): the numpy reference of :func:`optitraj.extrema_kernel.motion_samples`."""
    h = np.diff(np.asarray(breaks, float))
    seg = np.repeat(np.arange(h.size), m + 1)
    frac = np.concatenate([np.linspace(0.0, 1.0, k + 1) for k in m])
    tau = frac * h[seg]
    c = np.asarray(coeffs, float)[seg]  # (M, n, K) ascending in local time
    K = c.shape[-1]
    pw = tau[:, None] ** np.arange(K)  # (M, K)
    k = np.arange(K)
    q = np.einsum("mnk,mk->mn", c, pw)
    qd = np.einsum("mnk,mk->mn", c[..., 1:] * k[1:], pw[:, :-1])
    qdd = np.einsum("mnk,mk->mn", c[..., 2:] * (k[2:] * (k[2:] - 1)), pw[:, :-2])
    return np.asarray(breaks, float)[seg] + tau, q, qd, qdd, seg

