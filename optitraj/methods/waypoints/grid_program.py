"""The symbolic program of ``bounds: grid`` (:mod:`.grid`): limits at Chebyshev-Lobatto grid
points of every piece and at refinement slots (parameters), built once per structure (joints,
segments, degree, grid, objective) and cached; every solve only sets parameter values.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...backends import IPOPT_DEFAULTS, BoundedCache, from_cache
from ...curves.polynomial import _normalized_inverse
from ...verify import Limits
from .bernstein import _gram

BACKOFF = 1e-7


def _basis(u: np.ndarray, degree: int, order: int) -> np.ndarray:
    """d^order/du^order of u^p, p = 0..degree, at points u: shape (len(u), degree+1)."""
    p = np.arange(degree + 1)
    coef = np.ones(degree + 1)
    for k in range(order):
        coef = coef * np.maximum(p - k, 0)
    powr = np.maximum(p - order, 0)
    return coef[None, :] * np.asarray(u, float)[:, None] ** powr[None, :]


GRID_OPTIONS = {**IPOPT_DEFAULTS, "ipopt.mu_strategy": "adaptive", "expand": True,
                "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6, "ipopt.acceptable_iter": 5}


@dataclass
class _Built:
    opti: object
    T: object          # (K,) piece durations
    qfree: list        # free knot positions (knots that are not waypoints), each (1, n)
    dfree: list        # free knot derivatives 1..m (interior knots), each (m, n)
    params: dict
    slots: object
    build_s: float
    wall_time: float | None = None  # IPOPT's wall-time limit its solver was set with


_CACHE: dict[tuple, _Built] = BoundedCache(4)  # (bounded: see BoundedCache)


def _row(u, degree: int, order: int):
    """CasADi row [d^order/du^order u^p]_p at a symbolic u."""
    import casadi as ca

    c = []
    for p in range(degree + 1):
        f = 1.0
        for k in range(order):
            f *= max(p - k, 0)
        c.append(f * u ** max(p - order, 0) if f else 0.0)
    return ca.horzcat(*c)


def _build(n: int, M: int, pieces: int, degree: int, grid: int, slots: int, weighted: bool,
           has_pos: bool, has_jerk: bool) -> _Built:
    """The symbolic program for one structure; every numeric input is a parameter.

    Parameters
    ----------
    n, M, pieces, degree : int
        Joints, segments, pieces per segment, odd polynomial degree.
    grid, slots : int
        Grid points and refinement slots per piece.
    weighted, has_pos, has_jerk : bool
        Time + jerk objective; position limits; jerk limits.

    Returns
    -------
    _Built
        The CasADi Opti problem, its variables and parameters, and its build time.
    """
    import casadi as ca

    t0 = time.perf_counter()
    m = (degree - 1) // 2
    K = M * pieces
    opti = ca.Opti()
    P = {"q": opti.parameter(M + 1, n), "b0": opti.parameter(m, n), "b1": opti.parameter(m, n),
         "vmax": opti.parameter(1, n), "amax": opti.parameter(1, n), "w": opti.parameter(),
         "jmax": opti.parameter(1, n), "lo": opti.parameter(1, n), "hi": opti.parameter(1, n)}
    T = opti.variable(K)
    qfree = [opti.variable(1, n) for _ in range(M * (pieces - 1))]
    dfree = [opti.variable(m, n) for _ in range(K - 1)]
    U = opti.parameter(K, slots)  # refinement slots (normalized times)
    jerk_sq = 0
    for i in range(K):
        knot_q = [P["q"][k // pieces, :] if k % pieces == 0 else
                  qfree[(k // pieces) * (pieces - 1) + k % pieces - 1] for k in (i, i + 1)]
        knot_d = [P["b0"] if k == 0 else (P["b1"] if k == K else dfree[k - 1]) for k in (i, i + 1)]
        jerk_sq = jerk_sq + _piece_rows(opti, P, U, i, T[i], knot_q, knot_d, degree, grid,
                                        weighted, has_pos, has_jerk)
    _knot_bounds(opti, P, qfree, dfree, m, has_pos, has_jerk)
    P["Tcap"] = opti.parameter(K)
    opti.subject_to(opti.bounded(1e-3, T, P["Tcap"]))
    opti.minimize(ca.sum1(T) + (P["w"] * jerk_sq / n if weighted else 0))
    # Why adaptive mu: with the default monotone strategy IPOPT stalls on these polynomial
    # limit constraints (measured: 500+ iterations vs ~30 on 7-joint cases).
    # Why expand: evaluating the expression graph as SX is several times faster than MX here.
    # tol 1e-8 / acceptable_iter 5: the optimum is reached to ~1e-9 and IPOPT can then wander
    # with tiny steps trying for the last digit (seen on septic and time+jerk cases).
    opti.solver("ipopt", GRID_OPTIONS)
    return _Built(opti, T, qfree, dfree, P, U, time.perf_counter() - t0)


def _piece_rows(opti, P: dict, U, i: int, Ti, knot_q: list, knot_d: list, degree: int, grid: int,
                weighted: bool, has_pos: bool, has_jerk: bool):
    """Add one piece's limit rows (grid points, then its refinement slots) to ``opti``.

    Parameters
    ----------
    opti : casadi.Opti
    P : dict
        The program's parameters (limits, waypoints, boundary states).
    U : casadi.MX
        The refinement slots (normalized times), a parameter (K, slots).
    i : int
        The piece.
    Ti : casadi.MX
        The piece's duration.
    knot_q, knot_d : list
        Position (1, n) and derivatives (m, n) at the piece's start and end knot.
    degree, grid : int
    weighted, has_pos, has_jerk : bool

    Returns
    -------
    The piece's jerk-squared term of the objective (0 when not ``weighted``).
    """
    import casadi as ca

    m = (degree - 1) // 2
    ug = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, grid))  # Chebyshev-Lobatto points, ends included
    A = {k: ca.DM(_basis(ug, degree, k) @ _normalized_inverse(degree)) for k in range(4)}
    back = 1.0 - BACKOFF
    (q0, q1), (d0, d1) = knot_q, knot_d
    rows = [q0] + [d0[k, :] * Ti ** (k + 1) for k in range(m)]
    rows += [q1] + [d1[k, :] * Ti ** (k + 1) for k in range(m)]
    rhs = ca.vertcat(*rows)  # (2m+2, n): boundary data in normalized time
    bounds = {1: P["vmax"] * Ti * back, 2: P["amax"] * Ti**2 * back}
    if has_jerk:
        bounds[3] = P["jmax"] * Ti**3 * back
    for order, bound in bounds.items():
        y = ca.mtimes(A[order], rhs)
        B = ca.vec(ca.repmat(bound, grid, 1))
        # Why vec: CasADi reads an inequality between non-vector matrices as a matrix
        # (semidefinite) inequality; element-wise bounds need vectors.
        opti.subject_to(opti.bounded(-B, ca.vec(y), B))
    if has_pos:
        y0 = ca.mtimes(A[0][1:-1, :], rhs)
        opti.subject_to(opti.bounded(ca.vec(ca.repmat(P["lo"], grid - 2, 1)), ca.vec(y0),
                                     ca.vec(ca.repmat(P["hi"], grid - 2, 1))))
    _slot_rows(opti, P, [U[i, r] for r in range(U.shape[1])], rhs, bounds, degree, has_pos)
    if not weighted:
        return 0
    G3 = ca.DM(_normalized_inverse(degree).T @ _gram(degree, 3) @ _normalized_inverse(degree))
    return ca.sum2(ca.sum1(rhs * ca.mtimes(G3, rhs))) / Ti**5


def _slot_rows(opti, P: dict, us: list, rhs, bounds: dict, degree: int, has_pos: bool) -> None:
    """Add one piece's limit rows at its refinement points ``us`` (symbolic normalized times):
    the rate ``bounds`` per order (``{order: bound (1, n)}``) and the position limits."""
    import casadi as ca

    Minv = ca.DM(_normalized_inverse(degree))
    for u in us:
        for order, bound in bounds.items():
            y = ca.mtimes(ca.mtimes(_row(u, degree, order), Minv), rhs)
            opti.subject_to(opti.bounded(ca.vec(-bound), ca.vec(y), ca.vec(bound)))
        if has_pos:
            y = ca.mtimes(ca.mtimes(_row(u, degree, 0), Minv), rhs)
            opti.subject_to(opti.bounded(ca.vec(P["lo"]), ca.vec(y), ca.vec(P["hi"])))


def _knot_bounds(opti, P: dict, qfree: list, dfree: list, m: int, has_pos: bool, has_jerk: bool) -> None:
    """Add the implied bounds of the free knot states to ``opti``.

    Why stated explicitly: knot states are trajectory values, so they obey the limits; without
    them IPOPT can run away along directions the T^k scaling hides (observed on septic pieces
    from an infeasible start).
    """
    import casadi as ca

    for d in dfree:
        opti.subject_to(opti.bounded(-ca.vec(P["vmax"]), ca.vec(d[0, :]), ca.vec(P["vmax"])))
        if m >= 2:
            opti.subject_to(opti.bounded(-ca.vec(P["amax"]), ca.vec(d[1, :]), ca.vec(P["amax"])))
        if m >= 3 and has_jerk:
            opti.subject_to(opti.bounded(-ca.vec(P["jmax"]), ca.vec(d[2, :]), ca.vec(P["jmax"])))
    if has_pos:
        for qv in qfree:
            opti.subject_to(opti.bounded(ca.vec(P["lo"]), ca.vec(qv), ca.vec(P["hi"])))


def program(key: tuple) -> tuple[_Built, bool]:
    """The program of one structure ``key`` (the arguments of :func:`_build`), from the cache
    when it was built before: (program, whether it was cached)."""
    return from_cache(_CACHE, key, lambda: _build(*key))


def set_wall_time(B: _Built, seconds: float | None) -> None:
    """IPOPT's wall-time limit of the next solves of ``B`` (None: no limit).

    Why re-set the solver: Opti's options are fixed when its solver is set; CasADi builds the
    solver at the next solve either way, so a new limit costs no extra build of the program.
    """
    if seconds == B.wall_time:
        return
    extra = {} if seconds is None else {"ipopt.max_wall_time": seconds}
    B.opti.solver("ipopt", {**GRID_OPTIONS, **extra})
    B.wall_time = seconds


def set_limits(opti, P: dict, lim: Limits, sigma: dict[str, np.ndarray]) -> None:
    """Set the limit parameters: per quantity and joint, the fraction ``sigma`` of the limit."""
    n = lim.velocity.size
    opti.set_value(P["vmax"], (lim.velocity * sigma["velocity"])[None, :])
    opti.set_value(P["amax"], (lim.acceleration * sigma["acceleration"])[None, :])
    opti.set_value(P["jmax"], ((lim.jerk if lim.jerk is not None else np.ones(n)) * sigma["jerk"])[None, :])
    if lim.position is not None:
        c, h = lim.position.mean(axis=1), np.diff(lim.position, axis=1)[:, 0] / 2
        opti.set_value(P["lo"], (c - h * sigma["position"])[None, :])
        opti.set_value(P["hi"], (c + h * sigma["position"])[None, :])
    else:
        opti.set_value(P["lo"], -np.ones((1, n)))
        opti.set_value(P["hi"], np.ones((1, n)))
