"""Issue 28, item 4: the jerk-limited law under a 1e-12 perturbation of the path, and every
documented jerk option on every bundled jerk case.

    .venv/bin/python benchmarks/bench_roundoff.py [--seeds 3] [--options]

Table 1: each bundled jerk case (problems/*.yaml) and four bench paths (10 and 20 waypoints,
``gen_path`` seed 17): the certified duration, the largest relative change over the perturbed
paths (coefficients times 1 +- 1e-12, random signs), certified on every draw.
Table 2 (``--options``): each documented option of the jerk law (jerk_nlp_solver, jerk_constraints)
on each bundled jerk case: status, duration, certified, seconds.
"""

from __future__ import annotations

import argparse
import glob
import time
from pathlib import Path

import numpy as np

import optitraj
from optitraj.bench.suite import gen_path, perturbed_path
from optitraj.spec.loader import load_spec, parse_spec

ROOT = Path(__file__).resolve().parents[1]
OPTIONS = {"default": {}, "jerk_nlp_solver: fatrop": {"jerk_nlp_solver": "fatrop"},
           "jerk_nlp_solver: ipopt": {"jerk_nlp_solver": "ipopt"},
           "jerk_constraints: bernstein": {"jerk_constraints": "bernstein"}}


def bundled_jerk_cases() -> list:
    out = []
    for f in sorted(glob.glob(str(ROOT / "problems" / "*.yaml"))):
        for c in load_spec(f).cases:
            if getattr(c, "kind", None) == "path_min_time" and getattr(c.limits, "jerk", None) is not None:
                out.append((f"{Path(f).stem}/{c.name}", c))
    return out


def bench_cases() -> list:
    rng = np.random.default_rng(17)
    out = []
    for size in (10, 20):
        for i in range(2):
            raw = gen_path(size, rng, 7, jerk=True)
            out.append((f"bench {size} waypoints #{i}",
                        parse_spec({"name": "b", "cases": [{**raw, "name": f"b{size}_{i}"}]}).cases[0]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--options", action="store_true", help="also table 2 (slow: IPOPT and Bernstein solves)")
    args = ap.parse_args()
    print("| case | T [s] | max relative change over perturbed paths | certified on every draw |")
    print("|---|---|---|---|")
    for name, c in bundled_jerk_cases() + bench_cases():
        base = optitraj.solve(c)
        rs = [optitraj.solve(perturbed_path(c, s)) for s in range(1, args.seeds + 1)]
        dev = max(abs((r.duration_s or np.nan) - base.duration_s) / base.duration_s for r in rs)
        print(f"| {name} | {base.duration_s:.6f} | {dev:.1e} | {all(r.certified for r in rs + [base])} |", flush=True)
    if not args.options:
        return
    print("\n| case | " + " | ".join(OPTIONS) + " |")
    print("|---|" + "---|" * len(OPTIONS))
    for name, c in bundled_jerk_cases():
        cells = []
        for kw in OPTIONS.values():
            t0 = time.perf_counter()
            r = optitraj.solve(c.model_copy(update=kw))
            T = "-" if r.duration_s is None else f"{r.duration_s:.5f} s"
            cells.append(f"{r.status.value}, {T}, {'certified' if r.certified else 'NOT certified'}, "
                         f"{time.perf_counter() - t0:.1f} s")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
