"""What a user reads: paper differences point at their explanation, percentage changes differ
in points, a forced overshoot suggests no_overshoot: false, `list` says what "optimal" means."""

from pathlib import Path

import pytest
from typer.testing import CliRunner

import optitraj as ot
from optitraj.cli import app
from optitraj.report.writers import _paper_difference, baseline_check, summary_markdown

ROOT = Path(__file__).resolve().parents[1]


def test_paper_difference_in_points_for_percentages_and_relative_otherwise():
    assert _paper_difference("max_j_change_pct", -66.4, -12.5) == ("+53.9 pp", True)
    assert _paper_difference("max_j_change_pct", -66.4, -66.0)[1] is False
    assert _paper_difference("T1_s", 0.028, 0.0697)[0] == "+149 %"
    assert _paper_difference("T1_s", 0.028, 0.02801)[1] is False
    assert _paper_difference("T1_s", 0.0, 1.0) == ("n/a", False)
    # "above 1 %" (1 point): exactly 1 is not a difference to explain
    assert _paper_difference("max_j_change_pct", -10.0, -9.0) == ("+1 pp", False)
    assert _paper_difference("T1_s", 100.0, 101.0) == ("+1 %", False)


def test_summary_links_differences_to_the_reproduction_notes():
    spec = ot.load_spec(ROOT / "problems" / "parallel_robot_door.yaml")
    assert spec.reproduction == "docs/reproduction/001.md"
    assert (ROOT / spec.reproduction).is_file()
    r = ot.solve(spec.case("k5_no_opt"))
    rec = r.to_dict()
    paper = {"T1_s": 0.06, "max_tau_Nm": 1.0}  # one equal (T1 = 0.06), one far off
    md = summary_markdown([rec], "x.yaml", papers={"k5_no_opt": paper},
                          reproduction=spec.reproduction)
    rows = [ln for ln in md.splitlines() if ln.startswith("| k5_no_opt | ")]
    t1 = next(ln for ln in rows if "| T1_s |" in ln)
    tau = next(ln for ln in rows if "| max_tau_Nm |" in ln)
    assert t1.endswith("|  |") and "(docs/reproduction/001.md)" in tau


def test_every_bundled_paper_spec_names_existing_reproduction_notes():
    for f in sorted((ROOT / "problems").glob("*.yaml")):
        s = ot.load_spec(f)
        if any(getattr(c, "paper", None) for c in s.cases):
            assert s.reproduction and (ROOT / s.reproduction).is_file(), f.name


def test_forced_overshoot_suggests_allowing_it():
    case = ot.parse_spec({"name": "x", "cases": [{
        "name": "c", "kind": "min_time_p2p", "start": [[0, -0.5, 0]], "end": [[1, 0, 0]],
        "limits": {"velocity": 1, "acceleration": 2}}]}).cases[0]
    r = ot.solve(case)
    assert r.status.value == "infeasible" and "points away from the target" in r.message
    assert "no_overshoot: false" in r.suggestion
    r2 = ot.solve(case.model_copy(update={"no_overshoot": False}))
    assert r2.certified and not r2.suggestion


def test_list_says_what_optimal_means_for_min_time():
    from optitraj.report.console import kinds_table

    assert CliRunner().invoke(app, ["list"]).exit_code == 0
    t = kinds_table()
    kinds = list(t.columns[0]._cells)
    desc = dict(zip(kinds, t.columns[3]._cells))
    assert "not bang-bang time-optimal like Ruckig" in desc["min_time_p2p"]
    assert "no_overshoot: false" in desc["min_time_p2p"]
    assert "not the duration" in desc["door_bspline"]


def _deg_case(positions, velocity):
    return {"name": "degs", "cases": [{"name": "c", "kind": "waypoints", "units": "deg",
                                       "times": [0, 1, 2], "positions": positions, "degrees": 5,
                                       "limits": {"velocity": velocity}}]}


