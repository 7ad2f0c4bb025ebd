"""SCARA model: IDM/DDM consistency (paper 003 §1.3), energy balance, passivity structure."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from optitraj.control import TorqueFunction, inverse_dynamics, simulate
from optitraj.methods.scara.sync import rest_to_rest
from optitraj.robots.scara import Scara, ScaraParams

D2R = np.pi / 180
MODELS = [Scara(), Scara(ScaraParams().scaled({"payload": 2.0, "m2": 1.2}))]


@pytest.mark.parametrize("model", MODELS, ids=["nominal", "payload"])
def test_ddm_integrated_from_idm_torque_reproduces_the_motion(model):
    # §1.3: feed the IDM torque of the commanded motion, open loop, into the DDM
    ref = rest_to_rest(np.array([100, 100]) * D2R, np.array([6, 60]) * D2R, 3.525)
    d1, d2 = ref.derivative(1), ref.derivative(2)

    def idm(t, q, qd, r):
        return inverse_dynamics(model, ref.sample(t), d1.sample(t), d2.sample(t))

    sim = simulate(model, TorqueFunction(idm), ref, rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(sim.error)) < 1e-8
    assert np.max(np.abs(sim.qdd - sim.qdd_ref)) < 1e-7


@pytest.mark.parametrize("model", MODELS, ids=["nominal", "payload"])
def test_energy_balance(model):
    # d/dt (qd^T M qd / 2) = qd^T tau - qd^T Fv qd  (G = 0): integrate the power alongside
    def tau(t):
        return np.array([3.0 * np.sin(2.0 * t), -1.5 * np.cos(3.0 * t) + 0.5])

    def f(t, y):
        q, qd = y[:2], y[2:4]
        qdd = model.forward_dynamics(q, qd, tau(t))
        power = qd @ tau(t) - qd @ model.friction(qd)
        return np.concatenate([qd, qdd, [power]])

    y0 = np.array([0.3, -0.8, 0.5, -1.0, 0.0])
    sol = solve_ivp(f, (0, 3), y0, method="DOP853", rtol=1e-12, atol=1e-12)
    yT = sol.y[:, -1]
    dE = model.kinetic_energy(yT[:2], yT[2:4]) - model.kinetic_energy(y0[:2], y0[2:4])
    assert abs(dE) > 0.01
    assert dE == pytest.approx(yT[4], rel=1e-8, abs=1e-10)


@pytest.mark.parametrize("model", MODELS, ids=["nominal", "payload"])
def test_mdot_minus_2c_is_skew_and_c_matches_the_vector(model):
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, qd, x = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
        h = 1e-6
        Mdot = (model.mass_matrix(q + h * qd) - model.mass_matrix(q - h * qd)) / (2 * h)
        S = Mdot - 2 * model.coriolis_matrix(q, qd)
        assert abs(x @ S @ x) < 1e-8
        assert np.allclose(model.coriolis_matrix(q, qd) @ qd, model.coriolis(q, qd), atol=1e-14)
        assert np.all(np.linalg.eigvalsh(model.mass_matrix(q)) > 0)
        assert np.allclose(model.gravity(q), 0)


def test_mass_matrix_against_the_lagrangian_of_point_masses_and_rods():
    # kinetic energy from link-frame velocities, independent of the M(q) formula
    m = Scara()
    p = m.params
    rng = np.random.default_rng(5)
    for _ in range(10):
        q, qd = rng.normal(size=2), rng.normal(size=2)
        q1, q2 = q
        w1, w2 = qd[0], qd[0] + qd[1]
        v1 = p.lc1 * w1
        elbow_v = p.l1 * w1 * np.array([-np.sin(q1), np.cos(q1)])
        c2v = elbow_v + p.lc2 * w2 * np.array([-np.sin(q1 + q2), np.cos(q1 + q2)])
        T = 0.5 * (p.m1 * v1 ** 2 + (p.I1 + p.Ia1) * w1 ** 2 + p.m2 * c2v @ c2v
                   + p.I2 * w2 ** 2 + p.Ia2 * qd[1] ** 2)
        assert m.kinetic_energy(q, qd) == pytest.approx(T, rel=1e-12)


def test_max_diagonal_inertia_and_bad_parameters():
    m = Scara()
    a = m.max_diagonal_inertia()
    qs = np.linspace(-np.pi, np.pi, 73)
    assert a[0] == pytest.approx(max(m.mass_matrix([0, x])[0, 0] for x in qs))
    assert a[1] == pytest.approx(m.mass_matrix([0, 1.0])[1, 1])
    with pytest.raises(ValueError, match="m2"):
        ScaraParams(m2=-1)
    with pytest.raises(ValueError, match="unknown SCARA parameter"):
        ScaraParams().scaled({"mass": 2})
