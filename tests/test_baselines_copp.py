"""COPP baselines (copp-py, real solver, no mocks) on TOPP-RA's path and grid.

Oracles: toppra's own solve of the same case (duration, grid size), the certificate of
``optitraj.solve`` (jerk), finite differences of COPP's own ``s(t)`` (the sampled
conversion's derivatives), the spline at the waypoints (waypoint passage).

Measured before setting tolerances (7 joints, Panda velocity limits, acceleration 6, jerk 60,
``gen_path`` seeds 0-5, 6 and 8 waypoints): TOPP2-RA vs TOPP-RA duration within 6e-7
relative; knot-station TOPP3 worst jerk ratio 1.0009-1.0035; plain grid 1.001-1.109.
"""

from __future__ import annotations

import numpy as np
import pytest

import optitraj
from optitraj.bench.suite import gen_path, gen_waypoints
from optitraj.spec.loader import parse_spec

pytest.importorskip("copp_py")

PANDA_V = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
RAW = gen_path(8, np.random.default_rng(2), 7)
DURATION_RTOL = 1e-5  # measured <= 6e-7
JERK_TOL = 0.01  # measured worst ratio <= 1.0035


def case(jerk: bool, raw: dict = RAW):
    lim = {"velocity": PANDA_V, "acceleration": 6.0, **({"jerk": 60.0} if jerk else {})}
    return parse_spec({"name": "t", "cases": [{**raw, "name": "c", "limits": lim}]}).cases[0]


@pytest.fixture(scope="module")
def topp2():
    c = case(False)
    return optitraj.solve(c, "toppra_path_min_time"), optitraj.solve(c, "copp_path_min_time")


@pytest.fixture(scope="module")
def topp3():
    c = case(True)
    return optitraj.solve(c, "copp_path_jerk"), optitraj.solve(c, "copp_path_jerk_plain")


def test_topp2_ra_duration_agrees_with_toppra_on_its_grid(topp2):
    tb, cp = topp2
    assert cp.status.ok and cp.trajectory.exact
    assert cp.metrics["gridpoints"] == tb.metrics["gridpoints"]  # the same station grid
    assert abs(cp.duration_s / tb.duration_s - 1.0) < DURATION_RTOL


def test_topp2_motion_is_exact_and_matches_toppras_motion(topp2):
    tb, cp = topp2
    q = np.asarray(RAW["positions"], float)
    traj = cp.trajectory
    assert cp.verification.method == "exact"
    assert np.allclose(traj.sample(traj.t0), q[0], atol=1e-12)
    assert np.allclose(traj.sample(traj.tf), q[-1], atol=1e-9)
    # toppra's own law on the same grid (measured: 1.8e-6 rad, 8.2e-6 rad/s apart)
    t = np.linspace(0.0, min(tb.duration_s, cp.duration_s), 400)
    assert np.max(np.abs(traj.sample(t) - tb.trajectory.sample(t))) < 1e-4
    assert np.max(np.abs(traj.sample(t, 1) - tb.trajectory.sample(t, 1))) < 1e-3


def test_knot_station_topp3_meets_its_jerk_limit_within_tolerance(topp3):
    knot, plain = topp3
    assert knot.status.ok and not knot.trajectory.exact
    worst = float(np.max(knot.verification.ratios["jerk"]))
    assert abs(worst - 1.0) < JERK_TOL
    assert knot.verification.resolution <= 2e-3 + 1e-12  # the stated sample spacing
    # the plain grid exceeds the jerk limit near knots (reported, not corrected)
    assert float(np.max(plain.verification.ratios["jerk"])) > worst + 0.02


def test_sampled_derivatives_match_finite_differences_of_copps_s_of_t(topp3):
    tr = topp3[0].trajectory
    mid = slice(tr.t.size // 4, 3 * tr.t.size // 4)
    t, q, v, a = tr.t[mid], tr.position[mid], tr.velocity[mid], tr.acceleration[mid]
    keep = np.diff(t) > 1e-6  # drop the near-duplicate left-limit samples
    t, q, v, a = t[:-1][keep], q[:-1][keep], v[:-1][keep], a[:-1][keep]
    fd_v = np.gradient(q, t, axis=0)
    fd_a = np.gradient(v, t, axis=0)
    assert np.max(np.abs(fd_v - v)[1:-1]) < 1e-2 * np.max(np.abs(v))
    assert np.max(np.abs(fd_a - a)[1:-1]) < 5e-2 * np.max(np.abs(a))


def test_copp_path_min_time_refuses_a_jerk_case_with_a_reason():
    from optitraj.planners import load_planners

    p = load_planners()["copp_path_min_time"]
    reason = p.accepts(case(True))
    assert reason and "jerk" in reason
    r = optitraj.solve(case(True), "copp_path_min_time")
    assert r.status.value == "unsupported" and "jerk" in r.message
    assert "jerk limit" in load_planners()["copp_path_jerk"].accepts(case(False))


def test_compute_s_is_copps_own_and_below_the_total_time(topp2, topp3):
    for r in (topp2[1], *topp3):
        st = r.solver_stats
        assert 0.0 < st["compute_s"] < r.solve_time_s
        assert st["compute_s"] == pytest.approx(st["setup_s"] + st["solve_s"])


@pytest.mark.parametrize("jerk", [False, True])
def test_copp_waypoints_runs_on_toppras_spline_and_passes_the_waypoints(jerk):
    raw = gen_waypoints(5, np.random.default_rng(1), 7)
    if not jerk:
        raw["limits"] = {k: v for k, v in raw["limits"].items() if k != "jerk"}
    c = parse_spec({"name": "t", "cases": [{**raw, "name": "w"}]}).cases[0]
    cp = optitraj.solve(c, "copp_waypoints")
    assert cp.status.ok and cp.verification.condition_error < 1e-9
    if not jerk:
        tb = optitraj.solve(c, "toppra_path")
        assert cp.metrics["gridpoints"] == tb.metrics["gridpoints"]
        assert abs(cp.duration_s / tb.duration_s - 1.0) < DURATION_RTOL
    else:
        assert abs(float(np.max(cp.verification.ratios["jerk"])) - 1.0) < JERK_TOL


def test_copp_waypoints_refuses_a_moving_start():
    from optitraj.planners import load_planners

    raw = gen_waypoints(4, np.random.default_rng(1), 7)
    raw["start_velocity"] = [0.1] * 7
    c = parse_spec({"name": "t", "cases": [{**raw, "name": "w"}]}).cases[0]
    assert "rest" in load_planners()["copp_waypoints"].accepts(c)
