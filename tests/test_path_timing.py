"""path_min_time: TOPP-RA's problem (and with a jerk limit), certified exactly.

Oracles: toppra's own SplineInterpolator (the path), toppra's own solve (the duration),
scipy PPoly root finding on the composed motion (the jerk peaks), the spline evaluated at the
planner's time law (path following), and the spec loader's located messages (bad input).
"""

from __future__ import annotations

import numpy as np
import pytest

import optitraj
from optitraj.errors import SpecError
from optitraj.methods.path_timing.cases import path_parameter, spline_path
from optitraj.spec.loader import parse_spec

RNG = np.random.default_rng(17)
Q7 = [[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7], [0.4, -0.1, 0.2, -1.7, 0.2, 2.0, 0.9],
      [0.8, 0.2, 0.1, -1.4, 0.5, 2.3, 0.6], [0.5, 0.5, -0.3, -1.1, 0.3, 2.1, 0.2],
      [0.1, 0.3, -0.6, -1.5, -0.1, 1.7, -0.2], [-0.3, 0.0, -0.4, -2.1, -0.3, 1.5, 0.1]]
V7 = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]


def case(**kw):
    base = {"name": "c", "kind": "path_min_time", "positions": Q7,
            "limits": {"velocity": V7, "acceleration": 4.0}}
    base.update(kw)
    return parse_spec({"name": "t", "cases": [base]}).cases[0]


@pytest.fixture(scope="module")
def no_jerk():
    return optitraj.solve(case(baselines=["toppra_path_min_time"]))


@pytest.fixture(scope="module")
def with_jerk():
    # 3 joints, 4 waypoints: small enough for a fast IPOPT solve
    q = np.array(Q7)[:4, :3].tolist()
    return optitraj.solve(case(positions=q, limits={"velocity": 2.0, "acceleration": 4.0, "jerk": 20.0}))


def test_path_is_toppras_spline_interpolator():
    import toppra as ta

    q = RNG.uniform(-1, 1, (7, 4))
    ss = path_parameter(q, "chord")
    chord = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    assert np.allclose(ss, chord / chord[-1], rtol=0, atol=1e-15)
    ours, theirs = spline_path(ss, q), ta.SplineInterpolator(ss, q)
    s = np.sort(RNG.uniform(0, 1, 200))
    for order in range(3):
        assert np.max(np.abs(ours(s, order) - theirs(s, order))) < 1e-12


def test_motion_follows_the_path_exactly(no_jerk, with_jerk):
    for r, q in ((no_jerk, np.array(Q7)), (with_jerk, np.array(Q7)[:4, :3])):
        import toppra as ta

        assert r.certified and r.verification.method == "exact"
        law = r.artifacts["time_law"]
        t = RNG.uniform(0, r.trajectory.duration, 300)
        s = law.sample(t)[:, 0]
        oracle = ta.SplineInterpolator(path_parameter(q, "chord"), q)
        assert np.max(np.abs(r.trajectory.sample(t) - oracle(s))) < 1e-9
        assert r.metrics["path_deviation"] == 0.0 and r.metrics["s_outside_piece"] <= 1e-12


def test_duration_agrees_with_toppra_without_jerk(no_jerk):
    b = no_jerk.metrics["baselines"]["toppra_path_min_time"]
    ratio = no_jerk.duration_s / b["duration_s"]
    assert 0.98 <= ratio <= 1.03, ratio
    assert b["check"] == "exact"  # TOPP-RA's output is certified by the same exact check


def test_time_optimal_law_keeps_a_limit_active(no_jerk):
    """At the grid points, where the discretized problem imposes its limits, a time-optimal
    law has some limit active (TOPP's bang-bang structure); in between, the grid law holds the
    path acceleration constant and the joint ratios drift (measured: within 1e-3 of a limit
    at ~34 % of the instants, within 10 % at ~97 %)."""
    r = no_jerk
    lim, tr = r.limits, r.trajectory
    act = np.zeros(tr.n_segments)
    for tau in (0.0, 1.0):  # both ends of every piece (one-sided: acceleration jumps there)
        for k, L in ((1, lim.velocity), (2, lim.acceleration)):
            d = np.polynomial.polynomial.polyder(tr.coeffs, k, axis=2)
            x = np.einsum("snk,sk->sn", d, (tau * tr.durations)[:, None] ** np.arange(d.shape[2]))
            act = np.maximum(act, np.max(np.abs(x) / L, axis=1))
    assert np.mean(act > 1 - 1e-3) > 0.9
    t = np.linspace(0, tr.duration, 2001)[1:-1]
    cont = np.maximum(np.max(np.abs(tr.sample(t, 1)) / lim.velocity, axis=1),
                      np.max(np.abs(tr.sample(t, 2)) / lim.acceleration, axis=1))
    assert np.mean(cont > 0.9) > 0.9 and cont.max() <= 1 + 1e-9


