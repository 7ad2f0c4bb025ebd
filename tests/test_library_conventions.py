"""Library conventions a researcher relies on: one version, discoverable names, a library
logger that the CLI turns on with -v, TOPP-RA's logging configured without piling handlers."""

import importlib.metadata
import logging
import subprocess
import sys
from pathlib import Path

import optitraj as ot

ROOT = Path(__file__).resolve().parents[1]


def test_one_version_for_the_package_metadata_and_the_module():
    assert importlib.metadata.version("optitraj") == ot.__version__


def test_dir_lists_the_lazy_public_names():
    names = dir(ot)
    for n in ("solve", "load_spec", "parse_spec", "certify", "PLANNERS", "SolveResult",
              "draw_figure", "Trajectory", "verify"):
        assert n in names
    assert set(ot.__all__) <= set(names)


def test_py_typed_ships_with_the_package():
    assert (Path(ot.__file__).parent / "py.typed").exists()


def test_library_logs_to_its_own_logger(caplog):
    spec = ot.load_spec(ROOT / "problems" / "puma560_polynomial_joint.yaml")
    with caplog.at_level(logging.INFO, logger="optitraj"):
        r = ot.solve(spec.case("quintic"))
    msgs = [rec.getMessage() for rec in caplog.records if rec.name == "optitraj"]
    assert any(m.startswith("quintic: polynomial_interpolation -> ") and
               ("NOT certified" not in m) == r.certified for m in msgs)


def test_cli_verbose_prints_the_log_and_quiet_does_not():
    spec = str(ROOT / "problems" / "puma560_polynomial_joint.yaml")
    cmd = [sys.executable, "-m", "optitraj.cli"]
    loud = subprocess.run(cmd + ["-v", "solve", spec, "-c", "quintic"], capture_output=True, text=True)
    quiet = subprocess.run(cmd + ["solve", spec, "-c", "quintic"], capture_output=True, text=True)
    assert "INFO optitraj: quintic: polynomial_interpolation" in loud.stderr
    assert "INFO optitraj" not in quiet.stderr
    assert loud.returncode == quiet.returncode


def test_toppra_logging_is_configured_without_adding_handlers():
    spec = ot.load_spec(ROOT / "problems" / "waypoints_min_time.yaml")
    case = spec.case("seven_dof_rest_chain")
    lg = logging.getLogger("toppra")
    ot.solve(case, planner="toppra_path")
    before = len(lg.handlers)
    for _ in range(3):
        ot.solve(case, planner="toppra_path")
    assert len(lg.handlers) == before
    assert lg.level == logging.WARNING


def test_limits_with_a_wrong_number_of_values_name_the_limit():
    import pytest

    traj = ot.waypoint_polynomial([0, 1, 2], [[0, 0], [1, 1], [2, 2]])
    with pytest.raises(ValueError, match=r"^velocity limits: 3 values for 2 joints"):
        ot.verify(traj, ot.Limits(velocity=[1.0, 2.0, 3.0]))
    with pytest.raises(ValueError, match=r"^position limits: 3 values for 2 joints"):
        ot.Limits(position=[[0, 1], [0, 2], [0, 3]]).for_joints(2)
    with pytest.raises(ValueError, match="acceleration limits must be one number or one per joint"):
        ot.Limits(acceleration=[[1.0, 2.0]])
    # one value, or one per joint, broadcasts
    assert ot.Limits(velocity=[5.0]).for_joints(2).velocity.tolist() == [5.0, 5.0]
    assert ot.Limits(velocity=[5.0, 6.0]).for_joints(2).velocity.tolist() == [5.0, 6.0]


def test_bundled_specs_work_from_any_folder(tmp_path):
    from optitraj.spec.bundled import bundled_specs, resolve_spec

    names = sorted(p.name for p in bundled_specs())
    assert names == sorted(p.name for p in (ROOT / "problems").glob("*.yaml"))
    assert resolve_spec("scara_lab").resolve() == (ROOT / "problems" / "scara_lab.yaml").resolve()
    assert resolve_spec("no_such_spec") == Path("no_such_spec")  # the loader reports it
    cmd = [sys.executable, "-m", "optitraj.cli"]
    out = subprocess.run(cmd + ["list"], cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 0 and "scara_lab.yaml" in out.stdout
    out = subprocess.run(cmd + ["validate", "scara_lab"], cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 0 and "valid — 9 case(s)" in out.stdout
    out = subprocess.run(cmd + ["solve", "puma560_polynomial_joint", "-c", "quintic"], cwd=tmp_path,
                         capture_output=True, text=True)
    assert out.returncode == 0 and "quintic" in out.stdout
