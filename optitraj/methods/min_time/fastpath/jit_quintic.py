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

import numpy as np

from .jit_margin import _cubic_s, _extrema, _margin, _njit, _pmin, _quad_s, _slope, _upd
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


# ----------------------------------------------------------------------- dispatch
# Why the group's arrays (Y, Yr, PK, S) are passed one by one and not as a tuple: a tuple of
# arrays cost ~45 ns per margin evaluation in reference counting (measured), a third of one.
@_njit(error_model="numpy", inline="always")
def _mg(Y, Yr, PK, S, T, stop=-np.inf):
    """Exact margin at T of one group: the quintic kernel for degree 5, else the general one."""
    if Y.shape[1] == 6 and Y.shape[2] == 3:
        return _margin5(Y, Yr, PK, S, T, stop)
    return _margin(Y, Yr, PK, S, T)


@_njit(error_model="numpy", inline="always")
def _sl(Y, T, info):
    if Y.shape[1] == 6 and Y.shape[2] == 3:
        return _slope5(Y, T, info)
    return _slope(Y, T, info)
