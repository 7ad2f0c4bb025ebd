"""Issues 17 and 28: time-optimal path following vs TOPP-RA and COPP on the SAME path, in one process.

For random 7-joint spline paths (the ``path_7dof`` generator of the bench suite), the no-jerk
table (issue 28, item 5) prints per size (default 10, 20, 40 waypoints), medians over the
paths of each tool's best of ``--repeats`` runs after a warm-up:

* TOPP-RA's own computation (``toppra_path_min_time``, ``solver_stats["compute_s"]``) and
  COPP TOPP2-RA's (``copp_path_min_time``, its Rust calls only), on the same path and grid;
* ours (``path_topp`` without a jerk limit): the planner (``solver_stats["compute_s"]``: the
  compiled reachability pass, the exact composition, the exact peaks of the back-off
  decision) and end to end (``optitraj.solve`` timed from outside: planner, exact
  certificate, metrics);
* the ratios to COPP (issue 28's targets: end to end <= 10x, planner <= 2x), durations vs
  TOPP-RA, certified share of each tool.

``--jerk --old-jerk-rows`` adds issue 17's jerk-limited rows (``path_topp`` with the jerk limit:
duration vs TOPP-RA and vs our no-jerk law, certified %, solve time vs TOPP-RA, NLP iterations,
fallbacks).

Usage: ``.venv/bin/python benchmarks/bench_path.py [--quick] [--sizes 10 20 40] [--per-size 3]
[--repeats 3] [--jerk] [--jerk-constraints collocation|bernstein] [--jerk-resolves N]
[--jerk-solver ipm|fatrop|ipopt] [--no-jerk-table] [--old-jerk-rows]``

``--jerk`` also prints issue 28's jerk table (:func:`run_jerk`): COPP TOPP3-SOCP with a station
before each knot and on the plain grid (``copp_path_jerk``, ``copp_path_jerk_plain``; their own
calls, best of ``--repeats`` after a warm-up; T stretched to their sampled limits), ours end to
end (``optitraj.solve``, wall and process CPU time, best of ``--repeats``) and its FIRST call of
the size (the first path of each size, before any other jerk solve of that size), durations and
certified share.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import optitraj
from optitraj.bench.suite import gen_path
from optitraj.errors import SpecError
from optitraj.spec.loader import parse_spec


def _case(raw: dict, name: str):
    return parse_spec({"name": "bench", "cases": [{**raw, "name": name}]}).cases[0]


def _best(case, planner: str, repeats: int):
    """Best of ``repeats`` runs: (result of the fastest, its compute_s, end-to-end seconds)."""
    best = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = optitraj.solve(case, planner)
        e2e = time.perf_counter() - t0
        if best is None or e2e < best[2]:
            best = (r, r.solver_stats.get("compute_s"), e2e)
    return best


def _valid_path(size: int, rng, jerk: bool = False) -> dict:
    """``gen_path``'s next draw that is a valid case. Why: a long random walk clipped at the
    position limits can repeat a waypoint (the loader refuses it); such a draw is drawn again
    (said on stdout), so the draws before it, and every draw at 10-40 waypoints, are as before."""
    for _ in range(50):
        raw = gen_path(size, rng, 7, jerk=jerk)
        try:
            _case(raw, "check")
            return raw
        except SpecError as e:
            print(f"  ({size} waypoints: a draw refused by the loader, drawn again: {e.issues[0]})")
    raise RuntimeError(f"no valid {size}-waypoint path in 50 draws")


def run_no_jerk(sizes: list[int], per_size: int, repeats: int, seed: int = 28) -> list[dict]:
    """Issue 28's no-jerk rows: TOPP-RA, COPP TOPP2-RA and ours on the same paths."""
    rng = np.random.default_rng(seed)
    rows = []
    for size in sizes:
        for i in range(per_size):
            raw = _valid_path(size, rng)
            c0 = _case(raw, f"p{size}_{i}")
            rec = {"size": size}
            for key, name in (("toppra", "toppra_path_min_time"), ("copp", "copp_path_min_time"),
                              ("ours", "path_topp")):
                optitraj.solve(c0, name)  # warm-up: first-call costs are reported apart
                r, cs, e2e = _best(c0, name, repeats)
                rec.update({f"{key}_s": cs, f"{key}_e2e": e2e, f"{key}_T": r.duration_s,
                            f"{key}_cert": r.certified})
            rows.append(rec)
            print(f"  {size:3d} waypoints #{i}: TOPP-RA {1e3 * rec['toppra_s']:.2f} ms, COPP "
                  f"{1e3 * rec['copp_s']:.2f} ms, ours {1e3 * rec['ours_s']:.2f} / "
                  f"{1e3 * rec['ours_e2e']:.2f} ms; T ours/TOPP-RA "
                  f"{rec['ours_T'] / rec['toppra_T']:.6f}", flush=True)
    return rows


