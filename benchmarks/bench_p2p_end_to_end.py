"""Point-to-point minimum time, 7 joints: ot.solve end to end, the planner, ot.solve_many, vs Ruckig.

Usage: .venv/bin/python benchmarks/bench_p2p_end_to_end.py [--problems 1000] [--single 200]

Random problems from the benchmark suite's generator (``optitraj.bench.suite.gen_point_to_point``:
moving start toward the target, rest at the end, v/a limits), ``method: min_time_fast``,
``no_overshoot: false`` (the issue-26 row; with ``no_overshoot: true`` the case asks for the
exact windows, reported on a few problems as a separate line). Per problem, medians of:

(a) ``ot.solve(case, "min_time_fast")`` end to end (plan, verify, metrics, result);
(b) the planner alone (``SolveResult.solve_time_s``);
(c) ``ot.solve_many(cases)`` over all problems / P, as a list of SolveResult and as arrays
    (``as_arrays=True``), after a warm-up call;
(d) ``ot.solve_arrays``: the same batched search and exact certificate from arrays of
    boundary states and limits (reading the cases into arrays is off the clock, as Ruckig's
    InputParameter set-up is off its clock), on numba's 2 threads and on one thread (Ruckig's
    ``calculate()`` runs on one);

each against Ruckig's ``calculate()`` on the same boundary states and v/a limits with the jerk
limit set to the polynomial's exact peak jerk (as ``optitraj.baselines.ruckig_planner``), on
Ruckig's own clock only (its input setup and our conversions are not timed). All in one process.
(e) repeats (d), and (c) as arrays, paired with Ruckig on the whole batch, round by round (robust
to a load that changes between the measurements above; Ruckig's mean per problem instead of
the median).
Targets (issue 26): (a) <= 100x Ruckig (aim 50x); the batch entry point <= 1x Ruckig (aim 0.5x).
``--split`` prints instead where ``solve_many(as_arrays=True)`` and ``solve_arrays`` spend their
time per problem (the case reading stage by stage, the compiled pass, the certificate alone).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import optitraj as ot
from optitraj.bench.suite import gen_point_to_point
from optitraj.spec.loader import parse_spec


def make_cases(P: int, seed: int = 0, no_overshoot: bool = False):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(P):
        d = {**gen_point_to_point(7, rng), "name": f"p{i}", "method": "min_time_fast",
             "no_overshoot": no_overshoot}
        out.append(parse_spec({"name": "bench", "cases": [d]}).cases[0])
    return out


def ruckig_seconds(case, jerk, repeats: int = 20) -> float:
    """Median of Ruckig ``calculate()`` (its own clock) on the case's boundary states."""
    from ruckig import InputParameter, Ruckig
    from ruckig import Trajectory as RTraj

    s0, s1 = case.states()
    lim = case.numeric_limits().for_joints(case.n_joints)
    n = case.n_joints
    otg, inp, tr = Ruckig(n), InputParameter(n), RTraj(n)
    inp.current_position, inp.current_velocity, inp.current_acceleration = (s0[:, k].tolist() for k in range(3))
    inp.target_position, inp.target_velocity, inp.target_acceleration = (s1[:, k].tolist() for k in range(3))
    inp.max_velocity, inp.max_acceleration = lim.velocity.tolist(), lim.acceleration.tolist()
    inp.max_jerk = np.maximum(jerk, 1e-9).tolist()
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        otg.calculate(inp, tr)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def ruckig_batch(s0, s1, vmax, amax, jerk):
    """A callable timing one Ruckig ``calculate()`` per problem of a batch (its own clock,
    summed; inputs set up once, off the clock), for the paired ratio of (e)."""
    from ruckig import InputParameter, Ruckig
    from ruckig import Trajectory as RTraj

    P, n = s0.shape[:2]
    otg, tr = Ruckig(n), RTraj(n)
    inps = []
    for i in range(P):
        inp = InputParameter(n)
        inp.current_position, inp.current_velocity, inp.current_acceleration = (s0[i, :, k].tolist() for k in range(3))
        inp.target_position, inp.target_velocity, inp.target_acceleration = (s1[i, :, k].tolist() for k in range(3))
        inp.max_velocity, inp.max_acceleration = vmax[i].tolist(), amax[i].tolist()
        inp.max_jerk = np.maximum(jerk[i], 1e-9).tolist()
        inps.append(inp)

    def run() -> float:
        tot = 0.0
        for inp in inps:
            t = time.perf_counter()
            otg.calculate(inp, tr)
            tot += time.perf_counter() - t
        return tot
    return run


