"""Sweeps through the executor layer: local processes and a real Dask LocalCluster, a killed
worker mid-sweep, streamed records and --resume."""

import contextlib
import json
import multiprocessing as mp
import os
import signal
from pathlib import Path

import pytest
from typer.testing import CliRunner

from optitraj.batch import Sweep, build_tasks, run_batch
from optitraj.cli import app
from optitraj.errors import SpecError, UserError
from optitraj.execute import LocalExecutor

ROOT = Path(__file__).parent.parent
JOINT = ROOT / "problems" / "puma560_polynomial_joint.yaml"
CART = ROOT / "problems" / "puma560_polynomial_cartesian.yaml"


def _slow_tasks(n=8):
    # cartesian cases take ~0.1-0.3 s each: long enough to kill a worker mid-sweep
    return build_tasks(CART, [Sweep.parse(f"duration=5:12:{n}"), Sweep.parse("samples=201")],
                       cases=["quintic"])


def _strip(rec):
    return {k: v for k, v in rec.items() if k not in ("solve_time_s", "wall_time_s", "timing")}


def test_sweep_parsing_and_validation():
    assert Sweep.parse("limits.velocity=0.5:1.5:3").values == (0.5, 1.0, 1.5)
    assert Sweep.parse("degrees=3,5,7").values == (3, 5, 7)
    assert Sweep.parse("a=log:1:100:3").values == pytest.approx((1, 10, 100))
    assert Sweep.parse("x=2.5:9:1").values == (2.5,)  # one value: its start
    assert Sweep.parse("x=-1:1:3").values == (-1.0, 0.0, 1.0)  # only log sweeps need > 0
    assert Sweep.parse("a.b[1].c=log:1:4:2").values == pytest.approx((1.0, 4.0))
    assert Sweep.parse("tol=log:0.001:1:4").values == pytest.approx((0.001, 0.01, 0.1, 1.0))
    with pytest.raises(UserError, match=r"^--sweep 'x\.\.y=1,2': bad field path 'x\.\.y'$"):
        Sweep.parse("x..y=1,2")  # the whole option as typed, then the path
    assert Sweep.parse(" m = fast,thorough ").path == "m"
    for bad in ("limits.velocity", "x=1:2", "x=log:0:1:3", "x=log:1:0:3", "x=log:-1:1:3", "x..y=1,2",
                "x=1:2:0", "x=log:1:2:0", "x=a:b:3", "x=1:2:3:4", "x[a]=1", "1x=2"):
        with pytest.raises(UserError):
            Sweep.parse(bad)
    with pytest.raises(SpecError) as info:
        build_tasks(JOINT, [Sweep.parse("limits.velocity=-1,1")], cases=["quintic"])
    assert "limits.velocity: must be > 0" in str(info.value)


def test_set_path_and_task_expansion():
    from optitraj.batch import set_path

    d = {"limits": {"velocity": 1.0, "acceleration": 2.0}, "positions": [[0, 1], [2, 3]]}
    set_path(d, "limits.velocity", 0.5)
    set_path(d, "positions[1][0]", 9)
    set_path(d, "new.deep.value", 3)
    assert d == {"limits": {"velocity": 0.5, "acceleration": 2.0}, "positions": [[0, 1], [9, 3]],
                 "new": {"deep": {"value": 3}}}
    with pytest.raises(IndexError):
        set_path(d, "positions[5]", 1)
    # the product of two sweeps over every selected case, each task validated and keyed
    tasks = build_tasks(JOINT, [Sweep.parse("limits.velocity=1.0,2.0"),
                                Sweep.parse("limits.acceleration=3.0,4.0,5.0")],
                        cases=["quintic", "septic"])
    assert len(tasks) == 12 and len({t.key for t in tasks}) == 12
    q = [t for t in tasks if t.case["name"] == "quintic"]
    assert [(t.params["limits.velocity"], t.params["limits.acceleration"]) for t in q] == \
        [(v, a) for v in (1.0, 2.0) for a in (3.0, 4.0, 5.0)]
    for t in q:  # the swept fields changed, nothing else
        assert t.case["limits"] == {"position": [-2.7925268, 2.7925268],
                                    "velocity": t.params["limits.velocity"],
                                    "acceleration": t.params["limits.acceleration"]}
        assert t.case["positions"] == [0, 0.87, 1.74, 2.27] and t.spec_name == "puma560_polynomial_joint"
    with pytest.raises(UserError, match="no case named nope"):
        build_tasks(JOINT, [], cases=["nope"])
    with pytest.raises(SpecError, match="cannot set this path"):
        build_tasks(JOINT, [Sweep.parse("positions[9]=1")], cases=["quintic"])
    assert [t.params for t in build_tasks(JOINT, [], cases=["cubic"])] == [{}]
    # any iterable of sweeps (here a one-shot generator) gives the same tasks
    again = build_tasks(JOINT, (Sweep.parse(x) for x in ("limits.velocity=1.0,2.0",
                                                         "limits.acceleration=3.0,4.0,5.0")),
                        cases=["quintic", "septic"])
    assert [t.key for t in again] == [t.key for t in tasks]
    # a parsed sweep is a value: equal parses are equal and hashable
    assert len({Sweep.parse("degrees=3,5"), Sweep.parse("degrees=3,5")}) == 1