def report_no_jerk(rows: list[dict]) -> None:
    med = statistics.median
    print("\nno jerk (medians; ms) | TOPP-RA | COPP TOPP2-RA | ours planner | ours end to end | "
          "planner / COPP | end to end / COPP | T ours / TOPP-RA | T COPP / TOPP-RA | "
          "certified ours / TOPP-RA / COPP")
    for size in sorted({r["size"] for r in rows}):
        rs = [r for r in rows if r["size"] == size]
        m = {k: med(r[k] for r in rs) for k in ("toppra_s", "copp_s", "ours_s", "ours_e2e")}
        tr = [r["ours_T"] / r["toppra_T"] for r in rs]
        tc = med(r["copp_T"] / r["toppra_T"] for r in rs)
        cert = " / ".join(f"{100 * np.mean([r[f'{k}_cert'] for r in rs]):.0f} %"
                          for k in ("ours", "toppra", "copp"))
        print(f"{size:4d} waypoints | {1e3 * m['toppra_s']:.2f} | {1e3 * m['copp_s']:.2f} | "
              f"{1e3 * m['ours_s']:.2f} | {1e3 * m['ours_e2e']:.2f} | "
              f"{med(r['ours_s'] / r['copp_s'] for r in rs):.2f}x | "
              f"{med(r['ours_e2e'] / r['copp_s'] for r in rs):.2f}x | "
              f"{min(tr):.6f}-{max(tr):.6f} | {tc:.6f} | {cert}")


def run(sizes: list[int], per_size: int, jerk: bool, seed: int = 17,
        jerk_constraints: str = "collocation", jerk_resolves: int | None = None) -> list[dict]:
    rng = np.random.default_rng(seed)
    rows = []
    for size in sizes:
        for i in range(per_size):
            raw = _valid_path(size, rng, jerk=True)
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


def _stretch(r) -> float:
    """The slow-down that brings a law to its limits (sampled ratios for COPP's laws)."""
    if r.verification is None or r.duration_s is None:  # no law (the tool failed)
        return float("nan")
    rt = r.verification.ratios
    lam = max([1.0] + [float(np.max(rt[k])) ** (1.0 / q) for q, k in
                       ((1, "velocity"), (2, "acceleration"), (3, "jerk")) if k in rt])
    return lam


def run_jerk(sizes: list[int], per_size: int, repeats: int, seed: int = 17,
             solver: str | None = None) -> list[dict]:
    """Issue 28's jerk rows: COPP TOPP3 (knot stations; plain grid) and ours on the same paths."""
    rng = np.random.default_rng(seed)
    pick = {} if solver is None else {"jerk_nlp_solver": solver}
    # process-wide first costs (imports, compiled kernels) on a size of its own, not the first row's
    optitraj.solve(_case({**gen_path(4, np.random.default_rng(0), 7, jerk=True), **pick}, "warm"), "path_topp")
    rows = []
    for size in sizes:
        for i in range(per_size):
            raw = _valid_path(size, rng, jerk=True)
            cj = _case({**raw, **pick},
                       f"p{size}_{i}_jerk")
            rec = {"size": size, "first": i == 0}
            w0, c0 = time.perf_counter(), time.process_time()
            r = optitraj.solve(cj, "path_topp")
            rec.update(cold_e2e=time.perf_counter() - w0, cold_cpu=time.process_time() - c0)
            best = None
            for _ in range(repeats):
                w0, c0 = time.perf_counter(), time.process_time()
                r = optitraj.solve(cj, "path_topp")
                e2e, cpu = time.perf_counter() - w0, time.process_time() - c0
                if best is None or e2e < best[0]:
                    best = (e2e, cpu, r)
            st = best[2].solver_stats or {}
            rec.update(ours_e2e=best[0], ours_cpu=best[1], ours_T=best[2].duration_s,
                       ours_cert=best[2].certified, solver=st.get("nlp_solver"),
                       fallback=bool(st.get("nlp_fallback")), iters=st.get("ipopt_iterations"))
            for key, name in (("copp", "copp_path_jerk"), ("plain", "copp_path_jerk_plain")):
                optitraj.solve(cj, name)
                rc, cs, _ = _best(cj, name, repeats)
                rec.update({f"{key}_s": cs if rc.duration_s else float("nan"),
                            f"{key}_T": rc.duration_s or float("nan"), f"{key}_lam": _stretch(rc),
                            f"{key}_status": rc.status.value})
            rows.append(rec)
            print(f"  {size:3d} waypoints #{i}: COPP TOPP3 {1e3 * rec['copp_s']:.1f} ms (plain "
                  f"{1e3 * rec['plain_s']:.1f}), ours {1e3 * rec['ours_e2e']:.1f} ms wall / "
                  f"{1e3 * rec['ours_cpu']:.1f} ms CPU (first call {1e3 * rec['cold_e2e']:.1f} / "
                  f"{1e3 * rec['cold_cpu']:.1f}) [{rec['solver']}{', fallback' if rec['fallback'] else ''}"
                  f", {rec['iters']} it]; T ours / COPP stretched "
                  f"{rec['ours_T'] / (rec['copp_T'] * rec['copp_lam']):.4f}, certified {rec['ours_cert']}",
                  flush=True)
    return rows


