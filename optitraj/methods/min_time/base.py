"""The shared ``plan()`` of the ``min_time_p2p`` planners: per synchronized group, the exact
windows, one ``solve_group`` (the planner's own search), metrics and assembly."""

from __future__ import annotations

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
    windows,
)

_WARM: list = []  # (the compiled code is loaded: MinTimeBase.warm_up)


NO_OVERSHOOT_HINT = ("allow overshoot with no_overshoot: false (the boundary states force it), "
                     "or change the boundary velocities")


class MinTimeBase(Planner):
    """Shared plan(): per group solve T, windows, metrics, assembly."""

    kinds = ("min_time_p2p",)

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
        lim = case.numeric_limits().for_joints(case.n_joints)
        names = case.joint_names
        reasons = precheck(s0, s1, lim, case.no_overshoot, names)
        if reasons:
            forced = case.no_overshoot and any("overshoot" in r for r in reasons)
            return PlanOutput(Status.INFEASIBLE, None, lim, message="; ".join(reasons),
                              suggestion=NO_OVERSHOOT_HINT if forced else "")
        if np.all(s0 == s1) and np.all(s0[:, 1:] == 0):
            raise ValueError("start equals end and every joint is at rest: nothing to plan")
        jl = joint_limits(lim, case.n_joints)
        D = s1[:, 0] - s0[:, 0]
        sgn = np.sign(D) if case.no_overshoot else np.zeros(case.n_joints)
        groups = case.group_index()
        T, info, stats = np.zeros(len(groups)), [], {}
        status = Status.OPTIMAL
        for g, idx in enumerate(groups):
            gl = fp.JointLimits(*(getattr(jl, k)[idx] for k in ("lo", "hi", "vmax", "amax", "jmax")))
            w_no, w_all = windows(s0[idx], s1[idx], gl, sgn[idx], case.degree)
            entry = {"joints": [names[i] for i in idx], "no_overshoot_window_s": _fmt_window(w_no)[:1][0] if w_no else None,
                     "no_overshoot_windows_s": _fmt_window(w_no), "feasible_window_s": _fmt_window(w_all),
                     "min_feasible_time_s": (float(w_all[0][0]) if w_all else None)}
            if not w_all:
                msg, overshoot_would = explain_empty(w_no, w_all, s0[idx], s1[idx], gl, case.degree)
                # the limits alone would allow a motion: only the no-overshoot requirement stops it
                hint = NO_OVERSHOOT_HINT if case.no_overshoot and overshoot_would else ""
                return PlanOutput(Status.INFEASIBLE, None, lim, message=f"group {entry['joints']}: {msg}",
                                  metrics={"groups": [entry]}, suggestion=hint)
            still = np.all(s0[idx] == s1[idx]) and np.all(s0[idx, 1:] == 0)
            if still:  # a group that does not move: tm = 0, it holds its position
                entry.update(tm_s=0.0, binding=None)
                info.append(entry)
                continue
            if w_all[0][0] <= 0:
                return PlanOutput(Status.INFEASIBLE, None, lim, metrics={"groups": [entry]},
                                  message=f"group {entry['joints']}: the limits allow arbitrarily short "
                                  "motions (infimum tm = 0, not attained); add an acceleration or jerk limit")
            Tg, st, gstats = self.solve_group(s0[idx], s1[idx], gl, sgn[idx], case.degree, case, w_all)
            stats[f"group{g}"] = gstats
            if not st.ok:
                return PlanOutput(st, None, lim, message=f"group {entry['joints']}: {gstats.get('message', '')}",
                                  solver_stats=stats, metrics={"groups": [entry]})
            if st == Status.FEASIBLE:
                status = st
            T[g] = Tg
            entry["tm_s"] = float(Tg)
            entry["binding"] = binding(Tg, s0[idx], s1[idx], gl, sgn[idx], case.degree, [names[i] for i in idx])
            info.append(entry)
        traj, conds = assemble(s0, s1, T, groups, case.degree, names)
        metrics = _summary(info)
        out = PlanOutput(status, traj, lim, objective=float(np.max(T)), solver=self.solver_name,
                         conditions=conds, metrics=metrics, solver_stats=stats)
        return out

    solver_name = ""


def _summary(info: list[dict]) -> dict:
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
    return m



def _group_inputs(start, end, limits: Limits, no_overshoot: bool, degree: int):
    s0, s1 = (np.atleast_2d(np.asarray(x, float)) for x in (start, end))
    m = (degree - 1) // 2
    s0, s1 = fp._pad(s0, m), fp._pad(s1, m)
    n = s0.shape[0]
    jl = joint_limits(limits, n)
    sgn = np.sign(s1[:, 0] - s0[:, 0]) if no_overshoot else np.zeros(n)
    return s0, s1, jl, sgn

