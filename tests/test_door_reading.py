"""Paper 001, the no-rotation reading: change metrics against an independent computation from
the returned trajectories, the spec's calibrated no-rotation cases, and the two scripts
(blend sweep, geometry scan) on tiny inputs."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import find_peaks

from optitraj.methods.bspline.planner import interior_peak
from optitraj.solving import solve_case
from optitraj.spec.loader import load_spec

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "problems" / "parallel_robot_door.yaml"
DEG = 180.0 / np.pi


def _script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def spec_cases():
    return {c.name: c for c in load_spec(SPEC).cases}


def _max_interior_by_scipy(jerk):
    """Independent: scipy's local maxima (never the first or last sample) of |j_i|, per joint."""
    best = 0.0
    for col in np.abs(jerk).T:
        peaks, _ = find_peaks(col, plateau_size=1)
        if peaks.size:
            best = max(best, float(col[peaks].max()))
    return best


def test_interior_peak_skips_the_end_values():
    t = np.linspace(0.0, 1.0, 201)
    v = np.column_stack([5.0 * (1 - t) ** 8 + np.sin(np.pi * t), np.cos(3 * np.pi * t)])
    # column 0: 5 at t = 0 (end), interior hump ~1; column 1: |cos| ends at 1, interior peak 1
    assert v[0, 0] == 5.0
    assert interior_peak(v) == pytest.approx(_max_interior_by_scipy(v), rel=0, abs=0)
    assert interior_peak(v) < 1.2
    assert interior_peak(np.column_stack([t, t])) == 0.0  # monotone: no interior peak


@pytest.mark.parametrize("degree", [5, 7])
def test_change_metrics_against_the_trajectories_of_both_cases(spec_cases, degree):
    opt_case = spec_cases[f"k{degree}_min_jerk_no_rotation"]
    ref_case = spec_cases[f"k{degree}_no_opt_no_rotation"]
    assert opt_case.path == ref_case.path  # same path: the changes compare like with like
    opt, ref = solve_case(opt_case), solve_case(ref_case)
    assert opt.ok and ref.ok, (opt.message, ref.message)
    m = opt.metrics
    jo, jr = opt.trajectory.jerk, ref.trajectory.jerk
    overall = 100 * (np.abs(jo).max() / np.abs(jr).max() - 1)
    interior = 100 * (_max_interior_by_scipy(jo) / _max_interior_by_scipy(jr) - 1)
    assert m["max_j_change_pct"] == pytest.approx(overall, abs=1e-9)
    assert m["max_j_interior_change_pct"] == pytest.approx(interior, abs=1e-9)
    tau = 100 * (m["max_tau_Nm"] / ref.metrics["max_tau_Nm"] - 1)
    assert m["max_tau_change_pct"] == pytest.approx(tau, abs=1e-9)
    assert m["reference"]["max_j_deg_s3"] == pytest.approx(np.abs(jr).max() * DEG, rel=1e-12)
    # T1_s is where the joint trajectory passes the IK of p1 (independent of the metric)
    from optitraj.methods.bspline.door import door_key_poses
    from optitraj.robots.rss_parallel import RSSParallel

    p = opt_case.path
    P = door_key_poses(p.b_a, p.h_a, p.blend, p.z0, np.asarray(p.rotations_deg))
    q1 = np.array(RSSParallel().ik(tuple(P[1])))
    assert np.allclose(opt.trajectory.sample(m["T1_s"]), q1, atol=1e-9)
    # the calibration target of the blend: the paper's T1 = 0.028 s within the sweep step
    assert abs(m["T1_s"] - 0.028) < 0.003
    assert opt.status.value == "optimal" and opt.verification.certified


def test_tiny_blend_sweep_runs_and_chooses_by_T1(tmp_path, spec_cases):
    sweep = _script("door_blend_sweep")
    blend = spec_cases["k5_min_jerk_no_rotation"].path.blend * 1e3
    rows = sweep.run_sweep((blend, 12.0), degrees=(5,), samples=301)
    assert len(rows) == 2 and all(r["certified"] for r in rows)
    best = min(rows, key=lambda r: abs(r["T1_s"] - sweep.PAPER_T1_S))["blend_mm"]
    assert sweep.choose_blend(rows) == best
    md = sweep.markdown(rows, best)
    assert md.count("\n") == 3 and f"**{best:g}**" in md
    sweep.figure(rows, tmp_path / "s.png", best)
    assert (tmp_path / "s.png").stat().st_size > 1000


def test_geometry_scan_agrees_with_the_planner_and_the_angle_claim():
    scan = _script("door_geometry_scan")
    from optitraj.methods.bspline.cases import TABLE4
    from optitraj.methods.bspline.door import door_key_poses

    P = door_key_poses(0.7, 0.025, 0.01, -1.0, np.array(TABLE4))
    lo, hi = scan.angle_range_deg(P, 0.028, 5)
    c = scan.pose_curve(P, 0.028, 5)
    dense = np.rad2deg(c(np.linspace(0, 0.25, 20001))[:, 3:])  # independent: dense samples
    assert lo == pytest.approx(dense.min(), abs=1e-3) and hi == pytest.approx(dense.max(), abs=1e-3)
    assert lo < -90.0
    # the scan's kappa_jerk optimum (grid + Brent, no IPOPT) vs the spec's k5_min_jerk (IPOPT)
    from optitraj.robots.rss_parallel import RSSParallel

    f = scan.jerk_function(RSSParallel())
    T1 = scan.argmin_T1(lambda x: scan.kappa_jerk(f, scan.pose_curve(P, x, 5)))
    assert abs(T1 - 0.0697) < 1e-3
