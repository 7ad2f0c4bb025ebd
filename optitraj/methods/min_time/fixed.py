"""Fixed motion time boundary polynomials and overshoot sweeps (paper 000 §6.1, Table 1).

- ``fixed_time_p2p`` (planner ``fixed_time_polynomial``): the plain odd-degree polynomial with
  an arbitrarily chosen ``tm`` -- what the paper's method improves on. Reports its overshoot
  and whether ``tm`` lies inside the exact no-overshoot window. With ``shift_t0`` it also
  rebuilds the motion on ``[shift_t0, shift_t0 + tm]`` and reports the largest difference of
  position/velocity/acceleration at equal normalized times (paper fig. 6-7: zero up to round-off).
- ``overshoot_sweep`` (planner ``overshoot_sweep``): overshoot (%) and monotonicity as a function
  of ``tm`` over a range, each point exact (root-based), plotted with the exact window shaded.
"""

from __future__ import annotations

import numpy as np

from ...curves.polynomial import boundary_polynomial
from ...metrics import overshoot
from ...planners import Figure, Planner, PlanOutput, planner
from ...status import Status
from . import fastpath as fp
from .cases import FixedTimeCase, OvershootSweepCase, _fmt_window  # noqa: F401  (re-exported)


def _no_overshoot_window(s0, s1, degree):
    n = s0.shape[0]
    sgn = np.sign(s1[:, 0] - s0[:, 0])
    if np.any((sgn == 0) & (np.any(s0[:, 1:] != 0, axis=1) | np.any(s1[:, 1:] != 0, axis=1))):
        return []  # zero displacement but moving: every tm overshoots
    none = fp.JointLimits(np.full(n, np.nan), np.full(n, np.nan), *(np.full(n, np.inf),) * 3)
    return fp.feasible_window(s0, s1, none, sgn, degree)


def _conditions(s0, s1, t0, tm):
    c = [(t0, k, s0[:, k]) for k in range(s0.shape[1])]
    return c + [(t0 + tm, k, s1[:, k]) for k in range(s1.shape[1])]


@planner("fixed_time_polynomial", default_for=("fixed_time_p2p",))
class FixedTimePolynomial(Planner):
    kinds = ("fixed_time_p2p",)
    description = "Closed-form boundary polynomial with the given motion time (paper eq. 2-13)."

    def plan(self, case: FixedTimeCase) -> PlanOutput:
        s0, s1 = case.states()
        tr = boundary_polynomial(s0, s1, case.tm, case.degree, t0=case.t0, joint_names=case.joint_names)
        w = _no_overshoot_window(s0, s1, case.degree)
        inside = any(a <= case.tm <= b for a, b in w)
        metrics = {"tm_s": case.tm, "no_overshoot_window_s": _fmt_window(w)[0] if w else None,
                   "no_overshoot_windows_s": _fmt_window(w), "tm_in_no_overshoot_window": inside}
        artifacts = {}
        if case.shift_t0 is not None:
            other = boundary_polynomial(s0, s1, case.tm, case.degree, t0=case.shift_t0,
                                        joint_names=case.joint_names)
            u = np.linspace(0.0, 1.0, 2001)
            diff = max(float(np.max(np.abs(tr.sample(case.t0 + u * case.tm, k)
                                             - other.sample(case.shift_t0 + u * case.tm, k))))
                       for k in range(3))
            metrics["shift_t0_s"] = case.shift_t0
            metrics["shift_max_abs_difference"] = diff
            artifacts["figures"] = {f"{case.name}_normalized.png": Figure(
                "normalized_shift", {"tr": tr, "other": other, "case": case})}
        return PlanOutput(Status.FEASIBLE, tr, case.numeric_limits(), solver="closed-form",
                          conditions=_conditions(s0, s1, case.t0, case.tm), fixed_timing=True,
                          metrics=metrics, artifacts=artifacts)


@planner("overshoot_sweep", default_for=("overshoot_sweep",))
class OvershootSweep(Planner):
    kinds = ("overshoot_sweep",)
    description = "Exact overshoot (%) and monotonicity of the boundary polynomial vs tm."

    def plan(self, case: OvershootSweepCase) -> PlanOutput:
        s0, s1 = case.states()
        lo, hi = case.tm_range
        tms = np.geomspace(lo, hi, case.points)
        pct, mono = [], []
        for T in tms:
            ov = overshoot(boundary_polynomial(s0, s1, T, case.degree))
            pct.append(float(np.max(ov.percent)))
            mono.append(bool(np.all(ov.monotone)))
        w = _no_overshoot_window(s0, s1, case.degree)
        # consistency of the sampled sweep with the exact window (an independent check)
        inside = np.array([any(a <= T <= b for a, b in w) for T in tms])
        agree = float(np.mean(inside == np.array(mono)))
        show = case.show_tm or hi
        tr = boundary_polynomial(s0, s1, show, case.degree, joint_names=case.joint_names)
        metrics = {"sweep_tm_s": tms.tolist(), "sweep_overshoot_percent": pct, "sweep_monotone": mono,
                   "no_overshoot_window_s": _fmt_window(w)[0] if w else None,
                   "no_overshoot_windows_s": _fmt_window(w), "sweep_window_agreement": agree,
                   "shown_tm_s": show}
        figures = {f"{case.name}_sweep.png": Figure(
            "overshoot_sweep", {"tms": tms, "pct": pct, "mono": mono, "w": w, "case": case})}
        return PlanOutput(Status.FEASIBLE, tr, case.numeric_limits(), solver="closed-form",
                          conditions=_conditions(s0, s1, 0.0, show), fixed_timing=True,
                          metrics=metrics, artifacts={"figures": figures})
