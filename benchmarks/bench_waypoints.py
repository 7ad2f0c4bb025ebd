"""Waypoint minimum-time planner (``waypoints_ipopt``) vs TOPP-RA and chained Ruckig, one process.

Usage: .venv/bin/python benchmarks/bench_waypoints.py [--quick] [--sizes 20 50 100] [--per-size 4] [--ipopt]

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
``TOPPRA(...)`` + ``compute_trajectory``), best of 3. Ours is measured on two clocks:

- planner: ``solver_stats["compute_s"]`` of ``ot.solve`` (the planner's whole ``plan``: warm
  start, IPOPT, LP polish, its own exact check);
- end to end: wall time around ``ot.solve`` from outside (spec object in, certified
  ``SolveResult`` out: planner, independent verification, metrics).

Cold = the first problem of a size (the program is built: the cache of that structure is
cleared first), warm = the others (same structure, new data). Chained rest-to-rest Ruckig (at
rest only): its duration.

Prints one row per (W, start): TOPP-RA's compute, ours planner and end to end (median, warm)
and their ratios to TOPP-RA's compute on the same problem, cold end to end and cold / warm,
median and max duration ratio to TOPP-RA, max ratio to chained Ruckig, certified %, median
iterations (of the interior point or IPOPT, whichever answered; end to end CPU: process time
around ot.solve), the solver step that answered (and whether a fallback ran). Wall times on a
shared machine are noisy; the ratios are taken per problem in the same process.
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


def run_ours(case) -> dict:
    """``ot.solve`` on ``case``, timed from outside (end to end) and by its planner clock."""
    t, c = time.perf_counter(), time.process_time()
    r = ot.solve(case)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    fb = r.solver_stats.get("fallback") or []
    return {"wall": wall, "cpu": cpu, "planner": float(r.solver_stats.get("compute_s", np.nan)),
            "status": r.status.value, "certified": bool(r.certified),
            "duration": r.duration_s or np.nan, "iterations": int(r.metrics.get("ipopt_iterations", -1)),
            "bounds": str(r.metrics.get("bounds", "?")), "fallback": len(fb) > 0,
            "build_s": float(r.metrics.get("build_s", 0.0))}


START = ("rest", "moving")


def bench_size(W: int, per_size: int, seed: int, joints: int = 7, options: dict | None = None) -> dict:
    from optitraj.methods.waypoints import bernstein as wb

    rng = np.random.default_rng([seed, W])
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
            row[start] = {"ours": run_ours(case_of(raw, **extra, **opts)),
                          "toppra": toppra_time(case_of(raw, **topp_extra))}
            o, t = row[start]["ours"], row[start]["toppra"]
            print(f"  W={W} #{i} {start}: TOPP-RA {t['compute_s'] * 1e3:.1f} ms; ours {o['planner']:.3f} s planner, "
                  f"{o['wall']:.3f} s end to end "
                  f"({o['iterations']} it, {o['bounds']}, certified {o['certified']}); duration "
                  f"x{o['duration'] / t['duration']:.3f} TOPP-RA", flush=True)
        rows.append(row)
    return {"W": W, "rows": rows}


def summarize(res: dict, start: str) -> dict:
    """One row: the ``start`` problems of one W, each against TOPP-RA on that same problem."""
    rows = res["rows"]
    tt = np.array([r[start]["toppra"]["compute_s"] for r in rows])
    runs = [r[start]["ours"] for r in rows]
    wall = np.array([u["wall"] for u in runs])
    plan = np.array([u["planner"] for u in runs])
    dur = np.array([u["duration"] / r[start]["toppra"]["duration"] for u, r in zip(runs, rows)])
    cold = start == "rest"  # the rest problems run first: the first builds the program
    w = slice(1, None) if cold and len(rows) > 1 else slice(None)
    out = {"W": res["W"], "start": start, "n": len(rows), "toppra_ms": float(np.median(tt) * 1e3),
           "planner_ms": float(np.median(plan[w]) * 1e3), "e2e_ms": float(np.median(wall[w]) * 1e3),
           "planner_ratio": float(np.median(plan[w] / tt[w])), "e2e_ratio": float(np.median(wall[w] / tt[w])),
           "cpu_ms": float(np.median([u["cpu"] for u in runs][w]) * 1e3),
           "cold_ms": float(wall[0] * 1e3) if cold else None,
           "cold_over_warm": float(wall[0] / np.median(wall[w])) if cold else None,
           # Why nan-aware: TOPP-RA returns no motion on some short moving-start problems
           "dur_ratio_med": float(np.nanmedian(dur)) if np.isfinite(dur).any() else np.nan,
           "dur_ratio_max": float(np.nanmax(dur)) if np.isfinite(dur).any() else np.nan,
           "toppra_none": int(np.sum(~np.isfinite(dur))),
           "toppra_certified_pct": 100.0 * float(np.mean([r[start]["toppra"]["certified"] for r in rows])),
           "certified_pct": 100.0 * float(np.mean([u["certified"] for u in runs])),
           "iters_med": float(np.median([u["iterations"] for u in runs])),
           "fallbacks": int(sum(u["fallback"] for u in runs)),
           "bounds": sorted({u["bounds"] for u in runs})}
    if start == "rest":
        out["ruckig_ratio_max"] = float(np.max([r["rest"]["ours"]["duration"] / r["ruckig_duration"]
                                                for r in rows]))
    return out


def _x(v, fmt: str) -> str:
    return "–" if v is None else format(v, fmt) + "x"


def print_table(summ: list[dict]) -> None:
    print("\nduration vs TOPP-RA on its spline path through the same waypoints (our geometry between "
          "waypoints is free); ratios: ours / TOPP-RA's own compute_s on the same problem, median over "
          "the warm problems; cold: the first problem of a size, end to end")
    print("\n| W | start | problems | TOPP-RA ms | planner ms (x) | end to end ms (x) | end to end CPU ms "
          "| cold ms (/ warm) | duration x TOPP-RA (median / max) | max x chained Ruckig "
          "| certified ours / TOPP-RA | iterations | fallbacks | answered by |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in summ:
        cold = "–" if s["cold_ms"] is None else f"{s['cold_ms']:.0f} ({s['cold_over_warm']:.1f}x)"
        none = f" ({s['toppra_none']} without a TOPP-RA motion)" if s["toppra_none"] else ""
        print(f"| {s['W']} | {s['start']} | {s['n']} | {s['toppra_ms']:.1f} | {s['planner_ms']:.0f} "
              f"({s['planner_ratio']:.1f}x) | {s['e2e_ms']:.0f} ({s['e2e_ratio']:.1f}x) | {s['cpu_ms']:.0f} | {cold} | "
              f"{s['dur_ratio_med']:.3f} / {s['dur_ratio_max']:.3f} | {_x(s.get('ruckig_ratio_max'), '.3f')} | "
              f"{s['certified_pct']:.0f} % / {s['toppra_certified_pct']:.0f} %{none} | {s['iters_med']:.0f} | "
              f"{s['fallbacks']} | {', '.join(s['bounds'])} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="W = 5 and 10, 2 problems each (well under a minute)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[20, 50, 100])
    ap.add_argument("--per-size", type=int, default=4)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", help="write the raw rows and the summary here")
    ap.add_argument("--accuracy", choices=["fast", "tight"], help="the case's accuracy (default: the planner's)")
    ap.add_argument("--subdivisions", type=int, help="the case's subdivisions (default: the planner's)")
    ap.add_argument("--ipopt", action="store_true",
                    help="solve with IPOPT instead of the banded interior point (the default before issue 29's "
                         "third round): solver_options with IPOPT's own kept value select it")
    a = ap.parse_args()
    sizes, per = ([5, 10], 2) if a.quick else (a.sizes, a.per_size)
    t0 = time.perf_counter()
    opts = {k: v for k, v in (("accuracy", a.accuracy), ("subdivisions", a.subdivisions)) if v is not None}
    if a.ipopt:
        opts["solver_options"] = {"mumps_pivot_order": 0}
    results = [bench_size(W, per, a.seed, options=opts) for W in sizes]
    summ = [summarize(r, start) for r in results for start in START]
    print_table(summ)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summ, "results": results}, f, indent=1, default=float)


if __name__ == "__main__":
    main()
