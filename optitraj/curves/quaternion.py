"""Unit quaternions for orientation planning (paper 004 §3.2).

Convention: ``q = [w, x, y, z]`` (scalar first), Hamilton product, active rotations; a
quaternion maps body vectors to world vectors. Angular velocities are expressed in the WORLD
frame: ``omega = 2 vec(q_dot ⊗ conj(q))``, so turning ``q`` by angle ``phi`` about a world
axis ``z`` is ``exp(phi z / 2) ⊗ q``. Every function is vectorized over leading axes
(shape ``(..., 4)`` for quaternions, ``(..., 3)`` for vectors).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_EPS = 1e-12


@dataclass(frozen=True)
class NormalizedQuaternion:
    """A quaternion made unit (and, optionally, put in a hemisphere) with what was changed.

    Attributes
    ----------
    q : array, shape (4,)
    input_norm : float
        Norm of the quaternion as given (1 for a unit input).
    flipped : bool
        True when ``-q`` was taken to stay on the short way from a reference.
    """

    q: np.ndarray
    input_norm: float
    flipped: bool = False

    def notes(self, name: str) -> list[str]:
        out = []
        if abs(self.input_norm - 1.0) > 1e-9:
            out.append(f"{name}: quaternion of norm {self.input_norm:.6g} normalized")
        if self.flipped:
            out.append(f"{name}: sign flipped (-q) to take the short way (same orientation)")
        return out


def normalize(q) -> np.ndarray:
    """Unit quaternion(s), shape (..., 4). Raises ``ValueError`` on zero/non-finite input."""
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(q)) or np.any(n < _EPS):
        raise ValueError("quaternion must be finite and non-zero")
    return q / n


def checked(q, reference=None) -> NormalizedQuaternion:
    """Normalize ``q`` (4,) and flip it into the hemisphere of ``reference`` if given."""
    q = np.asarray(q, dtype=float)
    norm = float(np.linalg.norm(q)) if np.all(np.isfinite(q)) else float("nan")
    u = normalize(q)
    flipped = False
    if reference is not None and float(np.dot(u, reference)) < 0.0:
        u, flipped = -u, True
    return NormalizedQuaternion(u, norm, flipped)


def mul(p, q) -> np.ndarray:
    """Hamilton product ``p ⊗ q``, shapes broadcast over (..., 4)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack([pw * qw - px * qx - py * qy - pz * qz,
                     pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx,
                     pw * qz + px * qy - py * qx + pz * qw], axis=-1)


def conj(q) -> np.ndarray:
    """Conjugate (= inverse for unit quaternions), shape (..., 4)."""
    q = np.asarray(q, float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def exp_map(v) -> np.ndarray:
    """Quaternion ``exp(v)`` of a pure vector ``v`` (..., 3): rotation by ``2|v|`` about ``v``."""
    v = np.asarray(v, float)
    a = np.linalg.norm(v, axis=-1, keepdims=True)
    # Why sinc: exact and smooth at a = 0 (np.sinc(x) = sin(pi x)/(pi x))
    s = np.sinc(a / np.pi)
    return np.concatenate([np.cos(a), s * v], axis=-1)


def log_map(q) -> np.ndarray:
    """Vector ``log(q)`` (..., 3) of a unit quaternion, on the short way (|log| <= pi/2)."""
    q = np.asarray(q, float)
    q = np.where(q[..., :1] < 0, -q, q)
    w = np.clip(q[..., :1], -1.0, 1.0)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    a = np.arctan2(s, w)
    fac = np.where(s > 1e-15, a / np.where(s > 1e-15, s, 1.0), 1.0)
    return fac * v


def from_rotvec(r) -> np.ndarray:
    """Quaternion of the rotation vector ``r`` (..., 3) (axis times angle)."""
    return exp_map(0.5 * np.asarray(r, float))


def to_rotvec(q) -> np.ndarray:
    """Rotation vector (..., 3) of a unit quaternion (angle in [0, pi])."""
    return 2.0 * log_map(q)


def slerp(p, q, t) -> np.ndarray:
    """Spherical linear interpolation ``p (p^-1 q)^t`` along the short way; t broadcasts."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    t = np.asarray(t, float)[..., None]
    d = np.sum(p * q, axis=-1, keepdims=True)
    q = np.where(d < 0, -q, q)
    d = np.abs(d)
    theta = np.arccos(np.clip(d, -1.0, 1.0))
    st = np.sin(theta)
    small = st < 1e-9
    # Why the linear branch: sin(theta) -> 0 makes the slerp weights 0/0; nlerp is exact there
    a = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) / np.where(small, 1.0, st))
    b = np.where(small, t, np.sin(t * theta) / np.where(small, 1.0, st))
    out = a * p + b * q
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def from_rpy(rpy) -> np.ndarray:
    """Quaternion of roll-pitch-yaw ``R = Rz(yaw) Ry(pitch) Rx(roll)``; rpy (..., 3) in rad."""
    rpy = np.asarray(rpy, float)
    ex = np.array([1.0, 0, 0])
    ey = np.array([0, 1.0, 0])
    ez = np.array([0, 0, 1.0])
    qx = from_rotvec(rpy[..., :1] * ex)
    qy = from_rotvec(rpy[..., 1:2] * ey)
    qz = from_rotvec(rpy[..., 2:3] * ez)
    return mul(qz, mul(qy, qx))


def to_matrix(q) -> np.ndarray:
    """Rotation matrix (..., 3, 3) of a unit quaternion."""
    w, x, y, z = np.moveaxis(normalize(q), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def angle_between(p, q) -> np.ndarray:
    """Rotation angle (rad, in [0, pi]) of ``p^-1 q``."""
    d = np.abs(np.sum(np.asarray(p, float) * np.asarray(q, float), axis=-1))
    return 2.0 * np.arccos(np.clip(d, -1.0, 1.0))
