"""Time laws ``mu(t)`` for a geometric Bezier path (paper 004 §3, §5.1).

The Bezier is a path in ``mu in [0, 1]``. A time law must start at path rate
``s0 = |V0| / |C'(0)|`` and end at ``s1 = |V1| / |C'(1)|`` so that the Cartesian velocity is
V0 at the start and V1 at the end (with eq. (1), ``C'(0) = 3 kA V0``, hence ``s0 = 1/(3 kA)``).

Two laws, both piecewise polynomial in t (so the composed trajectory stays exact):

* **rate profile** (closed form): ``mu_dot`` piecewise linear through ``(0, s0)``,
  ``(rT, c)``, ``((1-r)T, c)``, ``(T, s1)`` with ``c`` fixed by ``mu(T) = 1``. Its *natural*
  duration ``T = 2/(s0+s1)`` makes ``mu_dot`` a straight ramp from s0 to s1 (constant when
  ``s0 = s1``: the Bezier's own parameterization). Used when that natural timing respects the
  Cartesian limits. Rest-to-rest paths (``s0 = s1 = 0``) get the shortest T that a closed-form
  bound certifies.
* **TOPP-RA** (toppra 0.6): time-optimal under per-axis velocity and acceleration limits with
  the boundary path rates s0, s1; its gridpoint rates are joined by constant path
  acceleration (toppra's ``ParametrizeConstAccel`` rule), i.e. ``mu(t)`` piecewise quadratic.
  Used when the natural timing violates a limit (or when asked). The orientation path gets the
  same treatment on its accumulated rotation angle (:func:`orientation_toppra`).

Synchronization (§5.1): the shorter law is re-timed to the longer duration by
``mu(t) = law(sigma(t))`` (:class:`WarpedLaw`, exact form :func:`warp_exact`), which keeps both
boundary rates and never speeds the path up.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import polynomial as npoly

from ...curves.bezier import CubicBezier, SphericalBezier, compose
from ...trajectory import Trajectory
from ...verify import exact_peaks


def rate_profile(s0: float, s1: float, T: float,
                 ramps: tuple[float | None, float | None] | None = None) -> Trajectory:
    """Time law ``mu(t)`` on ``[0, T]`` with ``mu_dot(0) = s0``, ``mu_dot(T) = s1``.

    ``mu_dot`` goes linearly from s0 to a plateau c over ``ta``, stays at c, and goes linearly
    to s1 over the last ``tb``; c is fixed by ``mu(T) = 1``.

    Parameters
    ----------
    ramps : (ta, tb), optional
        Ramp durations (None entry: ``T/2``). Default: ``ta = tb = min(T/2, 1/(s0+s1))``.
        They are shrunk together if needed so that ``ta + tb <= T`` and ``c >= 0``.

    Returns
    -------
    Trajectory, 1 joint ``mu``, up to 3 quadratic pieces; ``mu_dot >= 0`` throughout.
    """
    if not (T > 0 and s0 >= 0 and s1 >= 0):
        raise ValueError("rate_profile needs T > 0 and non-negative path rates")
    ssum = s0 + s1
    if ramps is None:
        # Why this length: the plateau c stays >= 0 (no backing up along the path) for every T
        ta = tb = 0.5 * T if ssum * T <= 2.0 else 1.0 / ssum
    else:
        ta = 0.5 * T if ramps[0] is None else float(ramps[0])
        tb = 0.5 * T if ramps[1] is None else float(ramps[1])
        f = min(1.0, T / (ta + tb))
        if s0 * ta + s1 * tb > 1.9:
            f = min(f, 1.9 / (s0 * ta + s1 * tb))
        ta, tb = ta * f, tb * f
    c = (1.0 - s0 * ta / 2.0 - s1 * tb / 2.0) / (T - ta / 2.0 - tb / 2.0)
    knots_t, knots_v = [0.0], [s0]
    if ta > 1e-12 * T:
        knots_t.append(ta), knots_v.append(c)
    if T - tb - knots_t[-1] > 1e-12 * T:
        knots_t.append(T - tb), knots_v.append(c)
    knots_t.append(T), knots_v.append(s1)
    coeffs, mu = [], 0.0
    for i in range(len(knots_t) - 1):
        dt = knots_t[i + 1] - knots_t[i]
        a = (knots_v[i + 1] - knots_v[i]) / dt
        coeffs.append([[mu, knots_v[i], a / 2.0]])
        mu += knots_v[i] * dt + a * dt * dt / 2.0
    return Trajectory(np.array(knots_t), np.array(coeffs), ("mu",))


def natural_duration(s0: float, s1: float) -> float | None:
    """``2 / (s0 + s1)``: duration of the straight-ramp law (None when both rates are 0)."""
    return 2.0 / (s0 + s1) if s0 + s1 > 0 else None


def _derivative_bounds(curve: CubicBezier) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis max |C'(mu)| (quadratic: ends and vertex) and max |C''(mu)| (linear: ends)."""
    c = curve.power_coeffs
    d1 = np.stack([c[1], 2 * c[2], 3 * c[3]])  # C' = d1[0] + d1[1] mu + d1[2] mu^2
    cand = [d1[0], d1.sum(axis=0)]
    with np.errstate(divide="ignore", invalid="ignore"):
        mv = np.where(np.abs(d1[2]) > 0, -d1[1] / (2 * d1[2]), 0.0)
    mv = np.clip(mv, 0.0, 1.0)
    cand.append(d1[0] + d1[1] * mv + d1[2] * mv**2)
    cp = np.max(np.abs(cand), axis=0)
    cpp = np.maximum(np.abs(2 * c[2]), np.abs(2 * c[2] + 6 * c[3]))
    return cp, cpp


