"""Paper 001 door formulation: certified results, IPOPT vs independent scans, agreement
between formulations, TOPP-RA baseline, bad input."""

import numpy as np
import pytest

from optitraj.curves.bspline import interpolate
from optitraj.solving import solve_case
from optitraj.status import Status


def _case(**kw):
    from optitraj.methods.bspline.cases import DoorCase

    return DoorCase(name="t", **kw)


def test_no_opt_case_is_certified_and_passes_key_points():
    r = solve_case(_case(degree=5, objective="none"))
    assert r.ok, r.message
    m = r.metrics
    assert abs(m["T1_s"] - 0.06) < 1e-12 and m["kappa_dz_mm"] >= -1e-9
    assert m["diag_dominance_margin"] < 0  # eq. 22/30 cannot hold for the full (C_N)^-1
    assert r.verification.method == "sampled"


def test_min_jerk_lowers_kappa_jerk_and_ipopt_converges():
    base = solve_case(_case(degree=5, objective="none", samples=301))
    opt = solve_case(_case(degree=5, objective="min_jerk", samples=301))
    assert opt.ok, opt.message
    assert all(run["status"] == "Solve_Succeeded" for run in opt.metrics["ipopt"])
    assert opt.metrics["kappa_jerk"] < base.metrics["kappa_jerk"]
    # agreement with a dense scan of T1 of the same index (independent of IPOPT)
    from optitraj.methods.bspline.cases import TABLE4
    from optitraj.methods.bspline.door import JointJet, door_key_poses
    from optitraj.methods.bspline.planner import kappa_jerk_gauss
    from optitraj.robots.rss_parallel import RSSParallel

    jet = JointJet(RSSParallel())
    P = door_key_poses(0.7, 0.025, 0.01, -1.0, np.array(TABLE4))
    T1 = opt.metrics["T1_s"]
    for d in (-0.003, 0.003):
        h = np.array([T1 + d, 0.125 - T1 - d, 0.125 - T1 - d, T1 + d])
        c, _ = interpolate(P, np.r_[0, np.cumsum(h)], 5)
        assert kappa_jerk_gauss(c, jet) >= opt.metrics["kappa_jerk"] * (1 - 1e-4)


def test_joint_space_variant_is_exact_and_deviates():
    r = solve_case(_case(degree=5, space="joint"))
    assert r.ok and r.verification.method == "exact"
    assert r.metrics["fk_residual_rad"] < 1e-9
    assert r.metrics["ee_max_deviation_mm"] > 0.1


def test_spec_errors_name_fields():
    from optitraj.spec.common import FieldProblems

    with pytest.raises((ValueError, FieldProblems), match="T_total"):
        _case(T1=0.05, T2=0.05)
    with pytest.raises((ValueError, FieldProblems), match="xi_def"):
        _case(xi_def=[1e5, 2e5], objective="min_jerk")


def _scan(degree, T1s, rotations=None):
    """Numeric indices over a T1 grid (independent of IPOPT)."""
    from optitraj.methods.bspline.cases import TABLE4
    from optitraj.methods.bspline.door import deformation_indices, door_key_poses

    P = door_key_poses(0.7, 0.025, 0.01, -1.0, np.array(rotations or TABLE4))
    out = []
    for T1 in T1s:
        h = np.array([T1, 0.125 - T1, 0.125 - T1, T1])
        c, C = interpolate(P, np.r_[0, np.cumsum(h)], degree)
        ang = np.abs(c(np.linspace(0, 0.25, 4001))[:, 3:]).max()
        k1, k2, _ = deformation_indices(np.linalg.inv(C))
        out.append((T1, np.rad2deg(ang), min(k1, k2)))
    return out


def test_min_deformation_beats_every_feasible_scanned_allocation():
    r = solve_case(_case(degree=5, objective="min_deformation", samples=301))
    assert r.ok, r.message
    assert {run["kappa_branch"] for run in r.metrics["ipopt"]} == {1, 2}
    for T1, ang, kdef in _scan(5, np.linspace(0.02, 0.11, 46)):
        if ang <= 39.7:  # inside the NLP's (backed-off) pose-angle bound
            assert r.metrics["kappa_def"] <= kdef + 1e-7, (T1, kdef)


def test_comprehensive_with_huge_xi_agrees_with_min_deformation():
    a = solve_case(_case(degree=5, objective="min_deformation", samples=301))
    b = solve_case(_case(degree=5, objective="comprehensive", xi_def=1e9, samples=301))
    assert a.ok and b.ok
    assert abs(a.metrics["T1_s"] - b.metrics["T1_s"]) < 2e-4


def test_free_allocation_is_not_worse_than_symmetric():
    s = solve_case(_case(degree=5, objective="min_jerk", samples=301))
    f = solve_case(_case(degree=5, objective="min_jerk", allocation="free", samples=301))
    assert s.ok and f.ok
    assert f.metrics["kappa_jerk"] <= s.metrics["kappa_jerk"] * (1 + 1e-3)
    assert abs(sum(f.metrics["durations_s"]) - 0.25) < 1e-9


def test_toppra_baseline_is_faster_and_jerkier():
    t = solve_case(_case(degree=5, method="bspline_toppra"))
    b = solve_case(_case(degree=5, samples=301))
    assert t.ok and t.verification.method == "exact", t.message
    assert t.duration_s < 0.25
    assert t.metrics["max_peak_jerk"] > 10 * b.metrics["max_peak_jerk"]


def test_unreachable_path_is_infeasible_with_a_reason():
    r = solve_case(_case(degree=5, path={"z0": -1.8}))
    assert r.status is Status.INFEASIBLE and "reach" in r.message


def test_torque_limit_makes_fixed_timing_infeasible():
    r = solve_case(_case(degree=5, samples=301, limits={"torque": 50.0}))
    assert r.status is Status.INFEASIBLE and "limits.torque" in r.message
