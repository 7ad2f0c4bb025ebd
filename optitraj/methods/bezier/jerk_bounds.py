"""Geometry and derivative bounds for the jerk-limited Bezier time law (paper 004 §3).

Everything here is scalar float code compiled by numba when it is installed (the ``fast`` /
``test`` extras), else run as plain Python (same source, same results up to rounding).
numba's on-disk cache (``cache=True``) keys a function on its own file only: after editing this
module, delete ``__pycache__/jerk*.nb*`` so the callers in
:mod:`.jerk` are recompiled.

Result row ``out`` (length :data:`OUT`): ``[0]`` status, ``[1]`` k, ``[2:14]`` control
points ``P_i, A, B, P_{i+1}``, ``[14:30]`` control quaternions ``o_i, o_A, o_B, o_{i+1}``,
``[30:36]`` position law, ``[36:42]`` orientation law (each ``s0, vp, s1, A, J, Tc``),
``[42]`` duration, ``[43:45]`` fallback steps (k, alpha), ``[45:47]`` inner angles phi,
``[47:56]`` chart points ``r_A, r_B, r_{i+1}`` (rotation vectors relative to ``o_i``).

Bounds. Position, per axis: EXACT maxima of ``|C'_i|`` (quadratic: ends and vertex),
``|C''_i|`` (linear: ends), ``|C'''_i|`` on the whole path (:func:`position_coefficients`,
used to choose the law) or on the path interval a phase of the law covers (:func:`phase_ratios`,
used to refine it). Orientation: the same for the cubic Bezier of the chart points (first
order: ``r_A = phi_0 z_0``, ``r_B = r_{i+1} - phi_1 z_1``), axes combined by root-sum-square
(a bound of the norm), 2nd and 3rd derivatives inflated by :data:`ORI_SAFETY`; the spherical
Bezier is not that curve, so the orientation is checked on samples, not certified.
"""

from __future__ import annotations

import math
import os

try:  # optional compiled path
    import numba as _nb
except ImportError:  # pragma: no cover - exercised where numba is absent
    _nb = None

COMPILED = _nb is not None and os.environ.get("OPTITRAJ_NO_JIT", "") in ("", "0")
OUT = 56
ORI_SAFETY = 1.1
NSUB, NSUB_RAMP = 1, 3  # sub-pieces of the cruise / ramp phases in the per-phase bounds
_TINY = 1e-12


def njit(f):
    """``numba.njit(cache=True)`` or the identity: one source for both paths."""
    return _nb.njit(cache=True, error_model="numpy")(f) if COMPILED else f


# ----------------------------------------------------------------- geometry (eq. 1, 3, 5, 8)
@njit
def _decel(w, dec, jerk):
    if w == 0.0:
        return 0.0
    return 0.5 * w * (w / dec + dec / jerk) if w >= dec * dec / jerk else w * math.sqrt(w / jerk)


@njit
def _turned(out, o, w, phi, src):
    """out[o:o+4] = exp(phi z / 2) (x) q, z = w/|w|, q = out[src:src+4] (q if w = 0)."""
    n = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
    qw, qx, qy, qz = out[src], out[src + 1], out[src + 2], out[src + 3]
    if n == 0.0 or phi == 0.0:
        out[o], out[o + 1], out[o + 2], out[o + 3] = qw, qx, qy, qz
        return
    s = math.sin(phi / 2) / n
    pw, px, py, pz = math.cos(phi / 2), w[0] * s, w[1] * s, w[2] * s
    out[o] = pw * qw - px * qx - py * qy - pz * qz
    out[o + 1] = pw * qx + px * qw + py * qz - pz * qy
    out[o + 2] = pw * qy - px * qz + py * qw + pz * qx
    out[o + 3] = pw * qz + px * qy - py * qx + pz * qw


