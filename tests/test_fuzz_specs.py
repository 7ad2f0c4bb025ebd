"""Property: every mutant of a bundled spec is a valid spec or the project's own error.

Short in the suite (a few hundred examples); ``benchmarks/fuzz_specs.py N`` runs the long
version with the same mutators and reports counts. Each example runs under a SIGALRM guard
(:data:`HANG_S`): a hang fails the test instead of stalling the suite. It is a hang detector,
not a speed assertion; the limits that bound the time are structural (file size, depth, alias
expansion: optitraj.spec.reading).
"""

import importlib.util
import math
import signal
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optitraj.errors import SpecError, UserError
from optitraj.spec import load_spec, parse_spec

ROOT = Path(__file__).parent.parent
_spec = importlib.util.spec_from_file_location("fuzz_specs", ROOT / "benchmarks" / "fuzz_specs.py")
fuzz = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fuzz)

SPECS = fuzz.SPECS
TEXTS = {p: p.read_text() for p in SPECS}
TREES = {p: yaml.safe_load(t) for p, t in TEXTS.items()}
HANG_S = 20
SETTINGS = settings(max_examples=80, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@contextmanager
def hang_guard():
    def fire(_sig, _frm):
        raise TimeoutError(f"hang: more than {HANG_S} s on one input")

    old = signal.signal(signal.SIGALRM, fire)
    signal.alarm(HANG_S)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_bundled_specs_exist():
    assert len(SPECS) >= 5


@SETTINGS
@given(st.randoms(use_true_random=False), st.sampled_from(SPECS))
def test_text_mutants_are_valid_or_rejected_cleanly(tmp_path_factory, rng, src):
    payload = fuzz.mutate_text(TEXTS[src], rng)
    with hang_guard():
        outcome, detail = fuzz.run_one("text", payload, tmp_path_factory.mktemp("m"), 0)
    assert outcome in ("valid", "rejected"), detail


@SETTINGS
@given(st.randoms(use_true_random=False), st.sampled_from(SPECS))
def test_tree_mutants_are_valid_or_rejected_cleanly(tmp_path_factory, rng, src):
    data = fuzz.mutate_tree(TREES[src], rng)
    with hang_guard():
        outcome, detail = fuzz.run_one("tree", data, tmp_path_factory.mktemp("m"), 0)
    assert outcome in ("valid", "rejected"), detail


JSONISH = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20)
    | st.sampled_from(["[/x]", "[bold]", "\ud800", 10 ** 400, -(10 ** 310), math.inf]),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=10), inner, max_size=5),
    max_leaves=25)


@SETTINGS
@given(st.sampled_from(SPECS), st.randoms(use_true_random=False), JSONISH)
def test_generated_values_anywhere_give_a_spec_or_a_spec_error(src, rng, value):
    """A hypothesis-generated value put at a random place of a bundled spec's tree."""
    import copy

    data = copy.deepcopy(TREES[src])
    path = rng.choice(fuzz._paths(data))
    if path:
        parent = data
        for p in path[:-1]:
            parent = parent[p]
        parent[path[-1]] = value
    else:
        data = value
    with hang_guard():
        try:
            spec = parse_spec(data, source="<generated>")
        except SpecError as exc:
            assert exc.issues and str(exc)
            return
    assert spec.cases


@settings(max_examples=100, deadline=None, derandomize=True, database=None)
@given(st.text(max_size=300))
def test_arbitrary_text_files_give_a_spec_or_a_user_error(tmp_path_factory, text):
    f = tmp_path_factory.mktemp("t") / "s.yaml"
    f.write_bytes(text.encode("utf-8", "surrogatepass"))
    with hang_guard():
        try:
            load_spec(f)
        except UserError:
            pass


@pytest.mark.parametrize("seed", [1])
def test_the_long_runner_counts_outcomes(seed, capsys):
    """benchmarks/fuzz_specs.py itself: a short run, no crash and no hang."""
    rc = fuzz.main(["40", "--seed", str(seed), "--timeout", str(HANG_S), "--cli-every", "5",
                    "--max-memory-gb", "0"])
    out = capsys.readouterr().out
    assert "mutants 40" in out and "crashes 0, hangs 0" in out, out
    assert rc == 0


# -- issue 32: the mutants that validate are solved ------------------------------------------
SOLVE = fuzz.fuzz_solve
CHEAP = [p for p in SPECS if p.stem in ("puma560_polynomial_joint", "power_cable_min_time",
                                        "scara_lab", "waypoints_min_time", "path_min_time")]
ORIGINALS = {str(p): load_spec(p) for p in CHEAP}


@settings(max_examples=25, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.randoms(use_true_random=False), st.sampled_from(CHEAP))
def test_near_degenerate_mutants_that_validate_solve_or_say_why(tmp_path_factory, rng, src):
    """Close times, near-repeated waypoints, numbers scaled by 10^+-k: refused by the numeric
    contract, or solved to a certified result or a status with a user-level message (no
    crash, no internal message, no warning printed); the cheap kinds only, within 20 s each."""
    data = SOLVE.mutate_numbers(TREES[src], rng)
    try:
        parse_spec(data, source="<mutant>")
    except SpecError:
        return
    with hang_guard():
        got = SOLVE.solve_mutant("tree", data, str(src), 15.0, ORIGINALS,
                                 tmp_path_factory.mktemp("s"))
    for name, outcome, detail, _captured in got:
        assert outcome in ("certified", "status", "skipped"), (name, outcome, detail)


def test_the_long_runner_solves_in_a_worker(capsys):
    """benchmarks/fuzz_specs.py --solve: a short run counts every outcome, no failure."""
    rc = fuzz.main(["12", "--seed", "5", "--solve", "--solve-budget", "10", "--numbers", "0.5",
                    "--max-memory-gb", "0", "--cli-every", "0"])
    out = capsys.readouterr().out
    assert "solved mutants" in out and "internal_message 0, leaked_warning 0, crash 0, hang 0" \
        in out, out
    assert rc == 0
