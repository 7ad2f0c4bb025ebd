"""Case model of the minimum motion time problem with no overshoot and global state constraints
(paper 000 §3-§4), and the exact helpers both planners share (windows, assembly, binding).

Each joint follows the odd-degree boundary polynomial in normalized time ``u = t/tm``
(:mod:`optitraj.curves.polynomial`) from ``(x0, v0, a0)`` to ``(xf, vf, af)``; the motion time
``tm`` is the decision variable (one per synchronized group of joints). Minimize ``tm`` (or
``tm + w * sum_j int xdd_j^2 dt``) subject to, over the WHOLE motion: no overshoot
(``sign(xf - x0) * xdot >= 0``), position limits, ``|xdot| <= v_max``, ``|xdd| <= a_max``,
``|xddd| <= j_max``.

Two planners take the case kind ``min_time_p2p``:

- ``min_time_ipopt`` (:mod:`.ipopt`): CasADi Opti + IPOPT with the semi-infinite constraints on a grid in ``u``,
  then exact certification (:func:`optitraj.verify.verify` + exact no-overshoot check) and
  refine-and-resolve with the violating instants until certified. The symbolic problem is built
  ONCE per structure (joints, degree, grid size) and re-solved with parameters (boundary data,
  limits, grid) and a warm start (`_MinTimeNlp`, cached in `_NLP_CACHE`).
- ``min_time_fast`` (:mod:`.fast`): no NLP; exact root-based feasibility and a bracketing search
  (:mod:`optitraj.methods.min_time.fastpath`), cross-checked against the exact feasible window.

Metrics (both planners): ``min_time_s``, ``no_overshoot_window_s`` ``[lo, hi]`` (hi null when
unbounded), ``feasible_window_s`` (the set with the limits added), ``binding`` (constraint and
joint active at the optimum), per group when there are several groups. With
``no_overshoot: false`` there is no no-overshoot window (null, the reason in
``no_overshoot_window_note``), and ``min_time_fast`` skips the ~30 ms feasible window too
when its search proves the minimum (:func:`window_skip_reason`, :mod:`.fastpath.proven`).
"""


from __future__ import annotations

from functools import cached_property
from typing import Literal

import numpy as np
from pydantic import Field, FiniteFloat, PositiveFloat, model_validator

from ...curves.polynomial import _normalized_inverse, normalized_coefficients, taylor_shift
from ...extrema_kernel import _njit
from ...spec.common import UNIT_SCALE, CaseBase, LimitsSpec, Name, Unit, raise_problems
from ...spec.loader import register_case
from ...spec.robot import RobotSpec, UrdfRobotCase
from ...trajectory import Trajectory
from ...verify import Limits
from . import fastpath as fp

State = list[FiniteFloat]