@njit
def geometry(out, p0, v0, q0, w0, p1, v1, q1, w1, k_min, alpha0, alpha1, dec, jerk):
    """The paper's replanning geometry (the formulas of
    :func:`.fast.replan`, with alpha per end) into ``out``; returns the
    boundary path rates ``(s0, s1, r0, r1)``."""
    den = 0.0
    num = 0.0
    for i in range(3):
        den += v0[i] * v0[i] + v0[i] * v1[i] + v1[i] * v1[i]
        num += (p1[i] - p0[i]) * (v0[i] + v1[i])
    den *= 2.0
    k = num / den if den > 0 else k_min
    k = k if k > k_min else k_min
    out[1] = k
    for i in range(3):
        out[2 + i], out[5 + i] = p0[i], p0[i] + k * v0[i]
        out[8 + i], out[11 + i] = p1[i] - k * v1[i], p1[i]
    n0 = math.sqrt(v0[0] ** 2 + v0[1] ** 2 + v0[2] ** 2)
    n1 = math.sqrt(v1[0] ** 2 + v1[1] ** 2 + v1[2] ** 2)
    s0 = 1.0 / (3 * k) if n0 > 0 else 0.0
    s1 = 1.0 / (3 * k) if n1 > 0 else 0.0
    sg = -1.0 if q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3] < 0 else 1.0
    for i in range(4):
        out[14 + i], out[26 + i] = q0[i], sg * q1[i]
    m0 = math.sqrt(w0[0] ** 2 + w0[1] ** 2 + w0[2] ** 2)
    m1 = math.sqrt(w1[0] ** 2 + w1[1] ** 2 + w1[2] ** 2)
    phi0, phi1 = alpha0 * _decel(m0, dec, jerk), alpha1 * _decel(m1, dec, jerk)
    _turned(out, 18, w0, phi0, 14)
    _turned(out, 22, w1, -phi1, 26)
    out[45], out[46] = phi0, phi1
    # chart points: r_{i+1} = rotvec(o_{i+1} o_i^-1), r_A = phi0 z0, r_B = r_{i+1} - phi1 z1
    a0, a1, a2, a3 = out[14], out[15], out[16], out[17]
    b0, b1, b2, b3 = out[26], out[27], out[28], out[29]
    dw = b0 * a0 + b1 * a1 + b2 * a2 + b3 * a3
    dx = -b0 * a1 + b1 * a0 - b2 * a3 + b3 * a2
    dy = -b0 * a2 + b1 * a3 + b2 * a0 - b3 * a1
    dz = -b0 * a3 - b1 * a2 + b2 * a1 + b3 * a0
    if dw < 0:
        dw, dx, dy, dz = -dw, -dx, -dy, -dz
    s = math.sqrt(dx * dx + dy * dy + dz * dz)
    f = 2.0 * math.atan2(s, dw) / s if s > 1e-15 else 2.0
    e0 = phi0 / m0 if m0 > 0 else 0.0
    e1 = phi1 / m1 if m1 > 0 else 0.0
    d = (dx, dy, dz)
    for i in range(3):
        out[47 + i] = e0 * w0[i]
        out[53 + i] = f * d[i]
        out[50 + i] = out[53 + i] - e1 * w1[i]
    r0 = m0 / (3 * phi0) if phi0 > 0 else 0.0
    r1 = m1 / (3 * phi1) if phi1 > 0 else 0.0
    return s0, s1, r0, r1


# ----------------------------------------------------------------- derivative bounds
@njit
def _axis_max(p0, pa, pb, p1, sa, sb):
    """Exact max of |C'|, |C''|, |C'''| of a scalar cubic Bezier on [sa, sb]."""
    h0, h1, h2 = 3 * (pa - p0), 3 * (pb - pa), 3 * (p1 - pb)
    c1, c2 = 2 * (h1 - h0), h0 - 2 * h1 + h2  # C' = h0 + c1 s + c2 s^2
    m1 = max(abs(h0 + (c1 + c2 * sa) * sa), abs(h0 + (c1 + c2 * sb) * sb))
    if c2 != 0.0:
        sv = -c1 / (2 * c2)
        if sa < sv < sb:
            m1 = max(m1, abs(h0 + (c1 + c2 * sv) * sv))
    m2 = max(abs(c1 + 2 * c2 * sa), abs(c1 + 2 * c2 * sb))
    return m1, m2, 2 * abs(c2)


