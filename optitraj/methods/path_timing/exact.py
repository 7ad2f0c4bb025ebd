"""Exact peaks, slow-downs and node repair of the path-timing laws.

Composition ``q(t) = p(s(t))`` is :func:`optitraj.curves.composition.compose` (shared with the
exact conversion of TOPP-RA's output).

Peaks: the planner decides whether to back off its limits from the exact peaks of the composed
motion (the compiled extrema of :mod:`optitraj.extrema_kernel`, all pieces and joints at once).
The independent certificate of a result is still :func:`optitraj.verify.verify`, run by
:func:`optitraj.solve`; this is the planner's own, faster copy of the same mathematics.

Repair (:func:`exact_law`): a solver's law meets its node equations to a tolerance only; with
the durations fixed they are linear, and the nearest law meeting them exactly is one solve.
"""

from __future__ import annotations

import warnings

import numpy as np

from ...curves.composition import compose  # noqa: F401  (re-exported: the planner's name)
from ...trajectory import Trajectory
from ...verify import piece_extrema as kept_extrema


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


def peaks(traj: Trajectory, max_order: int = 3) -> list[np.ndarray]:
    """Exact max |d^k q / dt^k| per joint, k = 1..max_order (a list of (n,) arrays)."""
    return [p.max(axis=0) for p in piece_peaks(traj, max_order)]


def piece_peaks(traj: Trajectory, max_order: int = 3) -> list[np.ndarray]:
    """Exact max |d^k q / dt^k| per piece and joint, k = 1..max_order (list of (S, n)).

    The certificate's own extrema (:func:`optitraj.verify.piece_extrema`), found once and kept
    on the immutable trajectory. Why that is still an independent check: they are a function
    of the trajectory alone (its coefficients), computed by the certificate's code whoever
    asks first; the planner's back-off decision and :func:`optitraj.solve`'s verdict read the
    same numbers instead of finding them twice.
    """
    vmin, _, vmax, _ = kept_extrema(traj)
    return [np.maximum(np.abs(vmin[k]), np.abs(vmax[k])) for k in range(1, max_order + 1)]


def exact_law(xk: np.ndarray, P: int, lbx: np.ndarray, ubx: np.ndarray):
    """The law nearest to ``xk`` (same durations) that meets the node equations exactly.

    With the durations ``h`` fixed, the node equations (exact cubic integration) and the
    pinned states (``lbx == ubx``: knots, end speeds, end accelerations) are LINEAR in
    ``z = (s, s', s'', s''')`` at the nodes, ``A z = b``: the minimum-norm correction is
    ``dz = A^T y`` with ``(A A^T) y = b - A z``. Every row touches one piece's node states (or
    one pinned state), so with the rows in stage order ``A A^T`` is banded (bandwidth ~7): one
    banded Cholesky (LAPACK) and one refinement step, where the sparse LU of the KKT system
    ``[[I, A^T], [A, 0]]`` took ~2.3 ms at 693 pieces; that solve stays the fallback where nearly
    dependent rows cost the normal equations their accuracy (docs/path_timing.md, session 9).
    Returns the corrected vector (``xk``'s layout) and ``dz``. ``ValueError`` if the equations
    cannot be met (the caller then uses IPOPT).
    """
    import scipy.sparse as sp
    from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded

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
    # the rows in stage order (node k's s, s', s'', s''' at 4k .. 4k+3), each by the first state
    # it touches: piece k's three equations start at s_k, s'_k, s''_k, a pin at its own state
    node = 4 * np.arange(P + 1)
    stage = np.concatenate([node, node + 1, node + 2, 4 * k + 3])
    first = np.concatenate([4 * k, 4 * k + 1, 4 * k + 2, stage[pinned]])
    order = np.empty(m, dtype=np.int64)
    order[np.argsort(first, kind="stable")] = np.arange(m)
    A = sp.csr_matrix((np.concatenate(vals), (order[np.concatenate(rows)], np.concatenate(cols))), shape=(m, nz))
    b = np.empty(m)
    b[order] = np.concatenate([np.zeros(3 * P), lbx[P:][pinned]])
    z = xk[P:].copy()
    M = (A @ A.T).tocoo()
    low = M.row >= M.col
    off = (M.row - M.col)[low]
    ab = np.zeros((int(off.max()) + 1 if off.size else 1, m))
    ab[off, M.col[low]] = M.data[low]
    dz = np.full(nz, np.nan)
    with np.errstate(all="ignore"):
        try:
            L = (cholesky_banded(ab, lower=True, check_finite=False), True)
            dz = A.T @ cho_solve_banded(L, b - A @ z, check_finite=False)
            dz += A.T @ cho_solve_banded(L, b - A @ (z + dz), check_finite=False)  # one refinement
        except (LinAlgError, ValueError):
            pass

    def met(dz):
        return bool(np.all(np.isfinite(dz))) and np.abs(A @ (z + dz) - b).max() <= 1e-12

    if not met(dz):
        # nearly dependent rows (e.g. a piece of ~1e-6 s between two pinned knots: paper 001's
        # door path): the normal equations square the condition number, the KKT system does not
        dz = _kkt_correction(A, b - A @ z)
        if not met(dz):
            raise ValueError("the node equations cannot be met for these durations")
    z += dz
    z[pinned] = lbx[P:][pinned]  # the pins bit-exact (they hold to round-off already)
    return np.concatenate([h, z]), dz


def _kkt_correction(A, r: np.ndarray) -> np.ndarray:
    """The minimum-norm ``dz`` with ``A dz = r`` by a sparse LU of ``[[I, A^T], [A, 0]]`` (nan
    where that matrix is singular)."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import MatrixRankWarning, spsolve

    m, nz = A.shape
    C = A.tocoo()
    d = np.arange(nz)
    kkt = sp.csc_matrix((np.concatenate([np.ones(nz), C.data, C.data]),
                         (np.concatenate([d, C.col, nz + C.row]), np.concatenate([d, nz + C.row, C.col]))),
                        shape=(nz + m, nz + m))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", MatrixRankWarning)  # singular: the caller reports it
        return spsolve(kkt, np.concatenate([np.zeros(nz), r]))[:nz]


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
