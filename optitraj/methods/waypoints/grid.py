"""``bounds: grid`` for ``waypoints_ipopt`` (and its last fallback): limits on grid points inside
IPOPT, then exact refinement.

Same representation and variables as :mod:`.ipopt` and :mod:`.bernstein`. Every limit is the
smooth polynomial inequality ``|y^(k)(u_g)| <= lim_k T^k`` at Chebyshev-Lobatto points ``u_g``
of each piece (relative back-off 1e-7, so solver tolerances never cross a limit). The solution
is certified EXACTLY (roots of the next derivative); violating instants are written into
reserved refinement slots (grid points that are parameters, so nothing is rebuilt) and IPOPT
re-solves from the warm start, until certified. The symbolic problem is built once per
structure (joints, segments, degree, grid, objective) and cached; every solve only sets
parameter values.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...backends import WALL_LIMITS, Deadline, ipopt_status
from ...curves.piecewise import waypoint_polynomial
from ...curves.polynomial import _normalized_inverse
from ...planners import PlanOutput
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits, Verification, verify
from .bernstein import chain_start
from .grid_program import _Built, program, set_limits, set_wall_time

QUANTITIES = ("velocity", "acceleration", "jerk", "position")


def _coeffs(sol_T, states, q, degree):
    """Local-time coefficients (M, n, degree+1) from durations and waypoint states."""
    Minv = _normalized_inverse(degree)
    m = (degree - 1) // 2
    M, n = q.shape[0] - 1, q.shape[1]
    out = np.zeros((M, n, degree + 1))
    for s in range(M):
        Ts = sol_T[s]
        rhs = np.vstack([q[s]] + [states[s][k] * Ts ** (k + 1) for k in range(m)] +
                        [q[s + 1]] + [states[s + 1][k] * Ts ** (k + 1) for k in range(m)])
        b = (Minv @ rhs).T
        out[s] = b / Ts ** np.arange(degree + 1)[None, :]
    return out


def boundary_states(case, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The case's start and end derivatives (velocity, acceleration, higher ones zero), (m, n) each."""
    b0, b1 = np.zeros((m, n)), np.zeros((m, n))
    b0[0], b1[0] = case.boundary("start_velocity"), case.boundary("end_velocity")
    if m >= 2:
        b0[1], b1[1] = case.boundary("start_acceleration"), case.boundary("end_acceleration")
    return b0, b1


@dataclass(frozen=True)
class _Start:
    """The warm start: chained minimum-time polynomials through the waypoints."""

    T_seg: np.ndarray      # (M,) segment durations
    chain: Trajectory      # the chained polynomials (certified or stretched 30 times)
    t_knots: np.ndarray    # (K+1,) knot times of the pieces


@dataclass(frozen=True)
class _Outcome:
    """What the refinement loop ends with."""

    status: Status
    traj: Trajectory | None
    ver: Verification | None
    solves: list
    refinements: int
    timed_out: bool = False  # the case's time_limit_s stopped the loop


def _warm_start(q: np.ndarray, lim: Limits, b0: np.ndarray, b1: np.ndarray, deg: int, pieces: int) -> _Start:
    """The chained minimum-time polynomials through the waypoints (rest at the interior ones,
    the case's boundary states at the ends), stretched until they satisfy the limits.

    Why consistent boundary states: an initial point that violates them sends IPOPT far away
    (observed on septic pieces).
    """
    T_seg, Vw, Aw = chain_start(q, lim, b0, b1, deg)
    for _ in range(30):
        chain = waypoint_polynomial(np.concatenate([[0.0], np.cumsum(T_seg)]), q, deg, Vw, Aw)
        if verify(chain, lim).certified:
            break
        T_seg = T_seg * 1.25
    t_knots = np.concatenate([[0.0], np.cumsum(np.repeat(T_seg / pieces, pieces))])
    return _Start(T_seg, chain, t_knots)


def _initial_guess(B: _Built, start: _Start, pieces: int, m: int) -> None:
    """Set IPOPT's initial point: the warm start split into the pieces."""
    opti = B.opti
    opti.set_initial(B.T, np.repeat(start.T_seg / pieces, pieces))
    for idx, var in enumerate(B.qfree):
        s_, p_ = divmod(idx, pieces - 1)
        opti.set_initial(var, start.chain.sample(np.array([start.t_knots[s_ * pieces + p_ + 1]]))[None, 0])
    for k, var in enumerate(B.dfree, start=1):
        opti.set_initial(var, np.stack([start.chain.sample(np.array([start.t_knots[k]]), o)[0]
                                        for o in range(1, m + 1)]))


