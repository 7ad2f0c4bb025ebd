"""Paper 003 §1.4 case 2: minimum-time degree-6 motion through an intermediate point.

Per joint, one degree-6 polynomial at rest (position, zero velocity and acceleration) at
``q1`` (t = 0) and ``q3`` (t = T) passing through ``q2`` at ``t1`` (7 coefficients, 7
conditions). In normalized time ``u = t/T``, with ``s = t1/T`` and ``D = q3 - q1``, every such
polynomial is the quintic rest-to-rest law plus a multiple of ``b(u) = u^3 (1-u)^3`` (the only
degree-6 polynomial with triple roots at both ends)::

    q(u) = q1 + D r5(u) + w b(u),      w = (q2 - q1 - D r5(s)) / (s^3 (1-s)^3)

which is the report's 4-equation system solved in closed form. ``T`` and ``t1`` are the
decision variables of an IPOPT problem (CasADi Opti): minimize ``T`` subject to
``|q'(u_k)| <= k_v T`` and ``|q''(u_k)| <= k_a T^2`` on a grid ``u_k``. The result is checked
EXACTLY (roots of the next derivative); while a peak between grid points exceeds a limit its
location is added to the grid and the problem re-solved (warm start). A residual excess below
``1e-6`` after the last refinement is removed by a uniform time stretch (exact; reported).

Why ``b'(1/2) = 0`` matters: the velocity of every candidate at mid-motion is ``15 D / (8 T)``,
so ``T >= max_j 15 |D_j| / (8 k_v,j)`` for ANY ``t1`` -- an analytic lower bound the tests use.
"""

from __future__ import annotations

import numpy as np

from ...backends import case_ipopt_options
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits, exact_peaks
from .cases import MultipointNoStopCase  # noqa: F401 (old import path)
from .sync import multipoint_stop_trajectory, rest_conditions

R5 = np.array([0.0, 0, 0, 10, -15, 6, 0])      # quintic rest-to-rest law, ascending powers
B6 = np.array([0.0, 0, 0, 1, -3, 3, -1])        # u^3 (1 - u)^3


def _pder(c: np.ndarray, m: int) -> np.ndarray:
    p = np.polynomial.Polynomial(c).deriv(m).coef
    return np.pad(p, (0, len(c) - len(p)))


def degree6_weights(q1, q2, q3, s: float) -> np.ndarray:
    """``w`` per joint (n,) of the degree-6 polynomial through ``q2`` at ``u = s``."""
    D = np.asarray(q3, float) - np.asarray(q1, float)
    r5s = np.polynomial.polynomial.polyval(s, R5)
    return (np.asarray(q2, float) - np.asarray(q1, float) - D * r5s) / (s ** 3 * (1 - s) ** 3)


def degree6_trajectory(q1, q2, q3, T: float, t1: float,
                       joint_names: tuple[str, ...] = ()) -> Trajectory:
    """The degree-6 rest-to-rest polynomial through ``q2`` at ``t1`` (one segment, exact).

    Parameters
    ----------
    q1, q2, q3 : array, shape (n,)
    T, t1 : float
        Motion time and pass-through time, ``0 < t1 < T``.
    """
    if not 0.0 < t1 < T:
        raise ValueError(f"need 0 < t1 < T, got t1={t1}, T={T}")
    q1 = np.asarray(q1, float)
    D = np.asarray(q3, float) - q1
    w = degree6_weights(q1, q2, q3, t1 / T)
    cu = D[:, None] * R5[None, :] + w[:, None] * B6[None, :]
    cu[:, 0] += q1
    coeffs = cu / T ** np.arange(7)[None, :]
    return Trajectory(np.array([0.0, T]), coeffs[None], joint_names)


