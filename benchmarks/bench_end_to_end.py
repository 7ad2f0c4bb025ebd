"""Issue 26: the certified answer end to end, beside the yardstick run in the same process.

Prints, each as a ratio to a yardstick measured in this process (medians after a warm-up):

1. ``path_min_time`` without jerk, 20 and 40 waypoints: ``ot.solve(case, "path_topp")`` timed
   from outside as a user would (end to end) and the planner's own ``compute_s``, each vs
   TOPP-RA's own computation (``toppra_path_min_time``'s ``compute_s``: ``TOPPRA(...)`` +
   ``compute_trajectory`` on the same ``SplineInterpolator`` path and limits; our exact
   conversion of its output is not on its clock). Target: end to end <= 2.5x.
2. ``ot.verify`` of a 7-joint, 1,000-piece quintic (a fresh ``Trajectory`` each time, so no
   kept extrema are reused) vs TOPP-RA's computation on a 20-waypoint 7-joint path.
   Target: <= 0.5x.
3. point to point (``min_time_p2p``, 7 joints, ``min_time_fast``) end to end, planner, and
   ``ot.solve_many`` per problem, vs Ruckig's ``calculate()`` on the same boundary states
   (:mod:`bench_p2p_end_to_end`). Targets: <= 100x end to end, <= 1x batched.
4. ``--overhead``: every bundled spec, the time ``ot.solve`` spends outside the planner
   (``total_s - compute_s``) against the budget max(10 % of the planner, 1 ms).
5. ``--stages``: where one point-to-point ``ot.solve`` (section 3's cases, each solved once)
   spends its time, in thread CPU time (robust to other jobs on the machine): reading the
   case into arrays, the planner, the check, the metrics, the rest (the result, the clocks).

Usage: ``.venv/bin/python benchmarks/bench_end_to_end.py [--quick] [--overhead] [--stages]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import optitraj as ot
from optitraj.bench.suite import gen_path
from optitraj.spec.loader import parse_spec


def _case(raw: dict, name: str):
    return parse_spec({"name": "bench", "cases": [{**raw, "name": name}]}).cases[0]


def _median_time(fn, repeats: int) -> float:
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def path_rows(sizes, per_size: int, repeats: int, seed: int = 26) -> list[dict]:
    """Section 1: one row per path (median times over ``repeats``)."""
    rng = np.random.default_rng(seed)
    rows = []
    for size in sizes:
        for i in range(per_size):
            raw = gen_path(size, rng, 7, jerk=False)
            case = _case(raw, f"p{size}_{i}")
            ot.solve(case, "path_topp"), ot.solve(case, "toppra_path_min_time")  # warm-up
            e2e, plan, base = [], [], []
            for _ in range(repeats):
                t = time.perf_counter()
                r = ot.solve(case, "path_topp")
                e2e.append(time.perf_counter() - t)
                plan.append(r.solver_stats["compute_s"])
                b = ot.solve(case, "toppra_path_min_time")
                base.append(b.solver_stats["compute_s"])
            rows.append({"size": size, "e2e": statistics.median(e2e),
                         "plan": statistics.median(plan), "toppra": statistics.median(base),
                         "certified": r.certified, "T_ratio": r.duration_s / b.duration_s})
    return rows


def verify_row(repeats: int, seed: int = 26) -> dict:
    """Section 2: ot.verify of a 7-joint 1,000-piece quintic vs TOPP-RA on 20 waypoints."""
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.05, 0.2, 1001)) - 0.05
    q = np.cumsum(rng.normal(0, 0.05, (1001, 7)), axis=0)
    traj = ot.waypoint_polynomial(times, q, degrees=5)
    lim = ot.Limits(velocity=2.0, acceleration=10.0, jerk=100.0)
    fresh = [ot.Trajectory(traj.breaks, traj.coeffs) for _ in range(repeats + 1)]
    ot.verify(fresh.pop(), lim)  # warm-up (compiles / loads the kernel)
    dt = []
    for tr in fresh:
        t = time.perf_counter()
        ot.verify(tr, lim)
        dt.append(time.perf_counter() - t)
    case = _case(gen_path(20, rng, 7, jerk=False), "yardstick")
    ot.solve(case, "toppra_path_min_time")
    base = statistics.median(ot.solve(case, "toppra_path_min_time").solver_stats["compute_s"]
                             for _ in range(repeats))
    return {"pieces": traj.n_segments, "verify": statistics.median(dt), "toppra": base}


def overhead_rows() -> list[dict]:
    """Section 4: per bundled case, total_s - compute_s against max(10 % planner, 1 ms)."""
    rows = []
    for path in sorted(Path(__file__).resolve().parents[1].glob("problems/*.yaml")):
        spec = ot.load_spec(path)
        for case in spec.cases:
            ot.solve(case)
            # Why the median of three solves: one solve's outside time moved 1.7 -> 10 ms
            # between two back-to-back solves of the same case (a garbage collection, the
            # shared machine); each solve's pair of clocks is kept together
            runs = []
            for _ in range(3):
                st = (r := ot.solve(case)).solver_stats
                runs.append((st["total_s"] - st.get("compute_s", r.solve_time_s),
                             st.get("compute_s", r.solve_time_s), st["total_s"]))
            outside, plan, total = sorted(runs)[1]
            rows.append({"case": f"{spec.name}/{case.name}", "plan": plan, "total": total,
                         "outside": outside, "budget": max(0.1 * plan, 1e-3)})
    return rows


def _print_path(rows: list[dict]) -> None:
    print("\n1. path_min_time without jerk (7 joints), ours vs TOPP-RA's own computation")
    print("size | ours end to end | ours planner | TOPP-RA | e2e ratio | planner ratio | "
          "T ours/TOPP-RA | certified")
    for size in sorted({r["size"] for r in rows}):
        rs = [r for r in rows if r["size"] == size]
        med = {k: statistics.median(r[k] for r in rs) for k in ("e2e", "plan", "toppra")}
        e2e_ratio = statistics.median(r["e2e"] / r["toppra"] for r in rs)
        plan_ratio = statistics.median(r["plan"] / r["toppra"] for r in rs)
        tr = [r["T_ratio"] for r in rs]
        print(f"{size:4d} | {med['e2e'] * 1e3:8.2f} ms | {med['plan'] * 1e3:8.2f} ms | "
              f"{med['toppra'] * 1e3:6.2f} ms | {e2e_ratio:5.2f}x | {plan_ratio:5.2f}x | "
              f"{min(tr):.4f}-{max(tr):.4f} | {sum(r['certified'] for r in rs)}/{len(rs)}")
    allr = statistics.median(r["e2e"] / r["toppra"] for r in rows)
    print(f"median end-to-end ratio over all paths: {allr:.2f}x (target <= 2.5x)")


def _print_verify(v: dict) -> None:
    ratio = v["verify"] / v["toppra"]
    print(f"\n2. ot.verify, 7 joints x {v['pieces']} quintic pieces: {v['verify'] * 1e3:.2f} ms; "
          f"TOPP-RA on a 20-waypoint 7-joint path: {v['toppra'] * 1e3:.2f} ms; ratio "
          f"{ratio:.2f}x (target <= 0.5x)")


def _print_overhead(rows: list[dict]) -> None:
    print("\n4. time outside the planner, every bundled case (budget: max(10 % of planner, 1 ms))")
    print("| case | planner (ms) | end to end (ms) | outside (ms) | budget (ms) | within |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        ok = "yes" if r["outside"] <= r["budget"] else "**no**"
        print(f"| {r['case']} | {r['plan'] * 1e3:.2f} | {r['total'] * 1e3:.2f} | "
              f"{r['outside'] * 1e3:.2f} | {r['budget'] * 1e3:.2f} | {ok} |")
    print(f"{sum(r['outside'] <= r['budget'] for r in rows)}/{len(rows)} within budget")


def _p2p(quick: bool) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    try:
        import bench_p2p_end_to_end as p2p
    except ImportError as exc:  # pragma: no cover - the p2p script is part of the repo
        print(f"\n3. point to point: not run ({exc})")
        return
    print("\n3. point to point (min_time_p2p, 7 joints, min_time_fast) vs Ruckig calculate()")
    p2p.main(300, 50) if quick else p2p.main(1000, 200)


def p2p_stages(P: int = 300) -> None:
    """Section 5: medians over ``P`` fresh cases, each stage timed on its own copy of a case
    (a case keeps its arrays once read, so each copy is read where its stage needs it)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench_p2p_end_to_end as p2p

    from optitraj.solving import _common_metrics, _plan_recorded, get_planner

    a, b = p2p.make_cases(P + 20), p2p.make_cases(P + 20)  # (equal cases, separate objects)
    planner = get_planner("min_time_fast", a[0])
    for c in a[:20]:
        ot.solve(c, "min_time_fast")
    clock = time.thread_time
    rows: dict[str, list[float]] = {k: [] for k in ("case", "plan", "verify", "metrics", "total")}
    for c, d in zip(a[20:], b[20:]):
        t = clock()
        c.states(), c.numeric_limits(), c.joint_names
        t1 = clock()
        out = _plan_recorded(c, planner, {})
        t2 = clock()
        ver = ot.verify(out.trajectory, out.limits, conditions=out.conditions)
        t3 = clock()
        _common_metrics(out.trajectory, ver, out.conditions, ("rad",) * c.n_joints)
        t4 = clock()
        ot.solve(d, "min_time_fast")
        t5 = clock()
        for k, v in zip(rows, (t1 - t, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            rows[k].append(v)
    med = {k: statistics.median(v) for k, v in rows.items()}
    rest = med["total"] - sum(med[k] for k in ("case", "plan", "verify", "metrics"))
    print(f"\n5. one point-to-point ot.solve, thread CPU time, medians over {P} fresh cases (us)")
    print("| reading the case | planner | check (verify) | metrics | rest | total |")
    print("|---|---|---|---|---|---|")
    print(f"| {med['case'] * 1e6:.1f} | {med['plan'] * 1e6:.1f} | {med['verify'] * 1e6:.1f} | "
          f"{med['metrics'] * 1e6:.1f} | {rest * 1e6:.1f} | {med['total'] * 1e6:.1f} |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer paths and repeats")
    ap.add_argument("--overhead", action="store_true", help="also profile every bundled spec")
    ap.add_argument("--no-p2p", action="store_true", help="skip the point-to-point section")
    ap.add_argument("--stages", action="store_true", help="only section 5 (point-to-point stages)")
    args = ap.parse_args(argv)
    if args.stages:
        p2p_stages()
        return
    per_size, repeats = (1, 3) if args.quick else (3, 5)
    _print_path(path_rows((20, 40), per_size, repeats))
    _print_verify(verify_row(repeats))
    if not args.no_p2p:
        _p2p(args.quick)
    if args.overhead:
        _print_overhead(overhead_rows())


if __name__ == "__main__":
    main()
