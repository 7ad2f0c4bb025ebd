"""Inverse dynamics of a standard-DH revolute chain: recursive Newton-Euler, numpy, batched.

Model (what is and is not included, explicitly):

- rigid links with mass ``m_i``, centre of mass ``r_i`` and inertia tensor ``I_i`` about the
  centre of mass, both in link frame ``i`` (Corke's ``RevoluteDH`` convention: frame ``i`` at
  the distal end of link ``i``, joint ``i`` turns about ``z_{i-1}``);
- motor (armature) inertia reflected through the gearbox, ``Jm_i G_i^2``, added to joint
  ``i``'s own acceleration (``tau_i += Jm_i G_i^2 qdd_i``), as roboticstoolbox's ``rne`` does;
  the gyroscopic effect of the spinning rotors is NOT modelled (neither does the toolbox);
- gravity ``g`` (base frame, default ``(0, 0, -9.81)`` m/s^2);
- NO friction (viscous or Coulomb): viscous friction ``B qd = B p'(s) s'`` is not of the form
  ``a(s) s'' + b(s) s'^2 + c(s)`` that a time-optimal path parametrization can take exactly.

Recursion (Luh, Walker & Paul 1980, in the standard-DH form of Corke's ``rne_dh``): outward,
angular velocity/acceleration and linear acceleration of every frame (the base accelerating
UP at ``-g`` stands for gravity); inward, the force and moment each link needs; the joint
torque is the moment about the joint axis. Everything is vectorized over a batch of states.

Why our own: the planners need inverse dynamics at run time, and roboticstoolbox-python is a
test-only dependency (it is the independent oracle of tests/test_rne.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class DHDynamics:
    """Dynamic model of an all-revolute standard-DH chain.

    Parameters
    ----------
    alpha, a, d, offset : array, shape (n,)
        DH twist [rad], length [m], offset [m] and joint-angle offset [rad].
    mass : array, shape (n,)
        Link masses [kg].
    com : array, shape (n, 3)
        Centre of mass of link ``i`` in frame ``i`` [m].
    inertia : array, shape (n, 3, 3)
        Inertia tensor of link ``i`` about its centre of mass, in frame ``i`` [kg m^2].
    armature : array, shape (n,)
        Reflected motor inertia ``Jm G^2`` per joint [kg m^2] (zeros: none).
    gravity : array, shape (3,)
        Gravitational acceleration in the base frame [m/s^2].
    name : str
    """

    alpha: FloatArray
    a: FloatArray
    d: FloatArray
    offset: FloatArray
    mass: FloatArray
    com: FloatArray
    inertia: FloatArray
    armature: FloatArray
    gravity: FloatArray
    name: str = "dh_dynamics"

    def __post_init__(self) -> None:
        n = np.asarray(self.alpha).size
        shapes = {"alpha": (n,), "a": (n,), "d": (n,), "offset": (n,), "mass": (n,),
                  "com": (n, 3), "inertia": (n, 3, 3), "armature": (n,), "gravity": (3,)}
        for f, shape in shapes.items():
            arr = np.array(getattr(self, f), dtype=float)
            if arr.shape != shape or not np.all(np.isfinite(arr)):
                raise ValueError(f"{f} must be finite with shape {shape}, got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, f, arr)

    @property
    def n(self) -> int:
        return int(self.alpha.size)

    def rne(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
            gravity: ArrayLike | None = None) -> FloatArray:
        """Joint torques ``tau = M(q) qdd + C(q, qd) qd + g(q)`` (plus armature, no friction).

        Parameters
        ----------
        q, qd, qdd : array_like, shape (n,) or (N, n)
            Joint positions [rad], velocities [rad/s], accelerations [rad/s^2].
        gravity : array_like, shape (3,), optional
            Overrides the model's gravity (zeros: no gravity term).

        Returns
        -------
        ndarray, shape (n,) or (N, n)  [N m]
        """
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        single = q.ndim == 1
        q, qd, qdd = (np.atleast_2d(x) for x in (q, qd, qdd))
        N, n = q.shape
        if n != self.n or qd.shape != q.shape or qdd.shape != q.shape:
            raise ValueError(f"q, qd, qdd must all have shape (N, {self.n}); got "
                             f"{q.shape}, {qd.shape}, {qdd.shape}")
        g = self.gravity if gravity is None else np.asarray(gravity, float)
        th = q + self.offset
        ct, st = np.cos(th), np.sin(th)
        ca, sa = np.cos(self.alpha), np.sin(self.alpha)
        # R[:, i] rotates frame-i coordinates into frame i-1 (standard DH)
        R = np.zeros((N, n, 3, 3))
        R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = ct, -st * ca, st * sa
        R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = st, ct * ca, -ct * sa
        R[..., 2, 1], R[..., 2, 2] = sa, ca
        # origin of frame i seen from frame i-1, in frame i coordinates
        pstar = np.stack([self.a, self.d * sa, self.d * ca], axis=1)  # (n, 3)
        z0 = np.array([0.0, 0.0, 1.0])
        w = np.zeros((N, 3))
        wd = np.zeros((N, 3))
        vd = np.broadcast_to(-g, (N, 3)).astype(float)
        F = np.zeros((N, n, 3))
        Nm = np.zeros((N, n, 3))
        for i in range(n):
            Rt = np.swapaxes(R[:, i], 1, 2)
            zq = z0 * qd[:, i, None]
            wd = _mv(Rt, wd + z0 * qdd[:, i, None] + np.cross(w, zq))
            w = _mv(Rt, w + zq)
            p = pstar[i]
            vd = np.cross(wd, p) + np.cross(w, np.cross(w, p)) + _mv(Rt, vd)
            r = self.com[i]
            vc = np.cross(wd, r) + np.cross(w, np.cross(w, r)) + vd
            F[:, i] = self.mass[i] * vc
            Iw = w @ self.inertia[i].T
            Nm[:, i] = wd @ self.inertia[i].T + np.cross(w, Iw)
        f = np.zeros((N, 3))
        nn = np.zeros((N, 3))
        tau = np.zeros((N, n))
        for i in range(n - 1, -1, -1):
            p, r = pstar[i], self.com[i]
            if i < n - 1:
                Rn = R[:, i + 1]
                f = _mv(Rn, f)
                nn = _mv(Rn, nn)
            # moment about origin i-1: the next link's force acts at origin i
            nn = nn + np.cross(p, f) + np.cross(p + r, F[:, i]) + Nm[:, i]
            f = f + F[:, i]
            axis = R[:, i, 2, :]  # z_{i-1} in frame i coordinates (row 2 of R_i = column of R_i^T)
            tau[:, i] = np.einsum("nk,nk->n", nn, axis) + self.armature[i] * qdd[:, i]
        return tau[0] if single else tau

    def gravity_torque(self, q: ArrayLike) -> FloatArray:
        """``g(q)``, the torque that holds the chain still, shape (n,) or (N, n)."""
        z = np.zeros_like(np.asarray(q, float))
        return self.rne(q, z, z)

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """``M(q)`` (armature included), shape (n, n), column by column from unit accelerations."""
        q = np.asarray(q, float)
        eye = np.eye(self.n)
        qs = np.broadcast_to(q, (self.n, self.n))
        z = np.zeros((self.n, self.n))
        return self.rne(qs, z, eye, gravity=np.zeros(3)).T

    def path_coefficients(self, p: FloatArray, ps: FloatArray, pss: FloatArray):
        """``a, b, c`` (each (N, n)) of ``tau = a(s) s'' + b(s) s'^2 + c(s)`` along a path.

        ``a = M p'``, ``b = M p'' + C(p, p') p'``, ``c = g(p)`` from the path's position ``p``,
        tangent ``p'`` and curvature ``p''`` (each (N, n)), by three batched RNE calls.
        """
        z = np.zeros_like(p)
        c = self.rne(p, z, z)
        a = self.rne(p, z, ps) - c
        b = self.rne(p, ps, pss) - c
        return a, b, c


def _mv(R: FloatArray, v: FloatArray) -> FloatArray:
    """Batched matrix-vector product: (N, 3, 3) @ (N, 3) -> (N, 3)."""
    return np.einsum("nij,nj->ni", R, v)


def rne_symbolic(model: DHDynamics, q, qd, qdd):
    """The same recursion on CasADi symbols: ``q, qd, qdd`` (n, 1) SX/MX -> tau (n, 1).

    Why a second copy: the jerk-limited path NLP states torque at its collocation points as
    an expression of its decision variables; ``tests/test_rne.py`` checks that both copies agree.
    """
    import casadi as ca

    n = model.n
    g = model.gravity
    ca_, sa_ = np.cos(model.alpha), np.sin(model.alpha)
    Rs, ps = [], []
    for i in range(n):
        th = q[i] + model.offset[i]
        ct, st = ca.cos(th), ca.sin(th)
        R = ca.vertcat(ca.horzcat(ct, -st * ca_[i], st * sa_[i]),
                       ca.horzcat(st, ct * ca_[i], -ct * sa_[i]),
                       ca.horzcat(0, sa_[i], ca_[i]))
        Rs.append(R)
        ps.append(ca.DM([model.a[i], model.d[i] * sa_[i], model.d[i] * ca_[i]]))
    z0 = ca.DM([0.0, 0.0, 1.0])
    w = ca.DM.zeros(3, 1)
    wd = ca.DM.zeros(3, 1)
    vd = ca.DM(-g)
    F, Nm = [], []
    for i in range(n):
        Rt = Rs[i].T
        zq = z0 * qd[i]
        wd = Rt @ (wd + z0 * qdd[i] + ca.cross(w, zq))
        w = Rt @ (w + zq)
        vd = ca.cross(wd, ps[i]) + ca.cross(w, ca.cross(w, ps[i])) + Rt @ vd
        r = ca.DM(model.com[i])
        vc = ca.cross(wd, r) + ca.cross(w, ca.cross(w, r)) + vd
        Ii = ca.DM(model.inertia[i])
        F.append(model.mass[i] * vc)
        Nm.append(Ii @ wd + ca.cross(w, Ii @ w))
    f = ca.DM.zeros(3, 1)
    nn = ca.DM.zeros(3, 1)
    tau = [None] * n
    for i in range(n - 1, -1, -1):
        if i < n - 1:
            f = Rs[i + 1] @ f
            nn = Rs[i + 1] @ nn
        r = ca.DM(model.com[i])
        nn = nn + ca.cross(ps[i], f) + ca.cross(ps[i] + r, F[i]) + Nm[i]
        f = f + F[i]
        tau[i] = ca.dot(nn, Rs[i][2, :].T) + model.armature[i] * qdd[i]
    return ca.vertcat(*tau)
