"""Knot states for given piece durations by ONE linear program (``accuracy: fast``).

For fixed piece durations ``T`` every Bernstein row of :mod:`.bernstein` is LINEAR in the knot
states (the normalized boundary data is ``(q0, T v0, T^2 a0, q1, T v1, T^2 a1)`` and the bound
``L T^k`` is a number), and the joints decouple. So once the NLP has found near-optimal
durations, the states that satisfy every control-point bound exactly (to the LP's tolerance,
covered by the back-off) come from one LP, solved by HiGHS (scipy ``milp`` without integers).
The LP keeps the states as close as it can to the NLP's (weighted L1 distance), so the shape
is the NLP's wherever that was already feasible.

Why: measured on the bench family (7 joints, W = 20 and 50), IPOPT reaches durations within
~0.1 % of its final optimum in about half its iterations, but its iterates then still violate
the nonlinear rows by up to ~10 %: stopping IPOPT at a loose tolerance and repairing the
states by this LP (17-60 ms at W = 20) halves the solve time and loses 0.0-0.3 % of duration
(docs/waypoints.md). The exact root-based certificate still runs afterwards, independently.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix, diags, hstack

from ...curves.bernstein import bernstein_matrix
from ...curves.polynomial import _normalized_inverse
from ...verify import Limits


def control_maps(degree: int, S: int, orders: list[int]) -> dict[int, np.ndarray]:
    """Per derivative order k, the control points of one piece's k-th derivative on S
    sub-intervals as a matrix acting on its normalized boundary data (2m+2 values). The end
    points are dropped for k <= m: they are knot states, bounded as variables or checked as data.
    Shared by the NLP of :mod:`.bernstein` and the LP here, so both impose the same rows."""
    m = (degree - 1) // 2
    Minv = _normalized_inverse(degree)
    return {k: bernstein_matrix(degree, k, S, ends=k > m) @ Minv for k in orders}


def _local_rows(degree: int, S: int, orders: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Stacked control-point maps of one piece and the derivative order of every row."""
    maps = control_maps(degree, S, orders)
    return np.vstack([maps[k] for k in orders]), np.concatenate([np.full(maps[k].shape[0], k) for k in orders])


