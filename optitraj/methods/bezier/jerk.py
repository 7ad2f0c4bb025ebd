"""Complete real-time replanning: the paper's Bezier geometry + a jerk-limited time law.

Paper 004 replans from any pose and velocity to a target pose and velocity "within the
kinematic constraints"; this module makes the COMPLETE replanning (geometry of eq. 1, 3, 5,
8 and the time laws of position and orientation, synchronized as in §5.1) respect per-axis
Cartesian velocity, acceleration AND jerk limits with a fixed, small amount of work per
target (compiled with numba when installed; :mod:`.jerk_bounds`).

One law on the path, limits per axis. Why on the path: the replanned Bezier is the paper's
result, so the path is kept (``q(t) = C(s(t))``); why per axis: the exact verifier and Ruckig
both check per axis. With ``0 <= ds <= V``, ``|dds| <= A``, ``|ddds| <= J`` (derivatives of
s in time; ``C1, C2, C3`` the derivatives of the curve in s)::

    |q1_i| = |C1_i ds|                                 <= P1_i V
    |q2_i| = |C2_i ds^2 + C1_i dds|                    <= P2_i V^2 + P1_i A
    |q3_i| = |C3_i ds^3 + 3 C2_i ds dds + C1_i ddds|   <= P3_i V^3 + 3 P2_i V A + P1_i J

where ``P1_i, P2_i, P3_i`` are the exact maxima of ``|C1_i|, |C2_i|, |C3_i|`` on the path.
The law is a double-S profile (jerk +-J, acceleration <= A, peak rate <= V) from ``ds = s0``
to ``ds = s1`` (the paper's boundary rates ``1/(3k)``: the Cartesian velocity at both ends is
the one asked for; ``dds = 0`` at both ends, so the start acceleration is ``C2(0) s0^2``, the
paper's curves being C1 only), the fastest over :data:`CRUISE` peak rates (fixed work).
It is then refined (:func:`refined`, :data:`REFINE` rounds): the same bounds evaluated per
phase of the law, on the path interval that phase covers, scale V, A, J; a refined law is
kept only if its per-phase bounds hold, so every returned law is within the limits by
construction. ``s(t)`` is piecewise cubic, so ``C(s(t))`` is an exact piecewise polynomial
(degree 9) that :func:`optitraj.verify.verify` certifies independently
(:mod:`.jerk_plan`).

Orientation: the same law on the spherical Bezier's parameter with bounds of its angular
rates from the chart curve (:mod:`.jerk_bounds`; checked on samples).
Synchronization (§5.1): the shorter law is stretched to the longer duration by lowering its
peak rate (safeguarded Newton, :func:`stretch`).

Fallback order when no law exists (the boundary rate is above what the bounds admit, the
path is too short to change rate under A and J, or the shorter law cannot be stretched):
raise k (position) or alpha (orientation; at the end of the larger rate) by
``max(GROWTH, 1.05 m / cap)`` (``m`` the boundary rate, ``cap`` the largest rate the bounds
admit), at most :data:`MAX_STEPS` times each; each step costs one more geometry + law (~ the cost of the first). A larger k lowers the boundary
rate ``1/(3k)`` and the end curvature terms, so a law exists for any boundary velocity
strictly inside the limits; on a limit the result is "not planned" (status 0).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .jerk_bounds import COMPILED, OUT, coefficients, geometry, phase_ratios
from .jerk_bounds import njit as _njit

__all__ = ["COMPILED", "OUT", "Law", "JerkReplan", "replan_jerk", "replan_jerk_into",
           "replan_jerk_batch", "unpack"]

CRUISE = (0.92, 0.75, 0.55, 0.35)  # candidate peak rates, fractions of (Vcap - max(s0, s1))
REFINE = 2  # refinement rounds of a law from the per-phase bounds
GROWTH, MAX_STEPS = 1.5, 12
_TINY = 1e-12


class Law(NamedTuple):
    """Double-S law on a path parameter: rates s0 -> vp -> s1, limits A, J, cruise Tc."""

    s0: float
    vp: float
    s1: float
    A: float
    J: float
    Tc: float

    @property
    def duration(self) -> float:
        return _duration(self.s0, self.vp, self.s1, self.A, self.J, self.Tc)


class JerkReplan(NamedTuple):
    """Result of one complete replanning (geometry of the paper + both time laws)."""

    k: float
    control_points: np.ndarray  # (4, 3): P_i, A, B, P_{i+1}
    control_quaternions: np.ndarray  # (4, 4): o_i, o_A, o_B, o_{i+1}
    position: Law
    orientation: Law
    duration: float
    steps: tuple[int, int]  # fallback steps taken: (k raised, alpha raised)
    phi: tuple[float, float]


# ----------------------------------------------------------------- 1-D double-S profile
@_njit
def _ramp(a, b, A, J):
    """Duration and distance of a rate change a -> b (acceleration 0 at both ends)."""
    dv = abs(b - a)
    T = dv / A + A / J if dv * J >= A * A else 2.0 * math.sqrt(dv / J)
    return T, 0.5 * (a + b) * T


@_njit
def _ramp_d(a, x, A, J):
    """:func:`_ramp` and its derivatives in the end rate x: (T, d, dT/dx, dd/dx)."""
    dv = abs(x - a)
    sg = 1.0 if x >= a else -1.0
    if dv * J >= A * A:
        T, dT = dv / A + A / J, sg / A
    else:
        T = 2.0 * math.sqrt(dv / J)
        dT = sg / math.sqrt(max(dv * J, _TINY))
    return T, 0.5 * (a + x) * T, dT, 0.5 * T + 0.5 * (a + x) * dT


@_njit
def _duration(s0, vp, s1, A, J, Tc):
    return _ramp(s0, vp, A, J)[0] + Tc + _ramp(vp, s1, A, J)[0]


@_njit
def _length_peak(s0, s1, A, J, lo, hi):
    """Peak rate in [lo, hi] whose two ramps cover exactly the path (Illinois on D - 1)."""
    flo = _ramp(s0, lo, A, J)[1] + _ramp(lo, s1, A, J)[1] - 1.0
    fhi = _ramp(s0, hi, A, J)[1] + _ramp(hi, s1, A, J)[1] - 1.0
    side = 0
    for _ in range(80):
        x = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        f = _ramp(s0, x, A, J)[1] + _ramp(x, s1, A, J)[1] - 1.0
        if abs(f) < 1e-14 or hi - lo < 1e-15 * hi:
            return x if f <= 0 else lo
        if f > 0:
            hi, fhi = x, f
            if side == 1:
                flo *= 0.5
            side = 1
        else:
            lo, flo = x, f
            if side == -1:
                fhi *= 0.5
            side = -1
    return lo


@_njit
def best_law(s0, s1, n1, a1, a2, b1, b2, b3):
    """Fastest double-S law over the :data:`CRUISE` candidates.

    ``n1 .. b3``: max over axes of P1/vmax, P1/amax, P2/amax, P1/jmax, P2/jmax, P3/jmax (module
    notes). Returns ``(ok, s0, vp, s1, A, J, Tc, grow)``; with ``ok = 0`` no law exists and
    ``grow`` is the factor by which the handle (k or phi) should grow.
    """
    m = s0 if s0 > s1 else s1
    cap = min(1.0 / n1, 1.0 / math.sqrt(a2), 1.0 / b3 ** (1.0 / 3.0)) * (1.0 - 1e-9)
    if m >= cap:
        # Why this factor: the boundary rate is 1/(3k) (or |w|/(3 phi)) and the bounds change
        # little with the handle while it is short, so m/cap ~ 1/k
        return 0.0, s0, 0.0, s1, 0.0, 0.0, 0.0, max(GROWTH, 1.05 * m / cap)
    best = (0.0, s0, 0.0, s1, 0.0, 0.0, 0.0, GROWTH)
    bt = math.inf
    for f in CRUISE:
        V = m + f * (cap - m)
        A = min((1.0 - a2 * V * V) / a1, (1.0 - b3 * V ** 3) / (6.0 * b2 * V))
        J = (1.0 - b3 * V ** 3 - 3.0 * b2 * V * A) / b1
        T0, d0 = _ramp(s0, V, A, J)
        T1, d1 = _ramp(V, s1, A, J)
        if d0 + d1 <= 1.0:
            vp, Tc = V, (1.0 - d0 - d1) / V
            T = T0 + T1 + Tc
        else:
            if _ramp(s0, m, A, J)[1] + _ramp(m, s1, A, J)[1] > 1.0:
                continue  # cannot change rate within the path under these A, J
            vp, Tc = _length_peak(s0, s1, A, J, m, V), 0.0
            dd = _ramp(s0, vp, A, J)[1] + _ramp(vp, s1, A, J)[1]
            Tc = max(1.0 - dd, 0.0) / vp
            T = _duration(s0, vp, s1, A, J, Tc)
        if T < bt:
            bt = T
            best = (1.0, s0, vp, s1, A, J, Tc, GROWTH)
    return best


@_njit
def stretch(s0, vp, s1, A, J, Tc, T):
    """The same law with a lower peak rate lasting ``T >= its duration``: safeguarded Newton
    on the peak rate. Returns ``(ok, vp, Tc)``; ok = 0 when the path is too short to slow
    down that much."""
    if T <= _duration(s0, vp, s1, A, J, Tc) * (1 + 1e-13):
        return 1.0, vp, Tc
    lo, hi, top = 0.0, vp, vp
    tr0, d0 = _ramp(s0, hi, A, J)
    tr1, d1 = _ramp(hi, s1, A, J)
    # first guess: the ramps as they are, the cruise made longer
    x = min(hi, max((1.0 - d0 - d1) / max(T - tr0 - tr1, _TINY), 1e-3 * hi))
    for _ in range(100):
        ta, da, dta, dda = _ramp_d(s0, x, A, J)
        tb, db, dtb, ddb = _ramp_d(s1, x, A, J)  # a ramp x -> s1 is the ramp s1 -> x
        D = da + db
        if D > 1.0:  # cannot slow down to x within the path: the peak must be higher
            lo = x
            x = 0.5 * (lo + hi)
            continue
        F = ta + tb + (1.0 - D) / x - T
        if abs(F) <= 1e-13 * T:
            return 1.0, x, (1.0 - D) / x
        if F > 0:
            lo = x
        else:
            hi = x
        if hi - lo <= 1e-15 * top:
            break
        dF = dta + dtb - (dda + ddb) / x - (1.0 - D) / (x * x)
        xn = x - F / dF if dF < 0 else 0.5 * (lo + hi)
        x = xn if lo < xn < hi else 0.5 * (lo + hi)
    return 0.0, vp, Tc




# ----------------------------------------------------------------- refinement, sync, fallback
@_njit
def refined(out, kind, law, vm, am, jm):
    """A faster law for the same path than ``law`` (a :func:`best_law` tuple on the
    whole-path bounds): :data:`REFINE` rounds scale the bounds by the per-phase ratios
    (:func:`phase_ratios`, velocity, acceleration and jerk separately); a law is kept only
    when its per-phase ratios are all <= 1, so every kept law is within the limits."""
    c = coefficients(out, kind, vm, am, jm)
    s0, s1 = law[1], law[3]
    best, bt = law, _duration(law[1], law[2], law[3], law[4], law[5], law[6])
    fv = fa = fj = 1.0
    cand = law
    for it in range(REFINE + 1):
        rv, ra, rj = phase_ratios(out, kind, cand[1:7], vm, am, jm)
        if it > 0 and max(rv, ra, rj) <= 1.0:
            t = _duration(cand[1], cand[2], cand[3], cand[4], cand[5], cand[6])
            if t < bt:
                best, bt = cand, t
        if it == REFINE:
            break
        # Why 0.98 and the floor: aim just inside, and do not let an unused limit run away
        fv, fa, fj = fv * max(rv, 0.2) / 0.98, fa * max(ra, 0.2) / 0.98, fj * max(rj, 0.2) / 0.98
        cand = best_law(s0, s1, c[0] * fv, c[1] * fa, c[2] * fa, c[3] * fj, c[4] * fj, c[5] * fj)
        if cand[0] == 0.0:
            break
    return best


@_njit
def _synced(out, kind, law, T, vm, am, jm, check):
    """``law`` stretched to T (and, if ``check``, checked per phase): (ok, vp, Tc)."""
    ok, vp, tc = stretch(law[1], law[2], law[3], law[4], law[5], law[6], T)
    if ok == 0.0 or not check:
        return ok, vp, tc
    r = phase_ratios(out, kind, (law[1], vp, law[3], law[4], law[5], tc), vm, am, jm)
    return (1.0 if max(r[0], r[1], r[2]) <= 1.0 else 0.0), vp, tc


@_njit
def _dur(law):
    return _duration(law[1], law[2], law[3], law[4], law[5], law[6])


@_njit
def _replan_into(out, p0, v0, q0, w0, p1, v1, q1, w1, k_min, alpha, dec, jerk,
                 vm, am, jm, w_max, dw_max, ddw_max):
    """One complete replanning into ``out`` (length :data:`OUT`); returns 1.0 if planned.

    1. geometry, whole-path bounds, laws; fallback steps on k / alpha until both laws exist
       and the shorter can be stretched to the longer (all valid by the whole-path bounds);
    2. both laws refined (:func:`refined`), synchronized and checked per phase; the first of
       (refined, refined), (whole-path, refined), (refined, whole-path) that passes, else
       the laws of step 1.
    """
    kf, al0, al1, nk, na = k_min, alpha, alpha, 0, 0
    wm, dwm, ddwm = (w_max, w_max, w_max), (dw_max, dw_max, dw_max), (ddw_max, ddw_max, ddw_max)
    out[0] = 0.0
    while True:
        if nk > MAX_STEPS or na > MAX_STEPS:
            return 0.0
        s0, s1, r0, r1 = geometry(out, p0, v0, q0, w0, p1, v1, q1, w1, kf, al0, al1, dec, jerk)
        c = coefficients(out, 0, vm, am, jm)
        pos = best_law(s0, s1, c[0], c[1], c[2], c[3], c[4], c[5])
        if pos[0] == 0.0:
            nk, kf = nk + 1, out[1] * pos[7]
            continue
        c = coefficients(out, 1, wm, dwm, ddwm)
        ori = best_law(r0, r1, c[0], c[1], c[2], c[3], c[4], c[5])
        if ori[0] == 0.0:
            # Why only the end of the larger rate: with very different |w| at the ends the
            # handles differ a lot, and raising both keeps their ratio (and the bound)
            na += 1
            if r0 >= r1:
                al0 *= ori[7]
            else:
                al1 *= ori[7]
            continue
        T = max(_dur(pos), _dur(ori))
        if stretch(pos[1], pos[2], pos[3], pos[4], pos[5], pos[6], T)[0] == 0.0:
            nk, kf = nk + 1, out[1] * GROWTH  # too short a path to slow down: longer k
            continue
        if stretch(ori[1], ori[2], ori[3], ori[4], ori[5], ori[6], T)[0] == 0.0:
            na, al0, al1 = na + 1, al0 * GROWTH, al1 * GROWTH
            continue
        break
    # Why only the longer law first: the shorter one is stretched to the longer anyway
    posr, orir, rp, ro = pos, ori, False, False
    if _dur(pos) >= _dur(ori):
        posr, rp = refined(out, 0, pos, vm, am, jm), True
        if _dur(posr) < _dur(ori):
            orir, ro = refined(out, 1, ori, wm, dwm, ddwm), True
    else:
        orir, ro = refined(out, 1, ori, wm, dwm, ddwm), True
        if _dur(orir) < _dur(pos):
            posr, rp = refined(out, 0, pos, vm, am, jm), True
    for trial in range(4):
        pl = posr if trial == 0 or trial == 2 else pos
        ol = orir if trial < 2 else ori
        T = max(_dur(pl), _dur(ol))
        okp, vp, tc = _synced(out, 0, pl, T, vm, am, jm, rp and (trial == 0 or trial == 2))
        oko, vo, to = _synced(out, 1, ol, T, wm, dwm, ddwm, ro and trial < 2)
        if okp == 1.0 and oko == 1.0:
            break
    out[30], out[31], out[32], out[33], out[34], out[35] = s0, vp, s1, pl[4], pl[5], tc
    out[36], out[37], out[38], out[39], out[40], out[41] = r0, vo, r1, ol[4], ol[5], to
    out[0], out[42], out[43], out[44] = 1.0, T, nk, na
    return 1.0


@_njit
def _replan_rows(out, P0, V0, Q0, W0, P1, V1, Q1, W1, k_min, alpha, dec, jerk,
                 vm, am, jm, w_max, dw_max, ddw_max):
    for n in range(out.shape[0]):
        _replan_into(out[n], P0[n], V0[n], Q0[n], W0[n], P1[n], V1[n], Q1[n], W1[n], k_min,
                     alpha, dec, jerk, vm, am, jm, w_max, dw_max, ddw_max)


def _vec3(x) -> tuple[float, float, float]:
    if np.ndim(x) == 0:
        return (float(x),) * 3
    return tuple(float(v) for v in x)


def _tup(x) -> tuple[float, ...]:
    return tuple(float(v) for v in x)


def replan_jerk_into(out, p0, v0, q0, w0, p1, v1, q1, w1, k_min=0.35, alpha=5.0, dec=2.0,
                     jerk=10.0, vmax=(1.0, 1.0, 1.0), amax=(2.0, 2.0, 2.0),
                     jmax=(10.0, 10.0, 10.0), w_max=1.0, dw_max=2.0, ddw_max=10.0) -> float:
    """Complete replanning for one target into a preallocated ``out`` (float array, length
    :data:`OUT`; :func:`unpack` reads it), as Ruckig's ``calculate(input, trajectory)``.

    States are float tuples (p, v, w: 3; q: 4, [w, x, y, z]); ``vmax, amax, jmax`` per
    Cartesian axis (3-tuples of floats); ``w_max, dw_max, ddw_max`` bound the angular speed,
    acceleration and jerk (norms); ``dec, jerk`` are for the deceleration angles (eq. 8).
    Returns 1.0 when planned, 0.0 when no law was found within the fallback steps (e.g. a
    boundary velocity exactly on a limit).
    """
    return _replan_into(out, p0, v0, q0, w0, p1, v1, q1, w1, k_min, alpha, dec, jerk,
                        vmax, amax, jmax, w_max, dw_max, ddw_max)


def replan_jerk(p0, v0, q0, w0, p1, v1, q1, w1, k_min=0.35, alpha=5.0, dec=2.0, jerk=10.0,
                vmax=1.0, amax=2.0, jmax=10.0, w_max=1.0, dw_max=2.0, ddw_max=10.0
                ) -> JerkReplan | None:
    """:func:`replan_jerk_into` for any sequences, unpacked (None: not planned)."""
    out = np.zeros(OUT)
    _replan_into(out, _tup(p0), _tup(v0), _tup(q0), _tup(w0), _tup(p1), _tup(v1), _tup(q1),
                 _tup(w1), float(k_min), float(alpha), float(dec), float(jerk), _vec3(vmax),
                 _vec3(amax), _vec3(jmax), float(w_max), float(dw_max), float(ddw_max))
    return unpack(out)


def replan_jerk_batch(p0, v0, q0, w0, p1, v1, q1, w1, k_min=0.35, alpha=5.0, dec=2.0,
                      jerk=10.0, vmax=1.0, amax=2.0, jmax=10.0, w_max=1.0, dw_max=2.0,
                      ddw_max=10.0, out=None) -> np.ndarray:
    """:func:`replan_jerk_into` for N targets (arrays (N, 3) / (N, 4)) -> rows (N, :data:`OUT`).

    Why a compiled loop over the scalar kernel and not numpy vectorization: the laws come from
    short per-target iterations (root solves, fallback steps) whose count varies; the loop runs
    the scalar arithmetic, so scalar and batched agree to the last bit. Without numba it is a
    plain Python loop (same results, slower).
    """
    arrs = [np.ascontiguousarray(x, dtype=float) for x in (p0, v0, q0, w0, p1, v1, q1, w1)]
    out = np.zeros((arrs[0].shape[0], OUT)) if out is None else out
    _replan_rows(out, *arrs, float(k_min), float(alpha), float(dec), float(jerk),
                 _vec3(vmax), _vec3(amax), _vec3(jmax), float(w_max), float(dw_max),
                 float(ddw_max))
    return out


def unpack(row) -> JerkReplan | None:
    """A result row (:func:`replan_jerk_into`) as a :class:`JerkReplan` (None: not planned)."""
    r = np.asarray(row, float)
    if r[0] != 1.0:
        return None
    return JerkReplan(float(r[1]), r[2:14].reshape(4, 3).copy(), r[14:30].reshape(4, 4).copy(),
                      Law(*map(float, r[30:36])), Law(*map(float, r[36:42])), float(r[42]),
                      (int(r[43]), int(r[44])), (float(r[45]), float(r[46])))
