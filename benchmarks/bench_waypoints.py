"""Waypoint minimum-time planner (``waypoints_ipopt``) vs TOPP-RA and chained Ruckig, one process.

Usage: .venv/bin/python benchmarks/bench_waypoints.py [--quick] [--sizes 5 10 20 50] [--per-size 4]

Problems: the bench suite's random 7-joint family (:func:`optitraj.bench.suite.gen_waypoints`,
seeded per size), W waypoints. Each problem is run twice, as two separate problems:

- at rest at both ends;
- with a moving start (a nonzero start velocity and acceleration).

On each, TOPP-RA is the ``toppra_path`` baseline (``optitraj.baselines.waypoint_baselines``:
its cubic spline through the same waypoints, chord-length parameter, the same v/a limits) on
THAT problem: at rest, or with the same start velocity (the spline's start tangent along it;
the start acceleration cannot be imposed on TOPP-RA and is left out, its certificate shows it).
Durations are "vs TOPP-RA on its spline path through the same waypoints (our geometry between
waypoints is free)". TOPP-RA's time is its own computation (``solver_stats["compute_s"]``:
``TOPPRA(...)`` + ``compute_trajectory``), best of 3; ours is the planner's ``plan`` (warm
start, IPOPT; the first problem of a structure also builds the program: "cold", the others
only set parameters: "warm"). Chained rest-to-rest Ruckig (at rest only): its duration.

Prints one row per (W, start): median planner-time ratio to TOPP-RA's compute (cold, warm),
median and max duration ratio to TOPP-RA on the same problem, max ratio to chained Ruckig,
certified %, median IPOPT iterations, the bounds used. Wall times on a shared machine are
noisy; the ratios are taken per problem in the same process.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import optitraj as ot
from optitraj.bench.suite import gen_waypoints


def toppra_time(case, repeats: int = 3) -> dict:
    """TOPP-RA (the ``toppra_path`` baseline) on ``case``: best own compute time, duration,
    certified."""
    best, r = np.inf, None
    for _ in range(repeats):
        r = ot.solve(case, "toppra_path")
        best = min(best, r.solver_stats.get("compute_s", np.inf))
    return {"compute_s": float(best), "duration": r.duration_s or np.nan, "certified": r.certified,
            "status": r.status.value}


def case_of(raw: dict, **extra):
    return ot.parse_spec({"name": "bench", "cases": [{**raw, **extra}]}).cases[0]


def moving_start(raw: dict, rng: np.random.Generator) -> dict:
    """Start moving toward the second waypoint at 30 % of the velocity limit, with an
    acceleration of up to 20 % of its limit (feasible: far from the position limits)."""
    q = np.asarray(raw["positions"])
    v = np.asarray(raw["limits"]["velocity"])
    a = np.asarray(raw["limits"]["acceleration"])
    return {"start_velocity": (0.3 * v * np.sign(q[1] - q[0])).round(4).tolist(),
            "start_acceleration": (0.2 * a * rng.uniform(-1, 1, a.size)).round(4).tolist()}


def run_ours(planner, case) -> dict:
    t, c = time.perf_counter(), time.process_time()
    out = planner.plan(case)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    cert = out.trajectory is not None and ot.verify(out.trajectory, out.limits, conditions=out.conditions,
                                                     continuity_order=out.continuity_order).certified
    return {"wall": wall, "cpu": cpu, "status": out.status.value, "certified": bool(cert),
            "duration": out.trajectory.duration if out.trajectory is not None else np.nan,
            "iterations": int(out.metrics.get("ipopt_iterations", -1)), "bounds": out.metrics.get("bounds", "?"),
            "build_s": float(out.metrics.get("build_s", 0.0))}


START = ("rest", "moving")


def bench_size(W: int, per_size: int, seed: int, joints: int = 7, options: dict | None = None) -> dict:
    from optitraj.methods.waypoints import bernstein as wb
    from optitraj.methods.waypoints.ipopt import WaypointsIpopt

    rng = np.random.default_rng([seed, W])
    planner = WaypointsIpopt()
    for key in [k for k in wb._CACHE if k[1] == W - 1]:
        del wb._CACHE[key]  # cold: the first problem of this structure builds the program
    rows = []
    for i in range(per_size):
        raw = {**gen_waypoints(W, rng, joints), "name": f"w{W}_{i}"}
        mov = moving_start(raw, rng)
        opts = options or {}
        ruck = ot.solve(case_of(raw), "ruckig_chain")
        row = {"ruckig_duration": ruck.duration_s}
        for start, extra in (("rest", {}), ("moving", mov)):
            topp_extra = {"start_velocity": mov["start_velocity"]} if start == "moving" else {}
            row[start] = {"ours": run_ours(planner, case_of(raw, **extra, **opts)),
                          "toppra": toppra_time(case_of(raw, **topp_extra))}
            o, t = row[start]["ours"], row[start]["toppra"]
            print(f"  W={W} #{i} {start}: TOPP-RA {t['compute_s'] * 1e3:.1f} ms; ours {o['wall']:.2f} s "
                  f"({o['iterations']} it, {o['bounds']}, certified {o['certified']}); duration "
                  f"x{o['duration'] / t['duration']:.3f} TOPP-RA", flush=True)
        rows.append(row)
    return {"W": W, "rows": rows}


def summarize(res: dict, start: str) -> dict:
    """One row: the ``start`` problems of one W, each against TOPP-RA on that same problem."""
    rows = res["rows"]
    tt = np.array([r[start]["toppra"]["compute_s"] for r in rows])
    wall = np.array([r[start]["ours"]["wall"] for r in rows])
    dur = np.array([r[start]["ours"]["duration"] / r[start]["toppra"]["duration"] for r in rows])
    runs = [r[start]["ours"] for r in rows]
    cold = start == "rest"  # the rest problems run first: the first builds the program
    warm = wall[1:] / tt[1:] if cold else wall / tt
    out = {"W": res["W"], "start": start, "n": len(rows), "toppra_ms": float(np.median(tt) * 1e3),
           "cold_ratio": float(wall[0] / tt[0]) if cold else None,
           "warm_ratio": float(np.median(warm)) if warm.size else None,
           "dur_ratio_med": float(np.median(dur)), "dur_ratio_max": float(np.max(dur)),
           "toppra_certified_pct": 100.0 * float(np.mean([r[start]["toppra"]["certified"] for r in rows])),
           "certified_pct": 100.0 * float(np.mean([u["certified"] for u in runs])),
           "iters_med": float(np.median([u["iterations"] for u in runs])),
           "bounds": sorted({u["bounds"] for u in runs})}
    if start == "rest":
        out["ruckig_ratio_max"] = float(np.max([r["rest"]["ours"]["duration"] / r["ruckig_duration"]
                                                for r in rows]))
    return out


def _x(v, fmt: str) -> str:
    return "–" if v is None else format(v, fmt) + "x"


def print_table(summ: list[dict]) -> None:
    print("\nduration vs TOPP-RA on its spline path through the same waypoints (our geometry "
          "between waypoints is free); times: ours plan() / TOPP-RA's own compute_s")
    print("\n| W | start | problems | TOPP-RA compute ms | cold x TOPP-RA | warm x TOPP-RA (median) "
          "| duration x TOPP-RA (median / max) | max x chained Ruckig | certified ours / TOPP-RA "
          "| IPOPT it (median) | bounds used |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in summ:
        print(f"| {s['W']} | {s['start']} | {s['n']} | {s['toppra_ms']:.1f} | {_x(s['cold_ratio'], '.0f')} | "
              f"{_x(s['warm_ratio'], '.1f')} | {s['dur_ratio_med']:.3f} / {s['dur_ratio_max']:.3f} | "
              f"{_x(s.get('ruckig_ratio_max'), '.3f')} | {s['certified_pct']:.0f} % / "
              f"{s['toppra_certified_pct']:.0f} % | {s['iters_med']:.0f} | {', '.join(s['bounds'])} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="W = 5 and 8, 2 problems each (well under a minute)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 20, 50])
    ap.add_argument("--per-size", type=int, default=4)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", help="write the raw rows and the summary here")
    ap.add_argument("--accuracy", choices=["fast", "tight"], help="the case's accuracy (default: the planner's)")
    ap.add_argument("--subdivisions", type=int, help="the case's subdivisions (default: the planner's)")
    a = ap.parse_args()
    sizes, per = ([5, 8], 2) if a.quick else (a.sizes, a.per_size)
    t0 = time.perf_counter()
    opts = {k: v for k, v in (("accuracy", a.accuracy), ("subdivisions", a.subdivisions)) if v is not None}
    results = [bench_size(W, per, a.seed, options=opts) for W in sizes]
    summ = [summarize(r, start) for r in results for start in START]
    print_table(summ)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summ, "results": results}, f, indent=1, default=float)


if __name__ == "__main__":
    main()