def test_jerk_limit_never_exceeded_scipy_roots(with_jerk):
    r = with_jerk
    assert r.certified
    pp = r.trajectory.to_ppoly()
    jerk = pp.derivative(3)
    worst = 0.0
    for j in range(r.trajectory.n_joints):
        from scipy.interpolate import PPoly

        one = PPoly(jerk.c[:, :, j], jerk.x)
        cand = np.concatenate([jerk.x, one.derivative().roots(extrapolate=False)])
        cand = cand[np.isfinite(cand)]
        worst = max(worst, float(np.max(np.abs(one(cand)))))
    assert worst <= 20.0 * (1 + 1e-9)
    assert worst >= 20.0 * 0.9  # the jerk limit shapes the motion
    # and the law is tight: after the exact time stretch (if any) some limit is active
    assert r.verification.worst_ratio >= 1 - 1e-6


def test_jerk_limit_costs_time_over_no_jerk(with_jerk):
    # oracles independent of the jerk run's own metrics: the same path and v/a limits solved
    # WITHOUT the jerk limit, by our planner and by TOPP-RA (toppra's own solve)
    q = np.array(Q7)[:4, :3].tolist()
    va = case(positions=q, limits={"velocity": 2.0, "acceleration": 4.0})
    ours, topp = optitraj.solve(va), optitraj.solve(va, "toppra_path_min_time")
    assert ours.certified and topp.duration_s is not None
    m = with_jerk.metrics
    # what the jerk run reports as its no-jerk duration is that of the no-jerk problem
    assert m["no_jerk_duration_s"] == pytest.approx(ours.duration_s, rel=1e-9)
    assert m["jerk_cost_vs_no_jerk"] == pytest.approx(with_jerk.duration_s / ours.duration_s, rel=1e-9)
    # the jerk limit (active: see the test above) costs time over either no-jerk optimum
    assert with_jerk.duration_s > ours.duration_s * 1.01
    assert with_jerk.duration_s > topp.duration_s * 1.01


def test_toppra_baseline_refuses_jerk_with_reason():
    r = optitraj.solve(case(limits={"velocity": V7, "acceleration": 4.0, "jerk": 20.0}),
                       "toppra_path_min_time")
    assert r.status.value == "unsupported" and "jerk" in r.message


def test_path_outside_position_limits_is_infeasible_with_reason():
    r = optitraj.solve(case(limits={"velocity": V7, "acceleration": 4.0, "position": [-1.0, 1.0]}))
    assert r.status.value == "infeasible" and "position limits" in r.message


@pytest.mark.parametrize("patch, field", [
    ({"positions": [[0.0, 1.0], [1.0]]}, "positions[1]: 1 values"),
    ({"positions": [[0.0, 1.0], [0.0, 1.0]]}, "positions[1]: repeats"),
    ({"bezier": [[0.0], [1.0], [2.0]], "positions": None}, "bezier"),
    ({"limits": {"velocity": [1.0, 2.0, 3.0], "acceleration": 1.0}}, "limits.velocity"),
    ({"limits": {"velocity": 1.0}}, "limits.acceleration"),
    ({"start_path_velocity": -1.0}, "start_path_velocity"),
])
def test_bad_input_names_the_field(patch, field):
    raw = {"name": "c", "kind": "path_min_time", "positions": [[0.0, 0.0], [1.0, 1.0]],
           "limits": {"velocity": 1.0, "acceleration": 1.0}}
    raw.update(patch)
    raw = {k: v for k, v in raw.items() if v is not None}
    with pytest.raises(SpecError) as info:
        parse_spec({"name": "t", "cases": [raw]})
    assert any(field in str(i) for i in info.value.issues), [str(i) for i in info.value.issues]


def test_bezier_path_with_moving_ends_is_certified():
    """Paper 004's B -> C curve under a jerk limit: 0.2 m/s at both ends (the paper's V_B, V_C)."""
    from pathlib import Path

    spec = Path(__file__).resolve().parents[1] / "problems" / "path_min_time.yaml"
    (r,) = optitraj.solve(spec, cases=["bezier_BC_jerk"])
    assert r.certified and r.verification.method == "exact"
    tr = r.trajectory
    for t in (tr.t0, tr.tf):
        assert np.linalg.norm(tr.sample(np.array([t]), 1)[0]) == pytest.approx(0.2, rel=1e-6)
    assert r.verification.peaks["jerk"].max() <= 10.0 * (1 + 1e-9)
