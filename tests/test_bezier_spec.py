"""Paper 004 §5.1 through the public API: spec solves and certifies, ends are exact, bad input
gets a field error or a clear status."""

import copy
from pathlib import Path

import numpy as np
import pytest

from optitraj import solve
from optitraj.curves import quaternion as qt
from optitraj.errors import SpecError
from optitraj.methods.bezier.cases import BezierReplanCase
from optitraj.methods.bezier.fast import replan, replan_batch
from optitraj.spec.loader import load_spec, parse_spec

SPEC = Path(__file__).resolve().parents[1] / "problems" / "lightweight_arm_bezier.yaml"


@pytest.fixture(scope="module")
def spec():
    return load_spec(SPEC)


@pytest.fixture(scope="module")
def closed(spec):
    return solve(spec.case("replan_ABCD"))


def test_spec_case_is_certified_with_the_analytic_k(closed):
    assert closed.ok and closed.verification.method == "exact"
    # eq. (3) by hand: A->B: 0.3978*0.2 / (2*0.04); B->C: D.(V_B+V_C) = 0 -> clamp; C->D: 0.296*0.2/0.08
    assert closed.metrics["k"] == pytest.approx([0.3978 * 0.2 / 0.08, 0.35, 0.296 * 0.2 / 0.08])
    segs = closed.metrics["segments"]
    assert [s["k_clamped"] for s in segs] == [False, True, False]
    assert segs[1]["k_raw_eq3"] == pytest.approx(0.0, abs=1e-12)


def test_waypoint_orientations_and_angular_velocities_are_met(spec, closed):
    case = spec.case("replan_ABCD")
    t_wp = np.concatenate([[0], np.cumsum(closed.metrics["segment_durations_s"])])
    sampler = closed.artifacts["orientation"]
    q, w = sampler(t_wp)
    for i, wp in enumerate(case.waypoints):
        assert qt.angle_between(q[i], qt.from_rpy(wp.rpy)) < 1e-9
        np.testing.assert_allclose(w[i], wp.omega, atol=1e-5)
    assert np.all(np.abs(np.linalg.norm(sampler(np.linspace(0, closed.trajectory.tf, 999))[0],
                                        axis=1) - 1) < 1e-12)
    assert closed.metrics["peak_angular_speed_sampled"] <= case.angular.max_speed * 1.01


def test_qp_planner_agrees_with_closed_form_and_two_k_is_no_worse(spec, closed):
    qp = solve(spec.case("replan_ABCD_qp"))
    assert qp.ok
    np.testing.assert_allclose(qp.metrics["k"], closed.metrics["k"], atol=1e-6)
    two = solve(spec.case("replan_ABCD_two_k"))
    assert two.ok
    for info in two.metrics["qp"]:
        assert info["J"] <= info["J_single_k"] + 1e-9


def test_toppra_time_law_is_certified_and_faster(spec, closed):
    tp = solve(spec.case("replan_ABCD_toppra"))
    assert tp.ok and tp.verification.method == "exact"
    assert tp.trajectory.duration < closed.trajectory.duration
    assert {s["time_law"] for s in tp.metrics["segments"]} == {"toppra"}


def test_fast_replanning_matches_the_planner(spec, closed):
    case = spec.case("replan_ABCD")
    w = case.waypoints
    segs = closed.artifacts["segments"]
    for i in range(3):
        a, b = w[i], w[i + 1]
        r = replan(a.xyz, a.velocity, tuple(qt.from_rpy(a.rpy)), a.omega, b.xyz, b.velocity,
                   tuple(qt.from_rpy(b.rpy)), b.omega, k_min=0.35, alpha=5.0)
        assert r.k == pytest.approx(segs[i].k[0], abs=1e-12)
        np.testing.assert_allclose(np.array(r.control_points), segs[i].curve.points, atol=1e-12)
        np.testing.assert_allclose(np.abs(np.sum(np.array(r.control_quaternions)
                                                 * segs[i].spherical.points, axis=1)), 1, atol=1e-12)
        arr = lambda x: np.array([x], float)  # noqa: E731
        bt = replan_batch(arr(a.xyz), arr(a.velocity), arr(qt.from_rpy(a.rpy)), arr(a.omega),
                          arr(b.xyz), arr(b.velocity), arr(qt.from_rpy(b.rpy)), arr(b.omega),
                          k_min=0.35, alpha=5.0)
        assert bt["k"][0] == pytest.approx(r.k, abs=1e-12)
        assert bt["duration"][0] == pytest.approx(r.duration, rel=1e-12)


# ------------------------------------------------------------------------------ bad input
def base_case(**over):
    d = {"name": "t", "kind": "bezier_replan", "k_min": 0.35,
         "limits": {"velocity": 1.0, "acceleration": 2.0},
         "angular": {"alpha": 5.0},
         "waypoints": [{"xyz": [0, 0, 0], "rpy": [0, 0, 0]},
                       {"xyz": [0.2, 0.1, 0], "rpy": [0.2, 0, 0.3]}]}
    d.update(over)
    return d


def issues(case_dict):
    with pytest.raises(SpecError) as e:
        parse_spec({"name": "s", "cases": [case_dict]})
    return [str(i) for i in e.value.issues]