class P2PFields(UrdfRobotCase, CaseBase):
    """Boundary states of a point-to-point motion, shared by the min-time and fixed-time kinds."""

    units: Unit | list[Unit] = Field("rad", description="Unit of each joint (one for all, or one per joint); limits use the same units.")
    joints: list[Name] | None = Field(None, description="Joint names (default q1..qn).")
    start: list[State] = Field(min_length=1, description="One row per joint: [x0, v0, a0, ...] (orders beyond (degree-1)/2 not allowed).")
    end: list[State] = Field(min_length=1, description="One row per joint: [xf, vf, af, ...].")
    degree: int = Field(5, description="Odd polynomial degree (quintic default).")
    limits: LimitsSpec | None = None
    robot: RobotSpec | None = Field(
        None, description="A URDF robot, {urdf: PATH} or {model: NAME}: joint names, position and velocity "
        "limits (where limits leaves them out), and joint torque checked on samples against its efforts.")
    torque_check_resolution_s: float = Field(
        1e-3, ge=1e-4, le=0.1, description="With a robot: time step of the sampled torque check [s].")

    def _p2p_problems(self) -> list[tuple[tuple, str]]:
        p: list[tuple[tuple, str]] = []
        n = len(self.start)
        if self.degree < 1 or self.degree % 2 == 0 or self.degree > 15:
            p.append((("degree",), f"{self.degree} is not an odd degree between 1 and 15"))
        m = max((self.degree - 1) // 2, 0)
        if len(self.end) != n:
            p.append((("end",), f"{len(self.end)} rows for {n} joints in start"))
        for key in ("start", "end"):
            for i, row in enumerate(getattr(self, key)):
                if not 1 <= len(row) <= m + 1:
                    p.append(((key, i), f"{len(row)} values; degree {self.degree} carries 1..{m + 1} "
                              "boundary derivatives (x, v, a, ...)"))
        if self.joints is not None:
            if len(self.joints) != n:
                p.append((("joints",), f"{len(self.joints)} names for {n} joints"))
            elif len(set(self.joints)) != n:
                p.append((("joints",), "joint names must be unique"))
        if isinstance(self.units, list) and len(self.units) != n:
            p.append((("units",), f"{len(self.units)} units for {n} joints"))
        if self.limits is not None:
            p += [(("limits",) + q, msg) for q, msg in self.limits.joint_count_issues(n)]
        if self.has_urdf and not p:
            p += self.urdf_issues(n)
        return p

    # -- numeric views (SI) ----------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        return len(self.start)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot_joint_names()

    @property
    def scales(self) -> np.ndarray:
        return np.array(self._unit_scales())

    def _unit_scales(self) -> list[float]:
        u = self.units if isinstance(self.units, list) else [self.units] * self.n_joints
        return [UNIT_SCALE[x] for x in u]

    def states(self) -> tuple[np.ndarray, np.ndarray]:
        """(start, end) as arrays of shape (n, m+1) in SI units (missing orders zero)."""
        s0, s1 = self._states
        return s0.copy(), s1.copy()

    @cached_property
    def _states(self) -> tuple[np.ndarray, np.ndarray]:
        # Why kept: the case is frozen and a point-to-point solve is ~0.1 ms, a tenth of which
        # went to reading the rows again (callers get copies: arrays are mutable)
        m = (self.degree - 1) // 2
        sc = self._unit_scales()
        si = all(x == 1.0 for x in sc)  # (Why not np.all(scales == 1): ~2 us a test)
        out = []
        for rows in (self.start, self.end):
            if all(len(r) == m + 1 for r in rows):  # full rows: one conversion (~3x faster)
                a = np.array(rows, dtype=float)
            else:
                a = np.zeros((self.n_joints, m + 1))
                for i, r in enumerate(rows):
                    a[i, : len(r)] = r
            out.append(a if si else a * np.array(sc)[:, None])
        return out[0], out[1]

    def numeric_limits(self) -> Limits:
        return self._numeric_limits

    @cached_property
    def _numeric_limits(self) -> Limits:  # (an immutable Limits of a frozen case)
        return self.robot_limits()

    def _spec_limits(self) -> tuple[Limits, None]:
        if self.limits is None:
            return Limits(), None
        lim = self.limits.to_limits(self.n_joints, 1.0)
        if all(x == 1.0 for x in self._unit_scales()):  # SI already (Why: a second Limits
            return lim, None                             # cost ~8 us of a ~0.3 ms solve)
        s = self.scales
        kw = {k: (None if getattr(lim, k) is None else getattr(lim, k) * s) for k in ("velocity", "acceleration", "jerk")}
        pos = None if lim.position is None else lim.position * s[:, None]
        return Limits(pos, **kw), None

    def sampled_checks(self, traj) -> list:
        """With a URDF robot: joint torque on samples against its efforts (else nothing)."""
        return self.robot_torque_check(traj, self.torque_check_resolution_s) if self.has_urdf else []


@register_case
class MinTimeCase(P2PFields):
    """Minimum-time point-to-point motion, no overshoot, global limits (paper 000); optimal among single boundary polynomials of the degree (not bang-bang time-optimal like Ruckig); a motion forced to overshoot needs no_overshoot: false."""

    kind: Literal["min_time_p2p"] = "min_time_p2p"
    method: Literal["min_time_ipopt", "min_time_fast"] | None = Field(None, description="Planner (default min_time_ipopt).")
    limits: LimitsSpec = Field(description="Position range and |v|, |a|, |j| bounds; at least one rate bound.")
    no_overshoot: bool = Field(True, description="Require sign(xf - x0) * xdot >= 0 over the whole motion.")
    sync: Literal["synchronized", "independent"] = Field("synchronized", description="One tm for all joints, or one per joint.")
    groups: list[list[Name]] | None = Field(None, description="Synchronized groups of joint names (one tm per group); overrides sync.")
    energy_weight: float = Field(0.0, ge=0, description="w in tm + w * sum int xdd^2 dt (IPOPT only), in s per (unit^2/s^3).")
    grid: int = Field(48, ge=8, le=2000, description="IPOPT constraint grid points in normalized time (plus refinement slots).")
    max_refinements: int = Field(12, ge=0, le=50, description="Refine-and-resolve rounds before giving up.")
    baselines: list[Literal["ruckig", "toppra"]] = Field([], description="Also run these baselines and report them in metrics.baselines.")

    @model_validator(mode="after")
    def _consistent(self):
        p = self._p2p_problems()
        lim = self.limits
        if lim.velocity is None and lim.acceleration is None and lim.jerk is None \
                and not self.has_urdf:  # (a URDF robot gives velocity limits)
            p.append((("limits",), "a minimum-time problem needs a velocity, acceleration or jerk "
                      "limit (without one the minimum time is 0)"))
        names = self.joint_names if not p else ()
        if self.groups is not None and names:
            flat = [g for grp in self.groups for g in grp]
            for i, grp in enumerate(self.groups):
                for j, g in enumerate(grp):
                    if g not in names:
                        p.append((("groups", i, j), f"unknown joint {g!r}; joints: {list(names)}"))
            if sorted(flat) != sorted(names) and not any(g not in names for g in flat):
                p.append((("groups",), "every joint must appear in exactly one group"))
        raise_problems(p)
        return self

    def group_index(self) -> list[np.ndarray]:
        names = self.joint_names
        if self.groups is not None:
            return [np.array([names.index(g) for g in grp]) for grp in self.groups]
        if self.sync == "independent":
            return [np.array([j]) for j in range(self.n_joints)]
        return [np.arange(self.n_joints)]


# ------------------------------------------------------------------------- shared pieces
def _fmt_window(w):
    return [[float(a), None if not np.isfinite(b) else float(b)] for a, b in w]


def _any_obvious(s0, s1, lim: Limits, no_overshoot: bool, jl: fp.JointLimits | None = None) -> bool:
    """True when :func:`precheck` would give a reason (the same tests, on all joints at once);
    ``jl``: the same limits as JointLimits, when the caller has them."""
    return screen(s0, s1, lim, no_overshoot, joint_limits(lim, s0.shape[0]) if jl is None else jl)[0]


def screen(s0, s1, lim: Limits, no_overshoot: bool, jl: fp.JointLimits) -> tuple[bool, bool]:
    """(:func:`precheck` would give a reason, the joints do not move: start equals end and
    every joint is at rest) of states (n, r) under ``lim`` (``jl``: the same limits as
    JointLimits). Why compiled: the same tests as ~20 small array operations cost ~10 us of a
    ~0.15 ms point-to-point solve."""
    return _screen(_c(s0), _c(s1), jl.lo, jl.hi, jl.vmax, jl.amax, lim.position is not None,
                   bool(no_overshoot), s0.shape[1])


def _c(a):
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


@_njit
def _screen(s0, s1, lo, hi, vm, am, has_pos, no_overshoot, r):
    bad, still = False, True
    for j in range(s0.shape[0]):
        if has_pos and not (lo[j] <= s0[j, 0] and s0[j, 0] <= hi[j] and lo[j] <= s1[j, 0]
                            and s1[j, 0] <= hi[j]):
            bad = True
        if r > 1 and (abs(s0[j, 1]) > vm[j] * (1 + 1e-12) or abs(s1[j, 1]) > vm[j] * (1 + 1e-12)):
            bad = True  # (an absent limit is inf here)
        if r > 2 and (abs(s0[j, 2]) > am[j] * (1 + 1e-12) or abs(s1[j, 2]) > am[j] * (1 + 1e-12)):
            bad = True
        moving = False
        for k in range(1, r):
            if s0[j, k] != 0 or s1[j, k] != 0:
                moving = True
        D = s1[j, 0] - s0[j, 0]
        if no_overshoot and r > 1:
            sg = 1.0 if D > 0 else (-1.0 if D < 0 else 0.0)
            if (D == 0 and moving) or (D != 0 and (sg * s0[j, 1] < 0 or sg * s1[j, 1] < 0)):
                bad = True
        if moving or D != 0:
            still = False
    return bad, still


def precheck(s0: np.ndarray, s1: np.ndarray, lim: Limits, no_overshoot: bool,
             names, jl: fp.JointLimits | None = None) -> list[str]:
    """Reasons why NO motion time can work (empty list when none is obvious)."""
    if not _any_obvious(s0, s1, lim, no_overshoot, jl):  # (Why: the loop below costs ~8 us of
        return []                                         # a ~0.2 ms solve; it only words reasons)
    out = []
    D = s1[:, 0] - s0[:, 0]
    for j, nm in enumerate(names):
        if lim.position is not None:
            lo, hi = lim.position[j]
            for tag, x in (("start", s0[j, 0]), ("end", s1[j, 0])):
                if not lo <= x <= hi:
                    out.append(f"{nm}: {tag} position {x:.6g} is outside its limits [{lo:.6g}, {hi:.6g}]")
        for k, key in ((1, "velocity"), (2, "acceleration")):
            L = getattr(lim, key)
            if L is None or s0.shape[1] <= k:
                continue
            for tag, x in (("start", s0[j, k]), ("end", s1[j, k])):
                if abs(x) > L[j] * (1 + 1e-12):
                    out.append(f"{nm}: {tag} {key} {x:.6g} exceeds its limit {L[j]:.6g}")
        if no_overshoot and s0.shape[1] > 1:
            moving = np.any(s0[j, 1:] != 0) or np.any(s1[j, 1:] != 0)
            if D[j] == 0 and moving:
                out.append(f"{nm}: zero displacement with nonzero boundary velocity/acceleration: "
                           "the joint must leave and come back, which is an overshoot for every tm")
            elif D[j] != 0:
                s = np.sign(D[j])
                if s * s0[j, 1] < 0:
                    out.append(f"{nm}: the start velocity {s0[j, 1]:.6g} points away from the target; "
                               "reversing is an overshoot for every tm")
                if s * s1[j, 1] < 0:
                    out.append(f"{nm}: the end velocity {s1[j, 1]:.6g} points back past the target; "
                               "it must overshoot and return, for every tm")
    return out


def joint_limits(lim: Limits, n: int) -> fp.JointLimits:
    """``fp.JointLimits.from_limits(lim.for_joints(n), (n,))``: the same arrays (copies; NaN
    for no position limit, inf for no rate limit). Why not through it: its broadcasts cost
    ~7 us of a ~0.15 ms point-to-point solve."""
    lim = lim.for_joints(n)
    pos = lim.position

    def rate(v):
        return np.full(n, np.inf) if v is None else np.array(v, dtype=float)
    lo = np.full(n, np.nan) if pos is None else np.array(pos[:, 0], dtype=float)
    hi = np.full(n, np.nan) if pos is None else np.array(pos[:, 1], dtype=float)
    return fp.JointLimits(lo, hi, rate(lim.velocity), rate(lim.acceleration), rate(lim.jerk))


def windows(s0, s1, jl: fp.JointLimits, sgn, degree):
    """(no-overshoot window, full feasible window) of one synchronized group."""
    n = s0.shape[0]
    none = fp.JointLimits(np.full(n, np.nan), np.full(n, np.nan), *(np.full(n, np.inf),) * 3)
    w_no = fp.feasible_window(s0, s1, none, sgn, degree) if np.any(sgn != 0) else [(0.0, np.inf)]
    return w_no, fp.feasible_window(s0, s1, jl, sgn, degree)


def window_skip_reason(case) -> str | None:
    """None when the case needs the exact tm windows, else why they are not computed.

    Needed: ``no_overshoot: true`` (the no-overshoot window is part of the answer) or a paper
    value about a window (``paper: {no_overshoot_window_hi: ...}``). Why skip otherwise: the
    window costs ~30 ms per group, ~50x the search (issue 26), and the fast search proves its
    own minimum (:mod:`.fastpath.proven`); when it cannot, the planner computes the window.
    """
    if case.no_overshoot or any("window" in k for k in (getattr(case, "paper", None) or {})):
        return None
    return ("the exact feasible window was not computed either: no metric or figure of the case "
            "needs it, and the search's minimum is proven without it")


def explain_empty(w_no, w_all, s0, s1, jl, degree) -> tuple[str, bool]:
    """Why no motion time is feasible, and whether allowing overshoot would give one."""
    if not w_no:
        return "no motion time avoids overshoot for these boundary states", True
    w_lim = fp.feasible_window(s0, s1, jl, np.zeros(s0.shape[0]), degree)
    if not w_lim:
        return "no motion time satisfies the limits (even allowing overshoot)", False
    return (f"the no-overshoot window {_fmt_window(w_no)} s and the limits' window "
            f"{_fmt_window(w_lim)} s do not intersect"), True


def assemble(s0, s1, T: np.ndarray, groups, degree, names, t0: float = 0.0):
    """One Trajectory for groups with their own motion times; early groups hold at rest.

    Returns (trajectory, conditions). Raises ValueError when a group that finishes early does
    not end at rest (it could not hold its final state).
    """
    if len(groups) == 1 and T[0] > 0:  # one synchronized group, one piece (Why: the common
        Tg = float(T[0])               # case; the general path below costs ~3x more)
        # normalized_coefficients' arithmetic without its argument checks (s0, s1 are (n, m+1))
        scale = Tg ** _powers(s0.shape[1])  # (the same operations, without re-making aranges)
        b = np.concatenate((s0 * scale, s1 * scale), axis=1) @ _normalized_inverse(degree).T
        poly = b / Tg ** _powers(degree + 1)
        conds = ([(t0, k, s0[:, k]) for k in range(s0.shape[1])]
                 + [(t0 + Tg, k, s1[:, k].copy()) for k in range(s1.shape[1])])
        return Trajectory(np.array([t0, t0 + Tg]), poly[None], names), conds
    Tf = float(np.max(T))
    n = s0.shape[0]
    cuts = np.unique(np.concatenate([[0.0, Tf], T]))
    cuts = cuts[np.concatenate([[True], np.diff(cuts) > 1e-12 * Tf])]
    cuts[-1] = Tf
    S, K = cuts.size - 1, degree + 1
    coeffs = np.zeros((S, n, K))
    conds = [(t0, 0, s0[:, 0])] + [(t0, k, s0[:, k]) for k in range(1, s0.shape[1])]
    for g, idx in enumerate(groups):
        Tg = float(T[g])
        if Tg < Tf * (1 - 1e-12) and np.any(s1[idx, 1:] != 0):
            bad = [names[i] for i in idx if np.any(s1[i, 1:] != 0)]
            raise ValueError(f"joints {bad} finish before the others but do not end at rest "
                             "(vf = af = 0), so they cannot hold their final state; synchronize them")
        # (the coefficients of boundary_polynomial, without building its Trajectory)
        poly = (normalized_coefficients(s0[idx], s1[idx], Tg, degree) / Tg ** np.arange(K)[None, :]
                if Tg > 0 else None)
        for s in range(S):
            a = cuts[s]
            if poly is not None and a < Tg * (1 - 1e-12):
                coeffs[s, idx] = taylor_shift(poly, a) if a > 0 else poly  # (a shift by 0 is exact)
            else:
                coeffs[s, idx, 0] = s1[idx, 0]
        for k in range(s1.shape[1] if Tg > 0 else 0):
            vals = np.full(n, np.nan)
            vals[idx] = s1[idx, k]
            conds.append((t0 + Tg, k, vals))
    return Trajectory(cuts + t0, coeffs, names), conds


_POWERS: dict[int, np.ndarray] = {}


def _powers(k: int) -> np.ndarray:
    """``np.arange(k)`` (read-only, kept per length)."""
    a = _POWERS.get(k)
    if a is None:
        a = _POWERS[k] = np.arange(k)
        a.setflags(write=False)
    return a


def binding(traj_T, s0, s1, jl, sgn, degree, names):
    Y = fp.state_tensor(s0, s1, degree)[None]
    m, w, j, u = fp.group_margin(Y, np.array([traj_T]), fp._rep(_lim1(jl), 1), sgn[None])
    return {"constraint": fp.NAMES[int(w[0])], "joint": names[int(j[0])],
            "margin": float(m[0]), "u": float(u[0])}


def _lim1(jl):
    return fp.JointLimits(*(getattr(jl, k)[None] for k in ("lo", "hi", "vmax", "amax", "jmax")))


# --------------------------------------------------------------- fixed time and sweeps
@register_case
class FixedTimeCase(P2PFields):
    """A plain boundary polynomial with a chosen motion time (no optimization)."""

    kind: Literal["fixed_time_p2p"] = "fixed_time_p2p"
    tm: PositiveFloat = Field(description="Motion time in s (chosen, not optimized).")
    t0: FiniteFloat = Field(0.0, description="Start time in s.")
    shift_t0: FiniteFloat | None = Field(None, description="Also plan on [shift_t0, shift_t0 + tm] and compare in normalized time.")

    @model_validator(mode="after")
    def _consistent(self):
        raise_problems(self._p2p_problems())
        return self


@register_case
class OvershootSweepCase(P2PFields):
    """Overshoot and monotonicity of the boundary polynomial as a function of tm."""

    kind: Literal["overshoot_sweep"] = "overshoot_sweep"
    tm_range: tuple[PositiveFloat, PositiveFloat] = Field(description="[lowest, highest] motion time in s.")
    points: int = Field(200, ge=2, le=5000, description="Number of tm values (geometric spacing).")
    show_tm: PositiveFloat | None = Field(None, description="tm of the returned trajectory (default: the top of the range).")

    @model_validator(mode="after")
    def _consistent(self):
        p = self._p2p_problems()
        if not self.tm_range[0] < self.tm_range[1]:
            p.append((("tm_range",), "lowest must be < highest"))
        raise_problems(p)
        return self
