"""waypoints_min_time: closed-form rest chain, Ruckig chain and TOPP-RA on the same inputs."""

import numpy as np
import pytest

import optitraj as ot
from optitraj.certification import toppra_to_trajectory
from optitraj.curves import min_time_rest_to_rest, rest_to_rest_peak_factors


def _case(q, **lim):
    limits = {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0, **lim}
    return ot.parse_spec({"name": "w", "cases": [{"name": "w", "kind": "waypoints_min_time",
                                                   "positions": q, "limits": limits}]}).cases[0]


Q = np.random.default_rng(0).uniform(-1, 1, (5, 3)).round(3).tolist()


def test_min_time_rest_to_rest_closed_form():
    fv, fa, fj = rest_to_rest_peak_factors(5)
    T = min_time_rest_to_rest([2.0], 1.0, 1.0, None, 5)[0]
    assert T == pytest.approx(max(fv * 2.0, np.sqrt(fa * 2.0)))
    assert min_time_rest_to_rest([0.0], 1.0, 1.0, 1.0)[0] == 0.0


def test_rest_chain_touches_a_limit_on_every_segment():
    r = ot.solve(_case(Q), "min_time_rest_chain")
    assert r.status == ot.Status.OPTIMAL and r.certified
    tr = r.trajectory
    lim = r.limits.for_joints(3)
    for s in range(tr.n_segments):
        seg = ot.Trajectory(tr.breaks[s:s + 2], tr.coeffs[s:s + 1])
        pk = ot.exact_peaks(seg)
        ratio = max(np.max(pk["velocity"] / lim.velocity), np.max(pk["acceleration"] / lim.acceleration),
                    np.max(pk["jerk"] / lim.jerk))
        assert ratio == pytest.approx(1.0, abs=1e-9)
    # shorter durations would break a limit: stretch by 0.999 and check it fails
    fast = ot.waypoint_polynomial(tr.breaks * 0.999, np.array(Q), 5)
    assert not ot.verify(fast, r.limits).certified


def test_ruckig_chain_passes_waypoints_and_is_certified():
    r = ot.solve(_case(Q), "ruckig_chain")
    assert r.certified, r.message
    assert r.verification.condition_error < 1e-9
    rc = ot.solve(_case(Q), "min_time_rest_chain")
    assert r.duration_s < rc.duration_s  # time-optimal jerk-limited vs polynomial rest chain


def test_toppra_path_exact_conversion_and_honest_certificate():
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    way = np.array(Q)
    path = ta.SplineInterpolator(np.linspace(0, 1, len(Q)), way)
    inst = algo.TOPPRA([constraint.JointVelocityConstraint(np.array([[-1, 1]] * 3)),
                        constraint.JointAccelerationConstraint(np.array([[-2, 2]] * 3))], path,
                       parametrizer="ParametrizeConstAccel")
    out = inst.compute_trajectory()
    tr = toppra_to_trajectory(out)
    t = np.linspace(0, out.duration, 2001)
    for k in range(3):
        np.testing.assert_allclose(tr.sample(t, k), out(t, k), atol=1e-9)
    r = ot.solve(_case(Q), "toppra_path")
    assert r.status.ok and r.verification.method == "exact"
    assert "jerk" in r.message  # it cannot take the jerk limit, and says so


def test_position_limits_on_waypoints_are_infeasible_with_reason():
    r = ot.solve(_case(Q, position=[-0.5, 0.5]), "min_time_rest_chain")
    assert r.status == ot.Status.INFEASIBLE and "outside its position limits" in r.message


def test_spec_requires_rate_limits():
    with pytest.raises(ot.SpecError) as info:
        ot.parse_spec({"name": "w", "cases": [{"name": "w", "kind": "waypoints_min_time",
                                               "positions": [0, 1], "limits": {"jerk": 1.0}}]})
    msgs = [str(i) for i in info.value.issues]
    assert any(m.startswith("cases[0].limits.velocity: required") for m in msgs)
    assert any(m.startswith("cases[0].limits.acceleration: required") for m in msgs)


def test_concatenate():
    a = ot.boundary_polynomial([[0, 0, 0]], [[1, 0, 0]], 1.0)
    b = ot.boundary_polynomial([[1, 0, 0]], [[0, 0, 0]], 2.0, degree=3)
    from optitraj.trajectory import concatenate

    c = concatenate([a, b])
    assert c.duration == 3.0 and c.coeffs.shape == (2, 1, 6)
    np.testing.assert_allclose(c.sample(np.array([2.0])), b.sample(np.array([1.0])))