def paired_ratio(cases, rounds: int = 7, parallel=False, from_cases: bool = False):
    """(e): ``ot.solve_arrays`` on one thread over the whole batch and one Ruckig
    ``calculate()`` per problem of the same batch, alternated ``rounds`` times; the median of
    the per-round ratios of the totals (Why: on a shared machine the load changes between
    the separate measurements above; a pair taken back to back sees the same load).
    ``from_cases``: ``ot.solve_many(cases, as_arrays=True)`` instead (the cases read on the
    clock, as (c))."""
    from optitraj.many import case_arrays

    s0, s1, jl = case_arrays(cases)
    v, a = jl.vmax.copy(), jl.amax.copy()
    A = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, parallel=parallel)
    rk = ruckig_batch(s0, s1, v, a, A.peaks[3])
    rk()
    ours_f = (lambda: ot.solve_many(cases, as_arrays=True, parallel=parallel)) if from_cases else \
        (lambda: ot.solve_arrays(s0, s1, velocity=v, acceleration=a, parallel=parallel))
    out = []
    for _ in range(rounds):
        t = time.perf_counter()
        ours_f()
        ours = time.perf_counter() - t
        out.append((ours, rk()))
    r = [o / q for o, q in out]
    return float(np.median(r)), min(r), max(r), float(np.median([q for _, q in out])) / len(cases)


def _array_core(cases, parallel=None):
    """(d): ``ot.solve_arrays`` from arrays of boundary states and limits (what Ruckig's
    InputParameter holds, read once from the cases outside the clock): the argument checks,
    the batched search with the coefficients, and the exact compiled certificate."""
    from optitraj.many import case_arrays

    s0, s1, jl = case_arrays(cases)
    assert np.all(np.isinf(jl.jmax)) and not any(c.no_overshoot for c in cases)
    v, a = jl.vmax.copy(), jl.amax.copy()
    t = time.perf_counter()
    A = ot.solve_arrays(s0, s1, velocity=v, acceleration=a, degree=cases[0].degree, parallel=parallel)
    return A, time.perf_counter() - t


def timed(f):
    t = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t


def main(P: int, single: int) -> None:
    cases = make_cases(P)
    ot.solve(cases[0], "min_time_fast")  # one-time loading of the compiled code
    ot.solve_many(cases[:300])
    ot.solve_many(cases[:300], as_arrays=True)
    e2e, plan, ruck = [], [], []
    for c in cases[:single]:
        r, dt = timed(lambda c=c: ot.solve(c, "min_time_fast"))
        e2e.append(dt)
        plan.append(r.solve_time_s)
        ruck.append(ruckig_seconds(c, r.verification.peaks["jerk"]))
    many = [timed(lambda: ot.solve_many(cases))[1] / P for _ in range(3)]
    arr_runs = [timed(lambda: ot.solve_many(cases, as_arrays=True)) for _ in range(5)]
    A = arr_runs[0][0]
    arr = [dt / P for _, dt in arr_runs]
    core = [_array_core(cases)[1] / P for _ in range(5)]
    core1 = [_array_core(cases, parallel=False)[1] / P for _ in range(5)]
    D = _array_core(cases)[0]
    rk = float(np.median(ruck))
    print(f"7-joint p2p, min_time_fast, no_overshoot: false; {single} single problems, batch of {P}")
    print(f"  Ruckig calculate() per problem (median):      {rk * 1e6:9.2f} us")
    for label, v in (("(a) ot.solve end to end", np.median(e2e)), ("(b) planner alone (solve_time_s)", np.median(plan)),
                     ("(c) ot.solve_many -> SolveResult", np.median(many)),
                     ("(c) ot.solve_many as_arrays", np.median(arr)),
                     ("(d) ot.solve_arrays (arrays in), 2 threads", np.median(core)),
                     ("(d) ot.solve_arrays, one thread", np.median(core1))):
        print(f"  {label:44s} {v * 1e6:9.2f} us  = {v / rk:8.2f} x Ruckig")
    print(f"  certified by solve_many: {int(A.certified.sum())}/{P}; one by one (batched rows): {len(A.results)} cases")
    print(f"  certified by solve_arrays: {int(D.certified.sum())}/{P}; one by one: {len(D.results)}; "
          f"durations equal to solve_many's: {bool(np.array_equal(D.duration_s, A.duration_s))}")
    for what, label, par in (("solve_arrays", "one thread", False), ("solve_arrays", "2 threads", None),
                             ("solve_many as_arrays", "2 threads", None)):
        med, lo, hi, rkm = paired_ratio(cases, parallel=par, from_cases=what != "solve_arrays")
        print(f"  (e) {what} {label}, paired with Ruckig on the same {P} problems: {med:.2f} x Ruckig "
              f"(rounds {lo:.2f}..{hi:.2f}; Ruckig mean {rkm * 1e6:.2f} us)")
    ref = [ot.solve(c, "min_time_fast") for c in cases[:50]]
    dev = max(abs(A.duration_s[i] - r.duration_s) / r.duration_s for i, r in enumerate(ref))
    print(f"  max relative duration difference solve_many vs ot.solve (50 problems): {dev:.3g}")
    win = make_cases(5, seed=1, no_overshoot=True)
    ot.solve(win[0], "min_time_fast")
    tw = np.median([timed(lambda c=c: ot.solve(c, "min_time_fast"))[1] for c in win])
    print(f"  (no_overshoot: true, the exact windows asked for: ot.solve {tw * 1e3:.2f} ms = {tw / rk:.0f} x Ruckig)")


