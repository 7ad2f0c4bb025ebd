"""The benchmark harness on a tiny suite: every method, same inputs, honest report files."""

import csv
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from optitraj.cli import app

ROOT = Path(__file__).parent.parent


def test_quick_bench_writes_report(tmp_path, monkeypatch):
    suite = tmp_path / "suite.yaml"
    suite.write_text(f"""name: tiny
repeats: 2
specs:
  - spec: {ROOT / 'problems' / 'puma560_polynomial_joint.yaml'}
    cases: [quintic]
families:
  - name: wp
    generator: waypoints
    joints: 3
    sizes: [3, 4]
    per_size: 1
    seed: 1
    methods: [min_time_rest_chain, ruckig_chain]
""")
    out = tmp_path / "bench"
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(out)])
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 1 + 2 * 2
    assert {row["method"] for row in rows if row["family"] == "wp"} == {"min_time_rest_chain", "ruckig_chain"}
    for row in rows:
        assert row["certified"] == "True" and row["certificate"] == "exact"
    # every ratio recomputed from the records' own durations: duration / fastest on the problem
    # (the csv holds repr(float), so equality is to the last bit up to one division)
    n_slower = 0
    for prob in {row["problem"] for row in rows}:
        mine = [row for row in rows if row["problem"] == prob]
        best = min(float(row["duration_s"]) for row in mine if row["status"] in ("optimal", "feasible"))
        for row in mine:
            want = float(row["duration_s"]) / best
            assert float(row["duration_ratio"]) == pytest.approx(want, rel=1e-15, abs=0), row
            n_slower += want > 1 + 1e-6
    assert n_slower >= 2  # the two methods differ on each wp problem: a real comparison
    # headline: per (method, baseline) the medians over problems of the duration and solve-time
    # ratios, from the csv rows; report.md prints them with 3 significant digits
    md = (out / "report.md").read_text()
    wp = {(row["problem"], row["method"]): row for row in rows if row["family"] == "wp"}
    probs = sorted({p for p, _ in wp})
    d = [float(wp[p, "min_time_rest_chain"]["duration_s"]) / float(wp[p, "ruckig_chain"]["duration_s"])
         for p in probs]
    st = [float(wp[p, "min_time_rest_chain"]["solve_time_s"]) / float(wp[p, "ruckig_chain"]["solve_time_s"])
          for p in probs]
    line = (f"| wp | min_time_rest_chain | ruckig_chain | 2 | {np.median(d):.3g} | {np.median(st):.3g} "
            "| 100 | 100 |")
    assert line in md.splitlines(), md
    assert np.median(d) != 1.0
    # the CLI headline table prints the same medians (4 significant digits)
    assert f"{np.median(d):.4g}" in r.output and f"{np.median(st):.4g}" in r.output
    assert "## wp" in md and "Headline" in md and "## Machine" in md
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html


def test_bad_suite_is_a_user_error(tmp_path):
    suite = tmp_path / "s.yaml"
    suite.write_text("name: x\nrepeats: 0\nfamilies: [{name: a, generator: nope, sizes: []}]\n")
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and "repeats" in r.output and "generator" in r.output
    assert not (tmp_path / "o").exists()
