"""Hostile input through the real CLI: exit 2, one clear message, no traceback, bounded memory.

Spec files that are not UTF-8, nest hundreds of levels, alias themselves or expand like a bomb,
carry bad tags or 310-digit numbers; user text with console-markup brackets; certify's CSV and
limits files. The exact messages are golden files (tests/golden/bad/2*-3*); here every one goes
through ``optitraj validate``/``solve``/``certify`` as a user would run it.
"""

import tracemalloc
from pathlib import Path
from types import SimpleNamespace

import pytest
from typer.testing import CliRunner

from optitraj.cli import _print_notes, app, console
from optitraj.errors import SpecError
from optitraj.report.console import results_table
from optitraj.spec import load_spec, parse_spec
from optitraj.spec.reading import MAX_DEPTH

runner = CliRunner()
ROOT = Path(__file__).parent.parent
BAD = ROOT / "tests" / "golden" / "bad"
SMALL = """name: {name}
cases:
  - name: a
    kind: waypoints
    times: [0, 1, 2]
    positions: [0, 0.5, 1]
"""


def _run(*args):
    r = runner.invoke(app, [str(a) for a in args])
    assert "Traceback" not in r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r


def _invalid(*args, message: str):
    r = _run(*args)
    assert r.exit_code == 2, r.output
    assert "error:" in r.output and message in r.output, r.output
    return r


@pytest.mark.parametrize("name, message", [
    ("34_latin1", "not UTF-8 text: byte 0xe9 on line 1"),
    ("35_utf16", "encoded as UTF-16"),
    ("36_binary", "binary data (NUL bytes)"),
    ("27_deep_nesting", f"nested more than {MAX_DEPTH} levels deep"),
    ("33_alias_depth", "levels deep (counting aliases)"),
    ("26_recursive_alias", "recursive alias"),
    ("28_alias_bomb", "aliases expand this file to more than 1,000,000 values"),
    ("32_merge_bomb", "aliases expand this file to more than 1,000,000 values"),
    ("25_bad_tag", "value '1.5' is not a valid int (line 1)"),
    ("24_huge_integer", "cases[0].limits.velocity: number too large"),
    ("29_markup_in_value", "unknown kind '[bold]x[/x]'"),
    ("30_lone_surrogate", "name: contains U+D800"),
    ("31_control_character", "character U+0007 is not allowed"),
    ("20_limits_typo", "limits.velocty: unknown field, did you mean `velocity`? (allowed: position, "
                       "velocity, acceleration, jerk)"),
    ("23_bracket_key", 'cases[0].limits."velocity[0]": unknown field'),
])
def test_validate_hostile_spec(name, message):
    r = _invalid("validate", BAD / f"{name}.yaml", message=message)
    assert str(BAD / f"{name}.yaml") in r.output  # the message names the file


def test_one_error_does_not_hide_the_next_in_the_same_case():
    r = _invalid("validate", BAD / "22_first_error_hides_none.yaml",
                 message="limits.position[0]: lower bound must be < upper bound")
    assert "limits.velocity: 3 values for 2 joints" in r.output


def test_one_joint_flat_start_names_the_shape_once():
    r = _invalid("validate", BAD / "21_one_joint_flat_start.yaml",
                 message="cases[0].start: must be a list of lists, e.g. [[0.0, 0.4, 0.0]]")
    assert "1 problem found" in r.output and "start[0]" not in r.output


@pytest.mark.parametrize("name", ["34_latin1", "28_alias_bomb", "27_deep_nesting"])
def test_solve_rejects_hostile_spec_and_writes_nothing(tmp_path, name):
    out = tmp_path / "out"
    _invalid("solve", BAD / f"{name}.yaml", "-o", out, message="problem found")
    assert not out.exists()


def test_alias_bomb_is_rejected_in_bounded_memory():
    tracemalloc.start()
    try:
        with pytest.raises(SpecError, match="aliases expand"):
            load_spec(BAD / "28_alias_bomb.yaml")  # 10^9 values if expanded
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50e6, peak


def test_utf8_bom_spec_is_read(tmp_path):
    f = tmp_path / "bom.yaml"
    f.write_bytes(b"\xef\xbb\xbf" + SMALL.format(name="bom").encode())
    r = _run("validate", f)
    assert r.exit_code == 0 and "1 case(s): a" in r.output


def test_parse_spec_rejects_cyclic_and_deep_python_data():
    cyclic: list = []
    cyclic.append(cyclic)
    with pytest.raises(SpecError, match="contains itself"):
        parse_spec({"name": "x", "cases": cyclic})
    deep: list = []
    for _ in range(500):
        deep = [deep]
    with pytest.raises(SpecError, match="levels deep"):
        parse_spec({"name": "x", "cases": deep})
    with pytest.raises(SpecError, match="number too large"):
        parse_spec({"name": "x", "cases": [{"name": "a", "kind": "waypoints", "times": [0, 10 ** 400],
                                            "positions": [0, 1]}]})


