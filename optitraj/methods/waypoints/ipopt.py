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

Semi-infinite constraints (``bounds: grid``, :mod:`.grid`): enforced on a grid inside IPOPT
(with a relative back-off of 1e-7 so solver tolerances never cross a limit), then the solution
is certified EXACTLY (roots of the next derivative); violating instants are written into
reserved refinement slots and IPOPT re-solves warm-started, until certified.

Warm start: the chained synchronized rest-to-rest minimum-time polynomials (always feasible).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ...backends import Deadline
from ...planners import Planner, PlanOutput, planner
from ...spec.numeric import bindable_limits
from ...status import Status
from ...verify import Limits, verify
from .bernstein import plan_bernstein
from .grid import boundary_states, plan_grid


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


def _program_limits(lim: Limits, q: np.ndarray) -> Limits:
    """The limits the programs are given: those that cannot bind lowered into range.

    Why: waypoints solved from poses (``from_poses``) are unknown to the loader's numeric
    contract; a jerk limit of 7.5e303 beside limits of order 1 kept IPOPT inside one iteration
    past its time limit (seen in the fuzz). See :func:`optitraj.spec.numeric.bindable_limits`.
    """
    # ratio 1e-3: a limit 1e3 x (velocity), 1e6 x, 1e9 x (jerk) what the motion's scale
    # needs; a motion through waypoints 1e-6 x its scale apart needs at most ~1e5 x in jerk
    v, a, j = bindable_limits(lim.velocity, lim.acceleration, lim.jerk, q, ratio=1e-3)
    return Limits(lim.position, v, a, j)


@planner("waypoints_ipopt", default_for=("waypoints_min_time",))
class WaypointsIpopt(Planner):
    kinds = ("waypoints_min_time",)
    # (the Bernstein IPOPT solves, which solver_options select over the interior point; the grid
    # fallback takes time_limit_s only)
    uses_solver_options = True
    description = ("Piecewise quintic/septic, free durations and interior states, Bernstein control-point "
                   "limits; a banded interior point (fast), IPOPT (fallback, tight; then grid + exact "
                   "refinement).")

    def plan(self, case) -> PlanOutput:
        lim = case.numeric_limits()
        out = self._plan(case, _program_limits(lim, case.q()))
        return replace(out, limits=lim)  # (certified against the case's own limits)

    def _plan(self, case, lim: Limits) -> PlanOutput:
        pre = precheck(case)
        if pre:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=pre[0],
                              suggestion=pre[1])
        issue = case.position_issue()
        if issue:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=issue)
        # the case's time_limit_s holds for the whole chain: IPOPT gets the time left of it,
        # and no solve (attempt, refinement, fallback) starts once it has passed
        deadline = Deadline(case.time_limit_s)
        if case.bounds == "grid":
            return plan_grid(case, lim, deadline)
        # Fallback chain (docs/waypoints.md): Bernstein bounds on S, S-1, ..., 1 sub-intervals,
        # then the grid + refinement method; every answer is certified exactly or says it is not.
        q = case.q()
        m = (case.degree - 1) // 2
        b0, b1 = boundary_states(case, m, q.shape[1])
        t0 = time.perf_counter()
        r, attempts, notes = plan_bernstein(case, lim, q, b0, b1, deadline)
        if deadline.passed and (r is None or r.get("fallback_only")):  # (no grid fallback)
            if not (notes and notes[-1].startswith("the time limit")):
                notes = notes + [deadline.reached()]
            if r is None:
                return PlanOutput(Status.TIME_LIMIT, None, limits=lim, solver="ipopt",
                                  message="; ".join(notes),
                                  solver_stats={"solves": attempts, "fallback": notes})
        elif r is None or r.get("fallback_only"):
            out = plan_grid(case, lim, deadline)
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
            status, traj, limits=lim, objective=float(traj.tf), message=msg,
            solver="banded interior point (optitraj)" if r["stats"]["bounds"].endswith("ipm") else "ipopt",
            conditions=case.waypoint_conditions(t_way), continuity_order=m, solver_stats=stats,
            metrics={"segment_durations_s": np.diff(t_way), "degree": case.degree, "pieces_per_segment": pieces,
                     "bounds": r["stats"]["bounds"], "ipopt_iterations": sum(a["iterations"] for a in attempts),
                     "refinements": 0, "build_s": stats["build_s"], "constraints": r["stats"]["constraints"],
                     "solve_s": time.perf_counter() - t0 - stats["build_s"]},
        )