def test_degrees_that_look_like_radians_warn_and_still_solve(tmp_path):
    import warnings

    import pytest

    with pytest.warns(ot.errors.SpecWarning, match=r"cases\[0\] \(c\): units: deg.*look like radians"):
        ot.parse_spec(_deg_case([0, 0.5, 1.2], 2.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # real degrees: no warning
        ot.parse_spec(_deg_case([0, 30, 70], 90.0))
        ot.parse_spec({**_deg_case([0, 0.5, 1.2], 2.0), "cases": [
            {**_deg_case([0, 0.5, 1.2], 2.0)["cases"][0], "units": "rad"}]})
    import yaml

    f = tmp_path / "d.yaml"
    f.write_text(yaml.safe_dump(_deg_case([0, 0.5, 1.2], 2.0)))
    res = CliRunner().invoke(app, ["validate", str(f)])
    assert res.exit_code == 0 and "warning:" in res.output and "look like radians" in res.output


def test_paper_numbers_print_with_six_significant_digits():
    spec = ot.load_spec(ROOT / "problems" / "puma560_polynomial_joint.yaml")
    rec = ot.solve(spec.case("quintic")).to_dict()
    md = summary_markdown([rec], "x.yaml", papers={"quintic": {"max_peak_velocity": 1.23456789}})
    assert "| quintic | max_peak_velocity | 1.23457 | 0.815625 |" in md


def test_case_merge_refuses_a_result_json_whose_cases_are_not_records(tmp_path):
    import json

    spec = ROOT / "problems" / "puma560_polynomial_joint.yaml"
    out = tmp_path / "o"
    assert CliRunner().invoke(app, ["solve", str(spec), "-c", "cubic", "-o", str(out),
                                    "--no-plots"]).exit_code == 0
    for bad in ({"cases": [1, 2]}, {"cases": "x"}, {"cases": [{"no_name": 1}]}, {"other": 1}):
        (out / "result.json").write_text(json.dumps(bad))
        res = CliRunner().invoke(app, ["solve", str(spec), "-c", "quintic", "-o", str(out),
                                       "--no-plots"])
        assert res.exit_code == 2, (bad, res.output)
        assert "result.json is missing or unreadable" in res.output
        assert json.loads((out / "result.json").read_text()) == bad  # nothing was written


def test_summary_of_solve_results_shows_a_plot_only_for_cases_with_a_trajectory():
    # summary_markdown's default images: every SolveResult that has a trajectory (a case with
    # no trajectory, here one whose waypoints break its position limits, has no plot to show)
    def case(name, **lim):
        limits = {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0, **lim}
        return ot.parse_spec({"name": "w", "cases": [{"name": name, "kind": "waypoints_min_time",
                                                       "positions": [[0.0], [0.8], [0.2]],
                                                       "limits": limits}]}).cases[0]

    ok = ot.solve(case("ok"), "min_time_rest_chain")
    bad = ot.solve(case("bad", position=[-0.5, 0.5]), "min_time_rest_chain")
    assert ok.trajectory is not None and bad.trajectory is None
    md = summary_markdown([ok, bad], "w.yaml").splitlines()
    assert "![ok](ok.png)" in md and not any(ln.startswith("![bad]") for ln in md)


def test_summary_compares_with_the_baselines_the_case_asked_for():
    # the comparison on the same path is in summary.md, not only in result.json's metrics
    spec = ot.load_spec(ROOT / "problems" / "path_min_time.yaml")
    r = ot.solve(spec.case("seven_dof_no_jerk"))
    b = r.metrics["baselines"]["toppra_path_min_time"]
    md = summary_markdown([r], "x.yaml").splitlines()
    assert "## Baselines on the same case" in md
    row = next(ln for ln in md if ln.startswith("| seven_dof_no_jerk | toppra_path_min_time |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert float(cells[3]) == pytest.approx(b["duration_s"], rel=1e-3)
    assert float(cells[4]) == pytest.approx(b["duration_s"] / r.duration_s, rel=1e-3)
    assert cells[5] == ("yes (exact)" if b["certified"] else "NO (exact)")
    # with a sampled part (torque) the verdict says so, like ours
    torque = {"certified": False, "check": "exact", "sampled_checks": [{"quantity": "torque"}]}
    assert baseline_check(torque) == "NO (exact + torque sampled)"
    assert cells[7] == (b["violations"][0] if b["violations"] else b["message"])
    assert float(cells[8]) == pytest.approx(1e3 * b["solve_time_s"], rel=1e-2)  # ms
    # no violation: what the tool says it does not enforce; missed boundary conditions are named
    rec = r.to_dict()
    rec["metrics"]["baselines"] = {"tool": {**b, "violations": [], "certified": True,
                                            "message": "positions are not enforced",
                                            "condition_error": 0.25}}
    row = next(ln for ln in summary_markdown([rec], "x.yaml").splitlines() if "| tool |" in ln)
    assert "| positions are not enforced; boundary conditions missed by 0.25 |" in row
    # a baseline that could not run says why; a case without baselines adds no section
    rec["metrics"]["baselines"] = {"ruckig": {"status": "unsupported", "reason": "no path input"}}
    row = next(ln for ln in summary_markdown([rec], "x.yaml").splitlines() if "| ruckig |" in ln)
    assert "| unsupported |" in row and "no path input" in row
    rec["metrics"].pop("baselines")
    assert "Baselines on the same case" not in summary_markdown([rec], "x.yaml")


def test_solve_prints_the_baselines_table():
    res = CliRunner().invoke(app, ["solve", str(ROOT / "problems" / "path_min_time.yaml"),
                                   "-c", "seven_dof_no_jerk"], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    text = res.output
    assert "baselines on the same case" in text
    row = next(ln for ln in text.splitlines() if "toppra_path_min_time" in ln)
    assert "NO (exact)" in row  # TOPP-RA exceeds its limits between grid points (measured)
    # a spec whose cases ask for no baseline prints no such table
    res = CliRunner().invoke(app, ["solve", str(ROOT / "problems" / "path_min_time.yaml"),
                                   "-c", "bezier_BC_jerk"], env={"COLUMNS": "200"})
    assert res.exit_code == 0 and "baselines on the same case" not in res.output


# -- issue 32: a spec that validates solves or says why ------------------------------------
def _one(case):
    return {"name": "n", "cases": [{"name": "c", **case}]}


@pytest.mark.parametrize("case, where, words", [
    ({"kind": "waypoints", "times": [0, 1, 1 + 1e-15, 2], "positions": [0, 1, 1, 0]},
     "cases[0].times[2]", "consecutive times at least"),
    ({"kind": "fixed_time_p2p", "tm": 1e-300, "start": [[0.0]], "end": [[1.0]]},
     "cases[0].tm", "range of durations"),
    ({"kind": "fixed_time_p2p", "tm": 1e300, "start": [[0.0]], "end": [[1.0]]},
     "cases[0].tm", "range of durations"),
    ({"kind": "path_min_time", "positions": [[0, 0], [1, 1], [1 + 1e-15, 1], [2, 0]],
      "limits": {"velocity": 1, "acceleration": 1}}, "cases[0].positions[2]", "waypoints at least"),
    ({"kind": "min_time_p2p", "start": [[0]], "end": [[1]], "limits": {"velocity": 1e-300}},
     "cases[0].limits.velocity", "longest motion"),
    ({"kind": "min_time_p2p", "start": [[0]], "end": [[1e300]], "limits": {"velocity": 1}},
     "cases[0].end[0][0]", "range of positions"),
])
def test_the_issue_examples_are_found_at_validation(case, where, words):
    # each of these used to validate and then crash, print numpy/CasADi warnings, or end in
    # an internal message (coeffs, breaks) or a wrong "infeasible"; the golden messages are
    # tests/golden/bad/50-53
    with pytest.raises(ot.errors.SpecError) as info:
        ot.parse_spec(_one(case))
    (issue,) = info.value.issues
    assert issue.loc == where and words in issue.message and "numeric contract" in issue.message


@pytest.mark.parametrize("case", [
    {"kind": "waypoints", "times": [0, 1, 1 + 3e-6, 2], "positions": [0, 1, 1, 0]},
    {"kind": "path_min_time", "positions": [[0, 0], [1, 1], [1 + 1e-5, 1], [2, 0]],
     "limits": {"velocity": 1, "acceleration": 1}},
    {"kind": "min_time_p2p", "start": [[0]], "end": [[1]], "limits": {"velocity": 1e-5},
     "method": "min_time_fast"},
    {"kind": "fixed_time_p2p", "tm": 1e5, "start": [[0.0]], "end": [[1.0]]},
])
def test_just_inside_the_contract_solves_certified_without_a_warning(case):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = ot.solve(ot.parse_spec(_one(case)).cases[0])
    assert r.certified, r.message


def test_internal_consistency_messages_reach_the_user_in_their_words():
    import numpy as np

    from optitraj.errors import user_message

    for breaks, coeffs in (([0.0], np.zeros((1, 1, 2))), ([0.0, 0.0], np.zeros((1, 1, 2))),
                           ([0.0, 1.0], np.full((1, 1, 2), np.inf))):
        with pytest.raises(ValueError) as info:
            ot.Trajectory(np.array(breaks), coeffs)
        said = user_message(str(info.value))
        assert "breaks" not in said and "coeffs" not in said
        assert "numeric contract" in said and ("time pieces" in said or "not finite" in said)
    assert user_message("joints ['q1'] finish before the others") == \
        "joints ['q1'] finish before the others"  # user-level messages pass unchanged


def test_numerical_warnings_become_one_sentence_of_the_message():
    import warnings

    import numpy as np

    from optitraj.errors import warning_note

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        np.array([1e308]) * 10
        np.array([1e308]) * 10
        np.array([0.0]) / 0.0
    note = warning_note(caught)
    assert note.startswith("numerical warnings while planning (the result is checked independently)")
    assert "overflow encountered in multiply (x2)" in note and "invalid value" in note
    assert warning_note([]) == ""
