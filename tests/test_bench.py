"""The benchmark harness on a tiny suite: every method, same inputs, honest report files."""

import csv
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from optitraj.cli import app

ROOT = Path(__file__).parent.parent


def _tiny_suite(tmp_path, repeats: int, families: str = ""):
    """A suite file with the PUMA560 quintic (and ``families``, YAML text) in ``tmp_path``."""
    suite = tmp_path / "suite.yaml"
    suite.write_text(f"name: tiny\nrepeats: {repeats}\nspecs:\n"
                     f"  - spec: {ROOT / 'problems' / 'puma560_polynomial_joint.yaml'}\n"
                     f"    cases: [quintic]\n{families}")
    return suite


def test_quick_bench_writes_report(tmp_path, monkeypatch):
    suite = _tiny_suite(tmp_path, 2, """families:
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
    # headline: per (method, baseline) the medians over problems of the duration ratio, the
    # planner ratio (ours compute_s / theirs) and the end-to-end ratio (ours total_s / their
    # compute_s), from the csv rows; report.md prints them with 3 significant digits
    md = (out / "report.md").read_text()
    wp = {(row["problem"], row["method"]): row for row in rows if row["family"] == "wp"}
    probs = sorted({p for p, _ in wp})
    ours, theirs = "min_time_rest_chain", "ruckig_chain"
    d = [float(wp[p, ours]["duration_s"]) / float(wp[p, theirs]["duration_s"]) for p in probs]
    pl = [float(wp[p, ours]["compute_s"]) / float(wp[p, theirs]["compute_s"]) for p in probs]
    e2e = [float(wp[p, ours]["total_s"]) / float(wp[p, theirs]["compute_s"]) for p in probs]
    line = (f"| wp | {ours} | {theirs} | 2 | {np.median(d):.3g} | {np.median(pl):.3g} "
            f"| {np.median(e2e):.3g} | 100 | 100 |")
    assert line in md.splitlines(), md
    assert np.median(d) != 1.0
    # Ruckig's clock is its calculate() alone: less than its planner's wall time (which also
    # converts its output to the exact form)
    for p in probs:
        assert 0 < float(wp[p, theirs]["compute_s"]) < float(wp[p, theirs]["solve_time_s"])
    assert "`compute_s`: the tool's own computation" in md
    # the CLI headline table prints the same medians (4 significant digits)
    for x in (d, pl, e2e):
        assert f"{np.median(x):.4g}" in r.output
    assert "## wp" in md and "Headline" in md and "## Machine" in md
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html


def test_bad_suite_is_a_user_error(tmp_path):
    suite = tmp_path / "s.yaml"
    suite.write_text("name: x\nrepeats: 0\nfamilies: [{name: a, generator: nope, sizes: []}]\n")
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and "repeats" in r.output and "generator" in r.output
    assert not (tmp_path / "o").exists()


def test_bench_doc_page_is_one_current_page(tmp_path):
    suite = _tiny_suite(tmp_path, 1)
    page = tmp_path / "benchmarks.md"
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(tmp_path / "b"), "--doc", str(page)])
    assert r.exit_code == 0, r.output
    text = page.read_text()
    assert f"optitraj bench {suite} -o {tmp_path / 'b'} --overwrite --doc {page}" in text
    assert "the full suite" in text and "commit " in text and "## Machine" in text
    for key in ("- cpu: ", "- cores: ", "- numpy: ", "- blas: ", "threads: "):
        assert key in text, key
    assert "## puma560_polynomial_joint" in text and "Update (" not in text
    # a --doc folder that does not exist: a message before anything runs, no traceback
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(tmp_path / "c"),
                                 "--doc", str(tmp_path / "nope" / "b.md")])
    assert r.exit_code == 2 and "does not exist" in r.output and "Traceback" not in r.output
    assert not (tmp_path / "c").exists()


def test_chord_deviation_is_the_bench_metric_and_path_deviation_is_not():
    # the bench's shape measure (distance from the straight chords between waypoints) has its
    # own name; ``path_deviation`` stays the planners' distance from the path they follow
    from optitraj.bench.run import BenchProblem, chord_deviation, run_problem

    wp = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    on = np.array([[0.5, 0.0], [1.0, 0.25], [1.0, 1.0]])
    assert chord_deviation(on, wp) == 0.0
    assert chord_deviation(np.array([[0.5, 0.2]]), wp) == pytest.approx(0.2, rel=1e-15)
    case = {"name": "w", "kind": "waypoints_min_time",
            "positions": [[0.0, 0.0], [0.5, 0.3], [1.0, -0.2]],
            "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0}}
    rec, = run_problem(BenchProblem("wp", 3, case, ("min_time_rest_chain",), 1))
    assert rec["chord_deviation"] >= 0.0 and "path_deviation" not in rec
