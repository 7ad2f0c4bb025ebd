"""One status vocabulary for every planner, solver backend and baseline.

Each value carries a short hint telling the user what to do next, so that a CLI table or a
``result.json`` reader never has to guess what a code means.
"""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):
    """Outcome of a solve.

    ``OPTIMAL`` and ``FEASIBLE`` are the successful outcomes; every other value means there is
    no trajectory the user should run.
    """

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    SOLVER_FAILED = "solver_failed"
    TIME_LIMIT = "time_limit"
    INVALID = "invalid"
    UNSUPPORTED = "unsupported"

    @property
    def ok(self) -> bool:
        """True when a trajectory was produced that satisfies the problem's constraints."""
        return self in (Status.OPTIMAL, Status.FEASIBLE)

    @property
    def hint(self) -> str:
        """What the user should do next."""
        return _HINTS[self]


_HINTS = {
    Status.OPTIMAL: "Solved to optimality; use the trajectory.",
    Status.FEASIBLE: "A trajectory satisfying every constraint was found (no objective, or "
    "optimality not proven); use it.",
    Status.INFEASIBLE: "No trajectory satisfies the constraints; see the reason for the binding "
    "constraint and the smallest change that would make it feasible.",
    Status.SOLVER_FAILED: "The solver stopped without a usable answer; try another start, "
    "scaling, or planner.",
    Status.TIME_LIMIT: "The solver hit its iteration/time limit; raise the limit or simplify.",
    Status.INVALID: "The input is invalid; fix the named field.",
    Status.UNSUPPORTED: "This planner cannot represent this problem; use another planner.",
}
