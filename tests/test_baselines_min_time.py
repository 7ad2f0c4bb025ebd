"""Ruckig and TOPP-RA baselines on min-time cases: certified/measured by optitraj, with
time-optimality oracles (each baseline is at least as fast as the polynomial it competes with)."""

import numpy as np

from optitraj.methods.min_time import MinTimeCase
from optitraj.solving import solve_case
from optitraj.status import Status
from optitraj.verify import exact_peaks

REST = dict(name="b", start=[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], end=[[1.0, 0.0, 0.0], [-0.5, 0.0, 0.0]],
            limits={"velocity": 1.0, "acceleration": 2.0, "position": [[-0.1, 1.1], [-0.6, 1.1]]})
PAPER = dict(name="p", start=[[1.0, 0.5, 0.52]], end=[[6.4, 2.3, 1.22]],
             limits={"velocity": 3.0, "acceleration": 4.0})


def test_ruckig_at_equal_peak_jerk_is_no_slower_and_exactly_certified():
    c = MinTimeCase(**PAPER, baselines=["ruckig"])
    r = solve_case(c, "min_time_fast")
    b = r.metrics["baselines"]["ruckig"]
    assert b["status"] == "optimal" and b["check"] == "exact"
    # Ruckig is time-optimal under v/a/j limits the polynomial itself satisfies
    assert b["duration_s"] <= r.duration_s * (1 + 1e-9)
    np.testing.assert_allclose(b["jerk_limit_used"], exact_peaks(r.trajectory)["jerk"])
    # its exact certificate vs the same v/a limits (community Ruckig respects them)
    assert b["certified"], b["violations"]
    assert b["condition_error"] < 1e-9


def test_toppra_on_the_polynomial_path_is_faster_but_only_grid_feasible():
    c = MinTimeCase(**REST)
    r = solve_case(c, "min_time_fast")
    t = solve_case(c, "toppra")
    assert t.status == Status.OPTIMAL and t.trajectory is not None
    assert t.duration_s <= r.duration_s * (1 + 1e-3)
    # exact certificate of its cubic spline: worst ratio reported whatever it is, near 1
    assert 0.9 < t.verification.worst_ratio < 1.5
    # sampled check of the exact path composition is stated with its resolution
    chk = t.metrics["const_accel_sampled_check"][0]
    assert chk["resolution_s"] > 0 and 0.9 < chk["worst_ratio"] < 1.1


def test_baselines_block_reports_measured_violations_and_overshoot():
    c = MinTimeCase(**PAPER, baselines=["ruckig", "toppra"])
    r = solve_case(c, "min_time_ipopt")
    assert r.ok
    blk = r.metrics["baselines"]
    for name in ("ruckig", "toppra"):
        e = blk[name]
        for key in ("duration_s", "overshoot_percent", "monotone", "certified", "violations", "peaks"):
            assert key in e, (name, key)
    # TOPP-RA cannot impose the nonzero boundary accelerations: measured as a condition error
    assert blk["toppra"]["refused_by_accepts"] and blk["toppra"]["condition_error"] > 1e-3


def test_accepts_declares_what_baselines_cannot_do():
    jerk = MinTimeCase(**{**REST, "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 5.0}})
    assert "jerk" in solve_case(jerk, "toppra").message
    ew = MinTimeCase(**PAPER, energy_weight=0.1)
    assert solve_case(ew, "ruckig").status == Status.UNSUPPORTED
    assert "boundary accelerations" in solve_case(MinTimeCase(**PAPER), "toppra").message


def test_ruckig_does_not_enforce_position_limits_and_we_measure_it():
    # a tight range around the motion; Ruckig's braking from a high start speed overshoots
    c = MinTimeCase(name="o", start=[[0.0, 2.0, 0.0]], end=[[0.5, 0.0, 0.0]], no_overshoot=False,
                    limits={"velocity": 2.5, "acceleration": 3.0, "jerk": 50.0, "position": [-0.1, 0.6]})
    rk = solve_case(c, "ruckig")
    assert rk.status.ok
    v = rk.verification
    over = float(np.max(v.extrema.maximum["position"]))
    # the certificate is honest either way: certified iff the range is respected
    assert rk.certified == (over <= 0.6 * (1 + 1e-9) and not v.violations)
    if over > 0.6:
        assert any(x.quantity == "position" for x in v.violations)