# ------------------------------------------------------------------ markup printed literally
MARKUP = "[/x] [bold]b[/bold] :smile:"


def test_markup_in_spec_name_and_path_prints_literally(tmp_path):
    d = tmp_path / "[bold]d["  # with the file name below, the path holds a closing tag "[/x]"
    d.mkdir()
    f = d / "x][red]s.yaml"
    f.write_text(SMALL.format(name=repr(MARKUP)))
    assert "[/x]" in str(f)
    r = _run("validate", f)
    assert r.exit_code == 0 and str(f) in r.output
    r = _run("solve", f, "--no-plots")
    assert r.exit_code == 0, r.output
    assert f"{MARKUP} ({f})" in r.output  # the results-table title, literally
    missing = d / "x]missing.yaml"
    _invalid("validate", missing, message=f"{missing}: 1 problem found")


def test_list_prints_markup_file_names_literally(tmp_path):
    (tmp_path / "[bold]bad.yaml").write_text("name: t\n")
    (tmp_path / "[red]ok[/red].yaml".replace("/", "")).write_text(SMALL.format(name="ok"))
    r = _run("list", "--problems", tmp_path)
    assert r.exit_code == 0
    assert "[bold]bad.yaml" in r.output and "invalid: 1 problem(s)" in r.output
    assert "[red]ok[red].yaml" in r.output


def test_results_table_and_notes_print_user_text_literally():
    res = SimpleNamespace(name="[bold]case", method="[/m]", ok=False, message=f"bad {MARKUP}",
                          suggestion="[red]try[/]", metrics={}, verification=None,
                          duration_s=None, solve_time_s=0.0,
                          status=SimpleNamespace(value="infeasible", ok=False))
    with console.capture() as cap:
        console.print(results_table([res], f"spec {MARKUP}"))
        _print_notes([res])
    text = cap.get()
    for s in (f"spec {MARKUP}", "[bold]case", "[/m]", f"[bold]case: bad {MARKUP}", "suggestion: [red]try[/]"):
        assert s in text, text


# ------------------------------------------------------------------ certify
def _csv(tmp_path, text, name="log.csv", encoding=None):
    f = tmp_path / name
    if isinstance(text, bytes):
        f.write_bytes(text)
    else:
        f.write_text(text, encoding=encoding)
    return f


def _limits(tmp_path, text, name="lim.yaml"):
    f = tmp_path / name
    f.write_text(text)
    return f


OK_CSV = "t,q_a\n0,0\n0.5,0.5\n1,1\n"


def test_certify_reads_a_csv_with_utf8_bom(tmp_path):
    f = _csv(tmp_path, OK_CSV, encoding="utf-8-sig")
    assert f.read_bytes().startswith(b"\xef\xbb\xbf")
    r = _run("certify", f, "--limits", _limits(tmp_path, "velocity: 2.0\n"))
    assert r.exit_code == 0 and "within limits" in r.output, r.output
    r = _run("certify", f, "--limits", _limits(tmp_path, "velocity: 0.5\n", "tight.yaml"))
    assert r.exit_code == 1 and "LIMITS EXCEEDED" in r.output  # it really checked


@pytest.mark.parametrize("limits, message", [
    ("", "the file is empty"),
    ("# nothing here\n", "the file is empty"),
    ("units: deg\n", "no limit given: nothing to check"),
    ("{}\n", "no limit given: nothing to check"),
    ('"velocity[0]": 1\nvelocity: 1\n', '"velocity[0]": unknown field, did you mean `velocity`? '
     '(allowed: position, velocity'),
    ("velocity: " + "9" * 310 + "\n", "velocity: number too large"),
    ("acceleration: [" + "1" * 400 + "]\n", "acceleration[0]: number too large"),
    ("velocity: " + "[" * 300 + "]" * 300 + "\n", "levels deep"),
    ("velocity: &v [*v]\n", "recursive alias"),
    ("velocity: !!float abc\n", "is not a valid float"),
    ("velcity: 1\n", "velcity: unknown field, did you mean `velocity`? (allowed: position, velocity, "
     "acceleration, jerk, units"),
    ("velocity: .nan\n", "velocity: must be a finite number (no NaN/inf)"),
    ("acceleration: [1.0, .inf]\n", "acceleration[1]: must be a finite number (no NaN/inf)"),
])
def test_certify_bad_limits_file(tmp_path, limits, message):
    _invalid("certify", _csv(tmp_path, OK_CSV), "--limits", _limits(tmp_path, limits), message=message)


