"""Pose arithmetic and inverse-kinematics results shared by the serial-chain models: rotation
vectors, 6-D pose errors, input checks (numpy only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def _finite(x: ArrayLike, name: str) -> FloatArray:
    arr = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def rotvec_from_matrix(R: ArrayLike) -> FloatArray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a (3, 3) rotation; shape (3,)."""
    R = np.asarray(R, dtype=float)
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s, c = np.linalg.norm(w), 0.5 * (np.trace(R) - 1.0)
    theta = np.arctan2(s, c)  # Why: atan2 is accurate at both 0 and pi, arccos is not.
    if s > 1e-6 or c > 0.0:
        return w * (theta / s if s > 1e-300 else 1.0)
    # Near pi: (R + I)/2 ~= k k^T; take its best-conditioned column as the axis.
    B = 0.5 * (R + np.eye(3))
    k = B[:, int(np.argmax(np.diag(B)))]
    k = k / np.linalg.norm(k)
    if k @ w < 0.0:
        k = -k
    return theta * k


def _solve(J: FloatArray, x: FloatArray) -> FloatArray:
    """Batched ``J^-1 x`` for J (N, 6, 6), x (N, 6)."""
    return np.linalg.solve(J, x[..., None])[..., 0]


def pose_error(T: FloatArray, T_target: FloatArray) -> FloatArray:
    """6-D pose error ``[p_t - p; rotvec(R_t R^T)]`` in the base frame, shape (6,)."""
    return np.concatenate(
        [T_target[:3, 3] - T[:3, 3], rotvec_from_matrix(T_target[:3, :3] @ T[:3, :3].T)]
    )


def _check_pose(T: ArrayLike, name: str, batch: bool = False) -> FloatArray:
    T = _finite(T, name)
    if T.shape[-2:] != (4, 4) or T.ndim != (3 if batch else 2):
        want = "(N, 4, 4)" if batch else "(4, 4)"
        raise ValueError(f"{name} must have shape {want}, got {T.shape}")
    R = T[..., :3, :3]
    orth = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()
    if orth > 1e-9 or np.any(np.linalg.det(R) <= 0.0):
        raise ValueError(f"{name} rotation part is not a proper rotation (|R^T R - I|={orth:.2e})")
    if np.abs(T[..., 3, :] - [0.0, 0.0, 0.0, 1.0]).max() > 1e-12:
        raise ValueError(f"{name} last row must be [0, 0, 0, 1]")
    return T


@dataclass(frozen=True, eq=False)
class IKResult:
    """Outcome of :meth:`DHChain.ik`.

    Attributes: ``q`` (n,) final joints (always within limits), ``success`` (pose-error
    norm <= tol), ``iterations``, ``pos_error`` [m] and ``rot_error`` [rad] (norms of the
    two halves of the pose error), ``message``.
    """

    q: FloatArray
    success: bool
    iterations: int
    pos_error: float
    rot_error: float
    message: str


@dataclass(frozen=True, eq=False)
class IKPathResult:
    """Outcome of :meth:`DHChain.ik_path`: ``q`` (N, n), per-point errors (N,), worst
    errors, the largest joint change between consecutive points, ``success`` and
    ``message``."""

    q: FloatArray
    success: bool
    pos_error: FloatArray
    rot_error: FloatArray
    max_pos_error: float
    max_rot_error: float
    max_joint_step: float
    message: str
