"""Joint-space tracking controllers: one small interface, model-free and model-based laws.

A :class:`Controller` maps the time, the measured state ``(q, qd)``, the reference
``RefState(q, qd, qdd)`` and its own internal state ``z`` (e.g. a PID integral) to a torque.
Two families are provided:

* torque-level laws that need no model: :class:`PID` (paper 003 §2.1) and
  :class:`TorqueFunction` (any callable, the generic hook);
* :class:`ComputedTorque` (paper 003 §2.2, paper 000's feedforward): ``tau = M̂(q) v + n̂(q,
  qd)`` with ``v`` from an :class:`OuterLoop` acceleration law. :class:`PDLaw` gives the
  classic ``v = qdd* + Kv (qd* - qd) + Kp (q* - q)``; a mixing variant (position-velocity,
  position-acceleration, ...) is a new small ``OuterLoop`` subclass, nothing else changes.

Gain rules of paper 003 are :func:`pid_gains` and :func:`computed_torque_gains`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

from .models import RigidBodyModel, nonlinear_torque


class RefState(NamedTuple):
    """Reference position, velocity and acceleration at one instant, each shape (n,)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def _vec(x, n: int, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(x, float), (n,)).copy()
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    a.setflags(write=False)
    return a


class Controller:
    """Interface. ``n_internal`` states are integrated with the plant (continuous mode) or
    advanced by forward Euler at each sample (zero-order-hold mode)."""

    name: str = "controller"
    n_internal: int = 0

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, ref: RefState,
               z: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        """Joint torque, shape (n,)."""
        raise NotImplementedError

    def internal_rate(self, t: float, q: np.ndarray, qd: np.ndarray, ref: RefState,
                      z: np.ndarray) -> np.ndarray:
        """dz/dt, shape (n_internal,)."""
        return np.zeros(self.n_internal)

    def initial_internal(self) -> np.ndarray:
        return np.zeros(self.n_internal)

    def describe(self) -> dict:
        """Gains and settings for reports (JSON-able)."""
        return {"controller": self.name}


# ------------------------------------------------------------------------- gain rules
def pid_gains(a, viscous, bandwidth: float, rule: str = "report"):
    """PID gains per joint from the decoupled joint model ``a qdd + Fv qd = tau``.

    Parameters
    ----------
    a : array, shape (n,)
        Joint inertia seen by each motor (``max_q M_jj``).
    viscous : array, shape (n,)
        Viscous friction ``Fv`` (N m s/rad).
    bandwidth : float
        ``BW`` in rad/s; ``omega = BW / 2``.
    rule : {"report", "triple_pole"}
        ``report``: paper 003's printed rule ``Kp = 6 a w^2, Kv = 3 a w - Fv, Ki = a w^3``.
        ``triple_pole``: ``Kp = 3 a w^2`` (same Kv, Ki), which places the three closed-loop
        poles of ``a s^3 + (Fv + Kv) s^2 + Kp s + Ki`` at ``-w`` (Khalil & Dombre §14.3).

    Returns
    -------
    (Kp, Kv, Ki) : arrays, shape (n,)
    """
    a = np.asarray(a, float)
    fv = np.asarray(viscous, float)
    w = float(bandwidth) / 2.0
    if not w > 0:
        raise ValueError("bandwidth must be > 0")
    kp_factor = {"report": 6.0, "triple_pole": 3.0}.get(rule)
    if kp_factor is None:
        raise ValueError(f"rule must be 'report' or 'triple_pole', not {rule!r}")
    kv = 3.0 * a * w - fv
    if np.any(kv <= 0):
        raise ValueError(f"bandwidth {bandwidth} rad/s too low: Kv = 3 a w - Fv = {kv} must be > 0")
    return kp_factor * a * w ** 2, kv, a * w ** 3


def computed_torque_gains(bandwidth: float, xi: float = 1.0, n: int = 1):
    """``Kp = w^2, Kv = 2 xi w`` with ``w = BW / 2`` (paper 003 §2.2), arrays of shape (n,)."""
    w = float(bandwidth) / 2.0
    if not w > 0 or not xi > 0:
        raise ValueError("bandwidth and xi must be > 0")
    return np.full(n, w ** 2), np.full(n, 2.0 * xi * w)


def pid_closed_loop_poles(a, viscous, kp, kv, ki) -> list[np.ndarray]:
    """Roots of ``a s^3 + (Fv + Kv) s^2 + Kp s + Ki`` per joint (linear decoupled model)."""
    return [np.roots([aj, fj + vj, pj, ij]) for aj, fj, vj, pj, ij in
            zip(np.atleast_1d(a), np.atleast_1d(viscous), kv, kp, ki)]


