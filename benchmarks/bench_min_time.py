"""Minimum-time no-overshoot polynomials: IPOPT vs exact fast path vs Ruckig, one process.

Usage: .venv/bin/python benchmarks/bench_min_time.py [--quick]

Measured side by side on the SAME random single-joint problems (boundary states with nonzero
v/a, v/a limits; quintic; no overshoot): IPOPT build vs re-solve latency (full planner loop
with certification and refinement), fast-path latency per problem (``min_time_one``, scalar
floats; and ``min_time_batch`` with a batch of 1), batched
fast-path time per problem for 10,000 problems, and Ruckig ``calculate()`` latency for the same
states and v/a limits with the jerk limit set to the fast-path polynomial's exact peak jerk.
Prints the ratios against Ruckig (targets: fast <= 10x Ruckig; batched <= 1x Ruckig).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from optitraj import fastpath as fp


def problems(P: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    D = rng.choice([-1, 1], P) * rng.uniform(0.5, 5, P)
    s = np.sign(D)
    x0 = rng.uniform(-1, 1, P)
    v0, vf = s * rng.uniform(0, 2, P), s * rng.uniform(0, 2, P)
    a0, af = rng.uniform(-2, 2, P), rng.uniform(-2, 2, P)
    vm = np.maximum(np.abs(v0), np.abs(vf)) * 1.1 + rng.uniform(0.5, 3, P)
    am = np.maximum(np.abs(a0), np.abs(af)) * 1.1 + rng.uniform(0.5, 5, P)
    s0 = np.stack([x0, v0, a0], -1)[:, None, :]
    s1 = np.stack([x0 + D, vf, af], -1)[:, None, :]
    lim = fp.JointLimits(np.full((P, 1), np.nan), np.full((P, 1), np.nan), vm[:, None], am[:, None],
                         np.full((P, 1), np.inf))
    return s0, s1, lim


def sub_many(lim, idx):
    return fp.JointLimits(*(getattr(lim, k)[idx] for k in ("lo", "hi", "vmax", "amax", "jmax")))


def peak_jerk(s0, s1, T):
    c = fp.coeffs_at(fp.state_tensor(s0[:, 0], s1[:, 0]), T)
    mn, _, mx, _ = fp.unit_extrema(fp.deriv(c, 3))
    return np.maximum(np.abs(mn), np.abs(mx)) / T ** 3


def main(quick: bool) -> None:
    from ruckig import InputParameter, Result, Ruckig, Trajectory as RTraj

    from optitraj.formulations import min_time_overshoot as mto

    n_single, n_ipopt, n_batch = (100, 5, 10_000) if quick else (500, 20, 10_000)
    s0, s1, lim = problems(n_batch)
    # --- batched fast path -----------------------------------------------------------------
    t = time.perf_counter()
    B = fp.min_time_batch(s0, s1, lim)
    t_batch = (time.perf_counter() - t) / n_batch
    ok = np.nonzero(B.found)[0]
    # --- fast path, one problem at a time --------------------------------------------------
    sub = lambda i: fp.JointLimits(*(getattr(lim, k)[i:i + 1] for k in ("lo", "hi", "vmax", "amax", "jmax")))  # noqa: E731
    idx = ok[:n_single]
    args = [(s0[i, :, :], s1[i, :, :], sub(i).reshape((1,)), np.sign(s1[i, :, 0] - s0[i, :, 0])) for i in idx]
    t = time.perf_counter()
    single = [fp.min_time_one(*a)[0] for a in args]
    t_single = (time.perf_counter() - t) / idx.size
    t = time.perf_counter()
    for i in idx[:max(idx.size // 5, 1)]:
        fp.min_time_batch(s0[i:i + 1], s1[i:i + 1], sub(i))
    t_batch1 = (time.perf_counter() - t) / max(idx.size // 5, 1)
    # every returned tm passes the exact (batched, root-based) check
    cert = fp.group_margin(fp.state_tensor(s0[idx], s1[idx]), np.array(single), sub_many(lim, idx),
                           np.sign(s1[idx, :, 0] - s0[idx, :, 0]), Yr=fp.reverse_tensor(s0[idx], s1[idx]))[0]
    cert_b = fp.group_margin(fp.state_tensor(s0[ok], s1[ok]), B.T[ok], sub_many(lim, ok),
                             np.sign(s1[ok, :, 0] - s0[ok, :, 0]), Yr=fp.reverse_tensor(s0[ok], s1[ok]))[0]
    agree = float(np.max(np.abs(np.array(single) - B.T[idx])))
    # --- IPOPT (build once, then re-solve with parameters) --------------------------------
    mto._NLP_CACHE.clear()
    t = time.perf_counter()
    nlp = mto._MinTimeNlp(1, 5, 48 + mto.SLOTS)
    t_build = time.perf_counter() - t
    mto._NLP_CACHE[(1, 5, 48 + mto.SLOTS)] = nlp
    case = mto.MinTimeCase(name="bench", start=[[0, 0, 0]], end=[[1, 0, 0]], limits={"velocity": 1.0})
    planner = mto.MinTimeIpopt()
    solve_times, raw, ip_err = [], [], []
    for k, i in enumerate(ok[:n_ipopt]):
        t = time.perf_counter()
        T, st, stats = planner.solve_group(s0[i], s1[i], sub(i).reshape((1,)), np.sign(s1[i, :, 0] - s0[i, :, 0]),
                                           5, case, None)
        solve_times.append(time.perf_counter() - t)
        raw += stats["solve_s"]
        ip_err.append(abs(T - B.T[i]))
    t_first, t_ipopt = solve_times[0], float(np.mean(solve_times[1:])) if len(solve_times) > 1 else solve_times[0]
    # --- Ruckig, same states and limits, jerk = the polynomial's exact peak jerk -----------
    jerk = peak_jerk(s0[ok], s1[ok], B.T[ok])
    otg, inp, tr = Ruckig(1), InputParameter(1), RTraj(1)
    n_r = 2000 if quick else ok.size
    res_ok, t_r = 0, 0.0
    for k, i in enumerate(ok[:n_r]):
        inp.current_position, inp.current_velocity, inp.current_acceleration = [s0[i, 0, 0]], [s0[i, 0, 1]], [s0[i, 0, 2]]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [s1[i, 0, 0]], [s1[i, 0, 1]], [s1[i, 0, 2]]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [lim.vmax[i, 0]], [lim.amax[i, 0]], [jerk[k]]
        t = time.perf_counter()
        r = otg.calculate(inp, tr)
        t_r += time.perf_counter() - t
        res_ok += r in (Result.Working, Result.Finished)
    t_ruckig = t_r / n_r
    us = 1e6
    print(f"problems: {n_batch} random single-joint quintic, feasible {ok.size}; "
          f"single-problem sample {idx.size}, IPOPT sample {len(solve_times)}, Ruckig sample {n_r} ({res_ok} ok)")
    print(f"IPOPT build (symbolic Opti, once per structure): {t_build * 1e3:9.2f} ms")
    print(f"IPOPT first solve (creates the solver)         : {t_first * 1e3:9.2f} ms")
    print(f"IPOPT re-solve, full planner loop per problem  : {t_ipopt * 1e3:9.2f} ms  "
          f"(raw IPOPT call mean {np.mean(raw) * 1e3:.2f} ms, {len(raw) / len(solve_times):.1f} calls/problem)")
    print(f"fast path, one problem per call (min_time_one) : {t_single * us:9.1f} us")
    print(f"fast path, min_time_batch with a batch of 1    : {t_batch1 * us:9.1f} us")
    print(f"fast path, batched {n_batch} problems, per problem : {t_batch * us:9.2f} us")
    print(f"Ruckig calculate(), per problem                : {t_ruckig * us:9.2f} us")
    print(f"ratio fast/Ruckig    = {t_single / t_ruckig:8.1f}   (target <= 10)")
    print(f"ratio batched/Ruckig = {t_batch / t_ruckig:8.2f}   (target <= 1)")
    print(f"ratio IPOPT/Ruckig   = {t_ipopt / t_ruckig:8.0f}")
    print(f"exact check of every returned tm: min margin single {cert.min():.1e}, batched {cert_b.min():.1e} (>= 0)")
    print(f"agreement: single vs batched max |dT| = {agree:.2e} s; IPOPT vs batched max |dT| = {max(ip_err):.2e} s")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer single/IPOPT/Ruckig samples")
    main(ap.parse_args().quick)