def test_certify_limits_file_not_utf8(tmp_path):
    f = tmp_path / "lim.yaml"
    f.write_bytes("velocity: 1  # café\n".encode("latin-1"))
    _invalid("certify", _csv(tmp_path, OK_CSV), "--limits", f, message="not UTF-8 text")


@pytest.mark.parametrize("content, message", [
    ("t,qd_a,qdd_a\n0,0,1\n1,1,1\n", "columns qd_*, qdd_* but no position columns q_<joint>"),
    ("t,qd_a\n0,0\n1,1\n", "columns qd_* but no position columns q_<joint>"),
    ("t,q_a\n0,0\n", "need a header and at least 2 data rows"),
    ("t,q_a\n0,nan\n1,1\n", "NaN/inf in row 2, column 'q_a'"),
    ("caf\xe9".encode("latin-1") + b"\nt,q_a\n0,0\n1,1\n", "not UTF-8 text"),
    ("t,q_a\n0,0\n1,1\n".encode("utf-16"), "UTF-16"),
    (b"t,q_a\n0,\x00\n1,1\n", "binary data"),
    ("t,q_a\n0,0,5\n1,1\n", "row 2 has 3 columns, header 2"),
    ("t,q_a\n0,0\n1," + "9" * 400 + "\n", "NaN/inf in row 3"),
    ("t\n0\n1\n", "no joint columns"),
    ("t,q_a,q_a\n0,0,0\n1,1,1\n", "column 'q_a' appears more than once"),
    ("t,q_a\n0,1e308\n1e-300,-1e308\n1,0\n", "the velocity estimated from the samples by finite differences is not finite"),
    ("x,q_a\n0,0\n1,1\n", "first column must be time ('t'), got 'x'"),
    ("t,q_a,q_b,qd_b,qd_a\n0,0,0,0,0\n1,1,1,1,1\n",
     "columns qd_* name joints ['b', 'a'], expected ['a', 'b']"),
])
def test_certify_bad_csv(tmp_path, content, message):
    _invalid("certify", _csv(tmp_path, content), "--limits", _limits(tmp_path, "velocity: 1\n"),
             message=message)


def test_certify_markup_column_names_print_literally(tmp_path):
    f = _csv(tmp_path, "t,q_[b],q_[/x]\n0,0,0\n1,5,5\n")
    r = _run("certify", f, "--limits", _limits(tmp_path, "velocity: 1\n"))
    assert r.exit_code == 1, r.output
    rows = [ln for ln in r.output.splitlines() if "velocity" in ln and "│" in ln]
    assert any("[b]" in ln for ln in rows) and any("[/x]" in ln for ln in rows), r.output


def test_certify_and_schema_refuse_an_unwritable_output_before_work(tmp_path):
    r = _invalid("certify", _csv(tmp_path, OK_CSV), "--limits", _limits(tmp_path, "velocity: 2\n"),
                 "--json", "/dev/null/x.json", message="--json: cannot write /dev/null/x.json")
    assert "within limits" not in r.output  # refused before checking, not after
    _invalid("schema", "-o", tmp_path, message="--out: cannot write")


def test_limits_file_with_a_lone_surrogate_is_named_once(tmp_path):
    # the project's message, once: not pydantic's own "unable to parse raw data" beside it
    from optitraj.certification import load_limits

    f = tmp_path / "lim.yaml"
    f.write_text('velocity: 1\nunits: "\\ud800"\n')
    with pytest.raises(SpecError) as info:
        load_limits(f, 1)
    assert [str(i) for i in info.value.issues] == [
        "units: contains U+D800, a lone surrogate that is not a character (line 2)"]


@pytest.mark.parametrize("name, message", [
    ("50_close_times", "cases[0].times[2]: 1.000000000000001 s is 1.11022e-15 s after times[1]"),
    ("51_duration_out_of_range", "cases[0].tm: 1e-300 s is outside the numeric contract's range"),
    ("52_near_repeated_path_waypoint", "cases[0].positions[2]: [1.000000000000001, 1.0] is"),
    ("53_limit_and_distance_out_of_range", "cases[1].end[0][0]: 1e+300 rad is beyond"),
])
def test_solve_refuses_near_degenerate_numbers_before_planning(tmp_path, name, message):
    # issue 32: these validated, then crashed (close times), printed numpy/CasADi warnings or
    # ended in `coeffs must be finite`; now `optitraj solve` says which field, value and rule
    out = tmp_path / "out"
    r = _invalid("solve", BAD / f"{name}.yaml", "-o", out, message=message)
    assert "Warning" not in r.output and "CasADi" not in r.output and not out.exists()
