"""Compiled exact margin specialized to the quintic (numba), used by :mod:`.jit`.

The same mathematics as :func:`.jit_margin._margin` for degree 5, with the same floating-point
operations in the same order, but every polynomial held in scalar locals instead of a
workspace array: coefficients ``c_i(T) = Y[i, 0] + Y[i, 1] T + Y[i, 2] T^2``; velocity extrema
from the closed-form cubic roots of ``y''``, acceleration from the quadratic roots of ``y'''``,
jerk from the linear root of ``y''''`` (each root Newton-polished once, as there). Position
limits: where no overshoot is required and ``s y' >= 0`` holds on [0, 1] (the velocity extrema
show it exactly), the joint is monotone and its extremes are its end values; otherwise the
quintic's extrema come from the general kernel (quartic roots).

Why: one evaluation costs ~5x less than the general kernel's (measured in
``benchmarks/bench_min_time.py``), and the search makes ~16 of them per problem.
``tests/test_fastpath_jit.py`` checks that both kernels return the same margins.
"""

from __future__ import annotations

import math

import numpy as np

from .jit_margin import _cubic_s, _extrema, _njit, _pmin, _quad_s, _upd
from .margins import OVERSHOOT_TOL

_NO_INFO = (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # no slope information (position, overshoot)


@_njit(error_model="numpy", inline="always")
def _inr(x):
    return -1e-9 <= x <= 1 + 1e-9  # (False for NaN)


# ----------------------------------------------------------------------- extrema on [0, 1]
# Each: (min, u_min, max, u_max) of q0 + q1 u + ... on [0, 1], candidates in the order of
# ``jit_margin._extrema`` (u = 0, u = 1, then the roots of q' in [0, 1], polished once).
@_njit(error_model="numpy")
def _ext2(q0, q1, q2):
    mn, un, mx, ux = _upd(q0 + q1 + q2, 1.0, q0, 0.0, q0, 0.0)
    d0, d1 = q1, 2 * q2
    scale = max(max(1e-300, abs(d0)), abs(d1))
    lead = d1 if abs(d1) >= 1e-14 * scale else 1e-14 * scale
    x = -d0 / lead
    if _inr(x):
        if abs(d1) > 1e-300:
            x = x - (d1 * x + d0) / d1
        x = min(max(x, 0.0), 1.0)
        mn, un, mx, ux = _upd((q2 * x + q1) * x + q0, x, mn, un, mx, ux)
    return mn, un, mx, ux


@_njit(error_model="numpy")
def _ext3(q0, q1, q2, q3):
    mn, un, mx, ux = _upd(q0 + q1 + q2 + q3, 1.0, q0, 0.0, q0, 0.0)
    d0, d1, d2 = q1, 2 * q2, 3 * q3
    scale = max(max(max(1e-300, abs(d0)), abs(d1)), abs(d2))
    lead = d2 if abs(d2) >= 1e-14 * scale else 1e-14 * scale
    n, r0, r1 = _quad_s(lead, d1, d0)
    for k in range(n):
        x = r0 if k == 0 else r1
        if not _inr(x):
            continue
        g = 2 * d2 * x + d1
        if abs(g) > 1e-300:
            x = x - ((d2 * x + d1) * x + d0) / g
        x = min(max(x, 0.0), 1.0)
        mn, un, mx, ux = _upd(((q3 * x + q2) * x + q1) * x + q0, x, mn, un, mx, ux)
    return mn, un, mx, ux


@_njit(error_model="numpy")
def _ext4(q0, q1, q2, q3, q4):
    mn, un, mx, ux = _upd(q0 + q1 + q2 + q3 + q4, 1.0, q0, 0.0, q0, 0.0)
    d0, d1, d2, d3 = q1, 2 * q2, 3 * q3, 4 * q4
    scale = max(max(max(max(1e-300, abs(d0)), abs(d1)), abs(d2)), abs(d3))
    lead = d3 if abs(d3) >= 1e-14 * scale else 1e-14 * scale
    n, r0, r1, r2 = _cubic_s(lead, d2, d1, d0)
    nq, r3, r4 = 0, 0.0, 0.0
    if abs(d3) < 1e-6 * scale and d2 != 0:  # near-quadratic: its roots as well
        nq, r3, r4 = _quad_s(d2, d1, d0)
    for k in range(5):
        if k < 3:
            if k >= n:
                continue
            x = r0 if k == 0 else (r1 if k == 1 else r2)
        else:
            if k - 3 >= nq:
                continue
            x = r3 if k == 3 else r4
        if not _inr(x):
            continue
        g = (3 * d3 * x + 2 * d2) * x + d1
        if abs(g) > 1e-300:
            x = x - (((d3 * x + d2) * x + d1) * x + d0) / g
        x = min(max(x, 0.0), 1.0)
        mn, un, mx, ux = _upd((((q4 * x + q3) * x + q2) * x + q1) * x + q0, x, mn, un, mx, ux)
    return mn, un, mx, ux


@_njit(error_model="numpy", inline="always")
def _ext_n(n, q0, q1, q2, q3, q4):
    """Extrema of the first n (1..5) of q0..q4."""
    if n >= 5:
        return _ext4(q0, q1, q2, q3, q4)
    if n == 4:
        return _ext3(q0, q1, q2, q3)
    if n == 3:
        return _ext2(q0, q1, q2)
    return q0, 0.0, q0, 0.0


@_njit(error_model="numpy", inline="always")
def _drop_half(a, q0, q1, q2, q3, q4):
    """q / u^a (the first a coefficients dropped), then u -> u / 2 (exact powers of 2), zero-padded."""
    if a == 0:
        return q0, q1 * 0.5, q2 * 0.25, q3 * 0.125, q4 * 0.0625
    if a == 1:
        return q1, q2 * 0.5, q3 * 0.25, q4 * 0.125, 0.0
    return q2, q3 * 0.5, q4 * 0.25, 0.0, 0.0


@_njit(error_model="numpy", inline="always")
def _row(Y, j, i, T, T2):
    return 0.0 + Y[j, i, 0] + Y[j, i, 1] * T + Y[j, i, 2] * T2


# ----------------------------------------------------------------------- one group
@_njit(error_model="numpy")
def _margin5(Y, Yr, PK, S, T, stop):
    """As :func:`.jit_margin._margin` for degree 5 (``Y, Yr`` of shape (n, 6, 3); ``PK`` (n, 8)
    the packed joint data of :func:`.jit_margin._prep_into`): (margin, worst, joint, info).

    ``stop``: as soon as one constraint's margin is below it, that margin is returned (an
    upper bound of the true margin, itself < ``stop``; info is then empty). Why: the scan only
    needs the exact value of margins above -0.25 (narrow-window test), and far below the
    minimum time one cheap constraint usually decides. ``S`` is the general kernel's
    workspace, used only for the position extrema of a non-monotone joint.
    """
    n = Y.shape[0]
    T2 = 1.0 * T * T
    best_m, best_w, best_j = np.inf, 0, 0
    best_i = _NO_INFO
    for j in range(n):
        c0, c1, c2 = _row(Y, j, 0, T, T2), _row(Y, j, 1, T, T2), _row(Y, j, 2, T, T2)
        c3, c4, c5 = _row(Y, j, 3, T, T2), _row(Y, j, 4, T, T2), _row(Y, j, 5, T, T2)
        q0, q1, q2, q3, q4 = c1, 2 * c2, 3 * c3, 4 * c4, 5 * c5  # y'
        a0, a1, a2, a3 = q1, 2 * q2, 3 * q3, 4 * q4  # y''
        k0, k1, lo, hi, vm, am, jm, s = PK[j, 0], PK[j, 1], PK[j, 2], PK[j, 3], PK[j, 4], PK[j, 5], PK[j, 6], PK[j, 7]
        fj = float(j)
        c_pos, c_v, c_a, c_j, c_o = np.inf, np.inf, np.inf, np.inf, np.inf
        i_v = i_a = i_j = i_o = i_p = _NO_INFO
        if np.isfinite(am):  # first: the cheapest rate constraint (early exit)
            mn, un, mx, ux = _ext3(a0, a1, a2, a3)
            peak = abs(mx) if abs(mx) > abs(mn) else abs(mn)
            c_a = 1.0 - peak / (am * T2)
            if c_a < stop:
                return c_a, 2, j, _NO_INFO
            i_a = (fj, 2.0, un, -1.0, peak, am) if abs(mn) > abs(mx) else (fj, 2.0, ux, 1.0, peak, am)
        # velocity (always: its extrema feed the overshoot margin)
        mn, un, mx, ux = _ext4(q0, q1, q2, q3, q4)
        peak = abs(mx) if abs(mx) > abs(mn) else abs(mn)
        peak_v, low_v = peak, (mn if s > 0 else -mx)
        u_low = un if s > 0 else ux  # where s y' is lowest
        if np.isfinite(vm):
            c_v = 1.0 - peak / (vm * T)
            if c_v < stop:
                return c_v, 1, j, _NO_INFO
            i_v = (fj, 1.0, un, -1.0, peak, vm) if abs(mn) > abs(mx) else (fj, 1.0, ux, 1.0, peak, vm)
        if np.isfinite(jm):
            mn, un, mx, ux = _ext2(a1, 2 * a2, 3 * a3)
            peak = abs(mx) if abs(mx) > abs(mn) else abs(mn)
            c_j = 1.0 - peak / (jm * T ** 3)
            if c_j < stop:
                return c_j, 3, j, _NO_INFO
            i_j = (fj, 3.0, un, -1.0, peak, jm) if abs(mn) > abs(mx) else (fj, 3.0, ux, 1.0, peak, jm)
        if s != 0:
            a, b = int(k0), int(k1)
            # Why also a clearly NEGATIVE low_v (the general kernel: only a positive one): with
            # no end root divided out, the two halves' minimum IS min s y' = low_v; the halves
            # only add accuracy where low_v is within round-off of zero
            if a == 0 and b == 0 and abs(low_v) > 1e-6 * peak_v:
                c_o = low_v / max(peak_v, 1e-300) + OVERSHOOT_TOL
                i_o = (fj, 4.0, u_low, s, peak_v, vm)
            else:
                e0, e1, e2 = _row(Yr, j, 1, T, T2), 2 * _row(Yr, j, 2, T, T2), 3 * _row(Yr, j, 3, T, T2)
                e3, e4 = 4 * _row(Yr, j, 4, T, T2), 5 * _row(Yr, j, 5, T, T2)
                f0, f1, f2, f3, f4 = _drop_half(a, q0, q1, q2, q3, q4)
                g0, g1, g2, g3, g4 = _drop_half(b, e0, e1, e2, e3, e4)
                mn0, un0, mx0, ux0 = _ext_n(5 - a, f0, f1, f2, f3, f4)
                mn1, un1, mx1, ux1 = _ext_n(5 - b, g0, g1, g2, g3, g4)
                if s > 0:
                    low, uw = (mn0, 0.5 * un0) if not -mx1 < mn0 else (-mx1, 1 - 0.5 * ux1)
                else:
                    low, uw = (-mx0, 0.5 * ux0) if not mn1 < -mx0 else (mn1, 1 - 0.5 * un1)
                c_o = low / max(peak_v, 1e-300) + OVERSHOOT_TOL
                i_o = (fj, 4.0, uw, s, peak_v, vm)
            if c_o < stop:
                return c_o, 4, j, _NO_INFO
        if np.isfinite(lo) or np.isfinite(hi):
            if s != 0 and low_v >= 0:  # monotone: the extremes are the end values
                e = c0 + c1 + c2 + c3 + c4 + c5
                pmn, pmx = _pmin(c0, e), (e if e > c0 else c0)
                upn, upx = (1.0 if e < c0 else 0.0), (1.0 if e > c0 else 0.0)
            else:
                S[3], S[4], S[5], S[6], S[7], S[8] = c0, c1, c2, c3, c4, c5
                pmn, upn, pmx, upx = _extrema(S, 3, 6, 9)
            span = hi - lo if np.isfinite(hi - lo) else 1.0
            pos = _pmin((pmn - lo) / span, (hi - pmx) / span)
            c_pos = np.inf if pos != pos else pos
            i_p = (fj, 0.0, upx if (hi - pmx) / span < (pmn - lo) / span else upn, 0.0, 0.0, 0.0)
        w, cw, iw = 0, c_pos, i_p
        if c_v < cw:
            w, cw, iw = 1, c_v, i_v
        if c_a < cw:
            w, cw, iw = 2, c_a, i_a
        if c_j < cw:
            w, cw, iw = 3, c_j, i_j
        if c_o < cw:
            w, cw, iw = 4, c_o, i_o
        if cw < best_m:
            best_m, best_w, best_j, best_i = cw, w, j, iw
    return best_m, best_w, best_j, best_i


@_njit(error_model="numpy")
def _slope5(Y, T, info):
    """As :func:`.jit_margin._slope` for degree 5: dm/dT of the binding rate constraint
    (NaN for position and overshoot, whose info only carries the worst instant)."""
    if info[0] < 0 or info[1] < 0.5 or info[1] > 3.5:
        return np.nan
    j, r, u, sig, P, L = int(info[0]), int(info[1]), info[2], info[3], info[4], info[5]
    dP = 0.0
    for i in range(5 - r, -1, -1):  # Horner over u of d/dT of the r-th u-derivative's rows
        k = i + r
        f = 1.0
        for q in range(r):
            f *= k - q
        dP = dP * u + f * (Y[j, k, 1] + 2.0 * Y[j, k, 2] * T)
    Tr = T if r == 1 else (T * T if r == 2 else T * T * T)
    return -sig * dP / (L * Tr) + r * P / (L * Tr * T)


# ----------------------------------------------------------------------- sampled lower bound
# Why: the scan of the search starts at the mean-value bound L, typically half the minimum
# time, and spends most of its exact evaluations proving what a handful of samples proves.
N_FIXED = 5  # fixed sample instants per joint (normalized time, ends included)
N_EXTRA = 24  # room for the exchange method's added instants (see jit._exchange)
N_CON = 9  # sampled constraints per instant (see _constraint)
_ORDER = (1, 1, 2, 2, 1, 0, 0, 3, 3)  # the u-derivative each constraint z bounds
_FALL = np.array([[float(math.perm(i, r)) for i in range(6)] for r in range(4)])  # i!/(i-r)!
_US = np.linspace(0.0, 1.0, N_FIXED)
_TOL = 1e-14  # relative: a sampled constraint counts as violated only beyond round-off
SAFE = 1e-13  # as .jit.SAFE (the exact check's acceptance threshold)


@_njit(error_model="numpy", inline="always")
def _coeffs_at(Y, j, u, r):
    """(A, B, C): the r-th u-derivative of joint j's polynomial at u is A + B T + C T^2."""
    A = B = C = 0.0
    for i in range(5, r - 1, -1):  # Horner in u of sum_i i!/(i-r)! Y[i, k] u^(i-r)
        f = _FALL[r, i]
        A = A * u + f * Y[j, i, 0]
        B = B * u + f * Y[j, i, 1]
        C = C * u + f * Y[j, i, 2]
    return A, B, C


@_njit(error_model="numpy", inline="always")
def _constraint(PK, j, z, P, V, Ac, Jk):
    """Sampled constraint z of joint j at one instant as h(T) = d T^3 + a T^2 + b T + c >= 0:
    (active, d, a, b, c). ``P, V, Ac, Jk``: the (A, B, C) of y, y', y'', y''' there.

    z = 0, 1: ``vm' T -+ y' >= 0``; z = 2, 3: ``am' T^2 -+ y'' >= 0``; z = 4:
    ``s y' + 1e-9 vm T >= 0`` where no overshoot is required (the check allows
    ``s y' >= -1e-12 max|y'|``); z = 5, 6: ``hi' - y >= 0``, ``y - lo' >= 0``; z = 7, 8:
    ``jm' T^3 -+ y''' >= 0``. Primes: the limits moved inward by the exact check's acceptance
    threshold (``L (1 - SAFE)``, ``hi - SAFE span``), so the bound converges onto that
    threshold. Each is NECESSARY for the exact check; absent limits are inactive.
    """
    vm, am, jm, s, lo, hi = PK[j, 4], PK[j, 5], PK[j, 6], PK[j, 7], PK[j, 2], PK[j, 3]
    if z <= 1:
        if not np.isfinite(vm):
            return False, 0.0, 0.0, 0.0, 0.0
        g = 1.0 if z == 0 else -1.0
        return True, 0.0, -g * V[2], vm * (1 - SAFE) - g * V[1], -g * V[0]
    if z <= 3:
        if not np.isfinite(am):
            return False, 0.0, 0.0, 0.0, 0.0
        g = 1.0 if z == 2 else -1.0
        return True, 0.0, am * (1 - SAFE) - g * Ac[2], -g * Ac[1], -g * Ac[0]
    if z == 4:
        if s == 0 or not np.isfinite(vm):
            return False, 0.0, 0.0, 0.0, 0.0
        return True, 0.0, s * V[2], s * V[1] + 1e-9 * vm, s * V[0]
    if z <= 6:
        span = hi - lo if np.isfinite(hi - lo) else 1.0
        if z == 5:
            if not np.isfinite(hi):
                return False, 0.0, 0.0, 0.0, 0.0
            return True, 0.0, -P[2], -P[1], hi - SAFE * span - P[0]
        if not np.isfinite(lo):
            return False, 0.0, 0.0, 0.0, 0.0
        return True, 0.0, P[2], P[1], P[0] - (lo + SAFE * span)
    if not np.isfinite(jm):
        return False, 0.0, 0.0, 0.0, 0.0
    g = 1.0 if z == 7 else -1.0
    return True, jm * (1 - SAFE), -g * Jk[2], -g * Jk[1], -g * Jk[0]


@_njit(error_model="numpy")
def _add_row(Y, PK, SB, Q, row, nq, j, u):
    """Sample ``row``: joint j at instant u. SB[row] := (j, u); its active constraints are
    appended to Q as (d, a, b, c, |d|, |a|, |b|, |c|, row, z) (:func:`_constraint`).
    Returns (row + 1, nq)."""
    SB[row, 0], SB[row, 1] = j, u
    V, Ac = _coeffs_at(Y, j, u, 1), _coeffs_at(Y, j, u, 2)
    # (position and jerk coefficients only where those limits exist)
    P = _coeffs_at(Y, j, u, 0) if np.isfinite(PK[j, 2]) or np.isfinite(PK[j, 3]) else V
    Jk = _coeffs_at(Y, j, u, 3) if np.isfinite(PK[j, 6]) else V
    for z in range(N_CON):
        on, d, a, b, c = _constraint(PK, j, z, P, V, Ac, Jk)
        if on:
            Q[nq, 0], Q[nq, 1], Q[nq, 2], Q[nq, 3] = d, a, b, c
            Q[nq, 4], Q[nq, 5], Q[nq, 6], Q[nq, 7] = abs(d), abs(a), abs(b), abs(c)
            Q[nq, 8], Q[nq, 9] = row, z
            nq += 1
    return row + 1, nq


@_njit(error_model="numpy")
def _fixed_rows(Y, PK, SB, Q):
    """The fixed sample rows of every joint: (rows, constraints)."""
    row = nq = 0
    for j in range(Y.shape[0]):
        for q in range(N_FIXED):
            row, nq = _add_row(Y, PK, SB, Q, row, nq, j, _US[q])
    return row, nq


@_njit(error_model="numpy", inline="always")
def _next_ok(d, a, b, c, T):
    """For h(t) = d t^3 + a t^2 + b t + c with h(T) < 0: the smallest root of h above T
    (h < 0 on [T, root)), or inf when h stays negative for all t > T. Cubic roots (d > 0,
    jerk) are Newton-polished and taken slightly low."""
    if d != 0.0:
        n, r0, r1, r2 = _cubic_s(d, a, b, c)
        best = np.inf
        for k in range(3):
            if k >= n:
                break
            x = r0 if k == 0 else (r1 if k == 1 else r2)
            for _ in range(3):
                g = (3 * d * x + 2 * a) * x + b
                if g == 0:
                    break
                x = x - (((d * x + a) * x + b) * x + c) / g
            if x > T and x < best:
                best = x
        # Why T (no move, no claim) when none is found: h -> +inf (d = jerk limit > 0), so a
        # root above T exists; missing it to round-off must not read as "never feasible"
        return best * (1 - 1e-13) if best < np.inf else T
    if a == 0.0:
        if b > 0.0:
            return -c / b
        return np.inf
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return np.inf  # (h < 0 everywhere: a < 0)
    sq = math.sqrt(disc)
    q = -0.5 * (b + (sq if b >= 0 else -sq))
    r1, r2 = q / a, (c / q if q != 0.0 else q / a)
    lo_r, hi_r = min(r1, r2), max(r1, r2)
    if lo_r > T:
        return lo_r
    if hi_r > T:
        return hi_r
    return np.inf


@_njit(error_model="numpy")
def _refine(Y, j, u, z, T):
    """The instant near u where constraint ``z`` of joint j peaks at T: Newton on the
    u-derivative of the constrained quantity (y for z = 5, 6; y' for 0, 1, 4; y'' for 2, 3;
    y''' for 7, 8), kept in [0, 1]. Any instant gives a valid constraint; a good one makes
    the bound converge fast."""
    T2 = T * T
    c1 = Y[j, 1, 0] + Y[j, 1, 1] * T + Y[j, 1, 2] * T2
    c2 = Y[j, 2, 0] + Y[j, 2, 1] * T + Y[j, 2, 2] * T2
    c3 = Y[j, 3, 0] + Y[j, 3, 1] * T + Y[j, 3, 2] * T2
    c4 = Y[j, 4, 0] + Y[j, 4, 1] * T + Y[j, 4, 2] * T2
    c5 = Y[j, 5, 0] + Y[j, 5, 1] * T + Y[j, 5, 2] * T2
    for _ in range(6):
        if z <= 1 or z == 4:  # second and third u-derivatives of y
            d1 = ((20 * c5 * u + 12 * c4) * u + 6 * c3) * u + 2 * c2
            d2 = (60 * c5 * u + 24 * c4) * u + 6 * c3
        elif z <= 3:  # third and fourth
            d1 = (60 * c5 * u + 24 * c4) * u + 6 * c3
            d2 = 120 * c5 * u + 24 * c4
        elif z <= 6:  # first and second
            d1 = (((5 * c5 * u + 4 * c4) * u + 3 * c3) * u + 2 * c2) * u + c1
            d2 = ((20 * c5 * u + 12 * c4) * u + 6 * c3) * u + 2 * c2
        else:  # fourth and fifth
            d1 = 120 * c5 * u + 24 * c4
            d2 = 120 * c5
        if d2 == 0:
            break
        un = min(max(u - d1 / d2, 0.0), 1.0)
        if abs(un - u) <= 1e-10:  # (the constraint is stationary there: error ~ du^2)
            u = un
            break
        u = un
    return u


@_njit(error_model="numpy")
def _peak_bound(Y, PK, j, u, z, T, tol):
    """Newton on one sampled constraint: alternately its peak instant at T (:func:`_refine`)
    and the next root above T of the constraint at that instant. Every root is a proven bound
    (the constraint, necessary, is violated on [T, root)); stops after a step below ``tol``
    (relative). Returns (T, u, never)."""
    for _ in range(8):
        u = _refine(Y, j, u, z, T)
        X = _coeffs_at(Y, j, u, _ORDER[z])  # (only the quantity z constrains is needed)
        on, d, a, b, c = _constraint(PK, j, z, X, X, X, X)
        h = ((d * T + a) * T + b) * T + c
        if not on or not h < -_TOL * (((abs(d) * T + abs(a)) * T + abs(b)) * T + abs(c)):
            break
        r = _next_ok(d, a, b, c, T)
        if not r < np.inf:
            return T, u, True
        r = r * (1 - 4e-16)
        if not r > T:
            break
        step, T = r - T, r
        if step <= tol * T:
            break
    return T, u, False


@_njit(error_model="numpy")
def _jump(Q, nq, T0, br, bz):
    """A lower bound of the minimum feasible time of one quintic group, from T0 upwards.

    Every sampled constraint of Q (the first nq, see :func:`_add_row`) is necessary for the
    exact check, so every T at which one is violated is infeasible. From T0, T jumps to the
    next root of each violated one, cyclically from the newest (the others hold at T0 when
    T0 is a previous bound), until a full cycle moves nothing: then nothing in [T0, T_s) is
    feasible (a jump never passes the least T >= T0 where all hold, whatever the order).
    Returns (T_s, never, row, z): ``never`` when some constraint fails for every T >= T_s
    (no feasible time above T0); (row, z) the sampled constraint that moved T last (``br,
    bz`` when nothing moved), i.e. the binding one.
    """
    T = T0
    k = nq - 1
    since = 0
    for _ in range(100 * nq):
        if since >= nq:
            break
        d, a, b, c = Q[k, 0], Q[k, 1], Q[k, 2], Q[k, 3]
        h = ((d * T + a) * T + b) * T + c
        since += 1
        if h < -_TOL * (((Q[k, 4] * T + Q[k, 5]) * T + Q[k, 6]) * T + Q[k, 7]):
            r = _next_ok(d, a, b, c, T)
            if not r < np.inf:
                return T, True, int(Q[k, 8]), int(Q[k, 9])
            r = r * (1 - 4e-16)  # Why below the root: its round-off must not skip a window
            if r > T:
                T, br, bz, since = r, int(Q[k, 8]), int(Q[k, 9]), 1
        k = k + 1 if k + 1 < nq else 0
    return T, False, br, bz
