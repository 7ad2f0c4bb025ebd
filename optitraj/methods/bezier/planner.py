"""Real-time replanning with minimum-bending cubic Bezier curves (paper 004 §3, §5.1).

Each segment goes from waypoint i (pose, linear velocity V_i, angular velocity w_i) to
waypoint i+1, as it would be replanned at the moment waypoint i+1 becomes the target:

* position: cubic Bezier of eq. (1) with the bending-minimal k of eq. (3), clamped to
  ``k >= k_min`` (eq. 5) -- closed form (``bezier_closed_form``) or a CVXPY/Clarabel QP
  (``bezier_qp``, also with separate kA, kB and bounds);
* orientation: spherical Bezier (eq. 7, de Casteljau with slerp) with inner orientations of
  eq. (8) (deceleration angles, ``inner_orientation: deceleration``) or eq. (6) (same k,
  ``inner_orientation: k``);
* time: see :mod:`.timing`; position and orientation are timed separately
  and the shorter one is re-timed to the longer one (§5.1).

What the returned trajectory holds: its joints are the Cartesian axes ``x, y, z`` in m (exact
piecewise polynomial, verified exactly against per-axis velocity/acceleration limits). The
orientation is not polynomial; it is in ``artifacts["orientation"]`` (a callable
``t -> (quaternions (N, 4), angular velocity (N, 3))``), written to ``<case>_orientation.csv``
(quaternion, rotation vector, world angular velocity), and its sampled peak angular speed is
in the metrics with its resolution.
"""

from __future__ import annotations

import numpy as np

from ...curves import quaternion as qt
from ...curves.bezier import (
    SphericalBezier,
    bending_energy_k,
    boundary_feasible_k,
    compose,
    deceleration_angle,
    inner_orientations,
    optimal_k,
    position_bezier,
)
from ...planners import Figure, Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import concatenate
from ...verify import Limits, exact_peaks
from . import timing
from .cases import AngularSpec, BezierReplanCase, BezierWaypoint, CartesianLimits  # noqa: F401
from .timing import AXES, SegmentInfeasible, SegmentPlan


def _guarded(fn):
    try:
        return fn()
    except SegmentInfeasible as exc:
        return PlanOutput(Status.INFEASIBLE, None, message=str(exc))


def _rate(v, k):
    return 1.0 / (3.0 * k) if np.linalg.norm(v) > 0 else 0.0


def k_floor_for(a: dict, b: dict, case: BezierReplanCase) -> tuple[float, str]:
    """Lower bound on k for one segment: k_min, or (``k_floor: limits``) the smallest k whose
    boundary curvature the acceleration limit allows (:func:`boundary_feasible_k`)."""
    if case.k_floor == "limits":
        p0, p1, v0, v1 = a["p"], b["p"], a["v"], b["v"]
        kf = boundary_feasible_k(p0, p1, v0, v1, case.amax(), case.k_min) or case.k_min
        # Why the scan: the interior may be too curved for the boundary speeds too; the first
        # k (x1.25 steps) for which TOPP-RA finds a time law that passes its check is the floor
        for _ in range(16):
            k = optimal_k(p0, p1, v0, v1, kf).k
            curve = position_bezier(p0, p1, v0, v1, k)
            res = timing.toppra_law(curve, _rate(v0, k), _rate(v1, k), case.vmax(), case.amax())
            if res is not None and res.passed:
                break
            kf = k * 1.25
        if kf > case.k_min * (1 + 1e-12):
            return kf, (f"k floor raised to {kf:.4g} s (curvature vs acceleration limit at "
                        "the boundary speeds; k_floor: limits)")
    return case.k_min, ""


def _handles(a: dict, b: dict, case: BezierReplanCase, k_override, name: str):
    """The handle parameters ``ks`` of one segment, the closed-form choice and the notes."""
    notes: list[str] = []
    k_lo, note = k_floor_for(a, b, case)
    notes += [f"{name}: {note}"] if note else []
    kc = optimal_k(a["p"], b["p"], a["v"], b["v"], k_lo)
    if k_override is None:
        ks = (kc.k,)
        if kc.note:
            notes.append(f"{name}: {kc.note}")
    else:
        ks = tuple(float(x) for x in k_override)
        if any(abs(k - k_lo) <= 1e-7 * max(1.0, k_lo) for k in ks):
            notes.append(f"{name}: QP handle parameter on its lower bound {k_lo:.4g}")
    return ks, kc, notes