def test_zero_length_segment_is_a_field_error():
    d = base_case()
    d["waypoints"][1] = copy.deepcopy(d["waypoints"][0])
    got = issues(d)
    assert len(got) == 1 and got[0].startswith("cases[0].waypoints[1]") and "zero-length" in got[0]


def test_nan_is_a_field_error_in_specs_and_invalid_in_python():
    d = base_case()
    d["waypoints"][1]["xyz"] = [float("nan"), 0, 0]
    assert any("waypoints[1].xyz[0]" in s and "finite" in s for s in issues(d))
    case = BezierReplanCase.model_validate(d)  # python API bypasses the loader's scan
    r = solve(case)
    assert r.status.value == "invalid" and "finite" in r.message


def test_velocity_above_limit_names_the_field():
    d = base_case()
    d["waypoints"][0]["velocity"] = [2.0, 0, 0]
    assert any(s.startswith("cases[0].waypoints[0].velocity") for s in issues(d))


def test_zero_end_velocities_use_k_min_and_say_so():
    r = solve(parse_spec({"name": "s", "cases": [base_case()]}).cases[0])
    assert r.ok and r.metrics["k"] == [0.35]
    assert "k_min" in r.message and r.metrics["segments"][0]["k_raw_eq3"] is None


def test_non_unit_and_opposite_hemisphere_quaternions_are_fixed_and_said():
    q0 = qt.from_rpy([0.1, 0.2, 0.3])
    q1 = qt.from_rpy([0.4, 0.0, -0.2])
    d = base_case()
    d["waypoints"][0] = {"xyz": [0, 0, 0], "quaternion": (3.0 * q0).tolist()}
    d["waypoints"][1] = {"xyz": [0.2, 0.1, 0], "quaternion": (-q1).tolist()}
    r = solve(parse_spec({"name": "s", "cases": [d]}).cases[0])
    assert r.ok and "normalized" in r.message and "short way" in r.message
    q, _ = r.artifacts["orientation"](np.array([0.0, r.trajectory.tf]))
    assert qt.angle_between(q[0], q0) < 1e-9 and qt.angle_between(q[1], q1) < 1e-9
    # the short way: the path never turns further than the direct angle (plus the handles)
    qs, _ = r.artifacts["orientation"](np.linspace(0, r.trajectory.tf, 400))
    assert np.max(qt.angle_between(qs, q0)) < qt.angle_between(q0, q1) + 0.2


def test_unreachable_time_law_is_infeasible_with_the_reason():
    d = base_case(k_min=0.02)
    d["waypoints"][0]["velocity"] = [0, 0.5, 0]
    d["waypoints"][1]["velocity"] = [0, -0.5, 0]
    r = solve(parse_spec({"name": "s", "cases": [d]}).cases[0])
    assert r.status.value == "infeasible" and "k_min" in r.message


from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

small = st.lists(st.floats(-0.2, 0.2, allow_nan=False), min_size=3, max_size=3)
pos = st.lists(st.floats(-0.5, 0.5, allow_nan=False), min_size=3, max_size=3)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pos, pos, small, small, small, small, st.lists(st.floats(-3, 3), min_size=6, max_size=6))
def test_random_boundary_states_give_a_certified_plan_or_an_honest_status(p0, p1, v0, v1, w0, w1, rpy):
    d = base_case()
    d["waypoints"] = [{"xyz": p0, "rpy": rpy[:3], "velocity": v0, "omega": w0},
                      {"xyz": p1, "rpy": rpy[3:], "velocity": v1, "omega": w1}]
    try:
        case = parse_spec({"name": "s", "cases": [d]}).cases[0]
    except SpecError as e:  # e.g. a zero-length segment
        assert all(str(i).startswith("cases[0].") for i in e.issues)
        return
    r = solve(case)
    assert r.status.value in ("optimal", "infeasible"), r.message
    if r.status.value == "optimal":
        assert r.certified
        q, w = r.artifacts["orientation"](np.array([0.0, r.trajectory.tf]))
        np.testing.assert_allclose(w, [w0, w1], atol=1e-4)
    else:
        assert "segment" in r.message


def test_k_floor_from_limits_makes_the_infeasible_case_feasible():
    d = base_case(k_min=0.02, k_floor="limits")
    d["waypoints"][0]["velocity"] = [0, 0.5, 0]
    d["waypoints"][1]["velocity"] = [0, -0.5, 0]
    r = solve(parse_spec({"name": "s", "cases": [d]}).cases[0])
    assert r.ok and "k floor raised" in r.message
    assert r.metrics["k"][0] > 0.02


def test_boundary_feasible_k_is_the_threshold_of_the_end_condition():
    from optitraj.curves.bezier import boundary_feasible_k, position_bezier

    p0, p1 = np.zeros(3), np.array([0.0, 0.0, 0.25])
    v0, v1 = np.array([0, 0.2, 0]), np.array([0, -0.2, 0])
    k = boundary_feasible_k(p0, p1, v0, v1, 2.0, 0.05, margin=1.0, n=2000)
    # here the normal (z) part of C''(0)/(9k^2) must be <= 2: 6*0.25/(9k^2) <= 2
    assert k == pytest.approx(np.sqrt(6 * 0.25 / 18), rel=3e-3)
    c = position_bezier(p0, p1, v0, v1, k)
    assert abs(c.evaluate(0.0, 2)[0, 2]) / (9 * k * k) <= 2.0 + 1e-9
