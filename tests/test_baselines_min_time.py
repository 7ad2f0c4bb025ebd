"""Ruckig and TOPP-RA baselines on min-time cases: certified/measured by optitraj, with
time-optimality oracles (each baseline is at least as fast as the polynomial it competes with)."""

import numpy as np
import pytest

from optitraj.methods.min_time import MinTimeCase
from optitraj.solving import solve_case
from optitraj.status import Status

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
    # the polynomial's peak jerk from an independent oracle: scipy PPoly, |j| at the piece ends
    # and at the roots of its derivative (optitraj's exact_peaks is not used on either side)
    np.testing.assert_allclose(b["jerk_limit_used"], _scipy_peak(r.trajectory, 3), rtol=1e-9)
    # its exact certificate vs the same v/a limits (community Ruckig respects them)
    assert b["certified"], b["violations"]
    assert b["condition_error"] < 1e-9


def _scipy_peak(traj, order: int) -> np.ndarray:
    """Per joint max |d^order q / dt^order| of a piecewise polynomial, via scipy only."""
    from scipy.interpolate import PPoly

    pp = traj.to_ppoly().derivative(order)
    out = []
    for j in range(traj.n_joints):
        one = PPoly(pp.c[:, :, j], pp.x)
        cand = np.concatenate([pp.x, one.derivative().roots(extrapolate=False)])
        out.append(float(np.max(np.abs(one(cand[np.isfinite(cand)])))))
    return np.array(out)


def _scipy_max(traj, joint: int) -> float:
    """Largest position of one joint (scipy PPoly: the piece ends and the velocity's roots)."""
    from scipy.interpolate import PPoly

    pp = traj.to_ppoly()
    one = PPoly(pp.c[:, :, joint], pp.x)
    cand = np.concatenate([pp.x, one.derivative().roots(extrapolate=False)])
    return float(np.max(one(cand[np.isfinite(cand)])))


def test_toppra_on_the_polynomial_path_is_faster_but_only_grid_feasible():
    c = MinTimeCase(**REST)
    r = solve_case(c, "min_time_fast")
    t = solve_case(c, "toppra")
    assert t.status == Status.OPTIMAL and t.trajectory is not None
    assert t.duration_s <= r.duration_s * (1 + 1e-3)
    # exact certificate of its cubic spline against analytic peaks of the same spline: the
    # velocity of a cubic piece is a parabola (ends + vertex), its acceleration is linear (ends)
    pk = _cubic_peaks(t.trajectory)
    lim = {"velocity": 1.0, "acceleration": 2.0}
    for key, L in lim.items():
        np.testing.assert_allclose(t.verification.ratios[key], pk[key] / L, rtol=1e-9)
    worst = max(float(np.max(pk[k] / L)) for k, L in lim.items())
    assert t.verification.worst_ratio == pytest.approx(worst, rel=1e-9)
    # limits enforced at grid points only: this spline's measured 1.0877 is > 1, so the
    # result is reported NOT certified, with the worst violation in the message
    assert worst > 1.0 and not t.certified and not t.ok
    v0 = t.verification.violations[0]
    assert v0.quantity == "acceleration" and v0.joint == "q2"
    assert f"NOT certified: acceleration of q2 reaches {abs(v0.value):.6g}" in t.message
    assert f"(ratio {worst:.6g})" in t.message
    # sampled check of the exact path composition is stated with its resolution
    chk = t.metrics["const_accel_sampled_check"][0]
    assert chk["resolution_s"] == pytest.approx(chk["duration_s"] / 20000, rel=1e-12)
    # time-optimal: some limit is active at the grid points, so the worst sampled ratio is >= 1
    # up to the sampling offset from the grid; it is certified iff it stays <= 1
    assert chk["worst_ratio"] > 1 - 1e-3 and chk["certified"] == (chk["worst_ratio"] <= 1)
    assert bool(chk["violations"]) == (not chk["certified"])


def _cubic_peaks(tr):
    """Exact per-joint peak |v| and |a| of a piecewise cubic from its coefficients alone."""
    c = np.asarray(tr.coeffs)
    assert c.shape[2] <= 4
    c = np.concatenate([c, np.zeros(c.shape[:2] + (4 - c.shape[2],))], axis=2)
    h = np.diff(tr.breaks)[:, None]
    a0, a1 = 2 * c[..., 2], 2 * c[..., 2] + 6 * c[..., 3] * h
    v = [c[..., 1], c[..., 1] + 2 * c[..., 2] * h + 3 * c[..., 3] * h**2]
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = np.where(c[..., 3] != 0, -c[..., 2] / (3 * c[..., 3]), -1.0)
    inside = (tv > 0) & (tv < h)
    v.append(np.where(inside, c[..., 1] + 2 * c[..., 2] * tv + 3 * c[..., 3] * tv**2, 0.0))
    return {"velocity": np.max(np.abs(np.stack(v)), axis=(0, 1)),
            "acceleration": np.max(np.abs(np.stack([a0, a1])), axis=(0, 1)),
            "jerk": np.max(np.abs(6 * c[..., 3]), axis=0)}


def test_ruckig_with_the_case_jerk_limit_is_certified_against_the_case_limits():
    # the case's own jerk limit is Ruckig's (not the polynomial's peak jerk)
    lim = {"velocity": 3.0, "acceleration": 4.0, "jerk": 2.0}
    c = MinTimeCase(**{**PAPER, "limits": lim}, no_overshoot=False)
    rk = solve_case(c, "ruckig")
    assert rk.status == Status.OPTIMAL and rk.certified and rk.verification.method == "exact"
    assert rk.message == ("position limits and no-overshoot are not enforced by community "
                          "Ruckig (measured)")
    assert rk.metrics["jerk_limit_used"] == [2.0] and rk.metrics["jerk_limit_source"] == "case"
    pk = _cubic_peaks(rk.trajectory)
    for key, L in lim.items():
        assert pk[key][0] <= L * (1 + 1e-9), (key, pk[key], L)
    # time-optimal under v/a/j: a jerk-limited profile reaches the jerk limit exactly
    assert pk["jerk"][0] == pytest.approx(2.0, rel=1e-9)
    np.testing.assert_allclose(rk.verification.peaks["jerk"], pk["jerk"], rtol=1e-9)
    # ... and it is no slower than the optimized polynomial under the same three limits
    poly = solve_case(c, "min_time_fast")
    assert poly.ok and rk.duration_s <= poly.duration_s * (1 + 1e-9)
    # boundary states met exactly (start and target of the case)
    s0, s1 = c.states()
    for k in range(3):
        np.testing.assert_allclose(rk.trajectory.sample(rk.trajectory.t0, k), s0[:, k], atol=1e-9)
        np.testing.assert_allclose(rk.trajectory.sample(rk.trajectory.tf, k, clip=False), s1[:, k],
                                   atol=1e-9)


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
    # the overshoot from an independent oracle (scipy on Ruckig's exact piecewise cubic): it
    # leaves the range, so the certificate must say so, with the same peak
    over = _scipy_max(rk.trajectory, 0)
    assert over > 0.6 * 1.05
    assert not rk.certified
    pos = [x for x in rk.verification.violations if x.quantity == "position"]
    assert pos and pos[0].value == pytest.approx(over, rel=1e-9)
    assert float(np.max(rk.verification.extrema.maximum["position"])) == pytest.approx(over, rel=1e-9)
