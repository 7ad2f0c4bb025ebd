"""CLI paths beyond the single-spec solve: a folder of specs (validated before anything is
written), results downgraded to NOT certified, genuine solver failures, validate and schema -o.
Real planners and solvers throughout (IPOPT, TOPP-RA, Ruckig)."""

import json
from pathlib import Path

from typer.testing import CliRunner

from optitraj.cli import app
from optitraj.spec import json_schema

runner = CliRunner()
ROOT = Path(__file__).parent.parent
BAD = ROOT / "tests" / "golden" / "bad"

WAYPOINTS = """name: {name}
cases:
  - name: {case}
    kind: waypoints
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 5
    limits: {{velocity: 1.0, acceleration: 2.0}}
"""

REST = """name: rest
cases:
  - name: two_joints
    kind: min_time_p2p
    start: [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    end: [[1.0, 0.0, 0.0], [-0.5, 0.0, 0.0]]
    limits: {velocity: 1.0, acceleration: 2.0, position: [[-0.1, 1.1], [-0.6, 1.1]]}
"""

PAPER = """name: paper
cases:
  - name: capped
    kind: min_time_p2p
    start: [[1.0, 0.5, 0.52]]
    end: [[6.4, 2.3, 1.22]]
    limits: {{velocity: 3.0, acceleration: 4.0{jerk}}}
    {extra}
"""


def _doc(out):
    return json.loads((out / "result.json").read_text())


def _rendered_markdown(path: Path, links: bool = False) -> list[str]:
    """The images of a summary.md as a CommonMark+tables renderer reads it (markdown-it-py).

    Each image must be a paragraph of images at top level (not swallowed by the table, the list
    or the paragraph above it) and name a file beside summary.md; with ``links`` every relative
    link must name an existing file too. The file ends with one newline.
    """
    from markdown_it import MarkdownIt

    text = path.read_text()
    assert text.endswith("\n") and not text.endswith("\n\n\n"), repr(text[-20:])
    blocks, images = [], []
    for tok in MarkdownIt("commonmark").enable("table").parse(text):
        if tok.nesting == 1:
            blocks.append(tok.type)
        elif tok.nesting == -1:
            blocks.pop()
        for child in tok.children or []:
            if child.type == "image":
                assert blocks == ["paragraph_open"], (blocks, child.attrs)
                assert {c.type for c in tok.children} <= {"image", "softbreak"}, tok.content
                images.append(child.attrs["src"])
            elif child.type == "link_open" and links:
                assert (path.parent / child.attrs["href"]).is_file(), child.attrs["href"]
    for src in images:
        assert (path.parent / src).is_file(), src
    return images


def _rendered_tables(path: Path) -> list[tuple[list[str], list[list[str]]]]:
    """(header cells, body rows) of every table of a markdown file, as markdown-it-py reads it."""
    from markdown_it import MarkdownIt

    tables, cells, row, part = [], None, None, None
    for tok in MarkdownIt("commonmark").enable("table").parse(path.read_text()):
        if tok.type == "table_open":
            cells = ([], [])
        elif tok.type in ("thead_open", "tbody_open"):
            part = cells[0] if tok.type == "thead_open" else cells[1]
        elif tok.type == "tr_open":
            row = []
        elif tok.type == "inline" and row is not None:
            row.append(tok.content)
        elif tok.type == "tr_close":
            part.append(row)
            row = None
        elif tok.type == "table_close":
            tables.append((cells[0][0], cells[1]))
    return tables


def test_solve_folder_validates_every_spec_before_writing_anything(tmp_path):
    src = tmp_path / "specs"
    src.mkdir()
    (src / "a_good.yaml").write_text(WAYPOINTS.format(name="a", case="qa"))
    (src / "b_bad.yaml").write_text((BAD / "01_negative_limit.yaml").read_text())
    (src / "c_bad.yaml").write_text((BAD / "06_even_degree.yaml").read_text())
    out = tmp_path / "out"
    r = runner.invoke(app, ["solve", str(src), "-o", str(out)])
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output
    # every bad spec is named, with its field: nothing solved, nothing written
    for name in ("01_negative_limit", "06_even_degree"):
        for want in (BAD / f"{name}.expected").read_text().splitlines():
            assert want in r.output, (want, r.output)
    assert "b_bad.yaml" in r.output and "c_bad.yaml" in r.output
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["specs"]


