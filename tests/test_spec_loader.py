"""The spec loader beyond the golden files: malformed structure, registration, lookups, the
schema in a fresh interpreter, and limits files for ``certify``."""

import json
import subprocess
import sys

import pytest
from pydantic import BaseModel

from optitraj.errors import SpecError
from optitraj.spec.loader import CASE_MODELS, load_model, parse_spec, register_case

CASE = {"name": "a", "kind": "waypoints", "times": [0, 1], "positions": [0, 1], "degrees": 3}


def _issues(data, text=None):
    with pytest.raises(SpecError) as info:
        parse_spec(data, "s.yaml", text)
    return [str(i) for i in info.value.issues]


def test_malformed_structure_is_reported_not_crashed():
    assert _issues({"name": "s", "cases": 5}) == ["cases: required: a non-empty list of cases"]
    assert _issues({"name": "s", "cases": ["x", dict(CASE)]}) == [
        "cases[0]: each case must be a mapping with 'name' and 'kind'"]
    got = _issues([1, 2], "- 1\n- 2\n")
    assert got[0] == "<root>: a spec must be a mapping with 'name' and 'cases' (line 1)"
    assert _issues({"name": " ", "description": 3, "cases": [dict(CASE)]}) == [
        "name: required: a non-empty string naming the spec",
        "description: must be a string"]
    assert _issues({"name": "s", "cases": [dict(CASE), dict(CASE)]}) == [
        "cases[1].name: duplicate case name 'a' (also cases[0])"]


def test_nonfinite_values_anywhere_are_reported_once_with_their_path():
    case = {**CASE, "paper": {"max_peak_velocity": float("nan")}, "positions": [0, float("inf")]}
    got = _issues({"name": "s", "cases": [case]})
    # (in the order of the case's keys)
    assert got == ["cases[0].positions[1]: must be a finite number (no NaN/inf)",
                   "cases[0].paper.max_peak_velocity: must be a finite number (no NaN/inf)"]


def test_spec_lookup_and_registration_errors():
    spec = parse_spec({"name": "s", "cases": [dict(CASE)]})
    assert spec.case("a").name == "a" and spec.case_names == ["a"]
    with pytest.raises(KeyError, match=r"no case named 'b'; cases: \['a'\]"):
        spec.case("b")

    class NoKind(BaseModel):
        kind: int = 3

    with pytest.raises(TypeError, match="NoKind.kind needs a string default"):
        register_case(NoKind)

    class Clash(BaseModel):
        kind: str = "waypoints"

    with pytest.raises(TypeError, match="case kind 'waypoints' registered twice"):
        register_case(Clash)
    assert CASE_MODELS["waypoints"].__name__ == "WaypointsCase"  # unchanged


def test_schema_in_a_fresh_interpreter_lists_every_kind():
    # Why a subprocess: here every kind is already registered by earlier imports; the schema
    # command runs in a process that has imported nothing but the spec package
    code = ("import json; from optitraj.spec import json_schema; "
            "print(json.dumps(sorted(b['$ref'] for b in "
            "json_schema()['properties']['cases']['items']['oneOf'])))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    refs = json.loads(r.stdout)
    assert refs == sorted(f"#/$defs/{m.__name__}" for m in CASE_MODELS.values())


def test_load_model_reports_every_problem_with_its_line(tmp_path):
    from optitraj.certification import LimitsFile

    f = tmp_path / "lim.yaml"
    f.write_text("units: deg\nvelocity: -1\nextra: 2\njerk: .inf\n")
    with pytest.raises(SpecError) as info:
        load_model(f, LimitsFile)
    got = [str(i) for i in info.value.issues]
    assert any(g.startswith("velocity: must be > 0") and g.endswith("(line 2)") for g in got), got
    assert any(g.startswith("extra: unknown field") and g.endswith("(line 3)") for g in got), got
    assert any(g.startswith("jerk: must be a finite number") and g.endswith("(line 4)") for g in got), got
    f.write_text("velocity: [1, 2\n")
    with pytest.raises(SpecError, match="not valid YAML"):
        load_model(f, LimitsFile)
    with pytest.raises(SpecError, match="file not found"):
        load_model(tmp_path / "none.yaml", LimitsFile)
    f.write_text("")
    with pytest.raises(SpecError, match="the file is empty"):  # nothing to check is an error
        load_model(f, LimitsFile)


def test_schema_top_level_rejects_what_the_loader_rejects():
    jsonschema = pytest.importorskip("jsonschema")
    from optitraj.spec import json_schema

    v = jsonschema.Draft202012Validator(json_schema())
    ok = {"name": "s", "description": "d", "cases": [dict(CASE)]}
    assert not list(v.iter_errors(ok))
    parse_spec(ok)  # and the loader agrees
    for bad in ({**ok, "extra": 1}, {"cases": [dict(CASE)]}, {"name": "s", "cases": []},
                {"name": 3, "cases": [dict(CASE)]}):
        assert list(v.iter_errors(bad)), bad
        with pytest.raises(SpecError):
            parse_spec(bad)
