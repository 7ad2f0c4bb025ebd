"""`optitraj certify` of optitraj's own files: the exact .trajectory.json is checked exactly (the
same extrema as the in-memory result), a foreign JSON is refused, and the finite-difference
caveat names only what a limit actually checks."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import optitraj as ot
from optitraj.cli import app

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "problems" / "puma560_polynomial_joint.yaml"


def test_certify_reads_our_trajectory_json_exactly(tmp_path):
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["solve", str(SPEC), "-c", "mixed_575", "-o", str(out), "--no-plots"])
    assert res.exit_code == 0, res.output
    r = ot.solve(ot.load_spec(SPEC).case("mixed_575"))
    peak_v = float(r.verification.peaks["velocity"][0])
    path = out / "mixed_575.trajectory.json"
    # just above and just below the exact velocity peak: only an exact check separates them
    for scale, code in ((1 + 1e-7, 0), (1 - 1e-7, 1)):
        (tmp_path / "L.yaml").write_text(f"velocity: {peak_v * scale!r}\n")
        res = CliRunner().invoke(app, ["certify", str(path), "-l", str(tmp_path / "L.yaml"),
                                       "--json", str(tmp_path / "v.json")])
        assert res.exit_code == code, res.output
        assert "check exact (continuous time)" in res.output
        rep = json.loads((tmp_path / "v.json").read_text())
        assert rep["method"] == "exact"
        assert abs(rep["worst_ratio"] - 1 / scale) < 1e-12
    # the same piecewise polynomial as in memory
    tr = ot.certify(path, {"velocity": 10.0})
    assert np.allclose(tr.peaks["velocity"], r.verification.peaks["velocity"], rtol=0, atol=1e-13)


def test_certify_refuses_a_json_that_is_not_our_trajectory(tmp_path):
    (tmp_path / "L.yaml").write_text("velocity: 1.0\n")
    for i, (text, why) in enumerate((('{"a": 1}', "not an optitraj trajectory"),
                                     ("[1, 2]", "not an optitraj trajectory"),
                                     ('"breaks"', "not an optitraj trajectory"),
                                     ("[1, 2", "not valid JSON"),
                                     ('{"type": "piecewise_polynomial", "breaks": [0, 1]}',
                                      "invalid piecewise polynomial"))):
        p = tmp_path / f"t{i}.json"
        p.write_text(text)
        res = CliRunner().invoke(app, ["certify", str(p), "-l", str(tmp_path / "L.yaml")])
        assert res.exit_code == 2, (text, res.output, res.exception)
        assert "Traceback" not in res.output and str(p) in res.output and why in res.output


def test_finite_difference_note_names_only_checked_quantities(tmp_path):
    t = np.linspace(0.0, 1.0, 201)
    csv = "t,q_a\n" + "".join(f"{float(x)!r},{float(np.sin(x))!r}\n" for x in t)
    (tmp_path / "p.csv").write_text(csv)
    v = ot.certify(tmp_path / "p.csv", {"velocity": 2.0})
    assert list(v.notes) == ["estimated by finite differences: velocity"]
    v = ot.certify(tmp_path / "p.csv", {"position": [-2.0, 2.0]})
    assert not any("finite differences" in n for n in v.notes)
    v = ot.certify(tmp_path / "p.csv", {"velocity": 2.0, "jerk": 5.0})
    assert [n for n in v.notes if "finite" in n] == ["estimated by finite differences: velocity, jerk"]


def _csv(tmp_path, text, name="x.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_csv_time_must_strictly_increase_and_the_row_is_named(tmp_path):
    import pytest

    from optitraj.errors import TrajectoryInputError

    # rows: header = 1, then data rows 2, 3, 4; the repeated time is on file row 4
    p = _csv(tmp_path, "t,q_a\n0,0\n0.5,1\n0.5,2\n1.0,3\n")
    with pytest.raises(TrajectoryInputError, match=r"time must strictly increase \(row 4\)$"):
        ot.read_csv(p)
    p = _csv(tmp_path, "t,q_a\n0,0\n1.0,1\n0.5,2\n", "y.csv")
    with pytest.raises(TrajectoryInputError, match=r"\(row 4\)$"):
        ot.read_csv(p)


def test_csv_with_plain_position_columns_reads_every_column(tmp_path):
    p = _csv(tmp_path, "t,shoulder,elbow\n0,0.0,1.0\n0.5,0.25,1.5\n1.0,1.0,3.0\n")
    tr = ot.read_csv(p)
    assert tr.joint_names == ("shoulder", "elbow")
    np.testing.assert_array_equal(tr.sample(tr.t, 0), [[0.0, 1.0], [0.25, 1.5], [1.0, 3.0]])
    assert tr.estimated == ("velocity", "acceleration", "jerk")


@pytest.mark.parametrize("grid", [41, 31, 7])  # 31, 7: the path's knots 1/3, 2/3 are grid points
def test_certify_routes_each_toppra_output_to_its_exact_form(grid):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from toppra.parametrizer import ParametrizeConstAccel

    from optitraj.certification import as_trajectory, toppra_to_trajectory

    ss = np.linspace(0, 1, 4)
    path = ta.SplineInterpolator(ss, np.array([[0, 0], [0.3, 0.5], [0.8, 0.4], [1.0, 1.0]]))
    cons = [constraint.JointVelocityConstraint(np.array([[-1.0, 1.0]] * 2)),
            constraint.JointAccelerationConstraint(np.array([[-2.0, 2.0]] * 2))]
    inst = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, 1, grid), parametrizer="ParametrizeSpline")
    spl = inst.compute_trajectory(0, 0)
    sd = inst.problem_data.sd_vec
    ca_ = ParametrizeConstAccel(path, inst.problem_data.gridpoints, sd)
    a, b = as_trajectory(spl), as_trajectory(ca_)
    # the spline parametrizer is its cubic spline in time; the const-accel one its composition
    ts = np.linspace(0, spl.duration, 57)
    np.testing.assert_allclose(a.sample(ts, 0), spl(ts), atol=1e-9)
    tb = np.linspace(0, float(ca_.duration), 57)
    np.testing.assert_allclose(b.sample(tb, 0), ca_(tb), atol=1e-9)
    assert b.n_segments == toppra_to_trajectory(ca_).n_segments >= grid - 1
    assert np.all(np.diff(b.breaks) > 0)  # no zero-length piece where a knot is a grid point
    # every piece of the composition lies in ONE spline interval: its exact velocity agrees
    # with TOPP-RA's own evaluation inside every piece, also next to the knots
    tm = 0.5 * (b.breaks[:-1] + b.breaks[1:])
    np.testing.assert_allclose(b.sample(tm, 1), ca_(tm, 1), atol=1e-9)


def test_csv_log_with_other_channels_reads_the_joint_columns_only(tmp_path):
    # a robot log: optitraj's columns plus channels of its own (no q/qd/qdd/qddd prefix)
    p = _csv(tmp_path, "t,q_a,motor_temp,qd_a,status\n0,0.0,31.5,0.0,1\n0.5,0.25,31.7,1.0,1\n1.0,1.0,31.9,2.0,0\n")
    tr = ot.read_csv(p)
    assert tr.joint_names == ("a",) and tr.estimated == ("acceleration", "jerk")
    np.testing.assert_array_equal(tr.position[:, 0], [0.0, 0.25, 1.0])
    np.testing.assert_array_equal(tr.velocity[:, 0], [0.0, 1.0, 2.0])


def test_csv_blank_and_empty_rows_are_skipped(tmp_path):
    # spreadsheet exports end with blank lines or rows of empty cells: they are not samples
    p = _csv(tmp_path, "t,q_a\n\n0,0.0\n , \n0.5,0.25\n1.0,1.0\n,\n\n")
    tr = ot.read_csv(p)
    np.testing.assert_array_equal(tr.t, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(tr.position[:, 0], [0.0, 0.25, 1.0])
