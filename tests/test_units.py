"""Every output says its unit: CSV headers per joint and derivative, the results table and
summary.md, result.json's units; mixed-unit robots never aggregate peaks across units."""

from pathlib import Path

import numpy as np

import optitraj as ot
from optitraj.units import by_unit, peak_text, si_units, unit

ROOT = Path(__file__).resolve().parents[1]


def test_si_units_from_declared_units():
    assert si_units("deg", 2) == ("rad", "rad")
    assert si_units(["rad", "mm"], 2) == ("rad", "m")
    assert si_units(None, 3) == ("SI",) * 3
    assert si_units(["rad"], 2) == ("SI", "SI")  # a wrong count is not guessed
    assert unit("m", 2) == "m/s^2" and unit("rad", 0) == "rad"
    assert by_unit([1.0, 3.0, 2.0], ["rad", "m", "rad"]) == {"rad": 2.0, "m": 3.0}


def test_csv_header_names_every_unit_and_reads_back(tmp_path):
    traj = ot.waypoint_polynomial([0, 1, 2], [[0, 0], [1, 0.5], [2, 0.2]], degrees=5,
                                  joint_names=("theta", "d"))
    text = traj.to_csv(tmp_path / "x.csv", units=("rad", "m"))
    header = text.splitlines()[0].split(",")
    assert header == ["t[s]", "q_theta[rad]", "q_d[m]", "qd_theta[rad/s]", "qd_d[m/s]",
                      "qdd_theta[rad/s^2]", "qdd_d[m/s^2]", "qddd_theta[rad/s^3]", "qddd_d[m/s^3]"]
    back = ot.read_csv(tmp_path / "x.csv")
    assert back.joint_names == ("theta", "d")
    t = back.t
    for k in range(4):
        assert np.allclose(back.sample(t, k), traj.sample(t, k), rtol=0, atol=1e-12)


def test_mixed_unit_robot_peaks_are_per_unit():
    spec = ot.load_spec(ROOT / "problems" / "power_cable_min_time.yaml")
    r = ot.solve(spec.case("dual_manipulator"))
    names, units = r.trajectory.joint_names, r.units
    assert set(units) == {"rad", "m"} and len(units) == len(names)
    m = r.metrics
    assert "max_peak_velocity" not in m and "mean_peak_velocity" not in m
    v = r.verification.peaks["velocity"]
    for u in ("rad", "m"):
        want = max(float(x) for x, uu in zip(v, units) if uu == u)
        assert m["max_peak_velocity_by_unit"][u] == want
    text = peak_text(m, "velocity", 1)
    assert "rad/s" in text and "m/s" in text
    assert r.to_dict()["units"] == list(units)


def test_single_unit_results_keep_the_plain_maxima_and_say_their_unit():
    spec = ot.load_spec(ROOT / "problems" / "puma560_polynomial_joint.yaml")
    r = ot.solve(spec.case("quintic"))
    assert r.units == ("rad",)
    assert r.metrics["max_peak_velocity"] == float(r.verification.peaks["velocity"][0])
    assert peak_text(r.metrics, "velocity", 1) == f"{r.metrics['max_peak_velocity']:.5g} rad/s"
    b = ot.solve(ot.load_spec(ROOT / "problems" / "lightweight_arm_bezier.yaml").cases[0])
    assert set(b.units) == {"m"}