def _position_law(curve, s0: float, s1: float, case: BezierReplanCase, name: str):
    """The position time law ``(law, used, notes)``: the natural (closed-form) timing where
    it is within the limits (or asked for), else TOPP-RA's."""
    vmax, amax = case.vmax(), case.amax()
    if case.time_law in ("auto", "closed_form"):
        Tn = timing.natural_duration(s0, s1)
        if Tn is None:
            T = timing.rest_to_rest_duration(curve, vmax, amax)
            return timing.rate_profile(0.0, 0.0, T), "closed_form", []
        cand = timing.rate_profile(s0, s1, Tn)
        if timing.within_limits(compose(curve, cand), vmax, amax):
            return cand, "closed_form", []
        if case.time_law == "closed_form":
            return cand, "closed_form", ["natural timing violates a Cartesian limit "
                                         "(use time_law: auto/toppra)"]
    res = timing.toppra_law(curve, s0, s1, vmax, amax)
    if res is None:
        raise SegmentInfeasible(f"segment {name}: TOPP-RA found no time law within the Cartesian "
                                f"limits from path rate {s0:.4g} to {s1:.4g} 1/s (the end "
                                "curvature needs more acceleration; raise k_min or the "
                                "acceleration limit)")
    notes = [] if res.passed else [
        f"{name}: TOPP-RA's law exceeds a Cartesian limit even at margin {res.margin:g} "
        "(the certificate shows by how much)"]
    return res.law, "toppra", notes


def _orientation(a: dict, b: dict, case: BezierReplanCase, ka: float, kb: float, name: str):
    """The spherical Bezier, its time law, the deceleration angles and the notes."""
    o0 = qt.checked(a["q"])
    o1 = qt.checked(b["q"], reference=o0.q)
    notes = (o0.notes(f"{name} start") if a.get("first") else []) + o1.notes(f"{name} end")
    w0, w1 = np.asarray(a["w"], float), np.asarray(b["w"], float)
    ang = case.angular
    if case.inner_orientation == "k":
        phi0, phi1 = ka * np.linalg.norm(w0), kb * np.linalg.norm(w1)
    else:
        phi0 = ang.alpha * deceleration_angle(np.linalg.norm(w0), ang.max_deceleration, ang.max_jerk)
        phi1 = ang.alpha * deceleration_angle(np.linalg.norm(w1), ang.max_deceleration, ang.max_jerk)
    oa, ob = inner_orientations(o0.q, o1.q, w0, w1, phi0, phi1)
    sb = SphericalBezier(np.stack([o0.q, oa, ob, o1.q]))
    r0 = np.linalg.norm(w0) / (3 * phi0) if phi0 > 0 else 0.0
    r1 = np.linalg.norm(w1) / (3 * phi1) if phi1 > 0 else 0.0
    ori = timing.orientation_toppra(sb, r0, r1, ang.max_speed, ang.max_acceleration)
    if ori is None:
        raise SegmentInfeasible(
            f"segment {name}: no orientation time law within angular.max_speed/max_acceleration "
            f"from path rate {r0:.4g} to {r1:.4g} 1/s (inner orientations too close to the ends "
            "for the path's turn; raise angular.alpha)")
    return sb, ori, (float(phi0), float(phi1)), notes


def _synchronize(curve, law, ori, s0: float, s1: float, case: BezierReplanCase, name: str):
    """Re-time the shorter of the two laws to the longer one (paper §5.1): ``(law, sync)``."""
    Tp, To = law.tf, ori.tf
    if To > Tp * (1 + 1e-9):
        law, how, ok = timing.retime_position(curve, law, s0, s1, To, case.vmax(), case.amax())
        if not ok:
            raise SegmentInfeasible(
                f"segment {name}: no re-timing of the position path ({Tp:.4g} s) to the "
                f"orientation's {To:.4g} s within the Cartesian limits was found (tried warps, "
                "rate profiles, TOPP-RA with a lowered velocity limit); raise angular.max_speed "
                "or the acceleration limit")
        return law, f"position re-timed to orientation ({how})"
    return law, "orientation re-timed to position" if Tp > To else "none"


