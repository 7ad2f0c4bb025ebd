"""Paper 000 §5: PV / PA / PVA mixing control tracking the optimized minimum-time motion.

The case carries the boundary states and limits of a ``min_time_p2p`` motion of ONE
manipulator (theta1, d1, d2), plans the synchronized minimum-time no-overshoot quintic with
the existing planner (:func:`~optitraj.methods.min_time.min_time_ipopt` or
``min_time_fast``), and simulates each mixing variant (:mod:`optitraj.control.mixing`) on the
rigid-body arm of :mod:`optitraj.robots.power_cable` in three scenarios:

* ``nominal``: exact model, the arm starts on the reference;
* ``initial_error``: exact model, the arm starts at ``q*(0) - initial_error`` (velocity
  ``qd*(0) - initial_velocity_error``);
* ``mismatch``: the TRUE arm carries ``payload_factor`` x the payload the controller's model
  assumes (e.g. 1.2 = +20 %), starting on the reference.

The returned trajectory is the reference (exact, certified by ``solve()``). The closed-loop
numbers go into ``metrics["mixing"][variant][scenario]``: max |e| per joint (SI and case
units), max |tau|, and the sampled certification of the TRACKED motion against the case's
limits (:func:`optitraj.verify.verify` on ``SimulationResult.actual()``, resolution
``sample_dt_s``): ``within_limits``, ratios, worst violation. With
``require_within_limits: true`` a violation makes the case ``infeasible``.
"""

from __future__ import annotations

import numpy as np

from ...control import SimulationError, simulate
from ...control import sim as sim_module
from ...control.mixing import MixingControl, mixing_law
from ...planners import Figure, Planner, PlanOutput, planner
from ...robots.power_cable import PowerCableArm
from ...status import Status
from ...trajectory import SampledTrajectory, Trajectory
from ...verify import Limits, verify
from ..min_time import min_time_fast, min_time_ipopt
from ..min_time.cases import assemble, precheck
from .cases import SCENARIOS, MixingControlCase


def plan_reference(case: MixingControlCase):
    """(Trajectory or None, Status, tm, message): the synchronized min-time reference."""
    s0, s1 = case.states()
    lim = case.numeric_limits().for_joints(3)
    k = case.reference_limit_scale
    plan_lim = Limits(lim.position, *(None if getattr(lim, q) is None else getattr(lim, q) * k
                                      for q in ("velocity", "acceleration", "jerk")))
    reasons = precheck(s0, s1, plan_lim, True, case.joint_names)
    if reasons:
        return None, Status.INFEASIBLE, None, "; ".join(reasons)
    if np.all(s0 == s1) and np.all(s0[:, 1:] == 0):
        return None, Status.INVALID, None, "start equals end and every joint is at rest: " \
            "nothing to track"
    fn = min_time_ipopt if case.reference_planner == "min_time_ipopt" else min_time_fast
    tm, st, info = fn(s0, s1, plan_lim, True, case.degree)
    if tm is None or not st.ok:
        return None, st, None, str(info.get("message", "reference planning failed"))
    traj, conds = assemble(s0, s1, np.array([float(tm)]), [np.arange(3)], case.degree,
                           case.joint_names)
    return (traj, conds), st, float(tm), ""


class PolyReference:
    """Fast stand-in for a ONE-segment :class:`Trajectory` as a simulation reference.

    Why: ``simulate`` samples the reference three times per right-hand-side evaluation and
    ``Trajectory.sample`` (general piecewise, vectorised) costs ~70 us per call, most of a
    simulation's time; a single polynomial per joint evaluated by Horner is ~10x faster.
    Outside ``[t0, tf]`` the end position is held and the derivatives are zero, as
    ``simulate`` does for a ``Trajectory``.
    """

    def __init__(self, traj: Trajectory):
        if traj.n_segments != 1:
            raise ValueError("PolyReference takes a one-segment trajectory")
        self.t0, self.tf, self.n_joints = float(traj.t0), float(traj.tf), traj.n_joints
        self.joint_names = tuple(traj.joint_names)
        c = np.asarray(traj.coeffs[0], float)  # (n, K+1), ascending powers of t - t0
        self._c = [c]
        for _ in range(2):
            c = c[:, 1:] * np.arange(1, c.shape[1])
            self._c.append(c if c.shape[1] else np.zeros((self.n_joints, 1)))
        self._end = traj.sample(self.tf, 0)

    def sample(self, t, order: int = 0) -> np.ndarray:
        """Order 0..2 at a scalar time (shape (n,)) or at times (N,) (shape (N, n))."""
        if np.ndim(t) != 0:
            return np.array([self.sample(float(x), order) for x in np.asarray(t, float)])
        t = float(t)
        if t < self.t0 or t > self.tf:
            if order:
                return np.zeros(self.n_joints)
            return self._c[0][:, 0].copy() if t < self.t0 else self._end.copy()
        c, tau = self._c[order], t - self.t0
        r = c[:, -1].copy()
        for j in range(c.shape[1] - 2, -1, -1):
            r = r * tau + c[:, j]
        return r


