"""Solver backends: one map from each backend's status codes onto :class:`Status`.

Formulations build programs (``casadi.Opti``, ``cvxpy.Problem``) and know nothing about how a
backend reports its outcome; this module is the single place that translates (CVXPY's
``solvers/defines.py`` pattern).
"""

from __future__ import annotations

import logging
import time
from collections import OrderedDict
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

#: IPOPT stops that mean "out of time" (a case's time_limit_s), not a solver failure
WALL_LIMITS = ("Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded")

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
    # Why: a NaN at a trial point is CasADi's to print on stderr and IPOPT's to handle (it
    # backtracks, or stops with Invalid_Number_Detected, a status); the user reads the status
    "show_eval_warnings": False,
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


class Deadline:
    """The clock of a case's ``time_limit_s``, started when the planner starts.

    Parameters
    ----------
    limit_s : float or None
        Seconds allowed for the whole plan (every solve, refinement and fallback); None: no
        limit.
    """

    def __init__(self, limit_s: float | None):
        self.limit_s = None if limit_s is None else float(limit_s)
        self.t0 = time.perf_counter()

    def left(self) -> float:
        """Seconds left (inf without a limit)."""
        if self.limit_s is None:
            return float("inf")
        return self.limit_s - (time.perf_counter() - self.t0)

    @property
    def passed(self) -> bool:
        return self.left() <= 0.0

    def wall_time(self, current: float | None = None) -> float | None:
        """IPOPT's ``max_wall_time`` for the next solve: the time left (None without a limit).

        ``current``: the limit a solver was built with; kept while it exceeds the time left by
        at most 10 % of the limit. Why (and why two digits): a solver is built per option set
        (~0.5 s for a large program); few option sets keep the builds few.
        """
        if self.limit_s is None:
            return None
        left = max(self.left(), 1e-3)
        if current is not None and 0.0 <= current - left <= 0.1 * self.limit_s:
            return current
        return self.limit_s if left >= 0.99 * self.limit_s else float(f"{left:.2g}")

    def reached(self) -> str:
        """The user-level reason of a plan stopped by the clock."""
        return (f"the time limit time_limit_s = {self.limit_s:g} s was reached (after "
                f"{time.perf_counter() - self.t0:.3g} s)")


def case_ipopt_options(case, deadline: Deadline | None = None) -> dict[str, Any]:
    """The IPOPT options a case adds (``solver_options``, ``time_limit_s``), in CasADi's form.

    Plain IPOPT names get the ``ipopt.`` prefix (``max_iter`` -> ``ipopt.max_iter``); the time
    limit (with ``deadline``: the time left of it) becomes ``ipopt.max_wall_time``. Merge the
    result over a planner's own options.
    """
    out: dict[str, Any] = {}
    for k, v in (getattr(case, "solver_options", None) or {}).items():
        out[k if k.startswith("ipopt.") or k in CASADI_OPTIONS else f"ipopt.{k}"] = v
    t = getattr(case, "time_limit_s", None)
    if t is not None:
        t = float(t) if deadline is None else deadline.wall_time()
        out["ipopt.max_wall_time"] = t
    return out


class BoundedCache(OrderedDict):
    """A dict of built programs that keeps the ``size`` most recently used.

    Why: programs are cached per structure and option set (joints, segments, ``time_limit_s``
    ...); a long-lived process (a batch worker, the fuzz) meets thousands of them, and an
    unbounded cache grew until CasADi could not allocate (``std::bad_alloc``).
    """

    def __init__(self, size: int):
        super().__init__()
        self.size = int(size)


def from_cache(cache: dict, key, build) -> tuple[Any, bool]:
    """(the value of ``key`` in ``cache``, whether it was cached); ``build()`` makes a missing
    one. A :class:`BoundedCache` then drops its least recently used entries."""
    if key in cache:
        if isinstance(cache, OrderedDict):
            cache.move_to_end(key)
        return cache[key], True
    value = cache[key] = build()
    while isinstance(cache, BoundedCache) and len(cache) > cache.size:
        cache.popitem(last=False)
    return value, False


def options_key(opts: dict[str, Any]) -> tuple:
    """Hashable form of solver options (for caches of built problems)."""
    return tuple(sorted((k, repr(v)) for k, v in opts.items()))

