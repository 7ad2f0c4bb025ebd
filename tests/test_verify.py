"""Exact verification against dense sampling, brute force and scipy quadrature."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from optitraj.curves import boundary_polynomial, waypoint_polynomial
from optitraj.metrics import kappa_jerk, overshoot
from optitraj.trajectory import SampledTrajectory, Trajectory
from optitraj.verify import (
    Limits,
    Violation,
    exact_peaks,
    real_roots_in_unit,
    time_scale_to_fit,
    verify,
)


@pytest.mark.parametrize("degs", [3, 5, 7, [5, 7, 5], [5, 3, 5]])
def test_exact_peaks_agree_with_1e5_dense_samples(degs):
    tr = waypoint_polynomial([0, 4, 6, 10], [0, 0.87, 1.74, 2.27], degs)
    pk = exact_peaks(tr)
    t = np.unique(np.r_[np.linspace(0, 10, 100_001), tr.breaks])
    for k, name in enumerate(("position", "velocity", "acceleration", "jerk")):
        dense = np.max(np.abs(tr.sample(t, k)), axis=0)
        # exact >= dense always; and dense converges to it
        assert np.all(pk[name] >= dense - 1e-12)
        np.testing.assert_allclose(pk[name], dense, rtol=1e-6)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_random_piecewise_extrema_never_below_dense(seed):
    rng = np.random.default_rng(seed)
    S, n, K = rng.integers(1, 5), rng.integers(1, 4), rng.integers(2, 9)
    tr = Trajectory(np.cumsum(np.r_[0.0, rng.uniform(0.1, 3, S)]), rng.normal(size=(S, n, K)))
    pk = exact_peaks(tr)
    # random pieces are discontinuous: include the left limits at the breakpoints
    t = np.unique(np.r_[np.linspace(tr.t0, tr.tf, 20001), tr.breaks, tr.breaks[1:] - 1e-12])
    for k, name in enumerate(("position", "velocity", "acceleration", "jerk")):
        dense = np.max(np.abs(tr.sample(t, k)), axis=0)
        assert np.all(pk[name] >= dense * (1 - 1e-12) - 1e-12)
        np.testing.assert_allclose(pk[name], dense, rtol=1e-4, atol=1e-9)


def test_roots_match_numpy():
    rng = np.random.default_rng(4)
    c = rng.normal(size=(200, 6))
    ours = real_roots_in_unit(c)
    for row, r in zip(c, ours):
        ref = np.roots(row[::-1])
        ref = ref[(np.abs(ref.imag) < 1e-9) & (ref.real >= 0) & (ref.real <= 1)].real
        for x in ref:
            assert np.min(np.abs(r - x)) < 1e-8


def test_limits_violation_location_and_scale():
    tr = waypoint_polynomial([0, 4, 6, 10], [0, 0.87, 1.74, 2.27], 5)
    v = verify(tr, Limits(velocity=0.5, acceleration=1.0))
    assert not v.certified
    worst = {x.quantity: x for x in v.violations}
    assert worst["velocity"].time == pytest.approx(5.0, abs=1e-9)  # mid of the 2-s segment
    assert worst["velocity"].ratio == pytest.approx(0.815625 / 0.5)
    s = time_scale_to_fit(v)
    tr2 = waypoint_polynomial(np.array([0, 4, 6, 10]) * s, [0, 0.87, 1.74, 2.27], 5)
    v2 = verify(tr2, Limits(velocity=0.5, acceleration=1.0))
    assert v2.certified and v2.worst_ratio == pytest.approx(1.0, abs=1e-9)


def test_position_limits_and_conditions():
    tr = boundary_polynomial([[0.0, 6.0, 0.0]], [[1.0, 0.0, 0.0]], 1.0, 5)  # overshoots to 1.46
    v = verify(tr, Limits(position=[[-1.0, 1.0]]))
    assert not v.certified and v.violations[0].quantity == "position"
    ov = overshoot(tr)
    assert ov.percent[0] > 0 and not ov.monotone[0]
    ok = verify(tr, conditions=[(0.0, 1, np.array([6.0])), (1.0, 0, np.array([1.0]))])
    assert ok.certified and ok.condition_error < 1e-12
    bad = verify(tr, conditions=[(1.0, 0, np.array([1.1]))])
    assert not bad.certified


def test_kappa_jerk_matches_quad():
    tr = waypoint_polynomial([0, 4, 6, 10], [[0, 1], [0.87, 0.5], [1.74, 0.2], [2.27, 0.0]], [5, 7, 5])
    def f(t, j):
        return float(tr.sample(np.array([t]), 3)[0, j] ** 2)
    integ = [sum(quad(f, a, b, args=(j,), epsabs=1e-12)[0] for a, b in zip(tr.breaks[:-1], tr.breaks[1:]))
             for j in range(2)]
    assert kappa_jerk(tr) == pytest.approx(np.sqrt(np.mean(integ)), rel=1e-9)


def test_sampled_verification_is_labelled():
    t = np.linspace(0, 1, 101)
    s = SampledTrajectory(t, np.sin(3 * t), 3 * np.cos(3 * t))
    v = verify(s, Limits(velocity=2.5))
    assert v.method == "sampled" and v.resolution == pytest.approx(0.01)
    assert not v.certified and v.violations[0].time == 0.0


def test_limits_validation_broadcast_and_dict():
    with pytest.raises(ValueError, match="lower < upper"):
        Limits(position=[[1.0, 0.0]])
    with pytest.raises(ValueError, match="position limits must be"):
        Limits(position=[0.0, 1.0, 2.0])
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="velocity limits must be > 0"):
            Limits(velocity=[1.0, bad])
    lim = Limits(position=[-1.0, 2.0], velocity=3.0, jerk=[4.0, 5.0])
    b = lim.for_joints(2)
    assert b.position.tolist() == [[-1.0, 2.0], [-1.0, 2.0]] and b.velocity.tolist() == [3.0, 3.0]
    assert b.acceleration is None and b.jerk.tolist() == [4.0, 5.0]
    assert b.to_dict() == {"position": [[-1.0, 2.0], [-1.0, 2.0]], "velocity": [3.0, 3.0],
                           "acceleration": None, "jerk": [4.0, 5.0]}
    assert Limits().empty and not lim.empty
    with pytest.raises(ValueError):  # read-only: a certificate's limits cannot be edited
        b.velocity[0] = 10.0


def test_violation_messages_and_the_verification_record():
    # q1 = 3 t^2 - 2 t^3 on [0, 1] (rest to rest, peak velocity 1.5 at t = 0.5)
    tr = Trajectory([0.0, 1.0], [[[0.0, 0.0, 3.0, -2.0], [0.5, 0.0, 0.0, 0.0]]], ("a", "b"))
    v = verify(tr, Limits(position=[[-0.5, 0.8], [-1.0, 1.0]], velocity=[1.2, 1.0],
                          acceleration=10.0, jerk=[20.0, 1.0]))
    assert not v.certified and v.method == "exact" and v.resolution is None
    msgs = [x.describe() for x in v.violations]
    # worst first: position (1 - 0.15) / 0.65 = 1.3077 (distance from the range centre over
    # the half-range), then velocity 1.5 / 1.2 = 1.25
    assert msgs == ["position of a reaches 1 at t=1 s, outside its limit 0.8",
                    "velocity of a reaches 1.5 at t=0.5 s, limit 1.2 (ratio 1.25)"]
    pos = v.violations[0]
    assert pos.ratio == pytest.approx((1.0 - 0.15) / 0.65) and pos.limit == 0.8
    low = verify(tr, Limits(position=[[0.2, 2.0], [-1.0, 1.0]]))
    assert low.violations[0].describe() == "position of a reaches 0 at t=0 s, outside its limit 0.2"
    assert v.worst_ratio == pytest.approx(0.85 / 0.65) and v.max_violation == pytest.approx(0.2 / 0.65)
    d = v.to_dict()
    assert d["certified"] is False and d["method"] == "exact" and d["resolution_s"] is None
    assert d["peaks"]["velocity"] == pytest.approx([1.5, 0.0])
    assert d["peak_times"]["velocity"][0] == pytest.approx(0.5)
    assert d["position_range"] == [pytest.approx([0.0, 0.5]), pytest.approx([1.0, 0.5])]
    assert d["ratios"]["jerk"] == pytest.approx([12.0 / 20.0, 0.0])
    assert [x["quantity"] for x in d["violations"]] == ["position", "velocity"]
    ok = verify(tr, Limits(velocity=1.5))
    assert ok.certified and ok.violations == () and ok.max_violation == 0.0
    assert ok.worst_ratio == pytest.approx(1.0)
    none = verify(tr)  # no limits: nothing to exceed
    assert none.certified and none.ratios == {} and none.worst_ratio == 0.0 and none.max_violation == 0.0
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):  # a certificate cannot be edited
        v.violations[0].ratio = 0.5
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.certified = True


def test_continuity_and_condition_checks():
    # two pieces that join in position but not in velocity (1 vs 2)
    tr = Trajectory([0.0, 1.0, 2.0], [[[0.0, 1.0]], [[1.0, 2.0]]])
    assert verify(tr, continuity_order=0).certified
    bad = verify(tr, continuity_order=1)
    assert not bad.certified and bad.condition_error == pytest.approx(0.5)
    assert bad.notes == ("conditions/continuity not met: max relative error 0.5",)
    assert verify(tr, continuity_order=[0]).certified and not verify(tr, continuity_order=[1]).certified
    # three C2 pieces: each join is checked against ITS next piece
    smooth = waypoint_polynomial([0, 1, 3, 4], [0.0, 1.0, -0.5, 0.2], 5)
    assert smooth.n_segments == 3 and verify(smooth, continuity_order=2).certified
    assert verify(smooth, continuity_order=[2, 2]).condition_error < 1e-9
    c = [(2.0, 0, np.array([3.0])), (0.5, 1, np.array([np.nan]))]
    assert verify(tr, conditions=c).certified
    off = verify(tr, conditions=[(2.0, 0, np.array([3.3]))])
    assert off.condition_error == pytest.approx(0.3 / 3.3) and not off.certified  # relative to 3.3


def test_time_scale_to_fit_is_the_exact_stretch():
    tr = waypoint_polynomial([0, 4, 6, 10], [0, 0.87, 1.74, 2.27], 5)
    v = verify(tr, Limits(velocity=2.0, acceleration=0.5, jerk=0.1))
    r = {k: float(np.max(x)) for k, x in v.ratios.items()}
    assert time_scale_to_fit(v) == pytest.approx(max(r["velocity"], r["acceleration"] ** 0.5,
                                                     r["jerk"] ** (1 / 3)))
    assert time_scale_to_fit(verify(tr, Limits(velocity=10.0))) == 1.0


def test_roots_in_unit_are_only_roots_and_none_of_a_constant():
    # the converse of test_roots_match_numpy: nothing but (real parts of) roots in [0, 1], and
    # a constant or zero polynomial (a linear x: its extremes are the ends) has none
    rng = np.random.default_rng(5)
    c = np.vstack([rng.normal(size=(100, 6)), [[2.0, 0, 0, 0, 0, 0], [0.0] * 6, [0.5, -1.0, 0, 0, 0, 0]]])
    ours = real_roots_in_unit(c)
    assert ours[100].size == 0 and ours[101].size == 0
    np.testing.assert_allclose(ours[102], [0.5])
    for row, r in zip(c[:100], ours[:100]):
        ref = np.roots(row[::-1])
        assert np.all((r >= 0.0) & (r <= 1.0))
        for x in r:
            assert np.min(np.abs(ref.real - x)) < 1e-8


def test_limits_are_inclusive_a_peak_exactly_on_the_limit_is_certified():
    # q = 2t - t^2 on [0, 2]: position peaks at exactly 1 (t = 1), |velocity| at exactly 2
    # (both ends); with no tolerance at all (rtol=0) touching a limit is not violating it
    tr = Trajectory([0.0, 2.0], [[[0.0, 2.0, -1.0]]], ("j",))
    v = verify(tr, Limits(position=[[-1.0, 1.0]], velocity=2.0), rtol=0.0)
    assert v.certified and v.violations == ()
    assert v.ratios["position"][0] == 1.0 and v.ratios["velocity"][0] == 1.0
    over = verify(tr, Limits(position=[[-1.0, 0.999]], velocity=1.999), rtol=0.0)
    assert {x.quantity for x in over.violations} == {"position", "velocity"}


def test_conditions_are_met_up_to_rounding_also_where_the_target_is_zero():
    # a rest-to-rest quintic over 0.3 s ends at velocity -2e-14 and acceleration -3e-13, not
    # exactly 0: the check scales the error by max(1, |target|), so a zero target is met to
    # the absolute tolerance (a relative error would be infinite)
    tr = boundary_polynomial([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], 0.3, 5)
    end = np.array([0.3])
    assert tr.sample(end, 1, clip=False)[0, 0] != 0.0 and tr.sample(end, 2, clip=False)[0, 0] != 0.0
    cond = [(0.3, 0, np.array([1.0])), (0.3, 1, np.array([0.0])), (0.3, 2, np.array([0.0]))]
    v = verify(tr, conditions=cond)
    assert v.certified and 0.0 < v.condition_error < 1e-9 and v.notes == ()
    assert not verify(tr, conditions=[(0.3, 1, np.array([1e-3]))]).certified
    # met exactly and no tolerance at all: certified, and no "not met" note
    exact = Trajectory([0.0, 2.0], [[[0.0, 2.0, -1.0]]], ("j",))
    e = verify(exact, conditions=[(0.0, 0, np.array([0.0])), (2.0, 1, np.array([-2.0]))], atol=0.0)
    assert e.certified and e.condition_error == 0.0 and e.notes == ()


def test_violations_come_worst_first_and_max_violation_counts_every_limit():
    tr = waypoint_polynomial([0, 4, 6, 10], [0, 0.87, 1.74, 2.27], 5)  # peak v 0.815625
    pk = exact_peaks(tr)
    lim = Limits(velocity=pk["velocity"][0] / 1.5, acceleration=pk["acceleration"][0] / 1.2,
                 jerk=pk["jerk"][0] / 2.0)
    v = verify(tr, lim)
    assert [x.quantity for x in v.violations] == ["jerk", "velocity", "acceleration"]
    assert [x.ratio for x in v.violations] == pytest.approx([2.0, 1.5, 1.2])
    assert v.max_violation == pytest.approx(1.0) and v.worst_ratio == pytest.approx(2.0)
    only_v = verify(tr, Limits(velocity=pk["velocity"][0] / 1.25))
    assert only_v.max_violation == pytest.approx(0.25)


def test_limits_messages_and_immutability():
    import dataclasses

    with pytest.raises(ValueError, match=r"^velocity limits: 2 values for 3 joints \(give one"):
        Limits(velocity=[1.0, 2.0]).for_joints(3)
    with pytest.raises(ValueError, match=r"^jerk limits must be one number or one per joint, got shape \(1, 2\)$"):
        Limits(jerk=[[1.0, 2.0]])
    with pytest.raises(ValueError, match="with lower < upper"):
        Limits(position=[[1.0, 1.0]])  # an empty range
    lim = Limits(velocity=1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        lim.velocity = np.array([5.0])
    v = verify(Trajectory([0.0, 1.0], [[[0.0, 1.0]]]), lim)
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.extrema.peak = {}


@settings(max_examples=30, deadline=None)
@given(k=st.integers(-9, 9), seed=st.integers(0, 50))
def test_exact_extrema_scale_with_the_trajectory(k, seed):
    # q -> c q scales every extremum by c exactly (up to rounding), in any unit: micrometres
    # or kilometres; the root finder's "negligible coefficient" test is relative
    # (rest at the waypoints: the velocity and acceleration extremes lie inside the segments)
    rng = np.random.default_rng(seed)
    tr = waypoint_polynomial(np.cumsum(np.r_[0.0, rng.uniform(0.5, 2.0, 3)]), rng.normal(size=(4, 2)), 5)
    c = 10.0 ** k
    big = Trajectory(tr.breaks, tr.coeffs * c)
    a, b = verify(tr).extrema, verify(big).extrema
    for name in ("position", "velocity", "acceleration", "jerk"):
        np.testing.assert_allclose(b.peak[name], c * a.peak[name], rtol=1e-9)
        np.testing.assert_allclose(b.minimum[name], c * a.minimum[name], rtol=1e-9, atol=1e-12 * c)
        np.testing.assert_allclose(b.maximum[name], c * a.maximum[name], rtol=1e-9, atol=1e-12 * c)


def test_extremum_times_against_dense_sampling():
    # a C2 spline (continuous up to acceleration: no one-sided values at the joins)
    rng = np.random.default_rng(11)
    tr = waypoint_polynomial(np.cumsum(np.r_[0.0, rng.uniform(0.5, 2.0, 4)]),
                             rng.normal(size=(5, 3)), 5)
    ex = verify(tr).extrema
    t = np.union1d(np.linspace(tr.t0, tr.tf, 200_001), tr.breaks)
    for k, name in enumerate(("position", "velocity", "acceleration")):
        x = tr.sample(t, k)
        np.testing.assert_allclose(ex.minimum_time[name], t[np.argmin(x, axis=0)], atol=1e-4)
        np.testing.assert_allclose(ex.maximum_time[name], t[np.argmax(x, axis=0)], atol=1e-4)
        np.testing.assert_allclose(ex.minimum[name], x.min(axis=0), rtol=1e-8, atol=1e-12)


def test_continuity_at_a_join_where_the_derivatives_are_zero():
    # two rest-to-rest quintics joined at rest: the left piece ends at v, a ~ 1e-14 (rounding),
    # the right starts at exactly 0; the join is continuous to the absolute tolerance there
    from optitraj.trajectory import concatenate

    a = boundary_polynomial([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], 0.3, 5)
    b = boundary_polynomial([[1.0, 0.0, 0.0]], [[0.2, 0.0, 0.0]], 0.7, 5)
    assert a.sample(np.array([0.3]), 1, clip=False)[0, 0] != 0.0
    v = verify(concatenate([a, b]), continuity_order=2)
    assert v.certified and v.condition_error < 1e-9 and v.notes == ()


def test_sampled_checks_join_the_certificate_without_claiming_exactness():
    # a limit the exact check cannot see (e.g. torque), checked on samples: its excess must
    # decide `certified`, appear as a violation with the sample's joint/time/value, raise the
    # worst ratio, and be said to be sampled (never "exact") in the notes and the JSON
    from optitraj.verify import SampledCheck, with_sampled

    traj = Trajectory([0.0, 1.0], np.array([[[0.0, 0.5, 0.0, 0.0]], [[0.0, -0.4, 0.0, 0.0]]]).reshape(1, 2, 4),
                         ("a", "b"))
    ver = verify(traj, Limits(velocity=np.array([1.0, 1.0])))
    assert ver.certified and ver.worst_ratio == pytest.approx(0.5)
    ok = SampledCheck("torque", "N m", 1e-3, 1001, np.array([3.0, 1.0]), np.array([0.2, 0.7]),
                      np.array([4.0, 2.0]), np.array([0.75, 0.5]))
    bad = SampledCheck("torque", "N m", 1e-3, 1001, np.array([3.0, 2.5]), np.array([0.2, 0.7]),
                       np.array([4.0, 2.0]), np.array([0.75, 1.25]))
    assert with_sampled(ver, []) is ver
    good = with_sampled(ver, [ok], ("a", "b"))
    assert good.certified and good.method == ver.method and good.violations == ()
    assert good.worst_ratio == pytest.approx(0.75) and good.max_violation == 0.0
    np.testing.assert_array_equal(good.ratios["torque"], [0.75, 0.5])
    np.testing.assert_array_equal(good.ratios["velocity"], ver.ratios["velocity"])
    assert good.notes[-1] == ("torque checked by sampling (1001 samples, every 0.001 s at most; not a proof "
                              "between samples), worst ratio 0.75; the other limits exactly")
    out = with_sampled(ver, [bad], ("a", "b"))
    assert not out.certified and out.worst_ratio == pytest.approx(1.25)
    assert out.max_violation == pytest.approx(0.25)
    (v,) = out.violations
    assert (v.quantity, v.joint, v.time, v.value, v.limit, v.ratio) == ("torque", "b", 0.7, 2.5, 2.0, 1.25)
    d = out.to_dict()
    assert d["certified"] is False and d["sampled"] == [{
        "quantity": "torque", "unit": "N m", "method": "sampled", "resolution_s": 1e-3, "samples": 1001,
        "worst_ratio": 1.25, "peaks": [3.0, 2.5], "peak_times": [0.2, 0.7], "limits": [4.0, 2.0],
        "ratios": [0.75, 1.25]}]
    # the worst violation comes first; the exact part's own violations are kept
    fast = verify(traj, Limits(velocity=np.array([0.45, 1.0])))
    both = with_sampled(fast, [bad], ("a", "b"))
    assert [x.quantity for x in both.violations] == ["torque", "velocity"] and not both.certified
    assert with_sampled(ver, [bad]).violations[0].joint == "q2"  # no names given: q1, q2, ...
    kept = with_sampled(fast, [ok], ("a", "b"))  # a passing sampled check keeps the exact part's verdict
    assert not kept.certified and [(x.quantity, x.joint) for x in kept.violations] == [("velocity", "a")]


def test_violation_message_names_units_and_the_spec_unit():
    """A solve's reason names the unit of value and limit, and the value in the spec's unit."""
    import optitraj as ot

    case = ot.parse_spec({"name": "u", "cases": [{
        "name": "c", "kind": "waypoints", "units": "deg", "times": [0, 1], "positions": [0, 90],
        "degrees": 5, "limits": {"velocity": 60}}]}).cases[0]
    r = ot.solve(case)
    assert r.status.value == "infeasible"
    # 90 deg in 1 s by a rest-to-rest quintic: peak 1.875 * 90 = 168.75 deg/s
    assert "velocity of q1 reaches 2.94524 rad/s (168.75 deg/s)" in r.message
    assert "limit 1.0472 rad/s (60 deg/s)" in r.message
    v = Violation("jerk", "a", 0.5, -3.0, 2.0, 1.5)
    assert v.describe() == "jerk of a reaches 3 at t=0.5 s, limit 2 (ratio 1.5)"
    assert v.describe("m", "mm") == ("jerk of a reaches 3 m/s^3 (3000 mm/s^3) at t=0.5 s, "
                                     "limit 2 m/s^3 (2000 mm/s^3) (ratio 1.5)")


def test_a_jerk_limit_needs_a_continuous_acceleration():
    """An acceleration jump at a breakpoint is an impulse of jerk the pieces' extrema never show:
    under a jerk limit it is not certified (named, with its size and time); without one it is."""
    from optitraj.trajectory import Trajectory
    from optitraj.verify import Limits, verify

    # two quadratics meeting in position and velocity: q'' jumps from 2 to -2 at t = 1
    c = np.zeros((2, 1, 4))
    c[0, 0, :3] = [0.0, 0.0, 1.0]        # t^2
    c[1, 0, :3] = [1.0, 2.0, -1.0]       # 1 + 2 tau - tau^2: q(1) = 1, q'(1) = 2 match
    tr = Trajectory(np.array([0.0, 1.0, 2.0]), c)
    ok = verify(tr, Limits(velocity=5.0, acceleration=3.0))
    assert ok.certified
    v = verify(tr, Limits(velocity=5.0, acceleration=3.0, jerk=100.0))
    assert not v.certified and not v.violations
    assert any("the acceleration of q1 jumps by 4 at t=1 s (an impulse of jerk)" in n for n in v.notes)
    # a C2 join (a cubic split in two by a Taylor shift) stays certified, round-off included
    from optitraj.curves.polynomial import taylor_shift

    p = np.array([[0.1, 0.3, -0.7, 0.4]])
    c2 = np.stack([p, taylor_shift(p, 0.37)])
    tr2 = Trajectory(np.array([0.0, 0.37, 1.0]), c2)
    assert verify(tr2, Limits(jerk=10.0)).certified
