"""The jerk-limited time law of :mod:`.jerk` as exact trajectories.

``s(t)`` is a double-S profile: constant-jerk phases, so piecewise cubic in t; composing it
with the cubic Bezier (:func:`optitraj.curves.bezier.compose`, the helper that also composes
the TOPP-RA laws) gives an exact piecewise polynomial of degree 9 that the project's verifier
checks for velocity, acceleration and jerk from the real roots of the next derivative,
independently of the bounds the law was built from. The orientation (spherical Bezier at its
own law) is checked on samples: angular speed from the exact law and the curve's rate,
angular acceleration and jerk by finite differences of it.
"""

from __future__ import annotations

import math

import numpy as np

from ...curves import quaternion as qt
from ...curves.bezier import CubicBezier, SphericalBezier, compose, optimal_k
from ...trajectory import Trajectory
from .jerk import MAX_STEPS, Law, replan_jerk


def law_phases(law: Law) -> list[tuple[float, float]]:
    """(duration, jerk) of the constant-jerk phases of a law (zero-length phases dropped)."""
    out = []
    for a, b, tail in ((law.s0, law.vp, False), (law.vp, law.s1, True)):
        dv = abs(b - a)
        if dv > 0:
            sg = 1.0 if b > a else -1.0
            ap = min(law.A, math.sqrt(dv * law.J))
            tj = ap / law.J
            out += [(tj, sg * law.J), (max(dv / ap - tj, 0.0), 0.0), (tj, -sg * law.J)]
        if not tail:
            out.append((law.Tc, 0.0))
    return [p for p in out if p[0] > 1e-14 * max(1.0, law.duration)]


def law_trajectory(law: Law) -> Trajectory:
    """Exact piecewise-cubic ``s(t)`` (1 joint ``s``), from s = 0 at rate s0 to s = 1."""
    breaks, coeffs = [0.0], []
    s, v, a = 0.0, law.s0, 0.0
    for dt, j in law_phases(law):
        coeffs.append([[s, v, a / 2.0, j / 6.0]])
        s, v, a = (s + v * dt + a * dt * dt / 2 + j * dt ** 3 / 6, v + a * dt + j * dt * dt / 2,
                   a + j * dt)
        breaks.append(breaks[-1] + dt)
    return Trajectory(np.array(breaks), np.array(coeffs), ("s",))


def orientation_peaks(sb: SphericalBezier, law: Trajectory, n: int = 2001) -> dict:
    """Sampled peak angular speed, acceleration and jerk (norms) of ``sb`` at ``law``."""
    t = np.linspace(0.0, law.tf, n)
    mu = np.clip(law.sample(t)[:, 0], 0.0, 1.0)
    w = sb.rate(mu) * law.sample(t, 1)
    dt = t[1] - t[0]
    acc = np.gradient(w, dt, axis=0)
    jerk = np.gradient(acc, dt, axis=0)
    return {"speed": float(np.max(np.linalg.norm(w, axis=1))),
            "acceleration": float(np.max(np.linalg.norm(acc, axis=1))),
            "jerk": float(np.max(np.linalg.norm(jerk[2:-2], axis=1))), "sampling_s": float(dt)}


def plan_segment_jerk(a: dict, b: dict, case, name: str = ""):
    """:func:`.planner.plan_segment` with the jerk-limited law (``time_law: jerk``).

    Raises
    ------
    SegmentInfeasible
        When no law is found within the fallback steps (a boundary velocity on a limit).
    """
    from .timing import AXES, SegmentInfeasible, SegmentPlan, WarpedLaw

    notes: list[str] = []
    o0 = qt.checked(a["q"])
    o1 = qt.checked(b["q"], reference=o0.q)
    notes += o0.notes(f"{name} start") if a.get("first") else []
    notes += o1.notes(f"{name} end")
    ang = case.angular
    r = replan_jerk(a["p"], a["v"], o0.q, a["w"], b["p"], b["v"], o1.q, b["w"], k_min=case.k_min,
                    alpha=ang.alpha, dec=ang.max_deceleration, jerk=ang.max_jerk,
                    vmax=case.vmax(), amax=case.amax(), jmax=case.jmax(), w_max=ang.max_speed,
                    dw_max=ang.max_acceleration, ddw_max=ang.max_jerk)
    if r is None:
        raise SegmentInfeasible(
            f"segment {name}: no jerk-limited time law after {MAX_STEPS} fallback steps each (raised k "
            "and alpha); a boundary velocity on or above a limit has no margin for the bounds")
    kc = optimal_k(a["p"], b["p"], a["v"], b["v"], case.k_min)
    if kc.note:
        notes.append(f"{name}: {kc.note}")
    nk, na = r.steps
    if nk:
        notes.append(f"{name}: k raised {nk} time(s) to {r.k:.4g} s so that a jerk-limited law "
                     "exists within the limits (fallback)")
    if na:
        notes.append(f"{name}: alpha raised {na} time(s) (inner orientation angles "
                     f"{r.phi[0]:.3g}, {r.phi[1]:.3g} rad) so that an orientation law exists "
                     "(fallback)")
    curve = CubicBezier(r.control_points)
    sb = SphericalBezier(r.control_quaternions)
    pos_law, ori = law_trajectory(r.position), law_trajectory(r.orientation)
    pos = compose(curve, pos_law, AXES)
    op = orientation_peaks(sb, ori)
    return SegmentPlan(name, (r.k,), kc.k_raw, r.k <= case.k_min * (1 + 1e-12), curve.bending_energy(),
                       curve, sb, pos_law, WarpedLaw(ori), pos, "jerk", tuple(notes),
                       {"sync": "shorter law re-timed to the longer (lower cruise rate)",
                        "phi": list(r.phi), "fallback_steps_k_alpha": [nk, na],
                        "law_position": r.position._asdict(),
                        "law_orientation": r.orientation._asdict(),
                        "peak_angular_acceleration_sampled": op["acceleration"],
                        "peak_angular_jerk_sampled": op["jerk"]})
