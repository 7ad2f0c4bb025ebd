"""The handle-length choice of paper 004 eq. (2)-(5) as a convex QP (CVXPY + Clarabel).

With ``X = P0 - 2A + B`` and ``Y = A - 2B + P3`` the bending energy is
``J = 12 (|X|^2 + X.Y + |Y|^2) = 9 |X + Y|^2 + 3 |X - Y|^2`` -- a sum of squares of affine
functions of the handle parameters, so the problem is DCP without any PSD check:

* single k (the paper): ``X + Y = k (V1 - V0)``, ``X - Y = 2D - 3k (V0 + V1)``, ``k >= k_min``;
* two handles (not in the paper): ``A = P0 + kA V0``, ``B = P3 - kB V1``,
  ``X + Y = kB V1 - kA V0``, ``X - Y = 2D - 3 (kA V0 + kB V1)``, ``kA, kB >= k_min`` and an
  optional upper bound.

Why a QP when eq. (3) exists: it is the independent check of the closed form, and the two-k
generalization (with bounds) has no one-line formula once a bound is active.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np


@dataclass(frozen=True)
class QPResult:
    """Handle parameters from the QP. ``k`` has 1 entry (single) or 2 (kA, kB)."""

    status: str
    k: np.ndarray
    J: float
    solve_time_s: float
    stats: dict = field(default_factory=dict)


@lru_cache(maxsize=8)
def _problem(d: int, two: bool, bounded: bool):
    import cvxpy as cp

    D = cp.Parameter(d)
    V0 = cp.Parameter(d)
    V1 = cp.Parameter(d)
    kmin = cp.Parameter()
    kmax = cp.Parameter() if bounded else None
    if two:
        k = cp.Variable(2)
        s = k[1] * V1 - k[0] * V0
        dif = 2 * D - 3 * (k[0] * V0 + k[1] * V1)
    else:
        k = cp.Variable(1)
        s = k[0] * (V1 - V0)
        dif = 2 * D - 3 * k[0] * (V0 + V1)
    cons = [k >= kmin] + ([k <= kmax] if bounded else [])
    prob = cp.Problem(cp.Minimize(9 * cp.sum_squares(s) + 3 * cp.sum_squares(dif)), cons)
    return prob, k, (D, V0, V1, kmin, kmax)


def solve_k_qp(p0, p1, v0, v1, k_min: float, two: bool = False,
               k_max: float | None = None) -> QPResult:
    """Minimize the bending energy over k (or kA, kB) with Clarabel.

    Parameters
    ----------
    p0, p1, v0, v1 : array, shape (d,)
    k_min : float
        Lower bound on every handle parameter (eq. 5).
    two : bool
        Separate kA and kB.
    k_max : float, optional
        Upper bound on every handle parameter.
    """
    import cvxpy as cp

    p0, p1, v0, v1 = (np.asarray(x, float) for x in (p0, p1, v0, v1))
    def setup(build):
        prob, k, (D, V0, V1, kmin, kmax) = build(p0.size, bool(two), k_max is not None)
        D.value, V0.value, V1.value, kmin.value = p1 - p0, v0, v1, float(k_min)
        if kmax is not None:
            kmax.value = float(k_max)
        return prob, k

    prob, k = setup(_problem)
    # Why a second try: Clarabel sometimes cannot reach 1e-12 and then reports a failure (found by
    # the property test: p0 = (-1, 0, 0), p1 = v0 = (-0.6875, 0.75, 0), v1 = (0.41015625, 0, 0),
    # k_min = 0.96875, two handles); its default tolerances (1e-8) solve those. Why a third, on
    # a problem built afresh: the property test found a draw (p0 = (0, 1, -0.5), p1 = (0, 0, -1),
    # v0 = (0, 0.25, -0.25), v1 = (0, 0.25, 0), k_min = 0.0625, two handles) that both tries on the
    # cached problem failed after earlier solves, and that a fresh problem solves
    for tol in (1e-12, None, "fresh"):
        if tol == "fresh":
            prob, k = setup(_problem.__wrapped__)
        try:
            prob.solve(solver=cp.CLARABEL, **({"tol_gap_abs": tol, "tol_gap_rel": tol, "tol_feas": tol}
                                             if isinstance(tol, float) else {}))
            break
        except cp.error.SolverError:
            if tol == "fresh":
                return QPResult("solver_failed", np.full(2 if two else 1, np.nan), float("nan"), 0.0,
                                {"solver": "clarabel", "iterations": None})
    st = prob.solver_stats
    stats = {"solver": "clarabel", "iterations": getattr(st, "num_iters", None)}
    kval = np.atleast_1d(np.asarray(k.value, float)) if k.value is not None else np.full(2 if two else 1, np.nan)
    return QPResult(str(prob.status), kval, float(prob.value) if prob.value is not None else float("nan"),
                    float(st.solve_time or 0.0), stats)
