"""One entry point: ``solve(case_or_spec, planner=...) -> SolveResult``.

The data flow is one way: planner.accepts -> planner.plan -> verify (independent of the
planner) -> metrics -> frozen :class:`SolveResult`.
"""

from __future__ import annotations

import logging
import time
import traceback
import warnings
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .comparison import reference_trajectory, run_baselines
from .errors import user_message, warning_note
from .metrics import overshoot, square_integrals
from .planners import DEFAULT_PLANNER, PLANNERS, Planner, PlanOutput
from .spec.loader import Spec, _ensure_registered, load_spec
from .status import Status
from .threads import planner_threads
from .trajectory import SampledTrajectory, Trajectory
from .units import UNKNOWN, by_unit, si_units
from .verify import Limits, Verification, time_scale_to_fit, verify, with_sampled

log = logging.getLogger("optitraj")


@dataclass(frozen=True)
class SolveResult:
    """Everything known about one solved case. The trajectory is usable directly.

    Attributes
    ----------
    name, kind, method : str
        Case name, case kind, planner name.
    status : Status
    trajectory : Trajectory or SampledTrajectory or None
    verification : Verification or None
        Independent check (``certified``, peaks, violations, exact or sampled).
    metrics : dict
        Duration, kappa_jerk, overshoot and formulation-specific values.
    message : str
        Why the status is what it is (binding constraint, solver message).
    suggestion : str
        Where cheap to compute, the smallest change that would make an infeasible case
        feasible.
    """

    name: str
    kind: str
    method: str
    status: Status
    trajectory: Trajectory | SampledTrajectory | None
    verification: Verification | None
    limits: Limits
    metrics: dict[str, Any] = field(default_factory=dict)
    objective: float | None = None
    solver: str = ""
    solve_time_s: float = 0.0
    message: str = ""
    suggestion: str = ""
    solver_stats: dict[str, Any] = field(default_factory=dict)
    artifacts: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    units: tuple[str, ...] = ()
    known_limitation: str = ""  # the case's known_limitation: expected NOT to be certified

    @property
    def as_expected(self) -> bool:
        """``ok``; for a case with a known limitation: solved and, as expected, not certified."""
        if self.known_limitation:
            return self.status.ok and not self.certified
        return self.ok

    @property
    def certified(self) -> bool:
        return bool(self.verification is not None and self.verification.certified
                    and self.status.ok)

    @property
    def duration_s(self) -> float | None:
        return None if self.trajectory is None else self.trajectory.duration

    @property
    def ok(self) -> bool:
        return self.status.ok and self.certified

    def to_dict(self) -> dict[str, Any]:
        """The ``result.json`` record of this case (see docs/result-json.md)."""
        v = self.verification
        n = self.trajectory.n_joints if self.trajectory is not None else 0
        peaks = ({k: val.tolist() for k, val in v.peaks.items()} if v is not None
                 else {k: [] for k in ("position", "velocity", "acceleration", "jerk")})
        return _jsonable({
            "name": self.name,
            "kind": self.kind,
            "method": self.method,
            "status": self.status.value,
            "duration_s": self.duration_s,
            "joints": list(self.trajectory.joint_names) if self.trajectory is not None else [],
            "units": list(self.units),
            "peaks": peaks,
            "limits": self.limits.for_joints(n).to_dict() if n else self.limits.to_dict(),
            "certified": self.certified,
            "known_limitation": self.known_limitation or None,
            "certificate": (None if v is None else
                            {"method": v.method, "resolution_s": v.resolution,
                             "worst_ratio": v.worst_ratio,
                             "condition_error": v.condition_error,
                             "violations": [x.__dict__ for x in v.violations],
                             "notes": list(v.notes),
                             "sampled": [c.to_dict() for c in v.sampled]}),
            "max_violation": None if v is None else v.max_violation,
            "solve_time_s": self.solve_time_s,
            "timing": {k: self.solver_stats.get(k) for k in ("compute_s", "total_s")},
            "objective": self.objective,
            "solver": self.solver,
            "message": self.message,
            "suggestion": self.suggestion,
            "metrics": self.metrics,
        })

    def __repr__(self) -> str:
        d = "-" if self.duration_s is None else f"{self.duration_s:.6g} s"
        return (f"SolveResult(name={self.name!r}, method={self.method!r}, "
                f"status={self.status.value}, duration={d}, certified={self.certified})")


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if np.isfinite(f) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, Status):
        return obj.value
    return obj


def get_planner(name: str | Planner | None, case) -> Planner:
    _ensure_registered()
    if isinstance(name, Planner):
        return name
    if name is None:
        name = getattr(case, "method", None) or DEFAULT_PLANNER.get(case.kind)
        if name is None:
            raise KeyError(f"no default planner for kind {case.kind!r}")
    try:
        return PLANNERS[name]
    except KeyError:
        raise KeyError(f"unknown planner {name!r}; known: {sorted(PLANNERS)}") from None


