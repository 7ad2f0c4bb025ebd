"""Issue 17: time-optimal path following vs TOPP-RA on the SAME path, in one process.

For random 7-joint spline paths through 10/20/50 waypoints (the ``path_7dof`` generator of the
bench suite), prints per size:

* duration ratio of ``path_topp`` without a jerk limit vs TOPP-RA (``toppra_path_min_time``:
  same SplineInterpolator path, same v/a limits, toppra's default grid) -- target 0.98-1.03;
* certified %: every result goes through ``optitraj.solve``'s exact check (TOPP-RA's too);
* duration cost of the jerk limit: jerk-limited ``path_topp`` vs TOPP-RA and vs our no-jerk law;
* median solve-time ratio vs TOPP-RA's own computation (``compute_trajectory``, without the
  exact conversion we add) -- target <= 10x; the jerk-limited solve separately (median and
  max: the first path of a size also builds the NLP), its NLP iterations over all rounds and
  how many paths needed the IPOPT fallback.

Usage: ``.venv/bin/python benchmarks/bench_path.py [--quick] [--sizes 10 20 50] [--per-size 3]
[--jerk-constraints collocation|bernstein] [--jerk-resolves N]``
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

import optitraj
from optitraj.bench.suite import gen_path
from optitraj.spec.loader import parse_spec


def _case(raw: dict, name: str):
    return parse_spec({"name": "bench", "cases": [{**raw, "name": name}]}).cases[0]


def run(sizes: list[int], per_size: int, jerk: bool, seed: int = 17,
        jerk_constraints: str = "collocation", jerk_resolves: int | None = None) -> list[dict]:
    rng = np.random.default_rng(seed)
    rows = []
    for size in sizes:
        for i in range(per_size):
            raw = gen_path(size, rng, 7, jerk=True)
            lim_j = raw["limits"]
            plain = {**raw, "limits": {k: v for k, v in lim_j.items() if k != "jerk"}}
            c0 = _case(plain, f"p{size}_{i}")
            extra = {} if jerk_resolves is None else {"jerk_resolves": jerk_resolves}
            cj = _case({**raw, "jerk_constraints": jerk_constraints, **extra}, f"p{size}_{i}_jerk")
            tb = optitraj.solve(c0, "toppra_path_min_time")
            r0 = optitraj.solve(c0, "path_topp")
            rec = {"size": size, "toppra_s": tb.solver_stats["compute_s"], "toppra_T": tb.duration_s,
                   "toppra_cert": tb.certified, "toppra_worst": tb.verification.worst_ratio,
                   "ours_s": r0.solve_time_s, "ours_T": r0.duration_s, "ours_cert": r0.certified}
            if jerk:
                rj = optitraj.solve(cj, "path_topp")
                st = rj.solver_stats or {}
                rec.update(jerk_s=rj.solve_time_s, jerk_T=rj.duration_s, jerk_cert=rj.certified,
                           jerk_stretch=rj.metrics.get("time_stretch"), jerk_status=rj.status.value,
                           jerk_iters=st.get("ipopt_iterations"), jerk_rounds=st.get("jerk_rounds"),
                           jerk_fallback=bool(st.get("nlp_fallback")))
            rows.append(rec)
            print(f"  {size:3d} waypoints #{i}: TOPP-RA {rec['toppra_T']:.4f} s "
                  f"(worst ratio {rec['toppra_worst']:.4f}), ours {rec['ours_T']:.4f} s, "
                  + (f"jerk {rec['jerk_T']:.4f} s [{rec['jerk_status']}]; solve TOPP-RA {rec['toppra_s']:.3f} s, "
                     f"jerk {rec['jerk_s']:.3f} s" if jerk and rec["jerk_T"] else ""),
                  flush=True)
    return rows


def report(rows: list[dict], jerk: bool) -> None:
    print("\nsize | T ours/TOPP-RA (no jerk) | certified ours / TOPP-RA | solve ours/TOPP-RA (median)"
          + (" | T jerk/TOPP-RA | T jerk/ours no-jerk | jerk certified | solve jerk/TOPP-RA (median, max)"
             " | NLP iterations (median) | IPOPT fallbacks" if jerk else ""))
    for size in sorted({r["size"] for r in rows}):
        rs = [r for r in rows if r["size"] == size]
        ratio = [r["ours_T"] / r["toppra_T"] for r in rs]
        speed = statistics.median(r["ours_s"] / r["toppra_s"] for r in rs)
        line = (f"{size:4d} | {min(ratio):.4f}-{max(ratio):.4f} (median {statistics.median(ratio):.4f}) | "
                f"{100 * np.mean([r['ours_cert'] for r in rs]):.0f} % / "
                f"{100 * np.mean([r['toppra_cert'] for r in rs]):.0f} % | {speed:.2f}x")
        if jerk:
            ok = [r for r in rs if r.get("jerk_T")]
            if ok:
                line += (f" | {statistics.median(r['jerk_T'] / r['toppra_T'] for r in ok):.4f}"
                         f" | {statistics.median(r['jerk_T'] / r['ours_T'] for r in ok):.4f}"
                         f" | {100 * np.mean([r['jerk_cert'] for r in rs]):.0f} %"
                         f" | {statistics.median(r['jerk_s'] / r['toppra_s'] for r in ok):.1f}x,"
                         f" {max(r['jerk_s'] / r['toppra_s'] for r in ok):.1f}x"
                         f" | {statistics.median(r['jerk_iters'] or 0 for r in ok):.0f}"
                         f" | {sum(r['jerk_fallback'] for r in ok)}/{len(ok)}")
            else:
                line += " | no jerk-limited result"
        print(line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 and 20 waypoints, 1 path each")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 50])
    ap.add_argument("--per-size", type=int, default=3)
    ap.add_argument("--no-jerk", action="store_true", help="skip the jerk-limited solves (slow)")
    ap.add_argument("--jerk-constraints", choices=["collocation", "bernstein"], default="collocation",
                    help="how the jerk-limited NLP states the limits (the case field of that name)")
    ap.add_argument("--jerk-resolves", type=int, default=None, choices=range(11), metavar="0..10",
                    help="the case field jerk_resolves (default: the case default, 1 at rest): 0 = "
                    "the first NLP solve, then only the exact slow-down (faster, longer laws)")
    a = ap.parse_args()
    sizes, per = ([10, 20], 1) if a.quick else (a.sizes, a.per_size)
    optitraj.solve(_case(gen_path(4, np.random.default_rng(0), 7), "warm"), "path_topp")  # imports
    print(f"jerk-limited NLP: jerk_constraints = {a.jerk_constraints}, jerk_resolves = "
          f"{'case default' if a.jerk_resolves is None else a.jerk_resolves}")
    rows = run(sizes, per, not a.no_jerk, jerk_constraints=a.jerk_constraints,
               jerk_resolves=a.jerk_resolves)
    report(rows, not a.no_jerk)


if __name__ == "__main__":
    main()