def test_records_table_and_summary_files(tmp_path):
    from optitraj.batch import records_table, write_summary

    recs = [{"key": "a__1", "case": "a", "status": "optimal", "certified": True, "duration_s": 2.5,
             "objective": 2.5, "solve_time_s": 0.01, "max_violation": 0.0,
             "params": {"limits.velocity": 0.5},
             "metrics": {"kappa_jerk": 1.25, "max_peak_velocity": 0.4,
                         "max_peak_acceleration": 0.3, "max_peak_jerk": 0.2}},
            {"key": "a__2", "case": "a", "status": "infeasible", "certified": False,
             "duration_s": None, "params": {"limits.velocity": 0.25}, "metrics": {}}]
    assert records_table(recs).splitlines() == [
        "limits.velocity,key,case,status,certified,duration_s,objective,solve_time_s,"
        "max_violation,kappa_jerk,max_peak_velocity,max_peak_acceleration,max_peak_jerk",
        "0.5,a__1,a,optimal,True,2.5,2.5,0.01,0.0,1.25,0.4,0.3,0.2",
        "0.25,a__2,a,infeasible,False,,,,,,,,"]
    write_summary(recs, tmp_path, "spec.yaml")
    md = (tmp_path / "batch.md").read_text().splitlines()
    assert md[:6] == ["# batch: spec.yaml", "", "2 solves, 1 certified.", "",
                      "| limits.velocity | case | status | duration s | κ_jerk | certified |",
                      "|---|---|---|---|---|---|"]
    assert md[6:8] == ["| 0.5 | a | optimal | 2.5 | 1.25 | yes |",
                       "| 0.25 | a | infeasible | – | – | NO |"]
    assert "![sweep](batch.png)" in md and (tmp_path / "batch.png").stat().st_size > 1000
    assert (tmp_path / "batch.csv").read_text() == records_table(recs)
    assert not list(tmp_path.glob(".batch.*"))  # no temporary file left behind


def test_local_pool_equals_in_process(tmp_path):
    tasks = build_tasks(JOINT, [Sweep.parse("limits.velocity=0.5:1.5:3")])
    a = run_batch(tasks, tmp_path / "a", LocalExecutor(1))
    b = run_batch(tasks, tmp_path / "b", LocalExecutor(2))
    assert [_strip(r) for r in a] == [_strip(r) for r in b]
    assert len(list((tmp_path / "b" / "records").glob("*.json"))) == len(tasks) == 15


def _stamp(path):
    st = path.stat()
    return st.st_ino, st.st_mtime_ns


