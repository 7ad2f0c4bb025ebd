"""Limits that hold by construction for ``waypoints_ipopt``: Bernstein control-point bounds.

Same representation and variables as :mod:`.ipopt` (piecewise odd-degree
polynomials in normalized time u, free piece durations ``T`` and free knot states), but each
limit is imposed on the Bernstein control points of the piece's k-th derivative on ``S`` equal
sub-intervals of [0, 1] instead of on grid points. By the convex-hull property a polynomial lies
between the smallest and largest of its Bernstein control points, so bounding them bounds the
polynomial at EVERY instant: one IPOPT solve, no refinement. The control points of a fixed
sub-interval are a constant linear map of the monomial coefficients, hence of the normalized
boundary data ``rhs``; in physical units the k-th derivative is ``y^(k)(u) / T^k``, so every
rate limit is the pair of rows ``C_k rhs - L T^k <= 0 <= C_k rhs + L T^k`` (polynomial in T and
the knot states; ``L`` is a parameter, so nothing is rebuilt for new limits). Position rows are
linear with numeric bounds.
Why not the single two-sided row ``-L <= C_k rhs / T^k <= L`` (half the rows, numeric bounds):
measured on the W = 20 bench problem (seed 7), the ``1/T^k`` terms made IPOPT wander (the
barrier first pushed the durations up by 30 %, then infeasibilities of 1e2): 300 iterations
without convergence, vs 83 iterations and certified with the pair of polynomial rows.

The bound is conservative (control points overestimate the peak; ``S = 2`` costs ~0.4-2 % of
duration, ``S = 1`` ~1-6 %, measured in the issue) and the exact root-based certificate runs
afterwards, independently of it. The program is a plain CasADi SX ``nlpsol`` built once per
structure; a new problem only changes the parameter vector and the numeric bounds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...backends import (
    IPOPT_DEFAULTS,
    BoundedCache,
    Deadline,
    case_ipopt_options,
    from_cache,
    ipopt_status,
)
from ...curves.bernstein import bernstein_matrix
from ...curves.piecewise import waypoint_polynomial
from ...curves.polynomial import _normalized_inverse, min_time_rest_to_rest
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits, verify
from .polish import control_maps, polish_states

BACKOFF = 1e-7  # relative, position rows and knot bounds: solver tolerances never cross a limit
# relative, rate rows: their slack is in units of L T^k (small for short pieces) while IPOPT's
# tolerances are absolute, so the margin is larger there
# (1e-6 left a 2.4e-7 excess of a jerk limit at W = 100 where a piece had shrunk to 6 % of its
# warm-start duration: measured; 1e-5 costs at most 1e-5 of the duration)
BACKOFF_MUL = 1e-5


def control_point_peaks(traj: Trajectory, subdivisions: int, max_order: int = 3) -> dict[int, np.ndarray]:
    """Per order k, the largest |control point| of each joint's k-th derivative (physical units).

    An upper bound of the exact peak by the convex-hull property (used by the warm start and by
    the property test that checks the bound against :func:`optitraj.verify.exact_peaks`).
    """
    h = traj.durations
    D = traj.coeffs.shape[2] - 1
    cu = traj.coeffs * h[:, None, None] ** np.arange(D + 1)[None, None, :]  # normalized u
    out = {}
    for k in range(max_order + 1):
        if k > D:
            out[k] = np.zeros(traj.n_joints)
            continue
        C = bernstein_matrix(D, k, subdivisions)
        ctrl = np.einsum("rp,snp->snr", C, cu) / h[:, None, None] ** k
        out[k] = np.abs(ctrl).max(axis=(0, 2))
    return out


def _gram(degree: int, order: int) -> np.ndarray:
    """G[p, r] = int_0^1 (u^p)^(order) (u^r)^(order) du."""
    p = np.arange(degree + 1)
    c = np.ones(degree + 1)
    for k in range(order):
        c = c * np.maximum(p - k, 0)
    e = np.maximum(p - order, 0)
    G = np.outer(c, c) / (e[:, None] + e[None, :] + 1.0)
    G[(c[:, None] * c[None, :]) == 0] = 0.0
    return G


@dataclass
class _Program:
    solver: object
    g_kind: np.ndarray  # per constraint row: 0 position, 1 velocity, 2 acceleration, 3 jerk
    g_joint: np.ndarray
    g_sign: np.ndarray  # 0: numeric two-sided row; +1 / -1: row ctrl -/+ L T^k <= 0 / >= 0
    nx: int
    build_s: float


_CACHE: dict[tuple, _Program] = BoundedCache(16)  # (bounded: see BoundedCache)
# Why mumps_pivot_order 0 (AMD) instead of MUMPS's automatic choice: the same iterates, 2.2x less
# CPU per iteration at W = 20 and 1.8x at W = 50 (measured; the linear system is ~85 % of it).
# Why no MUMPS scaling, a smaller workspace, no residual check (issue 29, docs/dev/waypoints_history.md;
# on the bench family the same iterates and durations on 34 of 36 problems, +0.1 / +0.3 % on
# two): IPOPT spends 85-90 % of its time in the KKT solves (derivatives 3 %); MUMPS's
# permuting scaling (a weighted matching per factorization) and its default 1000 % workspace
# (page faults: 0.4 s of system time at W = 100) cost more than the factorization itself, and
# the residual check plus one iterative refinement per solve a further 10 %: CPU per solve
# 1.7-1.9x (W = 5-30) to 2.0-2.3x (W = 50, 100) less.
IPOPT_OPTIONS = {"ipopt.nlp_scaling_method": "none", "ipopt.mu_strategy": "adaptive", "ipopt.tol": 1e-8,
                 "ipopt.acceptable_tol": 1e-6, "ipopt.acceptable_iter": 5, "ipopt.mumps_pivot_order": 0,
                 "ipopt.mumps_permuting_scaling": 0, "ipopt.mumps_scaling": 0, "ipopt.mumps_mem_percent": 50,
                 "ipopt.fast_step_computation": "yes", "ipopt.min_refinement_steps": 0}
# ``accuracy: fast``: IPOPT only has to find near-optimal durations (the states then come from
# the LP of :mod:`.polish`), so it stops at a loose tolerance, or when the objective changed by
# less than 3e-4 (relative) over 2 iterations with the rest loosely met. Measured (W = 20, 50):
# 28-38 iterations instead of 47-121, durations 0.0-0.3 % longer than at tol 1e-8.
FAST_OPTIONS = {"ipopt.tol": 1e-3, "ipopt.constr_viol_tol": 1e-2, "ipopt.compl_inf_tol": 1e-2,
                "ipopt.acceptable_iter": 2, "ipopt.acceptable_tol": 1e-1, "ipopt.acceptable_constr_viol_tol": 1e-1,
                "ipopt.acceptable_dual_inf_tol": 1e10, "ipopt.acceptable_compl_inf_tol": 1e-1,
                "ipopt.acceptable_obj_change_tol": 3e-4}
# durations tried by the LP, as multiples of the NLP's (the first almost always answers)
POLISH_SCALES = (1.0, 1.001, 1.005)


def _build(n: int, M: int, pieces: int, degree: int, S: int, weighted: bool, has_pos: bool,
           has_jerk: bool, max_iter: int, extra: tuple = (), fast: bool = False) -> _Program:
    """The SX program for one structure. x = [T (K), free knot positions, free knot derivatives];
    p = [waypoints, start derivatives, end derivatives, jerk weight, rate limits (3, n) backed
    off, 1 / warm-start piece durations]. ``fast``: loose termination and no position rows (the
    LP of :mod:`.polish` imposes them; the free knot positions keep their bounds)."""
    import casadi as ca

    t0 = time.perf_counter()
    m = (degree - 1) // 2
    K = M * pieces
    nq, nd = M * (pieces - 1), K - 1
    T = ca.SX.sym("T", K)
    Q = ca.SX.sym("qf", nq * n)
    Dv = ca.SX.sym("df", nd * m * n)
    qw = ca.SX.sym("q", (M + 1) * n)
    b0, b1 = ca.SX.sym("b0", m * n), ca.SX.sym("b1", m * n)
    w = ca.SX.sym("w")

    def row(vec, i, rows=1):  # block i of a flat vector as a (rows, n) matrix, row-major
        return ca.reshape(vec[i * rows * n:(i + 1) * rows * n], n, rows).T

    def knot_q(k):
        return row(qw, k // pieces) if k % pieces == 0 else row(Q, (k // pieces) * (pieces - 1) + k % pieces - 1)

    def knot_d(k):
        return row(b0, 0, m) if k == 0 else (row(b1, 0, m) if k == K else row(Dv, k - 1, m))

    Minv = _normalized_inverse(degree)
    # Why no position rows when fast: they are rarely active (position limits away from the
    # waypoints) and 20 % of the rows; the LP checks them for the NLP's durations and the chain
    # falls back to the full program if they bind (measured: 15 % less time per iteration)
    orders = [0] if has_pos and not fast else []
    orders += [1, 2] + ([3] if has_jerk else [])
    # (the end control points for k <= m are dropped there: they are knot states, bounded as
    # variables (interior knots) or checked as data (precheck), so the rows would be duplicates)
    maps = {k: ca.DM(C) for k, C in control_maps(degree, S, orders).items()}
    G3 = ca.DM(Minv.T @ _gram(degree, 3) @ Minv)
    g, kinds, joints, signs = [], [], [], []
    Lp = ca.SX.sym("L", 3, n)
    sc = ca.SX.sym("sc", K)  # 1 / warm-start piece durations
    jerk_sq = 0
    for i in range(K):
        Ti = T[i]
        d0, d1 = knot_d(i), knot_d(i + 1)
        rhs = ca.vertcat(knot_q(i), *[d0[k, :] * Ti ** (k + 1) for k in range(m)],
                         knot_q(i + 1), *[d1[k, :] * Ti ** (k + 1) for k in range(m)])
        for k in orders:
            ctrl = ca.mtimes(maps[k], rhs)  # (R, n)
            R = ctrl.shape[0]
            if k == 0:
                g.append(ca.vec(ctrl))
                kinds.append(np.full(R * n, k))
                joints.append(np.repeat(np.arange(n), R))
                signs.append(np.zeros(R * n))
            else:
                bound = ca.repmat(Lp[k - 1, :] * Ti ** k, R, 1)
                # Why the constant 1/T0^k: the rows then measure the limit in its own units for the
                # warm start's durations (IPOPT's tolerances are absolute); unscaled rows let a
                # piece shrink to ~1 ms and end 33 % above the jerk limit (measured, W = 20)
                g += [ca.vec(ctrl - bound) * sc[i] ** k, ca.vec(ctrl + bound) * sc[i] ** k]
                kinds += [np.full(R * n, k)] * 2
                joints += [np.repeat(np.arange(n), R)] * 2
                signs += [np.ones(R * n), -np.ones(R * n)]
        if weighted:
            jerk_sq = jerk_sq + ca.sum2(ca.sum1(rhs * ca.mtimes(G3, rhs))) / Ti ** 5
    f = ca.sum1(T) + (w * jerk_sq / n if weighted else 0)
    nlp = {"x": ca.vertcat(T, Q, Dv), "p": ca.vertcat(qw, b0, b1, w, ca.vec(Lp), sc), "f": f, "g": ca.vertcat(*g)}
    # Why these options (measured in issue 12): automatic gradient scaling off (the rows are in
    # physical units already), adaptive mu (monotone, also with mu_init 1e-3, was no better), an
    # iteration cap so a wandering solve hands over to the fallback chain instead of running on.
    # the case's solver_options / time_limit_s come last (``extra``: their sorted items)
    opts = {**IPOPT_DEFAULTS, **IPOPT_OPTIONS, **(FAST_OPTIONS if fast else {}), "ipopt.max_iter": int(max_iter),
            **dict(extra)}
    solver = ca.nlpsol("waypoints_bernstein", "ipopt", nlp, opts)
    return _Program(solver, np.concatenate(kinds), np.concatenate(joints), np.concatenate(signs),
                    K + nq * n + nd * m * n, time.perf_counter() - t0)


def chain_start(q: np.ndarray, lim: Limits, b0: np.ndarray, b1: np.ndarray, deg: int):
    """First guess of the chained warm start: per-segment rest-to-rest minimum times (+5 %),
    and the waypoint velocities / accelerations (rest inside, the case's states at the ends).

    Returns (segment durations (M,), velocities (M+1, n), accelerations (M+1, n)).
    """
    m = (deg - 1) // 2
    T0 = min_time_rest_to_rest(np.diff(q, axis=0), lim.velocity, lim.acceleration, lim.jerk, deg).max(axis=1)
    Vw, Aw = np.zeros_like(q), np.zeros_like(q)
    Vw[0], Vw[-1] = b0[0], b1[0]
    if m >= 2:
        Aw[0], Aw[-1] = b0[1], b1[1]
    return np.maximum(T0, 1e-2) * 1.05, Vw, Aw


def warm_start(case, lim: Limits, q: np.ndarray, b0: np.ndarray, b1: np.ndarray, S: int):
    """Chained minimum-time polynomials through the waypoints (rest at interior waypoints, the
    case's states at the ends), stretched until their control points satisfy the limits.

    Returns (segment durations, chain trajectory)."""
    deg = case.degree
    T_seg, Vw, Aw = chain_start(q, lim, b0, b1, deg)
    caps = {1: lim.velocity, 2: lim.acceleration, 3: lim.jerk}
    for _ in range(40):
        chain = waypoint_polynomial(np.concatenate([[0.0], np.cumsum(T_seg)]), q, deg, Vw, Aw)
        pk = control_point_peaks(chain, S * case.pieces_per_segment)
        ok = all(caps[k] is None or np.all(pk[k] <= caps[k] * (1 - 2 * BACKOFF)) for k in (1, 2, 3))
        if ok:
            break
        T_seg = T_seg * 1.1
    return T_seg, chain


def _row_bounds(P: _Program, lim: Limits, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Numeric row bounds (lbg, ubg) of program ``P`` and the half-widths (4, n) per order."""
    half, centre = np.zeros((4, n)), np.zeros((4, n))
    if lim.position is not None:
        centre[0] = lim.position.mean(axis=1)
        half[0] = np.diff(lim.position, axis=1)[:, 0] / 2
    half[1], half[2] = lim.velocity, lim.acceleration
    if lim.jerk is not None:
        half[3] = lim.jerk
    c_row = centre[P.g_kind, P.g_joint]
    h_row = half[P.g_kind, P.g_joint] * (1.0 - BACKOFF)
    lbg, ubg = c_row - h_row, c_row + h_row
    lbg[P.g_sign > 0], ubg[P.g_sign > 0] = -np.inf, 0.0
    lbg[P.g_sign < 0], ubg[P.g_sign < 0] = 0.0, np.inf
    return lbg, ubg, half


def _start_point(case, lim: Limits, q, b0, b1, S: int, nx: int):
    """Warm start x0 (nx,), variable bounds (lbx, ubx) and the warm start's piece durations (K,)."""
    n, pieces, m = q.shape[1], case.pieces_per_segment, (case.degree - 1) // 2
    K = (q.shape[0] - 1) * pieces
    back, inf = 1.0 - BACKOFF, np.inf
    T_seg, chain = warm_start(case, lim, q, b0, b1, S)
    Tp = np.repeat(T_seg / pieces, pieces)
    t_knots = np.concatenate([[0.0], np.cumsum(Tp)])
    free_q = [k for k in range(1, K) if k % pieces]
    x0_q = chain.sample(t_knots[free_q]).reshape(-1) if free_q else np.zeros(0)
    x0_d = np.stack([chain.sample(t_knots[1:-1], o) for o in range(1, m + 1)], axis=1).reshape(-1)
    x0 = np.concatenate([Tp, x0_q, x0_d])
    lbx, ubx = np.full(nx, -inf), np.full(nx, inf)
    # Why a floor of 5 % of the warm start's piece: a collapsing piece adds nothing to the motion
    # but makes its rows ill-scaled; a cap far above any sensible duration
    lbx[:K], ubx[:K] = 0.05 * Tp, 20.0 * Tp
    nq = len(free_q) * n
    if lim.position is not None and free_q:
        lbx[K:K + nq] = np.tile(lim.position[:, 0] * back, len(free_q))
        ubx[K:K + nq] = np.tile(lim.position[:, 1] * back, len(free_q))
    dcap = [lim.velocity, lim.acceleration, lim.jerk if lim.jerk is not None else np.full(n, inf)][:m]
    cap = np.tile(np.concatenate(dcap), K - 1) * back
    lbx[K + nq:], ubx[K + nq:] = -cap, cap
    return x0, lbx, ubx, Tp


def run_program(case, lim: Limits, q, b0, b1, S: int, fast: bool,
                deadline: Deadline | None = None) -> dict:
    """One IPOPT solve of the Bernstein program (built once per structure, cached); IPOPT's
    wall-time limit is the time left of ``deadline`` (the case's ``time_limit_s``).

    Returns a dict: T (K,), qf (free knot positions (F, n)), dv (knot derivatives
    (K - 1, m, n)), status (from IPOPT's return status), stats."""
    M, n = q.shape[0] - 1, q.shape[1]
    pieces, m = case.pieces_per_segment, (case.degree - 1) // 2
    K = M * pieces
    key = (n, M, pieces, case.degree, S, case.objective == "time_jerk", lim.position is not None,
           lim.jerk is not None, case.ipopt_max_iter,
           tuple(sorted(case_ipopt_options(case, deadline).items())), fast)
    P, cached = from_cache(_CACHE, key, lambda: _build(*key))
    lbg, ubg, half = _row_bounds(P, lim, n)
    x0, lbx, ubx, Tp = _start_point(case, lim, q, b0, b1, S, P.nx)
    p = np.concatenate([q.reshape(-1), b0.reshape(-1), b1.reshape(-1), [float(case.jerk_weight)],
                        (half[1:] * (1.0 - BACKOFF_MUL)).reshape(-1, order="F"), 1.0 / Tp])
    t0 = time.perf_counter()
    sol = P.solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    st = P.solver.stats()
    rs = st.get("return_status", "?")
    stats = {"bounds": f"bernstein S={S}" + (" fast" if fast else ""), "return_status": rs,
             "time_s": time.perf_counter() - t0,
             "iterations": int(st.get("iter_count", -1)), "build_s": 0.0 if cached else P.build_s,
             "cached_structure": cached, "constraints": int(P.g_kind.size), "variables": P.nx}
    x = np.asarray(sol["x"], float).reshape(-1)
    nq = (K - M) * n
    return {"T": x[:K], "qf": x[K:K + nq].reshape(-1, n), "dv": x[K + nq:].reshape(-1, m, n),
            "status": ipopt_status(rs), "stats": stats, "ok": bool(np.all(x[:K] > 0) and np.all(np.isfinite(x)))}


def finish(case, lim: Limits, q, b0, b1, S: int, sol: dict, polish: bool) -> dict:
    """The LP polish (``polish``: states for the durations ``sol["T"]``, tried at the
    ``POLISH_SCALES``), the trajectory and its exact check.

    Returns a dict: status, traj (or None), ver, stats (``sol["stats"]`` plus the polish)."""
    T, qf, dv, status, stats = sol["T"], sol["qf"], sol["dv"], sol["status"], dict(sol["stats"])
    deg, pieces = case.degree, case.pieces_per_segment
    K = T.size
    if polish and sol["ok"]:
        t1 = time.perf_counter()
        fixed = None
        for scale in POLISH_SCALES:
            fixed = polish_states(T * scale, q, b0, b1, lim, deg, pieces, S, qf, dv, BACKOFF, BACKOFF_MUL)
            if fixed is not None:
                T, (qf, dv) = T * scale, fixed
                break
        stats["polish"] = {"lp_s": time.perf_counter() - t1, "duration_scale": scale if fixed else None}
        stats["time_s"] += stats["polish"]["lp_s"]
        if fixed is None:
            status = Status.SOLVER_FAILED
            stats["return_status"] += "; LP: no states within the limits for these durations"
    knots_q, it = [], iter(qf)
    for k in range(K + 1):
        knots_q.append(q[k // pieces] if k % pieces == 0 else next(it))
    states = [b0] + list(dv) + [b1]
    traj = Trajectory(np.concatenate([[0.0], np.cumsum(T)]), piece_coeffs(T, states, np.array(knots_q), deg),
                      case.joint_names) if sol["ok"] else None
    ver = verify(traj, lim) if traj is not None else None
    return {"status": status, "traj": traj, "ver": ver, "stats": stats}


def solve_bernstein(case, lim: Limits, q, b0, b1, S: int, fast: bool | str = False,
                    deadline: Deadline | None = None) -> dict:
    """One solve with control-point bounds on S sub-intervals, then the exact check.

    ``fast``: the loose program of :func:`_build`, then the knot states for its durations by
    the LP of :func:`.polish.polish_states` (every Bernstein row, position rows included);
    ``"ipm"``: the same program solved by the banded interior-point method of :mod:`.ipm`
    instead of IPOPT, then the same LP.

    Returns a dict: status, traj (or None), ver, stats (return_status, iterations, time_s,
    build_s, cached)."""
    if fast == "ipm":
        from .ipm import failed, run_ipm

        K, n, m = (q.shape[0] - 1) * case.pieces_per_segment, q.shape[1], (case.degree - 1) // 2
        nx = K + (K - q.shape[0] + 1) * n + (K - 1) * m * n  # durations, free knot positions, derivatives
        try:
            sol = run_ipm(case, lim, q, b0, b1, S, _start_point(case, lim, q, b0, b1, S, nx), BACKOFF_MUL, deadline)
        except (ValueError, IndexError, ArithmeticError, np.linalg.LinAlgError) as e:  # IPOPT takes over
            sol = failed(S, f"{type(e).__name__}: {e}")
        return finish(case, lim, q, b0, b1, S, sol, polish=True)
    return finish(case, lim, q, b0, b1, S, run_program(case, lim, q, b0, b1, S, fast, deadline),
                  polish=fast)


def piece_coeffs(T: np.ndarray, states: list, knots_q: np.ndarray, degree: int) -> np.ndarray:
    """Local-time coefficients (K, n, degree+1) from durations, knot positions and knot
    derivatives (each (m, n))."""
    Minv = _normalized_inverse(degree)
    m = (degree - 1) // 2
    K, n = len(T), knots_q.shape[1]
    out = np.zeros((K, n, degree + 1))
    for s in range(K):
        Ts = T[s]
        rhs = np.vstack([knots_q[s]] + [states[s][k] * Ts ** (k + 1) for k in range(m)] +
                        [knots_q[s + 1]] + [states[s + 1][k] * Ts ** (k + 1) for k in range(m)])
        out[s] = (Minv @ rhs).T / Ts ** np.arange(degree + 1)[None, :]
    return out


def fallback_chain(case) -> list[tuple[int, bool | str] | str]:
    """The solves tried in order: (S, mode) pairs (mode ``"ipm"``, True: fast, False: full),
    then the grid method.

    ``accuracy: fast`` (min_time objective) first tries the loose program with the LP polish at
    S = subdivisions, solved by the banded interior-point method of :mod:`.ipm` (not when the
    case gives ``solver_options``: they are IPOPT's) and then by IPOPT, then the full program at
    S = subdivisions, ..., 1; ``tight`` only the full ones. Why the fast step is skipped for
    ``time_jerk``: the LP would change the jerk integral that the objective weighs."""
    fast = case.accuracy == "fast" and case.objective == "min_time"
    steps: list = [(case.subdivisions, True)] if fast else []
    if fast and not getattr(case, "solver_options", None):
        steps.insert(0, (case.subdivisions, "ipm"))
    return steps + [(S, False) for S in range(case.subdivisions, 0, -1)] + ["grid"]


def plan_bernstein(case, lim: Limits, q, b0, b1, deadline: Deadline | None = None
                   ) -> tuple[dict | None, list[dict], list[str]]:
    """Run the Bernstein part of the fallback chain.

    Returns (accepted attempt or None, stats of every attempt, one line per rejected attempt).
    An attempt is accepted when IPOPT converged (optimal or acceptable) and the exact check
    certifies it; a certified answer of a capped solve is kept as ``best`` for the caller.
    No attempt starts once ``deadline`` has passed (the last note is then its reason)."""
    attempts, notes = [], []
    best = None
    for S, fast in fallback_chain(case)[:-1]:
        if deadline is not None and deadline.passed:
            notes.append(deadline.reached())
            break
        r = solve_bernstein(case, lim, q, b0, b1, S, fast, deadline)
        attempts.append(r["stats"])
        cert = r["ver"] is not None and r["ver"].certified
        if r["status"].ok and cert:
            r["status"] = Status.OPTIMAL if r["status"] == Status.OPTIMAL else Status.FEASIBLE
            return r, attempts, notes
        solver = "interior point" if fast == "ipm" else "IPOPT"
        why = (f"{solver} {r['stats']['return_status']}" if not r["status"].ok else
               f"not certified (worst ratio {r['ver'].worst_ratio:.9g})" if r["ver"] else "no trajectory")
        notes.append(f"{r['stats']['bounds']}: {why}")
        if cert and (best is None or r["traj"].tf < best["traj"].tf):
            best = r
    return (None if best is None else {**best, "fallback_only": True}), attempts, notes
