"""What `optitraj solve` prints (issue 33 items 3, 6, 7): a results table that fits the
terminal without cutting a case name or a number, honouring COLUMNS when piped; a word when
nothing is written; the user's files --overwrite replaced; --csv-rate's uniform samples."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from optitraj.cli import app

ROOT = Path(__file__).parent.parent
SPEC = """name: ur5_study
cases:
  - name: ur5_pick_and_place_with_a_long_name
    kind: waypoints
    times: [0, 1, 2]
    positions: [[0, 0], [0.5, 0.2], [1.0, 0.3]]
    degrees: 5
    limits: {velocity: 3.0, acceleration: 20.0}
"""


def _solve(tmp_path, *args, columns=None):
    spec = tmp_path / "ur5.yaml"
    spec.write_text(SPEC)
    env = {**os.environ}
    if columns:
        env["COLUMNS"] = str(columns)
    # a real pipe: stdout is not a terminal
    return subprocess.run([sys.executable, "-m", "optitraj.cli", "solve", str(spec), *args],
                          capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.parametrize("columns", [80, 120])
def test_results_table_fits_and_cuts_nothing(tmp_path, columns):
    r = _solve(tmp_path, columns=columns)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert max(len(ln) for ln in lines) <= columns
    assert "…" not in r.stdout
    assert "ur5_pick_and_place_with_a_long_name" in r.stdout and "ur5_study" in r.stdout
    for cell in re.findall(r"│([^│]*)", r.stdout):  # every number cell is whole
        for tok in cell.split():
            assert not tok.endswith("…")
    if columns == 80:
        assert "not shown at 80 columns:" in r.stdout
    assert "no files written; use -o DIR" in r.stdout


def test_without_columns_a_pipe_is_160_wide(tmp_path):
    env_cols = os.environ.pop("COLUMNS", None)
    try:
        r = _solve(tmp_path)
    finally:
        if env_cols is not None:
            os.environ["COLUMNS"] = env_cols
    assert r.returncode == 0 and max(len(ln) for ln in r.stdout.splitlines()) <= 160
    assert "not shown at 160 columns" in r.stdout and "method" in r.stdout


def test_overwrite_lists_the_replaced_files_and_csv_rate_is_uniform(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    case = "ur5_pick_and_place_with_a_long_name"
    (out / f"{case}.csv").write_text("my own data\n")
    (out / "notes.txt").write_text("keep me\n")
    (tmp_path / "ur5.yaml").write_text(SPEC)
    r = CliRunner().invoke(app, ["solve", str(tmp_path / "ur5.yaml"), "-o", str(out),
                                 "--overwrite", "--no-plots", "--csv-rate", "50"])
    assert r.exit_code == 0, r.output
    assert f"replaced 1 file(s) optitraj had not written: {case}.csv" in r.output
    assert (out / "notes.txt").read_text() == "keep me\n"
    t = np.loadtxt(out / f"{case}.csv", delimiter=",", skiprows=1)[:, 0]
    np.testing.assert_allclose(np.diff(t), 0.02, rtol=0, atol=1e-12)
    assert t[0] == 0.0 and t[-1] == pytest.approx(2.0)
    assert (out / "summary.md").read_text().startswith("# ur5_study")  # the spec's name
    r = CliRunner().invoke(app, ["solve", str(tmp_path / "ur5.yaml"), "-o", str(out),
                                 "--no-plots"])
    assert r.exit_code == 0 and "replaced" not in r.output  # optitraj's own files now
    bad = CliRunner().invoke(app, ["solve", str(tmp_path / "ur5.yaml"), "--csv-rate", "0"])
    assert bad.exit_code == 2 and "must be > 0" in bad.output
