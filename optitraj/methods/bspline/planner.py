"""Paper 001: door-type pick-and-place of a 6-RSS robot with k-degree B-splines, optimized for
joint jerk (eq. 18), deformation (eq. 23/29) or both (eq. 31) over the time allocation.

The 6-D pose ``(x, y, z, alpha, beta, gamma)`` is interpolated in OPERATING space through the key
poses ``p0, p1, p3, p5, p6`` at times from the allocation ``(T1, T2, T2, T1)`` (or four free
durations), by a clamped degree-k B-spline with zero end velocity/acceleration/jerk as far as
the degree carries them. The joint trajectory is the IK of that spline: not a polynomial, so it
is returned as a :class:`~optitraj.trajectory.SampledTrajectory` whose velocity, acceleration
and jerk are exact at every sample (CasADi AD through the IK) and certified at the stated
sampling resolution. ``space: joint`` interpolates the IK of the key poses instead (an exact
piecewise polynomial) and reports the end-effector deviation this causes.

The decision variables are the segment durations; IPOPT (limited-memory Hessian) minimizes the
chosen index subject to eq. (19) at Gauss nodes of every knot span. ``kappa_def = min(kappa_1,
kappa_2)`` is minimized exactly by solving the two smooth subproblems and keeping the better one.
"""

from __future__ import annotations

import time

import numpy as np

from ...backends import WALL_LIMITS, case_ipopt_options
from ...curves.bspline import interpolate
from ...planners import Figure, Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import SampledTrajectory
from ...verify import Limits, extrema
from .cases import TABLE4, DoorCase, DoorLimits  # noqa: F401  (TABLE4: benchmarks import it here)
from .door import (
    DEG,
    JointJet,
    allocation_program,
    deformation_indices,
    door_key_poses,
    joint_jet,
)

JOINTS = tuple(f"theta{i + 1}" for i in range(6))
# Why: the NLP imposes the pose-angle bound at 16 points per knot span; between them the exact
# polynomial can exceed it by ~0.1 deg, so the NLP uses a bound this much tighter and the exact
# check afterwards (pose spline = piecewise polynomial) certifies the true bound.
ANGLE_BACKOFF_DEG = 0.25
# metric -> its change (%) against the no-opt reference, reported on every case
CHANGES = (("max_j_deg_s3", "max_j_change_pct"),
           ("max_j_interior_deg_s3", "max_j_interior_change_pct"),
           ("max_tau_Nm", "max_tau_change_pct"), ("kappa_jerk", "kappa_jerk_change_pct"))
REFERENCE_KEYS = ("T1_s", "T2_s", "max_j_deg_s3", "max_j_interior_deg_s3", "max_tau_Nm",
                  "kappa_jerk", "kappa_dz_mm")


def _limits_dict(L: DoorLimits) -> dict:
    return {"velocity": L.velocity, "acceleration": L.acceleration, "torque": L.torque,
            "position": tuple(np.deg2rad(L.position_deg)),
            "angle": np.deg2rad(L.angle_deg - ANGLE_BACKOFF_DEG), "reach": L.reach}


def joint_motion(curve, jet: JointJet, samples: int, key_times: np.ndarray):
    """IK jets of the pose spline on a grid containing the key times -> dict of arrays."""
    t = np.unique(np.concatenate([np.linspace(0, curve.duration, samples), key_times]))
    x = [curve(t, r) for r in range(4)]
    out = jet(*x)
    out["t"], out["pose"] = t, x[0]
    return out


def kappa_jerk_gauss(curve, jet: JointJet, n: int = 24) -> float:
    """eq. (18) in deg/s^3 * s^0.5 by n-point Gauss-Legendre per knot span."""
    xg, wg = np.polynomial.legendre.leggauss(n)
    knots = np.unique(curve.knots) * curve.duration
    total = 0.0
    for a, b in zip(knots[:-1], knots[1:]):
        t = a + (xg + 1) / 2 * (b - a)
        j = jet(*[curve(t, r) for r in range(4)])["jerk"] * DEG
        total += np.sum(wg[:, None] * (b - a) / 2 * j**2) / 6.0
    return float(np.sqrt(total))


def interior_peak(values: np.ndarray) -> float:
    """Largest interior local maximum of ``|values[:, i]|`` over the columns ``i``.

    A sample ``m`` (``0 < m < N-1``) counts when ``|v[m]| >= |v[m-1]|`` and ``|v[m]| >= |v[m+1]|``
    in the same column. Why: a quintic spline cannot zero the jerk at ``t = 0`` and ``t = T``,
    so for ``k = 5`` the overall maximum often sits at the end instants, where no allocation of
    the key times can lower it; this is the peak of the motion BETWEEN them (the end values and
    the monotone flanks leading to them are excluded). Returns 0 when no column has one.
    """
    a = np.abs(np.asarray(values, float))
    if a.shape[0] < 3:
        return 0.0
    mid = a[1:-1]
    is_peak = (mid >= a[:-2]) & (mid >= a[2:])
    return float(np.max(np.where(is_peak, mid, 0.0)))