def split(P: int, rounds: int = 9) -> None:
    """``--split``: per problem, medians of ``rounds`` interleaved rounds; thread CPU time for the
    one-thread stages (robust to a busy machine), wall time for the two-thread pass."""
    from optitraj.certify_kernel import certify_single_pieces
    from optitraj.many import _alike, _alike_rates, _packed_states
    from optitraj.many.arrays import _plan_certify_full
    from optitraj.methods.min_time.fastpath import JointLimits

    cases = make_cases(P)
    starts, ends, lims, _ = _alike(cases)
    n = len(starts[0])
    rates, s = _alike_rates(lims, n), _packed_states(starts, ends, n, 3)
    nan = np.full((P, n), np.nan)
    jl = JointLimits(nan, nan.copy(), *rates)
    no = np.zeros(P, bool)
    A = ot.solve_arrays(s[0], s[1], velocity=rates[0], acceleration=rates[1], parallel=False)
    stages = {
        "solve_many(as_arrays=True), one thread": (lambda: ot.solve_many(cases, as_arrays=True, parallel=False), 1),
        "  reading the case fields (_alike)": (lambda: _alike(cases), 1),
        "  reading the rate limits (_alike_rates)": (lambda: _alike_rates(lims, n), 1),
        "  reading the states (_packed_states)": (lambda: _packed_states(starts, ends, n, 3), 1),
        "  compiled pass (search, coefficients, certificate)": (
            lambda: _plan_certify_full(s[0], s[1], jl, no, 5, False, False), 1),
        "    of which the certificate alone (same polynomials)": (
            lambda: certify_single_pieces(A.coeffs, A.duration_s, s[0], s[1], jl, False), 1),
        "solve_arrays, one thread": (
            lambda: ot.solve_arrays(s[0], s[1], velocity=rates[0], acceleration=rates[1], parallel=False), 1),
        "solve_arrays, numba's threads (wall time)": (
            lambda: ot.solve_arrays(s[0], s[1], velocity=rates[0], acceleration=rates[1], parallel=True), 2),
        "solve_many(as_arrays=True), numba's threads (wall time)": (lambda: ot.solve_many(cases, as_arrays=True), 2),
    }
    got = {k: [] for k in stages}
    for f, _ in stages.values():
        f()
    for _ in range(rounds):
        for k, (f, threads) in stages.items():
            clock = time.thread_time if threads == 1 else time.perf_counter
            t = clock()
            f()
            got[k].append(clock() - t)
    print(f"per problem, {P} bench problems, medians of {rounds} rounds:")
    for k, v in got.items():
        print(f"  {k:58s} {np.median(v) / P * 1e6:7.3f} us")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=1000)
    ap.add_argument("--single", type=int, default=200)
    ap.add_argument("--split", action="store_true", help="where the batch's time goes (see the notes)")
    a = ap.parse_args()
    if a.split:
        split(a.problems)
    else:
        main(a.problems, a.single)
