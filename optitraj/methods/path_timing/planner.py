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

from ...extrema_kernel import COMPILED, piece_extrema
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits
from .cases import GeometricPath
from .jerk import solve_jerk, uses_ipm
from .topp import quadratic_excursion, time_optimal


def law_stays_on_path(path: GeometricPath, breaks: np.ndarray, law: np.ndarray) -> float:
    """Largest excursion of ``s(t)`` outside the path piece its time piece uses (0 = none).

    ``law`` (P, d+1) ascending coefficients in local time; exact extrema of each polynomial.
    """
    k = path.knots
    if COMPILED and law.shape[1] == 3:  # the no-jerk law: one compiled pass
        dev = quadratic_excursion(k, np.asarray(breaks, float), np.ascontiguousarray(law, float))
        if not np.isnan(dev):
            return float(dev)
    seg = np.clip(np.searchsorted(k, law[:, 0], side="right") - 1, 0, k.size - 2)
    h = np.diff(breaks)
    if law.shape[1] <= 3 and np.all(law[:, 1] >= 0) and np.all(law[:, 1] + 2 * law[:, 2] * h >= 0):
        # a quadratic s(t) whose speed s' (linear) is >= 0 at both ends is monotone on the
        # piece: its extrema are its end values
        lo, hi = law[:, 0], law[:, 0] + h * (law[:, 1] + h * law[:, 2])
    else:
        vmin, _, vmax, _ = piece_extrema(law[:, None, :], h, 0)
        lo, hi = vmin[0, :, 0], vmax[0, :, 0]
    worst = max(float(np.max(k[seg] - lo)), float(np.max(hi - k[seg + 1])))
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
        sd0, sd1 = case.start_path_velocity, case.end_path_velocity
        tl = case.torque_limits()
        torque = None if tl is None else (case.dynamics(), tl, case.torque_check_resolution_s)
        traj, info = time_optimal(path, lim, sd0, sd1,  # (it reads the velocity and acceleration)
                                  case.grid_per_segment, case.max_backoff, case.joint_names,
                                  torque, warm_start=lim.jerk is not None)
        if traj is None:
            return PlanOutput(Status.INFEASIBLE, None, lim, solver="toppra-reachability",
                              message="no time law reaches the end: the boundary path speeds are "
                              "not reachable under the limits")
        stats = {"topp_compute_s": info["compute_s"], "rounds": info["rounds"]}
        metrics = _no_jerk_metrics(case, traj, info, torque)
        solver, law, jinfo = "toppra-reachability (collocated limits)", info["s_law"], None
        if lim.jerk is not None:
            jt, jinfo = _jerk_law(case, path, lim, info, torque)
            stats.update(_jerk_stats(jinfo))
            if jt is None:
                return _jerk_failure(case, lim, jinfo, metrics, stats)
            traj, law = jt, jinfo["s_law"]
            lp = " + LP steps (HiGHS)" if "lp" in jinfo.get("round_solvers", []) else ""
            solver = f"{jinfo['nlp_solver']}{lp} (after toppra-reachability warm start)"
            metrics.update(_jerk_metrics(jinfo, traj, metrics["no_jerk_duration_s"]))
            if torque is not None:
                metrics["limits_checked"] = {**metrics["limits_checked"], "jerk": "exact"}
        metrics.update(_on_path(path, law))
        return PlanOutput(Status.OPTIMAL, traj, lim, objective=traj.duration, solver=solver,
                          message=_message(case, lim, torque is not None, jinfo),
                          conditions=case.end_conditions(traj), continuity_order=1 if lim.jerk is None else 2,
                          metrics=metrics, solver_stats=stats,
                          artifacts={"time_law": Trajectory(law[0], law[1][:, None, :], ("s",))})