def evaluate_allocation(case: DoorCase, P, h, jet) -> dict:
    """Spline, joint motion and every index of the paper for one allocation."""
    times = np.concatenate([[0.0], np.cumsum(h)])
    curve, C = interpolate(P, times, case.degree)
    mot = joint_motion(curve, jet, case.samples, times)
    k1, k2, margin = deformation_indices(np.linalg.inv(C))
    pose_traj = curve.to_trajectory(("x", "y", "z", "alpha", "beta", "gamma"))
    ex = extrema(pose_traj, max_order=0)
    m = {"T1_s": float(h[0]), "T2_s": float(h[1]), "durations_s": h.tolist(),
         "max_v_deg_s": float(np.abs(mot["velocity"]).max() * DEG),
         "max_a_deg_s2": float(np.abs(mot["acceleration"]).max() * DEG),
         "max_j_deg_s3": float(np.abs(mot["jerk"]).max() * DEG),
         "max_j_interior_deg_s3": interior_peak(mot["jerk"]) * DEG,
         "max_tau_Nm": float(np.abs(mot["torque"]).max()),
         "kappa_jerk": kappa_jerk_gauss(curve, jet), "kappa_1": k1, "kappa_2": k2,
         "kappa_def": min(k1, k2), "diag_dominance_margin": margin,
         "kappa_dz_mm": float((ex.maximum["position"][2] - P[2, 2]) * 1e3),
         "pose_angle_range_deg": [float(np.rad2deg(ex.minimum["position"][3:].min())),
                                  float(np.rad2deg(ex.maximum["position"][3:].max()))],
         "max_reach_ratio": float(mot["reach"].max())}
    return {"curve": curve, "C": C, "motion": mot, "metrics": m, "times": times}


def _leaves_workspace(mot: dict) -> str | None:
    bad = ~np.all(np.isfinite(mot["theta"]), axis=1)
    if bad.any():
        t = float(mot["t"][np.argmax(bad)])
        return (f"the pose spline leaves the robot's workspace at t = {t:.4g} s (inverse "
                "kinematics has no solution); move path.z0 or shorten path.b_a")
    return None




def _optimize(case: DoorCase, P, jet, h0, ref):
    """IPOPT over the allocation for every xi; returns (h, runs, sweep) or a failure message."""
    lim = _limits_dict(case.limits)
    xis = case.xi_def if isinstance(case.xi_def, list) else [case.xi_def]
    pick = xis[-1] if case.xi_report is None else case.xi_report
    # kappa_def = min(kappa_1, kappa_2): the minimum over T of a monotone function of
    # min(kappa_1, kappa_2) is the better of the two smooth subproblems (exact, no min()).
    branches = (0,) if case.objective == "min_jerk" else (1, 2)
    runs, sweep, h, chosen = [], [], h0, None
    deadline = None if case.time_limit_s is None else time.perf_counter() + case.time_limit_s
    for xi in xis:
        best = None
        for br in branches:
            r = allocation_program(P, case.degree, jet, objective=case.objective,
                                   allocation=case.allocation, T_total=case.T_total, h0=h,
                                   limits=lim, xi_def=xi, kappa_branch=br, n_gauss=case.n_gauss,
                                   kappa_jerk_ref=ref, ipopt_options=case_ipopt_options(case))
            runs.append({"xi_def": xi, "kappa_branch": br, "status": r.return_status,
                         "iterations": r.iterations, "objective": r.objective,
                         "durations_s": r.durations.tolist()})
            if not r.success:
                st = Status.TIME_LIMIT if r.return_status in WALL_LIMITS else Status.SOLVER_FAILED
                return None, runs, sweep, (st, f"IPOPT: {r.return_status} (xi={xi}, kappa branch {br})")
            if deadline is not None and time.perf_counter() > deadline:
                return None, runs, sweep, (Status.TIME_LIMIT, f"time limit of {case.time_limit_s:g} s "
                                           f"reached after {len(runs)} IPOPT solve(s)")
            if best is None or r.objective < best.objective:
                best = r
        h = best.durations  # warm start of the next xi
        if np.isclose(xi, pick):
            chosen = h
        if len(xis) > 1:
            ev = evaluate_allocation(case, P, h, jet)["metrics"]
            sweep.append({key: ev[key] for key in ("T1_s", "T2_s", "max_j_deg_s3",
                                                    "max_j_interior_deg_s3", "max_tau_Nm",
                                                    "kappa_dz_mm", "kappa_def", "kappa_1",
                                                    "kappa_2")}
                         | {"xi_def": xi})
    return chosen, runs, sweep, None