# ------------------------------------------------------------------------- torque laws
@dataclass(frozen=True)
class PID(Controller):
    """``tau = Kp e + Kv de/dt + Ki int e``, ``e = q* - q`` (paper 003 §2.1, no model).

    The printed law has ``-Kv (q* - q)`` for the derivative term, an extraction slip: the
    derivative acts on the velocity error ``qd* - qd``.
    """

    kp: np.ndarray
    kv: np.ndarray
    ki: np.ndarray
    name: str = "pid"

    def __post_init__(self) -> None:
        n = np.size(self.kp)
        for k in ("kp", "kv", "ki"):
            object.__setattr__(self, k, _vec(getattr(self, k), n, k))

    @property
    def n_internal(self) -> int:  # type: ignore[override]
        return int(self.kp.size)

    def torque(self, t, q, qd, ref, z):
        return self.kp * (ref.q - q) + self.kv * (ref.qd - qd) + self.ki * z

    def internal_rate(self, t, q, qd, ref, z):
        return ref.q - q

    def describe(self):
        return {"controller": self.name, "Kp": self.kp.tolist(), "Kv": self.kv.tolist(),
                "Ki": self.ki.tolist()}


@dataclass(frozen=True)
class TorqueFunction(Controller):
    """Generic hook: ``tau = fn(t, q, qd, ref)`` for any callable (no internal state)."""

    fn: Callable[[float, np.ndarray, np.ndarray, RefState], np.ndarray]
    name: str = "torque_function"

    def torque(self, t, q, qd, ref, z):
        return np.asarray(self.fn(t, q, qd, ref), float)


# ------------------------------------------------------------------------- model-based
class OuterLoop:
    """Acceleration-level law ``v(t, q, qd, ref, z)`` for :class:`ComputedTorque`.

    With an exact model the closed loop is ``qdd = v``; a law is any subclass implementing
    :meth:`acceleration` (and, if it integrates something, ``n_internal`` and
    :meth:`internal_rate`).
    """

    name: str = "outer_loop"
    n_internal: int = 0

    def acceleration(self, t, q, qd, ref: RefState, z) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def internal_rate(self, t, q, qd, ref: RefState, z) -> np.ndarray:
        return np.zeros(self.n_internal)

    def describe(self) -> dict:
        return {"law": self.name}


@dataclass(frozen=True)
class PDLaw(OuterLoop):
    """``v = qdd* + Kv (qd* - qd) + Kp (q* - q)`` (+ ``Ki int e`` when ``ki`` is given)."""

    kp: np.ndarray
    kv: np.ndarray
    ki: np.ndarray | None = None
    name: str = "pd"

    def __post_init__(self) -> None:
        n = np.size(self.kp)
        object.__setattr__(self, "kp", _vec(self.kp, n, "kp"))
        object.__setattr__(self, "kv", _vec(self.kv, n, "kv"))
        if self.ki is not None:
            object.__setattr__(self, "ki", _vec(self.ki, n, "ki"))

    @property
    def n_internal(self) -> int:  # type: ignore[override]
        return 0 if self.ki is None else int(self.kp.size)

    def acceleration(self, t, q, qd, ref, z):
        v = ref.qdd + self.kv * (ref.qd - qd) + self.kp * (ref.q - q)
        return v if self.ki is None else v + self.ki * z

    def internal_rate(self, t, q, qd, ref, z):
        return ref.q - q if self.ki is not None else np.zeros(0)

    def describe(self):
        d = {"law": self.name, "Kp": self.kp.tolist(), "Kv": self.kv.tolist()}
        if self.ki is not None:
            d["Ki"] = self.ki.tolist()
        return d


@dataclass(frozen=True)
class ComputedTorque(Controller):
    """``tau = M̂(q) v + Ĉ(q, qd) qd + Ĝ(q) + F̂(qd)`` with ``v`` from ``law``.

    ``model`` is the controller's belief about the plant; pass a different model to
    :func:`optitraj.control.simulate` as the true plant for a mismatch study.
    ``friction_compensation=False`` leaves friction out of the feedforward (paper 000 writes
    ``M(x)(...) + C(x, xd) xd + G(x)`` only).
    """

    model: RigidBodyModel
    law: OuterLoop
    friction_compensation: bool = True
    name: str = "computed_torque"

    @property
    def n_internal(self) -> int:  # type: ignore[override]
        return self.law.n_internal

    def torque(self, t, q, qd, ref, z):
        v = self.law.acceleration(t, q, qd, ref, z)
        if self.friction_compensation:
            nl = nonlinear_torque(self.model, q, qd)
        else:
            nl = self.model.coriolis(q, qd) + self.model.gravity(q)
        return self.model.mass_matrix(q) @ v + nl

    def internal_rate(self, t, q, qd, ref, z):
        return self.law.internal_rate(t, q, qd, ref, z)

    def describe(self):
        return {"controller": self.name, **self.law.describe(),
                "friction_compensation": self.friction_compensation}
