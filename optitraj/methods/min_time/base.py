"""The shared ``plan()`` of the ``min_time_p2p`` planners: per synchronized group, the exact
windows, one ``solve_group`` (the planner's own search), metrics and assembly."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...planners import Planner, PlanOutput
from ...status import Status
from ...verify import Limits
from . import fastpath as fp
from .cases import (
    MinTimeCase,
    _fmt_window,
    assemble,
    binding,
    explain_empty,
    joint_limits,
    precheck,
    screen,
    window_skip_reason,
    windows,
)

_WARM: list = []  # (the compiled code is loaded: MinTimeBase.warm_up)


NO_WINDOW_NOTE = ("not computed: no_overshoot is false, so the motion may overshoot and no "
                  "no-overshoot window constrains tm (set no_overshoot: true to get it)")
NO_OVERSHOOT_HINT = ("allow overshoot with no_overshoot: false (the boundary states force it), "
                     "or change the boundary velocities")


class MinTimeBase(Planner):
    """Shared plan(): per group solve T, windows, metrics, assembly."""

    kinds = ("min_time_p2p",)
    #: compute the exact windows for every case (the planner decides feasibility with them)
    window_always = True

    def solve_group(self, s0, s1, jl, sgn, degree, case, w_all):  # -> (T, status, stats)
        raise NotImplementedError

    def warm_up(self) -> None:
        # loads the numba-compiled search and window code from its cache (~0.3 s, once per
        # process); compile and load times are measured in benchmarks/bench_min_time.py
        if fp.jit.AVAILABLE and not _WARM:
            o, nan, inf = np.ones(1), np.full(1, np.nan), np.full(1, np.inf)
            s0, s1, lim = np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), fp.JointLimits(nan, nan, o, o, inf)
            fp.min_time_one(s0, s1, lim, o)
            fp.jit.bisect_edges(s0, s1, lim, o, 5, np.ones(1), 2 * o, np.ones(1, bool), 1e-3)
            _WARM.append(True)

    def plan(self, case: MinTimeCase) -> PlanOutput:
        s0, s1 = case.states()
        n = case.n_joints
        lim = case.numeric_limits().for_joints(n)
        names = case.joint_names
        jl = joint_limits(lim, n)  # (lim is per joint already)
        obvious, still = screen(s0, s1, lim, case.no_overshoot, jl)
        reasons = precheck(s0, s1, lim, case.no_overshoot, names, jl) if obvious else []
        if reasons:
            forced = case.no_overshoot and any("overshoot" in r for r in reasons)
            return PlanOutput(Status.INFEASIBLE, None, lim, message="; ".join(reasons),
                              suggestion=NO_OVERSHOOT_HINT if forced else "")
        if still:
            raise ValueError("start equals end and every joint is at rest: nothing to plan")
        sgn = np.sign(s1[:, 0] - s0[:, 0]) if case.no_overshoot else np.zeros(n)
        skip = None if self.window_always else window_skip_reason(case)
        one = case.groups is None and case.sync == "synchronized"
        groups = [np.arange(n)] if one else case.group_index()
        T, info, stats = np.zeros(len(groups)), [], {}
        status = Status.OPTIMAL
        for g, idx in enumerate(groups):
            if one:  # every joint, in order (Why not copies by index: ~4 us of a ~0.15 ms solve)
                got = self._plan_group(s0, s1, jl, sgn, case, list(names), lim, skip, g, False)
            else:
                gl = fp.JointLimits(*(getattr(jl, k)[idx] for k in ("lo", "hi", "vmax", "amax", "jmax")))
                got = self._plan_group(s0[idx], s1[idx], gl, sgn[idx], case, [names[i] for i in idx], lim,
                                       skip, g)
            if isinstance(got, PlanOutput):
                return replace(got, solver_stats={**stats, **got.solver_stats})
            entry, T[g], st, gstats = got
            if gstats is not None:
                stats[f"group{g}"] = gstats
            status = Status.FEASIBLE if st == Status.FEASIBLE else status
            info.append(entry)
        traj, conds = assemble(s0, s1, T, groups, case.degree, names)
        metrics = _summary(info, case.no_overshoot, skip)
        return PlanOutput(status, traj, lim, objective=float(np.max(T)), solver=self.solver_name,
                          conditions=conds, metrics=metrics, solver_stats=stats)

    def _plan_group(self, s0, s1, gl, sgn, case, names, lim, skip, g, still=None):
        """One synchronized group: ``(entry, T, status, stats)``, or a PlanOutput that ends the plan.

        The exact windows are computed when the case needs them (``skip`` is None) or when the
        planner's own answer is not proven minimal without them (``solve_group`` returns
        ``T = None``; only the fast planner does, when ``w_all`` is None). ``still``: whether
        the group does not move, when the caller knows it (else tested here).
        """
        entry = {"joints": names}
        w = None if skip else windows(s0, s1, gl, sgn, case.degree)
        if still is None:
            still = bool(np.all(s0 == s1) and np.all(s0[:, 1:] == 0))
        if still:  # a group that does not move: tm = 0
            entry.update(_window_entry(w, case.no_overshoot), tm_s=0.0, binding=None)
            return entry, 0.0, Status.OPTIMAL, None
        for _ in range(2):
            if w is not None:
                entry.update(_window_entry(w, case.no_overshoot))
                fail = _window_failure(w, s0, s1, gl, case, entry, lim)
                if fail is not None:
                    return fail
            Tg, st, gstats = self.solve_group(s0, s1, gl, sgn, case.degree, case, None if w is None else w[1])
            if Tg is not None or w is not None:
                break
            w = windows(s0, s1, gl, sgn, case.degree)  # not proven minimal alone: the window decides
        if not st.ok:
            return PlanOutput(st, None, lim, message=f"group {names}: {gstats.get('message', '')}",
                              solver_stats={f"group{g}": gstats}, metrics={"groups": [entry]})
        if w is None:
            entry.update(_window_entry(None, case.no_overshoot))
        gstats = dict(gstats)
        entry["tm_s"] = float(Tg)
        b = gstats.pop("binding", None)  # (the planner's exact margin data at T, joint as index)
        entry["binding"] = ({**b, "joint": names[b["joint"]]} if b else
                            binding(Tg, s0, s1, gl, sgn, case.degree, names))
        return entry, float(Tg), st, gstats

    solver_name = ""


def proven_output(case: MinTimeCase, lim: Limits, T: float, bind: dict, stats: dict,
                  solver: str) -> PlanOutput:
    """The plan of a one-group case whose minimum time ``T`` was proven without the windows.

    What :meth:`MinTimeBase.plan` returns for such a case (same trajectory, conditions and
    metrics), for callers that ran the search themselves (:func:`optitraj.many.solve_many`).
    ``bind``: the binding constraint at ``T`` with the joint as an index.
    """
    names = case.joint_names
    entry = {"joints": list(names), **_window_entry(None, case.no_overshoot), "tm_s": float(T),
             "binding": {**bind, "joint": names[bind["joint"]]}}
    s0, s1 = case.states()
    traj, conds = assemble(s0, s1, np.array([T]), case.group_index(), case.degree, names)
    return PlanOutput(Status.OPTIMAL, traj, lim, objective=float(T), solver=solver, conditions=conds,
                      metrics=_summary([entry], case.no_overshoot, window_skip_reason(case)),
                      solver_stats={"group0": stats})


def _window_entry(w, no_overshoot: bool) -> dict:
    """The window fields of a group entry; None where the windows were not computed.

    Why no no-overshoot window without ``no_overshoot``: the motion may overshoot, so there is
    none to report (the reason goes to ``no_overshoot_window_note``, see :func:`_summary`).
    """
    if w is None:
        return {"no_overshoot_window_s": None, "no_overshoot_windows_s": None,
                "feasible_window_s": None, "min_feasible_time_s": None}
    w_no, w_all = w
    has = no_overshoot and bool(w_no)
    return {"no_overshoot_window_s": _fmt_window(w_no)[0] if has else None,
            "no_overshoot_windows_s": _fmt_window(w_no) if no_overshoot else None,
            "feasible_window_s": _fmt_window(w_all),
            "min_feasible_time_s": float(w_all[0][0]) if w_all else None}


def _window_failure(w, s0, s1, gl, case, entry, lim) -> PlanOutput | None:
    """The INFEASIBLE outcome that the exact windows show (empty; infimum 0), else None."""
    w_no, w_all = w
    if not w_all:
        msg, overshoot_would = explain_empty(w_no, w_all, s0, s1, gl, case.degree)
        # the limits alone would allow a motion: only the no-overshoot requirement stops it
        hint = NO_OVERSHOOT_HINT if case.no_overshoot and overshoot_would else ""
        return PlanOutput(Status.INFEASIBLE, None, lim, message=f"group {entry['joints']}: {msg}",
                          metrics={"groups": [entry]}, suggestion=hint)
    if w_all[0][0] <= 0:
        return PlanOutput(Status.INFEASIBLE, None, lim, metrics={"groups": [entry]},
                          message=f"group {entry['joints']}: the limits allow arbitrarily short "
                          "motions (infimum tm = 0, not attained); add an acceleration or jerk limit")
    return None


def _summary(info: list[dict], no_overshoot: bool, skip: str | None) -> dict:
    """Plan metrics from the group entries (one group: scalars; several: lists and ``groups``).

    ``no_overshoot_window_note`` (only when the no-overshoot window is None for a reason
    other than "empty"): why. The limits' ``feasible_window_s`` is reported when it was
    computed (needed by the case, or to decide a search that was not proven minimal).
    """
    one = len(info) == 1
    keys = ("tm_s", "no_overshoot_window_s", "feasible_window_s", "min_feasible_time_s")
    m = {("min_time_s" if k == "tm_s" else k): (info[0][k] if one else [e[k] for e in info]) for k in keys}
    m["binding"] = info[0]["binding"] if one else [e["binding"] for e in info]
    if not one:
        m["groups"] = info
    else:
        m["no_overshoot_windows_s"] = info[0]["no_overshoot_windows_s"]
        w = info[0]["no_overshoot_window_s"]
        m["no_overshoot_window_hi"] = None if w is None else w[1]
    if not no_overshoot:
        skipped = skip and any(e["feasible_window_s"] is None for e in info if e["binding"] is not None)
        m["no_overshoot_window_note"] = NO_WINDOW_NOTE + ("; " + skip if skipped else "")
    return m


def _group_inputs(start, end, limits: Limits, no_overshoot: bool, degree: int):
    s0, s1 = (np.atleast_2d(np.asarray(x, float)) for x in (start, end))
    m = (degree - 1) // 2
    s0, s1 = fp._pad(s0, m), fp._pad(s1, m)
    n = s0.shape[0]
    jl = joint_limits(limits, n)
    sgn = np.sign(s1[:, 0] - s0[:, 0]) if no_overshoot else np.zeros(n)
    return s0, s1, jl, sgn

