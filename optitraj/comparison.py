"""Comparisons composed above the methods: baselines run on a method's own result.

A method never calls a baseline (the layers go down: solving -> methods/baselines -> core).
What a comparison needs is composed here and called by :func:`optitraj.solving.solve_case`:

- :func:`reference_trajectory`: the optimized polynomial that some baselines need as input
  (Ruckig's equal-peak-jerk limit when the case gives none, TOPP-RA's path);
- :func:`run_baselines`: the case's ``baselines`` run against the method's trajectory, each
  certified by the same independent check (``metrics.baselines``).
"""

from __future__ import annotations

import time

from .metrics import overshoot
from .planners import load_planners
from .status import Status
from .trajectory import Trajectory
from .verify import Limits, verify, with_sampled


def reference_planner(case, planner=None) -> str:
    """The name of the planner whose result is the reference for ``case``.

    A baseline that needs a reference declares it (``reference_planner = "name"`` on its
    class); with ``planner`` given, its declaration, else the one declaration of the baselines
    that take the case's kind (no central table: a new family declares its own).
    """
    if planner is not None:
        names = {getattr(planner, "reference_planner", None)} - {None}
    else:
        names = {getattr(p, "reference_planner", None) for p in load_planners().values()
                 if case.kind in getattr(p, "kinds", ())} - {None}
    if len(names) != 1:
        raise ValueError(f"no reference planner for case kind {case.kind!r}" if not names else
                         f"the baselines of case kind {case.kind!r} declare different "
                         f"reference planners: {sorted(names)}")
    return names.pop()


def reference_trajectory(case, planner=None) -> Trajectory:
    """The optimized polynomial of ``case`` (see :func:`reference_planner`; planners never
    run the baselines themselves, so the case is passed as it is)."""
    out = load_planners()[reference_planner(case, planner)].plan(case)
    if out.trajectory is None:
        raise ValueError(f"the optimized polynomial does not exist: {out.message}")
    return out.trajectory


def _takes_reference(p) -> bool:
    """Whether a baseline's ``plan`` takes the method's trajectory (``reference=``)."""
    import inspect

    return "reference" in inspect.signature(p.plan).parameters


def run_baselines(case, ref: Trajectory, lim: Limits) -> dict:
    """Run the case's baselines against the optimized polynomial ``ref``; certify each.

    Returns ``{name: {status, duration_s, peaks, overshoot_percent, monotone, certified,
    certificate, violations, ...}}`` -- everything measured by optitraj, not taken from the tool.
    """
    planners = load_planners()
    out = {}
    for name in case.baselines:
        p = planners[name]
        reason = p.accepts(case)
        relaxed = getattr(p, "relaxable", lambda c: False)(case)
        if reason is not None and not relaxed:
            out[name] = {"status": Status.UNSUPPORTED.value, "reason": reason}
            continue
        t = time.perf_counter()
        try:
            po = p.plan(case, reference=ref) if _takes_reference(p) else p.plan(case)
        except Exception as exc:  # a baseline failure must not sink the case
            out[name] = {"status": Status.SOLVER_FAILED.value, "reason": f"{type(exc).__name__}: {exc}"}
            continue
        el = time.perf_counter() - t
        entry = {"status": po.status.value, "solve_time_s": el, "message": po.message,
                 "refused_by_accepts": reason, **po.metrics, **po.solver_stats}
        if po.trajectory is not None:
            v = verify(po.trajectory, lim, conditions=po.conditions)
            sampled = getattr(case, "sampled_checks", None)
            if sampled is not None:  # the same sampled checks as the method's result
                v = with_sampled(v, sampled(po.trajectory), po.trajectory.joint_names)
            ov = overshoot(po.trajectory, breaks=[po.trajectory.t0, po.trajectory.tf])
            entry.update({
                "duration_s": po.trajectory.duration,
                "duration_vs_polynomial": po.trajectory.duration / ref.duration,
                "peaks": {k: val.tolist() for k, val in v.peaks.items()},
                "position_range": [v.extrema.minimum["position"].tolist(), v.extrema.maximum["position"].tolist()],
                "overshoot_percent": ov.percent.tolist(), "monotone": [bool(x) for x in ov.monotone],
                "certified": bool(v.certified), "check": v.method, "resolution_s": v.resolution,
                "worst_ratio": v.worst_ratio, "condition_error": v.condition_error,
                "violations": [x.describe() for x in v.violations],
                "sampled_checks": [c.to_dict() for c in v.sampled],
            })
        out[name] = entry
    return out
