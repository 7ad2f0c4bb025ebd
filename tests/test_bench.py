"""The benchmark harness on a tiny suite: every method, same inputs, honest report files."""

import csv
from pathlib import Path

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
    # the fastest method on each problem has ratio 1
    for prob in {row["problem"] for row in rows if row["family"] == "wp"}:
        ratios = [float(row["duration_ratio"]) for row in rows if row["problem"] == prob]
        assert min(ratios) == 1.0
    md = (out / "report.md").read_text()
    assert "## wp" in md and "Headline" in md and "## Machine" in md
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html


def test_bad_suite_is_a_user_error(tmp_path):
    suite = tmp_path / "s.yaml"
    suite.write_text("name: x\nrepeats: 0\nfamilies: [{name: a, generator: nope, sizes: []}]\n")
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and "repeats" in r.output and "generator" in r.output
    assert not (tmp_path / "o").exists()