def _no_jerk_metrics(case, traj: Trajectory, info: dict, torque) -> dict:
    """The metrics of the no-jerk law (kept when a jerk-limited law follows).

    Parameters
    ----------
    case : PathCase
    traj : Trajectory
        The no-jerk trajectory.
    info : dict
        What :func:`.topp.time_optimal` reports.
    torque : tuple or None
        (dynamics, torque limits, check resolution) when torque is limited.

    Returns
    -------
    dict
    """
    metrics = {"path_deviation": 0.0, "grid_points": info["grid_points"],
               "no_jerk_duration_s": traj.duration, "backoff": info["backoff"],
               "no_jerk_time_stretch": info.get("time_stretch", 1.0),
               "path_deviation_note": "zero by construction: q(t) = p(s(t)) exactly"}
    if torque is not None:
        metrics.update(torque_ratio_sampled=info.get("torque_ratio"),
                       limits_checked={"velocity": "exact", "acceleration": "exact",
                                       "position": "exact", "torque": "sampled, every "
                                       f"{case.torque_check_resolution_s:g} s at most"})
    return metrics


def _jerk_law(case, path: GeometricPath, lim: Limits, info: dict, torque) -> tuple[Trajectory | None, dict]:
    """The jerk-limited law by :func:`.jerk.solve_jerk`, warm-started from the no-jerk one.

    Returns
    -------
    (trajectory or None, what solve_jerk reports)
    """
    sd0, sd1 = case.start_path_velocity, case.end_path_velocity
    resolves = case.jerk_resolves
    if resolves is None:
        resolves = 1 if sd0 == 0 and sd1 == 0 else 2
    fine = case.jerk_nlp_solver == "ipm" and uses_ipm(case.jerk_constraints, torque, case.solver_options, sd0, sd1)
    m, coarse = case.time_pieces(fine), case.time_pieces()
    args = dict(names=case.joint_names, torque=torque, backend=case.jerk_nlp_solver, rows=case.jerk_constraints,
                options=case.solver_options)
    t0 = time.perf_counter()
    # the default fine allocation: the IPM alone; where it finds no law, the coarse one with
    # the whole fallback chain (why: on a 100-waypoint bench path the IPM failed on both and
    # fatrop / IPOPT found no law on 6 per piece, but IPOPT did on the coarse one; cases.py)
    solo = not np.array_equal(m, coarse)
    traj, jinfo = solve_jerk(path, lim, sd0, sd1, m, (info["grid"], info["sd"]), resolves,
                             time_limit_s=case.time_limit_s, fallback=not solo, **args)
    if traj is None and solo and not jinfo.get("option_error") and "time_limit" not in jinfo:
        spent = time.perf_counter() - t0
        left = None if case.time_limit_s is None else case.time_limit_s - spent
        if left is None or left > 0:
            why = f"{jinfo.get('nlp_solver', '')} {jinfo.get('ipopt_status', '')}".strip()
            traj, jinfo = solve_jerk(path, lim, sd0, sd1, coarse, (info["grid"], info["sd"]), resolves,
                                     time_limit_s=left, **args)
            jinfo["allocation_fallback"] = (f"no law on {int(m[0])} time pieces per path piece ({why}): "
                                            f"{int(coarse[1])} per piece, {int(coarse[0])} on the first and last")
            jinfo["compute_s"] += spent
    return traj, jinfo


def _jerk_stats(jinfo: dict) -> dict:
    """The solver statistics of the jerk-limited stage (optional ones only when reported)."""
    stats = {"jerk_compute_s": jinfo["compute_s"], "jerk_rounds": jinfo["rounds"],
             "ipopt_iterations": jinfo["ipopt_iterations"],
             "ipopt_status": jinfo.get("ipopt_status", ""),
             "nlp_solver": jinfo.get("nlp_solver", ""), "exact_repair": jinfo.get("repair"),
             "jerk_constraints": jinfo["rows"],
             "jerk_round_solvers": jinfo.get("round_solvers", [])}  # "nlp" / "lp" per round
    if jinfo.get("lp_steps"):
        stats["jerk_lp_steps"] = jinfo["lp_steps"]
    if "fallback" in jinfo:
        stats["nlp_fallback"] = jinfo["fallback"]
    if "bernstein_rescue" in jinfo:
        stats["bernstein_rescue"] = jinfo["bernstein_rescue"]
    if "bernstein_fallback" in jinfo:
        stats["bernstein_fallback"] = jinfo["bernstein_fallback"]
    if "allocation_fallback" in jinfo:
        stats["jerk_allocation_fallback"] = jinfo["allocation_fallback"]
    return stats