def run_scenario(ref: Trajectory, model: PowerCableArm, plant: PowerCableArm, variant: str,
                 case: MixingControlCase, q0, qd0, max_evaluations: int | None = None):
    """Simulate one variant; returns the SimulationResult."""
    edot0 = ref.sample(ref.t0, 1) - qd0
    law = mixing_law(variant, case.bandwidth, case.pva_x, 3, edot0=edot0)
    ctrl = MixingControl(model, law)
    # Why these tolerances: 1e-9 keeps the nominal (exact-model) error at the 1e-10 level,
    # far below every effect studied, at ~1 s per simulation.
    fast = PolyReference(ref) if ref.n_segments == 1 else ref
    return simulate(plant, ctrl, fast, q0=q0, qd0=qd0, settle=case.settle_s,
                    dt_out=case.sample_dt_s, rtol=1e-9, atol=1e-11,
                    max_evaluations=max_evaluations)


def tracked_check(sim, lim: Limits, scales: np.ndarray, t_transient: float) -> dict:
    """Sampled certification of the tracked motion + error numbers (JSON-able).

    ``within_limits`` is the check of the WHOLE simulated motion; ``*_after_transient`` are
    the same quantities for ``t >= t0 + t_transient`` only (how the motion behaves once the
    start transient has decayed; not a certificate of the whole motion).
    """
    v = verify(sim.actual(), lim)
    late = sim.t >= sim.t[0] + t_transient
    vl = verify(SampledTrajectory(sim.t[late], sim.q[late], sim.qd[late], sim.qdd[late]), lim)
    worst = max(v.violations, key=lambda x: getattr(x, "excess", 0.0), default=None)
    return {"max_abs_error_si": sim.max_abs_error.tolist(),
            "max_abs_error": (sim.max_abs_error / scales).tolist(),
            "final_abs_error": (np.abs(sim.final_error) / scales).tolist(),
            "max_abs_torque": sim.max_abs_torque.tolist(),
            "within_limits": bool(v.certified),
            "check_method": v.method, "check_resolution_s": v.resolution,
            "ratios": {k: np.round(r, 6).tolist() for k, r in v.ratios.items()},
            "worst_ratio": float(v.worst_ratio),
            "transient_s": float(t_transient),
            "within_limits_after_transient": bool(vl.certified),
            "ratios_after_transient": {k: np.round(r, 6).tolist() for k, r in vl.ratios.items()},
            "max_abs_error_after_transient": (np.max(np.abs(sim.error[late]), axis=0)
                                              / scales).tolist(),
            "worst_violation": None if worst is None else {
                k: (float(x) if isinstance(x, (float, np.floating)) else x)
                for k, x in worst.__dict__.items()}}


def _describe(scen: str, r: dict) -> str:
    err = ", ".join(f"{x:.3g}" for x in r["max_abs_error"])
    if r["within_limits"]:
        return f"{scen}: max|e| = [{err}] within limits"
    late = ", within after the transient" if r["within_limits_after_transient"] else ""
    return f"{scen}: max|e| = [{err}] leaves limits (worst ratio {r['worst_ratio']:.3g}){late}"


