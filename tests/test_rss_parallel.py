"""6-RSS robot of paper 001: IK closes the loop, Jacobian vs finite differences, joint
jerk vs differentiation of IK, and power balance of the virtual-work dynamics."""

import numpy as np

from optitraj.robots.rss_parallel import JointJet, RSSParallel

ROB = RSSParallel()
RNG = np.random.default_rng(1)


def random_poses(n):
    return np.column_stack([RNG.uniform(-0.35, 0.35, n), RNG.uniform(-0.04, 0.04, n),
                            RNG.uniform(-1.01, -0.96, n),
                            *np.deg2rad(RNG.uniform(-30, 30, (3, n)))])


def test_ik_closes_loop_both_branches():
    X = random_poses(200)
    for br in (1, -1):
        th = ROB.ik(tuple(X.T), branch=br)
        assert np.all(ROB.reach_margin(tuple(X.T)) > 0)
        assert np.max(np.abs(ROB.loop_residual(tuple(X.T), th))) < 1e-10


def test_printed_eq2_is_the_working_branch_formula():
    X = random_poses(50)
    th = np.array(ROB.ik(tuple(X.T)))
    for i in range(6):
        E, F, G = ROB.ik_coefficients(tuple(X.T), i)
        # eq. (2) as printed (the - root): 2 atan((-E - sqrt(E^2 - G^2 + F^2)) / (G - F))
        t2 = 2 * np.arctan((-E - np.sqrt(E**2 - G**2 + F**2)) / (G - F))
        d = np.angle(np.exp(1j * (t2 - th[i])))
        assert np.max(np.abs(d)) < 1e-9


def test_jacobian_matches_finite_differences():
    for x in random_poses(10):
        J = ROB.jacobian(x)
        Jfd = np.zeros((6, 6))
        h = 1e-6
        for c in range(6):
            e = np.zeros(6)
            e[c] = h
            Jfd[:, c] = (np.array(ROB.ik(x + e)) - np.array(ROB.ik(x - e))) / (2 * h)
        assert np.allclose(J, Jfd, rtol=1e-6, atol=1e-7)


def pose_path(t):
    """A smooth test trajectory of the pose and its first four derivatives (analytic)."""
    A = np.array([0.2, 0.03, 0.02, 0.3, -0.25, 0.2])
    w = np.array([9.0, 13.0, 17.0, 11.0, 7.0, 15.0])
    c = np.array([0.0, 0.0, -0.98, 0.0, 0.0, 0.0])
    out = []
    for r in range(5):
        out.append(c * (r == 0) + A * w**r * np.sin(w * t[:, None] + r * np.pi / 2))
    return out


def test_joint_velocity_acceleration_jerk_match_differentiated_ik():
    jet = JointJet(ROB)
    t = np.linspace(0, 0.4, 4001)
    x = pose_path(t)
    out = jet(*x[:4])
    th = np.unwrap(out["theta"], axis=0)
    dt = t[1] - t[0]
    for r, key in ((1, "velocity"), (2, "acceleration"), (3, "jerk")):
        d = th.copy()
        for _ in range(r):
            d = np.gradient(d, dt, axis=0, edge_order=2)
        sl = slice(20, -20)
        err = np.abs(d[sl] - out[key][sl]).max() / np.abs(out[key][sl]).max()
        assert err < 2e-3, (key, err)
    # eq. (4): velocity is J x'
    J = ROB.jacobian_batch(x[0], out["theta"])
    v = np.einsum("nij,nj->ni", J, x[1])
    assert np.allclose(v, out["velocity"], rtol=1e-10, atol=1e-10)


def test_power_balance_of_virtual_work_dynamics():
    jet = JointJet(ROB)
    t = np.linspace(0, 0.4, 2001)
    x = pose_path(t)
    out = jet(*x[:4])
    tau = out["torque"]
    power = np.sum(tau * out["velocity"], axis=1)
    KE, PE = ROB.energy(tuple(x[0].T), tuple(x[1].T), tuple(out["theta"].T),
                        tuple(out["velocity"].T))
    dE = np.gradient(KE + PE, t, edge_order=2)
    sl = slice(5, -5)
    rel = np.abs(power[sl] - dE[sl]).max() / np.abs(power[sl]).max()
    assert rel < 1e-4, rel


def test_numeric_and_casadi_torques_agree():
    jet = JointJet(ROB)
    t = np.linspace(0, 0.2, 7)
    x = pose_path(t)
    out = jet(*x[:4])
    tau = ROB.torques(tuple(x[0].T), tuple(x[1].T), tuple(x[2].T), tuple(out["theta"].T),
                      tuple(out["velocity"].T), tuple(out["acceleration"].T))
    assert np.allclose(np.array(tau).T, out["torque"], rtol=1e-9, atol=1e-9)


def test_unreachable_pose_reports_negative_margin():
    far = (0.0, 0.0, -2.5, 0.0, 0.0, 0.0)
    assert np.all(ROB.reach_margin(far) < 0)
    with np.errstate(invalid="ignore"):
        assert np.all(np.isnan(ROB.ik(far)))
