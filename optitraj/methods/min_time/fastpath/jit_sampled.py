"""Sampled constraints of a quintic group: the proven lower bound of the exchange method.

Used by :func:`.jit._exchange`. At a fixed normalized instant u, every u-derivative of the
boundary quintic is quadratic in the motion time T (its coefficients are), so each limit at u
is a polynomial inequality in T (quadratic; jerk: cubic) that is NECESSARY for the exact
check of :func:`.jit_quintic._margin5`. Jumping T to the next root of a violated one can
therefore never pass a feasible time: :func:`_jump` returns a proven lower bound, and
:func:`_peak_bound` (Newton on the peak instant, then the root) raises it about
quadratically. Without numba the decorator is the identity (plain Python, slow but correct).
"""

from __future__ import annotations

import math

import numpy as np

from .jit_margin import _cubic_s, _njit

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
    return _add_row_from(Y, PK, SB, Q, row, nq, j, u, 0)


@_njit(error_model="numpy", inline="always")
def _add_row_from(Y, PK, SB, Q, row, nq, j, u, z0):
    """:func:`_add_row` with the constraints z >= z0 only."""
    SB[row, 0], SB[row, 1] = j, u
    V, Ac = _coeffs_at(Y, j, u, 1), _coeffs_at(Y, j, u, 2)
    # (position and jerk coefficients only where those limits exist)
    P = _coeffs_at(Y, j, u, 0) if np.isfinite(PK[j, 2]) or np.isfinite(PK[j, 3]) else V
    Jk = _coeffs_at(Y, j, u, 3) if np.isfinite(PK[j, 6]) else V
    for z in range(z0, N_CON):
        on, d, a, b, c = _constraint(PK, j, z, P, V, Ac, Jk)
        if on:
            Q[nq, 0], Q[nq, 1], Q[nq, 2], Q[nq, 3] = d, a, b, c
            Q[nq, 4], Q[nq, 5], Q[nq, 6], Q[nq, 7] = abs(d), abs(a), abs(b), abs(c)
            Q[nq, 8], Q[nq, 9] = row, z
            nq += 1
    return row + 1, nq


@_njit(error_model="numpy")
def _fixed_rows(Y, PK, SB, Q):
    """The fixed sample rows of every joint: (rows, constraints).

    Why the ends (u = 0, 1) of a joint that may overshoot carry only the jerk constraints:
    there y, y' and y'' are the boundary states (x, v T, a T^2), so the position, velocity and
    acceleration constraints at the ends do not depend on T (up to round-off, which the
    violation test ignores): they can never move the bound. Where a boundary state itself
    breaks a limit, the exact check binds at that end and its instant is added then
    (:func:`.jit._exchange`). Dropping them was ~a third of the rows and of the jumps' work.
    Where no overshoot is required the ends keep every constraint: their overshoot
    constraint proves a wrong-way start infeasible for every T at once."""
    row = nq = 0
    for j in range(Y.shape[0]):
        full = PK[j, 7] != 0
        jerk = np.isfinite(PK[j, 6])
        for q in range(N_FIXED):
            end = q == 0 or q == N_FIXED - 1
            if end and not (full or jerk):
                continue
            row, nq = _add_row_from(Y, PK, SB, Q, row, nq, j, _US[q], 7 if end and not full else 0)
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