def polish_states(T: np.ndarray, q: np.ndarray, b0: np.ndarray, b1: np.ndarray, lim: Limits, degree: int,
                  pieces: int, S: int, target_q: np.ndarray, target_d: np.ndarray, backoff: float,
                  backoff_rate: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Knot states satisfying every control-point bound for the durations ``T``, or None.

    Parameters
    ----------
    T : array (K,)
        Piece durations (K = pieces * segments).
    q : array (M+1, n)
        Waypoints; ``b0``, ``b1`` (m, n): the start / end derivatives (velocity, acceleration, ...).
    lim : Limits
        Joint limits (position optional, jerk optional).
    degree, pieces, S : int
        Odd degree, pieces per segment, Bernstein sub-intervals per piece.
    target_q : array (F, n)
        The NLP's free knot positions (the knots between waypoints), kept as close as possible.
    target_d : array (K-1, m, n)
        The NLP's interior knot derivatives.
    backoff, backoff_rate : float
        Relative back-off of the position rows / knot bounds and of the rate rows (the NLP's).

    Returns
    -------
    (free knot positions (F, n), interior knot derivatives (K-1, m, n)), or None if the LP is
    infeasible for these durations.
    """
    K, n = T.size, q.shape[1]
    m = (degree - 1) // 2
    orders = ([0] if lim.position is not None else []) + [1, 2] + ([3] if lim.jerk is not None else [])
    C, row_k = _local_rows(degree, S, orders)
    col, fix, F = _columns(K, m, pieces, q, b0, b1)
    nv = F + (K - 1) * m
    A, lo_j, hi_j = _rows(C, row_k, T, col, fix, lim, backoff, backoff_rate, nv)
    # rate rows in units of T^k (their bound is L T^k): HiGHS's absolute tolerance is then
    # relative to the limit also for a piece of a fraction of a millisecond (unscaled, a 0.3 ms
    # piece left a control point 28x above its jerk limit within the tolerance: issue 29)
    sc = (1.0 / np.where(row_k[None, :] > 0, T[:, None] ** row_k[None, :], 1.0)).reshape(-1)
    A, lo_j, hi_j = diags(sc) @ A, lo_j * sc[:, None], hi_j * sc[:, None]
    A2 = hstack([A, -A], format="csr")  # x = x0 + p - n
    q_out = np.array(target_q, float).reshape(F, n).copy()
    d_out = np.array(target_d, float).reshape(K - 1, m, n).copy()
    for j in range(n):
        x0 = np.concatenate([q_out[:, j], d_out[:, :, j].reshape(-1)])
        xl, xu, w = _state_box(j, q, lim, F, K, m, backoff)
        x = _closest_states(A, A2, lo_j[:, j], hi_j[:, j], x0, xl, xu, w)
        if x is None:
            return None
        q_out[:, j] = x[:F]
        d_out[:, :, j] = x[F:].reshape(K - 1, m)
    return q_out, d_out


def _columns(K: int, m: int, pieces: int, q: np.ndarray, b0: np.ndarray,
             b1: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Where every piece's normalized boundary data comes from.

    Parameters
    ----------
    K, m, pieces : int
        Pieces in all, derivatives per knot state, pieces per segment.
    q, b0, b1 : array
        Waypoints (M+1, n) and the start / end derivatives (m, n).

    Returns
    -------
    col : int array (K, 2m+2)
        Per piece and local column (side (0 start, 1 end) x (position, derivative 1..m)), the LP
        variable it is (free knot positions first, then interior derivatives knot-major), or -1.
    fix : array (K, 2m+2, n)
        The fixed data (waypoints, boundary derivatives) where ``col`` is -1.
    F : int
        Number of free knot positions.
    """
    n = q.shape[1]
    free_q = [k for k in range(1, K) if k % pieces]
    F = len(free_q)
    fq_index = {k: i for i, k in enumerate(free_q)}
    col = np.full((K, 2 * m + 2), -1)
    fix = np.zeros((K, 2 * m + 2, n))
    for i in range(K):
        for side, kn in ((0, i), (1, i + 1)):
            base = side * (m + 1)
            if kn % pieces:
                col[i, base] = fq_index[kn]
            else:
                fix[i, base] = q[kn // pieces]
            for r in range(m):
                if kn == 0:
                    fix[i, base + 1 + r] = b0[r]
                elif kn == K:
                    fix[i, base + 1 + r] = b1[r]
                else:
                    col[i, base + 1 + r] = F + (kn - 1) * m + r
    return col, fix, F


def _rows(C: np.ndarray, row_k: np.ndarray, T: np.ndarray, col: np.ndarray, fix: np.ndarray, lim: Limits,
          backoff: float, backoff_rate: float, nv: int) -> tuple[object, np.ndarray, np.ndarray]:
    """The LP's rows for the durations ``T``: one sparse matrix for every joint and the row
    bounds per joint, the fixed data's share moved to the bounds.

    Parameters
    ----------
    C, row_k : array
        One piece's stacked control-point maps (R, 2m+2) and the derivative order of each row.
    T : array (K,)
        Piece durations.
    col, fix : array
        From :func:`_columns`.
    lim : Limits
    backoff, backoff_rate : float
        Relative back-off of the position rows and of the rate rows.
    nv : int
        Variables per joint.

    Returns
    -------
    (A sparse (K R, nv), lower bounds (K R, n), upper bounds (K R, n)); rows ordered (piece, row).
    """
    K, R, n = T.size, C.shape[0], fix.shape[2]
    m = (C.shape[1] - 2) // 2
    powers = np.tile(np.arange(m + 1), 2)
    vals = C[None, :, :] * (T[:, None] ** powers[None, :])[:, None, :]  # (K, R, 2m+2)
    const = np.einsum("irc,icn->irn", vals, fix)  # fixed data's share of every row
    half = np.zeros((4, n))
    centre = np.zeros((4, n))
    if lim.position is not None:
        centre[0] = lim.position.mean(axis=1)
        half[0] = np.diff(lim.position, axis=1)[:, 0] / 2 * (1.0 - backoff)
    half[1] = lim.velocity * (1.0 - backoff_rate)
    half[2] = lim.acceleration * (1.0 - backoff_rate)
    if lim.jerk is not None:
        half[3] = lim.jerk * (1.0 - backoff_rate)
    scale_t = np.where(row_k[None, :] > 0, T[:, None] ** row_k[None, :], 1.0)  # (K, R)
    hw = half[row_k][None, :, :] * scale_t[:, :, None]
    lo = centre[row_k][None, :, :] - hw - const
    hi = centre[row_k][None, :, :] + hw - const
    ii, rr, cc = np.nonzero(col[:, None, :].repeat(R, 1) >= 0)
    A = coo_matrix((vals[ii, rr, cc], (ii * R + rr, col[ii, cc])), shape=(K * R, nv)).tocsr()
    return A, lo.reshape(K * R, n), hi.reshape(K * R, n)


def _state_box(j: int, q: np.ndarray, lim: Limits, F: int, K: int, m: int,
               backoff: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint ``j``'s bounds on its LP variables (backed-off limits) and the weights of the L1
    distance (per unit of the joint's waypoint range, of each derivative's limit).

    Returns
    -------
    (lower (nv,), upper (nv,), weights (nv,)), nv = F + (K-1) m.
    """
    nv = F + (K - 1) * m
    xl, xu = np.zeros(nv), np.zeros(nv)
    w = np.zeros(nv)
    if F:
        xl[:F], xu[:F] = (lim.position[j] * (1.0 - backoff)) if lim.position is not None else (-np.inf, np.inf)
        w[:F] = 1.0 / max(float(np.ptp(q[:, j])), 1e-6)
    caps = [lim.velocity, lim.acceleration, lim.jerk if lim.jerk is not None else np.full(q.shape[1], np.inf)]
    d_caps = np.array([caps[r][j] * (1.0 - backoff) for r in range(m)])
    xl[F:], xu[F:] = np.tile(-d_caps, K - 1), np.tile(d_caps, K - 1)
    w[F:] = np.tile(1.0 / np.where(np.isfinite(d_caps), d_caps, 1.0), K - 1)
    return xl, xu, w


ROW_SCREEN = 0.1  # rows with a slack above this fraction of their half-width enter the LP only if violated


def _closest_states(A, A2, lo: np.ndarray, hi: np.ndarray, x0: np.ndarray, xl: np.ndarray, xu: np.ndarray,
                    w: np.ndarray) -> np.ndarray | None:
    """One joint's states x with ``lo <= A x <= hi`` and ``xl <= x <= xu``, closest to ``x0`` in
    the weighted L1 norm ``w`` (``A`` sparse (rows, nv), the rest (rows,) / (nv,)); ``x0``
    clipped to its box when that satisfies every row (no LP); None if the LP is infeasible.

    The distance is split as ``x = x0 + p - n`` (``p, n >= 0``; ``A2 = [A, -A]``), so the LP has
    only the control-point rows. Why not the epigraph form (``x - e <= x0 <= x + e``: two more
    rows per state): the same states, HiGHS 1.2-2.7x slower on the bench problems (issue 29).
    Why the row screening (``ROW_SCREEN``): after the interior point the LP moves the states by
    1e-7-1e-3 and 85-90 % of the rows are far inside their bounds; leaving them out until
    violated halves HiGHS's time (224 LPs of the bench: 0.33 vs 0.72 s CPU, the same L1
    distance to HiGHS's tolerance; issue 29, third round)."""
    x0 = np.clip(x0, xl, xu)
    g = A @ x0
    if np.all(g >= lo) and np.all(g <= hi):
        return x0
    # rows far inside their bounds at x0 are left out (the LP moves the states little); any
    # that the LP's answer violates is added and the LP solved again, so the answer is the full
    # LP's (its feasible set is a subset and contains the answer)
    near = np.minimum(g - lo, hi - g) < ROW_SCREEN * 0.5 * (hi - lo)
    cost = np.concatenate([w, w])
    bounds = Bounds(np.zeros(2 * x0.size), np.concatenate([xu - x0, x0 - xl]))
    for attempt in range(4):
        if attempt == 3:  # (rows keep coming back: the full LP)
            near[:] = True
        rows = np.flatnonzero(near)
        res = milp(cost, constraints=LinearConstraint(A2[rows], lo[rows] - g[rows], hi[rows] - g[rows]),
                   bounds=bounds)
        if res.status != 0 or res.x is None:
            return None
        x = x0 + res.x[:x0.size] - res.x[x0.size:]
        gx = A @ x
        out = ~near & ((gx < lo) | (gx > hi))  # (the LP's own rows: to its tolerance, as before)
        if not np.any(out):
            return x
        near |= out
    return None  # (not reached: the last round has every row)