def _motion_breaks(traj, conditions) -> np.ndarray:
    """Times that split the motion into user-level segments: the waypoint (position-condition)
    times when the planner states them, else just start and end.

    Why: overshoot per polynomial PIECE means nothing for trajectories made of many small
    pieces (TOPP-RA grid intervals, B-spline spans); per waypoint-to-waypoint motion it is what
    a user means by overshoot.
    """
    t0, tf, times = traj.t0, traj.tf, sorted({float(t) for (t, o, _v) in conditions or [] if o == 0})
    times = [t for t in times if t0 - 1e-12 <= t <= tf + 1e-12]
    if len(times) < 2 or times[0] > t0 + 1e-9 or times[-1] < tf - 1e-9:
        return np.array([t0, tf])
    return np.array(times)


def _common_metrics(traj, v: Verification, conditions=None, units=()) -> dict[str, Any]:
    ov = overshoot(traj, breaks=_motion_breaks(traj, conditions))
    acc2, jerk2 = square_integrals(traj)
    out: dict[str, Any] = {
        "duration_s": traj.duration,
        # paper 001 eq. (18), as kappa_jerk() (sum / size: np.mean's arithmetic, ~1 us less)
        "kappa_jerk": float(np.sqrt(jerk2.sum() / jerk2.size)),
        "acceleration_energy": float(acc2.sum()),  # sum_i int a_i^2 dt
    }
    units = tuple(units) or (UNKNOWN,) * traj.n_joints
    one = len(set(units)) == 1
    for q in ("velocity", "acceleration", "jerk"):
        # per unit always; the plain maxima/means only when every joint has the same unit
        # (Why: a maximum over a rad joint and an m joint means nothing)
        pk = v.peaks[q]
        if one:
            top = float(pk.max())
            out[f"max_peak_{q}_by_unit"] = {units[0]: top}  # (by_unit of one unit)
            out[f"max_peak_{q}"] = top
            if q != "jerk":
                out[f"mean_peak_{q}"] = float(pk.sum() / pk.size)
        else:
            out[f"max_peak_{q}_by_unit"] = by_unit(pk, units)
    out.update(ov.to_dict())
    return out


def _joint_units(case, traj, units: tuple[str, ...], joint: str) -> tuple[str | None, str | None]:
    """(SI unit, the unit the spec was written in) of one joint, for a message."""
    if joint not in traj.joint_names:
        return None, None
    j = traj.joint_names.index(joint)
    declared = getattr(case, "units", None)
    user = declared[j] if isinstance(declared, (list, tuple)) and j < len(declared) else declared
    return (units[j] if j < len(units) else None), (user if isinstance(user, str) else None)


def result_units(case, out: PlanOutput) -> tuple[str, ...]:
    """SI unit of each joint of the result: the planner's ``artifacts["unit"]`` (one for all,
    or one per joint), else the case's ``units``, else unknown (``SI``)."""
    n = 0 if out.trajectory is None else out.trajectory.n_joints
    return si_units(out.artifacts.get("unit", getattr(case, "units", None)), n)


def _hook(case, name: str):
    """The case's method ``name`` or None (on its class first: a pydantic miss raises, ~1 us)."""
    if hasattr(type(case), name):
        return getattr(case, name)
    return getattr(case, "__dict__", {}).get(name)  # (an instance's own attribute)


