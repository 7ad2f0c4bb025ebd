"""Paper 003 §1: closed-form minimum-time quintic, multi-point motion with and without stop.

Oracles: the analytic quintic peak factors (15/8 at u = 1/2, 10/sqrt(3) at u = 1/2 -+ sqrt(3)/6),
exact root-based verification, the analytic lower bound of the degree-6 motion
(``b'(1/2) = 0`` => ``T >= 15 |D| / (8 k_v)``), and an independent scalar search over ``t1``
with exact peaks (scipy, no IPOPT).
"""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, minimize_scalar

import optitraj
from optitraj.errors import SpecError
from optitraj.methods.scara.nostop import B6, R5, degree6_trajectory
from optitraj.methods.scara.sync import min_time_sizing, rest_to_rest
from optitraj.spec import load_spec
from optitraj.verify import Limits, exact_peaks, verify

ROOT = Path(__file__).parent.parent
SPEC = ROOT / "problems" / "scara_lab.yaml"
D2R = math.pi / 180
KV = np.array([50.0, 40.0]) * D2R
KA = np.array([100.0, 60.0]) * D2R


@pytest.fixture(scope="module")
def spec():
    return load_spec(SPEC)


def test_p2p_closed_form_matches_the_analytic_time_and_touches_the_limit(spec):
    r = optitraj.solve(spec.case("p2p_min_time"))
    # joint 1: |D| = 94 deg; velocity needs 15*94/(8*50) = 3.525 s, acceleration
    # sqrt(10*94/(sqrt(3)*100)) = 2.33 s; joint 2 needs max(1.875, 1.962) s.
    assert r.ok and r.status.value == "optimal"
    assert r.duration_s == pytest.approx(15 * 94 / (8 * 50), rel=1e-14)
    assert r.metrics["limiting_joint"] == "q1"
    assert r.metrics["limiting_quantity"] == "velocity"
    per = r.metrics["per_joint_min_time_s"]
    assert per[1] == pytest.approx(math.sqrt(10 * 40 / (math.sqrt(3) * 60)), rel=1e-14)
    ratios = r.verification.ratios
    assert abs(ratios["velocity"][0] - 1.0) < 1e-9          # certified: touches exactly
    assert ratios["velocity"][1] < 1 and np.all(ratios["acceleration"] < 1)
    # the peak is where the analytic law puts it
    assert r.verification.extrema.peak_time["velocity"][0] == pytest.approx(3.525 / 2, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3, 3).filter(lambda x: abs(x) > 1e-3), min_size=1, max_size=4),
       st.floats(0.2, 5), st.floats(0.2, 20))
def test_closed_form_time_is_minimal_and_exact(D, kv, ka):
    D = np.asarray(D)
    kvv = kv * np.linspace(1.0, 1.5, D.size)
    kaa = ka * np.linspace(1.3, 1.0, D.size)
    s = min_time_sizing(D, kvv, kaa)
    lim = Limits(None, kvv, kaa)
    traj = rest_to_rest(np.zeros(D.size), D, s.T)
    v = verify(traj, lim)
    assert v.certified
    assert abs(v.worst_ratio - 1.0) < 1e-9                    # some limit touches exactly
    faster = rest_to_rest(np.zeros(D.size), D, s.T * (1 - 1e-6))
    assert not verify(faster, lim).certified                  # any faster move violates


def test_multipoint_stop_two_quintics(spec):
    r = optitraj.solve(spec.case("multipoint_stop"))
    assert r.ok
    legs = r.metrics["leg_times_s"]
    assert legs[0] == pytest.approx(15 * 80 / (8 * 50), rel=1e-14)                # q1 velocity
    assert legs[1] == pytest.approx(math.sqrt(10 * 30 / (math.sqrt(3) * 60)), rel=1e-14)
    traj = r.trajectory
    q2 = np.array([50.0, 90.0]) * D2R
    assert np.allclose(traj.sample(legs[0], 0), q2, atol=1e-12)
    for order in (1, 2):  # at rest at q2, from both sides
        assert np.allclose(traj.sample(legs[0] - 1e-12, order), 0, atol=1e-9)
        assert np.allclose(traj.sample(legs[0], order), 0, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 10), st.floats(0.05, 0.95),
       st.lists(st.floats(-3, 3), min_size=6, max_size=6))