def test_solve_folder_writes_one_folder_per_spec_and_an_index(tmp_path):
    src = tmp_path / "specs"
    src.mkdir()
    (src / "first.yaml").write_text(WAYPOINTS.format(name="first", case="q1"))
    (src / "second.yaml").write_text(WAYPOINTS.format(name="second", case="q2")
                                     .replace("velocity: 1.0", "velocity: 0.5"))
    (src / "notes.txt").write_text("not a spec")
    out = tmp_path / "results" / "out"  # a new nested folder: created with its parents
    r = runner.invoke(app, ["solve", str(src), "-o", str(out), "--no-plots"])
    assert r.exit_code == 1, r.output  # the second spec's 0.815625 peak exceeds v = 0.5
    assert sorted(p.name for p in out.iterdir()) == [".optitraj-manifest.json", "first", "second",
                                                     "summary.md"]
    assert _doc(out / "first")["cases"][0]["certified"] is True
    bad = _doc(out / "second")["cases"][0]
    assert bad["status"] == "infeasible" and "velocity of q1 reaches 0.815625" in bad["message"]
    index = (out / "summary.md").read_text()
    assert "| [first](first/summary.md) | 1 | 1 | – |" in index
    assert "| [second](second/summary.md) | 1 | 0 | q2 (infeasible) |" in index
    assert not list(out.glob("*.png")) and not list((out / "first").glob("*.png"))
    # --no-plots: no image links (to files never drawn); the index links every spec's summary
    assert _rendered_markdown(out / "first" / "summary.md") == []
    assert _rendered_markdown(out / "summary.md", links=True) == []
    [(head, rows)] = _rendered_tables(out / "summary.md")
    assert head == ["spec", "cases", "solved & certified", "not ok", "written by"]
    assert [r[:4] for r in rows] == [["[first](first/summary.md)", "1", "1", "–"],
                                     ["[second](second/summary.md)", "1", "0", "q2 (infeasible)"]]
    # a spec gone from the folder: its results stay and the index still lists them, as
    # written by the earlier run
    first_run = json.loads((out / ".optitraj-manifest.json").read_text())["run_id"]
    (src / "second.yaml").unlink()
    r = runner.invoke(app, ["solve", str(src), "-o", str(out), "--no-plots"])
    assert r.exit_code == 0, r.output
    index = (out / "summary.md").read_text()
    assert "1 of 1 specs written by this run" in index
    assert f"| [second](second/summary.md) | 1 | 0 | q2 (infeasible) | EARLIER run `{first_run}` at " in index
    assert _doc(out / "second")["cases"][0]["status"] == "infeasible"
    _rendered_markdown(out / "summary.md", links=True)


def test_solve_folder_into_a_folder_of_someone_else_refuses_before_solving(tmp_path):
    src = tmp_path / "specs"
    src.mkdir()
    (src / "first.yaml").write_text(WAYPOINTS.format(name="first", case="q1"))
    out = tmp_path / "theirs"
    out.mkdir()
    (out / "notes.txt").write_text("their notes")
    r = runner.invoke(app, ["solve", str(src), "-o", str(out)])
    assert r.exit_code == 2, (r.output, r.exception)
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and "--overwrite" in lines[0], r.output
    assert "q1" not in r.output  # nothing solved
    assert [p.name for p in out.iterdir()] == ["notes.txt"]


def test_an_optimizer_result_that_fails_the_exact_check_is_not_certified_exit_1(tmp_path):
    # TOPP-RA enforces its limits at grid points only: its spline's exact peak acceleration
    # exceeds the limit (ratio 1.0877); status stays the tool's, the certificate says no
    spec = tmp_path / "rest.yaml"
    spec.write_text(REST)
    out = tmp_path / "o"
    r = runner.invoke(app, ["solve", str(spec), "-o", str(out), "--planner", "toppra", "--no-plots"])
    assert r.exit_code == 1, r.output
    c = _doc(out)["cases"][0]
    assert c["status"] == "optimal" and c["certified"] is False
    assert "NOT certified: acceleration of q2 reaches 2.1754" in c["message"]
    v = c["certificate"]["violations"][0]
    assert v["quantity"] == "acceleration" and v["joint"] == "q2" and v["limit"] == 2.0
    assert c["max_violation"] == c["certificate"]["worst_ratio"] - 1 > 0.05
    md = (out / "summary.md").read_text()
    assert "| NO | exact |" in md
    assert f"- **two_joints**: {c['message']}" in md.splitlines()  # a note without a suggestion
    # the same case by the default planner is certified: exit 0
    r0 = runner.invoke(app, ["solve", str(spec), "-o", str(tmp_path / "ok"), "--no-plots"])
    assert r0.exit_code == 0, r0.output


