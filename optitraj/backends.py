"""Solver backends: one map from each backend's status codes onto :class:`Status`.

Formulations build programs (``casadi.Opti``, ``cvxpy.Problem``) and know nothing about how a
backend reports its outcome; this module is the single place that translates (CVXPY's
``solvers/defines.py`` pattern).
"""

from __future__ import annotations

import logging
from typing import Any

from .status import Status

IPOPT_STATUS: dict[str, Status] = {
    "Solve_Succeeded": Status.OPTIMAL,
    "Solved_To_Acceptable_Level": Status.FEASIBLE,
    "Feasible_Point_Found": Status.FEASIBLE,
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Maximum_Iterations_Exceeded": Status.TIME_LIMIT,
    "Maximum_CpuTime_Exceeded": Status.TIME_LIMIT,
    "Maximum_WallTime_Exceeded": Status.TIME_LIMIT,
    "Restoration_Failed": Status.SOLVER_FAILED,
    "Error_In_Step_Computation": Status.SOLVER_FAILED,
    "Search_Direction_Becomes_Too_Small": Status.SOLVER_FAILED,
    "Diverging_Iterates": Status.SOLVER_FAILED,
    "Invalid_Number_Detected": Status.SOLVER_FAILED,
    "User_Requested_Stop": Status.SOLVER_FAILED,
}

CVXPY_STATUS: dict[str, Status] = {
    "optimal": Status.OPTIMAL,
    "optimal_inaccurate": Status.FEASIBLE,
    "infeasible": Status.INFEASIBLE,
    "infeasible_inaccurate": Status.INFEASIBLE,
    "unbounded": Status.SOLVER_FAILED,
    "unbounded_inaccurate": Status.SOLVER_FAILED,
    "user_limit": Status.TIME_LIMIT,
    "solver_error": Status.SOLVER_FAILED,
}

IPOPT_DEFAULTS: dict[str, Any] = {
    "ipopt.print_level": 0,
    "print_time": False,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-9,
    "ipopt.acceptable_tol": 1e-6,
    "ipopt.max_iter": 3000,
}


def ipopt_status(return_status: str) -> Status:
    """Map IPOPT's ``return_status`` string onto :class:`Status` (unknown -> solver_failed)."""
    return IPOPT_STATUS.get(return_status, Status.SOLVER_FAILED)


def cvxpy_status(status: str) -> Status:
    return CVXPY_STATUS.get(str(status), Status.SOLVER_FAILED)


def quiet_toppra() -> None:
    """Keep TOPP-RA's own logging at WARNING.

    Why not ``toppra.setup_logging``: it adds a handler on every call (2, 3, 4 handlers after
    three solves, each line printed that many times); a level on toppra's logger adds nothing
    and leaves the handlers to the application.
    """
    logging.getLogger("toppra").setLevel(logging.WARNING)


#: CasADi-level options of nlpsol/Opti (no ``ipopt.`` prefix); anything else goes to IPOPT
CASADI_OPTIONS = {"print_time", "expand", "jit", "error_on_fail", "record_time", "verbose"}


def case_ipopt_options(case) -> dict[str, Any]:
    """The IPOPT options a case adds (``solver_options``, ``time_limit_s``), in CasADi's form.

    Plain IPOPT names get the ``ipopt.`` prefix (``max_iter`` -> ``ipopt.max_iter``); the time
    limit becomes ``ipopt.max_wall_time``. Merge the result over a planner's own options.
    """
    out: dict[str, Any] = {}
    for k, v in (getattr(case, "solver_options", None) or {}).items():
        out[k if k.startswith("ipopt.") or k in CASADI_OPTIONS else f"ipopt.{k}"] = v
    t = getattr(case, "time_limit_s", None)
    if t is not None:
        out["ipopt.max_wall_time"] = float(t)
    return out


def options_key(opts: dict[str, Any]) -> tuple:
    """Hashable form of solver options (for caches of built problems)."""
    return tuple(sorted((k, repr(v)) for k, v in opts.items()))

