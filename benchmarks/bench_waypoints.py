"""Waypoint minimum-time planner (``waypoints_ipopt``) vs TOPP-RA and chained Ruckig, one process.

Usage: .venv/bin/python benchmarks/bench_waypoints.py [--quick] [--sizes 5 10 20 50] [--per-size 4]

Problems: the bench suite's random 7-joint family (:func:`optitraj.bench.suite.gen_waypoints`,
seeded per size), W waypoints, rest at both ends. On each problem:

- TOPP-RA on the same path as the ``toppra_path`` baseline: ``SplineInterpolator`` through the
  waypoints with the accumulated chord length as parameter, joint velocity + acceleration
  constraints, constant-acceleration parametrizer, 101 grid points per segment. Timed: TOPP-RA's
  own computation (path, instance, ``compute_trajectory``), best of 3.
- chained rest-to-rest Ruckig (``ruckig_chain``): its duration, for the "never longer" check.
- ours (``waypoints_ipopt``, default ``bounds: bernstein``): the same path and v/a limits plus the
  jerk and position limits; once at rest (duration ratios), once with a nonzero start velocity
  and acceleration (the case TOPP-RA cannot take). Timed: the planner's ``plan`` (warm start,
  IPOPT, the exact certificate; the first problem of a structure also builds the program:
  "cold"; the others only set parameters: "warm").

Prints, by W: median solve-time ratio to TOPP-RA (cold, warm at rest, warm moving start), median
and max duration ratio to TOPP-RA, max ratio to chained Ruckig, certified %, median IPOPT
iterations, and which bound of the fallback chain answered. Wall times on a shared machine are
noisy; the ratios are taken per problem in the same process.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import optitraj as ot
from optitraj.bench.suite import gen_waypoints


def toppra_time(q: np.ndarray, vmax: np.ndarray, amax: np.ndarray, repeats: int = 3) -> tuple[float, float, float]:
    """(best wall time of TOPP-RA's own computation, duration, best CPU time) on the baseline's path."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    best, dur, best_cpu = np.inf, np.nan, np.inf
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        ss = chord / chord[-1]
        path = ta.SplineInterpolator(ss, q)
        grid = np.unique(np.concatenate([np.linspace(a, b, 101) for a, b in zip(ss[:-1], ss[1:])]))
        inst = algo.TOPPRA([constraint.JointVelocityConstraint(np.stack([-vmax, vmax], 1)),
                            constraint.JointAccelerationConstraint(np.stack([-amax, amax], 1))], path,
                           gridpoints=grid, parametrizer="ParametrizeConstAccel")
        out = inst.compute_trajectory(0.0, 0.0)
        best = min(best, time.perf_counter() - t)
        best_cpu = min(best_cpu, time.process_time() - c)
        dur = out.duration if out is not None else np.nan
    return best, float(dur), best_cpu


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
        q = np.asarray(raw["positions"], float)
        lim = raw["limits"]
        t_topp, d_topp, c_topp = toppra_time(q, np.asarray(lim["velocity"]), np.asarray(lim["acceleration"]))
        ruck = ot.solve(case_of(raw), "ruckig_chain")
        opts = options or {}
        rest = run_ours(planner, case_of(raw, **opts))
        mov = run_ours(planner, case_of(raw, **moving_start(raw, rng), **opts))
        rows.append({"toppra_s": t_topp, "toppra_cpu_s": c_topp, "toppra_duration": d_topp,
                     "ruckig_duration": ruck.duration_s, "rest": rest, "moving": mov})
        print(f"  W={W} #{i}: toppra {t_topp * 1e3:.1f} ms; ours rest {rest['wall']:.2f} s "
              f"({rest['iterations']} it, {rest['bounds']}, certified {rest['certified']}), moving "
              f"{mov['wall']:.2f} s ({mov['iterations']} it, {mov['bounds']}, certified {mov['certified']}); "
              f"duration x{rest['duration'] / d_topp:.3f} TOPP-RA, x{rest['duration'] / ruck.duration_s:.3f} Ruckig",
              flush=True)
    return {"W": W, "rows": rows}


def summarize(res: dict) -> dict:
    rows = res["rows"]
    tt = np.array([r["toppra_s"] for r in rows])
    rest_w = np.array([r["rest"]["wall"] for r in rows])
    mov_w = np.array([r["moving"]["wall"] for r in rows])
    warm = np.concatenate([rest_w[1:] / tt[1:], mov_w / tt])
    tc = np.array([r["toppra_cpu_s"] for r in rows])
    warm_cpu = np.concatenate([np.array([r["rest"]["cpu"] for r in rows])[1:] / tc[1:],
                               np.array([r["moving"]["cpu"] for r in rows]) / tc])
    runs = [r[k] for r in rows for k in ("rest", "moving")]
    return {
        "W": res["W"], "n": len(rows),
        "toppra_ms": float(np.median(tt) * 1e3),
        "cold_s": float(rest_w[0]), "cold_ratio": float(rest_w[0] / tt[0]),
        "warm_s": float(np.median(np.concatenate([rest_w[1:], mov_w]))),
        "warm_ratio": float(np.median(warm)), "warm_cpu_ratio": float(np.median(warm_cpu)),
        "dur_ratio_med": float(np.median([r["rest"]["duration"] / r["toppra_duration"] for r in rows])),
        "dur_ratio_max": float(np.max([r["rest"]["duration"] / r["toppra_duration"] for r in rows])),
        "ruckig_ratio_max": float(np.max([r["rest"]["duration"] / r["ruckig_duration"] for r in rows])),
        "certified_pct": 100.0 * float(np.mean([u["certified"] for u in runs])),
        "iters_med": float(np.median([u["iterations"] for u in runs])),
        "bounds": sorted({u["bounds"] for u in runs}),
    }


def print_table(summ: list[dict]) -> None:
    print("\n| W | problems | TOPP-RA ms | cold s (x TOPP-RA) | warm s (x TOPP-RA, median) | warm CPU x TOPP-RA CPU "
          "| duration x TOPP-RA (median / max) | max x chained Ruckig | certified | IPOPT it (median) | bounds used |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in summ:
        print(f"| {s['W']} | {s['n']} | {s['toppra_ms']:.1f} | {s['cold_s']:.2f} ({s['cold_ratio']:.0f}x) | "
              f"{s['warm_s']:.2f} ({s['warm_ratio']:.1f}x) | {s['warm_cpu_ratio']:.1f}x | "
              f"{s['dur_ratio_med']:.3f} / {s['dur_ratio_max']:.3f} | "
              f"{s['ruckig_ratio_max']:.3f} | {s['certified_pct']:.0f} % | {s['iters_med']:.0f} | "
              f"{', '.join(s['bounds'])} |")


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
    summ = [summarize(r) for r in results]
    print_table(summ)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summ, "results": results}, f, indent=1, default=float)


if __name__ == "__main__":
    main()
