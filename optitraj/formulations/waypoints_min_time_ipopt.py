"""Minimum-time, jerk-limited motion through waypoints with full boundary states (CasADi/IPOPT).

Beyond the papers: pass exactly through every waypoint, start and end in arbitrary states,
respect position/velocity/acceleration/jerk limits per joint at every instant, as fast as
possible — or trade time for smoothness (``jerk_weight``).

Representation (docs/waypoints.md): piecewise odd-degree polynomials, one per segment, built in
normalized time from the states at the segment ends — quintic (C2: position, velocity,
acceleration continuous) or septic (C3, jerk too). The waypoint positions are fixed; the
segment durations ``T_s`` and the interior waypoint velocities/accelerations (and jerks for
septics) are the decision variables. In normalized time the k-th derivative is
``y^(k)(u) / T^k`` with ``y = A(u) [q0, T v0, T^2 a0, ..., q1, T v1, ...]``, so every limit
becomes a smooth polynomial inequality ``|y^(k)(u_g)| <= lim_k T^k`` at grid points ``u_g``.

Semi-infinite constraints: enforced on a grid inside IPOPT (with a relative back-off of 1e-7
so solver tolerances never cross a limit), then the solution is certified EXACTLY (roots of
the next derivative); violating instants are written into reserved refinement slots (grid
points that are parameters, so nothing is rebuilt) and IPOPT re-solves warm-started, until
certified. The symbolic problem is built once per structure (joints, segments, degree, grid,
objective) and cached; every solve only sets parameter values.

Warm start: the chained synchronized rest-to-rest minimum-time polynomials (always feasible).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
import numpy as np

from ..backends import IPOPT_DEFAULTS, ipopt_status
from ..curves.polynomial import _normalized_inverse, min_time_rest_to_rest
from ..status import Status
from ..trajectory import Trajectory
from ..verify import verify
from .base import Planner, PlanOutput, planner

BACKOFF = 1e-7


def _basis(u: np.ndarray, degree: int, order: int) -> np.ndarray:
    """d^order/du^order of u^p, p = 0..degree, at points u: shape (len(u), degree+1)."""
    p = np.arange(degree + 1)
    coef = np.ones(degree + 1)
    for k in range(order):
        coef = coef * np.maximum(p - k, 0)
    powr = np.maximum(p - order, 0)
    return coef[None, :] * np.asarray(u, float)[:, None] ** powr[None, :]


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
class _Built:
    opti: object
    T: object
    free: list
    params: dict
    slots: object
    build_s: float


_CACHE: dict[tuple, _Built] = {}


def _build(n: int, M: int, degree: int, grid: int, slots: int, weighted: bool,
           has_pos: bool, has_jerk: bool) -> _Built:
    import casadi as ca

    t0 = time.perf_counter()
    m = (degree - 1) // 2
    opti = ca.Opti()
    P = {"q": opti.parameter(M + 1, n), "b0": opti.parameter(m, n), "b1": opti.parameter(m, n),
         "vmax": opti.parameter(1, n), "amax": opti.parameter(1, n), "w": opti.parameter(),
         "jmax": opti.parameter(1, n), "lo": opti.parameter(1, n), "hi": opti.parameter(1, n)}
    T = opti.variable(M)
    free = [opti.variable(m, n) for _ in range(M - 1)]  # interior derivatives 1..m
    U = opti.parameter(M, slots)  # refinement slots (normalized times)
    Minv = _normalized_inverse(degree)
    ug = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, grid))  # Chebyshev-Lobatto points, ends included
    A = {k: _basis(ug, degree, k) @ Minv for k in range(4)}
    G3 = Minv.T @ _gram(degree, 3) @ Minv
    back = 1.0 - BACKOFF
    obj_time = ca.sum1(T)
    jerk_sq = 0
    for s in range(M):
        Ts = T[s]
        d0 = P["b0"] if s == 0 else free[s - 1]
        d1 = P["b1"] if s == M - 1 else free[s]
        rows = [P["q"][s, :]] + [d0[k, :] * Ts ** (k + 1) for k in range(m)]
        rows += [P["q"][s + 1, :]] + [d1[k, :] * Ts ** (k + 1) for k in range(m)]
        rhs = ca.vertcat(*rows)  # (2m+2, n)
        checks = [(A[1], P["vmax"] * Ts * back), (A[2], P["amax"] * Ts**2 * back)]
        if has_jerk:
            checks.append((A[3], P["jmax"] * Ts**3 * back))
        for Ak, bound in checks:
            y = ca.mtimes(ca.DM(Ak), rhs)
            B = ca.vec(ca.repmat(bound, Ak.shape[0], 1))
            # Why vec: CasADi reads an inequality between non-vector matrices as a matrix
            # (semidefinite) inequality; element-wise bounds need vectors.
            opti.subject_to(opti.bounded(-B, ca.vec(y), B))
        if has_pos:
            y0 = ca.mtimes(ca.DM(A[0][1:-1]), rhs)
            opti.subject_to(opti.bounded(ca.vec(ca.repmat(P["lo"], grid - 2, 1)), ca.vec(y0),
                                         ca.vec(ca.repmat(P["hi"], grid - 2, 1))))
        for r in range(slots):  # refinement points: same limits at u = U[s, r]
            u = U[s, r]
            pw = [u**p for p in range(degree + 1)]
            def row(order):
                c = []
                for p in range(degree + 1):
                    f = 1.0
                    for k in range(order):
                        f *= max(p - k, 0)
                    c.append(f * pw[max(p - order, 0)] if f else 0.0)
                return ca.horzcat(*c)
            for order, bound in ((1, P["vmax"] * Ts * back), (2, P["amax"] * Ts**2 * back)) + \
                    (((3, P["jmax"] * Ts**3 * back),) if has_jerk else ()):
                y = ca.mtimes(ca.mtimes(row(order), ca.DM(Minv)), rhs)
                opti.subject_to(opti.bounded(ca.vec(-bound), ca.vec(y), ca.vec(bound)))
            if has_pos:
                y = ca.mtimes(ca.mtimes(row(0), ca.DM(Minv)), rhs)
                opti.subject_to(opti.bounded(ca.vec(P["lo"]), ca.vec(y), ca.vec(P["hi"])))
        if weighted:
            jerk_sq = jerk_sq + ca.sum2(ca.sum1(rhs * ca.mtimes(ca.DM(G3), rhs))) / Ts**5
    opti.subject_to(T >= 1e-3)
    opti.minimize(obj_time + (P["w"] * jerk_sq / n if weighted else 0))
    # Why adaptive mu: with the default monotone strategy IPOPT stalls on these polynomial
    # limit constraints (measured: 500+ iterations vs ~30 on 7-joint cases).
    opti.solver("ipopt", {**IPOPT_DEFAULTS, "ipopt.mu_strategy": "adaptive"})
    return _Built(opti, T, free, P, U, time.perf_counter() - t0)


def precheck(case) -> tuple[str, str] | None:
    """Cheap necessary conditions; (reason, suggestion) when the case is surely infeasible."""
    lim = case.numeric_limits()
    q = case.q()
    names = case.joint_names
    for label, x, v, t_sign in (("start", q[0], case.boundary("start_velocity"), 1),
                                ("end", q[-1], case.boundary("end_velocity"), -1)):
        for j in range(q.shape[1]):
            if abs(v[j]) > lim.velocity[j] * (1 + 1e-12):
                return (f"{label} velocity of {names[j]} is {v[j]:.6g}, above its limit "
                        f"{lim.velocity[j]:.6g}", f"raise the velocity limit of {names[j]} to {abs(v[j]):.6g}")
            if lim.position is not None and v[j] != 0:
                # moving toward a bound (forward in time at the start, backward at the end)
                toward = np.sign(v[j]) * t_sign
                d = (lim.position[j, 1] - x[j]) if toward > 0 else (x[j] - lim.position[j, 0])
                stop = v[j] ** 2 / (2 * lim.acceleration[j])
                if stop > d + 1e-12:
                    bound = "upper" if toward > 0 else "lower"
                    return (f"position limit ({bound}) of {names[j]}: at the {label} it moves "
                            f"toward the limit at {abs(v[j]):.6g} and needs {stop:.6g} to stop "
                            f"(or to have come from inside) at the acceleration limit, but only "
                            f"{max(d, 0):.6g} is left; binding near t = {'0' if label == 'start' else 'T'}"
                            f"{' + ' if label == 'start' else ' - '}{abs(v[j]) / lim.acceleration[j]:.4g} s",
                            f"raise the acceleration limit of {names[j]} to {v[j] ** 2 / (2 * max(d, 1e-12)):.6g}, "
                            f"or move its {bound} position limit out by {stop - d:.6g}")
    return None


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


@planner("waypoints_ipopt", default_for=("waypoints_min_time",))
class WaypointsIpopt(Planner):
    kinds = ("waypoints_min_time",)
    description = "Piecewise quintic/septic, free durations and interior states, IPOPT + exact refinement."

    def plan(self, case) -> PlanOutput:
        lim = case.numeric_limits()
        pre = precheck(case)
        if pre:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=pre[0],
                              suggestion=pre[1])
        issue = case.position_issue()
        if issue:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=issue)
        q = case.q()
        M, n = q.shape[0] - 1, q.shape[1]
        deg = case.degree
        m = (deg - 1) // 2
        grid, slots = case.grid, case.refine_slots
        weighted = case.objective == "time_jerk"
        has_pos, has_jerk = lim.position is not None, lim.jerk is not None
        key = (n, M, deg, grid, slots, weighted, has_pos, has_jerk)
        cached = key in _CACHE
        if not cached:
            _CACHE[key] = _build(*key)
        B = _CACHE[key]
        opti, P = B.opti, B.params
        b0 = np.zeros((m, n))
        b1 = np.zeros((m, n))
        b0[0], b1[0] = case.boundary("start_velocity"), case.boundary("end_velocity")
        if m >= 2:
            b0[1], b1[1] = case.boundary("start_acceleration"), case.boundary("end_acceleration")
        opti.set_value(P["q"], q)
        opti.set_value(P["b0"], b0)
        opti.set_value(P["b1"], b1)
        # sigma: per quantity and joint, the fraction of the limit IPOPT is given; shrunk by the
        # certified excess when the exact check finds a violation between grid points
        sigma = {k: np.ones(n) for k in ("velocity", "acceleration", "jerk", "position")}

        def set_limits():
            opti.set_value(P["vmax"], (lim.velocity * sigma["velocity"])[None, :])
            opti.set_value(P["amax"], (lim.acceleration * sigma["acceleration"])[None, :])
            opti.set_value(P["jmax"], ((lim.jerk if has_jerk else np.ones(n)) * sigma["jerk"])[None, :])
            if has_pos:
                c, h = lim.position.mean(axis=1), np.diff(lim.position, axis=1)[:, 0] / 2
                opti.set_value(P["lo"], (c - h * sigma["position"])[None, :])
                opti.set_value(P["hi"], (c + h * sigma["position"])[None, :])
            else:
                opti.set_value(P["lo"], -np.ones((1, n)))
                opti.set_value(P["hi"], np.ones((1, n)))

        set_limits()
        opti.set_value(P["w"], float(case.jerk_weight))
        U = np.full((M, slots), 0.5)
        opti.set_value(B.slots, U)
        # warm start: chained rest-to-rest (feasible when the boundary states are at rest)
        T0 = min_time_rest_to_rest(np.diff(q, axis=0), lim.velocity, lim.acceleration, lim.jerk, deg).max(axis=1)
        v_scale = max(1.0, float(np.max(np.abs(b0[0]) / lim.velocity)), 1.0)
        T_init = np.maximum(T0, 1e-2) * v_scale * 1.2
        opti.set_initial(B.T, T_init)
        for f in B.free:
            opti.set_initial(f, np.zeros((m, n)))
        stats = {"build_s": B.build_s if not cached else 0.0, "cached_structure": cached,
                 "solves": [], "refinements": 0, "ipopt_options": {"mu_strategy": "adaptive"}}
        status, traj, ver = Status.SOLVER_FAILED, None, None
        rounds = case.max_refinements
        filled = np.zeros(M, dtype=int)
        for it in range(rounds + 1):
            t0 = time.perf_counter()
            try:
                sol = opti.solve()
                rs = sol.stats().get("return_status", "?")
                getv = sol.value
            except RuntimeError:
                rs = opti.stats().get("return_status", "?")
                getv = opti.debug.value
            stats["solves"].append({"return_status": rs, "time_s": time.perf_counter() - t0,
                                    "iterations": int(opti.stats().get("iter_count", -1))})
            status = ipopt_status(rs)
            if not status.ok:
                break
            Tsol = np.atleast_1d(np.asarray(getv(B.T), float)).reshape(M)
            states = [b0] + [np.asarray(getv(f), float).reshape(m, n) for f in B.free] + [b1]
            traj = Trajectory(np.concatenate([[0.0], np.cumsum(Tsol)]), _coeffs(Tsol, states, q, deg),
                              case.joint_names)
            ver = verify(traj, lim)
            if ver.certified or it == rounds:
                break
            stats["refinements"] += 1
            for v in ver.violations:  # write violating instants into free slots
                s = int(traj.segment_index(np.array([v.time]))[0])
                u = (v.time - traj.breaks[s]) / traj.durations[s]
                U[s, filled[s] % slots] = u
                filled[s] += 1
                j = case.joint_names.index(v.joint)
                sigma[v.quantity][j] /= v.ratio * (1.0 + 1e-9)
            opti.set_value(B.slots, U)
            set_limits()
            # Why not the previous optimum: it sits on the active limits and violates the new
            # refinement point, an infeasible start IPOPT handles badly; the stretched rest
            # chain is always strictly feasible.
            opti.set_initial(B.T, T_init)
            for f in B.free:
                opti.set_initial(f, np.zeros((m, n)))
        if traj is None:
            return PlanOutput(status, None, limits=lim, solver="ipopt",
                              message=f"IPOPT: {stats['solves'][-1]['return_status']}", solver_stats=stats)
        msg = "" if ver.certified else "not certified after refinement"
        times = traj.breaks
        return PlanOutput(
            status, traj, limits=lim, objective=float(times[-1]), solver="ipopt", message=msg,
            conditions=case.waypoint_conditions(times), continuity_order=m, solver_stats=stats,
            metrics={"segment_durations_s": np.diff(times), "degree": deg,
                     "ipopt_iterations": sum(s["iterations"] for s in stats["solves"]),
                     "refinements": stats["refinements"], "build_s": stats["build_s"],
                     "solve_s": sum(s["time_s"] for s in stats["solves"])},
        )