def _finish(case, planner: Planner, out: PlanOutput, elapsed: float, stats: dict | None = None,
            metrics: dict | None = None, artifacts: dict | None = None,
            message: str | None = None) -> SolveResult:
    """The verified SolveResult of a plan; ``stats``... ``message``: the plan's as _solve_case
    completed them (Why not a copy of the plan, dataclasses.replace: ~2.5 us a copy)."""
    traj = out.trajectory
    status, suggestion = out.status, out.suggestion
    message, artifacts = (out.message if message is None else message,
                          out.artifacts if artifacts is None else artifacts)
    ver, metrics = None, dict(out.metrics if metrics is None else metrics)
    units = result_units(case, out)
    if traj is not None:
        ver = verify(traj, out.limits, conditions=out.conditions,
                     continuity_order=out.continuity_order)
        # limits the exact check cannot see (joint torque): the case samples them
        sampled = _hook(case, "sampled_checks")
        if sampled is not None:
            ver = with_sampled(ver, sampled(traj), traj.joint_names)
        metrics = {**_common_metrics(traj, ver, out.conditions, units), **metrics}
        # a URDF robot: where each limit came from, and what the case measures on the result
        hook, measure = _hook(case, "limit_sources"), _hook(case, "result_metrics")
        metrics.update((hook() if hook else None) or {})
        metrics.update(measure(traj) if measure else {})
        if any(c.quantity == "torque" for c in ver.sampled):  # (the figure's torque panel)
            hook = _hook(case, "torque_of")
            tau = hook(traj) if hook else None
            if tau is not None:
                artifacts = {**artifacts, "torque": tau}
        if status.ok and ver.violations:
            worst = ver.violations[0]
            reason = worst.describe(*_joint_units(case, traj, units, worst.joint))
            if out.fixed_timing:
                status = Status.INFEASIBLE
                message = f"timing is fixed by the spec and {reason}"
                if all(x.quantity != "position" for x in ver.violations):
                    s = time_scale_to_fit(ver)
                    suggestion = (f"stretch every segment duration by x{s:.6g} (total "
                                  f"{traj.duration * s:.6g} s), or raise the {worst.quantity} "
                                  f"limit of {worst.joint} to {abs(worst.value):.6g}")
                else:
                    suggestion = "re-timing cannot fix a position-limit violation; move the " \
                                 "waypoints or widen the position limits"
            else:
                message = (message + "; " if message else "") + f"NOT certified: {reason}"
        elif status.ok and ver.condition_error > 1e-9:
            message = (message + "; " if message else "") + "; ".join(ver.notes)
    return SolveResult(
        name=case.name, kind=case.kind, method=planner.name, status=status, trajectory=traj,
        verification=ver, limits=out.limits, metrics=metrics, objective=out.objective,
        solver=out.solver, solve_time_s=elapsed, message=message, suggestion=suggestion,
        solver_stats=out.solver_stats if stats is None else stats, artifacts=artifacts, units=units,
    )


@contextmanager
def _tool_logs(caught: list):
    """Record TOPP-RA's log records into ``caught`` as warnings instead of printing them.

    Why on every toppra logger: a record is filtered by the logger that makes it (a child
    such as ``toppra.algorithm...``), then printed by the handlers toppra puts on its own.
    """
    def keep(record: logging.LogRecord) -> bool:
        caught.append(warnings.WarningMessage(record.getMessage().splitlines()[0], UserWarning,
                                              record.pathname, record.lineno))
        return False

    tools = _toppra_loggers()
    for t in tools:
        t.addFilter(keep)
    try:
        yield
    finally:
        for t in tools:
            t.removeFilter(keep)


_TOOL_LOGGERS: list = [-1, []]  # (size of the logger registry when listed, toppra's loggers)


def _toppra_loggers() -> list:
    """TOPP-RA's loggers, listed again when the registry grew (none is removed; ~1 us a listing)."""
    reg = logging.Logger.manager.loggerDict
    if _TOOL_LOGGERS[0] != len(reg):
        tools = [logging.getLogger(n) for n in list(reg) if n.split(".")[0] == "toppra"]
        _TOOL_LOGGERS[:] = [len(reg), tools]
    return _TOOL_LOGGERS[1]


def _with_note(res, caught: list):
    """``res`` (a PlanOutput or SolveResult) with the recorded warnings added to its message."""
    note = warning_note([w for w in caught if not issubclass(w.category, DeprecationWarning)])
    return replace(res, message=f"{res.message}; {note}" if res.message else note) if note else res


def _plan_recorded(case, p: Planner, kwargs: dict) -> PlanOutput | SolveResult:
    """The planner's output, numerical warnings recorded into its message; or, when the
    planner raises, a SolveResult with the status and a user-level reason.

    Why record warnings: a numpy/scipy warning on the console is not an answer; what the
    numeric contract (optitraj.spec.numeric) did not prevent is said in the result's message.
    """
    try:
        # (Why nullcontext where nothing is to be done: each context manager was ~1 us)
        with (planner_threads() if p.limits_blas else nullcontext()), \
                warnings.catch_warnings(record=True) as caught, \
                (_tool_logs(caught) if _toppra_loggers() else nullcontext()):
            warnings.simplefilter("always")  # one BLAS thread (see optitraj.threads)
            return _with_note(p.plan(case, **kwargs), caught)
    except ValueError as exc:
        return SolveResult(case.name, case.kind, p.name, Status.INVALID, None, None, Limits(),
                           message=user_message(str(exc)))
    except Exception as exc:  # an internal failure must not take the whole batch down
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return SolveResult(case.name, case.kind, p.name, Status.SOLVER_FAILED, None, None,
                           Limits(), message=f"internal error: {tb}")


def solve_case(case, planner: str | Planner | None = None) -> SolveResult:
    """Solve one validated case and verify the result independently (:func:`_solve_case`);
    the result carries the case's ``known_limitation``."""
    r = _solve_case(case, planner)
    note = getattr(case, "known_limitation", None)
    return replace(r, known_limitation=note) if note else r