def test_ipopt_that_cannot_certify_within_its_refinement_cap_is_solver_failed(tmp_path):
    # real IPOPT on a coarse grid with no refinement round allowed: its answer violates the
    # velocity limit between grid points, which the exact check finds -> solver_failed
    spec = tmp_path / "capped.yaml"
    spec.write_text(PAPER.format(jerk="", extra="grid: 12\n    max_refinements: 0"))
    out = tmp_path / "o"
    r = runner.invoke(app, ["solve", str(spec), "-o", str(out), "--planner", "min_time_ipopt",
                            "--no-plots"])
    assert r.exit_code == 1, r.output
    c = _doc(out)["cases"][0]
    assert c["status"] == "solver_failed" and c["certified"] is False
    assert "not certified after 0 refinements: velocity of q1 reaches 3.0000" in c["message"]
    # the refinement rounds are what make it work: the default cap solves and certifies it
    spec.write_text(PAPER.format(jerk="", extra="grid: 12"))
    r = runner.invoke(app, ["solve", str(spec), "-o", str(tmp_path / "ok"), "--planner",
                            "min_time_ipopt", "--no-plots"])
    assert r.exit_code == 0, r.output


def test_an_exception_inside_a_real_baseline_is_solver_failed_with_its_message(tmp_path):
    # jerk 0.05 cannot brake the 0.52 start acceleration before the velocity limit: Ruckig's
    # calculate() raises RuckigError; the case becomes solver_failed, the run goes on
    spec = tmp_path / "j.yaml"
    spec.write_text(PAPER.format(jerk=", jerk: 0.05", extra="no_overshoot: false"))
    out = tmp_path / "o"
    r = runner.invoke(app, ["solve", str(spec), "-o", str(out), "--planner", "ruckig"])
    assert r.exit_code == 1, r.output
    c = _doc(out)["cases"][0]
    assert c["status"] == "solver_failed" and c["certified"] is False and c["duration_s"] is None
    assert c["message"].startswith("internal error: ruckig.RuckigError:")
    assert "undercut its minimum velocity limit" in c["message"]
    assert "Traceback" not in r.output
    assert not list(out.glob("*.csv"))  # no trajectory, no CSV


def test_validate_exit_codes_and_messages(tmp_path):
    r = runner.invoke(app, ["validate", str(BAD / "19_many_at_once.yaml")])
    assert r.exit_code == 2 and "Traceback" not in r.output
    expected = [ln for ln in (BAD / "19_many_at_once.expected").read_text().splitlines() if ln]
    assert len(expected) == 5
    for line in expected:  # every problem, with its field path and line (golden prefixes)
        assert line in r.output, (line, r.output)
    r = runner.invoke(app, ["validate", str(tmp_path / "missing.yaml")])
    assert r.exit_code == 2 and "file not found" in r.output
    good = tmp_path / "g.yaml"
    good.write_text(WAYPOINTS.format(name="g", case="only"))
    r = runner.invoke(app, ["validate", str(good)])
    assert r.exit_code == 0 and "valid — 1 case(s): only" in r.output


def test_schema_to_a_file(tmp_path):
    out = tmp_path / "schema.json"
    r = runner.invoke(app, ["schema", "-o", str(out)])
    assert r.exit_code == 0 and "wrote" in r.output
    assert json.loads(out.read_text()) == json.loads(json.dumps(json_schema()))
    r = runner.invoke(app, ["schema"])
    assert json.loads(r.output) == json.loads(out.read_text())


def _g(x, nd=4):
    return "–" if x is None else f"{x:.{nd}g}"