def test_resume_skips_done_records_and_redoes_a_corrupt_one(tmp_path):
    # Why inode + mtime: every record is written by temp file + rename, so a re-solved record
    # is a NEW file; an untouched one keeps its inode and modification time
    tasks = build_tasks(JOINT, [Sweep.parse("limits.velocity=0.5:1.5:3")])
    first = run_batch(tasks[:4], tmp_path, LocalExecutor(1))
    rec = tmp_path / "records"
    kept = {t.key: _stamp(rec / f"{t.key}.json") for t in tasks[:3]}
    texts = {t.key: (rec / f"{t.key}.json").read_text() for t in tasks[:3]}
    bad = rec / f"{tasks[3].key}.json"
    bad.write_text('{"key": "trunc')  # an interrupted writer's leftover
    seen = []
    recs = run_batch(tasks, tmp_path, LocalExecutor(1), resume=True, on_record=seen.append)
    assert len(recs) == len(tasks) == len(seen) == 15
    assert sorted(r["key"] for r in seen) == sorted(t.key for t in tasks)  # each exactly once
    for key, stamp in kept.items():  # skipped: neither re-solved nor rewritten
        assert _stamp(rec / f"{key}.json") == stamp, key
        assert (rec / f"{key}.json").read_text() == texts[key]
    assert [r["key"] for r in recs] == [t.key for t in tasks]
    assert recs[:3] == [json.loads(texts[t.key]) for t in tasks[:3]]
    redone = json.loads(bad.read_text())  # the corrupt record was solved again, same answer
    assert _strip(redone) == _strip(first[3])
    # the 11 new records exist and the 4th differs from its leftover
    assert sorted(p.stem for p in rec.glob("*.json")) == sorted(t.key for t in tasks)
    # a second resume re-solves nothing at all
    stamps = {p.name: _stamp(p) for p in rec.glob("*.json")}
    run_batch(tasks, tmp_path, LocalExecutor(1), resume=True)
    assert {p.name: _stamp(p) for p in rec.glob("*.json")} == stamps
    # without resume, everything is solved again (each record a new file)
    run_batch(tasks[:2], tmp_path, LocalExecutor(1))
    assert all(_stamp(rec / f"{t.key}.json") != stamps[f"{t.key}.json"] for t in tasks[:2])


def test_local_pool_survives_a_killed_worker(tmp_path):
    tasks = _slow_tasks(8)
    seen = []

    def kill_one(rec):
        seen.append(rec["key"])
        if len(seen) == 2:
            kids = mp.active_children()
            assert kids
            os.kill(kids[0].pid, signal.SIGKILL)

    recs = run_batch(tasks, tmp_path, LocalExecutor(2), on_record=kill_one)
    assert sorted(seen) == sorted(t.key for t in tasks)  # every record once
    assert all(r["certified"] for r in recs)
    assert len(list((tmp_path / "records").glob("*.json"))) == len(tasks)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as c:
        yield c


def test_dask_equals_local_and_survives_killed_worker(cluster, tmp_path):
    from optitraj.execute.dask_executor import DaskExecutor

    tasks = _slow_tasks(8)
    local = run_batch(tasks, tmp_path / "local", LocalExecutor(1))
    ex = DaskExecutor(cluster.scheduler_address)
    seen = []

    def kill_one(rec):
        seen.append(rec["key"])
        if len(seen) == 2:
            pids = ex.client.run(os.getpid)
            os.kill(next(iter(pids.values())), signal.SIGKILL)

    try:
        dask_recs = run_batch(tasks, tmp_path / "dask", ex, on_record=kill_one)
    finally:
        ex.close()
    assert sorted(seen) == sorted(t.key for t in tasks)
    assert [_strip(r) for r in dask_recs] == [_strip(r) for r in local]
    files = sorted(p.stem for p in (tmp_path / "dask" / "records").glob("*.json"))
    assert files == sorted(t.key for t in tasks)