def _solve_once(opti) -> tuple[str, object, dict]:
    """One IPOPT solve: (return status, value reader, the solve's record)."""
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
        rs = sol.stats().get("return_status", "?")
        getv = sol.value
    except RuntimeError:
        rs = opti.stats().get("return_status", "?")
        getv = opti.debug.value
    return rs, getv, {"return_status": rs, "time_s": time.perf_counter() - t0,
                      "iterations": int(opti.stats().get("iter_count", -1))}


def _read(getv, B: _Built, case, q: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> Trajectory:
    """The trajectory of a solution (``getv`` reads a variable's value)."""
    pieces, deg = case.pieces_per_segment, case.degree
    m, n = (deg - 1) // 2, q.shape[1]
    K = len(B.dfree) + 1
    Tsol = np.atleast_1d(np.asarray(getv(B.T), float)).reshape(K)
    knots_q = [q[k // pieces] if k % pieces == 0 else
               np.asarray(getv(B.qfree[(k // pieces) * (pieces - 1) + k % pieces - 1]), float).reshape(n)
               for k in range(K + 1)]
    states = [b0] + [np.asarray(getv(f), float).reshape(m, n) for f in B.dfree] + [b1]
    return Trajectory(np.concatenate([[0.0], np.cumsum(Tsol)]),
                      _coeffs(Tsol, states, np.array(knots_q), deg), case.joint_names)


def _refine(U: np.ndarray, filled: np.ndarray, sigma: dict, ver: Verification, traj: Trajectory, case,
            it: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """Write the violating instants into refinement slots and shrink the limits where due.

    Returns new arrays: (slots U (K, slots), slots filled per piece (K,), sigma per quantity).
    """
    U, filled = U.copy(), filled.copy()
    sigma = {k: v.copy() for k, v in sigma.items()}
    slots = U.shape[1]
    for v in ver.violations:
        i = int(traj.segment_index(np.array([v.time]))[0])
        u = (v.time - traj.breaks[i]) / traj.durations[i]
        # Why this slot choice: cycling through slots drops still-needed points and the old
        # violations come back; reuse the nearest point (the critical instant moved a little),
        # else a free slot, else the nearest one.
        dist = np.abs(U[i, : filled[i]] - u)
        if filled[i] and dist.min() < 0.02:
            U[i, int(np.argmin(dist))] = u
        elif filled[i] < slots:
            U[i, filled[i]] = u
            filled[i] += 1
        else:
            U[i, int(np.argmin(dist))] = u
        # Why only for small excesses: a refinement point at the violating instant is the exact
        # fix and costs no optimality; shrinking the limit by the excess is kept for the last,
        # second-order residues (or when the slots keep cycling). 'fast' shrinks at once: the
        # violations move between grid points from round to round (~1e-3 each, measured), so
        # the refinement points alone rarely converge.
        fast = case.refinement == "fast"
        if fast or v.ratio - 1.0 < 1e-5 or it >= case.max_refinements // 2:
            sigma[v.quantity][case.joint_names.index(v.joint)] /= v.ratio * (1.0 + 1e-9)
    return U, filled, sigma


def _refinement_loop(B: _Built, case, lim: Limits, q: np.ndarray, b0: np.ndarray, b1: np.ndarray,
                     start: _Start, deadline: Deadline) -> _Outcome:
    """Solve, certify, refine, re-solve until certified (or the rounds or the time run out).

    A certified answer found with shrunk limits is polished once: the refinement points now
    cover the critical instants, so IPOPT retries with the true limits and the better is kept.
    Every solve gets the time left of ``deadline`` as IPOPT's wall-time limit, and no solve
    starts once it has passed.
    """
    n, m, pieces = q.shape[1], (case.degree - 1) // 2, case.pieces_per_segment
    # sigma: per quantity and joint, the fraction of the limit IPOPT is given; shrunk by the
    # certified excess when the exact check finds a violation between grid points
    sigma = {k: np.ones(n) for k in QUANTITIES}
    U, filled = np.full(B.slots.shape, 0.5), np.zeros(B.slots.shape[0], dtype=int)
    solves, refinements, best, polished = [], 0, None, False
    status, traj, ver = Status.SOLVER_FAILED, None, None
    set_limits(B.opti, B.params, lim, sigma)
    B.opti.set_value(B.slots, U)
    _initial_guess(B, start, pieces, m)
    for it in range(case.max_refinements + 1):
        if deadline.passed:
            if best is not None:  # (certified, the polish cut short)
                (traj, ver), status = best, Status.FEASIBLE
            else:
                status = Status.TIME_LIMIT
            return _Outcome(status, traj, ver, solves, refinements, timed_out=True)
        set_wall_time(B, deadline.wall_time(B.wall_time))
        rs, getv, record = _solve_once(B.opti)
        solves.append(record)
        status = ipopt_status(rs)
        if not status.ok:
            if best is not None:  # a failed polish keeps the certified optimum
                (traj, ver), status = best, Status.OPTIMAL
            break
        traj = _read(getv, B, case, q, b0, b1)
        ver = verify(traj, lim)
        if ver.certified:
            if best is not None and traj.tf >= best[0].tf:
                traj, ver = best  # the polish did not help: keep the earlier optimum
                break
            best = (traj, ver)
            if not any(np.any(v < 1.0) for v in sigma.values()) or polished or it == case.max_refinements:
                break
            polished, sigma = True, {k: np.ones(n) for k in QUANTITIES}
        elif it == case.max_refinements:
            if best is not None:
                traj, ver = best
            break
        else:
            refinements += 1
            U, filled, sigma = _refine(U, filled, sigma, ver, traj, case, it)
            B.opti.set_value(B.slots, U)
        set_limits(B.opti, B.params, lim, sigma)
        # Why not the previous optimum: it sits on the active limits and violates the new
        # refinement point, an infeasible start IPOPT handles badly.
        _initial_guess(B, start, pieces, m)
    return _Outcome(status, traj, ver, solves, refinements)


def plan_grid(case, lim: Limits, deadline: Deadline | None = None) -> PlanOutput:
    """Grid points inside IPOPT + exact refinement (``bounds: grid``; the last fallback).

    Parameters
    ----------
    case : WaypointsCase
    lim : Limits
        The case's numeric limits.
    deadline : Deadline, optional
        The clock of the case's ``time_limit_s`` (default: started now).

    Returns
    -------
    PlanOutput
    """
    q = case.q()
    M, n = q.shape[0] - 1, q.shape[1]
    deg, pieces = case.degree, case.pieces_per_segment
    m = (deg - 1) // 2
    key = (n, M, pieces, deg, case.grid, case.refine_slots, case.objective == "time_jerk",
           lim.position is not None, lim.jerk is not None)
    B, cached = program(key)
    b0, b1 = boundary_states(case, m, n)
    for name, value in (("q", q), ("b0", b0), ("b1", b1), ("w", float(case.jerk_weight))):
        B.opti.set_value(B.params[name], value)
    start = _warm_start(q, lim, b0, b1, deg, pieces)
    # a cap far above any sensible duration: 20x the stretched rest chain per piece
    B.opti.set_value(B.params["Tcap"], 20.0 * np.repeat(start.T_seg / pieces, pieces))
    deadline = Deadline(case.time_limit_s) if deadline is None else deadline
    out = _refinement_loop(B, case, lim, q, b0, b1, start, deadline)
    stats = {"build_s": B.build_s if not cached else 0.0, "cached_structure": cached,
             "solves": out.solves, "refinements": out.refinements, "ipopt_options": {"mu_strategy": "adaptive"}}
    timed = out.timed_out or bool(out.solves) and out.solves[-1]["return_status"] in WALL_LIMITS
    if out.traj is None:
        why = deadline.reached() if timed else f"IPOPT: {out.solves[-1]['return_status']}"
        return PlanOutput(out.status, None, limits=lim, solver="ipopt", message=why,
                          solver_stats=stats)
    t_way = out.traj.breaks[::pieces]
    msg = "" if out.ver.certified else "not certified after refinement"
    if timed:
        msg = (f"certified; the refinement was cut short: {deadline.reached()}"
               if out.status.ok else deadline.reached())
    return PlanOutput(
        out.status, out.traj, limits=lim, objective=float(out.traj.tf), solver="ipopt",
        message=msg,
        conditions=case.waypoint_conditions(t_way), continuity_order=m, solver_stats=stats,
        metrics={"segment_durations_s": np.diff(t_way), "degree": deg, "pieces_per_segment": pieces,
                 "bounds": "grid", "ipopt_iterations": sum(s["iterations"] for s in out.solves),
                 "refinements": out.refinements, "build_s": stats["build_s"],
                 "solve_s": sum(s["time_s"] for s in out.solves)})
