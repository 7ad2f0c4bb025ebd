"""Batch faults with real processes: a SIGKILLed `optitraj batch` takes its workers (and the
resource tracker) with it; workers that keep dying end the batch with exit 3, the records so far
kept and a --resume command that finishes it."""

import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil

ROOT = Path(__file__).parent.parent
CART = ROOT / "problems" / "puma560_polynomial_cartesian.yaml"
SWEEP = ["-c", "quintic", "--sweep", "duration=5:12:10", "--sweep", "samples=201", "--workers", "2"]
LONG = ["-c", "quintic", "--sweep", "duration=5:12:80", "--sweep", "samples=201", "--workers", "2"]


def _batch(out, log):
    # Why: output to a FILE, not a pipe: orphaned workers would hold a pipe open and hang the test
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "optitraj.cli", "batch", str(CART), "-o", str(out),
                             *SWEEP], env=env, stdout=subprocess.DEVNULL, stderr=log)


def _workers(proc):
    try:
        kids = psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []
    out = []
    for k in kids:
        try:
            if "spawn_main" in " ".join(k.cmdline()):
                out.append(k)
        except psutil.Error:
            pass
    return out


def _wait_for(cond, timeout=120.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.02)
    return False


def _alive(procs):
    live = []
    for p in procs:
        try:
            if p.status() != psutil.STATUS_ZOMBIE:
                live.append(p)
        except psutil.NoSuchProcess:
            pass
    return live


def test_sigkill_of_batch_takes_workers_and_resource_tracker_along(tmp_path):
    out = tmp_path / "b"
    with open(tmp_path / "log", "w") as log:
        proc = _batch(out, log)
    try:
        records = out / "records"
        assert _wait_for(lambda: len(_workers(proc)) == 2 and records.is_dir()
                         and any(records.glob("*.json"))), "workers never got going"
        kids = psutil.Process(proc.pid).children(recursive=True)
        names = [" ".join(k.cmdline()) for k in kids]
        assert sum("spawn_main" in n for n in names) == 2
        assert any("resource_tracker" in n for n in names)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    gone, alive = psutil.wait_procs(kids, timeout=10)
    left = _alive(alive)
    for p in left:  # do not leave them running after a failure
        p.kill()
    assert not left, f"orphans left: {[(p.pid, p.cmdline()) for p in left]}"


def test_workers_dying_past_max_restarts_exit_3_keep_records_and_resume(tmp_path):
    out = tmp_path / "b"
    with open(tmp_path / "log", "w") as log:
        proc = _batch(out, log)
    records = out / "records"
    killed = set()
    try:
        assert _wait_for(lambda: records.is_dir() and any(records.glob("*.json"))), "no record"

        def kill_workers():  # every pool the executor starts loses its workers at once
            for w in _workers(proc):
                if w.pid not in killed:
                    killed.add(w.pid)
                    os.kill(w.pid, signal.SIGKILL)
            return proc.poll() is not None

        assert _wait_for(kill_workers), "the batch did not stop"
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    stderr = (tmp_path / "log").read_text()
    assert proc.returncode == 3, stderr
    assert "Traceback" not in stderr and "BrokenProcessPool" not in stderr
    assert "worker processes died 4 times (more than max_restarts=3)" in stderr
    kept = sorted(records.glob("*.json"))
    assert 1 <= len(kept) < 10
    assert all(json.loads(p.read_text())["certified"] for p in kept)
    line = [x for x in stderr.splitlines() if x.strip().startswith("optitraj batch")]
    assert len(line) == 1 and line[0].strip().endswith("--resume")
    cmd = shlex.split(line[0])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    mtimes = {p.name: p.stat().st_mtime_ns for p in kept}
    done = subprocess.run([sys.executable, "-m", "optitraj.cli", *cmd[1:]], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert len(list(records.glob("*.json"))) == 10
    assert {p.name: p.stat().st_mtime_ns for p in kept} == mtimes  # kept records not redone
    assert len((out / "batch.csv").read_text().splitlines()) == 11


def test_ctrl_c_stops_the_batch_with_exit_130_no_traceback_and_a_resume_command(tmp_path):
    # Ctrl-C in a terminal sends SIGINT to the whole process group: the parent AND its workers.
    # 80 tasks (~10-20 s): the signal lands while solves are running, not after the last one (with 40
    # the whole batch, 7 s, once ended before the signal, during a full suite on two cores)
    out = tmp_path / "b"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with open(tmp_path / "log", "w") as log:
        proc = subprocess.Popen([sys.executable, "-m", "optitraj.cli", "batch", str(CART), "-o", str(out), *LONG],
                                env=env, stdout=subprocess.DEVNULL, stderr=log, start_new_session=True)
    records = out / "records"
    try:
        assert _wait_for(lambda: len(_workers(proc)) == 2 and records.is_dir()
                         and any(records.glob("*.json"))), "workers never got going"
        kids = _workers(proc)
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    stderr = (tmp_path / "log").read_text()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    assert "batch stopped: interrupted (Ctrl-C)" in stderr
    gone, alive = psutil.wait_procs(kids, timeout=10)
    assert not _alive(alive), "workers outlived the interrupted batch"
    line = [x for x in stderr.splitlines() if x.strip().startswith("optitraj batch")]
    assert len(line) == 1 and line[0].strip().endswith("--resume")
    done = subprocess.run([sys.executable, "-m", "optitraj.cli", *shlex.split(line[0])[1:]], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert len(list(records.glob("*.json"))) == 80
