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

Limits, default (``bounds: bernstein``, :mod:`.bernstein`): Bernstein control points of
every piece's derivatives bounded on S sub-intervals, so the limits hold by construction after
ONE solve; fallback chain S, ..., 1, then the grid method below (``bounds: grid``).

Semi-infinite constraints (``bounds: grid``): enforced on a grid inside IPOPT (with a relative back-off of 1e-7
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

from ...backends import IPOPT_DEFAULTS, ipopt_status
from ...curves.piecewise import waypoint_polynomial
from ...curves.polynomial import _normalized_inverse
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import Trajectory
from ...verify import verify
from .bernstein import _gram, chain_start, plan_bernstein

BACKOFF = 1e-7


def _basis(u: np.ndarray, degree: int, order: int) -> np.ndarray:
    """d^order/du^order of u^p, p = 0..degree, at points u: shape (len(u), degree+1)."""
    p = np.arange(degree + 1)
    coef = np.ones(degree + 1)
    for k in range(order):
        coef = coef * np.maximum(p - k, 0)
    powr = np.maximum(p - order, 0)
    return coef[None, :] * np.asarray(u, float)[:, None] ** powr[None, :]


@dataclass
class _Built:
    opti: object
    T: object          # (K,) piece durations
    qfree: list        # free knot positions (knots that are not waypoints), each (1, n)
    dfree: list        # free knot derivatives 1..m (interior knots), each (m, n)
    params: dict
    slots: object
    build_s: float


_CACHE: dict[tuple, _Built] = {}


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
    """The symbolic program for one structure; every numeric input is a parameter."""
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

    def knot_q(k):
        return P["q"][k // pieces, :] if k % pieces == 0 else qfree[(k // pieces) * (pieces - 1) + k % pieces - 1]

    def knot_d(k):
        return P["b0"] if k == 0 else (P["b1"] if k == K else dfree[k - 1])

    Minv = ca.DM(_normalized_inverse(degree))
    ug = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, grid))  # Chebyshev-Lobatto points, ends included
    A = {k: ca.DM(_basis(ug, degree, k) @ _normalized_inverse(degree)) for k in range(4)}
    G3 = ca.DM(_normalized_inverse(degree).T @ _gram(degree, 3) @ _normalized_inverse(degree))
    back = 1.0 - BACKOFF
    jerk_sq = 0
    for i in range(K):
        Ti = T[i]
        d0, d1 = knot_d(i), knot_d(i + 1)
        rows = [knot_q(i)] + [d0[k, :] * Ti ** (k + 1) for k in range(m)]
        rows += [knot_q(i + 1)] + [d1[k, :] * Ti ** (k + 1) for k in range(m)]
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
        for r in range(slots):  # refinement points: the same limits at u = U[i, r]
            u = U[i, r]
            for order, bound in bounds.items():
                y = ca.mtimes(ca.mtimes(_row(u, degree, order), Minv), rhs)
                opti.subject_to(opti.bounded(ca.vec(-bound), ca.vec(y), ca.vec(bound)))
            if has_pos:
                y = ca.mtimes(ca.mtimes(_row(u, degree, 0), Minv), rhs)
                opti.subject_to(opti.bounded(ca.vec(P["lo"]), ca.vec(y), ca.vec(P["hi"])))
        if weighted:
            jerk_sq = jerk_sq + ca.sum2(ca.sum1(rhs * ca.mtimes(G3, rhs))) / Ti**5
    # Implied bounds, stated explicitly: knot states are trajectory values, so they obey the
    # limits; without them IPOPT can run away along directions the T^k scaling hides
    # (observed on septic pieces from an infeasible start).
    for d in dfree:
        opti.subject_to(opti.bounded(-ca.vec(P["vmax"]), ca.vec(d[0, :]), ca.vec(P["vmax"])))
        if m >= 2:
            opti.subject_to(opti.bounded(-ca.vec(P["amax"]), ca.vec(d[1, :]), ca.vec(P["amax"])))
        if m >= 3 and has_jerk:
            opti.subject_to(opti.bounded(-ca.vec(P["jmax"]), ca.vec(d[2, :]), ca.vec(P["jmax"])))
    if has_pos:
        for qv in qfree:
            opti.subject_to(opti.bounded(ca.vec(P["lo"]), ca.vec(qv), ca.vec(P["hi"])))
    P["Tcap"] = opti.parameter(K)
    opti.subject_to(opti.bounded(1e-3, T, P["Tcap"]))
    opti.minimize(ca.sum1(T) + (P["w"] * jerk_sq / n if weighted else 0))
    # Why adaptive mu: with the default monotone strategy IPOPT stalls on these polynomial
    # limit constraints (measured: 500+ iterations vs ~30 on 7-joint cases).
    # Why expand: evaluating the expression graph as SX is several times faster than MX here.
    # tol 1e-8 / acceptable_iter 5: the optimum is reached to ~1e-9 and IPOPT can then wander
    # with tiny steps trying for the last digit (seen on septic and time+jerk cases).
    opti.solver("ipopt", {**IPOPT_DEFAULTS, "ipopt.mu_strategy": "adaptive", "expand": True,
                          "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6, "ipopt.acceptable_iter": 5})
    return _Built(opti, T, qfree, dfree, P, U, time.perf_counter() - t0)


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
            acc = case.boundary(f"{label}_acceleration")[j]
            if abs(acc) > lim.acceleration[j] * (1 + 1e-12):
                return (f"{label} acceleration of {names[j]} is {acc:.6g}, above its limit "
                        f"{lim.acceleration[j]:.6g}",
                        f"raise the acceleration limit of {names[j]} to {abs(acc):.6g}")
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
    uses_solver_options = True  # (the Bernstein solves; the grid fallback keeps its defaults)
    description = ("Piecewise quintic/septic, free durations and interior states, IPOPT with Bernstein "
                   "control-point limits (fallback: grid + exact refinement).")

    def plan(self, case) -> PlanOutput:
        lim = case.numeric_limits()
        pre = precheck(case)
        if pre:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=pre[0],
                              suggestion=pre[1])
        issue = case.position_issue()
        if issue:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=issue)
        if case.bounds == "grid":
            return self._plan_grid(case, lim)
        # Fallback chain (docs/waypoints.md): Bernstein bounds on S, S-1, ..., 1 sub-intervals,
        # then the grid + refinement method; every answer is certified exactly or says it is not.
        q = case.q()
        m = (case.degree - 1) // 2
        b0, b1 = np.zeros((m, q.shape[1])), np.zeros((m, q.shape[1]))
        b0[0], b1[0] = case.boundary("start_velocity"), case.boundary("end_velocity")
        if m >= 2:
            b0[1], b1[1] = case.boundary("start_acceleration"), case.boundary("end_acceleration")
        t0 = time.perf_counter()
        r, attempts, notes = plan_bernstein(case, lim, q, b0, b1)
        if r is None or r.get("fallback_only"):
            out = self._plan_grid(case, lim)
            out.solver_stats["fallback"] = notes + ["grid"]
            out.solver_stats["bernstein_attempts"] = attempts
            out.metrics["bounds"] = "grid (fallback)"
            grid_cert = out.trajectory is not None and verify(out.trajectory, lim).certified
            if r is None or (grid_cert and out.trajectory.tf <= r["traj"].tf):
                out.metrics["ipopt_iterations"] = (out.metrics.get("ipopt_iterations", 0)
                                                   + sum(a["iterations"] for a in attempts))
                return out
            notes = notes + ["grid: " + ("longer" if grid_cert else "not certified")]
        traj, pieces = r["traj"], case.pieces_per_segment
        t_way = traj.breaks[::pieces]
        stats = {"build_s": sum(a["build_s"] for a in attempts), "cached_structure": attempts[-1]["cached_structure"],
                 "solves": attempts, "refinements": 0, "fallback": notes,
                 "ipopt_options": {"nlp_scaling_method": "none", "mu_strategy": "adaptive",
                                   "max_iter": case.ipopt_max_iter},
                 "accuracy": case.accuracy if case.objective == "min_time" else "tight"}
        msg = "; ".join(notes)
        status = r["status"]
        if status == Status.FEASIBLE and r["stats"]["bounds"].endswith("fast"):
            msg = "; ".join(notes + ["accuracy fast: IPOPT stopped when the duration changed by < 0.03 % over 2 "
                                     "iterations (accuracy: tight solves to 1e-8)"])
        if r.get("fallback_only"):  # certified, but IPOPT did not converge: feasible, not optimal
            msg, status = msg + "; kept the certified point of a capped solve", Status.FEASIBLE
        return PlanOutput(
            status, traj, limits=lim, objective=float(traj.tf), solver="ipopt", message=msg,
            conditions=case.waypoint_conditions(t_way), continuity_order=m, solver_stats=stats,
            metrics={"segment_durations_s": np.diff(t_way), "degree": case.degree, "pieces_per_segment": pieces,
                     "bounds": r["stats"]["bounds"], "ipopt_iterations": sum(a["iterations"] for a in attempts),
                     "refinements": 0, "build_s": stats["build_s"], "constraints": r["stats"]["constraints"],
                     "solve_s": time.perf_counter() - t0 - stats["build_s"]},
        )

    def _plan_grid(self, case, lim) -> PlanOutput:
        """Grid points inside IPOPT + exact refinement (``bounds: grid``; last fallback)."""
        q = case.q()
        M, n = q.shape[0] - 1, q.shape[1]
        deg, pieces = case.degree, case.pieces_per_segment
        m = (deg - 1) // 2
        K = M * pieces
        grid, slots = case.grid, case.refine_slots
        weighted = case.objective == "time_jerk"
        has_pos, has_jerk = lim.position is not None, lim.jerk is not None
        key = (n, M, pieces, deg, grid, slots, weighted, has_pos, has_jerk)
        cached = key in _CACHE
        if not cached:
            _CACHE[key] = _build(*key)
        B = _CACHE[key]
        opti, P = B.opti, B.params
        b0, b1 = np.zeros((m, n)), np.zeros((m, n))
        b0[0], b1[0] = case.boundary("start_velocity"), case.boundary("end_velocity")
        if m >= 2:
            b0[1], b1[1] = case.boundary("start_acceleration"), case.boundary("end_acceleration")
        opti.set_value(P["q"], q)
        opti.set_value(P["b0"], b0)
        opti.set_value(P["b1"], b1)
        opti.set_value(P["w"], float(case.jerk_weight))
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
        U = np.full((K, slots), 0.5)
        opti.set_value(B.slots, U)
        # warm start: the chained minimum-time polynomials through the waypoints (rest at the
        # interior ones, the case's boundary states at the ends), stretched until they satisfy
        # the limits, then split into the pieces. Why consistent boundary states: an initial
        # point that violates them sends IPOPT far away (observed on septic pieces).
        T_seg, Vw, Aw = chain_start(q, lim, b0, b1, deg)
        for _ in range(30):
            chain = waypoint_polynomial(np.concatenate([[0.0], np.cumsum(T_seg)]), q, deg, Vw, Aw)
            if verify(chain, lim).certified:
                break
            T_seg = T_seg * 1.25
        t_knots = np.concatenate([[0.0], np.cumsum(np.repeat(T_seg / pieces, pieces))])

        def initial_guess():
            opti.set_initial(B.T, np.repeat(T_seg / pieces, pieces))
            for idx, var in enumerate(B.qfree):
                s_, p_ = divmod(idx, pieces - 1)
                opti.set_initial(var, chain.sample(np.array([t_knots[s_ * pieces + p_ + 1]]))[None, 0])
            for k, var in enumerate(B.dfree, start=1):
                opti.set_initial(var, np.stack([chain.sample(np.array([t_knots[k]]), o)[0]
                                                for o in range(1, m + 1)]))

        # a cap far above any sensible duration: 20x the stretched rest chain per piece
        opti.set_value(P["Tcap"], 20.0 * np.repeat(T_seg / pieces, pieces))
        initial_guess()
        stats = {"build_s": B.build_s if not cached else 0.0, "cached_structure": cached,
                 "solves": [], "refinements": 0, "ipopt_options": {"mu_strategy": "adaptive"}}
        status, traj, ver = Status.SOLVER_FAILED, None, None
        filled = np.zeros(K, dtype=int)
        best, polished = None, False
        for it in range(case.max_refinements + 1):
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
                if best is not None:  # a failed polish keeps the certified optimum
                    traj, ver = best
                    status = Status.OPTIMAL
                break
            Tsol = np.atleast_1d(np.asarray(getv(B.T), float)).reshape(K)
            knots_q = []
            for k in range(K + 1):
                if k % pieces == 0:
                    knots_q.append(q[k // pieces])
                else:
                    knots_q.append(np.asarray(getv(B.qfree[(k // pieces) * (pieces - 1) + k % pieces - 1]),
                                              float).reshape(n))
            states = [b0] + [np.asarray(getv(f), float).reshape(m, n) for f in B.dfree] + [b1]
            traj = Trajectory(np.concatenate([[0.0], np.cumsum(Tsol)]),
                              _coeffs(Tsol, states, np.array(knots_q), deg), case.joint_names)
            ver = verify(traj, lim)
            if ver.certified:
                shrunk = any(np.any(v < 1.0) for v in sigma.values())
                if best is not None and traj.tf >= best[0].tf:
                    traj, ver = best  # the polish did not help: keep the earlier optimum
                    break
                best = (traj, ver)
                if not shrunk or polished or it == case.max_refinements:
                    break
                # Polish: a shrunk limit costs optimality; the refinement points now cover the
                # critical instants, so retry with the true limits once and keep the better.
                polished = True
                for k in sigma:
                    sigma[k][:] = 1.0
                set_limits()
                initial_guess()
                continue
            if it == case.max_refinements:
                if best is not None:
                    traj, ver = best
                break
            stats["refinements"] += 1
            for v in ver.violations:  # write the violating instants into refinement slots
                i = int(traj.segment_index(np.array([v.time]))[0])
                u = (v.time - traj.breaks[i]) / traj.durations[i]
                # Why this slot choice: cycling through slots drops still-needed points and the
                # old violations come back; reuse the nearest point (the critical instant moved
                # a little), else a free slot, else the nearest one.
                dist = np.abs(U[i, : filled[i]] - u)
                if filled[i] and dist.min() < 0.02:
                    U[i, int(np.argmin(dist))] = u
                elif filled[i] < slots:
                    U[i, filled[i]] = u
                    filled[i] += 1
                else:
                    U[i, int(np.argmin(dist))] = u
                # Why only for small excesses: a refinement point at the violating instant is the
                # exact fix and costs no optimality; shrinking the limit by the excess is kept
                # for the last, second-order residues (or when the slots keep cycling). 'fast'
                # shrinks at once: the violations move between grid points from round to round
                # (~1e-3 each, measured), so the refinement points alone rarely converge.
                fast = case.refinement == "fast"
                if fast or v.ratio - 1.0 < 1e-5 or it >= case.max_refinements // 2:
                    sigma[v.quantity][case.joint_names.index(v.joint)] /= v.ratio * (1.0 + 1e-9)
            opti.set_value(B.slots, U)
            set_limits()
            # Why not the previous optimum: it sits on the active limits and violates the new
            # refinement point, an infeasible start IPOPT handles badly.
            initial_guess()
        if traj is None:
            return PlanOutput(status, None, limits=lim, solver="ipopt",
                              message=f"IPOPT: {stats['solves'][-1]['return_status']}", solver_stats=stats)
        msg = "" if ver.certified else "not certified after refinement"
        t_way = traj.breaks[::pieces]
        return PlanOutput(
            status, traj, limits=lim, objective=float(traj.tf), solver="ipopt", message=msg,
            conditions=case.waypoint_conditions(t_way), continuity_order=m, solver_stats=stats,
            metrics={"segment_durations_s": np.diff(t_way), "degree": deg, "pieces_per_segment": pieces,
                     "bounds": "grid", "ipopt_iterations": sum(s["iterations"] for s in stats["solves"]),
                     "refinements": stats["refinements"], "build_s": stats["build_s"],
                     "solve_s": sum(s["time_s"] for s in stats["solves"])},
        )