@njit
def _bounds(out, kind, sa, sb):
    """Per-axis (position, kind 0) or norm (orientation chart, kind 1) derivative maxima on
    [sa, sb]: returns three 3-tuples (position) or the norm bounds in slot 0."""
    if kind == 0:
        x = _axis_max(out[2], out[5], out[8], out[11], sa, sb)
        y = _axis_max(out[3], out[6], out[9], out[12], sa, sb)
        z = _axis_max(out[4], out[7], out[10], out[13], sa, sb)
        return (x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2])
    x = _axis_max(0.0, out[47], out[50], out[53], sa, sb)
    y = _axis_max(0.0, out[48], out[51], out[54], sa, sb)
    z = _axis_max(0.0, out[49], out[52], out[55], sa, sb)
    g1 = math.sqrt(x[0] ** 2 + y[0] ** 2 + z[0] ** 2)
    g2 = ORI_SAFETY * math.sqrt(x[1] ** 2 + y[1] ** 2 + z[1] ** 2)
    g3 = ORI_SAFETY * math.sqrt(x[2] ** 2 + y[2] ** 2 + z[2] ** 2)
    return (g1, 0.0, 0.0), (g2, 0.0, 0.0), (g3, 0.0, 0.0)


@njit
def coefficients(out, kind, vm, am, jm):
    """Normalized whole-path bounds ``(n1, a1, a2, b1, b2, b3)``: max over axes of P1/vmax,
    P1/amax, P2/amax, P1/jmax, P2/jmax, P3/jmax (orientation: one 'axis', the norm)."""
    P1, P2, P3 = _bounds(out, kind, 0.0, 1.0)
    n1 = a1 = a2 = b1 = b2 = b3 = _TINY
    for i in range(3 if kind == 0 else 1):
        n1, a1, a2 = max(n1, P1[i] / vm[i]), max(a1, P1[i] / am[i]), max(a2, P2[i] / am[i])
        b1, b2, b3 = max(b1, P1[i] / jm[i]), max(b2, P2[i] / jm[i]), max(b3, P3[i] / jm[i])
    return n1, a1, a2, b1, b2, b3


@njit
def phase_ratios(out, kind, law, vm, am, jm):
    """Rigorous upper bounds of peak/limit for velocity, acceleration and jerk of the path
    at ``law`` (s0, vp, s1, A, J, Tc): per constant-jerk phase, the path interval it covers,
    its max rate and max |s''| (both at the phase ends: s' is monotone and s'' linear in each
    phase) and the derivative maxima of the curve on that interval."""
    s0, vp, s1, A, J, Tc = law[0], law[1], law[2], law[3], law[4], law[5]
    rv = ra = rj = 0.0
    s, v, a = 0.0, s0, 0.0
    for seg in range(3):
        # phases of this section: ramp s0 -> vp (3), cruise (1), ramp vp -> s1 (3)
        if seg == 1:
            n, dts, js = 1, (Tc, 0.0, 0.0), (0.0, 0.0, 0.0)
        else:
            lo, hi = (s0, vp) if seg == 0 else (vp, s1)
            dv = abs(hi - lo)
            sg = 1.0 if hi > lo else -1.0
            ap = min(A, math.sqrt(dv * J))
            tj = ap / J
            n, dts, js = 3, (tj, max(dv / ap - tj, 0.0) if ap > 0 else 0.0, tj), \
                (sg * J, 0.0, -sg * J)
        ns = NSUB if seg == 1 else NSUB_RAMP  # the ramps bind (s'' = A there), not the cruise
        for p in range(n * ns):
            dt, j = dts[p // ns] / ns, js[p // ns]
            if not dt > 0.0:
                continue
            s2 = s + v * dt + a * dt * dt / 2 + j * dt ** 3 / 6
            v2, a2 = v + a * dt + j * dt * dt / 2, a + j * dt
            P1, P2, P3 = _bounds(out, kind, max(s, 0.0), min(s2, 1.0))
            vmx, amx = max(v, v2), max(abs(a), abs(a2))
            for i in range(3 if kind == 0 else 1):
                rv = max(rv, P1[i] * vmx / vm[i])
                ra = max(ra, (P2[i] * vmx * vmx + P1[i] * amx) / am[i])
                rj = max(rj, (P3[i] * vmx ** 3 + 3 * P2[i] * vmx * amx + P1[i] * abs(j)) / jm[i])
            s, v, a = s2, v2, a2
    return rv, ra, rj
