"""Per-case solver options and time limits reach the real solver (IPOPT), and a limit that
is hit gives status time_limit with the reason; planners without an iterative solver say the
options were not used."""

import json
from pathlib import Path

from typer.testing import CliRunner

import optitraj as ot
from optitraj.backends import case_ipopt_options
from optitraj.cli import app

ROOT = Path(__file__).resolve().parents[1]


def _p2p(**extra):
    return ot.parse_spec({"name": "s", "cases": [{
        "name": "c", "kind": "min_time_p2p", "method": "min_time_ipopt",
        "start": [[0, 0, 0], [0, 0, 0]], "end": [[1, 0, 0], [2, 0, 0]],
        "limits": {"velocity": 1, "acceleration": 2, "jerk": 10}, **extra}]}).cases[0]


def test_options_are_mapped_to_casadi_names():
    c = _p2p(solver_options={"max_iter": 7, "ipopt.tol": 1e-5, "expand": True}, time_limit_s=2.5)
    assert case_ipopt_options(c) == {"ipopt.max_iter": 7, "ipopt.tol": 1e-5, "expand": True,
                                     "ipopt.max_wall_time": 2.5}
    assert case_ipopt_options(_p2p()) == {}


def test_a_time_limit_that_is_hit_gives_status_time_limit():
    r = ot.solve(_p2p(time_limit_s=1e-4))
    assert r.status.value == "time_limit" and r.trajectory is None
    assert "Maximum_WallTime_Exceeded" in r.message
    ok = ot.solve(_p2p(time_limit_s=60.0))  # a generous limit changes nothing
    assert ok.certified and ok.status.value == "optimal"


def test_solver_options_reach_ipopt():
    r = ot.solve(_p2p(solver_options={"max_iter": 1}))
    assert r.status.value == "time_limit" and "Maximum_Iterations_Exceeded" in r.message


def test_closed_form_planners_say_the_options_were_not_used():
    case = ot.parse_spec({"name": "s", "cases": [{
        "name": "c", "kind": "waypoints", "times": [0, 1], "positions": [0, 1],
        "time_limit_s": 1.0}]}).cases[0]
    r = ot.solve(case)
    assert r.certified and "time_limit_s not used" in r.message


def test_cli_time_limit_sets_every_case(tmp_path):
    import yaml

    spec = tmp_path / "s.yaml"
    spec.write_text(yaml.safe_dump({"name": "s", "cases": [{
        "name": "c", "kind": "min_time_p2p", "method": "min_time_ipopt",
        "start": [[0, 0, 0], [0, 0, 0]], "end": [[1, 0, 0], [2, 0, 0]],
        "limits": {"velocity": 1, "acceleration": 2, "jerk": 10}}]}))
    res = CliRunner().invoke(app, ["solve", str(spec), "--time-limit", "1e-4", "-o", str(tmp_path / "o"),
                                   "--no-plots"])
    assert res.exit_code == 1, res.output
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    assert doc["cases"][0]["status"] == "time_limit"
    bad = CliRunner().invoke(app, ["solve", str(spec), "--time-limit", "-1"])
    assert bad.exit_code == 2


def test_waypoints_ipopt_takes_the_case_options():
    case = ot.parse_spec({"name": "s", "cases": [{
        "name": "w", "kind": "waypoints_min_time", "positions": [[0, 0], [0.5, 0.3], [1.0, 0.2]],
        "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0},
        "solver_options": {"max_iter": 2}}]}).cases[0]
    r = ot.solve(case)
    # 2 IPOPT iterations cannot converge: every attempt of the chain stops at its cap, and
    # the result says so instead of claiming an optimum
    assert "not used" not in r.message
    assert not (r.status.value == "optimal" and not r.certified)
    free = ot.solve(case.model_copy(update={"solver_options": {}}))
    assert free.certified and free.status.value == "optimal"
    assert r.solver_stats != free.solver_stats


def test_scara_no_stop_takes_the_case_options():
    from pathlib import Path

    spec = ot.load_spec(Path(__file__).parent.parent / "problems" / "scara_lab.yaml")
    case = next(c for c in spec.cases if c.kind == "multipoint_no_stop")
    free = ot.solve(case)
    capped = ot.solve(case.model_copy(update={"solver_options": {"max_iter": 1}}))
    assert "not used" not in capped.message and "not used" not in free.message
    # one IPOPT iteration per grid solve: the cap reached IPOPT (the free run needs more)
    rounds = capped.metrics.get("refinements", 0) + 1
    assert capped.solver_stats["ipopt_iterations"] <= rounds * 1
    assert free.solver_stats["ipopt_iterations"] > capped.solver_stats["ipopt_iterations"]
    assert not (capped.status.value == "optimal" and not capped.certified)