def report_jerk(rows: list[dict]) -> None:
    def med(xs):  # over the paths where the tool gave a law (nan where it gave none)
        xs = np.asarray(list(xs), float)
        return float(np.median(xs[np.isfinite(xs)])) if np.isfinite(xs).any() else float("nan")

    def top(xs, fn=np.max):  # the largest (or smallest) where the tool gave a law, else nan
        xs = np.asarray(list(xs), float)
        return float(fn(xs[np.isfinite(xs)])) if np.isfinite(xs).any() else float("nan")

    print("\njerk (medians; ms) | COPP TOPP3 knot stations (lam) | COPP TOPP3 plain (lam) | ours end to "
          "end wall / CPU | ours / COPP knots (wall; CPU) | first call wall / CPU (x warm) | T ours / COPP "
          "knots stretched (min-max) | T ours / COPP plain stretched | certified | ours solver, fallbacks")
    for size in sorted({r["size"] for r in rows}):
        rs = [r for r in rows if r["size"] == size]
        f = [r for r in rs if r["first"]][0]
        tk = [r["ours_T"] / (r["copp_T"] * r["copp_lam"]) for r in rs]
        if any(not np.isfinite(r["copp_T"]) for r in rs):
            print(f"  ({size} waypoints: COPP TOPP3 gave no law on "
                  f"{sum(not np.isfinite(r['copp_T']) for r in rs)}/{len(rs)} paths: "
                  f"{sorted({r['copp_status'] for r in rs})})")
        tp = med(r["ours_T"] / (r["plain_T"] * r["plain_lam"]) for r in rs)
        solvers = sorted({str(r["solver"]) for r in rs})
        print(f"{size:4d} waypoints | {1e3 * med(r['copp_s'] for r in rs):.1f} "
              f"({top(r['copp_lam'] for r in rs):.4f}) | {1e3 * med(r['plain_s'] for r in rs):.1f} "
              f"({top(r['plain_lam'] for r in rs):.4f}) | {1e3 * med(r['ours_e2e'] for r in rs):.1f} / "
              f"{1e3 * med(r['ours_cpu'] for r in rs):.1f} | "
              f"{med(r['ours_e2e'] / r['copp_s'] for r in rs):.3f}x; "
              f"{med(r['ours_cpu'] / r['copp_s'] for r in rs):.3f}x | "
              f"{1e3 * f['cold_e2e']:.1f} / {1e3 * f['cold_cpu']:.1f} ({f['cold_e2e'] / f['ours_e2e']:.2f}x) | "
              f"{med(tk):.4f} ({top(tk, np.min):.4f}-{top(tk):.4f}) | {tp:.4f} | "
              f"{100 * np.mean([r['ours_cert'] for r in rs]):.0f} % | {'/'.join(solvers)}, "
              f"{sum(r['fallback'] for r in rs)}/{len(rs)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 and 20 waypoints, 1 path each")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 40])
    ap.add_argument("--per-size", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=3, help="runs per tool and path (best kept)")
    ap.add_argument("--jerk", action="store_true", help="also the jerk-limited rows (slow)")
    ap.add_argument("--jerk-constraints", choices=["collocation", "bernstein"], default="collocation",
                    help="how the jerk-limited NLP states the limits (the case field of that name)")
    ap.add_argument("--jerk-resolves", type=int, default=None, choices=range(11), metavar="0..10",
                    help="the case field jerk_resolves (default: the case default, 1 at rest): 0 = "
                    "the first NLP solve, then only the exact slow-down (faster, longer laws)")
    ap.add_argument("--jerk-solver", choices=["ipm", "fatrop", "ipopt"], default=None,
                    help="the case field jerk_nlp_solver (default: the case default)")
    ap.add_argument("--no-jerk-table", action="store_true", help="skip the no-jerk table")
    ap.add_argument("--old-jerk-rows", action="store_true", help="also issue 17's jerk rows")
    a = ap.parse_args()
    sizes, per = ([10, 20], 1) if a.quick else (a.sizes, a.per_size)
    optitraj.solve(_case(gen_path(4, np.random.default_rng(0), 7), "warm"), "path_topp")  # imports
    if not a.no_jerk_table:
        report_no_jerk(run_no_jerk(sizes, per, a.repeats))
    if a.jerk:
        print(f"\njerk-limited law (issue 28): jerk_nlp_solver = {a.jerk_solver or 'case default'}")
        report_jerk(run_jerk(sizes, per, a.repeats, solver=a.jerk_solver))
    if a.jerk and a.old_jerk_rows:
        print(f"\njerk-limited NLP: jerk_constraints = {a.jerk_constraints}, jerk_resolves = "
              f"{'case default' if a.jerk_resolves is None else a.jerk_resolves}")
        rows = run(sizes, per, True, jerk_constraints=a.jerk_constraints,
                   jerk_resolves=a.jerk_resolves)
        report(rows, True)


if __name__ == "__main__":
    main()
