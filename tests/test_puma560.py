"""Tests for optitraj.robots.dh (DH chains) and optitraj.robots.puma560."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

rtb = pytest.importorskip("roboticstoolbox")
sm_base = pytest.importorskip("spatialmath.base")

from optitraj.robots.dh import DHChain  # noqa: E402
from optitraj.robots.pose import IKResult, pose_error, rotvec_from_matrix  # noqa: E402
from optitraj.robots.puma560 import (  # noqa: E402
    CORKE_RANGE_DEG,
    NOMINAL_Q,
    PAPER_TABLE1,
    PEDESTAL_HEIGHT,
    pose_from_xyz_rpy,
    puma560,
    puma560_literal_mdh,
    xyz_rpy_from_pose,
)

N_CFG = 64


def random_q(chain: DHChain, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(chain.qlim[:, 0], chain.qlim[:, 1], size=(n, chain.n))


def well_conditioned_q(chain: DHChain, n: int, seed: int, cond_max: float = 1e3) -> np.ndarray:
    """In-limit configs away from singularities (round trips are ill-posed near them)."""
    Q = random_q(chain, 8 * n, seed)
    Q = Q[np.linalg.cond(chain.jacobian(Q)) < cond_max]
    assert len(Q) >= n
    return Q[:n]


def rtb_robot(chain: DHChain) -> "rtb.DHRobot":
    link = rtb.RevoluteDH if chain.convention == "standard" else rtb.RevoluteMDH
    return rtb.DHRobot(
        [
            link(alpha=al, a=a, d=d, offset=off, qlim=ql)
            for al, a, d, off, ql in zip(chain.alpha, chain.a, chain.d, chain.offset, chain.qlim)
        ]
    )


def skew_vee(S: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


def rodrigues(w: np.ndarray) -> np.ndarray:
    th = np.linalg.norm(w)
    if th < 1e-300:
        return np.eye(3)
    k = w / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


@pytest.fixture(scope="module")
def robot() -> DHChain:
    return puma560()


# ------------------------------------------------------------------ forward kinematics
@pytest.mark.parametrize("factory", [puma560, puma560_literal_mdh], ids=["standard", "literal_mdh"])
def test_fk_matches_rtb_same_convention(factory) -> None:
    chain = factory()
    Q = random_q(chain, N_CFG, seed=1)
    ours = chain.fk(Q)
    ref = rtb_robot(chain).fkine(Q).A
    assert ours.shape == (N_CFG, 4, 4)
    np.testing.assert_allclose(ours, np.asarray(ref), atol=1e-9, rtol=0)
    np.testing.assert_array_equal(chain.fk(Q[0]), ours[0])  # single == batched


def test_puma560_matches_rtb_model() -> None:
    ref_model = rtb.models.DH.Puma560()
    Q = random_q(puma560(), N_CFG, seed=2)
    ref = np.asarray(ref_model.fkine(Q).A)
    np.testing.assert_allclose(puma560(pedestal=True).fk(Q), ref, atol=1e-9, rtol=0)
    # Without the pedestal the two differ by a pure base translation Tz(d1).
    Tz = np.eye(4)
    Tz[2, 3] = PEDESTAL_HEIGHT
    np.testing.assert_allclose(Tz @ puma560().fk(Q), ref, atol=1e-9, rtol=0)


def test_convention_finding() -> None:
    std, lit = puma560(), puma560_literal_mdh()
    Q = random_q(std, 200, seed=3)
    # The literal MDH reading is a different robot: poses differ in every configuration.
    assert np.abs(std.fk(Q) - lit.fk(Q)).max(axis=(1, 2)).min() > 0.1
    # A correctly shifted MDH table (alpha_{i-1}, a_{i-1} from the previous row) is the same robot.
    shifted = DHChain(
        alpha=np.r_[0.0, std.alpha[:-1]], a=np.r_[0.0, std.a[:-1]], d=std.d,
        offset=std.offset, qlim=std.qlim, convention="modified",
    )
    np.testing.assert_allclose(shifted.fk(Q), std.fk(Q), atol=1e-12, rtol=0)
    # Literal MDH: joint 2 axis parallel to joint 1, and joint 6 axis coincides with joint 5
    # (identical Jacobian columns), so it is rank-5 everywhere; the standard reading is not.
    J = lit.jacobian(Q)
    np.testing.assert_allclose(np.cross(J[:, 3:, 0], J[:, 3:, 1]), 0.0, atol=1e-12)
    np.testing.assert_allclose(J[:, :, 4], J[:, :, 5], atol=1e-12)
    assert np.median(np.linalg.cond(std.jacobian(Q))) < 1e3


def test_paper_constants_and_limits() -> None:
    rob = puma560()
    assert PAPER_TABLE1["range_deg"][5] == (-226, 266)
    np.testing.assert_allclose(np.rad2deg(rob.qlim[5]), [-266, 266])
    np.testing.assert_allclose(np.rad2deg(rob.qlim[:5]), PAPER_TABLE1["range_deg"][:5])
    np.testing.assert_allclose(rob.offset, 0.0)
    np.testing.assert_allclose(np.rad2deg(NOMINAL_Q), [90, 0, -90, 0, 0, 0])
    assert not rob.in_limits(NOMINAL_Q)  # q3 = -90 deg outside printed -45..225
    corke = puma560(joint_limits="corke")
    assert corke.in_limits(NOMINAL_Q)
    np.testing.assert_allclose(corke.qlim, rtb.models.DH.Puma560().qlim.T)
    np.testing.assert_allclose(np.rad2deg(corke.qlim), CORKE_RANGE_DEG)
    with pytest.raises(ValueError, match="joint_limits"):
        puma560(joint_limits="nope")  # type: ignore[arg-type]


# --------------------------------------------------------------------------- Jacobian
@pytest.mark.parametrize("factory", [puma560, puma560_literal_mdh], ids=["standard", "literal_mdh"])
def test_jacobian_finite_differences_and_rtb(factory) -> None:
    chain = factory()
    Q = random_q(chain, 20, seed=4)
    J = chain.jacobian(Q)
    assert J.shape == (20, 6, 6)
    h = 1e-6
    ref_model = rtb_robot(chain)
    for q, Jq in zip(Q, J):
        T = chain.fk(q)
        for i in range(chain.n):
            dq = np.zeros(chain.n)
            dq[i] = h
            dT = (chain.fk(q + dq) - chain.fk(q - dq)) / (2 * h)
            np.testing.assert_allclose(Jq[:3, i], dT[:3, 3], atol=1e-6)
            np.testing.assert_allclose(Jq[3:, i], skew_vee(dT[:3, :3] @ T[:3, :3].T), atol=1e-6)
        np.testing.assert_allclose(Jq, ref_model.jacob0(q), atol=1e-9, rtol=0)


def test_jacobian_dot(robot: DHChain) -> None:
    Q = random_q(robot, 20, seed=5)
    QD = np.random.default_rng(5).normal(size=Q.shape)
    Jd = robot.jacobian_dot(Q, QD)
    h = 1e-6
    fd = (robot.jacobian(Q + h * QD) - robot.jacobian(Q - h * QD)) / (2 * h)
    np.testing.assert_allclose(Jd, fd, atol=1e-7)
    ref_model = rtb_robot(robot)
    for q, qd, J in zip(Q[:5], QD[:5], Jd[:5]):
        np.testing.assert_allclose(J, ref_model.jacob0_dot(q, qd), atol=1e-9)
    lit = puma560_literal_mdh()
    fd = (lit.jacobian(Q + h * QD) - lit.jacobian(Q - h * QD)) / (2 * h)
    np.testing.assert_allclose(lit.jacobian_dot(Q, QD), fd, atol=1e-7)


# --------------------------------------------------------------------------------- IK
def test_ik_round_trip(robot: DHChain) -> None:
    rng = np.random.default_rng(6)
    lo, hi = robot.qlim.T
    for q in random_q(robot, N_CFG, seed=6):
        q0 = np.clip(q + rng.uniform(-0.15, 0.15, 6), lo, hi)
        res = robot.ik(robot.fk(q), q0)
        assert isinstance(res, IKResult)
        assert res.success, res.message
        assert res.pos_error < 1e-10 and res.rot_error < 1e-10
        assert np.linalg.norm(pose_error(robot.fk(res.q), robot.fk(q))) < 1e-10
        assert robot.in_limits(res.q)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.success = False  # type: ignore[misc]


def test_ik_respects_joint_limits(robot: DHChain) -> None:
    qlim = robot.qlim.copy()
    qlim[0] = [-0.2, 0.2]
    narrow = dataclasses.replace(robot, qlim=qlim)
    q = np.array([0.5, -0.5, 1.0, 0.3, 0.8, 0.2])
    res = narrow.ik(narrow.fk(q), np.array([0.1, -0.4, 1.1, 0.2, 0.7, 0.1]))
    assert not res.success and res.pos_error > 1e-3
    assert narrow.in_limits(res.q)
    assert res.q[0] == pytest.approx(0.2)  # pinned at the violated bound
    # Deterministic.
    res2 = narrow.ik(narrow.fk(q), np.array([0.1, -0.4, 1.1, 0.2, 0.7, 0.1]))
    np.testing.assert_array_equal(res.q, res2.q)


def test_ik_path_straight_line_is_continuous(robot: DHChain) -> None:
    qa = np.array([0.3, -0.6, 1.2, 0.4, 0.9, -0.3])
    Ta = robot.fk(qa)
    s = np.linspace(0.0, 1.0, 101)
    Ts = np.repeat(Ta[None], len(s), axis=0)
    Ts[:, :3, 3] += s[:, None] * np.array([0.10, -0.08, 0.05])
    res = robot.ik_path(Ts, qa)
    assert res.success, res.message
    assert res.max_pos_error < 1e-10 and res.max_rot_error < 1e-10
    assert res.q.shape == (101, 6) and res.max_joint_step < 0.02
    np.testing.assert_allclose(robot.fk(res.q), Ts, atol=1e-10)
    np.testing.assert_allclose(res.q[0], qa, atol=1e-9)  # stayed on the start branch
    jumpy = robot.ik_path(Ts, qa, max_joint_step=1e-4)
    assert not jumpy.success and "joint jump" in jumpy.message


# ------------------------------------------------------------------ rate / acceleration
def test_rates_and_accelerations_match_ik_finite_differences(robot: DHChain) -> None:
    qa = np.array([0.3, -0.6, 1.2, 0.4, 0.9, -0.3])
    Ta = robot.fk(qa)
    k = np.array([1.0, 2.0, -1.0]) / np.sqrt(6.0)

    def p(t):
        return Ta[:3, 3] + np.array([0.05 * np.sin(t), 0.03 * (1 - np.cos(t)), 0.02 * t])

    def pd(t):
        return np.array([0.05 * np.cos(t), 0.03 * np.sin(t), 0.02])

    def pdd(t):
        return np.array([-0.05 * np.sin(t), 0.03 * np.cos(t), 0.0])

    def th(t):
        return 0.3 * np.sin(t)

    def thd(t):
        return 0.3 * np.cos(t)

    def thdd(t):
        return -0.3 * np.sin(t)

    def pose(t):  # R(t) = exp(th(t) [k]) R_a  =>  omega = thd k, omegadot = thdd k
        T = np.eye(4)
        T[:3, :3] = rodrigues(th(t) * k) @ Ta[:3, :3]
        T[:3, 3] = p(t)
        return T

    h = 1e-3
    q_guess = qa
    for t in (0.2, 0.7, 1.3):
        qm, q0, qp = (robot.ik(pose(t + dt), q_guess) for dt in (-h, 0.0, h))
        assert qm.success and q0.success and qp.success
        q_guess = q0.q
        qd_fd = (qp.q - qm.q) / (2 * h)
        qdd_fd = (qp.q - 2 * q0.q + qm.q) / h**2
        xdot = np.r_[pd(t), thd(t) * k]
        xddot = np.r_[pdd(t), thdd(t) * k]
        qd = robot.joint_rates(q0.q, xdot)
        np.testing.assert_allclose(qd, qd_fd, atol=1e-6)  # FD error ~ h^2 ~ 1e-7
        qdd = robot.joint_accelerations(q0.q, None, xdot, xddot)
        np.testing.assert_allclose(qdd, qdd_fd, atol=1e-5)
        qdd2 = robot.joint_accelerations(q0.q, qd, xdot, xddot)  # qd given instead of None
        np.testing.assert_allclose(qdd2, qdd, atol=1e-12)
    # Batched form agrees with the single-point form.
    Q = well_conditioned_q(robot, 5, seed=7)
    X = np.random.default_rng(7).normal(size=(5, 6))
    single = [robot.joint_rates(q, x) for q, x in zip(Q, X)]
    np.testing.assert_allclose(robot.joint_rates(Q, X), single, rtol=1e-12, atol=1e-12)


def test_rate_mapping_errors(robot: DHChain) -> None:
    q_sing = np.array([0.3, -0.6, 1.2, 0.4, 0.0, -0.3])  # q5 = 0: wrist singularity
    with pytest.raises(ValueError, match="singularity"):
        robot.joint_rates(q_sing, np.ones(6))
    with pytest.raises(ValueError, match="singularity"):
        robot.joint_accelerations(q_sing, None, np.ones(6), np.ones(6))
    q = np.array([0.3, -0.6, 1.2, 0.4, 0.9, -0.3])
    with pytest.raises(ValueError, match="singularity"):
        robot.joint_rates(q, np.ones(6), cond_max=1.0)
    with pytest.raises(ValueError, match="inconsistent"):
        robot.joint_accelerations(q, np.ones(6), np.zeros(6), np.zeros(6))
    with pytest.raises(ValueError, match="xdot"):
        robot.joint_rates(q, np.ones(5))
    three = DHChain(alpha=[0, 0, 0], a=[1, 1, 1], d=[0, 0, 0], offset=[0, 0, 0], qlim=[[-1, 1]] * 3)
    with pytest.raises(ValueError, match="6x6"):
        three.joint_rates([0.1, 0.2, 0.3], np.ones(6))


# --------------------------------------------------------------------------- bad inputs
GOOD = dict(
    alpha=[0.0, 0.5], a=[1.0, 1.0], d=[0.0, 0.1], offset=[0.0, 0.0], qlim=[[-1, 1], [-2, 2]]
)


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(a=[1.0, 1.0, 1.0]), "length"),
        (dict(alpha=[]), "non-empty"),
        (dict(d=[[0.0, 0.1]]), "1-D"),
        (dict(qlim=[[-1, 1]]), "shape"),
        (dict(qlim=[[1, 1], [-2, 2]]), "lo < hi"),
        (dict(qlim=[[-1, 1], [2, -2]]), "lo < hi"),
        (dict(alpha=[0.0, np.nan]), "NaN"),
        (dict(qlim=[[-1, np.inf], [-2, 2]]), "NaN or inf"),
        (dict(convention="craig"), "convention"),
    ],
)
def test_chain_validation(change, match) -> None:
    with pytest.raises(ValueError, match=match):
        DHChain(**{**GOOD, **change})


def test_bad_call_inputs(robot: DHChain) -> None:
    with pytest.raises(ValueError, match="shape"):
        robot.fk(np.zeros(5))
    with pytest.raises(ValueError, match="shape"):
        robot.fk(np.zeros((2, 3, 6)))
    with pytest.raises(ValueError, match="NaN"):
        robot.jacobian(np.array([0, 0, np.nan, 0, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        robot.jacobian_dot(np.zeros(6), np.zeros((2, 6)))
    T = robot.fk(np.zeros(6))
    with pytest.raises(ValueError, match=r"\(4, 4\)"):
        robot.ik(T[:3], np.zeros(6))
    bad = T.copy()
    bad[:3, :3] *= 2.0
    with pytest.raises(ValueError, match="rotation"):
        robot.ik(bad, np.zeros(6))
    with pytest.raises(ValueError, match="q0"):
        robot.ik(T, np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"\(N, 4, 4\)"):
        robot.ik_path(T, np.zeros(6))
    with pytest.raises(ValueError, match="NaN"):
        pose_from_xyz_rpy([0, 0, np.nan], [0, 0, 0])
    with pytest.raises(ValueError, match="shape"):
        xyz_rpy_from_pose(np.eye(3))


def test_chain_is_immutable(robot: DHChain) -> None:
    with pytest.raises(ValueError):
        robot.alpha[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.name = "x"  # type: ignore[misc]


# ------------------------------------------------------------------------ pose helpers
def test_xyz_rpy_round_trip_and_spatialmath() -> None:
    rng = np.random.default_rng(8)
    xyz = rng.normal(size=(50, 3))
    rpy = rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], size=(50, 3))
    T = pose_from_xyz_rpy(xyz, rpy)
    for Ti, xi, ri in zip(T, xyz, rpy):
        np.testing.assert_allclose(Ti[:3, :3], sm_base.rpy2r(ri, order="zyx"), atol=1e-12)
        np.testing.assert_allclose(Ti, pose_from_xyz_rpy(xi, ri), atol=0)
    xyz2, rpy2 = xyz_rpy_from_pose(T)
    np.testing.assert_allclose(xyz2, xyz, atol=0)
    np.testing.assert_allclose(rpy2, rpy, atol=1e-12)
    for pitch in (np.pi / 2, -np.pi / 2):  # gimbal lock: roll folded into yaw, pose preserved
        T = pose_from_xyz_rpy([1.0, 2.0, 3.0], [0.4, pitch, -0.3])
        _, r = xyz_rpy_from_pose(T)
        assert r[0] == 0.0
        np.testing.assert_allclose(pose_from_xyz_rpy([1.0, 2.0, 3.0], r), T, atol=1e-12)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.3, 2.0, np.pi - 1e-8, np.pi])
def test_rotvec_from_matrix(angle: float) -> None:
    k = np.array([0.2, -0.5, 0.8]) / np.linalg.norm([0.2, -0.5, 0.8])
    w = rotvec_from_matrix(rodrigues(angle * k))
    if angle == np.pi:  # +-k both valid at pi
        w = w * np.sign(w @ k)
    np.testing.assert_allclose(w, angle * k, atol=1e-9)