def rest_to_rest_duration(curve: CubicBezier, vmax: np.ndarray, amax: np.ndarray) -> float:
    """Shortest T for which the rest-to-rest rate profile provably respects the limits.

    With ``s0 = s1 = 0`` the profile is a triangle of peak ``2/T`` and slope ``4/T^2``, so per
    axis ``|v| <= 2 C'max / T`` and ``|a| <= 4 (C''max + C'max) / T^2``.
    """
    cp, cpp = _derivative_bounds(curve)
    t = max(np.max(2 * cp / vmax), np.max(2 * np.sqrt((cpp + cp) / amax)))
    return float(max(t, 1e-6))


def within_limits(traj: Trajectory, vmax: np.ndarray, amax: np.ndarray, tol: float = 1e-9) -> bool:
    """Exact per-axis velocity/acceleration check (roots of the next derivative)."""
    pk = exact_peaks(traj, max_order=2)
    return bool(np.all(pk["velocity"] <= vmax * (1 + tol)) and
                np.all(pk["acceleration"] <= amax * (1 + tol)))


def _const_accel_law(inst, grid: np.ndarray, s0: float, s1: float) -> Trajectory | None:
    """TOPP-RA's grid velocities as an exact piecewise-quadratic ``mu(t)`` (constant path
    acceleration between grid points, as toppra's ParametrizeConstAccel); None if infeasible."""
    _, sd, _ = inst.compute_parameterization(s0, s1)
    if sd is None or not np.all(np.isfinite(sd)):
        return None
    sd = np.maximum(sd, 0.0)
    ds = np.diff(grid)
    dt = 2 * ds / np.maximum(sd[:-1] + sd[1:], 1e-300)
    acc = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)
    return Trajectory(np.concatenate([[0.0], np.cumsum(dt)]),
                      np.stack([grid[:-1], sd[:-1], acc / 2], axis=1)[:, None, :], ("mu",))


@dataclass(frozen=True)
class ToppraLaw:
    """A TOPP-RA time law and whether it passed its own check.

    Attributes
    ----------
    law : Trajectory
        ``mu(t)``, piecewise quadratic (one joint ``mu``).
    passed : bool
        The exact composed trajectory is within the limits. False: even the last margin
        left an excess (the law is the last one tried; the certificate will show the excess).
    margin : float
        The limit scale of that law.
    """

    law: Trajectory
    passed: bool
    margin: float


TOPPRA_MARGINS = (0.995, 0.98, 0.95, 0.9)  # limit scales tried in order (position law)
ORIENTATION_MARGINS = (0.995, 0.98, 0.95)  # the same for the orientation law


def toppra_law(curve: CubicBezier, s0: float, s1: float, vmax: np.ndarray, amax: np.ndarray,
               n_grid: int = 200) -> ToppraLaw | None:
    """Time-optimal ``mu(t)`` from TOPP-RA; None when TOPP-RA finds no parameterization.

    The limits are applied with the margins :data:`TOPPRA_MARGINS` until the exact composed
    trajectory satisfies them (TOPP-RA constrains the gridpoints only); ``passed`` says
    whether one did.
    """
    import toppra

    from ...adapters import toppra as adapter

    path = toppra.PolynomialPath(curve.power_coeffs.T.copy())
    grid = adapter.uniform_grid(n_grid)

    def run(margin):
        inst = adapter.instance(adapter.constraints(vmax, amax, scale=margin), path, grid)
        return _const_accel_law(inst, grid, s0, s1)

    def check(law):
        return 0.0 if within_limits(compose(curve, law), vmax, amax) else np.inf

    out = adapter.back_off(run, check, margins=TOPPRA_MARGINS)
    return None if out.result is None else ToppraLaw(out.result, out.passed, out.scale)


#: largest stretch of a time law by :class:`WarpedLaw` (1e12: its 3 pieces keep 4 digits)
WARP_MAX = 1e12


