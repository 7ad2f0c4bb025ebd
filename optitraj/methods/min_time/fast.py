"""``min_time_fast``: the minimum motion time by the exact fast path (no NLP), cross-checked
against the exact feasible window (paper 000, beyond the paper)."""

from __future__ import annotations

import time

import numpy as np

from ...planners import planner
from ...status import Status
from ...verify import Limits
from . import fastpath as fp
from .base import MinTimeBase, _group_inputs
from .cases import _fmt_window, _lim1, explain_empty, windows


@planner("min_time_fast")
class MinTimeFast(MinTimeBase):
    description = "Exact root-based feasibility + bracketing search over tm (no NLP)."
    solver_name = "fastpath"

    def accepts(self, case) -> str | None:
        r = super().accepts(case)
        if r is None and getattr(case, "energy_weight", 0) > 0:
            return "min_time_fast minimizes tm only; energy_weight > 0 needs min_time_ipopt"
        return r

    def solve_group(self, s0, s1, jl, sgn, degree, case, w_all):
        t = time.perf_counter()
        Tb, _, _, _ = fp.min_time_one(s0, s1, jl, sgn, degree)
        found = bool(np.isfinite(Tb))
        if found:  # the batched exact check as the certificate of the scalar search
            m = fp.group_margin(fp.state_tensor(s0, s1, degree)[None], np.array([Tb]), _lim1(jl), sgn[None],
                                Yr=fp.reverse_tensor(s0, s1, degree)[None])[0][0]
            found = bool(m >= 0)
        Tw = float(w_all[0][0])
        stats = {"search_s": time.perf_counter() - t, "scan_found": found, "window_min_s": Tw}
        T = Tb
        if not found or Tw < Tb * (1 - 1e-9):
            # Why: the scan can step over a window narrower than one scan ratio; the exact
            # window cannot, so it wins (noted in solver_stats).
            T = Tw
            stats["note"] = "scan missed the first feasible window; exact window minimum used"
        return T, Status.OPTIMAL, stats


def min_time_fast(start, end, limits: Limits, no_overshoot: bool = True, degree: int = 5):
    """Minimum synchronized motion time of one group with the exact fast path.

    Returns (tm or None, Status, info) where info holds the exact windows. Shapes as
    :func:`min_time_ipopt`; for many problems at once use :func:`optitraj.methods.min_time.fastpath.min_time_batch`.
    """
    s0, s1, jl, sgn = _group_inputs(start, end, limits, no_overshoot, degree)
    w_no, w_all = windows(s0, s1, jl, sgn, degree)
    info = {"no_overshoot_windows_s": _fmt_window(w_no), "feasible_window_s": _fmt_window(w_all)}
    if not w_all:
        info["message"] = explain_empty(w_no, w_all, s0, s1, jl, degree)[0]
        return None, Status.INFEASIBLE, info
    T, st, stats = MinTimeFast().solve_group(s0, s1, jl, sgn, degree, None, w_all)
    return T, st, {**info, **stats}