@planner("mixing_control_sim", default_for=("mixing_control",))
class MixingControlSim(Planner):
    kinds = ("mixing_control",)
    description = "Min-time reference + PV / PA / PVA mixing-control simulation (paper 000 §5)."

    def plan(self, case: MixingControlCase) -> PlanOutput:
        lim = case.numeric_limits().for_joints(3)
        out, st, tm, msg = plan_reference(case)
        if out is None:
            return PlanOutput(st if st != Status.OPTIMAL else Status.SOLVER_FAILED, None, lim,
                              message=f"reference: {msg}")
        ref, conds = out
        sc = case.scales
        model = PowerCableArm()
        plants = {"nominal": model, "initial_error": model,
                  "mismatch": model.with_payload_factor(case.payload_factor)}
        q_start, qd_start = ref.sample(ref.t0, 0), ref.sample(ref.t0, 1)
        e0 = np.asarray(case.initial_error, float) * sc
        ev0 = np.zeros(3) if case.initial_velocity_error is None else \
            np.asarray(case.initial_velocity_error, float) * sc
        starts = {"nominal": (q_start, qd_start), "mismatch": (q_start, qd_start),
                  "initial_error": (q_start - e0, qd_start - ev0)}
        t_tr = 10.0 / case.bandwidth if case.transient_s is None else case.transient_s
        results, sims = {}, {}
        # Why one budget for the case: its simulations (variants x scenarios) share the bound
        # of one simulation, so that a long motion is refused once, not 9 times in a row
        left = sim_module.MAX_RHS_EVALUATIONS
        for var in case.variants:
            law = mixing_law(var, case.bandwidth, case.pva_x, 3)
            results[var] = {"gains": law.describe(),
                            "poles_joint1": sorted(np.round(np.real(law.poles()[0]), 4).tolist())}
            for scen in SCENARIOS:
                try:
                    sim = run_scenario(ref, model, plants[scen], var, case, *starts[scen],
                                       max_evaluations=max(left, 1))
                    left -= sim.nfev
                except SimulationError as exc:  # (the reference stands, untracked)
                    shared = (f" (what was left of the {sim_module.MAX_RHS_EVALUATIONS} steps "
                              "the case's simulations share)" if exc.bound else "")
                    return PlanOutput(Status.TIME_LIMIT if exc.bound else Status.SOLVER_FAILED,
                                      ref, lim, objective=tm, conditions=conds,
                                      solver=f"{case.reference_planner} + solve_ivp",
                                      message=f"{var.upper()} {scen}: {exc}{shared}",
                                      metrics={"min_time_s": tm})
                sims[(var, scen)] = sim
                results[var][scen] = tracked_check(sim, lim, sc, t_tr)
        bad = [(v, s) for v in case.variants for s in SCENARIOS
               if not results[v][s]["within_limits"]]
        units = case.units if isinstance(case.units, list) else [case.units] * 3
        lines = [f"{v.upper()} " + "; ".join(_describe(s, results[v][s]) for s in SCENARIOS)
                 for v in case.variants]
        message = (f"reference tm = {tm:.4g} s; errors in {units}; " + " | ".join(lines))
        status = st
        if case.require_within_limits and bad:
            status = Status.INFEASIBLE
            message = f"tracked motion leaves its limits in {bad}; " + message
        metrics = {"min_time_s": tm, "reference_planner": case.reference_planner,
                   "reference_limit_scale": case.reference_limit_scale,
                   "bandwidth_rad_s": case.bandwidth, "pva_x": case.pva_x,
                   "payload_factor": case.payload_factor, "units": units,
                   "model": model.params.__dict__ | {"viscous": list(model.params.viscous)},
                   "scenarios": list(SCENARIOS), "mixing": results,
                   "tracked_within_limits": {f"{v}/{s}": results[v][s]["within_limits"]
                                             for v in case.variants for s in SCENARIOS}}

        figures = {f"{case.name}_mixing.png": Figure("mixing_summary", {
            "sims": sims, "variants": case.variants, "scenarios": SCENARIOS,
            "names": case.joint_names, "units": units, "scales": sc,
            "title": f"{case.name}: mixing control, w = {case.bandwidth:g} rad/s"})}
        for v in case.variants:
            figures[f"{case.name}_mixing_{v}.png"] = Figure("mixing_variant", {
                "sims": {s: sims[(v, s)] for s in SCENARIOS}, "names": case.joint_names,
                "units": units, "scales": sc, "title": f"{case.name}: {v.upper()} mixing control"})
        return PlanOutput(status=status, trajectory=ref, limits=lim, objective=tm,
                          solver=f"{case.reference_planner} + solve_ivp", message=message,
                          conditions=conds, metrics=metrics,
                          artifacts={"figures": figures, "simulations": sims})
