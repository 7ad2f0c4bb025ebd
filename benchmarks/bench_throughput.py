"""Throughput of the executor layer: the same sweep of >= 200 solves with 1 and 2 local workers.

Run: .venv/bin/python benchmarks/bench_throughput.py [--n 240] [--scheduler tcp://HOST:PORT]

Measured in one process, back to back, on the same tasks: wall time per configuration and the
speed-up ratio (2 workers vs 1). Each task is a
Cartesian PUMA560 planning with numeric IK on 101 points (paper 002 kind cartesian) with a
different motion time, so the work per task is real (~0.1 s).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from optitraj.batch import Sweep, build_tasks, run_batch
from optitraj.execute import LocalExecutor, make_executor

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=240, help="number of solves (>= 200 for the issue)")
    ap.add_argument("--scheduler", default=None, help="also run on this Dask scheduler")
    args = ap.parse_args()
    spec = ROOT / "problems" / "puma560_polynomial_cartesian.yaml"
    tasks = build_tasks(spec, [Sweep.parse(f"duration=8:12:{args.n}"), Sweep.parse("samples=101")],
                        cases=["quintic"])
    print(f"{len(tasks)} solves of {spec.name}:quintic (motion time swept)")
    configs = [("local, 1 worker", LocalExecutor(1)), ("local, 2 workers", LocalExecutor(2))]
    if args.scheduler:
        configs.append((f"dask {args.scheduler}", make_executor(scheduler=args.scheduler)))
    times = {}
    for label, ex in configs:
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            recs = run_batch(tasks, d, ex)
            times[label] = time.perf_counter() - t0
            ok = sum(r["certified"] for r in recs)
        ex.close()
        print(f"{label:>20s}: {times[label]:7.2f} s  ({len(tasks) / times[label]:6.1f} solves/s, "
              f"{ok}/{len(recs)} certified)")
    base = times["local, 1 worker"]
    for label, t in times.items():
        print(f"speed-up {label} vs 1 worker: x{base / t:.2f}")


if __name__ == "__main__":
    main()
