"""Active-compliance experiments of paper 004 §5.2 as cases (kind ``compliance_sim``).

The simulation itself is :func:`optitraj.control.compliance.simulate`; this module declares
the case, runs it and reports the numbers (max contact force, when the threshold is reached,
how far the arm yields, when it rejoins the plan). The returned trajectory is the simulated
end-effector position (x, y, z in m) -- a ``SampledTrajectory`` at the control rate, so its
certificate is ``sampled`` at that resolution.
"""

from __future__ import annotations

import numpy as np

from ...planners import Figure, Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import SampledTrajectory
from ...verify import Limits
from .cases import (  # noqa: F401  (re-exported: the case models live in cases.py)
    AdmittanceSpec,
    ComplianceCase,
    PlantSpec,
    PushSpec,
    WallSpec,
)

AXIS = {"x": 0, "y": 1, "z": 2}


def run(case: ComplianceCase):
    from ...control.compliance import AdmittanceParams, PlantParams, Push, Wall, line_plan, simulate

    a, p = case.admittance, case.plant
    adm = AdmittanceParams(np.broadcast_to(np.asarray(a.f_min, float), (3,)), a.k_hi, a.k_lo,
                           a.f_sat, a.tau_b, 0.0, a.v_max, a.a_max)
    plant = PlantParams(p.mass, p.k_c, p.d_c, p.dt, p.substeps, p.noise, p.seed)
    env = []
    if case.wall is not None:
        w = case.wall
        env.append(Wall(AXIS[w.axis], w.position, w.stiffness, w.damping,
                        1.0 if w.side == "above" else -1.0))
    if case.push is not None:
        env.append(Push(AXIS[case.push.axis], case.push.force, case.push.t_on, case.push.t_off,
                        case.push.ramp))
    plan = line_plan(case.line_from, case.line_to, case.t_start, case.move_time)
    return simulate(plan, case.duration, env, adm, plant), adm


def _metrics(case: ComplianceCase, log, adm) -> dict:
    fmin = np.broadcast_to(np.asarray(adm.f_min, float), (3,))
    m = {"max_contact_force_N": float(np.max(np.linalg.norm(log.f_true, axis=1))),
         "max_contact_force_per_axis_N": np.max(np.abs(log.f_true), axis=0).tolist(),
         "max_deviation_from_plan_m": np.max(np.abs(log.x - log.plan), axis=0).tolist(),
         "eq14_holds": log.eq14_holds(fmin), "control_period_s": log.params["dt"]}
    over = np.abs(log.f_meas) > fmin
    if over.any():
        i = int(np.argmax(over.any(axis=1)))
        m["t_threshold_s"] = float(log.t[i])
        m["threshold_axes"] = [n for n, j in AXIS.items() if over[:, j].any()]
    if case.wall is not None:
        j = AXIS[case.wall.axis]
        k = int(np.argmax(log.x[:, j] * (1 if case.wall.side == "above" else -1)))
        m["wall_axis_peak_s"] = float(log.t[k])
        m["wall_axis_backoff_m"] = float(abs(log.x[k, j] - log.x[-1, j]))
        m["wall_axis_final_gap_to_plan_m"] = float(abs(log.plan[-1, j] - log.x[-1, j]))
        others = [i for i in range(3) if i != j]
        m["other_axes_max_tracking_error_m"] = float(np.max(np.abs(log.x - log.plan)[:, others]))
    if case.push is not None:
        rj = log.rejoin_time(case.push.t_off)
        m["t_release_s"] = case.push.t_off
        m["t_rejoin_s"] = rj
        m["rejoin_after_release_s"] = None if rj is None else rj - case.push.t_off
        j = AXIS[case.push.axis]
        dev = (log.x[:, j] - log.plan[:, j]) * np.sign(case.push.force)
        m["max_yield_along_push_m"] = float(dev.max())
    return m


@planner("active_compliance", default_for=("compliance_sim",))
class ActiveCompliance(Planner):
    kinds = ("compliance_sim",)
    description = "Trajectory following with threshold admittance (paper 004 §4), point-mass sim."

    def plan(self, case: ComplianceCase) -> PlanOutput:
        from ...control import SimulationError

        try:
            log, adm = run(case)
        except SimulationError as exc:
            return PlanOutput(Status.TIME_LIMIT if exc.bound else Status.SOLVER_FAILED, None,
                              solver="fixed-step simulation", message=str(exc))
        traj = SampledTrajectory(log.t, log.x, log.v, log.a, joint_names=("x", "y", "z"))
        return PlanOutput(Status.FEASIBLE, traj, limits=Limits(velocity=np.full(3, case.velocity_limit)),
                          solver="fixed-step simulation", metrics=_metrics(case, log, adm),
                          artifacts={"unit": "m", "log": log, "figures": {f"{case.name}_compliance.png": Figure(
                              "compliance", {"name": case.name, "log": log, "adm": adm})}})
