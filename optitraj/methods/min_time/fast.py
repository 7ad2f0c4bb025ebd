"""``min_time_fast``: the minimum motion time by the exact fast path (no NLP), cross-checked
against the exact feasible window when the case needs the windows (``no_overshoot: true``) or
when the compiled search cannot prove its minimum alone (paper 000, beyond the paper)."""

from __future__ import annotations

import math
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
    limits_blas = False  # compiled scalar search, no BLAS (optitraj.threads)
    solver_name = "fastpath"

    def accepts(self, case) -> str | None:
        r = super().accepts(case)
        if r is None and getattr(case, "energy_weight", 0) > 0:
            return "min_time_fast minimizes tm only; energy_weight > 0 needs min_time_ipopt"
        return r

    window_always = False

    def solve_group(self, s0, s1, jl, sgn, degree, case, w_all):
        """(T, status, stats) of one group; ``T = None`` when ``w_all`` is None and the
        compiled search cannot prove its minimum alone (the caller then computes the window)."""
        if w_all is None:
            return _proven_group(s0, s1, jl, sgn, degree)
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


def _proven_group(s0, s1, jl, sgn, degree):
    """The compiled search alone, accepted only when it proves its minimum (no window needed).

    Certificate of the answer: the exact root-based margin at T (>= 1e-13, the binding
    constraint, joint and instant) and the exchange method's proven lower bound from a
    positive necessary bound (:mod:`.fastpath.proven`). Why not the numpy
    :func:`~.fastpath.group_margin` here: it evaluates the same exact margin in ~0.4 ms, 50x the
    search; tests/test_min_time_proven.py and tests/test_solve_many.py check that it agrees
    (>= 0, the same value to 1e-12) at these answers.
    """
    t = time.perf_counter()
    r = fp.proven.search_one(s0, s1, jl, sgn, degree)
    if r is None or not (r[5] and math.isfinite(r[0]) and r[1] >= fp.jit.SAFE):
        return None, Status.OPTIMAL, {}
    T, m, w, j, u, _ = r
    stats = {"search_s": time.perf_counter() - t, "scan_found": True, "window_min_s": None,
             "certificate": "exact margin at tm; minimum proven by the exchange bound",
             "binding": {"constraint": fp.NAMES[w], "joint": j, "margin": m, "u": u}}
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
