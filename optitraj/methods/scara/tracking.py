"""Paper 003 §2: PID and computed-torque tracking of the minimum-time quintic on the SCARA.

The case plans the synchronized minimum-time rest-to-rest quintic (``sync_min_time``
fields), then simulates a controller tracking it on the SCARA model of
:mod:`optitraj.robots.scara` with :func:`optitraj.control.simulate`. The returned trajectory
is the (exactly certified) reference; the closed-loop numbers are metrics:

* gains: PID ``w = BW/2, Kp = 6 a w^2, Kv = 3 a w - Fv, Ki = a w^3`` (report rule; the
  triple-pole rule ``Kp = 3 a w^2`` is available), ``a_j = max_q M_jj(q)`` of the nominal
  model; computed torque ``Kp = w^2, Kv = 2 xi w``;
* ``max_abs_error_rad`` per joint against ``error_limit_rad`` (the lab's 0.01 rad), torques,
  and the tracked motion's peak velocity/acceleration ratios to the limits (sampled check);
* variants: ``zoh_rate_hz`` (sampled controller, torque held between samples) and
  ``plant_mismatch`` (the TRUE plant's parameters scaled; the controller keeps the nominal
  model and gains).

The status is ``feasible`` when the error requirement holds, ``infeasible`` (with the worst
joint) when it does not.
"""

from __future__ import annotations

import numpy as np

from ...control import (
    PID,
    ComputedTorque,
    PDLaw,
    SimulationError,
    computed_torque_gains,
    pid_closed_loop_poles,
    pid_gains,
    simulate,
)
from ...planners import Figure, Planner, PlanOutput, planner
from ...robots.scara import Scara
from ...status import Status
from ...verify import verify
from .cases import _PARAMS, TrackingCase  # noqa: F401 (old import path)
from .sync import min_time_sizing, rest_conditions, rest_to_rest


def build_controller(case: TrackingCase, model: Scara):
    """Controller of ``case`` designed on ``model`` (the nominal SCARA) and its gain report."""
    if case.controller == "pid":
        a = model.max_diagonal_inertia()
        kp, kv, ki = pid_gains(a, model.viscous, case.bandwidth, case.pid_rule)
        poles = pid_closed_loop_poles(a, model.viscous, kp, kv, ki)
        info = {"a": a.tolist(), "pid_rule": case.pid_rule,
                "closed_loop_poles": [[[complex(p).real, complex(p).imag] for p in ps]
                                      for ps in poles]}
        return PID(kp, kv, ki), info
    kp, kv = computed_torque_gains(case.bandwidth, case.xi, model.n)
    return ComputedTorque(model, PDLaw(kp, kv)), {"xi": case.xi}


@planner("scara_tracking_sim", default_for=("tracking",))
class ScaraTrackingSim(Planner):
    kinds = ("tracking",)
    description = "Min-time quintic + closed-loop PID / computed-torque simulation (paper 003)."

    def plan(self, case: TrackingCase) -> PlanOutput:
        n = case.n_joints
        qs, qe = case.positions()
        lim = case.numeric_limits(n)
        names = case.names(n)
        s = min_time_sizing(qe - qs, lim.velocity, lim.acceleration, lim.jerk, case.degree)
        ref = rest_to_rest(qs, qe, s.T, case.degree, 0.0, names)
        nominal = Scara()
        plant = Scara(nominal.params.scaled(case.plant_mismatch)) if case.plant_mismatch \
            else nominal
        ctrl, info = build_controller(case, nominal)
        try:
            sim = simulate(plant, ctrl, ref, settle=case.settle_s, zoh_rate=case.zoh_rate_hz)
        except SimulationError as exc:  # (the reference stands; its tracking is not known)
            return PlanOutput(status=Status.TIME_LIMIT if exc.bound else Status.SOLVER_FAILED,
                              trajectory=ref, limits=lim, objective=s.T,
                              solver="closed-form + solve_ivp", message=str(exc),
                              conditions=rest_conditions(0.0, qs) + rest_conditions(s.T, qe),
                              metrics={"min_time_s": s.T, "controller": case.controller})
        tracked = verify(sim.actual(), lim)
        err = sim.max_abs_error
        metrics = {"min_time_s": s.T, "controller": case.controller,
                   "bandwidth_rad_s": case.bandwidth,
                   "mode": "continuous" if case.zoh_rate_hz is None
                   else f"zoh {case.zoh_rate_hz:g} Hz",
                   "plant_mismatch": dict(case.plant_mismatch or {}),
                   **sim.summary(), **info,
                   "max_abs_error_overall_rad": float(err.max()),
                   "error_limit_rad": case.error_limit_rad,
                   "tracked_velocity_ratio": tracked.ratios["velocity"].tolist(),
                   "tracked_acceleration_ratio": tracked.ratios["acceleration"].tolist()}
        status = Status.FEASIBLE
        msg = (f"{metrics['mode']} {case.controller}: max |q* - q| = "
               f"[{', '.join(f'{x:.3g}' for x in err)}] rad, max |tau| = "
               f"[{', '.join(f'{x:.3g}' for x in sim.max_abs_torque)}] N m")
        if case.error_limit_rad is not None:
            metrics["meets_error_limit"] = bool(err.max() <= case.error_limit_rad)
            if not metrics["meets_error_limit"]:
                j = int(np.argmax(err))
                status = Status.INFEASIBLE
                msg = (f"{msg}; tracking error of {names[j]} reaches {err[j]:.4g} rad, above the "
                       f"required {case.error_limit_rad:g} rad")
        title = (f"{case.name}: {case.controller}, BW {case.bandwidth:g} rad/s, "
                 f"{metrics['mode']}" + (", plant mismatch" if case.plant_mismatch else ""))

        return PlanOutput(status=status, trajectory=ref, limits=lim, objective=s.T,
                          solver="closed-form + solve_ivp", message=msg,
                          conditions=rest_conditions(0.0, qs) + rest_conditions(s.T, qe),
                          metrics=metrics,
                          artifacts={"figures": {f"{case.name}_tracking.png": Figure(
                              "tracking", {"result": sim, "title": title})},
                                     "simulation": sim})
