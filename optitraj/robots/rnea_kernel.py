"""Batched inverse dynamics (RNEA) of a chain of 1-dof joints, compiled: many samples per call.

The recursive Newton-Euler algorithm in Pinocchio's conventions (spatial motions as (linear,
angular), each body's frame the joint frame, ``liMi = jointPlacement * M_joint(q)``, gravity
as the base's acceleration ``-g``, ``model.armature`` added as ``armature_i qdd_i``) for
revolute, continuous and prismatic joints about any axis, over N samples in one numba loop.

Why: the pip wheel of Pinocchio has no batched RNEA, and a Python loop over ``pin.rnea`` costs
~1-4 us a sample (the call and the argument conversions, not the algorithm): the sampled
torque check of a 1 s motion (1,000 samples) took ~2-4 ms, more than some planners. The same
algorithm compiled runs ~0.3 us a sample on the Panda. Pinocchio's own ``rnea`` is the test
oracle (``tests/test_rnea_kernel.py``) and the fallback without numba.

:func:`chain_of` reads what the kernel needs from a Pinocchio model once (each joint's
parent, placement, motion subspace, inertia); a model with any other joint (a free flyer, a
spherical or planar joint) is refused (None) and the caller keeps Pinocchio's loop.
"""

from __future__ import annotations

import numpy as np

from ..extrema_kernel import _njit

REVOLUTE, PRISMATIC = 0, 1


def chain_of(model) -> tuple | None:
    """The kernel's arrays for a Pinocchio ``model`` of 1-dof joints, or None (unsupported).

    Returns ``(parent, kind, axis, R0, p0, mass, com, inertia, armature)``: per joint i (in
    Pinocchio's order, parents first) the parent joint (-1: the base), REVOLUTE or PRISMATIC,
    the unit axis in the joint frame, the joint placement (3x3, 3), and the body inertia
    (mass, centre of mass, rotational inertia about the centre of mass, in the joint frame).
    The axis is read from the motion subspace (the joint frame's velocity for a unit joint
    rate at the neutral configuration), so every 1-dof type and axis is covered alike.
    """
    import pinocchio as pin

    nj = model.njoints - 1
    if model.nv != nj or nj == 0:
        return None
    data = model.createData()
    q0 = pin.neutral(model)
    parent = np.zeros(nj, np.int64)
    kind = np.zeros(nj, np.int64)
    axis, p0, com = np.zeros((nj, 3)), np.zeros((nj, 3)), np.zeros((nj, 3))
    R0, inertia = np.zeros((nj, 3, 3)), np.zeros((nj, 3, 3))
    mass = np.zeros(nj)
    for i in range(1, model.njoints):
        jm = model.joints[i]
        if jm.nv != 1 or jm.nq not in (1, 2) or jm.idx_v != i - 1:
            return None
        v = np.zeros(model.nv)
        v[i - 1] = 1.0
        pin.forwardKinematics(model, data, q0, v)
        S = np.array(data.v[i].vector)  # (linear, angular): the motion subspace
        lin, ang = S[:3], S[3:]
        if np.linalg.norm(ang) > 0.5 and np.linalg.norm(lin) < 1e-12:
            kind[i - 1], axis[i - 1] = REVOLUTE, ang / np.linalg.norm(ang)
        elif np.linalg.norm(lin) > 0.5 and np.linalg.norm(ang) < 1e-12 and jm.nq == 1:
            kind[i - 1], axis[i - 1] = PRISMATIC, lin / np.linalg.norm(lin)
        else:
            return None
        # the neutral configuration must be the identity joint motion (true for these types)
        if not np.allclose(data.liMi[i].homogeneous, model.jointPlacements[i].homogeneous, atol=1e-14):
            return None
        parent[i - 1] = model.parents[i] - 1
        R0[i - 1] = model.jointPlacements[i].rotation
        p0[i - 1] = model.jointPlacements[i].translation
        Y = model.inertias[i]
        mass[i - 1], com[i - 1], inertia[i - 1] = Y.mass, Y.lever, Y.inertia
    arm = np.array(model.armature, float).reshape(-1)
    if arm.size != nj:
        return None
    return parent, kind, axis, R0, p0, mass, com, inertia, arm


