"""Paper formulations; importing this package registers their case kinds and planners."""

from . import polynomial_interp  # noqa: F401  (registration)
from .base import DEFAULT_PLANNER, PLANNERS, Planner, PlanOutput

__all__ = ["DEFAULT_PLANNER", "PLANNERS", "PlanOutput", "Planner"]
