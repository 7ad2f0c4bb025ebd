"""IPOPT planner ``min_time_ipopt`` for the case kind ``min_time_p2p`` (paper 000 §3-§4).

CasADi Opti + IPOPT with the semi-infinite constraints on a grid in normalized time, then
exact certification (:func:`optitraj.verify.verify` + exact no-overshoot check) and
refine-and-resolve with the violating instants until certified. The symbolic problem is built
ONCE per structure (joints, degree, grid size) and re-solved with parameters (boundary data,
limits, grid) and a warm start (`_MinTimeNlp`, cached in `_NLP_CACHE`). The case model, the
windows and assembly live in :mod:`.cases`, the shared ``plan()`` in :mod:`.base`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...backends import (
    IPOPT_DEFAULTS,
    BoundedCache,
    case_ipopt_options,
    from_cache,
    ipopt_status,
    options_key,
)
from ...curves.polynomial import boundary_polynomial
from ...planners import planner
from ...status import Status
from ...verify import Limits
from . import fastpath as fp
from .base import MinTimeBase, _group_inputs

_NLP_CACHE: dict[tuple, "_MinTimeNlp"] = BoundedCache(16)  # (per option set: bounded)
SLOTS = 16  # refinement instants a structure can hold before a larger one is built
BACKOFF = 5e-10  # relative back-off of every rate limit inside IPOPT (documented)


class _MinTimeNlp:
    """One symbolic min-time problem for (n joints, degree, grid size); re-solved with parameters.

    Why Opti parameters for everything that changes (boundary data, limits, on/off masks,
    grid instants, weight, bounds on T): ``set_value`` does not dirty the problem, so each new
    case or refinement round re-uses the same NLP and IPOPT instance (no re-build).
    """

    def __init__(self, n: int, degree: int, N: int, extra: dict | None = None):
        import casadi as ca

        t = time.perf_counter()
        D1, m = degree + 1, (degree - 1) // 2
        o = ca.Opti()
        T = o.variable()
        P = lambda *s: o.parameter(*s)  # noqa: E731
        self.Y = [P(D1, m + 1) for _ in range(n)]
        self.u = P(N)
        self.sg, self.dsc = P(n), P(n)
        self.lo, self.hi, self.span, self.pon = P(n), P(n), P(n), P(n)
        self.rate = [P(n) for _ in range(3)]   # v, a, j limits (1 when off)
        self.on = [P(n) for _ in range(3)]     # masks
        self.w, self.Tref, self.Tlb, self.Tub, self.eps = P(), P(), P(), P(), P()
        Tv = ca.vertcat(*[T ** k for k in range(m + 1)])
        U = ca.horzcat(*[self.u ** i for i in range(D1)])  # (N, D1)
        Dm = np.diag(np.arange(1, D1), 1).astype(float)   # c -> c' (ascending)
        H = 1.0 / (np.arange(D1)[:, None] + np.arange(D1)[None, :] + 1.0)  # int_0^1 u^(i+j)
        energy = 0
        for j in range(n):
            c = ca.mtimes(self.Y[j], Tv)
            y = ca.mtimes(U, c)
            # Why "- (1 - on)": a switched-off constraint must be strictly inactive (-1 <= 0);
            # an identically active 0 <= 0 row pins its IPOPT slack at the bound and spoils
            # convergence (seen: a certified but 4e-6 s suboptimal tm).
            off = 1 - self.pon[j]
            o.subject_to(self.pon[j] * (self.lo[j] - y) / self.span[j] - off <= 0)
            o.subject_to(self.pon[j] * (y - self.hi[j]) / self.span[j] - off <= 0)
            ck = c
            for r in range(3):
                ck = ca.mtimes(Dm, ck)
                val = self.on[r][j] * ca.mtimes(U, ck) / (self.rate[r][j] * T ** (r + 1))
                o.subject_to(val - (1 - self.eps) <= 0)
                o.subject_to(-val - (1 - self.eps) <= 0)
                if r == 1:
                    energy = energy + ca.mtimes([ck.T, H, ck]) / T ** 3
            o.subject_to(-self.sg[j] * ca.mtimes(U, ca.mtimes(Dm, c)) / self.dsc[j]
                         - (1 - self.sg[j] ** 2) <= 0)
        o.subject_to(o.bounded(0, T - self.Tlb, ca.inf))
        o.subject_to(T - self.Tub <= 0)
        o.minimize((T + self.w * energy) / self.Tref)
        # Why tighter than the shared defaults: the answer must match the exact fast path to
        # 1e-6 s, and bound_relax_factor = 0 keeps the T bounds exact
        o.solver("ipopt", {**IPOPT_DEFAULTS, "ipopt.tol": 1e-12, "ipopt.acceptable_tol": 1e-10,
                           "ipopt.constr_viol_tol": 1e-12, "ipopt.bound_relax_factor": 0.0,
                           "ipopt.max_iter": 1000, **(extra or {})})
        self.opti, self.T, self.n, self.N = o, T, n, N
        self.build_s = time.perf_counter() - t

    def solve(self, s0, s1, jl: fp.JointLimits, sgn, degree, ugrid, w, T0, Tlb, Tub):
        o, n = self.opti, self.n
        Y = fp.state_tensor(s0, s1, degree)
        for j in range(n):
            o.set_value(self.Y[j], Y[j])
        o.set_value(self.u, ugrid)
        D = np.abs(s1[:, 0] - s0[:, 0])
        o.set_value(self.sg, sgn)
        o.set_value(self.dsc, np.where(D > 0, D, 1.0))
        pos = np.isfinite(jl.lo) & np.isfinite(jl.hi)
        o.set_value(self.pon, pos.astype(float))
        o.set_value(self.lo, np.where(pos, jl.lo, 0.0))
        o.set_value(self.hi, np.where(pos, jl.hi, 0.0))
        o.set_value(self.span, np.where(pos, jl.hi - jl.lo, 1.0))
        for r, L in enumerate((jl.vmax, jl.amax, jl.jmax)):
            fin = np.isfinite(L)
            o.set_value(self.rate[r], np.where(fin, L, 1.0))
            o.set_value(self.on[r], fin.astype(float))
        for p, v in ((self.w, w), (self.Tref, T0), (self.Tlb, Tlb), (self.Tub, Tub), (self.eps, BACKOFF)):
            o.set_value(p, v)
        o.set_initial(self.T, T0)
        t = time.perf_counter()
        try:
            T = float(o.solve_limited().value(self.T))
        except RuntimeError:  # Why: Opti raises on e.g. Infeasible_Problem_Detected
            T = float(o.debug.value(self.T))
        el = time.perf_counter() - t
        st = o.stats()
        return T, st.get("return_status", "?"), int(st.get("iter_count", -1)), el


def _nlp(n, degree, N, extra: dict | None = None):
    key = (n, degree, N, options_key(extra or {}))
    return from_cache(_NLP_CACHE, key, lambda: _MinTimeNlp(n, degree, N, extra))


def certify_group(T, s0, s1, lim: Limits, sgn, degree):
    """Exact check of one group at T: list of normalized instants where something is violated."""
    from ...verify import verify

    traj = boundary_polynomial(s0, s1, T, degree)
    v = verify(traj, lim)
    us = [min(max(x.time / T, 0.0), 1.0) for x in v.violations]
    c = fp.deriv(fp.coeffs_at(fp.state_tensor(s0, s1, degree), T), 1)
    mn, un, mx, ux = fp.unit_extrema(c)
    peak = np.maximum(np.abs(mn), np.abs(mx))
    low = np.where(sgn > 0, mn, -mx)
    bad = (sgn != 0) & (low < -1e-9 * np.maximum(1.0, peak / T))
    us += [float(x) for x in np.where(sgn > 0, un, ux)[bad]]
    return us, v


@planner("min_time_ipopt", default_for=("min_time_p2p",))
class MinTimeIpopt(MinTimeBase):
    description = "CasADi Opti + IPOPT on a grid in normalized time, certified exactly, refined."
    solver_name = "ipopt"
    uses_solver_options = True

    def solve_group(self, s0, s1, jl, sgn, degree, case, w_all):
        n = s0.shape[0]
        lim = Limits(None if not np.all(np.isfinite(jl.lo)) else np.stack([jl.lo, jl.hi], 1),
                     *(None if not np.all(np.isfinite(L)) else L for L in (jl.vmax, jl.amax, jl.jmax)))
        D = np.abs(s1[:, 0] - s0[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            guess = np.nan_to_num(np.max([1.875 * D / jl.vmax, np.sqrt(5.774 * D / jl.amax),
                                          np.cbrt(60.0 * D / jl.jmax)], axis=0), nan=0.0)
        L = float(np.max(fp.lower_bound(s0, s1, jl)))
        Tc = float(np.max(fp.char_time(s0, s1, jl)))
        # Why this start: the rest-to-rest sizing rule, independent of the fast path's answer.
        T0 = max(float(np.max(guess)), 1.2 * L, 1e-6 * Tc) or Tc
        # Why interior Chebyshev nodes: at u = 0 and 1 the constraints are fixed by the boundary
        # states (constant, zero gradient in T; e.g. s*y'(1) = tm*vf = 0), which breaks IPOPT's
        # constraint qualification; the exact certification checks the ends anyway.
        base = 0.5 - 0.5 * np.cos(np.pi * (np.arange(case.grid) + 0.5) / case.grid)
        extra: list[float] = []
        slots = SLOTS
        stats = {"build_s": 0.0, "solve_s": [], "cache_hit": [], "ipopt_iterations": [],
                 "return_status": [], "refinements": 0, "structure": []}
        extra_opts = case_ipopt_options(case)
        tl = getattr(case, "time_limit_s", None)
        deadline = None if tl is None else time.perf_counter() + tl
        for rnd in range(case.max_refinements + 1):
            while len(extra) > slots:
                slots *= 2
            if deadline is not None and time.perf_counter() > deadline:
                stats["message"] = f"time limit of {case.time_limit_s:g} s reached after {rnd} round(s)"
                return T0, Status.TIME_LIMIT, stats
            nlp, hit = _nlp(n, degree, case.grid + slots, extra_opts)
            if not hit:
                stats["build_s"] += nlp.build_s
            # unused slots: distinct interior points (duplicates would be dependent constraints)
            pad = np.linspace(0.0, 1.0, slots - len(extra) + 2)[1:-1] * 0.98 + 0.0101
            ug = np.concatenate([base, extra, pad])
            # Why a ladder of restarts: a start outside every feasible window (e.g. beyond the
            # no-overshoot window's upper end) can leave IPOPT locally infeasible; restarts
            # from geometrically spaced times between L and the first guess are independent
            # of the fast path.
            lo_t = max(L, 1e-9 * Tc)
            starts = [T0] if rnd else [T0, *np.geomspace(max(lo_t, 1e-6 * Tc) * 1.01, T0, 5)[:-1]]
            for Ts in starts:
                T, rs, iters, el = nlp.solve(s0, s1, jl, sgn, degree, ug, case.energy_weight, Ts,
                                             lo_t, 1e4 * max(Tc, T0))
                stats["solve_s"].append(el)
                stats["cache_hit"].append(hit)
                stats["ipopt_iterations"].append(iters)
                stats["return_status"].append(rs)
                stats["structure"].append([n, degree, case.grid + slots])
                status = ipopt_status(rs)
                if status.ok:
                    break
            if not status.ok:
                stats["message"] = f"IPOPT: {rs}"
                return T, status, stats
            us, v = certify_group(T, s0, s1, lim, sgn, degree)
            if not us:
                stats["refinements"] = rnd
                stats["resolve_s_mean"] = float(np.mean(stats["solve_s"][1:])) if rnd else None
                return T, Status.OPTIMAL, stats
            extra += [u for u in us if all(abs(u - e) > 1e-12 for e in extra)]
            T0 = T
        stats["message"] = (f"not certified after {case.max_refinements} refinements: "
                            + "; ".join(x.describe() for x in v.violations[:2]))
        return T, Status.SOLVER_FAILED, stats


# ------------------------------------------------------------------------- reusable API
@dataclass(frozen=True)
class IpoptOptions:
    """Options of :func:`min_time_ipopt` (the fields the planner reads from a case)."""

    grid: int = 48
    max_refinements: int = 12
    energy_weight: float = 0.0


def min_time_ipopt(start, end, limits: Limits, no_overshoot: bool = True, degree: int = 5,
                   options: IpoptOptions = IpoptOptions()):
    """Minimum synchronized motion time of one group of joints with CasADi/IPOPT.

    Parameters
    ----------
    start, end : array, shape (n, r) -- boundary states [x, v, a, ...] per joint (SI)
    limits : Limits -- for the n joints (at least one rate limit)

    Returns
    -------
    (tm, Status, solver_stats); the NLP is cached per (n, degree, grid) and re-solved.
    """
    s0, s1, jl, sgn = _group_inputs(start, end, limits, no_overshoot, degree)
    return MinTimeIpopt().solve_group(s0, s1, jl, sgn, degree, options, None)
