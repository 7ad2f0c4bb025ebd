"""The replanning step of paper 004 as it would run in a control loop: scalar and batched.

One replanning = k of eq. (3) with the clamp of eq. (5), the Bezier control points of eq. (1),
the inner orientations of eq. (8) (deceleration angles), the boundary path rates, and the
natural durations of the position and orientation time laws (``2 / (s0 + s1)``; rest-to-rest
paths use the closed-form bound of :func:`.timing.rest_to_rest_duration`
for position and ``2 angle / w_max`` for orientation), synchronized to the longer one.

No limit verification and no TOPP-RA here: this is the closed-form part whose latency the
paper's real-time claim is about. :func:`.planner.plan_segment` is the complete,
verified planner built from the same formulas (the tests check they agree).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Replan(NamedTuple):
    k: float
    control_points: tuple  # (P0, A, B, P1), each a 3-tuple
    control_quaternions: tuple  # (o_i, o_A, o_B, o_{i+1}), each a 4-tuple [w, x, y, z]
    path_rates: tuple  # (s0, s1, r0, r1)
    duration: float


def _qmul(p, q):
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw)


def _turn(w, phi, q):
    n = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
    if n == 0.0 or phi == 0.0:
        return tuple(q)
    s = math.sin(phi / 2) / n
    return _qmul((math.cos(phi / 2), w[0] * s, w[1] * s, w[2] * s), q)


def _decel(w, dec, jerk):
    if w == 0.0:
        return 0.0
    return 0.5 * w * (w / dec + dec / jerk) if w >= dec * dec / jerk else w * math.sqrt(w / jerk)


def replan(p0, v0, q0, w0, p1, v1, q1, w1, k_min=0.35, alpha=5.0, dec=2.0, jerk=10.0,
           vmax=1.0, amax=2.0, w_max=1.0) -> Replan:
    """Closed-form replanning for one target (pure Python floats; inputs are sequences)."""
    D = (p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2])
    s = (v0[0] + v1[0], v0[1] + v1[1], v0[2] + v1[2])
    den = 2.0 * (v0[0] ** 2 + v0[1] ** 2 + v0[2] ** 2 + v0[0] * v1[0] + v0[1] * v1[1]
                 + v0[2] * v1[2] + v1[0] ** 2 + v1[1] ** 2 + v1[2] ** 2)
    k = (D[0] * s[0] + D[1] * s[1] + D[2] * s[2]) / den if den > 0 else k_min
    k = k if k > k_min else k_min
    A = (p0[0] + k * v0[0], p0[1] + k * v0[1], p0[2] + k * v0[2])
    B = (p1[0] - k * v1[0], p1[1] - k * v1[1], p1[2] - k * v1[2])
    n0 = math.sqrt(v0[0] ** 2 + v0[1] ** 2 + v0[2] ** 2)
    n1 = math.sqrt(v1[0] ** 2 + v1[1] ** 2 + v1[2] ** 2)
    s0 = 1.0 / (3 * k) if n0 > 0 else 0.0
    s1 = 1.0 / (3 * k) if n1 > 0 else 0.0
    if s0 + s1 > 0:
        Tp = 2.0 / (s0 + s1)
    else:  # rest to rest: A = P0, B = P1, so per axis |C'| <= 3|B-A| and |C''| <= 6|B-A|
        leg = max(abs(B[i] - A[i]) for i in range(3)) * 3
        Tp = max(2 * leg / vmax, 2 * math.sqrt(3 * leg / amax))
    if q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3] < 0:
        q1 = (-q1[0], -q1[1], -q1[2], -q1[3])
    m0 = math.sqrt(w0[0] ** 2 + w0[1] ** 2 + w0[2] ** 2)
    m1 = math.sqrt(w1[0] ** 2 + w1[1] ** 2 + w1[2] ** 2)
    phi0, phi1 = alpha * _decel(m0, dec, jerk), alpha * _decel(m1, dec, jerk)
    oA, oB = _turn(w0, phi0, q0), _turn(w1, -phi1, q1)
    r0 = m0 / (3 * phi0) if phi0 > 0 else 0.0
    r1 = m1 / (3 * phi1) if phi1 > 0 else 0.0
    if r0 + r1 > 0:
        To = 2.0 / (r0 + r1)
    else:
        d = abs(q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3])
        To = 4.0 * math.acos(min(1.0, d)) / w_max
    return Replan(k, (tuple(p0), A, B, tuple(p1)), (tuple(q0), oA, oB, q1), (s0, s1, r0, r1),
                  max(Tp, To))


def replan_batch(p0, v0, q0, w0, p1, v1, q1, w1, k_min=0.35, alpha=5.0, dec=2.0, jerk=10.0,
                 vmax=1.0, amax=2.0, w_max=1.0) -> dict[str, np.ndarray]:
    """:func:`replan` for N targets at once; arrays (N, 3) / (N, 4) -> dict of arrays."""
    from ...curves import quaternion as qt

    D = p1 - p0
    den = 2.0 * np.einsum("ij,ij->i", v0, v0 + v1) + 2.0 * np.einsum("ij,ij->i", v1, v1)
    num = np.einsum("ij,ij->i", D, v0 + v1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(den > 0, num / np.where(den > 0, den, 1.0), k_min)
    k = np.maximum(k, k_min)
    A, B = p0 + k[:, None] * v0, p1 - k[:, None] * v1
    s0 = np.where(np.linalg.norm(v0, axis=1) > 0, 1.0 / (3 * k), 0.0)
    s1 = np.where(np.linalg.norm(v1, axis=1) > 0, 1.0 / (3 * k), 0.0)
    leg = 3 * np.max(np.abs(B - A), axis=1)
    rest = np.maximum(2 * leg / vmax, 2 * np.sqrt(3 * leg / amax))
    ssum = s0 + s1
    Tp = np.where(ssum > 0, 2.0 / np.where(ssum > 0, ssum, 1.0), rest)
    dots = np.einsum("ij,ij->i", q0, q1)
    q1 = np.where(dots[:, None] < 0, -q1, q1)
    m0, m1 = np.linalg.norm(w0, axis=1), np.linalg.norm(w1, axis=1)

    def decel(w):
        tri = w * np.sqrt(w / jerk)
        trap = 0.5 * w * (w / dec + dec / jerk)
        return np.where(w >= dec * dec / jerk, trap, tri)

    phi0, phi1 = alpha * decel(m0), alpha * decel(m1)
    with np.errstate(divide="ignore", invalid="ignore"):
        z0 = np.where(m0[:, None] > 0, w0 / np.where(m0 > 0, m0, 1.0)[:, None], 0.0)
        z1 = np.where(m1[:, None] > 0, w1 / np.where(m1 > 0, m1, 1.0)[:, None], 0.0)
        r0 = np.where(phi0 > 0, m0 / (3 * np.where(phi0 > 0, phi0, 1.0)), 0.0)
        r1 = np.where(phi1 > 0, m1 / (3 * np.where(phi1 > 0, phi1, 1.0)), 0.0)
    oA = qt.mul(qt.from_rotvec(z0 * phi0[:, None]), q0)
    oB = qt.mul(qt.from_rotvec(-z1 * phi1[:, None]), q1)
    rsum = r0 + r1
    To = np.where(rsum > 0, 2.0 / np.where(rsum > 0, rsum, 1.0),
                  4.0 * np.arccos(np.clip(np.abs(dots), 0, 1)) / w_max)
    return {"k": k, "A": A, "B": B, "oA": oA, "oB": oB, "q1": q1,
            "rates": np.stack([s0, s1, r0, r1], axis=1), "duration": np.maximum(Tp, To)}
