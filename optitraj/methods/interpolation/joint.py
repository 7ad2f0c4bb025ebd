"""Joint-space polynomial interpolation through timed waypoints (paper 002 §4-6).

Each segment is the unique odd-degree boundary polynomial matching the waypoint values
prescribed at its two ends (position, and velocity/acceleration/jerk as far as the degree
carries them; zero when not given). Cubic, quintic, septic and mixed profiles (5-7-5, 5-3-5, ...)
are the same construction with a degree per segment; see :mod:`optitraj.curves.piecewise` for
the continuity rule. The timing is fixed by the spec, so this is interpolation, not
optimization: the result is ``feasible`` when it satisfies the declared limits and
``infeasible`` (with the time stretch that would fix it) when it does not.
"""

from __future__ import annotations

import numpy as np

from ...curves.piecewise import continuity_orders, waypoint_polynomial
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from .cases import WaypointsCase, _as_matrix  # noqa: F401 (old import path)


@planner("polynomial_interpolation", default_for=("waypoints",))
class PolynomialInterpolation(Planner):
    kinds = ("waypoints",)
    description = "Closed-form odd-degree boundary polynomials per segment (paper 002)."

    def plan(self, case: WaypointsCase) -> PlanOutput:
        t = np.asarray(case.times, float)
        q = case.array("positions")
        derivs = {k: case.array(k) for k in ("velocities", "accelerations", "jerks")}
        degs = case.segment_degrees
        traj = waypoint_polynomial(t, q, degs, derivs["velocities"], derivs["accelerations"],
                                   derivs["jerks"], case.joint_names)
        conditions = [(float(ti), 0, q[i]) for i, ti in enumerate(t)]
        # each end carries the prescribed derivatives its adjacent segment can hold
        for i, ti in enumerate(t):
            m_left = (degs[i - 1] - 1) // 2 if i > 0 else 0
            m_right = (degs[i] - 1) // 2 if i < len(degs) else 0
            for order, key in enumerate(("velocities", "accelerations", "jerks"), start=1):
                vals = derivs[key] if derivs[key] is not None else np.zeros_like(q)
                if i < len(degs) and order <= m_right:
                    conditions.append((float(ti), order, vals[i]))
                elif i == len(degs) and order <= m_left:
                    # the last waypoint: sample() at the end time evaluates the last segment
                    conditions.append((float(ti), order, vals[i]))
        return PlanOutput(
            status=Status.FEASIBLE,
            trajectory=traj,
            limits=case.numeric_limits(),
            solver="closed-form",
            conditions=conditions,
            continuity_order=continuity_orders(degs) if len(degs) > 1 else None,
            fixed_timing=True,
            artifacts={"unit": "m" if case.units in ("m", "mm") else "rad"},
            metrics={"degrees": "-".join(str(d) for d in degs),
                     "continuity_orders": continuity_orders(degs)},
        )