@_njit
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@_njit
def _rnea(parent, kind, axis, R0, p0, mass, com, inertia, arm, g, q, qd, qdd, tau):
    """tau (N, n) of N samples (q, qd, qdd: (N, n)); see the module notes."""
    N, n = q.shape
    R = np.zeros((n, 3, 3))  # liMi of each joint (rotation, translation), per sample
    p = np.zeros((n, 3))
    v = np.zeros((n, 6))  # (linear, angular) in the joint frame
    a = np.zeros((n, 6))  # the same, gravity folded in (the base accelerates by -g)
    f = np.zeros((n, 6))  # (force, torque)
    Rj = np.zeros((3, 3))
    tj = np.zeros(3)
    src = np.zeros(6)
    h = np.zeros(6)
    for s in range(N):
        for i in range(n):
            x, y, z = axis[i, 0], axis[i, 1], axis[i, 2]
            qi = q[s, i]
            if kind[i] == 0:  # M_joint: a rotation about the axis (Rodrigues), no translation
                c, sn = np.cos(qi), np.sin(qi)
                t = 1.0 - c
                Rj[0, 0], Rj[0, 1], Rj[0, 2] = c + x * x * t, x * y * t - z * sn, x * z * t + y * sn
                Rj[1, 0], Rj[1, 1], Rj[1, 2] = y * x * t + z * sn, c + y * y * t, y * z * t - x * sn
                Rj[2, 0], Rj[2, 1], Rj[2, 2] = z * x * t - y * sn, z * y * t + x * sn, c + z * z * t
                tj[0] = tj[1] = tj[2] = 0.0
            else:  # a translation along the axis
                for r in range(3):
                    for k in range(3):
                        Rj[r, k] = 1.0 if r == k else 0.0
                tj[0], tj[1], tj[2] = x * qi, y * qi, z * qi
            for r in range(3):
                p[i, r] = p0[i, r] + R0[i, r, 0] * tj[0] + R0[i, r, 1] * tj[1] + R0[i, r, 2] * tj[2]
                for k in range(3):
                    R[i, r, k] = R0[i, r, 0] * Rj[0, k] + R0[i, r, 1] * Rj[1, k] + R0[i, r, 2] * Rj[2, k]
            j = parent[i]
            for which in range(2):  # the parent's velocity, then acceleration, in this frame:
                for k in range(6):  # actInv = (R^T (v - p x w), R^T w)
                    src[k] = (v[j, k] if which == 0 else a[j, k]) if j >= 0 else 0.0
                if j < 0 and which == 1:
                    src[0], src[1], src[2] = -g[0], -g[1], -g[2]
                l0, l1, l2 = _cross(p[i, 0], p[i, 1], p[i, 2], src[3], src[4], src[5])
                l0, l1, l2 = src[0] - l0, src[1] - l1, src[2] - l2
                for k in range(3):
                    lin = R[i, 0, k] * l0 + R[i, 1, k] * l1 + R[i, 2, k] * l2
                    ang = R[i, 0, k] * src[3] + R[i, 1, k] * src[4] + R[i, 2, k] * src[5]
                    if which == 0:
                        v[i, k], v[i, 3 + k] = lin, ang
                    else:
                        a[i, k], a[i, 3 + k] = lin, ang
            # + S qd (velocity); + S qdd + v x (S qd) (acceleration); S = (0, axis) or (axis, 0)
            off = 3 if kind[i] == 0 else 0
            s0, s1, s2 = x * qd[s, i], y * qd[s, i], z * qd[s, i]
            v[i, off] += s0
            v[i, off + 1] += s1
            v[i, off + 2] += s2
            a[i, off] += x * qdd[s, i]
            a[i, off + 1] += y * qdd[s, i]
            a[i, off + 2] += z * qdd[s, i]
            c0, c1, c2 = _cross(v[i, 3], v[i, 4], v[i, 5], s0, s1, s2)  # w x (S qd)
            if kind[i] == 0:  # (v, w) x (0, sq) = (v x sq, w x sq)
                d0, d1, d2 = _cross(v[i, 0], v[i, 1], v[i, 2], s0, s1, s2)
                a[i, 0] += d0
                a[i, 1] += d1
                a[i, 2] += d2
                a[i, 3] += c0
                a[i, 4] += c1
                a[i, 5] += c2
            else:  # (v, w) x (sq, 0) = (w x sq, 0)
                a[i, 0] += c0
                a[i, 1] += c1
                a[i, 2] += c2
            # f = I a + v x* (I v); I (l, w) = (m (l - c x w), Ic w + c x (m (l - c x w)))
            m = mass[i]
            cx, cy, cz = com[i, 0], com[i, 1], com[i, 2]
            for which in range(2):
                for k in range(6):
                    src[k] = v[i, k] if which == 0 else a[i, k]
                w0, w1, w2 = _cross(cx, cy, cz, src[3], src[4], src[5])
                f0, f1, f2 = m * (src[0] - w0), m * (src[1] - w1), m * (src[2] - w2)
                n0, n1, n2 = _cross(cx, cy, cz, f0, f1, f2)
                for k in range(3):
                    n0k = inertia[i, k, 0] * src[3] + inertia[i, k, 1] * src[4] + inertia[i, k, 2] * src[5]
                    nk = n0k + (n0 if k == 0 else (n1 if k == 1 else n2))
                    fk = f0 if k == 0 else (f1 if k == 1 else f2)
                    if which == 0:
                        h[k], h[3 + k] = fk, nk
                    else:
                        f[i, k], f[i, 3 + k] = fk, nk
            # + (v, w) x* (hf, hn) = (w x hf, w x hn + v x hf)
            e0, e1, e2 = _cross(v[i, 3], v[i, 4], v[i, 5], h[0], h[1], h[2])
            g0, g1, g2 = _cross(v[i, 3], v[i, 4], v[i, 5], h[3], h[4], h[5])
            k0, k1, k2 = _cross(v[i, 0], v[i, 1], v[i, 2], h[0], h[1], h[2])
            f[i, 0] += e0
            f[i, 1] += e1
            f[i, 2] += e2
            f[i, 3] += g0 + k0
            f[i, 4] += g1 + k1
            f[i, 5] += g2 + k2
        for i in range(n - 1, -1, -1):
            off = 3 if kind[i] == 0 else 0
            tau[s, i] = (axis[i, 0] * f[i, off] + axis[i, 1] * f[i, off + 1]
                         + axis[i, 2] * f[i, off + 2] + arm[i] * qdd[s, i])
            j = parent[i]
            if j >= 0:  # the parent takes act(f) = (R f, R n + p x (R f))
                r0 = R[i, 0, 0] * f[i, 0] + R[i, 0, 1] * f[i, 1] + R[i, 0, 2] * f[i, 2]
                r1 = R[i, 1, 0] * f[i, 0] + R[i, 1, 1] * f[i, 1] + R[i, 1, 2] * f[i, 2]
                r2 = R[i, 2, 0] * f[i, 0] + R[i, 2, 1] * f[i, 1] + R[i, 2, 2] * f[i, 2]
                q0, q1, q2 = _cross(p[i, 0], p[i, 1], p[i, 2], r0, r1, r2)
                f[j, 0] += r0
                f[j, 1] += r1
                f[j, 2] += r2
                f[j, 3] += R[i, 0, 0] * f[i, 3] + R[i, 0, 1] * f[i, 4] + R[i, 0, 2] * f[i, 5] + q0
                f[j, 4] += R[i, 1, 0] * f[i, 3] + R[i, 1, 1] * f[i, 4] + R[i, 1, 2] * f[i, 5] + q1
                f[j, 5] += R[i, 2, 0] * f[i, 3] + R[i, 2, 1] * f[i, 4] + R[i, 2, 2] * f[i, 5] + q2