def plan_segment(a: dict, b: dict, case: BezierReplanCase, k_override=None, name: str = "") -> SegmentPlan:
    """Plan one segment from state ``a`` to state ``b`` (dicts with p, v, q, w)."""
    if case.time_law == "jerk":
        from .jerk_plan import plan_segment_jerk

        return plan_segment_jerk(a, b, case, name)
    ks, kc, notes = _handles(a, b, case, k_override, name)
    ka, kb = ks[0], ks[-1]
    curve = position_bezier(a["p"], b["p"], a["v"], b["v"], ka, kb)
    s0, s1 = _rate(a["v"], ka), _rate(b["v"], kb)
    law, used, more = _position_law(curve, s0, s1, case, name)
    sb, ori, phi, ori_notes = _orientation(a, b, case, ka, kb, name)
    Tp, To = law.tf, ori.tf
    law, sync = _synchronize(curve, law, ori, s0, s1, case, name)
    clamped = (kc.clamped if k_override is None else bool(np.any(np.isclose(ks, case.k_min))))
    return SegmentPlan(name, ks, kc.k_raw, clamped, curve.bending_energy(), curve, sb, law,
                       timing.WarpedLaw(ori, law.tf), compose(curve, law, AXES), used,
                       tuple(notes + more + ori_notes),
                       {"T_position": Tp, "T_orientation": To, "sync": sync, "phi": phi})


def waypoint_states(case: BezierReplanCase) -> list[dict]:
    out = []
    for i, w in enumerate(case.waypoints):
        out.append({"p": np.asarray(w.xyz, float), "v": np.asarray(w.velocity, float),
                    "q": w.quat(), "w": np.asarray(w.omega, float), "first": i == 0,
                    "name": w.name or f"P{i}"})
    return out


def plan_all(case: BezierReplanCase, k_for=None) -> tuple[list[SegmentPlan], PlanOutput]:
    """Plan every segment; ``k_for(i, a, b)`` may supply the k's (QP planners)."""
    st = waypoint_states(case)
    segs, qp_info = [], []
    for i in range(len(st) - 1):
        a, b = st[i], st[i + 1]
        name = f"{a['name']}->{b['name']}"
        ko = None
        if k_for is not None:
            ko, info = k_for(i, a, b)
            qp_info.append(info)
        segs.append(plan_segment(a, b, case, ko, name))
    traj = concatenate([s.position for s in segs])
    t_wp = np.concatenate([[0.0], np.cumsum([s.duration for s in segs])])
    conditions = []
    for ti, s in zip(t_wp, st):
        conditions += [(float(ti), 0, s["p"]), (float(ti), 1, s["v"])]
    sampler = timing.orientation_sampler(segs, t_wp)
    tt = np.linspace(0.0, traj.tf, 4001)
    _, wv = sampler(tt)
    seg_metrics = []
    for i, s in enumerate(segs):
        pk = exact_peaks(s.position, 3)
        tl = np.linspace(0, s.duration, 1001)
        speed = np.linalg.norm(s.position.sample(tl, 1), axis=1)
        acc = np.linalg.norm(s.position.sample(tl, 2), axis=1)
        _, w = s.orientation(tl)
        seg_metrics.append({
            "segment": s.name, "k": list(s.k), "k_raw_eq3": s.k_raw, "k_clamped": s.clamped,
            "J": s.J, "J_unclamped_k": (None if s.k_raw is None else
                                        bending_energy_k(s.curve.points[0], s.curve.points[3],
                                                         st[i]["v"], st[i + 1]["v"], s.k_raw)),
            "duration_s": s.duration, "time_law": s.time_law, **s.extra,
            "peak_axis_velocity": pk["velocity"].tolist(),
            "peak_axis_acceleration": pk["acceleration"].tolist(),
            "peak_axis_jerk": pk["jerk"].tolist(),
            "peak_speed_sampled": float(speed.max()), "peak_acc_norm_sampled": float(acc.max()),
            "peak_angular_speed_sampled": float(np.linalg.norm(w, axis=1).max()),
            "notes": list(s.notes)})
    metrics = {"k": [s.k[0] if len(s.k) == 1 else list(s.k) for s in segs], "k_min": case.k_min,
               "J": [s.J for s in segs], "segment_durations_s": [s.duration for s in segs],
               "peak_angular_speed_sampled": float(np.linalg.norm(wv, axis=1).max()),
               "angular_sampling_s": float(tt[1] - tt[0]), "segments": seg_metrics,
               "trajectory_axes": "x, y, z in m; orientation in <case>_orientation.csv"}
    if qp_info:
        metrics["qp"] = qp_info
    notes = [n for s in segs for n in s.notes]
    out = PlanOutput(
        status=Status.OPTIMAL, trajectory=traj,
        limits=Limits(velocity=case.vmax(), acceleration=case.amax(), jerk=case.jmax()),
        objective=float(sum(s.J for s in segs)), conditions=conditions, continuity_order=1,
        message="; ".join(notes), metrics=metrics,
        artifacts={"unit": "m", "orientation": sampler, "segments": segs,
                   "figures": {
                       f"{case.name}_bezier.png": Figure("bezier_motion", {
                           "name": case.name, "segs": segs, "traj": traj, "sampler": sampler,
                           "t_wp": t_wp}),
                       f"{case.name}_orientation.csv": Figure("bezier_orientation_csv", {
                           "traj": traj, "sampler": sampler})}})
    return segs, out


