"""Our recursive Newton-Euler (PUMA560, Corke's parameters) against independent oracles.

Oracles: roboticstoolbox-python's own ``rne`` and ``inertia`` on the friction-free
``rtb.models.DH.Puma560()`` (same parameters, a separate implementation), and the power
identity ``qd . C(q, qd) qd = qd^T M'(q) qd / 2`` with ``M'`` by central finite differences
of our mass matrix along ``qd`` (it holds for any correct rigid-body model, armature included).
"""

from __future__ import annotations

import numpy as np
import pytest

from optitraj.robots.puma560 import PUMA560_DYNAMICS, puma560_dynamics

rtb = pytest.importorskip("roboticstoolbox")
RNG = np.random.default_rng(560)


@pytest.fixture(scope="module")
def robots():
    return puma560_dynamics(), rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)


def test_rne_matches_roboticstoolbox_on_random_states(robots):
    ours, theirs = robots
    q, qd, qdd = RNG.uniform(-3, 3, (3, 40, 6))
    got = ours.rne(q, qd, qdd)  # batched
    want = np.array([theirs.rne(a, b, c) for a, b, c in zip(q, qd, qdd)])
    assert np.max(np.abs(got - want)) <= 1e-10 * max(1.0, np.max(np.abs(want)))
    assert np.allclose(ours.rne(q[0], qd[0], qdd[0]), want[0], rtol=0, atol=1e-10)  # single state


def test_mass_matrix_and_gravity_match_roboticstoolbox(robots):
    ours, theirs = robots
    for q in RNG.uniform(-3, 3, (5, 6)):
        M = ours.mass_matrix(q)
        assert np.allclose(M, theirs.inertia(q), rtol=0, atol=1e-12)
        assert np.allclose(M, M.T, atol=1e-14) and np.linalg.eigvalsh(M).min() > 0
        assert np.allclose(ours.gravity_torque(q), theirs.gravload(q), rtol=0, atol=1e-10)


def test_power_identity_by_finite_differences_of_M(robots):
    ours, _ = robots
    h = 1e-6
    for q, qd in RNG.uniform(-2, 2, (6, 2, 6)):
        coriolis = ours.rne(q, qd, np.zeros(6), gravity=np.zeros(3))
        Mdot = (ours.mass_matrix(q + h * qd) - ours.mass_matrix(q - h * qd)) / (2 * h)
        assert qd @ coriolis == pytest.approx(0.5 * qd @ Mdot @ qd, rel=1e-6, abs=1e-8)


def test_armature_is_the_reflected_motor_inertia(robots):
    ours, _ = robots
    bare = puma560_dynamics(armature=False)
    q, qd, qdd = RNG.uniform(-2, 2, (3, 6))
    jm_g2 = np.array(PUMA560_DYNAMICS["Jm"]) * np.array(PUMA560_DYNAMICS["G"]) ** 2
    assert np.allclose(ours.rne(q, qd, qdd) - bare.rne(q, qd, qdd), jm_g2 * qdd, atol=1e-12)


def test_path_coefficients_give_the_torque_along_a_path(robots):
    ours, _ = robots
    p, ps, pss = RNG.uniform(-2, 2, (3, 10, 6))
    sd, sdd = RNG.uniform(0, 2, (2, 10, 1))
    a, b, c = ours.path_coefficients(p, ps, pss)
    assert np.allclose(a * sdd + b * sd**2 + c, ours.rne(p, ps * sd, pss * sd**2 + ps * sdd), atol=1e-10)


def test_symbolic_copy_agrees(robots):
    ca = pytest.importorskip("casadi")
    from optitraj.robots.rne import rne_symbolic

    ours, _ = robots
    q, qd, qdd = (ca.SX.sym(x, 6) for x in ("q", "qd", "qdd"))
    f = ca.Function("tau", [q, qd, qdd], [rne_symbolic(ours, q, qd, qdd)])
    for a, b, c in RNG.uniform(-2, 2, (5, 3, 6)):
        assert np.allclose(np.asarray(f(a, b, c)).ravel(), ours.rne(a, b, c), rtol=0, atol=1e-11)