def _jerk_failure(case, lim: Limits, jinfo: dict, metrics: dict, stats: dict) -> PlanOutput:
    """The answer when the jerk-limited stage found no law: invalid option, time limit, or failure."""
    nlp, ipopt = jinfo.get("nlp_solver", ""), jinfo.get("ipopt_status", "")
    if jinfo.get("option_error"):
        return PlanOutput(Status.INVALID, None, lim, solver=nlp, solver_stats=stats,
                          message=f"solver_options: {nlp} rejected an option: {ipopt}")
    if "WallTime" in str(ipopt):
        return PlanOutput(Status.TIME_LIMIT, None, lim, solver="ipopt", solver_stats=stats,
                          message=f"time_limit_s: IPOPT stopped at {case.time_limit_s:g} s")
    nlp = jinfo.get("nlp_solver", "ipopt")
    return PlanOutput(Status.SOLVER_FAILED, None, lim, solver=nlp, message=f"jerk-limited law: {nlp} {ipopt}",
                      metrics=metrics, solver_stats=stats)


def _jerk_metrics(jinfo: dict, traj: Trajectory, no_jerk_duration_s: float) -> dict:
    """The metrics the jerk-limited law adds."""
    out = {"jerk_backoff": jinfo["backoff"], "time_pieces": jinfo["pieces"],
           "time_stretch": jinfo.get("time_stretch", 1.0),
           "jerk_cost_vs_no_jerk": traj.duration / no_jerk_duration_s}
    if "stretch_refused" in jinfo:
        out["time_stretch_refused"] = jinfo["stretch_refused"]
    return out


def _on_path(path: GeometricPath, law: tuple) -> dict:
    """``s_outside_piece``, and ``path_deviation`` withdrawn when ``s(t)`` leaves its piece."""
    dev = law_stays_on_path(path, *law)
    out = {"s_outside_piece": dev}
    if dev > 1e-12:
        out["path_deviation"] = None
        out["path_deviation_note"] = (f"s(t) leaves its path piece by {dev:.3g}: the "
                                      "extrapolated cubic is followed there")
    return out


def _message(case, lim: Limits, torque: bool, jinfo: dict | None) -> str:
    """What the answer says about its optimality, its checks and the options it did not use."""
    msg = ("time-optimal on the collocated discretization; limits hold in continuous time "
           "(exact check)" if lim.jerk is None else
           "locally optimal (interior-point NLP) jerk-limited law; limits hold in continuous time "
           "(exact check)")
    if torque:
        msg += "; torque checked by sampled inverse dynamics"
    if lim.jerk is None and (case.solver_options or case.time_limit_s is not None):
        msg += ("; solver_options / time_limit_s not used: without a jerk limit the law is "
                "TOPP-RA's reachability solve, which takes neither")
    elif lim.jerk is not None:
        if "time_limit" in jinfo:
            msg += f"; {jinfo['time_limit']}"
        if "bernstein_fallback" in jinfo:
            msg += f"; jerk_constraints: bernstein: {jinfo['bernstein_fallback']}"
        if jinfo.get("bernstein_rescue") == "certified":
            msg += ("; the collocated law was not certified (moving end, no slow-down "
                    "possible): re-solved with the limits on Bernstein coefficients")
    return msg
