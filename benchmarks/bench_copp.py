"""COPP (copp-py) against TOPP-RA on the SAME path and grid, in one process.

For random 7-joint spline paths (``gen_path``: the bench suite's path generator) with a Franka
Panda's velocity limits, acceleration 6 and jerk 60 for every joint, prints per path:

* TOPP2 (no jerk): TOPP-RA's ``compute_s`` (``toppra_path_min_time``: ``TOPPRA(...)`` +
  ``compute_trajectory``, which includes proposing its grid) and COPP TOPP2-RA's
  ``compute_s`` (``copp_path_min_time``: COPP's constraint rows, solve and ``s -> t`` on the
  same grid, given to it; the grid's own cost, ``grid_s``, is shown apart), and the duration
  ratio COPP / TOPP-RA;
* TOPP3 (jerk): COPP's TOPP3-SOCP recipe on the plain grid (``copp_path_jerk_plain``) and with a
  station before each knot (``copp_path_jerk``): ``compute_s``, duration, and the certificate's
  worst jerk ratio (sampled, resolution 2 ms at most; > 1 means the limit is exceeded).

Timing: one warm-up solve per planner and path, then the best of ``--repeats`` (3).

Usage: ``.venv/bin/python benchmarks/bench_copp.py [--sizes 10 20 40] [--per-size 1]
[--repeats 3] [--seed 17]``

Measured (2 shared cores with other work running, load ~1; copp-py 0.2.3, toppra 0.6.x; best
of 3 after a warm-up; ms = ``compute_s``; jerk = the certificate's worst jerk/limit ratio)::

    seed 17, --per-size 1
    size | stations | TOPP-RA ms | COPP TOPP2-RA ms (grid ms) | T COPP/TOPP-RA | TOPP3 plain: ms, T s, jerk | TOPP3 knot stations: ms, T s, jerk
      10 |      339 |      9.08 |  0.43 (4.7) | 0.9999994 |  81.4, 5.3172, 1.0091 |  99.6, 5.3171, 1.0000
      20 |      749 |     19.22 |  0.81 (9.7) | 0.9999983 | 209.9, 10.6947, 1.0839 | 242.4, 10.6985, 1.0031
      40 |     1459 |     45.75 |  1.51 (27.7) | 0.9999952 | 461.3, 21.1638, 1.1049 | 513.2, 21.1680, 1.0024
    seed 5, --per-size 2
      10 |      393 |      9.94 |  0.42 (4.9) | 0.9999994 |  92.0, 5.9982, 1.0017 | 110.4, 5.9981, 1.0033
      10 |      354 |      9.19 |  0.45 (4.7) | 0.9999994 |  85.5, 5.3366, 1.0392 |  96.6, 5.3371, 1.0013
      20 |      693 |     21.88 |  0.76 (13.3) | 0.9999980 | 189.5, 10.4390, 1.1527 | 214.0, 10.4393, 1.0014
      20 |      771 |     19.60 |  0.78 (9.8) | 0.9999983 | 240.6, 11.3281, 1.3493 | 272.7, 11.3285, 1.0021
      40 |     1422 |     43.96 |  1.43 (26.8) | 0.9999941 | 489.2, 21.2233, 1.2539 | 528.8, 21.2306, 1.0309
      40 |     1475 |     38.10 |  1.50 (19.8) | 0.9999935 | 459.5, 21.2188, 1.1872 | 559.0, 21.2226, 1.0010

Reading: COPP TOPP2-RA is 21-30x faster than TOPP-RA's compute_s at equal duration (within
7e-6), but about half of TOPP-RA's time is its grid proposal, which COPP is handed (grid ms):
against TOPP-RA minus that, ~10-12x. TOPP3 on TOPP-RA's plain grid (no station on the knots)
exceeds the jerk limit by 0.2-35 %; the knot stations cost 8-22 % more time and bring it to
0.0-0.5 %, except one 40-waypoint path at 3.1 % (an interior point at t = 18.55 s, not a knot
end). The durations of the two TOPP3 variants differ by < 0.04 %.
"""

from __future__ import annotations

import argparse

import numpy as np

import optitraj
from optitraj.bench.suite import gen_path
from optitraj.spec.loader import parse_spec

PANDA_V = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]


def _case(raw: dict, name: str, jerk: bool):
    lim = {"velocity": PANDA_V, "acceleration": 6.0, **({"jerk": 60.0} if jerk else {})}
    return parse_spec({"name": "bench", "cases": [{**raw, "name": name, "limits": lim}]}).cases[0]


def best_of(case, planner: str, repeats: int):
    """One warm-up, then the result with the smallest ``compute_s`` of ``repeats`` solves."""
    optitraj.solve(case, planner)
    runs = [optitraj.solve(case, planner) for _ in range(repeats)]
    return min(runs, key=lambda r: r.solver_stats.get("compute_s", np.inf))


def jerk_ratio(r) -> float:
    return float(np.max(r.verification.ratios["jerk"])) if r.verification else float("nan")


def row(size: int, raw: dict, repeats: int) -> dict:
    c0, cj = _case(raw, f"p{size}", False), _case(raw, f"p{size}_jerk", True)
    tb = best_of(c0, "toppra_path_min_time", repeats)
    c2 = best_of(c0, "copp_path_min_time", repeats)
    plain = best_of(cj, "copp_path_jerk_plain", repeats)
    knot = best_of(cj, "copp_path_jerk", repeats)
    return {"size": size, "stations": c2.metrics["gridpoints"],
            "toppra_ms": 1e3 * tb.solver_stats["compute_s"],
            "copp2_ms": 1e3 * c2.solver_stats["compute_s"], "grid_ms": 1e3 * c2.solver_stats["grid_s"],
            "T_ratio": c2.duration_s / tb.duration_s,
            "plain": (1e3 * plain.solver_stats["compute_s"], plain.duration_s, jerk_ratio(plain)),
            "knot": (1e3 * knot.solver_stats["compute_s"], knot.duration_s, jerk_ratio(knot))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 40])
    ap.add_argument("--per-size", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=17)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    print("size | stations | TOPP-RA ms | COPP TOPP2-RA ms (grid ms) | T COPP/TOPP-RA | "
          "TOPP3 plain: ms, T s, jerk | TOPP3 knot stations: ms, T s, jerk")
    for size in args.sizes:
        for _ in range(args.per_size):
            r = row(size, gen_path(size, rng, 7), args.repeats)
            (pm, pt, pj), (km, kt, kj) = r["plain"], r["knot"]
            print(f"{size:4d} | {r['stations']:8d} | {r['toppra_ms']:9.2f} | {r['copp2_ms']:5.2f} "
                  f"({r['grid_ms']:.1f}) | {r['T_ratio']:.7f} | {pm:5.1f}, {pt:.4f}, {pj:.4f} | "
                  f"{km:5.1f}, {kt:.4f}, {kj:.4f}", flush=True)


if __name__ == "__main__":
    main()