def test_degree6_conditions_hold_to_1e9(T, s, q):
    q1, q2, q3 = np.array(q[:2]), np.array(q[2:4]), np.array(q[4:])
    t1 = s * T
    traj = degree6_trajectory(q1, q2, q3, T, t1)
    assert traj.segment_degrees[0] <= 6
    scale = max(1.0, np.abs(q).max() / (s ** 3 * (1 - s) ** 3))
    assert np.allclose(traj.sample(0.0, 0), q1, atol=1e-9 * scale)
    assert np.allclose(traj.sample(T, 0), q3, atol=1e-9 * scale)
    assert np.allclose(traj.sample(t1, 0), q2, atol=1e-9 * scale)
    for order in (1, 2):
        assert np.allclose(traj.sample(0.0, order), 0, atol=1e-9 * scale / T ** order)
        assert np.allclose(traj.sample(T, order, clip=False), 0, atol=1e-9 * scale / T ** order)


def _report_system(q1, q2, q3, T, t1, corrected: bool):
    """The report's eq1..eq4 for A..D (g = q1, f = e = 0). ``corrected`` adds the ``6 D T``
    term that the printed acceleration equation eq1 lacks."""
    A = np.array([[30 * T ** 4, 20 * T ** 3, 12 * T ** 2, 6 * T if corrected else 0.0],
                  [6 * T ** 5, 5 * T ** 4, 4 * T ** 3, 3 * T ** 2],
                  [T ** 6, T ** 5, T ** 4, T ** 3],
                  [t1 ** 6, t1 ** 5, t1 ** 4, t1 ** 3]])
    return np.linalg.solve(A, [0, 0, q3 - q1, q2 - q1])


def test_degree6_basis_is_the_corrected_report_system():
    q1, q2, q3, T, t1 = 130 * D2R, 50 * D2R, 6 * D2R, 4.7, 2.6
    a, b, c, d = _report_system(q1, q2, q3, T, t1, corrected=True)
    ours = degree6_trajectory([q1], [q2], [q3], T, t1).coeffs[0, 0]
    assert np.allclose(ours, [q1, 0, 0, d, c, b, a], rtol=1e-10, atol=1e-12)
    assert np.allclose(np.polynomial.polynomial.polyval([0, 1], B6), 0)
    assert np.polynomial.polynomial.polyval(1.0, R5) == 1.0


def test_the_printed_system_is_what_the_report_solved_and_it_does_not_stop_at_rest():
    q1, q2, q3, T, t1 = 130 * D2R, 50 * D2R, 6 * D2R, 4.7, 2.6
    a, b, c, d = _report_system(q1, q2, q3, T, t1, corrected=False)
    # the report's printed closed forms for a and c are those of the printed system
    a_rep = -2 * (q1 * T ** 5 + 9 * q1 * t1 ** 5 - q2 * T ** 5 - 9 * q3 * t1 ** 5
                  - 15 * q1 * T * t1 ** 4 + 15 * q3 * T * t1 ** 4 + 5 * q1 * T ** 2 * t1 ** 3
                  - 5 * q3 * T ** 2 * t1 ** 3) / (
        T ** 5 * t1 ** 3 * (T ** 3 - 3 * T * t1 ** 2 + 2 * t1 ** 3))
    assert a == pytest.approx(a_rep, rel=1e-10)
    assert c == pytest.approx(-15 * (q1 - q3) / T ** 4, rel=1e-10)
    p = np.polynomial.Polynomial([q1, 0, 0, d, c, b, a])
    assert abs(p.deriv(2)(T)) > 1.0          # rad/s^2: NOT at rest at q3 (report's Fig. 5)
    assert abs(p.deriv(1)(T)) < 1e-12 and abs(p(T) - q3) < 1e-12


def _independent_no_stop_optimum():
    """scipy scalar search over s = t1/T of the exact minimum T(s) (no IPOPT, no grid)."""
    q1, q2, q3 = (np.array(p) * D2R for p in ([130, 130], [50, 90], [6, 60]))

    def T_of(s):
        traj = degree6_trajectory(q1, q2, q3, 1.0, s)
        pk = exact_peaks(traj, 2)
        return float(max(np.max(pk["velocity"] / KV), np.sqrt(np.max(pk["acceleration"] / KA))))

    grid = np.linspace(0.1, 0.9, 161)
    i = int(np.argmin([T_of(s) for s in grid]))
    r = minimize_scalar(T_of, bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                        options={"xatol": 1e-10})
    return r.fun, r.x


