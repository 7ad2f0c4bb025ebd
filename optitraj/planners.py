"""Planner interface and registry: paper methods and baselines behind one shape.

A planner declares which case kinds it takes (``kinds``) and may refuse a case with a reason
(``accepts``); ``plan`` turns a case into a :class:`PlanOutput`. It never verifies its own
output: :func:`optitraj.solving` does that independently.

Registration is by discovery: :func:`load_planners` imports every module of
:mod:`optitraj.methods` (one package per method family) and of :mod:`optitraj.baselines`;
each registers its planners (``@planner``) and case models (``@register_case``) on import.
Why discovery by name (``importlib``) and not an import of those packages here: this module
is the core the methods import, so the core never imports the layers above it, and adding a
method means adding a module, with no central list to edit.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from typing import Any, ClassVar

from .status import Status
from .trajectory import SampledTrajectory, Trajectory
from .verify import Limits


@dataclass(frozen=True)
class Figure:
    """A figure (or extra file) that a method asks the report layer to draw.

    Why data and not a drawing function: methods return data; every matplotlib call lives in
    :mod:`optitraj.report`, where ``kind`` names a drawer (:data:`optitraj.report.figures.DRAWERS`)
    called as ``drawer(path, **data)``. Planners put them in ``PlanOutput.artifacts["figures"]``
    as ``{file name: Figure}``.
    """

    kind: str
    data: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class PlanOutput:
    """What a planner returns (before independent verification).

    Attributes
    ----------
    status : Status
    trajectory : Trajectory or SampledTrajectory or None
    limits : Limits
        The limits the trajectory must satisfy (checked by :func:`optitraj.verify.verify`).
    conditions : list of (time, order, values)
        Pass-through / boundary values the trajectory must take.
    continuity_order : int or list of int or None
        Continuity the representation promises at interior breakpoints.
    fixed_timing : bool
        True when the problem fixes the timing (interpolation): a limit violation then makes
        the case infeasible, and the needed time stretch is suggested.
    """

    status: Status
    trajectory: Trajectory | SampledTrajectory | None
    limits: Limits = field(default_factory=Limits)
    objective: float | None = None
    solver: str = "closed-form"
    message: str = ""
    suggestion: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)
    conditions: list = field(default_factory=list)
    continuity_order: Any = None
    fixed_timing: bool = False
    solver_stats: dict[str, Any] = field(default_factory=dict)
    artifacts: dict[str, Any] = field(default_factory=dict)


class Planner:
    """Base class. Subclasses set ``name``, ``kinds`` and implement :meth:`plan`."""

    name: ClassVar[str] = ""
    kinds: ClassVar[tuple[str, ...]] = ()
    description: ClassVar[str] = ""
    #: True when the planner passes a case's ``solver_options`` / ``time_limit_s`` to its
    #: iterative solver; otherwise solve() notes in the message that they were not used
    uses_solver_options: ClassVar[bool] = False
    #: run with one BLAS thread (:mod:`optitraj.threads`); False only for planners whose
    #: whole cost is a few microseconds of compiled scalar code, where setting the limit
    #: (~10 us) would be most of the solve
    limits_blas: ClassVar[bool] = True

    def accepts(self, case) -> str | None:
        """``None`` if the planner can solve ``case``, else the reason it cannot."""
        if case.kind not in self.kinds:
            return f"planner {self.name!r} handles kinds {list(self.kinds)}, not {case.kind!r}"
        return None

    def plan(self, case) -> PlanOutput:  # pragma: no cover - interface
        raise NotImplementedError

    def needs_reference(self, case) -> bool:
        """True when :meth:`plan` takes another method's result as input (``reference=``):
        some baselines do. :func:`optitraj.solve` computes it (untimed) and passes it on."""
        return False

    def warm_up(self) -> None:
        """One-time per-process preparation, run by ``solve_case`` outside the timed solve
        (e.g. loading compiled code). Why outside: the solve time in the tables is the
        method's own per-problem cost; one-time costs are reported by the benchmarks."""


PLANNERS: dict[str, Planner] = {}
DEFAULT_PLANNER: dict[str, str] = {}


def register_planner(cls: type[Planner], default_for: tuple[str, ...] = ()) -> type[Planner]:
    """Register a planner instance under its name (and as default for some kinds)."""
    if cls.name in PLANNERS and type(PLANNERS[cls.name]).__qualname__ != cls.__qualname__:
        raise TypeError(f"planner {cls.name!r} registered twice")
    PLANNERS[cls.name] = cls()
    for kind in default_for:
        DEFAULT_PLANNER[kind] = cls.name
    return cls


def planner(name: str, default_for: tuple[str, ...] = ()):
    """Class decorator form of :func:`register_planner`."""
    def deco(cls):
        cls.name = name
        return register_planner(cls, default_for)
    return deco


#: packages searched by :func:`load_planners`, in order (methods first, then baselines)
PLANNER_PACKAGES = ("optitraj.methods", "optitraj.baselines")
_LOADED: list[bool] = []


def load_planners() -> dict[str, Planner]:
    """Import every method and baseline module once (registering them); return :data:`PLANNERS`."""
    if not _LOADED:
        for name in PLANNER_PACKAGES:
            pkg = importlib.import_module(name)
            for info in sorted(pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."),
                               key=lambda m: m.name):
                if not info.name.rpartition(".")[2].startswith("_"):
                    importlib.import_module(info.name)
        _LOADED.append(True)
    return PLANNERS
