"""Output folders on real folders: optitraj never deletes or overwrites a file it did not write,
checks -o before solving, merges --case runs, and survives a SIGKILL mid-write."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from optitraj.cli import app
from optitraj.report.outdir import MANIFEST, TMP_PREFIX, Staging, recover

runner = CliRunner()
ROOT = Path(__file__).parent.parent

CASE = """  - name: {name}
    kind: waypoints
    joints: [theta]
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: {deg}
    limits: {{velocity: 1.0, acceleration: 2.0}}
"""


def _spec(path: Path, name: str = "tiny", cases=(("quintic", 5), ("cubic", 3))) -> Path:
    path.write_text(f"name: {name}\ncases:\n" + "".join(CASE.format(name=n, deg=d) for n, d in cases))
    return path


def _solve(*args):
    return runner.invoke(app, ["solve", *map(str, args)])


def _snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def _one_line_error(r, *words):
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), r.output
    assert "Traceback" not in r.output and "certified" not in r.output  # no table: nothing solved
    for w in words:
        assert w in lines[0], lines[0]


def test_resolve_keeps_user_files_and_replaces_only_its_own(tmp_path):
    spec = _spec(tmp_path / "s.yaml")
    out = tmp_path / "out"
    assert _solve(spec, "-o", out, "--no-plots").exit_code == 0
    man = json.loads((out / MANIFEST).read_text())
    assert set(man["files"]) == {"result.json", "summary.md", "quintic.csv", "quintic.trajectory.json",
                                 "cubic.csv", "cubic.trajectory.json"}
    (out / "notes.txt").write_text("my notes")
    _spec(spec, cases=(("quintic", 5),))  # the cubic case is gone from the spec
    assert _solve(spec, "-o", out, "--no-plots").exit_code == 0
    assert (out / "notes.txt").read_text() == "my notes"
    assert not (out / "cubic.csv").exists()  # optitraj's own stale file is removed
    man2 = json.loads((out / MANIFEST).read_text())
    assert man2["run_id"] != man["run_id"] and "notes.txt" not in man2["files"]
    assert [c["name"] for c in json.loads((out / "result.json").read_text())["cases"]] == ["quintic"]
    assert not [p for p in out.iterdir() if p.name.startswith(TMP_PREFIX)]


def test_foreign_folder_refused_then_overwrite_touches_only_same_names(tmp_path):
    spec = _spec(tmp_path / "s.yaml")
    out = tmp_path / "theirs"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    (out / "cubic.csv").write_text("their csv")
    before = _snapshot(out)
    _one_line_error(_solve(spec, "-o", out), "--overwrite", "no .optitraj-manifest.json")
    assert _snapshot(out) == before and sorted(os.listdir(out)) == ["cubic.csv", "notes.txt"]
    assert _solve(spec, "-o", out, "--no-plots", "--overwrite").exit_code == 0
    assert (out / "notes.txt").read_text() == "keep me"
    assert (out / "cubic.csv").read_text().startswith("t[s],")  # same name: replaced, as documented
    # a managed folder: a NEW case whose file name a user's file already has is refused
    (out / "septic.csv").write_text("user file")
    _spec(spec, cases=(("quintic", 5), ("septic", 7)))
    _one_line_error(_solve(spec, "-o", out, "--no-plots"), "'septic.csv'", "--overwrite")
    assert (out / "septic.csv").read_text() == "user file"


def test_output_dot_keeps_the_spec_and_the_folder_mode(tmp_path, monkeypatch):
    work = tmp_path / "w"
    work.mkdir()
    work.chmod(0o755)
    spec = _spec(work / "s.yaml")
    text = spec.read_bytes()
    monkeypatch.chdir(work)
    _one_line_error(_solve("s.yaml", "-o", "."), "--overwrite")
    assert os.listdir(work) == ["s.yaml"]
    for extra in (["--overwrite"], []):  # the second run: the folder is optitraj's now
        r = _solve("s.yaml", "-o", ".", "--no-plots", *extra)
        assert r.exit_code == 0, r.output
        assert spec.read_bytes() == text
        assert (work.stat().st_mode & 0o777) == 0o755
    assert "s.yaml" not in json.loads((work / MANIFEST).read_text())["files"]


def test_case_run_merges_into_the_earlier_result(tmp_path):
    spec = _spec(tmp_path / "s.yaml", cases=(("quintic", 5), ("cubic", 3), ("septic", 7)))
    out = tmp_path / "out"
    assert _solve(spec, "-o", out, "-c", "quintic", "-c", "septic", "--no-plots").exit_code == 0
    kept = (out / "septic.csv").read_bytes(), (out / "septic.trajectory.json").read_bytes()
    assert _solve(spec, "-o", out, "-c", "cubic", "--no-plots").exit_code == 0
    assert _solve(spec, "-o", out, "-c", "quintic", "--no-plots").exit_code == 0
    doc = json.loads((out / "result.json").read_text())
    assert [c["name"] for c in doc["cases"]] == ["quintic", "cubic", "septic"]  # spec order
    assert ((out / "septic.csv").read_bytes(), (out / "septic.trajectory.json").read_bytes()) == kept
    summary = (out / "summary.md").read_text()
    assert all(f"| {n} |" in summary for n in ("quintic", "cubic", "septic"))
    man = json.loads((out / MANIFEST).read_text())
    assert set(man["cases"]) == {"quintic", "cubic", "septic"}
    # a --case run into results of ANOTHER spec is refused before solving
    other = _spec(tmp_path / "other.yaml", name="other")
    _one_line_error(_solve(other, "-o", out, "-c", "cubic"), "--case merges only")
    assert json.loads((out / "result.json").read_text()) == doc


def _unwritable(tmp_path: Path) -> Path:
    if os.geteuid() == 0:  # Why: root ignores mode bits; /sys refuses new entries even to root
        return Path("/sys/optitraj-test/out")
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    return d / "out"


@pytest.mark.parametrize("which", ["file", "under_device", "unwritable"])
def test_invalid_output_is_refused_before_solving(tmp_path, which):
    spec = _spec(tmp_path / "s.yaml")
    (tmp_path / "afile").write_text("data")
    out = {"file": tmp_path / "afile", "under_device": Path("/dev/null/x"),
           "unwritable": _unwritable(tmp_path)}[which]
    before = sorted(os.listdir(tmp_path))
    r = _solve(spec, "-o", out)
    _one_line_error(r, f"-o {out}")
    assert sorted(os.listdir(tmp_path)) == before and (tmp_path / "afile").read_text() == "data"
    assert not os.path.lexists(tmp_path / ".afile.old")


def _kill_when(proc, cond, timeout=120.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.002)
    proc.kill()
    proc.wait()
    return False


def _cli(*args):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "optitraj.cli", *map(str, args)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_sigkill_while_writing_keeps_the_previous_result(tmp_path):
    spec = _spec(tmp_path / "s.yaml", cases=(("quintic", 5), ("cubic", 3), ("septic", 7)))
    out = tmp_path / "out"
    assert _solve(spec, "-o", out, "--no-plots").exit_code == 0
    (out / "notes.txt").write_text("mine")
    before = _snapshot(out)
    proc = _cli("solve", spec, "-o", out)  # with plots: staging takes a while
    staged = lambda: any(p.name.startswith(TMP_PREFIX) and p.is_dir() and len(os.listdir(p)) > 1  # noqa: E731
                         for p in out.iterdir())
    assert _kill_when(proc, staged), "the run ended before its staging folder was seen"
    assert proc.returncode == -signal.SIGKILL
    assert _snapshot(out) == before  # every earlier file intact, byte for byte
    json.loads((out / "result.json").read_text())
    assert [p for p in out.iterdir() if p.name.startswith(TMP_PREFIX)]  # the dead run's debris
    assert _solve(spec, "-o", out, "--no-plots").exit_code == 0
    assert not [p for p in out.iterdir() if p.name.startswith(TMP_PREFIX)]  # cleaned by the next run
    assert (out / "notes.txt").read_text() == "mine"


def test_interrupted_commit_is_rolled_forward_by_the_next_run(tmp_path):
    out = tmp_path / "o"
    with Staging(out, "solve") as st:
        (st.path / "a.txt").write_text("old a")
        st.commit({})
    st2 = Staging(out, "solve").__enter__()
    (st2.path / "a.txt").write_text("new a")
    (st2.path / "b.txt").write_text("new b")
    journal = {"moves": ["a.txt", "b.txt"], "delete": [],
               "manifest": {"tool": "optitraj", "kind": "solve", "files": ["a.txt", "b.txt"]}}
    (st2.path / ".commit.json").write_text(json.dumps(journal))
    os.replace(st2.path / "a.txt", out / "a.txt")  # killed after the first move
    # the journal's owner pid is this (living) process: a later run leaves it alone ...
    recover(out)
    assert st2.path.exists()
    # ... and completes it once the owner is gone (simulated by renaming to a dead pid)
    dead = out / st2.path.name.replace(f"{TMP_PREFIX}{os.getpid()}-", f"{TMP_PREFIX}999999999-")
    st2.path.rename(dead)
    recover(out)
    assert (out / "a.txt").read_text() == "new a" and (out / "b.txt").read_text() == "new b"
    assert json.loads((out / MANIFEST).read_text())["files"] == ["a.txt", "b.txt"]
    assert not dead.exists()


def test_folder_mode_says_which_specs_this_run_wrote(tmp_path):
    specs = tmp_path / "specs"
    specs.mkdir()
    _spec(specs / "a.yaml", name="a", cases=(("quintic", 5),))
    _spec(specs / "b.yaml", name="b", cases=(("quintic", 5), ("cubic", 3), ("septic", 7)))
    out = tmp_path / "res"
    assert _solve(specs, "-o", out, "--no-plots").exit_code == 0
    first = json.loads((out / MANIFEST).read_text())
    assert {s: e["state"] for s, e in first["specs"].items()} == {"a": "written", "b": "written"}
    assert "2 of 2 specs written by this run" in (out / "summary.md").read_text()
    (out / "mine.txt").write_text("x")
    proc = _cli("solve", specs, "-o", out)

    def a_done_b_pending():
        m = json.loads((out / MANIFEST).read_text())
        return (m["run_id"] != first["run_id"] and m["specs"]["a"]["state"] == "written"
                and m["specs"]["b"]["state"] == "pending")

    assert _kill_when(proc, a_done_b_pending), "the run ended before spec b started"
    man = json.loads((out / MANIFEST).read_text())
    assert man["specs"]["a"]["run_id"] == man["run_id"] != first["run_id"]
    assert json.loads((out / "a" / MANIFEST).read_text())["written_at"] >= first["written_at"]
    summary = (out / "summary.md").read_text()
    assert "1 of 2 specs written by this run" in summary and "Not (yet) written by this run:** b" in summary
    assert f"EARLIER run `{first['specs']['b']['run_id']}`" in summary
    json.loads((out / "b" / "result.json").read_text())  # b still holds the earlier result
    assert (out / "mine.txt").read_text() == "x"


def test_bench_and_batch_check_their_folder_first(tmp_path):
    (tmp_path / "afile").write_text("data")
    r = runner.invoke(app, ["bench", str(ROOT / "benchmarks" / "suite.yaml"), "--quick",
                            "-o", str(tmp_path / "afile")])
    _one_line_error(r, "not a folder")
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "batch.csv").write_text("their table")
    r = runner.invoke(app, ["batch", str(ROOT / "problems" / "puma560_polynomial_joint.yaml"),
                            "-c", "quintic", "-o", str(theirs)])
    _one_line_error(r, "--overwrite")
    assert os.listdir(theirs) == ["batch.csv"]
    r = runner.invoke(app, ["batch", str(ROOT / "problems" / "puma560_polynomial_joint.yaml"),
                            "-c", "quintic", "-o", "/dev/null/x"])
    _one_line_error(r, "/dev/null")


def test_folder_mode_checks_every_output_folder_before_the_first_solve(tmp_path):
    specs = tmp_path / "specs"
    specs.mkdir()
    _spec(specs / "a.yaml", name="a", cases=(("quintic", 5),))
    _spec(specs / "b.yaml", name="b", cases=(("quintic", 5),))
    out = tmp_path / "res"
    with Staging(out / "bench", "bench") as st:  # an optitraj output folder inside: not foreign
        (st.path / "report.md").write_text("bench")
        st.commit({})
    assert _solve(specs, "-o", out, "--no-plots").exit_code == 0
    assert (out / "bench" / "report.md").read_text() == "bench"
    a_run = json.loads((out / "a" / MANIFEST).read_text())["run_id"]
    shutil.rmtree(out / "b")
    (out / "b").write_text("a file where b's folder goes")
    _one_line_error(_solve(specs, "-o", out), f"-o {out / 'b'}", "not a folder")
    assert json.loads((out / "a" / MANIFEST).read_text())["run_id"] == a_run  # a not re-solved


def test_batch_removes_only_temp_files_of_dead_runs(tmp_path):
    out = tmp_path / "b"
    args = ["batch", str(ROOT / "problems" / "puma560_polynomial_joint.yaml"), "-c", "quintic",
            "-o", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    rec = out / "records"
    dead = rec / f"{TMP_PREFIX}999999999-0123456789ab.part"  # a killed run's half-written record
    dead.write_text('{"key": ')
    (rec / ".keep").write_text("")  # not optitraj's: left alone
    assert runner.invoke(app, [*args, "--resume"]).exit_code == 0
    assert not dead.exists() and (rec / ".keep").exists()
    assert len(list(rec.glob("*.json"))) == 1


def test_write_results_extra_files_are_written_and_owned(tmp_path):
    # write_results(extra_files=...): written beside result.json, listed as optitraj's own,
    # so the next write of the folder removes it again (and leaves a user's file alone)
    from optitraj.report.writers import write_results

    spec = _spec(tmp_path / "s.yaml")
    out = write_results([], tmp_path / "o", str(spec), extra_files={"notes.txt": "hello"})
    assert (out / "notes.txt").read_text() == "hello"
    assert "notes.txt" in json.loads((out / MANIFEST).read_text())["files"]
    (out / "mine.txt").write_text("a user's file")
    write_results([], out, str(spec))
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "mine.txt", "result.json", "summary.md"]
