"""Two-joint horizontal SCARA (paper 003): inertia, Coriolis, friction, DDM and IDM.

Only the two revolute shoulder/elbow joints of the arm are modelled (the vertical prismatic
joint and the wrist of a full SCARA are at rest in the lab motions). The arm moves in the
horizontal plane, so gravity does no work on the joint axes: ``G(q) = 0``.

Numbers (paper 003 does not print its SCARA parameters, so these are our documented choice,
a mid-size industrial SCARA of roughly 0.8 m reach):

=========  =======  ==========================================================
symbol     value    meaning
=========  =======  ==========================================================
l1         0.45 m   shoulder-to-elbow length
l2         0.35 m   elbow-to-tool length
m1         12 kg    link-1 mass, centre of mass at lc1 = l1/2 = 0.225 m
m2         6 kg     link-2 mass, centre of mass at lc2 = l2/2 = 0.175 m
I1         0.2025   link-1 inertia about its centre of mass, kg m^2 (uniform rod m1 l1^2/12)
I2         0.06125  link-2 inertia about its centre of mass, kg m^2 (m2 l2^2/12)
Ia1, Ia2   0.5, 0.2 motor rotor inertias reflected through the gears, kg m^2
Fv1, Fv2   2.0, 1.0 viscous friction, N m s/rad
payload    0 kg     point mass at the tool (used for model-mismatch runs)
=========  =======  ==========================================================

Equations (c2 = cos q2, s2 = sin q2; the sums run over link 2 and the payload, each with
mass m_b, centre-of-mass distance r_b from the elbow and inertia I_b about its centre)::

    M11 = Ia1 + I1 + m1 lc1^2 + sum_b [I_b + m_b (l1^2 + r_b^2 + 2 l1 r_b c2)]
    M12 = sum_b [I_b + m_b (r_b^2 + l1 r_b c2)]
    M22 = Ia2 + sum_b [I_b + m_b r_b^2]
    h   = sum_b m_b l1 r_b
    C(q, qd) qd = [-h s2 (2 qd1 qd2 + qd2^2),  h s2 qd1^2]
    tau = M(q) qdd + C(q, qd) qd + Fv qd              (IDM; the DDM solves it for qdd)
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from ..control.models import RigidBody


@dataclass(frozen=True)
class ScaraParams:
    """Physical parameters of the 2-R SCARA, SI units (see the module docstring)."""

    l1: float = 0.45
    l2: float = 0.35
    m1: float = 12.0
    m2: float = 6.0
    lc1: float = 0.225
    lc2: float = 0.175
    I1: float = 0.2025
    I2: float = 0.06125
    Ia1: float = 0.5
    Ia2: float = 0.2
    Fv1: float = 2.0
    Fv2: float = 1.0
    payload: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not np.isfinite(v) or v < 0 or (v == 0 and f.name in ("l1", "l2", "m1", "m2")):
                raise ValueError(f"SCARA parameter {f.name} = {v!r} must be finite and "
                                 f"{'> 0' if f.name in ('l1', 'l2', 'm1', 'm2') else '>= 0'}")

    def scaled(self, factors: dict[str, float]) -> "ScaraParams":
        """A copy with some parameters multiplied by factors (``{"m2": 1.2}``).

        ``payload`` is set, not scaled (its nominal value is 0): ``{"payload": 2.0}`` adds 2 kg.
        """
        names = {f.name for f in fields(self)}
        bad = sorted(set(factors) - names)
        if bad:
            raise ValueError(f"unknown SCARA parameter(s) {bad}; known: {sorted(names)}")
        kw = {k: (float(v) if k == "payload" else getattr(self, k) * float(v))
              for k, v in factors.items()}
        return replace(self, **kw)


@dataclass(frozen=True)
class Scara(RigidBody):
    """Horizontal 2-R SCARA model implementing :class:`optitraj.control.RigidBodyModel`."""

    params: ScaraParams = ScaraParams()
    n: int = 2

    # -- grouped link-2 (+ payload) terms ------------------------------------------------
    def _bodies(self) -> list[tuple[float, float, float]]:
        p = self.params
        bodies = [(p.m2, p.lc2, p.I2)]
        if p.payload > 0:
            bodies.append((p.payload, p.l2, 0.0))
        return bodies

    @property
    def h(self) -> float:
        """Coupling coefficient ``sum_b m_b l1 r_b`` (kg m^2)."""
        return sum(m * self.params.l1 * r for m, r, _ in self._bodies())

    def mass_matrix(self, q) -> np.ndarray:
        """M(q), shape (2, 2)."""
        p = self.params
        c2 = np.cos(float(np.asarray(q, float)[1]))
        m11 = p.Ia1 + p.I1 + p.m1 * p.lc1 ** 2
        m12 = 0.0
        m22 = p.Ia2
        for m, r, inertia in self._bodies():
            m11 += inertia + m * (p.l1 ** 2 + r ** 2 + 2.0 * p.l1 * r * c2)
            m12 += inertia + m * (r ** 2 + p.l1 * r * c2)
            m22 += inertia + m * r ** 2
        return np.array([[m11, m12], [m12, m22]])

    def coriolis_matrix(self, q, qd) -> np.ndarray:
        """C(q, qd) (Christoffel form, so dM/dt - 2C is skew-symmetric), shape (2, 2)."""
        s2 = np.sin(float(np.asarray(q, float)[1]))
        qd1, qd2 = np.asarray(qd, float)
        hs = self.h * s2
        return np.array([[-hs * qd2, -hs * (qd1 + qd2)], [hs * qd1, 0.0]])

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, qd) qd, shape (2,)."""
        s2 = np.sin(float(np.asarray(q, float)[1]))
        qd1, qd2 = np.asarray(qd, float)
        hs = self.h * s2
        return np.array([-hs * (2.0 * qd1 * qd2 + qd2 ** 2), hs * qd1 ** 2])

    def gravity(self, q) -> np.ndarray:
        """Zero: the arm moves in the horizontal plane."""
        return np.zeros(2)

    def friction(self, qd) -> np.ndarray:
        """Viscous friction ``Fv qd``, shape (2,)."""
        return self.viscous * np.asarray(qd, float)

    @property
    def viscous(self) -> np.ndarray:
        """Viscous friction coefficients (Fv1, Fv2), shape (2,)."""
        return np.array([self.params.Fv1, self.params.Fv2])

    def max_diagonal_inertia(self) -> np.ndarray:
        """``a_j = max_q M_jj(q)`` (at q2 = 0 for joint 1; M22 is constant), shape (2,).

        Why the maximum: the decoupled PID design treats each joint as ``a_j qdd + Fv_j qd =
        tau_j``; the largest inertia is the conservative choice (Khalil & Dombre §14.3).
        """
        return np.diag(self.mass_matrix(np.zeros(2))).copy()

    def forward_kinematics(self, q) -> np.ndarray:
        """Tool position in the horizontal plane, shape (2,) (for plots and sanity checks)."""
        q1, q2 = np.asarray(q, float)
        p = self.params
        return np.array([p.l1 * np.cos(q1) + p.l2 * np.cos(q1 + q2),
                         p.l1 * np.sin(q1) + p.l2 * np.sin(q1 + q2)])

    def with_params(self, **factors: float) -> "Scara":
        """A model whose parameters are scaled (see :meth:`ScaraParams.scaled`)."""
        return Scara(self.params.scaled(factors))


SCARA_NOMINAL = Scara()
