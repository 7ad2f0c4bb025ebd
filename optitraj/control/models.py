"""Rigid-body joint-space dynamics behind one small interface.

Every model used by :func:`optitraj.control.simulate` (the "true" plant) or by a model-based
controller (its belief about the plant) provides

    M(q) qdd + c(q, qd) + g(q) + f(qd) = tau

with ``M`` the (n, n) joint-space inertia matrix, ``c = C(q, qd) qd`` the Coriolis/centrifugal
torques, ``g`` the gravity torques and ``f`` the friction torques (all shape (n,)). The
direct dynamic model (DDM) solves this for ``qdd``; the inverse dynamic model (IDM) evaluates
``tau``. Implement the four terms (subclass :class:`RigidBody`) and both models come for free.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class RigidBodyModel(Protocol):
    """What the simulator and the model-based controllers need from a robot model."""

    n: int

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (n, n), symmetric positive definite."""

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, qd) qd, shape (n,)."""

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q), shape (n,)."""

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """Friction torque opposing the motion, shape (n,)."""


class RigidBody:
    """Base class adding the IDM, DDM and energy to the four terms of :class:`RigidBodyModel`.

    Subclasses set ``n`` and implement :meth:`mass_matrix` and :meth:`coriolis`; gravity and
    friction default to zero.
    """

    n: int = 0

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return np.zeros(self.n)

    def friction(self, qd: np.ndarray) -> np.ndarray:
        return np.zeros(self.n)

    # -- derived models -----------------------------------------------------------------
    def nonlinear_torque(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """``c(q, qd) + g(q) + f(qd)``, shape (n,): everything but the inertial term."""
        return nonlinear_torque(self, q, qd)

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """IDM: torque (n,) for state ``q, qd`` (n,) and acceleration ``qdd`` (n,)."""
        return inverse_dynamics(self, q, qd, qdd)

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """DDM: acceleration (n,) produced by torque ``tau`` (n,) at state ``q, qd``."""
        return forward_dynamics(self, q, qd, tau)

    def kinetic_energy(self, q, qd) -> float:
        """``qd^T M(q) qd / 2`` in J."""
        qd = np.asarray(qd, float)
        return 0.5 * float(qd @ self.mass_matrix(np.asarray(q, float)) @ qd)


def nonlinear_torque(model: RigidBodyModel, q, qd) -> np.ndarray:
    """``c(q, qd) + g(q) + f(qd)`` of any :class:`RigidBodyModel`, shape (n,)."""
    q = np.asarray(q, float)
    qd = np.asarray(qd, float)
    return model.coriolis(q, qd) + model.gravity(q) + model.friction(qd)


def inverse_dynamics(model: RigidBodyModel, q, qd, qdd) -> np.ndarray:
    """IDM ``tau = M(q) qdd + c + g + f`` of any model; arrays of shape (n,)."""
    q = np.asarray(q, float)
    return model.mass_matrix(q) @ np.asarray(qdd, float) + nonlinear_torque(model, q, qd)


def forward_dynamics(model: RigidBodyModel, q, qd, tau) -> np.ndarray:
    """DDM ``qdd = M(q)^-1 (tau - c - g - f)`` of any model; arrays of shape (n,)."""
    q = np.asarray(q, float)
    rhs = np.asarray(tau, float) - nonlinear_torque(model, q, qd)
    return np.linalg.solve(model.mass_matrix(q), rhs)


def inverse_dynamics_along(model: RigidBodyModel, q: np.ndarray, qd: np.ndarray,
                           qdd: np.ndarray) -> np.ndarray:
    """IDM at many samples: arrays of shape (N, n) in, torques (N, n) out."""
    return np.array([inverse_dynamics(model, a, b, c) for a, b, c in zip(q, qd, qdd)])


@dataclass(frozen=True)
class RTBModel(RigidBody):
    """Adapter for a roboticstoolbox-python ``DHRobot`` (e.g. ``rtb.models.DH.Puma560()``).

    Uses the toolbox's recursive Newton-Euler ``rne`` on a friction-free copy of the robot:
    ``M`` column by column from unit accelerations, ``C qd = rne(q, qd, 0)`` without gravity,
    ``G = rne(q, 0, 0)``. Friction is the viscous ``Fv qd`` given here (the toolbox's own
    friction model is not used, so a model's motor-side friction does not enter silently).

    Why not ``robot.coriolis(q, qd) @ qd``: with roboticstoolbox-python 1.x it disagrees with
    ``rne``'s velocity terms (by ~13 N m on the Puma 560 at random states, see
    tests/test_control_sim.py), while ``rne`` agrees with ``inertia``/``gravload``.
    """

    robot: Any
    viscous: tuple[float, ...] = ()
    _dyn: Any = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_dyn", self.robot.nofriction())

    @property
    def n(self) -> int:  # type: ignore[override]
        return int(self.robot.n)

    def mass_matrix(self, q):
        return np.asarray(self._dyn.inertia(np.asarray(q, float)), float)

    def coriolis(self, q, qd):
        z = np.zeros(self.n)
        return np.asarray(self._dyn.rne(np.asarray(q, float), np.asarray(qd, float), z,
                                        gravity=[0.0, 0.0, 0.0]), float)

    def gravity(self, q):
        return np.asarray(self._dyn.gravload(np.asarray(q, float)), float)

    def friction(self, qd):
        if not self.viscous:
            return np.zeros(self.n)
        return np.asarray(self.viscous, float) * np.asarray(qd, float)
