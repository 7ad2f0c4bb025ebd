"""``path_topp``: time-optimal following of a fixed path, certified exactly, optional jerk limit.

Without a jerk limit: :mod:`.topp` (TOPP-RA's problem with the limits collocated inside every
grid interval, backed off by measured excess until the exact check passes). With a jerk limit:
:mod:`.jerk` (CasADi/IPOPT in time, warm-started from the no-jerk law). Both return
``q(t) = p(s(t))`` as an exact piecewise polynomial, so :func:`optitraj.solve` certifies it
exactly; the path deviation is zero by construction (reported in ``metrics.path_deviation``,
with the check that every time piece's ``s(t)`` stays inside its path piece).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ...extrema_kernel import piece_extrema
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits
from .cases import GeometricPath
from .jerk import solve_jerk
from .topp import time_optimal


def law_stays_on_path(path: GeometricPath, breaks: np.ndarray, law: np.ndarray) -> float:
    """Largest excursion of ``s(t)`` outside the path piece its time piece uses (0 = none).

    ``law`` (P, d+1) ascending coefficients in local time; exact extrema of each polynomial.
    """
    k = path.knots
    seg = np.clip(np.searchsorted(k, law[:, 0], side="right") - 1, 0, k.size - 2)
    vmin, _, vmax, _ = piece_extrema(law[:, None, :], np.diff(breaks), 0)
    worst = max(float(np.max(k[seg] - vmin[0, :, 0])), float(np.max(vmax[0, :, 0] - k[seg + 1])))
    return max(worst, 0.0)


@planner("path_topp", default_for=("path_min_time",))
class PathTopp(Planner):
    kinds = ("path_min_time",)
    uses_solver_options = True  # by the jerk-limited NLP (see plan: the no-jerk law says not)
    description = ("Time-optimal following of a fixed path (TOPP-RA's problem), exact certificate, "
                   "optional jerk limit (fatrop/IPOPT NLP).")

    def accepts(self, case) -> str | None:
        return super().accepts(case)

    def plan(self, case) -> PlanOutput:
        """The law of :meth:`_plan`; ``solver_stats["compute_s"]`` is the whole planner, every
        stage (the stages' own times: ``topp_compute_s``, ``jerk_compute_s``)."""
        t0 = time.perf_counter()
        out = self._plan(case)
        return replace(out, solver_stats={**out.solver_stats, "compute_s": time.perf_counter() - t0})

    def _plan(self, case) -> PlanOutput:
        lim = case.numeric_limits()
        issue = case.path_issue()
        if issue:
            return PlanOutput(Status.INFEASIBLE, None, lim, message=issue)
        path = case.path()
        names = case.joint_names
        sd0, sd1 = case.start_path_velocity, case.end_path_velocity
        va = Limits(None, lim.velocity, lim.acceleration)
        tl = case.torque_limits()
        torque = None if tl is None else (case.dynamics(), tl, case.torque_check_resolution_s)
        traj, info = time_optimal(path, va, sd0, sd1, case.grid_per_segment, case.max_backoff, names,
                                  torque, warm_start=lim.jerk is not None)
        if traj is None:
            return PlanOutput(Status.INFEASIBLE, None, lim, solver="toppra-reachability",
                              message="no time law reaches the end: the boundary path speeds are "
                              "not reachable under the limits")
        stats = {"topp_compute_s": info["compute_s"], "rounds": info["rounds"]}
        metrics = {"path_deviation": 0.0, "grid_points": info["grid_points"],
                   "no_jerk_duration_s": traj.duration, "backoff": info["backoff"],
                   "no_jerk_time_stretch": info.get("time_stretch", 1.0),
                   "path_deviation_note": "zero by construction: q(t) = p(s(t)) exactly"}
        metrics.update(case.limit_sources() or {})  # a URDF robot: which limit came from where
        if torque is not None:
            metrics.update(torque_ratio_sampled=info.get("torque_ratio"),
                           limits_checked={"velocity": "exact", "acceleration": "exact",
                                           "position": "exact", "torque": "sampled, every "
                                           f"{case.torque_check_resolution_s:g} s at most"})
        solver = "toppra-reachability (collocated limits)"
        law = info["s_law"]
        if lim.jerk is not None:
            resolves = case.jerk_resolves
            if resolves is None:
                resolves = 1 if sd0 == 0 and sd1 == 0 else 2
            jt, jinfo = solve_jerk(path, lim, sd0, sd1, case.pieces_per_segment,
                                   (info["grid"], info["sd"]), resolves, names, torque,
                                   backend=case.jerk_nlp_solver, rows=case.jerk_constraints,
                                   options=case.solver_options, time_limit_s=case.time_limit_s)
            stats.update(jerk_compute_s=jinfo["compute_s"], jerk_rounds=jinfo["rounds"],
                         ipopt_iterations=jinfo["ipopt_iterations"],
                         ipopt_status=jinfo.get("ipopt_status", ""),
                         nlp_solver=jinfo.get("nlp_solver", ""), exact_repair=jinfo.get("repair"))
            stats["jerk_constraints"] = jinfo["rows"]
            stats["jerk_round_solvers"] = jinfo.get("round_solvers", [])  # "nlp" / "lp" per round
            if jinfo.get("lp_steps"):
                stats["jerk_lp_steps"] = jinfo["lp_steps"]
            if "fallback" in jinfo:
                stats["nlp_fallback"] = jinfo["fallback"]
            if "bernstein_rescue" in jinfo:
                stats["bernstein_rescue"] = jinfo["bernstein_rescue"]
            if jt is None and jinfo.get("option_error"):
                return PlanOutput(Status.INVALID, None, lim, solver=jinfo.get("nlp_solver", ""),
                                  message=f"solver_options: {jinfo.get('nlp_solver', '')} rejected an "
                                  f"option: {jinfo.get('ipopt_status', '')}", solver_stats=stats)
            if jt is None and "WallTime" in str(jinfo.get("ipopt_status", "")):
                return PlanOutput(Status.TIME_LIMIT, None, lim, solver="ipopt", solver_stats=stats,
                                  message=f"time_limit_s: IPOPT stopped at {case.time_limit_s:g} s")
            if jt is None:
                return PlanOutput(Status.SOLVER_FAILED, None, lim, solver=jinfo.get("nlp_solver", "ipopt"),
                                  message=f"jerk-limited law: {jinfo.get('nlp_solver', 'ipopt')} "
                                  f"{jinfo.get('ipopt_status', '')}",
                                  metrics=metrics, solver_stats=stats)
            traj, law = jt, jinfo["s_law"]
            lp = " + LP steps (HiGHS)" if "lp" in jinfo.get("round_solvers", []) else ""
            solver = f"{jinfo['nlp_solver']}{lp} (after toppra-reachability warm start)"
            metrics.update(jerk_backoff=jinfo["backoff"], time_pieces=jinfo["pieces"],
                           time_stretch=jinfo.get("time_stretch", 1.0),
                           jerk_cost_vs_no_jerk=traj.duration / metrics["no_jerk_duration_s"])
            if "stretch_refused" in jinfo:
                metrics["time_stretch_refused"] = jinfo["stretch_refused"]
            if torque is not None:
                metrics["limits_checked"]["jerk"] = "exact"
        dev = law_stays_on_path(path, *law)
        metrics["s_outside_piece"] = dev
        if dev > 1e-12:
            metrics["path_deviation"] = None
            metrics["path_deviation_note"] = (f"s(t) leaves its path piece by {dev:.3g}: the "
                                              "extrapolated cubic is followed there")
        status = Status.OPTIMAL
        msg = ("time-optimal on the collocated discretization; limits hold in continuous time "
               "(exact check)" if lim.jerk is None else
               "locally optimal (interior-point NLP) jerk-limited law; limits hold in continuous time "
               "(exact check)")
        if torque is not None:
            msg += "; torque checked by sampled inverse dynamics"
        if lim.jerk is None and (case.solver_options or case.time_limit_s is not None):
            msg += ("; solver_options / time_limit_s not used: without a jerk limit the law is "
                    "TOPP-RA's reachability solve, which takes neither")
        elif lim.jerk is not None:
            if "time_limit" in jinfo:
                msg += f"; {jinfo['time_limit']}"
            if jinfo.get("bernstein_rescue") == "certified":
                msg += ("; the collocated law was not certified (moving end, no slow-down "
                        "possible): re-solved with the limits on Bernstein coefficients")
        return PlanOutput(status, traj, lim, objective=traj.duration, solver=solver, message=msg,
                          conditions=case.end_conditions(traj), continuity_order=1 if lim.jerk is None else 2,
                          metrics=metrics, solver_stats=stats,
                          artifacts={"time_law": Trajectory(law[0], law[1][:, None, :], ("s",))})
