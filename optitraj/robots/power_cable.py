"""Rigid-body model of one power-cable-robot manipulator (paper 000): joints (theta, d1, d2).

The paper gives the joint structure of manipulator 1 (a rotation ``theta1`` and two
prismatic joints ``d1``, ``d2``; eq. 14) and the dynamic form ``M(x) xdd + C(x, xd) xd + G(x)
= tau`` (eq. 21), but no masses, lengths or inertias. The model below is OURS (documented in
docs/reproduction/000_mixing.md): a planar R-P-P arm in a vertical plane.

Geometry (base frame: x horizontal, y up, gravity ``-g y``)::

    r = (cos theta, sin theta)   arm (boom) direction, theta = elevation above horizontal
    n = (-sin theta, cos theta)  in-plane normal to the arm

* body 1, boom: mass ``m1``, centre of mass at ``c1 r``, inertia ``I1`` about it;
* body 2, telescopic slider (joint ``d1`` slides along ``r``): ``m2`` at ``(c2 + d1) r``, ``I2``;
* body 3, clamp slider (joint ``d2`` slides along ``n``) carrying the payload (clamp,
  fitting; a point mass ``payload`` at the slider's centre of mass): ``m3 + payload`` at
  ``(c3 + d1) r + (h3 + d2) n``, ``I3``.

With ``a2 = c2 + d1``, ``a3 = c3 + d1``, ``b3 = h3 + d2``, ``m = m3 + payload``,
``A = m2 a2 + m a3``, ``B = m b3``, Lagrange's equations give::

    M = [[I1 + m1 c1^2 + I2 + m2 a2^2 + I3 + m (a3^2 + b3^2),  -m b3,  m a3],
         [-m b3,                                              m2 + m,  0   ],
         [m a3,                                               0,       m   ]]
    C qd = [2 thd (A d1d + B d2d),  -A thd^2 - 2 m thd d2d,  -B thd^2 + 2 m thd d1d]
    G    = g [(m1 c1 + A) cos th - B sin th,  (m2 + m) sin th,  m cos th]

Units: rad, m, kg, N m / N. Tests: tests/test_mixing_model.py (M against a finite-difference
kinetic-energy Hessian, C qd against Lagrange's equations by finite differences, energy balance
``tau . qd = d/dt (T + V)`` along a simulated motion).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np

from ..control.models import RigidBody


@dataclass(frozen=True)
class PowerCableArmParams:
    """Parameters of the (theta, d1, d2) manipulator (SI). Our choice; the paper gives none.

    A ~15 kg live-line arm: a 0.5 m boom, a telescopic stage and a clamp stage with a 2 kg
    payload (clamp + fitting). Viscous friction ``viscous`` (N m s/rad, N s/m) defaults to 0
    (paper 000's eq. 21 has no friction term).
    """

    m1: float = 8.0       # boom mass (kg)
    c1: float = 0.25      # boom centre of mass from the theta axis (m)
    I1: float = 0.17      # boom inertia about its centre of mass (kg m^2), ~ m1 (0.5 m)^2 / 12
    m2: float = 4.0       # telescopic slider mass (kg)
    c2: float = 0.35      # its centre of mass along the arm at d1 = 0 (m)
    I2: float = 0.05      # (kg m^2)
    m3: float = 3.0       # clamp slider mass (kg)
    c3: float = 0.55      # its centre of mass along the arm at d1 = 0 (m)
    h3: float = 0.05      # its offset normal to the arm at d2 = 0 (m)
    I3: float = 0.02      # (kg m^2)
    payload: float = 2.0  # point mass at the clamp (kg)
    g: float = 9.81       # gravity (m/s^2), acting along -y
    viscous: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            v = np.asarray(getattr(self, f.name), float)
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{f.name} must be finite")
            if f.name not in ("h3",) and np.any(v < 0):
                raise ValueError(f"{f.name} must be >= 0")

    def with_payload_factor(self, factor: float) -> "PowerCableArmParams":
        """The same arm with ``payload * factor`` (e.g. 1.2 for +20 %)."""
        if not (np.isfinite(factor) and factor >= 0):
            raise ValueError("payload factor must be a finite number >= 0")
        return replace(self, payload=self.payload * float(factor))


@dataclass(frozen=True)
class PowerCableArm(RigidBody):
    """Joint-space dynamics of the (theta, d1, d2) arm; see the module docstring."""

    params: PowerCableArmParams = field(default_factory=PowerCableArmParams)
    n: int = 3
    joint_names: tuple[str, str, str] = ("theta1", "d1", "d2")

    def _terms(self, q):
        p = self.params
        th, d1, d2 = np.asarray(q, float)
        m = p.m3 + p.payload
        a2, a3, b3 = p.c2 + d1, p.c3 + d1, p.h3 + d2
        return p, m, th, a2, a3, b3, p.m2 * a2 + m * a3, m * b3

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (3, 3), symmetric positive definite."""
        p, m, _, a2, a3, b3, _, _ = self._terms(q)
        m11 = p.I1 + p.m1 * p.c1 ** 2 + p.I2 + p.m2 * a2 ** 2 + p.I3 + m * (a3 ** 2 + b3 ** 2)
        return np.array([[m11, -m * b3, m * a3],
                         [-m * b3, p.m2 + m, 0.0],
                         [m * a3, 0.0, m]])

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, qd) qd, shape (3,)."""
        _, m, _, _, _, _, A, B = self._terms(q)
        w, v1, v2 = np.asarray(qd, float)
        return np.array([2.0 * w * (A * v1 + B * v2),
                         -A * w ** 2 - 2.0 * m * w * v2,
                         -B * w ** 2 + 2.0 * m * w * v1])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q) = dV/dq, shape (3,)."""
        p, m, th, _, _, _, A, B = self._terms(q)
        c, s = np.cos(th), np.sin(th)
        return p.g * np.array([(p.m1 * p.c1 + A) * c - B * s, (p.m2 + m) * s, m * c])

    def friction(self, qd: np.ndarray) -> np.ndarray:
        return np.asarray(self.params.viscous, float) * np.asarray(qd, float)

    def potential_energy(self, q: np.ndarray) -> float:
        """V(q) = g * sum m_i y_i in J (zero at theta = 0 with the offsets at the axis)."""
        p, m, th, a2, a3, b3, _, _ = self._terms(q)
        c, s = np.cos(th), np.sin(th)
        return float(p.g * (p.m1 * p.c1 * s + p.m2 * a2 * s + m * (a3 * s + b3 * c)))

    def body_points(self, q: np.ndarray) -> np.ndarray:
        """Centres of mass of the three bodies in the base frame, shape (3, 2) (for oracles)."""
        p, _, th, a2, a3, b3, _, _ = self._terms(q)
        r = np.array([np.cos(th), np.sin(th)])
        nn = np.array([-np.sin(th), np.cos(th)])
        return np.array([p.c1 * r, a2 * r, a3 * r + b3 * nn])

    def with_payload_factor(self, factor: float) -> "PowerCableArm":
        """A copy whose payload is scaled by ``factor`` (the mismatch study's true plant)."""
        return replace(self, params=self.params.with_payload_factor(factor))
