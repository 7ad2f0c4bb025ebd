"""Sweeps through the executor layer: local processes and a real Dask LocalCluster, a killed
worker mid-sweep, streamed records and --resume."""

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
    return {k: v for k, v in rec.items() if k not in ("solve_time_s", "wall_time_s")}


def test_sweep_parsing_and_validation():
    assert Sweep.parse("limits.velocity=0.5:1.5:3").values == (0.5, 1.0, 1.5)
    assert Sweep.parse("degrees=3,5,7").values == (3, 5, 7)
    assert Sweep.parse("a=log:1:100:3").values == pytest.approx((1, 10, 100))
    for bad in ("limits.velocity", "x=1:2", "x=log:0:1:3", "x..y=1,2"):
        with pytest.raises(UserError):
            Sweep.parse(bad)
    with pytest.raises(SpecError) as info:
        build_tasks(JOINT, [Sweep.parse("limits.velocity=-1,1")], cases=["quintic"])
    assert "limits.velocity: must be > 0" in str(info.value)


def test_local_pool_equals_in_process(tmp_path):
    tasks = build_tasks(JOINT, [Sweep.parse("limits.velocity=0.5:1.5:3")])
    a = run_batch(tasks, tmp_path / "a", LocalExecutor(1))
    b = run_batch(tasks, tmp_path / "b", LocalExecutor(2))
    assert [_strip(r) for r in a] == [_strip(r) for r in b]
    assert len(list((tmp_path / "b" / "records").glob("*.json"))) == len(tasks) == 15


def test_resume_skips_done_records(tmp_path):
    tasks = build_tasks(JOINT, [Sweep.parse("limits.velocity=0.5:1.5:3")])
    run_batch(tasks[:4], tmp_path, LocalExecutor(1))
    seen = []
    recs = run_batch(tasks, tmp_path, LocalExecutor(1), resume=True, on_record=seen.append)
    assert len(recs) == len(tasks) == len(seen)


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
