"""Cartesian PUMA560 planning (paper 002 §5.3): IK accuracy, exact rates, quintic vs septic."""

import numpy as np
import pytest

import optitraj as ot
from optitraj.robots.puma560 import puma560

ROOT = __import__("pathlib").Path(__file__).parent.parent


@pytest.fixture(scope="module")
def results():
    spec = ot.load_spec(ROOT / "problems" / "puma560_polynomial_cartesian.yaml")
    return {r.name: r for r in ot.solve(spec)}


def test_both_certified_and_ik_closes(results):
    for r in results.values():
        assert r.ok and r.verification.method == "sampled"
        assert r.metrics["ik_max_position_error_m"] < 1e-9
        assert r.metrics["ik_max_rotation_error_rad"] < 1e-9


def test_end_effector_follows_the_line(results):
    robot = puma560(joint_limits="corke")
    r = results["quintic"]
    T = robot.fk(r.trajectory.position[::50])
    p = T[:, :3, 3]
    d = p[-1] - p[0]
    # distance of every sample from the line E-F
    rel = p - p[0]
    off = np.linalg.norm(rel - np.outer(rel @ d / (d @ d), d), axis=1)
    assert np.max(off) < 1e-9


def test_joint_rates_match_finite_differences(results):
    tr = results["septic"].trajectory
    t, q = tr.t, tr.position
    fd_v = np.gradient(q, t, axis=0)
    fd_a = np.gradient(tr.velocity, t, axis=0)
    sl = slice(5, -5)
    assert np.max(np.abs(fd_v[sl] - tr.velocity[sl])) < 1e-5
    assert np.max(np.abs(fd_a[sl] - tr.acceleration[sl])) < 1e-4
    np.testing.assert_allclose(tr.velocity[[0, -1]], 0.0, atol=1e-12)


def test_quintic_is_gentler_than_septic_as_the_paper_claims(results):
    q, s = results["quintic"].metrics, results["septic"].metrics
    assert q["mean_peak_velocity"] < s["mean_peak_velocity"]
    assert q["mean_peak_acceleration"] < s["mean_peak_acceleration"]
    # for a pure time-scaling the ratio would be 15/8 : 35/16 = 0.857 (velocity); the joint
    # map bends it only slightly
    assert q["mean_peak_velocity"] / s["mean_peak_velocity"] == pytest.approx(6 / 7, abs=0.03)


def test_unreachable_pose_is_infeasible_not_a_crash():
    spec = ot.parse_spec({"name": "far", "cases": [{
        "name": "far", "kind": "cartesian", "duration": 2.0, "samples": 21,
        "start": {"xyz": [0.48, -0.05, 0.18], "rpy": [0.25, 0.97, 0.76]},
        "end": {"xyz": [3.0, 0.0, 0.0], "rpy": [0, 0, 0]},
        "q_seed": [0.2, -0.6, 0.4, 0.3, -0.8, 0.1]}]})
    r = ot.solve(spec)[0]
    assert r.status == ot.Status.INFEASIBLE and "inverse kinematics" in r.message
