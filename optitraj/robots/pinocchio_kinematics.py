"""Forward and inverse kinematics of a URDF robot through Pinocchio (the same reduced model as
its dynamics, :class:`.pinocchio_dynamics.PinocchioDynamics`).

- :meth:`PinocchioKinematics.pose`: the 4x4 pose of the end-effector frame (any frame of the
  URDF: a link, or a fixed joint such as Panda's ``panda_hand``) in the URDF's root frame.
- :meth:`PinocchioKinematics.ik`: damped least squares on the frame's 6-D error
  ``log6(oMf^-1 oMdes)`` (Pinocchio's own IK recipe: ``J = -Jlog6(iMd^-1) J_frame``, step
  ``v = -J^T (J J^T + lambda I)^-1 e``), seeded by the caller (a path seeds each pose from the
  previous solution, so the branch is kept), clamped to the joints' position limits. It stops
  when the position error is <= ``tol_m`` and the orientation error <= ``tol_rad``, or after
  ``max_iter`` steps (a pose out of reach: ``success`` false with the errors left).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .pinocchio_dynamics import PinocchioDynamics, RobotModelError, _import_pinocchio
from .rnea_kernel import frame_positions


@dataclass(frozen=True)
class IkResult:
    q: np.ndarray
    success: bool
    position_error_m: float
    orientation_error_rad: float
    iterations: int


class PinocchioKinematics:
    """Kinematics of the chosen joints of a URDF robot (``q``: one angle or length per joint).

    Parameters
    ----------
    dynamics : PinocchioDynamics
        The reduced model (the locked joints are held where the dynamics holds them).
    frame : str, optional
        The end-effector frame (default: the child link of the last chosen joint).
    lower, upper : arrays (n,), optional
        Position limits (NaN or inf: none) the IK keeps the joints within.
    """

    def __init__(self, dynamics: PinocchioDynamics, frame: str | None = None,
                 lower=None, upper=None) -> None:
        pin = _import_pinocchio()
        self._pin, self.model = pin, dynamics.model
        self.data = self.model.createData()
        self._dyn = dynamics
        if frame is None:
            last = self.model.njoints - 1
            kids = [f for f in self.model.frames if f.parentJoint == last and f.type == pin.FrameType.BODY]
            frame = kids[0].name if kids else self.model.frames[-1].name
        if not self.model.existFrame(frame):
            names = [f.name for f in self.model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT)]
            raise RobotModelError(f"the robot has no frame {frame!r}; its frames: {', '.join(names[1:])}",
                                  "from_poses.frame")
        self.frame, self.fid = frame, self.model.getFrameId(frame)
        n = dynamics.n
        lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, float)
        hi = np.full(n, np.inf) if upper is None else np.asarray(upper, float)
        self.lower, self.upper = np.where(np.isnan(lo), -np.inf, lo), np.where(np.isnan(hi), np.inf, hi)

    def _angles(self, qc: np.ndarray) -> np.ndarray:
        """One angle or length per joint from a Pinocchio configuration."""
        out = np.empty(self._dyn.n)
        for k, i in enumerate(range(1, self.model.njoints)):
            iq = self.model.joints[i].idx_q
            out[k] = (np.arctan2(qc[iq + 1], qc[iq]) if self.model.joints[i].nq == 2 else qc[iq])
        return out

    def pose(self, q) -> np.ndarray:
        """4x4 pose of the frame at ``q`` (n,) [m, rad]."""
        qc = self._dyn._config(np.atleast_2d(np.asarray(q, float)))[0]
        self._pin.framesForwardKinematics(self.model, self.data, qc)
        return np.array(self.data.oMf[self.fid].homogeneous)

    def positions(self, q) -> np.ndarray:
        """Frame positions (N, 3) at configurations ``q`` (N, n): compiled forward kinematics
        (:func:`optitraj.robots.rnea_kernel.frame_positions`) where the model's joints allow
        it, else Pinocchio's ``framesForwardKinematics`` sample by sample (the oracle)."""
        q = np.atleast_2d(np.asarray(q, float))
        chain = self._dyn._compiled_chain()
        if chain is not None:
            f = self.model.frames[self.fid]
            return frame_positions(chain, int(f.parentJoint) - 1, f.placement.rotation,
                                   f.placement.translation, q)
        qc = self._dyn._config(q)
        out = np.empty((qc.shape[0], 3))
        for k in range(qc.shape[0]):
            self._pin.framesForwardKinematics(self.model, self.data, qc[k])
            out[k] = self.data.oMf[self.fid].translation
        return out

    def ik(self, target: np.ndarray, seed, *, tol_m: float = 1e-9, tol_rad: float = 1e-9,
           max_iter: int = 400, damping: float = 1e-6) -> IkResult:
        """Joint values placing the frame at the 4x4 pose ``target``, from ``seed`` (n,)."""
        pin = self._pin
        want = pin.SE3(np.asarray(target, float)[:3, :3], np.asarray(target, float)[:3, 3])
        q = np.clip(np.asarray(seed, float).copy(), self.lower, self.upper)
        e_p = e_r = np.inf
        for it in range(max_iter + 1):
            qc = self._dyn._config(q[None])[0]
            pin.framesForwardKinematics(self.model, self.data, qc)
            iMd = self.data.oMf[self.fid].actInv(want)
            err = pin.log6(iMd).vector
            e_p = float(np.linalg.norm(want.translation - self.data.oMf[self.fid].translation))
            e_r = float(np.linalg.norm(err[3:]))
            if (e_p <= tol_m and e_r <= tol_rad) or it == max_iter:
                break
            pin.computeJointJacobians(self.model, self.data, qc)
            J = pin.getFrameJacobian(self.model, self.data, self.fid, pin.ReferenceFrame.LOCAL)
            J = -pin.Jlog6(iMd.inverse()) @ J
            lam = damping + 1e-3 * min(float(err @ err), 1.0)  # (more damping far from the pose)
            v = -J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), err)
            q = np.clip(q + v, self.lower, self.upper)
        ok = e_p <= tol_m and e_r <= tol_rad
        return IkResult(q, ok, e_p, e_r, it)
