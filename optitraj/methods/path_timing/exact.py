"""Exact composition ``q(t) = p(s(t))`` and a vectorized exact peak finder for the re-solve loop.

Composition: on a time piece whose ``s(t)`` stays inside one cubic piece ``k`` of the path,
``p_k(sigma) = sum_m c_km sigma^m`` with ``sigma(tau) = s(tau) - knot_k`` a polynomial in local
time, so ``q`` is the polynomial ``sum_m c_km sigma(tau)^m`` (degree ``3 deg(s)``), expanded
here exactly for all pieces at once (any path degree ``d_p``: degree ``d_p deg(s)``).

Peaks: the planner decides whether to back off its limits from the exact peaks of the composed
motion (roots of the next derivative, all pieces and joints in one batched eigenvalue call).
The independent certificate of a result is still :func:`optitraj.verify.verify`, run by
:func:`optitraj.solve`; this is the planner's own, faster copy of the same mathematics.

Repair (:func:`exact_law`): a solver's law meets its node equations to a tolerance only; with
the durations fixed they are linear, and the nearest law meeting them exactly is one solve.
"""

from __future__ import annotations

import warnings

import numpy as np

from ...trajectory import Trajectory


def _polymul_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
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
    path_coeffs : (K, n, d_p+1) ascending coefficients of the path pieces in ``s - knot``.
    knots : (K+1,) path knots.
    seg : (P,) index of the path piece each time piece lies in.
    law : (P, d+1) ascending coefficients of ``s`` in local time on each piece.
    breaks : (P+1,) time breaks.
    """
    sig = np.array(law, float)
    sig[:, 0] -= knots[seg]
    c = path_coeffs[seg]  # (P, n, 4)
    deg = (c.shape[2] - 1) * (sig.shape[1] - 1)
    P, n = sig.shape[0], c.shape[1]
    out = np.zeros((P, n, deg + 1))
    pw = np.ones((P, 1))
    for m in range(c.shape[2]):
        out[:, :, : pw.shape[1]] += c[:, :, m, None] * pw[:, None, :]
        pw = _polymul_rows(pw, sig)
    return Trajectory(np.asarray(breaks, float), out, names)


def stretch(breaks: np.ndarray, law: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """The law ``s(t / lam)``: breaks times lam, local coefficient k divided by lam^k.

    Velocity, acceleration and jerk of ``p(s(t / lam))`` are those of ``p(s(t))`` times
    ``1/lam, 1/lam^2, 1/lam^3`` at the corresponding instants -- exactly.
    """
    return breaks * lam, law / lam ** np.arange(law.shape[1])


def stretch_factor(ratios: list) -> float:
    """The smallest ``lam >= 1`` whose :func:`stretch` brings peak/limit ratios (velocity,
    acceleration, jerk: arrays) to at most 1: ``max(r_v, sqrt(r_a), cbrt(r_j), 1)``."""
    return max(float(ratios[0].max()), float(np.sqrt(ratios[1].max())),
               float(np.cbrt(ratios[2].max())), 1.0)


def _deriv(c: np.ndarray) -> np.ndarray:
    k = np.arange(1, c.shape[-1])
    return c[..., 1:] * k


def _critical_points(d: np.ndarray) -> np.ndarray:
    """Real parts of every root of each row of ``d`` (ascending), clipped to [0, 1], NaN-free.

    Rows are grouped by their effective degree (one batched eigenvalue call per degree);
    complex roots add their real part as an extra candidate, which cannot hide a maximum.
    """
    P, K = d.shape
    scale = np.maximum(np.abs(d).max(axis=1), 1e-300)
    sig = np.abs(d) > 1e-13 * scale[:, None]
    deg = np.where(sig.any(axis=1), K - 1 - np.argmax(sig[:, ::-1], axis=1), 0)
    out = np.zeros((P, max(K - 1, 1)))
    for dg in np.unique(deg):
        if dg < 1:
            continue
        idx = np.flatnonzero(deg == dg)
        c = d[idx, : dg + 1]
        comp = np.zeros((idx.size, dg, dg))
        comp[:, 0, :] = -(c[:, :dg] / c[:, dg: dg + 1])[:, ::-1]
        if dg > 1:
            comp[:, np.arange(1, dg), np.arange(dg - 1)] = 1.0
        out[idx, :dg] = np.clip(np.linalg.eigvals(comp).real, 0.0, 1.0)
    return out


def peaks(traj: Trajectory, max_order: int = 3) -> list[np.ndarray]:
    """Exact max |d^k q / dt^k| per joint, k = 1..max_order (a list of (n,) arrays)."""
    return [p.max(axis=0) for p in piece_peaks(traj, max_order)]


def piece_peaks(traj: Trajectory, max_order: int = 3) -> list[np.ndarray]:
    """Exact max |d^k q / dt^k| per piece and joint, k = 1..max_order (list of (S, n))."""
    S, n, K = traj.coeffs.shape
    h = traj.durations
    cu = traj.coeffs * (h[:, None, None] ** np.arange(K))  # normalized time u in [0, 1]
    out = []
    for _ in range(max_order):
        cu = _deriv(cu) / h[:, None, None]  # d/dt in normalized coefficients
        rows = cu.reshape(S * n, -1)
        cand = [np.zeros((rows.shape[0], 1)), np.ones((rows.shape[0], 1))]
        cand.append(_critical_points(_deriv(rows)))
        u = np.hstack(cand)
        vals = np.zeros_like(u)
        for j in range(rows.shape[1] - 1, -1, -1):
            vals = vals * u + rows[:, j: j + 1]
        out.append(np.abs(vals).max(axis=1).reshape(S, n))
    return out


def exact_law(xk: np.ndarray, P: int, lbx: np.ndarray, ubx: np.ndarray):
    """The law nearest to ``xk`` (same durations) that meets the node equations exactly.

    With the durations ``h`` fixed, the node equations (exact cubic integration) and the
    pinned states (``lbx == ubx``: knots, end speeds, end accelerations) are LINEAR in
    ``z = (s, s', s'', s''')`` at the nodes: the minimum-norm correction ``dz`` with
    ``A (z + dz) = b`` is one sparse KKT solve. Returns the corrected vector (``xk``'s layout)
    and ``dz``. ``ValueError`` if the equations cannot be met (the caller then uses IPOPT).
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import MatrixRankWarning, spsolve

    h = xk[:P]
    nz = 4 * P + 3  # s (P+1), v (P+1), a (P+1), j (P)
    k = np.arange(P)
    iS, iV, iA, iJ = k, P + 1 + k, 2 * P + 2 + k, 3 * P + 3 + k
    rows, cols, vals = [], [], []

    def put(r, c, v):
        rows.append(np.asarray(r).ravel())
        cols.append(np.asarray(c).ravel())
        vals.append(np.asarray(v, float).ravel())

    one = np.ones(P)
    # s_{k+1} - s_k - v_k h - a_k h^2/2 - j_k h^3/6 = 0, then the v and the a rows
    for c, v in ((iS + 1, one), (iS, -one), (iV, -h), (iA, -h**2 / 2), (iJ, -h**3 / 6)):
        put(k, c, v)
    for c, v in ((iV + 1, one), (iV, -one), (iA, -h), (iJ, -h**2 / 2)):
        put(P + k, c, v)
    for c, v in ((iA + 1, one), (iA, -one), (iJ, -h)):
        put(2 * P + k, c, v)
    pinned = np.flatnonzero(lbx[P:] == ubx[P:])  # indices into z (same order as xk[P:])
    put(3 * P + np.arange(pinned.size), pinned, np.ones(pinned.size))
    m = 3 * P + pinned.size
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(m, nz))
    b = np.concatenate([np.zeros(3 * P), lbx[P:][pinned]])
    z = xk[P:].copy()
    kkt = sp.bmat([[sp.identity(nz), A.T], [A, None]], format="csc")
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", MatrixRankWarning)  # singular: reported just below
        dz = spsolve(kkt, np.concatenate([np.zeros(nz), b - A @ z]))[:nz]
    if not np.all(np.isfinite(dz)) or np.abs(A @ (z + dz) - b).max() > 1e-12:
        raise ValueError("the node equations cannot be met for these durations")
    z += dz
    z[pinned] = lbx[P:][pinned]  # the pins bit-exact (they hold to round-off already)
    return np.concatenate([h, z]), dz


def law_to_trajectory(xk: np.ndarray, P: int, path, seg: np.ndarray, names: tuple[str, ...] = ()):
    """The jerk NLP's nodes (:mod:`.jerk`'s layout: durations, then s, s', s'' at the nodes,
    then the path jerk per piece) as the exact ``p(s(t))`` and the time law (breaks, ascending cubic
    coefficients per piece)."""
    h = xk[:P]
    s, v, a = xk[P: 2 * P + 1], xk[2 * P + 1: 3 * P + 2], xk[3 * P + 2: 4 * P + 3]
    j = xk[4 * P + 3:]
    law = np.stack([s[:-1], v[:-1], a[:-1] / 2, j / 6], axis=1)
    breaks = np.concatenate([[0.0], np.cumsum(h)])
    return compose(path.ascending(), path.knots, seg, law, breaks, names), (breaks, law)