def test_summary_markdown_rows_match_result_json(tmp_path):
    spec = tmp_path / "two.yaml"
    spec.write_text("""name: two
cases:
  - name: ok
    kind: waypoints
    paper: {max_peak_velocity: 0.8156, max_peak_acceleration: 1.2528, no_such_metric: 2.0}
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 5
    limits: {velocity: 1.0, acceleration: 2.0}
  - name: slow
    kind: waypoints
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 5
    limits: {velocity: 0.5, acceleration: 2.0}
""")
    out = tmp_path / "o"
    r = runner.invoke(app, ["solve", str(spec), "-o", str(out)])
    assert r.exit_code == 1, r.output
    doc = _doc(out)
    md = (out / "summary.md").read_text().splitlines()
    assert md[0] == "# two" and md[2].startswith(f"Spec: `{spec}` — optitraj ")
    assert md[4:6] == ["| case | method | status | duration [s] | max \\|v\\| | max \\|a\\| | "
                       "max \\|j\\| | κ_jerk | certified | check |",
                       "|---|---|---|---|---|---|---|---|---|---|"]
    for c in doc["cases"]:
        m = c["metrics"]
        cert = "yes" if c["certified"] else "NO"
        assert c["units"] == ["rad"]  # every number of the row carries its unit
        row = (f"| {c['name']} | {c['method']} | {c['status']} | {_g(c['duration_s'])} | "
               f"{_g(m['max_peak_velocity'])} rad/s | {_g(m['max_peak_acceleration'])} rad/s^2 | "
               f"{_g(m['max_peak_jerk'])} rad/s^3 | {_g(m['kappa_jerk'])} rad/s^2.5 | {cert} | exact |")
        assert row in md, (row, md)
        assert f"![{c['name']}]({c['name']}.png)" in md
        assert (out / f"{c['name']}.png").stat().st_size > 1000
    # rendered: the plots are paragraphs of their own after the notes, nothing links elsewhere
    assert _rendered_markdown(out / "summary.md") == [f"{c['name']}.png" for c in doc["cases"]]
    tables = _rendered_tables(out / "summary.md")
    assert [len(rows) for _, rows in tables] == [2, 3]  # cases; the paper's three numbers
    assert [r[0] for r in tables[0][1]] == ["ok", "slow"] and tables[1][0][:3] == ["case", "quantity", "paper"]

    ok = doc["cases"][0]
    ours = ok["metrics"]["max_peak_velocity"]
    diff = 100.0 * (ours - 0.8156) / 0.8156
    assert f"| ok | max_peak_velocity | 0.8156 | {ours:.6g} | {diff:+.3g} % |  |" in md
    acc = ok["metrics"]["max_peak_acceleration"]
    assert len(f"{acc:.7g}") > len(f"{acc:.6g}")  # (so that the printed precision matters)
    da = 100.0 * (acc - 1.2528) / 1.2528
    assert f"| ok | max_peak_acceleration | 1.2528 | {acc:.6g} | {da:+.3g} % |  |" in md
    assert "| ok | no_such_metric | 2 | – | n/a |  |" in md  # a paper number we do not compute
    slow = doc["cases"][1]
    assert f"- **slow**: {slow['message']} — suggestion: {slow['suggestion']}" in md
    assert "## Notes" in md and "## Beside the paper's printed numbers" in md
    # the exact coefficients are written beside the CSV and reload to the same peaks
    from optitraj.trajectory import Trajectory
    from optitraj.verify import exact_peaks

    tj = Trajectory.from_dict(json.loads((out / "ok.trajectory.json").read_text()))
    assert float(exact_peaks(tj)["velocity"][0]) == ok["peaks"]["velocity"][0]


def test_solving_again_replaces_the_output_folder_and_writes_method_artifacts(tmp_path):
    # a re-solve replaces what the earlier run wrote (a case gone from the run: its files go),
    # keeps a file it did not write, and a method's own figures (here the overshoot sweep's
    # plot) are drawn into it
    out = tmp_path / "o"
    spec = ROOT / "problems" / "power_cable_min_time.yaml"
    r = runner.invoke(app, ["solve", str(spec), "-c", "paper_case_fast", "-o", str(out), "--no-plots"])
    assert r.exit_code == 0, r.output
    (out / "mine.txt").write_text("a user's file")
    r = runner.invoke(app, ["solve", str(spec), "-c", "overshoot_sweep", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert f"wrote {out.resolve()}/result.json" in r.output.replace("\n", "")
    names = sorted(p.name for p in out.iterdir())
    # --case merges: paper_case_fast's files stay, next to the new case's
    assert names == [".optitraj-manifest.json", "mine.txt", "overshoot_sweep.csv",
                     "overshoot_sweep.png", "overshoot_sweep.trajectory.json",
                     "overshoot_sweep_sweep.png", "paper_case_fast.csv",
                     "paper_case_fast.trajectory.json", "result.json", "summary.md"]
    assert (out / "mine.txt").read_text() == "a user's file"
    assert (out / "overshoot_sweep_sweep.png").stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]  # no temporary or .old folder
    text = (out / "result.json").read_text()
    assert [c["name"] for c in json.loads(text)["cases"]] == ["paper_case_fast", "overshoot_sweep"]
    assert "NaN" not in text


def test_table_number_format():
    from optitraj.report.writers import fmt

    assert fmt(None) == "–" and fmt(3) == "3" and fmt("x") == "x" and fmt(True) == "True"
    assert fmt(0.123456) == "0.1235" and fmt(1234567.0) == "1.235e+06"
    assert fmt(0.123456, 6) == "0.123456" and fmt(2.0) == "2"


def test_results_document_is_what_result_json_holds(tmp_path):
    import optitraj as ot
    from optitraj.report.writers import results_document, write_results

    spec = tmp_path / "w.yaml"
    spec.write_text(WAYPOINTS.format(name="w", case="q1"))
    results = ot.solve(ot.load_spec(spec))
    out = write_results(results, tmp_path / "o", str(spec), plots=False)
    doc = json.loads(json.dumps(results_document(results, str(spec)), allow_nan=False))
    assert doc == _doc(out) and [c["name"] for c in doc["cases"]] == ["q1"]
