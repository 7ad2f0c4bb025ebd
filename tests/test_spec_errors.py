"""Golden tests: every bad spec gets one clear message per problem, with field path and line.

Each ``tests/golden/bad/NN_*.yaml`` has a ``.expected`` file: one line per expected issue;
each must be a prefix of the corresponding reported issue (prefix, so that lists of known
kinds may grow), in order, and no other issue may be reported.
"""

import json
from pathlib import Path

import pytest

from optitraj.errors import SpecError
from optitraj.spec import json_schema, load_spec

GOLDEN = Path(__file__).parent / "golden" / "bad"
CASES = sorted(GOLDEN.glob("*.yaml"))


def test_there_are_many_kinds_of_bad_input():
    assert len(CASES) >= 10


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_golden_messages(path):
    expected = [ln for ln in path.with_suffix(".expected").read_text().splitlines() if ln]
    with pytest.raises(SpecError) as info:
        load_spec(path)
    got = [str(i) for i in info.value.issues]
    assert len(got) == len(expected), "\n".join(got)
    for g, e in zip(got, expected):
        assert g.startswith(e), f"\n got: {g}\nwant: {e}"


def test_missing_file_is_a_spec_error(tmp_path):
    with pytest.raises(SpecError, match="file not found"):
        load_spec(tmp_path / "nope.yaml")


def test_every_bundled_problem_is_valid():
    root = Path(__file__).parent.parent / "problems"
    for f in sorted(root.glob("*.yaml")):
        spec = load_spec(f)
        assert spec.cases, f


def test_schema_covers_every_kind():
    from optitraj.spec.loader import CASE_MODELS

    sch = json_schema()
    names = {b["$ref"].rsplit("/", 1)[-1] for b in sch["properties"]["cases"]["items"]["oneOf"]}
    assert names == {m.__name__ for m in CASE_MODELS.values()}
    assert json.loads(json.dumps(sch)) == sch  # plain JSON, nothing lost in serialization


def test_schema_accepts_every_bundled_problem_and_rejects_bad_ones():
    # an independent validator (jsonschema) applies the published schema to the YAML files
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    validator = jsonschema.Draft202012Validator(json.loads(json.dumps(json_schema())))
    root = Path(__file__).parent.parent / "problems"
    files = sorted(root.glob("*.yaml"))
    assert len(files) >= 5
    for f in files:
        errors = list(validator.iter_errors(yaml.safe_load(f.read_text())))
        assert not errors, (f.name, [e.message for e in errors[:3]])
    for name in ("02_unknown_field", "03_unknown_kind", "10_missing_field", "12_no_cases"):
        data = yaml.safe_load((GOLDEN / f"{name}.yaml").read_text())
        assert list(validator.iter_errors(data)), name


def test_a_flood_of_bad_cases_says_where_checking_stopped(tmp_path):
    # 1500 bad cases: past 1000 problems validation stops, and the last line says so (the
    # count of problems not shown is then a lower bound)
    cases = "".join(f"  - {{name: c{i}, kind: nope}}\n" for i in range(1500))
    p = tmp_path / "flood.yaml"
    p.write_text("name: flood\ncases:\n" + cases)
    with pytest.raises(SpecError) as info:
        load_spec(p)
    issues = [str(i) for i in info.value.issues]
    assert len(issues) == 101 and issues[0].startswith("cases[0].kind: unknown kind 'nope'")
    assert issues[-1] == "<spec>: at least 901 more problem(s) not shown (checking stopped at cases[1001])"
    # below the cap every problem is counted and nothing is said about stopping
    p.write_text("name: few\ncases:\n" + "".join(f"  - {{name: c{i}, kind: nope}}\n" for i in range(150)))
    with pytest.raises(SpecError) as info:
        load_spec(p)
    assert str(info.value.issues[-1]) == "<spec>: 50 more problem(s) not shown"
    # the scan for NaN/inf stops there too: 1500 cases with a NaN each
    nan = "".join(f"  - {{name: c{i}, kind: waypoints, times: [0, 1], positions: [0, .nan]}}\n"
                  for i in range(1500))
    p.write_text("name: nan\ncases:\n" + nan)
    with pytest.raises(SpecError) as info:
        load_spec(p)
    issues = [str(i) for i in info.value.issues]
    assert issues[0].startswith("cases[0].positions[1]: must be a finite number (no NaN/inf)")
    assert issues[-1] == "<spec>: at least 901 more problem(s) not shown (checking stopped at cases[0])"


def test_a_lone_surrogate_is_named_also_at_the_end_of_the_range_and_a_spec_is_immutable():
    from optitraj.spec import parse_spec

    case = {"name": "x", "kind": "waypoints", "times": [0, 1], "positions": [0, 1], "degrees": 5}
    for ch in ("\ud800", "\udfff"):
        with pytest.raises(SpecError) as info:
            parse_spec({"name": f"a{ch}b", "cases": [case]})
        assert [str(i) for i in info.value.issues] == [
            f"name: contains U+{ord(ch):04X}, a lone surrogate that is not a character"]
    spec = parse_spec({"name": "a", "cases": [case]})
    with pytest.raises(ValueError, match="frozen"):
        spec.name = "b"


@pytest.mark.parametrize("spec, case, change, loc, words", [
    ("path_min_time", "bezier_BC_jerk", {"end_path_velocity": 1e300}, "end_path_velocity",
     "fastest path rate"),
    ("parallel_robot_door", "k5_comprehensive", {"xi_def": 1e305}, "xi_def",
     "largest objective weight"),
    ("scara_lab", "pid_zoh", {"zoh_rate_hz": 1e300}, "zoh_rate_hz", "fastest controller rate"),
    ("scara_lab", "pid", {"bandwidth": 1e6}, "bandwidth", "largest bandwidth"),
    ("power_cable_min_time", "mixing_control", {"sample_dt_s": 1e-300}, "sample_dt_s",
     "finest sample spacing"),
    ("power_cable_min_time", "overshoot_sweep", {"tm_range": [1e-9, 2.0]}, "tm_range[0]",
     "range of durations"),
])
def test_the_numeric_contract_names_field_value_and_rule(spec, case, change, loc, words):
    # rules 6 and 7 of optitraj.spec.numeric, each found on a bundled case with one change
    # (these used to overflow, print CasADi warnings or simulate for ever)
    import yaml

    from optitraj.spec import parse_spec

    data = yaml.safe_load((Path(__file__).parent.parent / "problems" / f"{spec}.yaml").read_text())
    i = next(k for k, c in enumerate(data["cases"]) if c["name"] == case)
    data["cases"][i].update(change)
    with pytest.raises(SpecError) as info:
        parse_spec(data)
    (issue,) = info.value.issues
    assert issue.loc == f"cases[{i}].{loc}" and words in issue.message, str(issue)
    assert "numeric contract" in issue.message
