"""The door model's joint jet stays finite off the workspace (issue 33 item 6).

IPOPT's trial steps in the door allocation NLP can place the platform where a chain cannot
reach: ``acos(-G/R)`` of eq. (2) and its derivatives are NaN there, and CasADi printed
``alloc:nlp_g failed: NaN detected`` during ``problems/parallel_robot_door.yaml``. The jet clips
the acos argument (the reach constraint keeps accepted poses far inside the clip).
"""

import numpy as np

from optitraj.robots.rss_parallel import JointJet, RSSParallel

ROB = RSSParallel()


def _jet_at(pose):
    x0 = np.asarray(pose, float)[None, :]
    x1 = np.full((1, 6), 0.3)
    return JointJet(ROB)(x0, x1, np.full((1, 6), 2.0), np.full((1, 6), 5.0))


def test_jet_finite_at_an_unreachable_pose():
    far = [0.0, 0.0, -3.0, 0.0, 0.0, 0.0]  # 3 m below the base: no chain reaches it
    assert np.all(ROB.reach_margin(tuple(np.array(far)[:, None])) < 0)
    with np.errstate(invalid="ignore"):
        assert np.all(np.isnan(ROB.ik(tuple(np.array(far)[:, None]))))  # numeric IK says so
    out = _jet_at(far)
    for name, values in out.items():
        assert np.all(np.isfinite(values)), name
    assert np.all(out["reach"] > 1)  # ... and the reach constraint rejects the point


def test_jet_unchanged_inside_the_workspace():
    pose = np.array([0.1, 0.02, -0.98, 0.1, -0.05, 0.2])
    out = _jet_at(pose)
    th = np.array(ROB.ik(tuple(pose[:, None])))[:, 0]
    np.testing.assert_allclose(out["theta"][0], th, atol=1e-12)
    assert np.all(out["reach"] < 0.9)
