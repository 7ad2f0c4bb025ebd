"""Minimum-time motion through joint-space waypoints under per-joint limits.

The case kind ``waypoints_min_time`` states the problem every waypoint planner answers on the
same inputs: pass exactly through ``positions`` (M+1 waypoints, n joints), start and end in the
given states, respect position/velocity/acceleration(/jerk) limits at every instant, as fast as
possible. Planners differ in what they can represent:

- ``waypoints_ipopt`` (default, :mod:`.ipopt`): free segment durations and
  interior waypoint velocities/accelerations, jerk limits, exact certification (issue 8).
- ``min_time_rest_chain`` (here): one synchronized rest-to-rest polynomial (odd degree, quintic
  by default) per segment, each of the smallest duration its limits allow (closed form: the
  limiting joint touches its limit exactly). Always feasible when the waypoints are within the
  position limits; slow because it stops at every waypoint. Exact certificate.
- baselines in :mod:`optitraj.baselines.waypoint_baselines`: Ruckig chained through the
  waypoints with rest at each, and TOPP-RA along a cubic spline through them.
"""

from __future__ import annotations

import numpy as np

from ...curves.piecewise import waypoint_polynomial
from ...curves.polynomial import min_time_rest_to_rest
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from .cases import PosePath, WaypointsMinTimeCase  # noqa: F401 (old import path)


@planner("min_time_rest_chain")
class MinTimeRestChain(Planner):
    kinds = ("waypoints_min_time",)
    description = "Synchronized rest-to-rest polynomial per segment, each of minimal duration (closed form)."

    def accepts(self, case) -> str | None:
        base = super().accepts(case)
        if base:
            return base
        if not case.at_rest:
            return "stops at every waypoint: needs zero start/end velocity and acceleration"
        return None

    def plan(self, case: WaypointsMinTimeCase) -> PlanOutput:
        lim = case.numeric_limits()
        issue = case.position_issue()
        if issue:
            return PlanOutput(Status.INFEASIBLE, None, limits=lim, message=issue)
        q = case.q()
        D = np.diff(q, axis=0)  # (M, n)
        T = min_time_rest_to_rest(D, lim.velocity, lim.acceleration, lim.jerk, case.degree).max(axis=1)
        if np.any(T <= 0):
            i = int(np.argmax(T <= 0))
            return PlanOutput(Status.INVALID, None, limits=lim,
                              message=f"waypoints {i} and {i + 1} coincide: nothing to move")
        times = np.concatenate([[0.0], np.cumsum(T)])
        traj = waypoint_polynomial(times, q, case.degree, joint_names=case.joint_names)
        m = (case.degree - 1) // 2
        return PlanOutput(
            Status.OPTIMAL, traj, limits=lim, objective=float(times[-1]), solver="closed-form",
            message="optimal among synchronized rest-to-rest chains of this degree",
            conditions=case.waypoint_conditions(times), continuity_order=m,
            metrics={"segment_durations_s": T, "degree": case.degree},
            artifacts={"unit": "m" if case.units in ("m", "mm") else "rad"},
        )