def _solve_case(case, planner: str | Planner | None = None) -> SolveResult:
    """Solve one validated case and verify the result independently.

    Two clocks land in ``solver_stats``: ``compute_s``, the planner's (or the baseline
    tool's) own computation, set by the planner (its whole ``plan()`` when it sets none); and
    ``total_s``, from the case's inputs to the certified result (planning, conversion to the
    exact form, the check, the metrics), without the baselines the case asks to compare with
    (``baselines_s``) and another method's reference trajectory (``reference_s``).
    """
    t_start = time.perf_counter()
    p = get_planner(planner, case)
    reason = p.accepts(case)
    if reason is not None:
        log.info("%s: %s does not take it: %s", case.name, p.name, reason)
        return SolveResult(case.name, case.kind, p.name, Status.UNSUPPORTED, None, None,
                           Limits(), message=reason)
    p.warm_up()
    kwargs, prep_s = {}, 0.0
    try:
        if p.needs_reference(case):
            # Why untimed: the reference is another method's result (the optimized polynomial);
            # the planner's solve time is its own computation only
            tr = time.perf_counter()
            kwargs["reference"] = reference_trajectory(case)
            prep_s = time.perf_counter() - tr
    except ValueError as exc:
        return SolveResult(case.name, case.kind, p.name, Status.INVALID, None, None, Limits(),
                           message=f"reference for {p.name}: {user_message(str(exc))}")
    t0 = time.perf_counter()
    out = _plan_recorded(case, p, kwargs)
    if isinstance(out, SolveResult):  # (the planner raised: a status with the reason)
        return replace(out, solve_time_s=time.perf_counter() - t0)
    elapsed = time.perf_counter() - t0
    stats = {"compute_s": elapsed, **out.solver_stats}
    if prep_s:
        stats["reference_s"] = prep_s
    metrics, artifacts, message = out.metrics, out.artifacts, out.message
    if getattr(case, "baselines", None) and out.trajectory is not None:
        # the comparison the case asks for, composed here and not in the method; recorded
        # apart (baselines_s) and not part of the method's solve time
        tb = time.perf_counter()
        base = run_baselines(case, out.trajectory, out.limits)
        metrics = {**metrics, "baselines": base}
        stats["baselines_s"] = time.perf_counter() - tb
    paper = getattr(case, "paper", None)
    if paper:
        artifacts = {**artifacts, "paper": dict(paper)}
    if not p.uses_solver_options and (getattr(case, "solver_options", None)
                                      or getattr(case, "time_limit_s", None) is not None):
        note = (f"solver_options / time_limit_s not used: planner {p.name!r} has no iterative "
                "solver that takes them")
        message = f"{message}; {note}" if message else note
    try:  # (the check and metrics of a motion the contract did not foresee: a status, too)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = _with_note(_finish(case, p, out, elapsed, stats, metrics, artifacts, message),
                                caught)
    except ValueError as exc:
        return SolveResult(case.name, case.kind, p.name, Status.INVALID, None, None, out.limits,
                           solve_time_s=elapsed, message=user_message(str(exc)))
    # the last clock, after the result (into its own stats dict, built above)
    stats["total_s"] = time.perf_counter() - t_start - stats.get("baselines_s", 0.0) - prep_s
    if log.isEnabledFor(logging.INFO):  # (Why asked first: the arguments cost time)
        log.info("%s: %s -> %s in %.4g s, %s", case.name, p.name, result.status.value, elapsed,
                 "certified" if result.certified else "NOT certified")
        log.debug("%s: solver stats %s", case.name, {k: v for k, v in stats.items()
                                                       if isinstance(v, (int, float, str))})
    return result


def solve(problem, planner: str | Planner | None = None, cases: list[str] | None = None):
    """Solve a case, or every case of a spec.

    Parameters
    ----------
    problem : Spec, a case model, a list of case models, or a path to a YAML spec
    planner : str or Planner, optional
        Planner name (see ``optitraj.PLANNERS``); the kind's default when omitted.
    cases : list of str, optional
        With a spec: only these case names.

    Returns
    -------
    SolveResult for a case; list of SolveResult for a spec or a list of cases.
    """
    if isinstance(problem, (str, Path)):
        problem = load_spec(problem)
    if isinstance(problem, Spec):
        selected = [c for c in problem.cases if cases is None or c.name in cases]
        return [solve_case(c, planner) for c in selected]
    if isinstance(problem, (list, tuple)):  # case models, e.g. a selection of spec.cases
        return [solve_case(c, planner) for c in problem]
    return solve_case(problem, planner)
