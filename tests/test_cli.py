"""The CLI end to end: exit codes, files written atomically, nothing written on bad input."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from optitraj.cli import app

runner = CliRunner()
ROOT = Path(__file__).parent.parent
JOINT = ROOT / "problems" / "puma560_polynomial_joint.yaml"


def test_solve_writes_contract_files(tmp_path):
    out = tmp_path / "res"
    r = runner.invoke(app, ["solve", str(JOINT), "-o", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads((out / "result.json").read_text())
    assert doc["spec"].endswith("puma560_polynomial_joint.yaml") and doc["optitraj_version"]
    names = [c["name"] for c in doc["cases"]]
    assert names == ["cubic", "quintic", "septic", "mixed_575", "mixed_535"]
    keys = {"name", "kind", "method", "status", "duration_s", "peaks", "limits", "certified",
            "max_violation", "solve_time_s", "objective", "solver", "metrics"}
    for c in doc["cases"]:
        assert keys <= set(c)
        assert c["status"] in {"optimal", "feasible", "infeasible", "solver_failed",
                               "time_limit", "invalid"}
        assert set(c["peaks"]) == {"position", "velocity", "acceleration", "jerk"}
        assert c["certified"] is True
        assert (out / f"{c['name']}.csv").exists() and (out / f"{c['name']}.png").stat().st_size > 1000
    quintic = doc["cases"][1]
    assert quintic["peaks"]["velocity"][0] == pytest.approx(0.815625, rel=1e-12)
    header = (out / "quintic.csv").read_text().splitlines()[0]
    assert header == "t[s],q_theta[rad],qd_theta[rad/s],qdd_theta[rad/s^2],qddd_theta[rad/s^3]"
    # the CSV's columns are the written exact trajectory's position..jerk at its times
    from scipy.interpolate import PPoly

    tj = json.loads((out / "quintic.trajectory.json").read_text())
    pp = PPoly(np.transpose(np.array(tj["coeffs"])[..., ::-1], (2, 0, 1)).copy(), tj["breaks"])
    data = np.loadtxt(out / "quintic.csv", delimiter=",", skiprows=1)
    for k in range(4):
        np.testing.assert_allclose(data[:, 1 + k], pp.derivative(k)(data[:, 0])[:, 0], atol=1e-9)
    assert data[0, 0] == 0.0 and data[-1, 0] == 10.0
    assert "Beside the paper" in (out / "summary.md").read_text()
    assert not list(out.glob(".optitraj-tmp-*")), "staging folder left behind"


def test_invalid_spec_exit_2_and_nothing_written(tmp_path):
    out = tmp_path / "never"
    bad = ROOT / "tests" / "golden" / "bad" / "19_many_at_once.yaml"
    r = runner.invoke(app, ["solve", str(bad), "-o", str(out)])
    assert r.exit_code == 2
    assert "cases[0].limits.velocity" in r.output and "Traceback" not in r.output
    assert not out.exists() and not list(tmp_path.iterdir())


def test_infeasible_case_exit_1_with_reason_and_fix(tmp_path):
    spec = tmp_path / "tight.yaml"
    spec.write_text("""name: tight
cases:
  - name: fast
    kind: waypoints
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 5
    limits: {velocity: 0.5, acceleration: 2.0}
""")
    r = runner.invoke(app, ["solve", str(spec), "-o", str(tmp_path / "o")])
    assert r.exit_code == 1
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    c = doc["cases"][0]
    assert c["status"] == "infeasible" and not c["certified"]
    assert "velocity of q1 reaches 0.815625 rad/s at t=5 s, limit 0.5 rad/s" in c["message"]
    assert "x1.63125" in c["suggestion"]  # 0.815625 / 0.5


def test_unknown_case_and_planner_are_user_errors():
    r = runner.invoke(app, ["solve", str(JOINT), "--case", "nope"])
    assert r.exit_code == 2 and "no case named nope" in r.output
    r = runner.invoke(app, ["solve", str(JOINT), "--planner", "nope"])
    assert r.exit_code == 2 and "unknown planner" in r.output


def test_validate_schema_list():
    r = runner.invoke(app, ["validate", str(JOINT)])
    assert r.exit_code == 0 and "5 case(s)" in r.output
    r = runner.invoke(app, ["schema"])
    assert r.exit_code == 0 and json.loads(r.output)["title"] == "optitraj problem spec"
    r = runner.invoke(app, ["list", "--problems", str(ROOT / "problems")])
    assert r.exit_code == 0 and "waypoints" in r.output and "puma560_polynomial_joint.yaml" in r.output


def test_certify_command_reports_where_and_by_how_much(tmp_path):
    t = np.linspace(0, 1, 1001)
    q = np.c_[np.sin(2 * np.pi * t), 0.1 * t]
    csv = tmp_path / "log.csv"
    csv.write_text("t,q_a,q_b\n" + "\n".join(f"{a},{b},{c}" for a, (b, c) in zip(t, q)))
    lim = tmp_path / "lim.yaml"
    lim.write_text("velocity: [5.0, 1.0]\n")
    r = runner.invoke(app, ["certify", str(csv), "--limits", str(lim), "--json", str(tmp_path / "c.json")])
    assert r.exit_code == 1, r.output
    rep = json.loads((tmp_path / "c.json").read_text())
    assert rep["method"] == "sampled" and rep["resolution_s"] == pytest.approx(1e-3)
    v = rep["violations"][0]
    assert v["joint"] == "a" and v["quantity"] == "velocity"
    assert v["ratio"] == pytest.approx(2 * np.pi / 5, rel=1e-3)
    lim.write_text("velocity: [-1, 1]\nextra: 3\n")
    r = runner.invoke(app, ["certify", str(csv), "--limits", str(lim)])
    assert r.exit_code == 2 and "velocity[0]" in r.output and "extra" in r.output


def test_installed_entry_point_runs(tmp_path):
    exe = Path(sys.executable).parent / "optitraj"
    r = subprocess.run([str(exe), "solve", str(JOINT), "-c", "quintic", "-o", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "quintic" in r.stdout and "certified" in r.stdout