def test_cli_batch_writes_summary(tmp_path):
    r = CliRunner().invoke(app, ["batch", str(JOINT), "-o", str(tmp_path), "-c", "septic",
                                 "--sweep", "limits.acceleration=1.0:2.0:3"])
    assert r.exit_code == 1  # a = 1.0 and 1.5 cannot hold the septic's 1.634 peak
    rows = (tmp_path / "batch.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("limits.acceleration,key,case,status")
    assert (tmp_path / "batch.png").exists()
    recs = [json.loads(p.read_text()) for p in (tmp_path / "records").glob("*.json")]
    assert sorted(r["status"] for r in recs) == ["feasible", "infeasible", "infeasible"]
    bad = CliRunner().invoke(app, ["batch", str(JOINT), "-o", str(tmp_path / "x"), "--sweep", "nope"])
    assert bad.exit_code == 2 and not (tmp_path / "x").exists()


def test_cli_resume_skips_kept_records_and_redoes_missing_and_corrupt(tmp_path):
    args = ["batch", str(JOINT), "-o", str(tmp_path), "-c", "quintic",
            "--sweep", "limits.velocity=0.8:1.4:4"]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 1, r.output  # v = 0.8 < the quintic's exact 0.815625 peak
    rec = tmp_path / "records"
    files = sorted(rec.glob("*.json"))
    assert len(files) == 4
    before = {p.name: json.loads(p.read_text()) for p in files}
    files[0].unlink()
    files[1].write_text("")
    kept = {p.name: _stamp(p) for p in files[2:]}
    r = CliRunner().invoke(app, args + ["--resume"])
    assert r.exit_code == 1, r.output
    assert "4 solves: 3 certified, 1 not" in r.output
    for name, stamp in kept.items():
        assert _stamp(rec / name) == stamp
    for p in files[:2]:
        assert _strip(json.loads(p.read_text())) == _strip(before[p.name])
    rows = (tmp_path / "batch.csv").read_text().splitlines()
    assert len(rows) == 5 and sum(",infeasible," in x for x in rows) == 1


@pytest.fixture
def dask_cli_cluster(tmp_path):
    """A scheduler and one worker started as a user would, on loopback; always torn down."""
    import shutil
    import socket
    import subprocess
    import sys

    exe = shutil.which("dask", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("the dask command-line tool is not installed")
    # Why two ports reserved together: with 8787 taken (another cluster of the suite), the
    # scheduler puts its HTTP server on an OS-chosen port, which can be the very port just
    # freed here for the scheduler itself (seen: "Address already in use"); naming both avoids it
    with socket.socket() as s, socket.socket() as h:
        s.bind(("127.0.0.1", 0))
        h.bind(("127.0.0.1", 0))
        port, http = s.getsockname()[1], h.getsockname()[1]
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    logs = [open(tmp_path / f"{n}.log", "w") for n in ("scheduler", "worker")]
    procs = [subprocess.Popen([exe, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard", "--dashboard-address", f"127.0.0.1:{http}"],
                              stdout=logs[0], stderr=subprocess.STDOUT,
                              env=env, start_new_session=True)]
    try:
        procs.append(subprocess.Popen([exe, "worker", addr, "--nworkers", "1", "--nthreads", "1",
                                       "--no-dashboard", "--host", "127.0.0.1"],
                                      stdout=logs[1], stderr=subprocess.STDOUT, env=env,
                                      cwd=tmp_path, start_new_session=True))
        from distributed import Client

        with Client(addr, timeout=60) as c:
            c.wait_for_workers(1, timeout=60)
        yield addr
    finally:
        # Why SIGKILL for the worker group: a graceful nanny shutdown takes seconds; the
        # group (start_new_session) also holds the nanny's worker process
        if len(procs) > 1:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(procs[1].pid, signal.SIGKILL)
        procs[0].terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)
        for f in logs:
            f.close()


def test_cli_batch_on_a_dask_scheduler_started_from_the_command_line(dask_cli_cluster, tmp_path):
    out = tmp_path / "d"
    args = ["batch", str(JOINT), "-c", "quintic", "-c", "septic",
            "--sweep", "limits.acceleration=1.0:2.0:3"]
    r = CliRunner().invoke(app, args + ["-o", str(out), "--scheduler", dask_cli_cluster])
    assert r.exit_code == 1, r.output
    assert "on dask (1 workers)" in r.output
    local = tmp_path / "l"
    CliRunner().invoke(app, args + ["-o", str(local)])
    a = {p.name: _strip(json.loads(p.read_text())) for p in (out / "records").glob("*.json")}
    b = {p.name: _strip(json.loads(p.read_text())) for p in (local / "records").glob("*.json")}
    assert len(a) == 6 and a == b
    assert (out / "batch.csv").read_text().splitlines()[0] == (local / "batch.csv").read_text().splitlines()[0]


def test_cli_scheduler_address_with_nothing_listening_fails_at_once_with_exit_2(tmp_path):
    import socket

    with socket.socket() as s:  # a port nothing listens on (bound, never listening)
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        r = CliRunner().invoke(app, ["batch", str(JOINT), "-o", str(tmp_path / "x"), "--sweep",
                                     "limits.acceleration=1.0:2.0:2", "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert r.exit_code == 2, r.output
    assert "--scheduler: cannot connect (" in r.output and "refused" in r.output.lower()
    assert "Traceback" not in r.output
    assert not (tmp_path / "x" / "records").exists()  # nothing written


def test_the_printed_resume_command_continues_the_batch(tmp_path):
    import shlex

    from optitraj.batch import resume_command

    out = tmp_path / "out dir"  # a space: the command must quote it
    sweeps = ["limits.velocity=0.8:1.4:2"]
    cmd = resume_command(JOINT, out, sweeps, ["quintic"], None, 1, None)
    assert shlex.split(cmd) == ["optitraj", "batch", str(JOINT), "-o", str(out), "--sweep", sweeps[0],
                                "--case", "quintic", "--workers", "1", "--resume"]
    full = resume_command(JOINT, out, [], ["a", "b"], "toppra", 2, "tcp://127.0.0.1:8786")
    assert shlex.split(full)[5:] == ["--case", "a", "--case", "b", "--planner", "toppra",
                                     "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786", "--resume"]
    # run as printed (its arguments after the program name): the kept record is not re-solved
    first = CliRunner().invoke(app, shlex.split(cmd)[1:-1])
    assert first.exit_code == 1, first.output  # v = 0.8 is below the quintic's peak
    rec = sorted((out / "records").glob("*.json"))
    assert len(rec) == 2
    rec[1].unlink()
    stamp = _stamp(rec[0])
    again = CliRunner().invoke(app, shlex.split(cmd)[1:])
    assert again.exit_code == 1, again.output
    assert _stamp(rec[0]) == stamp and rec[1].is_file()


def test_run_batch_creates_a_new_nested_output_folder(tmp_path):
    tasks = build_tasks(JOINT, cases=["quintic"])
    recs = run_batch(tasks, tmp_path / "new" / "nested", LocalExecutor(1))
    assert [r["key"] for r in recs] == [t.key for t in tasks]
    assert (tmp_path / "new" / "nested" / "records" / f"{tasks[0].key}.json").is_file()


def test_point_to_point_sweep_goes_through_solve_many_with_the_same_records(tmp_path):
    """p2p tasks run in chunks through ot.solve_many (one batched search and certificate);
    every record equals the one-by-one record (timings aside), invalid values included, and a
    case's own ``method`` is honoured."""
    from optitraj.execute.tasks import CHUNK, Task, chunked, run_task

    spec = tmp_path / "p2p.yaml"
    spec.write_text("""
name: p2p_sweep
cases:
  - name: fast
    kind: min_time_p2p
    method: min_time_fast
    no_overshoot: false
    start: [[0, 0.1, 0], [0.2, 0, 0]]
    end: [[1.0, 0, 0], [0.6, 0, 0]]
    limits: {velocity: 1.0, acceleration: 2.0}
  - name: nlp
    kind: min_time_p2p
    method: min_time_ipopt
    start: [[0, 0, 0]]
    end: [[1.0, 0, 0]]
    limits: {velocity: 1.0, acceleration: 2.0}
""")
    tasks = build_tasks(spec, [Sweep.parse("limits.velocity=0.5:1.5:70")], cases=["fast"])
    tasks += build_tasks(spec, [Sweep.parse("limits.velocity=2")], cases=["fast", "nlp"])
    bad = {**tasks[0].case, "limits": {"velocity": -1.0, "acceleration": 2.0}}
    tasks.insert(3, Task("bad_one", tasks[0].spec_name, bad, {"limits.velocity": -1.0}))
    items = chunked(tasks)
    assert max(len(i) for i in items) == CHUNK and sum(len(i) for i in items) == len(tasks)
    got = run_batch(tasks, tmp_path / "out", LocalExecutor(1))
    ref = [run_task(t) for t in tasks]
    assert [_strip(r) for r in got] == [_strip(r) for r in ref]
    assert [r["key"] for r in got if r["status"] == "invalid"] == ["bad_one"]
    assert {r["method"] for r in got if r["case"] == "nlp" and r["status"] != "invalid"} == \
        {"min_time_ipopt"}
    assert all(r["certified"] for r in got if r["status"] != "invalid")
