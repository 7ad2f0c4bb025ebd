"""Unit quaternions for orientation planning (paper 004 §3.2).

Convention: ``q = [w, x, y, z]`` (scalar first), Hamilton product, active rotations; a
quaternion maps body vectors to world vectors. Angular velocities are expressed in the WORLD
frame: ``omega = 2 vec(q_dot ⊗ conj(q))``, so turning ``q`` by angle ``phi`` about a world
axis ``z`` is ``from_rotvec(phi z) ⊗ q``. Every function is vectorized over leading axes
(shape ``(..., 4)`` for quaternions, ``(..., 3)`` for vectors).

Rotation vectors, roll-pitch-yaw, matrices and angles are :class:`scipy.spatial.transform.Rotation`,
which stores quaternions scalar LAST ``[x, y, z, w]``; this module converts at the boundary
(:func:`_rot`, :func:`_quat`) so the rest of the package, the specs and the CSV outputs keep
``[w, x, y, z]``. Signs are kept as scipy computes them (no canonical ``w >= 0``), which are the
signs of the half-angle formulas, so hemisphere choices made by the callers survive. The
Hamilton product and slerp stay in numpy (see their notes: speed in the Bezier inner loop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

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


def _rot(q) -> Rotation:
    """Rotation(s) of ``[w, x, y, z]`` quaternion(s) of shape (..., 4), flattened to (N, 4)."""
    q = np.asarray(q, dtype=float)
    return Rotation.from_quat(q.reshape(-1, 4)[:, [1, 2, 3, 0]])


def _quat(r: Rotation, shape: tuple[int, ...]) -> np.ndarray:
    """``[w, x, y, z]`` quaternions of ``r``, reshaped to ``shape + (4,)``."""
    return r.as_quat()[:, [3, 0, 1, 2]].reshape(*shape, 4)


def mul(p, q) -> np.ndarray:
    """Hamilton product ``p ⊗ q``, shapes broadcast over (..., 4).

    Why not ``Rotation.__mul__``: this is the product of arbitrary quaternions (the angular
    rate ``2 vec(dq ⊗ q*)`` multiplies a non-unit derivative, which a ``Rotation`` would
    normalize), and it sits in the inner loop of the spherical Bezier; scipy's composition
    measured 6x slower (537 vs 93 us for 500 pairs, scipy 1.17). Checked against
    ``Rotation`` composition in tests/test_quaternion.py.
    """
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


def from_rotvec(r) -> np.ndarray:
    """Quaternion of the rotation vector ``r`` (..., 3) (axis times angle), ``w = cos(|r|/2)``."""
    r = np.asarray(r, float)
    return _quat(Rotation.from_rotvec(r.reshape(-1, 3)), r.shape[:-1])


def to_rotvec(q) -> np.ndarray:
    """Rotation vector (..., 3) of a unit quaternion (angle in [0, pi], the short way)."""
    q = np.asarray(q, float)
    return _rot(q).as_rotvec().reshape(*q.shape[:-1], 3)


def slerp(p, q, t) -> np.ndarray:
    """Spherical linear interpolation ``p (p^-1 q)^t`` along the short way; t broadcasts.

    The result is in the hemisphere of ``p`` (``p = slerp(p, q, 0)``, ``±q = slerp(p, q, 1)``).
    Why not ``scipy.spatial.transform.Slerp``: it interpolates one sequence of key rotations,
    while de Casteljau needs a different pair ``(p_i, q_i)`` for every sample; the same
    geodesic through ``Rotation`` (``p * from_rotvec(t rotvec(p^-1 q))``) agreed to 4e-16 but
    made solving problems/lightweight_arm_bezier.yaml 1.5x slower (9.7 s vs 5.2-7.6 s, medians
    on a shared machine). Checked against ``Slerp`` in tests/test_quaternion.py.
    """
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
    return _quat(Rotation.from_euler("ZYX", rpy.reshape(-1, 3)[:, ::-1]), rpy.shape[:-1])


def to_matrix(q) -> np.ndarray:
    """Rotation matrix (..., 3, 3) of a unit quaternion."""
    q = normalize(q)
    return _rot(q).as_matrix().reshape(*q.shape[:-1], 3, 3)


def angle_between(p, q) -> np.ndarray:
    """Rotation angle (rad, in [0, pi]) of ``p^-1 q``."""
    p, q = np.broadcast_arrays(np.asarray(p, float), np.asarray(q, float))
    return (_rot(p).inv() * _rot(q)).magnitude().reshape(p.shape[:-1])[()]
