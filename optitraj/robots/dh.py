"""Vectorized Denavit--Hartenberg serial chains (numpy only).

A :class:`DHChain` describes an all-revolute serial manipulator by its DH table in
either the *standard* (Denavit--Hartenberg / Paul / Corke ``RevoluteDH``) or the
*modified* (Craig / Corke ``RevoluteMDH``) convention:

* standard: ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; joint ``i`` turns about
  ``z_{i-1}``.
* modified: ``A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)``; joint ``i`` turns
  about ``z_i``. Row ``i`` of the arrays holds ``(alpha_{i-1}, a_{i-1}, d_i)``.

In both cases ``theta_i = q_i + offset_i`` and there is no base or tool transform.
Twists (6-vectors) are ``[v; omega]`` in the base frame, ``v`` being the velocity of
the end-frame origin, matching the geometric Jacobian (linear rows first).

Why not roboticstoolbox: same FK, but a test-only dependency (our oracle); planners need FK at run time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .pose import (
    IKPathResult,
    IKResult,
    _check_pose,
    _finite,
    _solve,
    pose_error,
)

FloatArray = NDArray[np.float64]
Convention = Literal["standard", "modified"]


@dataclass(frozen=True, eq=False)
class DHChain:
    """All-revolute serial chain given by a DH table.

    Parameters
    ----------
    alpha, a, d, offset : array_like, shape (n,)
        Link twist [rad], length [m], offset [m] and joint-angle offset [rad].
    qlim : array_like, shape (n, 2)
        Joint limits ``[lo, hi]`` [rad] with ``lo < hi``.
    convention : {"standard", "modified"}
    name : str
    """

    alpha: FloatArray
    a: FloatArray
    d: FloatArray
    offset: FloatArray
    qlim: FloatArray
    convention: Convention = "standard"
    name: str = "dh_chain"

    def __post_init__(self) -> None:
        arrays = {f: _finite(getattr(self, f), f) for f in ("alpha", "a", "d", "offset")}
        n = arrays["alpha"].size
        for field, arr in arrays.items():
            if arr.ndim != 1 or arr.size == 0:
                raise ValueError(f"{field} must be a non-empty 1-D array, got shape {arr.shape}")
            if arr.size != n:
                raise ValueError(f"{field} has length {arr.size}, expected n={n} (len(alpha))")
        qlim = _finite(self.qlim, "qlim")
        if qlim.shape != (n, 2):
            raise ValueError(f"qlim must have shape ({n}, 2), got {qlim.shape}")
        if np.any(qlim[:, 0] >= qlim[:, 1]):
            bad = np.flatnonzero(qlim[:, 0] >= qlim[:, 1]).tolist()
            raise ValueError(f"qlim needs lo < hi for every joint; violated at joints {bad}")
        if self.convention not in ("standard", "modified"):
            raise ValueError(f"convention must be 'standard'/'modified', got {self.convention!r}")
        arrays["qlim"] = qlim
        for field, arr in arrays.items():
            arr = arr.copy()
            arr.flags.writeable = False  # Why: frozen dataclass should be truly immutable.
            object.__setattr__(self, field, arr)

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.alpha.size)

    # ------------------------------------------------------------------ helpers
    def _q(self, q: ArrayLike, name: str = "q") -> tuple[FloatArray, bool]:
        """Validate q of shape (n,) or (N, n); return (N, n) array and 'was single'."""
        q = _finite(q, name)
        if q.ndim not in (1, 2) or q.shape[-1] != self.n:
            raise ValueError(f"{name} must have shape ({self.n},) or (N, {self.n}), got {q.shape}")
        return np.atleast_2d(q), q.ndim == 1

    def _qd(self, qd: ArrayLike, Q: FloatArray) -> FloatArray:
        QD, _ = self._q(qd, "qd")
        if QD.shape != Q.shape:
            raise ValueError(f"qd shape {np.shape(qd)} does not match q shape {Q.shape}")
        return QD

    def in_limits(self, q: ArrayLike, tol: float = 0.0) -> bool | NDArray[np.bool_]:
        """Whether ``q`` (n,) or (N, n) lies within ``qlim`` (widened by ``tol``)."""
        Q, single = self._q(q)
        ok = np.all((Q >= self.qlim[:, 0] - tol) & (Q <= self.qlim[:, 1] + tol), axis=-1)
        return bool(ok[0]) if single else ok

    def _link_transforms(self, Q: FloatArray) -> FloatArray:
        """Per-link transforms, shape (N, n, 4, 4), for Q of shape (N, n)."""
        th = Q + self.offset
        ct, st = np.cos(th), np.sin(th)
        ca, sa, a, d = (
            np.broadcast_to(x, th.shape)
            for x in (np.cos(self.alpha), np.sin(self.alpha), self.a, self.d)
        )
        A = np.zeros(th.shape + (4, 4))
        if self.convention == "standard":
            A[..., 0, :] = np.stack([ct, -st * ca, st * sa, a * ct], axis=-1)
            A[..., 1, :] = np.stack([st, ct * ca, -ct * sa, a * st], axis=-1)
            A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
        else:
            A[..., 0, 0], A[..., 0, 1], A[..., 0, 3] = ct, -st, a
            A[..., 1, :] = np.stack([st * ca, ct * ca, -sa, -sa * d], axis=-1)
            A[..., 2, :] = np.stack([st * sa, ct * sa, ca, ca * d], axis=-1)
        A[..., 3, 3] = 1.0
        return A

    def _frames(self, Q: FloatArray) -> FloatArray:
        """Cumulative frames ``T_0 = I, T_1, ..., T_n``, shape (N, n+1, 4, 4)."""
        A = self._link_transforms(Q)
        F = np.empty((Q.shape[0], self.n + 1, 4, 4))
        F[:, 0] = np.eye(4)
        for i in range(self.n):  # loop over links only; batched over N
            F[:, i + 1] = F[:, i] @ A[:, i]
        return F

    def _axes(self, Q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Joint axes z (N, n, 3), axis points o (N, n, 3), end position p (N, 3)."""
        F = self._frames(Q)
        Fj = F[:, :-1] if self.convention == "standard" else F[:, 1:]
        return Fj[..., :3, 2], Fj[..., :3, 3], F[:, -1, :3, 3]

    # --------------------------------------------------------------- kinematics
    def fk(self, q: ArrayLike) -> FloatArray:
        """Forward kinematics (batched over N, no Python loop over N).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)

        Returns
        -------
        ndarray, shape (4, 4) or (N, 4, 4) -- base-to-end homogeneous transform(s)
        """
        Q, single = self._q(q)
        T = self._frames(Q)[:, -1]
        return T[0] if single else T

    def jacobian(self, q: ArrayLike) -> FloatArray:
        """Geometric Jacobian in the base frame, rows ``[v; omega]``.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)

        Returns
        -------
        ndarray, shape (6, n) or (N, 6, n)
        """
        Q, single = self._q(q)
        z, o, p = self._axes(Q)
        J = np.concatenate([np.cross(z, p[:, None, :] - o), z], axis=-1).transpose(0, 2, 1)
        return J[0] if single else J

    def jacobian_dot(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """Time derivative of :meth:`jacobian` along joint velocity ``qd`` (analytic).

        Uses ``dz_i/dt = w_i x z_i``, ``do_i/dt = sum_{j<i} qd_j z_j x (o_i - o_j)`` with
        ``w_i = sum_{j<i} qd_j z_j`` (axis ``i`` is moved only by joints before it, in
        both conventions) and ``dp/dt = J_v qd``.

        Parameters
        ----------
        q, qd : array_like, shape (n,) or (N, n)

        Returns
        -------
        ndarray, shape (6, n) or (N, 6, n)
        """
        Q, single = self._q(q)
        QD = self._qd(qd, Q)
        z, o, p = self._axes(Q)
        wz = QD[..., None] * z  # (N, n, 3): qd_j z_j
        w = np.cumsum(wz, axis=1) - wz  # exclusive prefix sum: sum over j < i
        lower = np.tril(np.ones((self.n, self.n), dtype=bool), k=-1)[None, :, :, None]
        rel = o[:, :, None, :] - o[:, None, :, :]  # (N, i, j, 3): o_i - o_j
        odot = np.sum(np.where(lower, np.cross(wz[:, None, :, :], rel), 0.0), axis=2)
        pdot = np.sum(np.cross(wz, p[:, None, :] - o), axis=1)  # = J_v qd
        zdot = np.cross(w, z)
        Jv_dot = np.cross(zdot, p[:, None, :] - o) + np.cross(z, pdot[:, None, :] - odot)
        Jd = np.concatenate([Jv_dot, zdot], axis=-1).transpose(0, 2, 1)
        return Jd[0] if single else Jd

    # ----------------------------------------------------------------------- IK
    def ik(
        self, T_target: ArrayLike, q0: ArrayLike, *, tol: float = 1e-12, max_iter: int = 300,
        lambda0: float = 1e-2, max_step: float = 0.5,
    ) -> IKResult:
        """Numeric IK by Levenberg--Marquardt with joint-limit projection.

        Minimises ``|e|^2`` with ``e`` = :func:`pose_error` (position [m] and rotation
        vector [rad], unweighted). Each step solves ``(J_f^T J_f + lam I) dq_f = J_f^T e``
        on the joints not blocked at a limit, caps ``max|dq| <= max_step``, projects onto
        ``qlim``, and is accepted only if the error decreases (then ``lam /= 10``; else
        ``lam *= 10``). Steps get a geodesic-acceleration correction (second directional
        derivative of the pose error by a forward difference along the step).
        Deterministic: no random restarts.

        Parameters
        ----------
        T_target : array_like, shape (4, 4)
        q0 : array_like, shape (n,)
            Initial guess; projected onto the limits first.
        tol, max_iter, lambda0 : float, int, float
            Success threshold on the pose-error norm; iteration cap; initial damping.
        max_step : float
            Largest joint change per iteration [rad] (keeps the solver on q0's branch).

        Returns
        -------
        IKResult
        """
        T_target = _check_pose(T_target, "T_target")
        Q0, single = self._q(q0, "q0")
        if not single:
            raise ValueError(f"q0 must have shape ({self.n},), got {np.shape(q0)}")
        lo, hi = self.qlim[:, 0], self.qlim[:, 1]
        q = np.clip(Q0[0], lo, hi)
        e = pose_error(self.fk(q), T_target)
        E, lam, it, msg = e @ e, lambda0, 0, "max_iter reached"
        while it < max_iter:
            if np.sqrt(E) <= tol:
                msg = "converged"
                break
            it += 1
            J, free = self.jacobian(q), np.ones(self.n, dtype=bool)
            for _ in range(self.n):  # Why: active set so limit-blocked joints don't freeze others
                Jf = J[:, free]
                H = Jf.T @ Jf + lam * np.eye(Jf.shape[1])
                dq = np.zeros(self.n)
                dq[free] = np.linalg.solve(H, Jf.T @ e)
                blocked = ((q <= lo) & (dq < 0)) | ((q >= hi) & (dq > 0))
                if not blocked.any() or not (free & ~blocked).any():
                    break
                free &= ~blocked
            # Why: near singularities the residual sits in a curved valley where plain LM
            # crawls linearly; a geodesic-acceleration correction (Transtrum & Sethna 2012)
            # from one extra FK restores fast convergence.
            h = 0.1
            f_vv = (2.0 / h) * ((e - pose_error(self.fk(q + h * dq), T_target)) / h - J @ dq)
            acc = np.zeros(self.n)
            acc[free] = -np.linalg.solve(H, Jf.T @ f_vv)
            if np.linalg.norm(acc) <= 0.75 * np.linalg.norm(dq):
                dq = dq + 0.5 * acc
            dq *= min(1.0, max_step / max(np.abs(dq).max(), 1e-300))
            q_new = np.clip(q + dq, lo, hi)
            e_new = pose_error(self.fk(q_new), T_target)
            if e_new @ e_new < E:
                q, e, E = q_new, e_new, e_new @ e_new
                lam = max(lam / 10.0, 1e-15)
            else:
                lam *= 10.0
                if lam > 1e12:
                    msg = "stalled (no decrease; local minimum, limit or singularity)"
                    break
        success = bool(np.sqrt(E) <= tol)
        q.flags.writeable = False
        return IKResult(
            q, success, it, float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:])),
            "converged" if success else msg,
        )

    def ik_path(
        self, T_targets: ArrayLike, q0: ArrayLike, *, max_joint_step: float = 0.2, **ik_kwargs
    ) -> IKPathResult:
        """IK along a dense pose path, warm-starting each point from the previous solution.

        Why warm starts: with small steps between targets the local solver stays on the
        branch chosen by ``q0`` (continuity); ``max_joint_step`` detects when it does not.

        Parameters
        ----------
        T_targets : array_like, shape (N, 4, 4)
        q0 : array_like, shape (n,)
            Guess for the first point; selects the IK branch.
        max_joint_step : float
            Largest allowed ``max|q[k+1] - q[k]|`` [rad]; exceeding it (branch jump or too
            coarse a path) marks the result unsuccessful.
        **ik_kwargs : forwarded to :meth:`ik`.

        Returns
        -------
        IKPathResult
        """
        Ts = _check_pose(T_targets, "T_targets", batch=True)
        q = np.asarray(q0, dtype=float)
        out = np.empty((Ts.shape[0], self.n))
        pos, rot, failed = np.empty(Ts.shape[0]), np.empty(Ts.shape[0]), []
        for k, T in enumerate(Ts):
            r = self.ik(T, q, **ik_kwargs)
            out[k], pos[k], rot[k], q = r.q, r.pos_error, r.rot_error, r.q
            if not r.success:
                failed.append(k)
        step = float(np.abs(np.diff(out, axis=0)).max()) if len(out) > 1 else 0.0
        msgs = []
        if failed:
            msgs.append(f"IK failed at {len(failed)} point(s), first index {failed[0]}")
        if step > max_joint_step:
            msgs.append(f"joint jump {step:.3g} rad > max_joint_step={max_joint_step}")
        out.flags.writeable = False
        return IKPathResult(
            out, not msgs, pos, rot, float(pos.max()), float(rot.max()), step,
            "; ".join(msgs) or "ok",
        )

    # ----------------------------------------------------------- rate mapping
    def _square_jacobian(self, Q: FloatArray, cond_max: float) -> FloatArray:
        if self.n != 6:
            raise ValueError(f"rate mapping needs a square 6x6 Jacobian; chain has n={self.n}")
        J = self.jacobian(Q)
        cond = np.linalg.cond(J)
        if np.any(~(cond <= cond_max)):  # Why: also catches cond = inf/NaN
            raise ValueError(
                f"Jacobian near singularity: cond(J)={np.max(cond):.3g} > cond_max={cond_max:.3g}"
            )
        return J

    def _twist(self, x: ArrayLike, name: str, N: int) -> FloatArray:
        X = _finite(x, name)
        if X.shape[-1:] != (6,) or X.ndim > 2 or (X.ndim == 2 and X.shape[0] != N):
            raise ValueError(f"{name} must have shape (6,) or ({N}, 6) matching q, got {X.shape}")
        return np.broadcast_to(X, (N, 6))

    def joint_rates(self, q: ArrayLike, xdot: ArrayLike, *, cond_max: float = 1e6) -> FloatArray:
        """Joint velocities ``qd = J^-1 xdot`` for a nonsingular 6x6 Jacobian.

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
        xdot : array_like, shape (6,) or (N, 6)
            End-effector twist ``[v; omega]`` in the base frame.
        cond_max : float
            Raise ``ValueError`` if ``cond(J)`` (2-norm) exceeds this.

        Returns
        -------
        ndarray, shape (6,) or (N, 6)
        """
        Q, single = self._q(q)
        J = self._square_jacobian(Q, cond_max)
        qd = _solve(J, self._twist(xdot, "xdot", Q.shape[0]))
        return qd[0] if single else qd

    def joint_accelerations(
        self, q: ArrayLike, qd: ArrayLike | None, xdot: ArrayLike, xddot: ArrayLike, *,
        cond_max: float = 1e6, consistency_tol: float = 1e-6,
    ) -> FloatArray:
        """Joint accelerations ``qdd = J^-1 (xddot - Jdot qd)``.

        ``Jdot qd`` uses the analytic :meth:`jacobian_dot` (no finite differences).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
        qd : array_like, shape like q, or None
            Joint velocities; ``None`` computes them as :meth:`joint_rates` ``(q, xdot)``.
            If given, ``J qd`` must equal ``xdot`` within ``consistency_tol * (1 + |xdot|)``.
        xdot, xddot : array_like, shape (6,) or (N, 6)
            End-effector twist and its time derivative (base frame).
        cond_max : float
            As in :meth:`joint_rates`.

        Returns
        -------
        ndarray, shape (6,) or (N, 6)
        """
        Q, single = self._q(q)
        J = self._square_jacobian(Q, cond_max)
        N = Q.shape[0]
        Xd, Xdd = self._twist(xdot, "xdot", N), self._twist(xddot, "xddot", N)
        if qd is None:
            QD = _solve(J, Xd)
        else:
            QD = self._qd(qd, Q)
            resid = np.linalg.norm(np.einsum("kij,kj->ki", J, QD) - Xd, axis=-1)
            if np.any(resid > consistency_tol * (1.0 + np.linalg.norm(Xd, axis=-1))):
                raise ValueError(f"qd inconsistent with xdot: |J qd - xdot| = {resid.max():.3g}")
        rhs = Xdd - np.einsum("kij,kj->ki", self.jacobian_dot(Q, QD), QD)
        qdd = _solve(J, rhs)
        return qdd[0] if single else qdd