def _solve_grid(q1, q2, q3, kv, ka, grid: np.ndarray, T0: float, t10: float,
                max_iter: int = 500, extra: dict | None = None):
    """One IPOPT solve on the grid ``u_k``; returns (T, t1, stats dict)."""
    import casadi as ca

    D = q3 - q1
    opti = ca.Opti()
    T = opti.variable()
    t1 = opti.variable()
    s = t1 / T
    r5s = sum(R5[k] * s ** k for k in range(7))
    bs = s ** 3 * (1 - s) ** 3
    dr5 = np.polynomial.polynomial.polyval(grid, _pder(R5, 1))
    ddr5 = np.polynomial.polynomial.polyval(grid, _pder(R5, 2))
    db = np.polynomial.polynomial.polyval(grid, _pder(B6, 1))
    ddb = np.polynomial.polynomial.polyval(grid, _pder(B6, 2))
    for j in range(D.size):
        w = (q2[j] - q1[j] - D[j] * r5s) / bs
        v = D[j] * dr5 + w * db          # dq/du on the grid (vector expression)
        a = D[j] * ddr5 + w * ddb
        opti.subject_to(opti.bounded(-kv[j] * T, v, kv[j] * T))
        opti.subject_to(opti.bounded(-ka[j] * T ** 2, a, ka[j] * T ** 2))
    opti.subject_to(opti.bounded(0.02 * T, t1, 0.98 * T))
    opti.subject_to(T >= 1e-3)
    opti.minimize(T)
    opti.set_initial(T, T0)
    opti.set_initial(t1, t10)
    # the case's solver_options / time_limit_s (``extra``, CasADi form) go last: IPOPT's own
    # options without their prefix in the second dict, CasADi's in the first
    extra = extra or {}
    opti.solver("ipopt", {"print_time": False, "show_eval_warnings": False, **{k: v for k, v in extra.items() if not k.startswith("ipopt.")}},
                {"print_level": 0, "sb": "yes", "tol": 1e-12, "max_iter": max_iter,
                 "bound_relax_factor": 0.0, "constr_viol_tol": 1e-12,
                 **{k[6:]: v for k, v in extra.items() if k.startswith("ipopt.")}})
    try:
        sol = opti.solve()
        ok = True
    except RuntimeError:
        sol = opti.debug
        ok = False
    stats = opti.stats()
    return float(sol.value(T)), float(sol.value(t1)), ok, stats


def _ratios(traj: Trajectory, kv, ka):
    pk = exact_peaks(traj, 2)
    return pk["velocity"] / kv, pk["acceleration"] / ka


def _peak_locations(traj: Trajectory, order: int) -> np.ndarray:
    """Normalized times of the interior extrema of the ``order``-th derivative, all joints."""
    T = traj.duration
    out = []
    for j in range(traj.n_joints):
        c = np.polynomial.Polynomial(traj.coeffs[0, j]).deriv(order + 1).roots()
        out += [r.real / T for r in c if abs(r.imag) < 1e-6 * T and 0 < r.real < T]
    return np.asarray(out)