@_njit
def _frame_positions(parent, kind, axis, R0, p0, fj, fR, fp, q, out):
    """Origin (N, 3) of a frame fixed to joint ``fj`` (-1: the base) at placement (fR, fp),
    ``oMf = oMi[fj] * placement``, ``oMi = oMi[parent] * jointPlacement * M_joint(q)``."""
    N, n = q.shape
    R = np.zeros((n, 3, 3))  # oMi of each joint
    p = np.zeros((n, 3))
    Rj = np.zeros((3, 3))
    lR = np.zeros((3, 3))  # liMi
    lp = np.zeros(3)
    for s in range(N):
        for i in range(n):
            x, y, z = axis[i, 0], axis[i, 1], axis[i, 2]
            qi = q[s, i]
            tj0 = tj1 = tj2 = 0.0
            if kind[i] == 0:
                c, sn = np.cos(qi), np.sin(qi)
                t = 1.0 - c
                Rj[0, 0], Rj[0, 1], Rj[0, 2] = c + x * x * t, x * y * t - z * sn, x * z * t + y * sn
                Rj[1, 0], Rj[1, 1], Rj[1, 2] = y * x * t + z * sn, c + y * y * t, y * z * t - x * sn
                Rj[2, 0], Rj[2, 1], Rj[2, 2] = z * x * t - y * sn, z * y * t + x * sn, c + z * z * t
            else:
                for r in range(3):
                    for k in range(3):
                        Rj[r, k] = 1.0 if r == k else 0.0
                tj0, tj1, tj2 = x * qi, y * qi, z * qi
            for r in range(3):
                lp[r] = p0[i, r] + R0[i, r, 0] * tj0 + R0[i, r, 1] * tj1 + R0[i, r, 2] * tj2
                for k in range(3):
                    lR[r, k] = R0[i, r, 0] * Rj[0, k] + R0[i, r, 1] * Rj[1, k] + R0[i, r, 2] * Rj[2, k]
            j = parent[i]
            for r in range(3):
                if j >= 0:
                    p[i, r] = p[j, r] + R[j, r, 0] * lp[0] + R[j, r, 1] * lp[1] + R[j, r, 2] * lp[2]
                    for k in range(3):
                        R[i, r, k] = R[j, r, 0] * lR[0, k] + R[j, r, 1] * lR[1, k] + R[j, r, 2] * lR[2, k]
                else:
                    p[i, r] = lp[r]
                    for k in range(3):
                        R[i, r, k] = lR[r, k]
        for r in range(3):
            if fj >= 0:
                out[s, r] = p[fj, r] + R[fj, r, 0] * fp[0] + R[fj, r, 1] * fp[1] + R[fj, r, 2] * fp[2]
            else:
                out[s, r] = fp[r]


def frame_positions(chain: tuple, joint: int, placement_R, placement_p, q) -> np.ndarray:
    """Origins (N, 3) of a frame on ``joint`` (Pinocchio's joint index minus one; -1: the
    base) with its placement, at the configurations ``q`` (N, n): forward kinematics of
    ``chain`` (:func:`chain_of`), compiled."""
    parent, kind, axis, R0, p0 = chain[:5]
    q = np.ascontiguousarray(q, dtype=float)
    out = np.empty((q.shape[0], 3))
    _frame_positions(parent, kind, axis, R0, p0, int(joint), np.ascontiguousarray(placement_R, dtype=float),
                     np.ascontiguousarray(placement_p, dtype=float), q, out)
    return out


def rnea(chain: tuple, gravity, q, qd, qdd) -> np.ndarray:
    """Joint torques (N, n) of N samples by the compiled RNEA of ``chain`` (:func:`chain_of`)."""
    q, qd, qdd = (np.ascontiguousarray(x, dtype=float) for x in (q, qd, qdd))
    tau = np.empty(q.shape)
    _rnea(*chain, np.ascontiguousarray(gravity, dtype=float), q, qd, qdd, tau)
    return tau