@planner("bezier_closed_form", default_for=("bezier_replan",))
class BezierClosedForm(Planner):
    kinds = ("bezier_replan",)
    description = "Cubic Bezier with the closed-form bending-minimal k (paper 004 eq. 3, 5)."

    def accepts(self, case) -> str | None:
        r = super().accepts(case)
        if r is None and case.handles == "two":
            return "the closed form is for one k (eq. 3); use bezier_qp for two handles"
        if r is None and case.k_max is not None:
            return "k_max is a QP option; use bezier_qp"
        return r

    def plan(self, case: BezierReplanCase) -> PlanOutput:
        return _guarded(lambda: plan_all(case)[1])


@planner("bezier_qp")
class BezierQP(Planner):
    kinds = ("bezier_replan",)
    description = "Bending-minimal k (single, or kA/kB with bounds) as a CVXPY/Clarabel QP."

    def accepts(self, case) -> str | None:
        r = super().accepts(case)
        if r is None and case.time_law == "jerk":
            return "time_law: jerk uses the closed-form k (eq. 3) and its fallback; use bezier_closed_form"
        return r

    def plan(self, case: BezierReplanCase) -> PlanOutput:
        from .qp import solve_k_qp

        two = case.handles == "two"

        def k_for(i, a, b):
            k_lo = k_floor_for(a, b, case)[0]
            kmax = None if case.k_max is None else max(case.k_max, k_lo)
            res = solve_k_qp(a["p"], b["p"], a["v"], b["v"], k_lo, two, kmax)
            if res.status not in ("optimal", "optimal_inaccurate"):
                raise ValueError(f"segment {i}: QP status {res.status}")
            k = res.k.copy()
            # Why: a handle on a zero velocity has no effect on the curve; report k_min there
            if two and np.linalg.norm(a["v"]) == 0:
                k[0] = k_lo
            if two and np.linalg.norm(b["v"]) == 0:
                k[1] = k_lo
            single = solve_k_qp(a["p"], b["p"], a["v"], b["v"], k_lo, False, kmax)
            info = {"status": res.status, "k": k.tolist(), "J": res.J,
                    "J_single_k": single.J, "k_single": float(single.k[0]),
                    "clarabel_time_s": res.solve_time_s}
            return k, info

        out = _guarded(lambda: plan_all(case, k_for)[1])
        return PlanOutput(**{**out.__dict__, "solver": "clarabel"})