def min_time_degree6(q1, q2, q3, kv, ka, grid_points: int = 41, max_refinements: int = 10,
                     joint_names: tuple[str, ...] = (), ipopt_options: dict | None = None):
    """Minimize ``T`` over ``(T, t1)`` for the degree-6 no-stop motion (module docstring).

    Returns
    -------
    (Trajectory, dict of diagnostics: t1, refinements, grid size, stretch, solver stats)
    """
    q1, q2, q3 = (np.asarray(x, float) for x in (q1, q2, q3))
    kv, ka = np.asarray(kv, float), np.asarray(ka, float)
    # start from the stop-at-q2 motion, as the report did
    stop, _ = multipoint_stop_trajectory(np.vstack([q1, q2, q3]), Limits(None, kv, ka))
    # Why clipped: a limit far above anything the motion can reach (5e101 deg/s beside an
    # acceleration limit of 100 deg/s^2) makes rows of 1e100 that throw IPOPT off (NaN
    # iterates, seen in the fuzz); 1e3 x the stop motion's peak can never bind (a motion
    # 1e3 x faster at the same acceleration needs 1e6 x the distance), so the optimum is the
    # same and is certified against the case's own limits
    pk = exact_peaks(stop, 2)
    kv = np.minimum(kv, 1e3 * np.maximum(pk["velocity"], 1e-300))
    ka = np.minimum(ka, 1e6 * np.maximum(pk["acceleration"], 1e-300))
    T, t1 = float(stop.duration), float(stop.breaks[1])
    grid = np.linspace(0.0, 1.0, grid_points)
    history, ok_all, iters = [], True, 0
    for it in range(max_refinements + 1):
        T, t1, ok, stats = _solve_grid(q1, q2, q3, kv, ka, grid, T, t1, extra=ipopt_options)
        ok_all &= ok
        iters += int(stats.get("iter_count", 0))
        traj = degree6_trajectory(q1, q2, q3, T, t1, joint_names)
        rv, ra = _ratios(traj, kv, ka)
        worst = max(rv.max(), ra.max())
        history.append({"T": T, "t1": t1, "grid": int(grid.size), "worst_ratio": float(worst)})
        if worst <= 1.0 + 1e-10 or it == max_refinements:
            break
        # Why add the exact peak locations: the grid problem is blind between its points;
        # putting the constraint where the true extremum is removes exactly that blindness.
        grid = np.unique(np.concatenate([grid, _peak_locations(traj, 1),
                                         _peak_locations(traj, 2)]))
    stretch = max(1.0, float(rv.max()), float(np.sqrt(ra.max())))
    if stretch > 1.0:
        T, t1 = T * stretch, t1 * stretch
        traj = degree6_trajectory(q1, q2, q3, T, t1, joint_names)
    info = {"t1": t1, "s": t1 / T, "refinements": len(history) - 1, "grid_points": int(grid.size),
            "stretch": stretch, "history": history, "ipopt_ok": bool(ok_all),
            "ipopt_iterations": iters, "stop_time": float(stop.duration)}
    return traj, info


@planner("degree6_min_time_ipopt", default_for=("multipoint_no_stop",))
class Degree6MinTime(Planner):
    kinds = ("multipoint_no_stop",)
    uses_solver_options = True
    description = "Minimum-time degree-6 no-stop motion, T and t1 by IPOPT, exact refinement."

    def plan(self, case: MultipointNoStopCase) -> PlanOutput:
        n = case.n_joints
        q1, q2, q3 = np.asarray(case.points, float) * case.scale
        lim = case.numeric_limits(n)
        names = case.names(n)
        traj, info = min_time_degree6(q1, q2, q3, lim.velocity, lim.acceleration,
                                      case.grid_points, case.max_refinements, names,
                                      ipopt_options=case_ipopt_options(case))
        rv, ra = _ratios(traj, lim.velocity, lim.acceleration)
        active = [f"{names[j]} {q}" for q, r in (("velocity", rv), ("acceleration", ra))
                  for j in range(n) if r[j] >= 1.0 - 1e-6]
        lower = float(np.max(15.0 * np.abs(q3 - q1) / (8.0 * lim.velocity)))
        t1 = info["t1"]
        conds = rest_conditions(0.0, q1) + rest_conditions(traj.tf, q3) + [(t1, 0, q2)]
        status = Status.OPTIMAL if info["ipopt_ok"] and info["stretch"] < 1 + 1e-6 \
            else Status.FEASIBLE
        msg = "" if status is Status.OPTIMAL else (
            f"IPOPT ok={info['ipopt_ok']}, final time stretch x{info['stretch']:.9g}")
        metrics = {"t1_s": t1, "t1_fraction": info["s"], "active_limits": active,
                   "stop_motion_time_s": info["stop_time"],
                   "time_saved_vs_stop_s": info["stop_time"] - traj.duration,
                   "velocity_lower_bound_s": lower, "refinements": info["refinements"],
                   "grid_points_final": info["grid_points"], "final_stretch": info["stretch"],
                   "peak_velocity_ratio": rv.tolist(), "peak_acceleration_ratio": ra.tolist()}
        return PlanOutput(status=status, trajectory=traj, limits=lim, objective=traj.duration,
                          solver="ipopt", message=msg, conditions=conds, metrics=metrics,
                          solver_stats={"ipopt_iterations": info["ipopt_iterations"],
                                        "history": info["history"]})