@planner("bspline_jerk_deformation", default_for=("door_bspline",))
class BSplineJerkDeformation(Planner):
    kinds = ("door_bspline",)
    description = "Paper 001: operating-space B-spline door path, jerk/deformation allocation."
    uses_solver_options = True

    def plan(self, case: DoorCase) -> PlanOutput:
        from ...robots.rss_parallel import RSSParallel

        robot = RSSParallel()
        jet = joint_jet(robot)
        P = door_key_poses(case.path.b_a, case.path.h_a, case.path.blend, case.path.z0,
                           np.asarray(case.path.rotations_deg))
        with np.errstate(invalid="ignore"):
            reach0 = robot.reach_margin(tuple(P.T))
        if np.any(~(reach0 > 0)):
            return PlanOutput(Status.INFEASIBLE, None, message="a key pose is out of the "
                              f"robot's reach (margins {np.round(reach0.min(axis=0), 3)}); "
                              "move path.z0 or shorten path.b_a")
        h0 = np.array([case.T1, case.T2, case.T2, case.T1])
        if case.space == "joint":
            from .joint import joint_space_plan

            return joint_space_plan(case, robot, jet, P, h0)
        with np.errstate(invalid="ignore"):
            ev0 = evaluate_allocation(case, P, h0, jet)
        why = _leaves_workspace(ev0["motion"])
        if why:
            return PlanOutput(Status.INFEASIBLE, None, message="initial allocation: " + why)
        runs, sweep, h = [], [], h0
        if case.objective != "none":
            h, runs, sweep, fail = _optimize(case, P, jet, h0, ev0["metrics"]["kappa_jerk"])
            if h is None:
                status, why = fail
                return PlanOutput(status, None, solver="ipopt", message=why, solver_stats={"runs": runs})
        ev = evaluate_allocation(case, P, h, jet) if runs else ev0
        mot, m = ev["motion"], dict(ev["metrics"])
        m0 = ev0["metrics"]
        # Changes against the no-opt reference: the same path and degree at the case's own
        # (T1, T2, T2, T1), i.e. exactly what `objective: none` with these fields returns.
        # Why computed here and not across cases: each optimized result then carries its own
        # reference, so a single case (or a sweep point) is self-contained.
        m["reference"] = {key: m0[key] for key in REFERENCE_KEYS}
        for key, name in CHANGES:  # None if the reference is 0 (e.g. no interior peak)
            m[name] = 100.0 * (m[key] - m0[key]) / m0[key] if m0[key] > 0 else None
        if sweep:
            m["xi_sweep"] = sweep
        m["ipopt"] = runs
        m["robot"] = robot.describe()
        m["certificate_resolution_s"] = float(np.max(np.diff(mot["t"])))
        traj = SampledTrajectory(mot["t"], mot["theta"], mot["velocity"], mot["acceleration"],
                                 mot["jerk"], JOINTS)
        L = case.limits
        limits = Limits(np.tile(np.deg2rad(L.position_deg), (6, 1)), np.full(6, L.velocity),
                        np.full(6, L.acceleration))
        status, msg = (Status.OPTIMAL if runs else Status.FEASIBLE), ""
        # limits the joint-space verifier cannot see: torque (on the samples) and the pose
        # angles (exact: the pose spline is a piecewise polynomial)
        worst_angle = max(abs(a) for a in m["pose_angle_range_deg"])
        if m["max_tau_Nm"] > L.torque:
            status, msg = Status.INFEASIBLE, (f"torque reaches {m['max_tau_Nm']:.4g} N m, "
                                              f"limit {L.torque} (limits.torque)")
        elif worst_angle > L.angle_deg * (1 + 1e-9):
            status, msg = Status.INFEASIBLE, (f"a platform angle reaches {worst_angle:.4g} deg, "
                                              f"limit {L.angle_deg} (limits.angle_deg)")
        q_key = np.array(robot.ik(tuple(P.T))).T  # independent: IK of the key poses
        conds = [(float(tk), 0, q_key[i]) for i, tk in enumerate(ev["times"])]
        conds += [(0.0, 1, np.zeros(6)), (float(case.T_total), 1, np.zeros(6))]
        return PlanOutput(status, traj, limits=limits, objective=None, solver=(
            "ipopt" if runs else "closed-form"), message=msg, metrics=m,
            conditions=conds, fixed_timing=not runs, solver_stats={"runs": runs},
            artifacts={"unit": "rad", "figures": {
                f"{case.name}_path.png": Figure("door_path", {"name": case.name, "ev": ev, "P": P}),
                f"{case.name}_joints.png": Figure("door_joints", {"name": case.name, "ev": ev, "mot": mot})}})
