"""optitraj.robots.power_cable: the (theta1, d1, d2) arm against independent oracles.

Oracles: the kinetic energy computed from the bodies' centre-of-mass velocities (finite
differences of ``body_points``, independent of ``mass_matrix``) -> M by polarization;
Lagrange's equations by finite differences -> C qd; the potential energy computed from the
bodies' heights -> G; and the energy balance ``int tau . qd dt = Delta (T + V)`` along a
closed-loop-free simulation driven by an arbitrary torque.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from optitraj.control.models import RigidBodyModel
from optitraj.robots.power_cable import PowerCableArm, PowerCableArmParams

RNG = np.random.default_rng(3)
STATES = [(np.array([RNG.uniform(0, np.pi), RNG.uniform(0, .15), RNG.uniform(0, .091)]),
           RNG.normal(size=3)) for _ in range(6)]
ARMS = [PowerCableArm(), PowerCableArm().with_payload_factor(1.2),
        PowerCableArm(PowerCableArmParams(h3=-0.04, payload=0.0))]


def kinetic_energy_oracle(arm: PowerCableArm, q, qd, h=1e-6) -> float:
    """T from body velocities (central differences of the centres of mass) + rotations."""
    p = arm.params
    vel = (arm.body_points(q + h * qd) - arm.body_points(q - h * qd)) / (2 * h)
    masses = np.array([p.m1, p.m2, p.m3 + p.payload])
    trans = 0.5 * np.sum(masses * np.sum(vel ** 2, axis=1))
    return float(trans + 0.5 * (p.I1 + p.I2 + p.I3) * qd[0] ** 2)  # every body turns with theta


def potential_oracle(arm: PowerCableArm, q) -> float:
    p = arm.params
    masses = np.array([p.m1, p.m2, p.m3 + p.payload])
    return float(p.g * masses @ arm.body_points(q)[:, 1])


def test_is_a_rigid_body_model():
    assert isinstance(PowerCableArm(), RigidBodyModel)
    assert PowerCableArm().n == 3


@pytest.mark.parametrize("arm", ARMS)
@pytest.mark.parametrize("q,qd", STATES[:3])
def test_mass_matrix_matches_kinetic_energy_oracle(arm, q, qd):
    M = arm.mass_matrix(q)
    assert np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
    E = np.eye(3)
    T = lambda v: kinetic_energy_oracle(arm, q, v)  # noqa: E731
    Mo = np.array([[T(E[i] + E[j]) - T(E[i]) - T(E[j]) if i != j else 2 * T(E[i])
                    for j in range(3)] for i in range(3)])
    assert np.allclose(M, Mo, rtol=1e-7, atol=1e-7)
    assert arm.kinetic_energy(q, qd) == pytest.approx(kinetic_energy_oracle(arm, q, qd), rel=1e-7)


@pytest.mark.parametrize("arm", ARMS)
@pytest.mark.parametrize("q,qd", STATES)
def test_coriolis_and_gravity_from_lagrange(arm, q, qd):
    h = 1e-6
    E = np.eye(3)
    Mdot = sum((arm.mass_matrix(q + h * E[k]) - arm.mass_matrix(q - h * E[k])) / (2 * h) * qd[k]
               for k in range(3))
    dTdq = np.array([(qd @ arm.mass_matrix(q + h * E[k]) @ qd
                      - qd @ arm.mass_matrix(q - h * E[k]) @ qd) / (4 * h) for k in range(3)])
    assert np.allclose(arm.coriolis(q, qd), Mdot @ qd - dTdq, rtol=1e-6, atol=1e-6)
    dV = np.array([(potential_oracle(arm, q + h * E[k]) - potential_oracle(arm, q - h * E[k]))
                   / (2 * h) for k in range(3)])
    assert np.allclose(arm.gravity(q), dV, rtol=1e-6, atol=1e-6)
    assert arm.potential_energy(q) == pytest.approx(potential_oracle(arm, q), rel=1e-12, abs=1e-12)
    # C qd is quadratic in qd and does no work
    assert np.allclose(arm.coriolis(q, 2 * qd), 4 * arm.coriolis(q, qd))
    assert np.isclose(qd @ (Mdot @ qd - 2 * arm.coriolis(q, qd)) / 2, 0.0, atol=1e-6)


@pytest.mark.parametrize("arm", ARMS[:2])
def test_energy_balance_under_arbitrary_torque(arm):
    """Power of the torques = d/dt (T + V) along the forward dynamics (work integrated)."""
    def tau(t):
        return np.array([45 + 8 * np.sin(3 * t), 60 * np.cos(2 * t) + 40, 30 + 5 * np.sin(5 * t)])

    def f(t, y):
        q, qd = y[:3], y[3:6]
        return np.concatenate([qd, arm.forward_dynamics(q, qd, tau(t)), [tau(t) @ qd]])

    y0 = np.array([0.8, 0.05, 0.04, 0.2, 0.01, -0.02, 0.0])
    sol = solve_ivp(f, (0, 1.5), y0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.success
    energy = lambda y: arm.kinetic_energy(y[:3], y[3:6]) + arm.potential_energy(y[:3])  # noqa
    for t in (0.5, 1.0, 1.5):
        y = sol.sol(t)
        assert y[6] == pytest.approx(energy(y) - energy(y0), rel=1e-8, abs=1e-8)
    assert abs(sol.y[6, -1]) > 0.1  # the torques really did work


def test_inverse_and_forward_dynamics_are_inverse():
    arm = PowerCableArm()
    for q, qd in STATES:
        qdd = RNG.normal(size=3)
        tau = arm.inverse_dynamics(q, qd, qdd)
        assert np.allclose(arm.forward_dynamics(q, qd, tau), qdd, atol=1e-10)


def test_payload_factor_and_bad_parameters():
    base = PowerCableArmParams()
    assert base.with_payload_factor(1.2).payload == pytest.approx(1.2 * base.payload)
    with pytest.raises(ValueError, match="m1"):
        PowerCableArmParams(m1=-1.0)
    with pytest.raises(ValueError, match="payload factor"):
        base.with_payload_factor(float("nan"))
