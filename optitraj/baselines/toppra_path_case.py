"""TOPP-RA on a ``path_min_time`` case: the same path, the same velocity/acceleration limits.

``toppra_path_min_time`` builds the path with toppra's own ``SplineInterpolator`` through the
case's waypoints at the case's path parameter (for a Bezier or B-spline path, the case's exact polynomial pieces),
``JointVelocityConstraint`` + ``JointAccelerationConstraint`` with the case's limits,
toppra's default grid (``propose_gridpoints``: what a user gets without choosing one) and the
constant-acceleration parametrizer, whose output is converted exactly
(:func:`optitraj.certification.toppra_to_trajectory`) and certified by the same exact check as
every method. TOPP-RA enforces the limits at its grid points only (the certificate shows by how
much it exceeds them in between) and has no jerk limit: ``accepts`` refuses a case with one,
but the comparison runs it anyway (``relaxable``) and the certificate reports the jerk.

With ``limits.torque``: toppra's ``JointTorqueConstraint`` (no dry friction), with the SAME
inverse dynamics as the method (the case's robot model, :mod:`optitraj.robots.rne`), and the
same sampled torque check in the certificate.
"""

from __future__ import annotations

import time

from ..certification import toppra_to_trajectory
from ..planners import Planner, PlanOutput, planner
from ..status import Status


@planner("toppra_path_min_time")
class ToppraPathMinTime(Planner):
    kinds = ("path_min_time",)
    description = "TOPP-RA (toppra) on the case's own path and v/a limits; no jerk limit."

    def accepts(self, case) -> str | None:
        r = super().accepts(case)
        if r:
            return r
        if case.limits.jerk is not None:
            return "TOPP-RA cannot enforce a jerk limit"
        return None

    def relaxable(self, case) -> bool:
        """Runs without the jerk limit (the certificate then measures the jerk)."""
        return super().accepts(case) is None

    def plan(self, case, reference=None) -> PlanOutput:
        import toppra as ta

        from ..adapters import toppra as adapter

        adapter.quiet()
        lim = case.numeric_limits()
        if case.positions is not None:
            path = ta.SplineInterpolator(case.ss(), case.q())
        else:
            path = case.path()  # the exact pieces (toppra has no Bezier or B-spline class)
        tl = case.torque_limits()
        model = None if tl is None else case.dynamics()
        cons = adapter.constraints(lim.velocity, lim.acceleration, torque=tl,
                                   inverse_dynamics=None if model is None else
                                   (lambda q, qd, qdd: model.rne(q, qd, qdd)))
        t0 = time.perf_counter()
        # toppra's own grid (gridpoints=None): what a user gets without choosing one
        inst = adapter.instance(cons, path, parametrizer="ParametrizeConstAccel")
        out = inst.compute_trajectory(case.start_path_velocity, case.end_path_velocity)
        compute_s = time.perf_counter() - t0
        if out is None:
            return PlanOutput(Status.INFEASIBLE, None, lim, solver="toppra",
                              message="TOPP-RA found no parameterization",
                              solver_stats={"compute_s": compute_s})
        traj = toppra_to_trajectory(out, case.joint_names)
        note = "; no jerk limit in TOPP-RA" if lim.jerk is not None else ""
        return PlanOutput(
            Status.FEASIBLE, traj, lim, objective=traj.duration, solver="toppra",
            message="limits enforced at TOPP-RA's grid points only" + note,
            conditions=case.end_conditions(traj),
            metrics={"gridpoints": int(inst.problem_data.gridpoints.size), "path_deviation": 0.0},
            solver_stats={"compute_s": compute_s})
