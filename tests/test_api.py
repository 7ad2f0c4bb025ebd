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
