"""The public API: names stay functions after every submodule is imported; import is light."""

import subprocess
import sys
import types


def test_public_names_are_not_shadowed_by_submodules():
    import optitraj
    import optitraj.certification  # noqa: F401
    import optitraj.cli  # noqa: F401
    import optitraj.solving  # noqa: F401

    for name in ("solve", "certify", "load_spec", "verify", "waypoint_polynomial"):
        obj = getattr(optitraj, name)
        assert callable(obj) and not isinstance(obj, types.ModuleType), name


def test_import_optitraj_does_not_load_heavy_packages():
    code = ("import sys, optitraj; heavy = [m for m in ('matplotlib', 'casadi', 'cvxpy', 'toppra', "
            "'ruckig', 'pydantic') if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_solve_takes_a_list_of_cases_and_returns_a_list_in_order():
    import optitraj as ot

    spec = ot.parse_spec({"name": "x", "cases": [
        {"name": n, "kind": "min_time_p2p", "start": [[0]], "end": [[d]],
         "limits": {"velocity": 1, "acceleration": 2}} for n, d in (("a", 1.0), ("b", 2.0))]})
    got = ot.solve(list(reversed(spec.cases)))
    assert [r.name for r in got] == ["b", "a"]
    assert [r.duration_s for r in got] == [ot.solve(c).duration_s for c in reversed(spec.cases)]
