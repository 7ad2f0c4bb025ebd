"""Ruckig baseline on ``min_time_p2p`` cases.

Ruckig (community version) computes the time-optimal jerk-limited trajectory between the same
boundary states under the same v/a limits. The jerk limit is the case's when it has one; else
the per-joint peak jerk of the optimized polynomial (so both are compared at equal peak jerk).
Its output is converted EXACTLY to a piecewise cubic (:func:`optitraj.certification.ruckig_to_trajectory`)
and certified like any trajectory.

What Ruckig cannot do, stated honestly: the community version accepts position limits but
does not enforce them, and it has no no-overshoot constraint (its profiles may brake past the
target and come back). Both are MEASURED, not assumed: see ``metrics.baselines.ruckig``.
``accepts()`` refuses what it cannot represent at all (an energy-weighted objective, boundary
velocities/accelerations beyond the limits).
"""

from __future__ import annotations

import time

import numpy as np

from ..certification import ruckig_to_trajectory
from ..curves.polynomial import taylor_shift
from ..planners import Planner, PlanOutput, planner
from ..status import Status
from ..trajectory import Trajectory


def merge_groups(trajs: list[Trajectory], groups, n: int, names) -> Trajectory:
    """Put per-group trajectories on one time axis; a group that ends early holds its end."""
    Tf = max(t.tf for t in trajs)
    cuts = np.unique(np.concatenate([t.breaks for t in trajs] + [[Tf]]))
    cuts = cuts[np.concatenate([[True], np.diff(cuts) > 1e-12 * max(Tf, 1.0)])]
    K = max(t.coeffs.shape[2] for t in trajs)
    coeffs = np.zeros((cuts.size - 1, n, K))
    for tr, idx in zip(trajs, groups):
        for s, a in enumerate(cuts[:-1]):
            if a < tr.tf - 1e-12 * max(Tf, 1.0):
                i = int(tr.segment_index(np.array([a]))[0])
                c = np.zeros((len(idx), K))
                c[:, : tr.coeffs.shape[2]] = tr.coeffs[i]
                coeffs[s, idx] = taylor_shift(c, a - tr.breaks[i])
            else:
                coeffs[s, idx, 0] = tr.sample(np.array([tr.tf]), 0)[0]
    return Trajectory(cuts, coeffs, names)


def assemble_groups(trajs: list[Trajectory], groups, case, s0: np.ndarray, s1: np.ndarray):
    """One trajectory from the per-group ones and its boundary conditions.

    Parameters
    ----------
    trajs : list of Trajectory
        One per group (``groups[i]``: the joint indices of ``trajs[i]``).
    case : MinTimeCase
        Gives ``n_joints`` and ``joint_names``.
    s0, s1 : ndarray, shape (n, k)
        Start and end states (position, velocity, acceleration columns).

    Returns
    -------
    traj : Trajectory
        :func:`merge_groups` of the groups (the one trajectory when there is one group).
    conditions : list of (t, order, values)
        The start state at 0 for every joint; each group's end state at its own end time
        (``nan`` for the joints of other groups).
    """
    n = case.n_joints
    traj = trajs[0] if len(trajs) == 1 else merge_groups(trajs, groups, n, case.joint_names)
    conds = [(0.0, k, s0[:, k]) for k in range(min(3, s0.shape[1]))]
    for tr_g, idx in zip(trajs, groups):
        for k in range(min(3, s1.shape[1])):
            v = np.full(n, np.nan)
            v[idx] = s1[idx, k]
            conds.append((tr_g.tf, k, v))
    return traj, conds


@planner("ruckig")
class RuckigPlanner(Planner):
    kinds = ("min_time_p2p",)
    reference_planner = "min_time_fast"  # the optimized polynomial (needs_reference)
    description = "Ruckig (community) time-optimal jerk-limited profile, exact piecewise cubic."

    def accepts(self, case) -> str | None:
        r = super().accepts(case)
        if r:
            return r
        if case.energy_weight > 0:
            return "Ruckig is time-optimal only; it cannot minimize tm + w * energy"
        s0, s1 = case.states()
        lim = case.numeric_limits().for_joints(case.n_joints)
        for k, key in ((1, "velocity"), (2, "acceleration")):
            L = getattr(lim, key)
            if L is not None and s0.shape[1] > k and (np.any(np.abs(s1[:, k]) > L) or np.any(np.abs(s0[:, k]) > L)):
                return f"a boundary {key} exceeds its limit; Ruckig rejects such inputs"
        return None

    def needs_reference(self, case) -> bool:
        """True when the case gives no jerk limit: Ruckig then runs at the per-joint peak jerk
        of the optimized polynomial (``reference``, supplied by :func:`optitraj.solve`)."""
        return case.numeric_limits().jerk is None

    def plan(self, case, reference: Trajectory | None = None) -> PlanOutput:
        from ruckig import InputParameter, Result, Ruckig
        from ruckig import Trajectory as RTraj

        s0, s1 = case.states()
        lim = case.numeric_limits().for_joints(case.n_joints)
        from ..verify import exact_peaks

        if lim.jerk is not None:
            jerk = lim.jerk
        else:  # equal peak jerk: the optimized polynomial's own, per joint
            if reference is None:
                raise ValueError("ruckig on a case without a jerk limit needs the optimized "
                                 "polynomial as reference (solve it through optitraj.solve)")
            jerk = np.maximum(exact_peaks(reference)["jerk"], 1e-9)
        big = 1e12  # Why: Ruckig needs every limit; an absent one is effectively unbounded
        trajs, groups, t_calc = [], case.group_index(), 0.0
        for idx in groups:
            n = len(idx)
            otg, inp, tr = Ruckig(n), InputParameter(n), RTraj(n)
            get = lambda a, k, idx=idx: [float(a[i, k]) if a.shape[1] > k else 0.0 for i in idx]  # noqa: E731
            inp.current_position, inp.current_velocity, inp.current_acceleration = get(s0, 0), get(s0, 1), get(s0, 2)
            inp.target_position, inp.target_velocity, inp.target_acceleration = get(s1, 0), get(s1, 1), get(s1, 2)
            inp.max_velocity = [float(lim.velocity[i]) if lim.velocity is not None else big for i in idx]
            inp.max_acceleration = [float(lim.acceleration[i]) if lim.acceleration is not None else big for i in idx]
            inp.max_jerk = [float(jerk[i]) for i in idx]
            if lim.position is not None and hasattr(inp, "min_position"):
                inp.min_position = [float(lim.position[i, 0]) for i in idx]
                inp.max_position = [float(lim.position[i, 1]) for i in idx]
            t = time.perf_counter()
            res = otg.calculate(inp, tr)
            t_calc += time.perf_counter() - t
            if res not in (Result.Working, Result.Finished):
                return PlanOutput(Status.SOLVER_FAILED, None, lim, solver="ruckig",
                                  message=f"Ruckig calculate() returned {res}",
                                  solver_stats={"compute_s": t_calc})
            trajs.append(ruckig_to_trajectory(tr, tuple(case.joint_names[i] for i in idx)))
        traj, conds = assemble_groups(trajs, groups, case, s0, s1)
        return PlanOutput(Status.OPTIMAL, traj, lim, objective=traj.duration, solver="ruckig",
                          conditions=conds, message="position limits and no-overshoot are not enforced by "
                          "community Ruckig (measured)",
                          metrics={"jerk_limit_used": [float(x) for x in jerk],
                                   "jerk_limit_source": "case" if lim.jerk is not None else "peak jerk of the optimized polynomial"},
                          solver_stats={"compute_s": t_calc})  # calculate() only, summed over groups
