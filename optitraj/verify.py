"""Independent verification of trajectories, never trusting the solver that made them.

Exact for piecewise polynomials: on every segment the extrema of the k-th derivative over the
CONTINUOUS interval lie at the segment ends or at real roots of the (k+1)-th derivative, so the
peaks are evaluated there (not on a grid). For sampled trajectories the same quantities are
taken over the samples and the check is labelled ``sampled`` with its resolution.

The roots come from :mod:`optitraj.extrema_kernel` (one compiled derivative cascade per piece
and joint gives every order at once; why its candidate set is safe is said there). The
extrema of a trajectory are found ONCE and kept on it (:func:`piece_extrema`): the verdict,
the peaks, the overshoot per motion segment and the report all read them. The per-piece
companion-eigenvalue implementation this replaced is kept as the test oracle
(:mod:`optitraj.extrema_reference`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .extrema import (  # noqa: F401  (re-exported: the names the project always used)
    MAX_ORDER,
    Extrema,
    _falling,
    evaluate,
    exact_peaks,
    extrema,
    piece_extrema,
)
from .extrema_kernel import COMPILED, evaluate_at
from .extrema_reference import _poly_extrema_reference, real_roots_in_unit  # noqa: F401
from .trajectory import ORDER_NAMES, SampledTrajectory, Trajectory

QUANTITIES = ORDER_NAMES  # position, velocity, acceleration, jerk


@dataclass(frozen=True)
class Limits:
    """Per-joint kinematic limits (SI units). ``None`` means unconstrained.

    Attributes
    ----------
    position : array, shape (n, 2) or None
        Lower and upper position bound per joint.
    velocity, acceleration, jerk : array, shape (n,) or None
        Symmetric bounds on the absolute value.
    """

    position: np.ndarray | None = None
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    jerk: np.ndarray | None = None

    def __post_init__(self) -> None:
        sizes = set()  # (each given limit's joint count; tests not by np.atleast_*d: ~2 us less)
        for name in QUANTITIES:
            v = getattr(self, name)
            if v is None:
                continue
            try:
                a = np.array(v, dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f"{name} limits must be numbers, got {v!r}") from None
            if name == "position":
                a = a.reshape((1,) * (2 - a.ndim) + a.shape) if a.ndim < 2 else a  # (atleast_2d)
                if a.ndim != 2 or a.shape[-1] != 2 or not (a[:, 0] < a[:, 1]).all():
                    raise ValueError("position limits must be [lower, upper] or one such pair per "
                                     f"joint (shape (n, 2)) with lower < upper, got shape {a.shape}")
            else:
                a = a.reshape(1) if a.ndim == 0 else a
                if a.ndim != 1:
                    raise ValueError(f"{name} limits must be one number or one per joint, got "
                                     f"shape {a.shape}")
                if not (a > 0).all():
                    raise ValueError(f"{name} limits must be > 0")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
            sizes.add(len(a))
        object.__setattr__(self, "_joints", sizes.pop() if len(sizes) == 1 else -len(sizes))

    def for_joints(self, n: int) -> "Limits":
        """Broadcast scalar limits to ``n`` joints.

        Raises
        ------
        ValueError
            When a limit has neither one value nor ``n`` values (names the limit).
        """
        if self._joints == n or self._joints == 0:  # already one value per joint (Why the
            return self  # count kept (0: no limit, < 0: counts differ): 0.4 us a test, 3 a solve)
        kw = {}
        for name in QUANTITIES:
            v = getattr(self, name)
            if v is None:
                kw[name] = None
                continue
            if len(v) not in (1, n):
                raise ValueError(f"{name} limits: {len(v)} values for {n} joints (give one value "
                                 f"for all joints or one per joint)")
            kw[name] = np.broadcast_to(v, (n, 2) if name == "position" else (n,)).copy()
        return Limits(**kw)

    def to_dict(self) -> dict[str, Any]:
        return {k: (None if getattr(self, k) is None else getattr(self, k).tolist())
                for k in QUANTITIES}

    @property
    def empty(self) -> bool:
        return all(getattr(self, k) is None for k in QUANTITIES)


@dataclass(frozen=True)
class Violation:
    """The worst excess of one limit on one joint."""

    quantity: str
    joint: str
    time: float
    value: float
    limit: float
    ratio: float  # |value| / limit; position: |value - centre| / half-range

    def describe(self, si_base: str | None = None, user_base: str | None = None) -> str:
        """One sentence; with ``si_base`` (the joint's SI unit, ``rad`` or ``m``) the value
        and limit carry their units, and ``user_base`` (``deg``, ``mm``) adds the value in
        the unit the spec was written in."""
        order = QUANTITIES.index(self.quantity) if self.quantity in QUANTITIES else None
        if si_base is None or order is None or si_base not in ("rad", "m"):
            value, limit = f"{abs(self.value) if order else self.value:.6g}", f"{self.limit:.6g}"
        else:
            from .units import in_user_unit

            value = in_user_unit(abs(self.value) if order else self.value, si_base, user_base,
                                 order)
            limit = in_user_unit(self.limit, si_base, user_base, order)
        if self.quantity == "position":
            return (f"position of {self.joint} reaches {value} at t={self.time:.6g} s, "
                    f"outside its limit {limit}")
        return (f"{self.quantity} of {self.joint} reaches {value} at "
                f"t={self.time:.6g} s, limit {limit} (ratio {self.ratio:.6g})")


@dataclass(frozen=True)
class Verification:
    """Result of an independent check.

    ``certified`` is True when every limit holds (within ``rtol``) and every stated condition
    (waypoints, boundary states, continuity) is met within ``atol``. ``method`` says how the
    extrema were found: ``exact`` (continuous time, root-based) or ``sampled`` (at
    ``resolution`` seconds; not a proof between samples).
    """

    method: str
    resolution: float | None
    extrema: Extrema
    limits: Limits
    ratios: dict[str, np.ndarray]
    violations: tuple[Violation, ...]
    max_violation: float
    worst_ratio: float
    condition_error: float
    certified: bool
    notes: tuple[str, ...] = field(default=())
    sampled: tuple["SampledCheck", ...] = field(default=())

    @property
    def peaks(self) -> dict[str, np.ndarray]:
        return self.extrema.peak

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "resolution_s": self.resolution,
            "certified": self.certified,
            "max_violation": self.max_violation,
            "worst_ratio": self.worst_ratio,
            "condition_error": self.condition_error,
            "peaks": {k: v.tolist() for k, v in self.extrema.peak.items()},
            "peak_times": {k: v.tolist() for k, v in self.extrema.peak_time.items()},
            "position_range": [self.extrema.minimum["position"].tolist(),
                               self.extrema.maximum["position"].tolist()],
            "ratios": {k: v.tolist() for k, v in self.ratios.items()},
            "violations": [v.__dict__ for v in self.violations],
            "notes": list(self.notes),
            "sampled": [c.to_dict() for c in self.sampled],
        }


@dataclass(frozen=True)
class SampledCheck:
    """A limit the exact check cannot see (e.g. joint torque), checked on samples.

    Attributes
    ----------
    quantity : str
        What was checked (``"torque"``).
    unit : str
    resolution : float
        Largest time step between samples [s]; not a proof between samples.
    samples : int
    peak, peak_time, limit, ratio : arrays, shape (n,)
        Max |value| over the samples per joint, when, the bound, and ``peak / limit``.
    """

    quantity: str
    unit: str
    resolution: float
    samples: int
    peak: np.ndarray
    peak_time: np.ndarray
    limit: np.ndarray
    ratio: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {"quantity": self.quantity, "unit": self.unit, "method": "sampled",
                "resolution_s": self.resolution, "samples": self.samples,
                "worst_ratio": float(np.max(self.ratio)), "peaks": self.peak.tolist(),
                "peak_times": self.peak_time.tolist(), "limits": self.limit.tolist(),
                "ratios": self.ratio.tolist()}


def with_sampled(ver: Verification, checks: list[SampledCheck], joint_names: tuple[str, ...] = (),
                 rtol: float = 1e-9) -> Verification:
    """``ver`` with sampled checks added: their violations, ratios, worst ratio and a note.

    The exact part stays exact (``method``); the note says which quantities were sampled and
    at which resolution, so a result never claims an exact certificate for them.
    """
    if not checks:
        return ver
    n = ver.extrema.peak["position"].size
    joints = list(joint_names) or [f"q{j + 1}" for j in range(n)]
    viol = list(ver.violations)
    ratios = dict(ver.ratios)
    notes = list(ver.notes)
    excess = [ver.max_violation]
    for c in checks:
        ratios[c.quantity] = c.ratio
        excess.append(float(np.max(c.ratio - 1.0)))
        for j in np.nonzero(c.ratio > 1.0 + rtol)[0]:
            viol.append(Violation(c.quantity, joints[j], float(c.peak_time[j]), float(c.peak[j]),
                                  float(c.limit[j]), float(c.ratio[j])))
        notes.append(f"{c.quantity} checked by sampling ({c.samples} samples, every "
                     f"{c.resolution:.3g} s at most; not a proof between samples), worst ratio "
                     f"{float(np.max(c.ratio)):.6g}; the other limits exactly")
    viol.sort(key=lambda v: -v.ratio)
    worst = max([ver.worst_ratio] + [float(np.max(c.ratio)) for c in checks])
    ok = ver.certified and all(float(np.max(c.ratio)) <= 1.0 + rtol for c in checks)
    return replace(ver, violations=tuple(viol), ratios=ratios, notes=tuple(notes),
                   worst_ratio=worst, max_violation=max(0.0, max(excess)), certified=ok,
                   sampled=tuple(ver.sampled) + tuple(checks))


# ---------------------------------------------------------------------------- verification
def verify(traj: Trajectory | SampledTrajectory, limits: Limits | None = None, *,
           conditions: list[tuple[float, int, np.ndarray]] | None = None,
           continuity_order: int | list[int] | None = None,
           rtol: float = 1e-9, atol: float = 1e-9) -> Verification:
    """Check a trajectory against limits and conditions, independently of how it was made.

    Parameters
    ----------
    traj : Trajectory or SampledTrajectory
    limits : Limits, optional
        Scalars broadcast to every joint.
    conditions : list of (time, order, values (n,)), optional
        Values the trajectory must take: e.g. ``(4.0, 0, q_B)`` for pass-through of waypoint B,
        ``(0.0, 1, v0)`` for the start velocity. NaN entries are not checked.
    continuity_order : int or list of int, optional
        For a ``Trajectory``: derivative order up to which it must be continuous at each
        interior breakpoint (a list gives one order per breakpoint).
    rtol, atol : float
        A limit holds when ``peak <= limit * (1 + rtol)``; conditions when the error <= atol
        (scaled by ``max(1, |value|)``).

    Returns
    -------
    Verification
    """
    n = traj.n_joints
    limits = (limits or Limits()).for_joints(n)
    ex = extrema(traj)
    ratios, violations, excess, worst = _limit_ratios(ex, limits, traj.joint_names, rtol)
    cond_err = max(_condition_error(traj, conditions or []),
                   _continuity_error(traj, continuity_order))
    notes: list[str] = []
    if cond_err > atol:
        notes.append(f"conditions/continuity not met: max relative error {cond_err:.3g}")
    jump, jump_note = _acceleration_jump(traj, limits)
    if jump_note:
        cond_err = max(cond_err, jump)
        notes.append(jump_note)
    if isinstance(traj, SampledTrajectory):
        method, resolution = "sampled", traj.resolution
        # only what a limit actually checks: an estimated jerk nobody limits is not a caveat
        checked = [q for q in traj.estimated if getattr(limits, q, None) is not None]
        if checked:
            notes.append("estimated by finite differences: " + ", ".join(checked))
    else:
        method, resolution = "exact", None
    certified = not violations and cond_err <= atol
    violations.sort(key=lambda v: -v.ratio)
    return Verification(method, resolution, ex, limits, ratios, tuple(violations),
                        max(0.0, excess), worst, cond_err, certified, tuple(notes))


_SYMMETRIC = QUANTITIES[1:]  # velocity, acceleration, jerk: bounds on the absolute value


def _limit_ratios(ex: Extrema, limits: Limits, names, rtol: float):
    """Per-quantity peak/limit ratios, the violations (ratio > 1 + rtol), the largest
    relative excess and the largest ratio (0 without limits); position as distance from the
    range centre over the half-range."""
    ratios: dict[str, np.ndarray] = {}
    violations: list[Violation] = []
    excess, top = 0.0, []
    pos = limits.position
    if pos is not None:
        lo, hi = pos[:, 0], pos[:, 1]
        c, half = (lo + hi) / 2.0, (hi - lo) / 2.0
        above = (ex.maximum["position"] - c) / half
        below = (c - ex.minimum["position"]) / half
        r = np.maximum(above, below)
        ratios["position"] = r
        top.append(float(r.max()))
        excess = max(excess, top[-1] - 1.0)
        for j in np.flatnonzero(r > 1.0 + rtol):
            side = "maximum" if above[j] >= below[j] else "minimum"
            bound = hi[j] if above[j] >= below[j] else lo[j]
            violations.append(Violation("position", names[j],
                                        float(getattr(ex, side + "_time")["position"][j]),
                                        float(getattr(ex, side)["position"][j]), float(bound),
                                        float(r[j])))
    for name in _SYMMETRIC:
        lim = getattr(limits, name)
        if lim is None:
            continue
        r = ex.peak[name] / lim
        ratios[name] = r
        worst = float(r.max())
        top.append(worst)
        excess = max(excess, worst - 1.0)
        if worst <= 1.0 + rtol:
            continue
        for j in np.flatnonzero(r > 1.0 + rtol):
            violations.append(Violation(name, names[j], float(ex.peak_time[name][j]),
                                        float(ex.peak[name][j]), float(lim[j]), float(r[j])))
    return ratios, violations, excess, max(top, default=0.0)


def _condition_error(traj, conditions) -> float:
    """Largest relative error of the stated values (all evaluated in one batched pass)."""
    if not conditions:
        return 0.0
    n = traj.n_joints
    t = np.array([c[0] for c in conditions], dtype=float)
    orders = [int(c[1]) for c in conditions]
    order = np.array(orders, dtype=int)
    try:
        want = np.array([c[2] for c in conditions], dtype=float).reshape(t.size, n)
    except ValueError:  # scalars among the values: broadcast one by one
        want = np.array([np.broadcast_to(np.asarray(c[2], dtype=float), (n,))
                         for c in conditions])
    got = None
    if isinstance(traj, Trajectory) and max(orders) <= MAX_ORDER:
        if COMPILED and min(orders) >= 0:  # (evaluate()'s kernel without its tests: ~3 us less)
            got = evaluate_at(traj.coeffs, traj.breaks, t, order, _falling(traj.coeffs.shape[-1]))
        got = evaluate(traj, t, order) if got is None else got
    else:
        got = np.array([traj.sample(np.array([ti]), int(o), clip=False)[0]
                        for ti, o in zip(t, order)])
    mask = np.isfinite(want)
    if mask.all():  # every value stated (Why no gathers: ~1.5 us of a ~0.15 ms solve)
        e = np.abs(got - want) / np.maximum(1.0, np.abs(want))
    elif not mask.any():
        return 0.0
    else:
        e = np.abs(got[mask] - want[mask]) / np.maximum(1.0, np.abs(want[mask]))
    return float(e.max())



def _continuity_error(traj, continuity_order) -> float:
    """Largest relative jump of derivatives 0..order at interior breakpoints (all at once)."""
    if not isinstance(traj, Trajectory) or continuity_order is None or traj.n_segments < 2:
        return 0.0
    m = traj.n_segments - 1
    orders = np.broadcast_to(np.asarray(continuity_order, dtype=int), (m,))
    c, h = traj.coeffs, traj.durations[:-1]
    K = c.shape[-1]
    from .extrema_kernel import continuity_error

    got = continuity_error(c, h, orders, _falling(K, min(max(int(orders.max()), 0), K - 1)))
    if got is not None:  # (Why compiled: ~0.2 ms in numpy on 450 pieces, a fifth of the check)
        return got
    from .extrema_reference import continuity_error_numpy

    return continuity_error_numpy(c, h, orders)


def _acceleration_jump(traj, limits: Limits, rtol: float = 1e-9) -> tuple[float, str | None]:
    """The largest jump of q, q' or q'' at an interior breakpoint when a jerk limit is set.

    Why: a jump of the acceleration is an impulse of jerk, which the pieces' own extrema never
    show; a jerk-limited motion must be C2. Each jump is relative to ``max(1, |value|, the
    acceleration limit)`` (round-off of an exact C2 join: ~1e-12). Returns (relative jump, a
    sentence naming the joint and the time) or (0, None).
    """
    if limits.jerk is None or not isinstance(traj, Trajectory) or traj.n_segments < 2:
        return 0.0, None
    c, h = traj.coeffs, traj.durations[:-1]
    K = c.shape[-1]
    powers = h[:, None] ** np.arange(K)[None, :]
    table = _falling(K, min(2, K - 1))
    alim = limits.acceleration if limits.acceleration is not None else np.zeros(traj.n_joints)
    worst = (0.0, 0, 0, 0, 0.0)
    for k in range(min(2, K - 1) + 1):
        fall = table[k, : K - k]
        left = np.einsum("snk,sk->sn", c[:-1][..., k:] * fall, powers[:, : K - k])
        right = c[1:][..., k] * fall[0]
        scale = np.maximum(1.0, np.abs(right))
        if k == 2:
            scale = np.maximum(scale, alim[None, :])
        rel = np.abs(left - right) / scale
        i = np.unravel_index(int(np.argmax(rel)), rel.shape)
        if rel[i] > worst[0]:
            worst = (float(rel[i]), k, int(i[0]), int(i[1]), float(abs(left - right)[i]))
    rel, k, s_i, j, size = worst
    if rel <= rtol:
        return 0.0, None
    what = ORDER_NAMES[k]
    return rel, (f"a jerk limit needs a continuous motion up to acceleration: the {what} of "
                 f"{traj.joint_names[j]} jumps by {size:.6g} at t={traj.breaks[s_i + 1]:.6g} s "
                 "(an impulse of jerk)")


def time_scale_to_fit(verification: Verification) -> float:
    """Smallest uniform time-stretch factor ``s >= 1`` that brings v/a/j within limits.

    Stretching time by ``s`` divides velocity by ``s``, acceleration by ``s^2`` and jerk by
    ``s^3`` (position limits are unaffected, so they are not considered here).
    """
    s = 1.0
    for k, name in enumerate(QUANTITIES[1:], start=1):
        r = verification.ratios.get(name)
        if r is not None:
            s = max(s, float(np.max(r)) ** (1.0 / k))
    return s