class WarpedLaw:
    """``mu(t) = law(sigma(t))``: a time law re-timed to a longer duration, ends kept.

    ``sigma`` maps ``[0, T]`` onto ``[0, law.tf]`` with ``sigma_dot = 1`` at both ends and
    ``0 < sigma_dot <= 1`` between (a :func:`rate_profile` scaled by ``law.tf``), so the path
    rate never exceeds the original law's at the same path point and the boundary rates are
    unchanged. Identity when ``T == law.tf``.
    """

    def __init__(self, law: Trajectory, T: float | None = None, ramps=None):
        self.law = law
        self.tf = float(law.tf if T is None else max(T, law.tf))
        Ts = law.tf
        if self.tf > WARP_MAX * Ts:  # (its ramps of ~Ts would vanish beside tf in float64)
            raise ValueError(
                f"a segment's orientation would be stretched over {self.tf:.6g} s, more than "
                f"{WARP_MAX:g} x its own time law's {Ts:.6g} s: the segment's position and "
                "orientation timings are too far apart for double precision; check the "
                "waypoints' positions and velocities")
        self.sigma = (None if self.tf <= Ts * (1 + 1e-12)
                      else rate_profile(1.0 / Ts, 1.0 / Ts, self.tf, ramps))

    def sample(self, t, order: int = 0) -> np.ndarray:
        """mu (order 0) or mu_dot (order 1), shape (N, 1)."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), 0.0, self.tf)
        if self.sigma is None:
            return self.law.sample(t, order)
        Ts = self.law.tf
        s = np.clip(Ts * self.sigma.sample(t)[:, 0], 0.0, Ts)
        if order == 0:
            return self.law.sample(s)
        return self.law.sample(s, 1) * (Ts * self.sigma.sample(t, 1))


def orientation_toppra(sb: SphericalBezier, s0: float, s1: float, w_max: float, dw_max: float,
                       n_grid: int = 200) -> Trajectory | None:
    """Time-optimal ``mu(t)`` for the spherical path under ``|w| <= w_max`` and a tangential
    angular acceleration ``|d|w|/dt| <= dw_max`` (TOPP-RA on the rotation angle ``theta(mu)``
    accumulated along the path, ``d theta/d mu = |rate(mu)|``), or None if infeasible.
    """
    import toppra

    from ...adapters import toppra as adapter

    mus = np.linspace(0.0, 1.0, 2 * n_grid + 1)
    g = np.linalg.norm(sb.rate(mus), axis=1)
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(mus))])
    path = toppra.SplineInterpolator(mus, theta[:, None])
    grid = adapter.uniform_grid(n_grid)

    def run(margin):
        cons = adapter.constraints(np.array([w_max]), np.array([dw_max]), scale=margin)
        return _const_accel_law(adapter.instance(cons, path, grid), grid, s0, s1)

    def check(law):  # sampled angular speed (the orientation is not polynomial)
        t = np.linspace(0.0, law.tf, 2001)
        mu = np.clip(law.sample(t)[:, 0], 0, 1)
        ok = np.max(np.linalg.norm(sb.rate(mu), axis=1) * law.sample(t, 1)[:, 0]) <= w_max
        return 0.0 if ok else np.inf

    return adapter.back_off(run, check, margins=ORIENTATION_MARGINS).result


WARP_SHAPES = (None, (None, None))  # sigma ramps: short (default), then half the duration each


def warp_exact(law: Trajectory, T: float, ramps=None) -> Trajectory:
    """Exact piecewise-polynomial form of :class:`WarpedLaw` ``law(sigma(t))`` on ``[0, T]``.

    ``sigma`` and ``law`` are piecewise quadratic, so each piece of the result is a quartic in
    t; its breaks are sigma's and the times where sigma crosses the law's breaks (from the
    stable root formula of the monotone quadratic).
    """
    Ts = law.tf
    if T <= Ts * (1 + 1e-12):
        return law
    rho = rate_profile(1.0 / Ts, 1.0 / Ts, T, ramps)
    sc = rho.coeffs[:, 0, :3] * Ts  # sigma pieces, ascending powers of local time
    cuts = [rho.breaks]
    for p in range(rho.n_segments):
        c0, c1, c2 = sc[p]
        t0, t1 = rho.breaks[p], rho.breaks[p + 1]
        hi = c0 + c1 * (t1 - t0) + c2 * (t1 - t0) ** 2
        tgt = law.breaks[(law.breaks > c0) & (law.breaks < hi)] - c0
        disc = np.sqrt(np.maximum(c1 * c1 + 4 * c2 * tgt, 0.0))
        cuts.append(t0 + 2 * tgt / (c1 + disc))
    br = np.unique(np.concatenate(cuts))
    br = br[np.concatenate([[True], np.diff(br) > 1e-12 * T])]
    br[-1] = T
    coeffs = np.zeros((br.size - 1, 1, 5))
    for i in range(br.size - 1):
        ta = br[i]
        p = min(int(np.searchsorted(rho.breaks, 0.5 * (ta + br[i + 1]), side="right") - 1),
                rho.n_segments - 1)
        d = ta - rho.breaks[p]
        c0, c1, c2 = sc[p]
        s = np.array([c0 + c1 * d + c2 * d * d, c1 + 2 * c2 * d, c2])  # sigma(ta + u)
        smid = s[0] + s[1] * (br[i + 1] - ta) / 2 + s[2] * ((br[i + 1] - ta) / 2) ** 2
        j = int(law.segment_index(np.array([smid]))[0])
        m = law.coeffs[j, 0, :3]
        s[0] -= law.breaks[j]
        out = npoly.polyadd(npoly.polyadd([m[0]], m[1] * s), m[2] * npoly.polymul(s, s))
        coeffs[i, 0, : out.size] = out
    return Trajectory(br, coeffs, ("mu",))


def retime_position(curve: CubicBezier, law: Trajectory, s0: float, s1: float, T: float,
                    vmax: np.ndarray, amax: np.ndarray) -> tuple[Trajectory, str, bool]:
    """A position law of duration ``T >= law.tf`` with the same boundary rates, within limits.

    Tries, in order: warping ``law`` (short, then wide sigma ramps), the rate profile of
    duration T, and TOPP-RA with a velocity limit lowered (not below the boundary velocities)
    until its duration just fits under T, warped for the rest.

    Returns
    -------
    (law, how, ok) : ``ok`` is False when no candidate met the limits (the first is returned).
    """
    def fits(c):
        return within_limits(compose(curve, c), vmax, amax)

    cands = [("warp", lambda: warp_exact(law, T)),
             ("warp (wide)", lambda: warp_exact(law, T, (None, None))),
             ("rate profile", lambda: rate_profile(s0, s1, T)),
             ("rate profile (wide)", lambda: rate_profile(s0, s1, T, (None, None)))]
    first = None
    for how, make in cands:
        c = make()
        first = first or (c, how)
        if fits(c):
            return c, how, True
    d = curve.evaluate([0.0, 1.0], 1) * np.array([[s0], [s1]])
    vb = np.max(np.abs(d), axis=0) * 1.001
    lo, hi, best = 0.0, 1.0, None
    for _ in range(12):
        lam = 0.5 * (lo + hi)
        res = toppra_law(curve, s0, s1, np.maximum(lam * vmax, vb), amax)
        c = None if res is None else res.law  # (checked after the warp below)
        if c is None or c.tf > T:
            lo = lam
        else:
            hi, best = lam, c
    if best is not None:
        for shape in WARP_SHAPES:
            c = warp_exact(best, T, shape)
            if fits(c):
                return c, f"TOPP-RA at {hi:.3g} x velocity limit + warp", True
    return first[0], first[1], False


def orientation_sampler(segs, t_wp: np.ndarray):
    """Callable ``t (N,) -> (quaternions (N, 4), world angular velocity (N, 3))`` over the
    whole multi-segment motion (each segment's spherical Bezier at its own time law)."""
    def sample(t):
        t = np.atleast_1d(np.asarray(t, float))
        idx = np.clip(np.searchsorted(t_wp, t, side="right") - 1, 0, len(segs) - 1)
        q = np.zeros((t.size, 4))
        w = np.zeros((t.size, 3))
        for i, s in enumerate(segs):
            m = idx == i
            if m.any():
                q[m], w[m] = s.orientation(t[m] - t_wp[i])
        # one continuous sign along the motion (same rotations), for readable plots/CSV
        for j in range(1, t.size):
            if q[j] @ q[j - 1] < 0:
                q[j] = -q[j]
        return q, w

    return sample


AXES = ("x", "y", "z")


@dataclass(frozen=True)
class SegmentPlan:
    """One replanned segment (times local, from 0)."""

    name: str
    k: tuple[float, ...]
    k_raw: float | None
    clamped: bool
    J: float
    curve: CubicBezier
    spherical: SphericalBezier
    pos_law: Trajectory
    ori_law: "WarpedLaw"
    position: Trajectory
    time_law: str
    notes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.position.duration

    def orientation(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Quaternions (N, 4) and world angular velocity (N, 3) at local times t."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), 0.0, self.ori_law.tf)
        mu = np.clip(self.ori_law.sample(t)[:, 0], 0.0, 1.0)
        return self.spherical.evaluate(mu), self.spherical.rate(mu) * self.ori_law.sample(t, 1)


class SegmentInfeasible(Exception):
    """No time law satisfies the limits on a segment (-> Status.INFEASIBLE)."""