def test_no_stop_ipopt_optimum_reaches_a_limit_and_beats_the_stop(spec):
    r = optitraj.solve(spec.case("multipoint_no_stop"))
    assert r.ok and r.status.value == "optimal" and r.verification.method == "exact"
    T = r.duration_s
    # analytic: every candidate has qd1(T/2) = 15 D1 / (8 T), so T >= 15*124/(8*50) = 4.65 s,
    # attained when joint 1 is the plain quintic through q2 (w1 = 0).
    assert T == pytest.approx(4.65, rel=1e-8)
    assert r.metrics["velocity_lower_bound_s"] == pytest.approx(4.65, rel=1e-14)
    assert r.metrics["active_limits"] == ["q1 velocity"]
    assert abs(r.verification.ratios["velocity"][0] - 1.0) < 1e-9
    s_star = brentq(lambda s: 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5 - 80 / 124, 0.01, 0.99)
    assert r.metrics["t1_s"] == pytest.approx(4.65 * s_star, abs=1e-4)
    T_ind, s_ind = _independent_no_stop_optimum()
    assert T == pytest.approx(T_ind, rel=1e-7)
    assert r.metrics["time_saved_vs_stop_s"] == pytest.approx(
        3.0 + math.sqrt(10 * 30 / (math.sqrt(3) * 60)) - 4.65, rel=1e-7)
    # pass through q2 at t1, at rest at both ends (the verifier's condition check)
    assert r.verification.condition_error < 1e-9
    q = r.trajectory.sample(r.metrics["t1_s"], 0)
    assert np.allclose(q, np.array([50, 90]) * D2R, atol=1e-9)
    assert np.linalg.norm(r.trajectory.sample(r.metrics["t1_s"], 1)) > 0.1   # does not stop


BAD = [
    ("kind: sync_min_time\n    q_start: [1, 2]\n    q_end: [3]\n    limits: {velocity: 1, "
     "acceleration: 1}", "cases[0].q_end"),
    ("kind: sync_min_time\n    q_start: [1, 2]\n    q_end: [3, 4]\n    limits: {velocity: 1}",
     "cases[0].limits.acceleration"),
    ("kind: sync_min_time\n    q_start: [1, 2]\n    q_end: [1, 2]\n    limits: {velocity: 1, "
     "acceleration: 1}", "cases[0].q_end"),
    ("kind: sync_min_time\n    q_start: [1, 2]\n    q_end: [3, 4]\n    degree: 4\n    limits: "
     "{velocity: 1, acceleration: 1}", "cases[0].degree"),
    ("kind: multipoint_stop\n    points: [[1, 2], [3]]\n    limits: {velocity: 1, "
     "acceleration: 1}", "cases[0].points[1]"),
    ("kind: multipoint_no_stop\n    points: [[1, 2], [3, 4]]\n    limits: {velocity: 1, "
     "acceleration: 1}", "cases[0].points"),
    ("kind: multipoint_no_stop\n    points: [[1, 2], [3, 4], [5, 6]]\n    limits: {velocity: "
     "[1, 2, 3], acceleration: 1}", "cases[0].limits.velocity"),
    ("kind: multipoint_no_stop\n    units: furlong\n    points: [[1, 2], [3, 4], [5, 6]]\n"
     "    limits: {velocity: 1, acceleration: 1}", "cases[0].units"),
]


@pytest.mark.parametrize("body,loc", BAD, ids=[b[1] for b in BAD])
def test_bad_input_names_the_field(tmp_path, body, loc):
    p = tmp_path / "bad.yaml"
    p.write_text(f"name: bad\ncases:\n  - name: c\n    {body}\n")
    with pytest.raises(SpecError) as info:
        load_spec(p)
    locs = [i.loc for i in info.value.issues]
    assert loc in locs, locs


@pytest.mark.parametrize("seed,kv,ka", [(1, [0.8, 0.7], [1.5, 1.0]), (2, [2.0, 2.0], [0.3, 0.2]),
                                        (3, [2.0, 2.0], [0.3, 0.2])])
def test_no_stop_ipopt_agrees_with_an_exact_scalar_search_on_random_points(seed, kv, ka):
    from optitraj.methods.scara.nostop import min_time_degree6

    kv, ka = np.array(kv), np.array(ka)
    q1, q2, q3 = np.random.default_rng(seed).uniform(-1.5, 1.5, size=(3, 2))
    traj, info = min_time_degree6(q1, q2, q3, kv, ka)
    v = verify(traj, Limits(None, kv, ka))
    assert v.certified and abs(v.worst_ratio - 1) < 1e-9        # certified, a limit active

    def T_of(s):
        pk = exact_peaks(degree6_trajectory(q1, q2, q3, 1.0, s), 2)
        return float(max(np.max(pk["velocity"] / kv), np.sqrt(np.max(pk["acceleration"] / ka))))

    grid = np.linspace(0.03, 0.97, 301)
    i = int(np.argmin([T_of(s) for s in grid]))
    r = minimize_scalar(T_of, bounds=(grid[max(i - 1, 0)], grid[min(i + 1, 300)]),
                        method="bounded", options={"xatol": 1e-11})
    assert traj.duration <= r.fun * (1 + 1e-9)                  # never worse than the search
    assert traj.duration >= r.fun * (1 - 1e-6)                  # and not "better" than exact
    assert info["s"] == pytest.approx(r.x, abs=1e-4)
