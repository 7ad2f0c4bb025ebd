"""`optitraj certify` honours the units in a CSV header and says them (issue 33 items 1-2).

Oracle: the same motion written in deg and in rad certifies alike against a limit written in
deg; values print in SI with the deg value beside. The motion is q = A (1 - cos(pi t / 2)) with
its exact velocity column, peaking at 40.5 deg/s at t = 1 s.
"""

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from optitraj.cli import app

GOLDEN = Path(__file__).parent / "golden" / "certify"
PEAK_DEG_S = 40.5


def _write(path, unit_q="deg", unit_v="deg/s", scale=1.0):
    t = np.linspace(0.0, 2.0, 201)
    a = PEAK_DEG_S / (math.pi / 2) * scale
    q, qd = a * (1 - np.cos(math.pi * t / 2)), a * math.pi / 2 * np.sin(math.pi * t / 2)
    rows = [f"t[s],q_a[{unit_q}],qd_a[{unit_v}]"] + [f"{x!r},{y!r},{z!r}" for x, y, z in zip(t.tolist(), q.tolist(), qd.tolist())]
    path.write_text("\n".join(rows) + "\n")
    return path


def _certify(tmp_path, csv, limits, *extra):
    (tmp_path / "lim.yaml").write_text(limits)
    return CliRunner().invoke(app, ["certify", csv, "-l", "lim.yaml", *extra],
                              env={"COLUMNS": "120"})


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _golden(name, text):
    path = GOLDEN / name
    if os.environ.get("OPTITRAJ_UPDATE_GOLDEN"):
        path.parent.mkdir(exist_ok=True)
        path.write_text(text)
    assert text == path.read_text(), f"{name} differs (OPTITRAJ_UPDATE_GOLDEN=1 to regenerate)"


def test_deg_csv_passes_a_deg_limit_and_says_which_limit_is_worst(here):
    _write(here / "deg.csv")
    r = _certify(here, "deg.csv", "units: deg\nvelocity: 60\n", "--json", "rep.json")
    assert r.exit_code == 0, r.output
    _golden("pass_deg.txt", r.output)
    assert "within limits" in r.output and "velocity of a at t=1 s" in r.output
    assert "(40.5 deg/s), limit 1.0472 rad/s (60 deg/s)" in r.output
    rep = json.loads((here / "rep.json").read_text())
    assert rep["worst_ratio"] == pytest.approx(40.5 / 60, rel=1e-12) and rep["units"] == ["rad"]
    # the same motion in rad: the same verdict and ratio
    _write(here / "rad.csv", "rad", "rad/s", math.pi / 180)
    r = _certify(here, "rad.csv", "units: deg\nvelocity: 60\n", "--json", "rep2.json")
    assert r.exit_code == 0, r.output
    assert json.loads((here / "rep2.json").read_text())["worst_ratio"] == pytest.approx(40.5 / 60)


def test_violation_table_shows_si_and_the_users_unit(here):
    _write(here / "deg.csv")
    r = _certify(here, "deg.csv", "units: deg\nvelocity: 30\n")
    assert r.exit_code == 1, r.output
    _golden("fail_deg.txt", r.output)
    assert "0.706858 rad/s (40.5 deg/s)" in r.output and "0.523599 rad/s (30 deg/s)" in r.output
    assert "1.35" in r.output  # 40.5 / 30


@pytest.mark.parametrize("header, column, why", [
    ("t[s],q_a[furlong]", "q_a[furlong]", "unknown unit [furlong]"),
    ("t[s],q_a[deg],qd_a[deg]", "qd_a[deg]", "write [deg/s]"),
    ("t[s],q_a[deg],qd_a", "qd_a", "has no unit"),
    ("t[s],q_a[deg],qd_a[mm/s]", "qd_a[mm/s]", "inconsistent unit"),
    ("t[min],q_a", "t[min]", "unknown time unit"),
])
def test_unknown_or_inconsistent_unit_is_exit_2_naming_the_column(here, header, column, why):
    n = header.count(",")
    (here / "x.csv").write_text(header + "\n" + "\n".join(",".join([str(i)] * (n + 1))
                                                         for i in range(3)) + "\n")
    r = _certify(here, "x.csv", "velocity: 1\n")
    assert r.exit_code == 2, r.output
    assert f"column '{column}'" in r.output and why in r.output and "Traceback" not in r.output


def test_limits_in_mm_for_a_joint_in_deg_is_refused(here):
    _write(here / "deg.csv")
    r = _certify(here, "deg.csv", "units: mm\nvelocity: 1\n")
    assert r.exit_code == 2 and "column 'q_a' is in [deg]" in r.output


def test_header_units_convert_to_si_in_the_library(tmp_path):
    import optitraj as ot
    from optitraj.trajectory_io import read_csv_units

    p = tmp_path / "m.csv"
    p.write_text("t[ms],x[mm],theta[deg]\n0,0,0\n500,250,90\n1000,1000,180\n")
    tr, units = read_csv_units(p)
    np.testing.assert_allclose(tr.t, [0, 0.5, 1.0])
    np.testing.assert_allclose(tr.position, [[0, 0], [0.25, math.pi / 2], [1.0, math.pi]])
    assert units == ("mm", "deg") and tr.joint_names == ("x", "theta")
    assert ot.read_csv(p).joint_names == ("x", "theta")
    q = tmp_path / "q.csv"  # the optitraj layout: q_ then qd_ columns, each in its unit
    q.write_text("t[s],q_x[mm],qd_x[mm/s],qdd_x[m/s^2]\n0,0,0,1\n1,500,1000,1\n2,2000,2000,1\n")
    tr, units = read_csv_units(q)
    np.testing.assert_allclose(tr.velocity[:, 0], [0, 1, 2])
    np.testing.assert_allclose(tr.acceleration[:, 0], [1, 1, 1])
    assert units == ("mm",) and tr.estimated == ("jerk",)
