"""Minimum-time no-overshoot polynomials: IPOPT vs exact fast path vs Ruckig, one process.

Usage: .venv/bin/python benchmarks/bench_min_time.py [--quick]

Measured side by side on the SAME random single-joint problems (boundary states with nonzero
v/a, v/a limits; quintic; no overshoot): IPOPT build vs re-solve latency (full planner loop
with certification and refinement), fast-path latency per problem (``min_time_one``, scalar
floats; and ``min_time_batch`` with a batch of 1), batched
fast-path time per problem for 10,000 problems, and Ruckig ``calculate()`` latency for the same
states and v/a limits with the jerk limit set to the fast-path polynomial's exact peak jerk.
Prints the ratios against Ruckig (targets: fast <= 10x Ruckig; batched <= 1x Ruckig).

When numba is installed, the compiled fast path (:mod:`optitraj.methods.min_time.fastpath.jit`, the scalar
search compiled) is measured beside the numpy / plain-Python one, after a warm-up call; its
compile time is measured separately in a subprocess with an empty numba cache. All timings
are single-threaded.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from optitraj.methods.min_time import fastpath as fp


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
    from ruckig import InputParameter, Result, Ruckig
    from ruckig import Trajectory as RTraj

    from optitraj.methods.min_time import cases as mtc
    from optitraj.methods.min_time import ipopt as mto

    n_single, n_ipopt, n_batch = (100, 5, 10_000) if quick else (500, 20, 10_000)
    s0, s1, lim = problems(n_batch)
    # --- batched fast path -----------------------------------------------------------------
    t = time.perf_counter()
    B = fp.min_time_batch(s0, s1, lim, jit=False)
    t_batch = (time.perf_counter() - t) / n_batch
    ok = np.nonzero(B.found)[0]
    # --- fast path, one problem at a time --------------------------------------------------
    sub = lambda i: fp.JointLimits(*(getattr(lim, k)[i:i + 1] for k in ("lo", "hi", "vmax", "amax", "jmax")))  # noqa: E731
    idx = ok[:n_single]
    args = [(s0[i, :, :], s1[i, :, :], sub(i).reshape((1,)), np.sign(s1[i, :, 0] - s0[i, :, 0])) for i in idx]
    t = time.perf_counter()
    single = [fp.min_time_one(*a, jit=False)[0] for a in args]
    t_single = (time.perf_counter() - t) / idx.size
    t = time.perf_counter()
    for i in idx[:max(idx.size // 5, 1)]:
        fp.min_time_batch(s0[i:i + 1], s1[i:i + 1], sub(i), jit=False)
    t_batch1 = (time.perf_counter() - t) / max(idx.size // 5, 1)
    # every returned tm passes the exact (batched, root-based) check
    cert = fp.group_margin(fp.state_tensor(s0[idx], s1[idx]), np.array(single), sub_many(lim, idx),
                           np.sign(s1[idx, :, 0] - s0[idx, :, 0]), Yr=fp.reverse_tensor(s0[idx], s1[idx]))[0]
    cert_b = fp.group_margin(fp.state_tensor(s0[ok], s1[ok]), B.T[ok], sub_many(lim, ok),
                             np.sign(s1[ok, :, 0] - s0[ok, :, 0]), Yr=fp.reverse_tensor(s0[ok], s1[ok]))[0]
    agree = float(np.max(np.abs(np.array(single) - B.T[idx])))
    jit = jit_numbers(s0, s1, lim, args, idx, B) if fp.jit.AVAILABLE else None
    # --- IPOPT (build once, then re-solve with parameters) --------------------------------
    mto._NLP_CACHE.clear()
    t = time.perf_counter()
    nlp = mto._MinTimeNlp(1, 5, 48 + mto.SLOTS)
    t_build = time.perf_counter() - t
    mto._NLP_CACHE[(1, 5, 48 + mto.SLOTS, ())] = nlp
    case = mtc.MinTimeCase(name="bench", start=[[0, 0, 0]], end=[[1, 0, 0]], limits={"velocity": 1.0})
    planner = mto.MinTimeIpopt()
    solve_times, raw, ip_err = [], [], []
    for i in ok[:n_ipopt]:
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
    # Why the best of 3 passes: the machine is shared; the JIT numbers are best-of too
    t_ruckig = np.inf
    for _ in range(3):
        res_ok, t_r = 0, 0.0
        for k, i in enumerate(ok[:n_r]):
            inp.current_position, inp.current_velocity, inp.current_acceleration = [s0[i, 0, 0]], [s0[i, 0, 1]], [s0[i, 0, 2]]
            inp.target_position, inp.target_velocity, inp.target_acceleration = [s1[i, 0, 0]], [s1[i, 0, 1]], [s1[i, 0, 2]]
            inp.max_velocity, inp.max_acceleration, inp.max_jerk = [lim.vmax[i, 0]], [lim.amax[i, 0]], [jerk[k]]
            t = time.perf_counter()
            r = otg.calculate(inp, tr)
            t_r += time.perf_counter() - t
            res_ok += r in (Result.Working, Result.Finished)
        t_ruckig = min(t_ruckig, t_r / n_r)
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
    print(f"Ruckig calculate(), per problem (best of 3)    : {t_ruckig * us:9.2f} us")
    print(f"ratio fast/Ruckig    = {t_single / t_ruckig:8.1f}   (target <= 10)")
    print(f"ratio batched/Ruckig = {t_batch / t_ruckig:8.2f}   (target <= 1)")
    print(f"ratio IPOPT/Ruckig   = {t_ipopt / t_ruckig:8.0f}")
    if jit is not None:
        print(f"JIT compile, empty cache (subprocess)          : {jit['compile']:9.2f} s   "
              f"(first call in this process, cache load: {jit['first'] * 1e3:.1f} ms)")
        print(f"JIT fast path, one problem per call            : {jit['single'] * us:9.2f} us  "
              f"(compiled kernel alone: {jit['kernel'] * us:.2f} us)")
        print(f"JIT fast path, batched {n_batch} problems, per problem, 1 thread : {jit['batch'] * us:7.2f} us")
        print(f"JIT fast path, batched {n_batch} problems, per problem, {jit['threads']} threads: {jit['par'] * us:7.2f} us"
              f"  (same times as 1 thread: {jit['same']})")
        print(f"ratio JIT fast/Ruckig    = {jit['single'] / t_ruckig:8.1f}   (target <= 10)")
        print(f"ratio JIT batched/Ruckig = {jit['par'] / t_ruckig:8.2f}   (target <= 1; the default batch, "
              f"{jit['threads']} threads; 1 thread: {jit['batch'] / t_ruckig:.2f})")
        print(f"JIT exact check: min margin single {jit['cert_single']:.1e}, batched {jit['cert_batch']:.1e} (>= 0); "
              f"agreement with numpy batched (both found, {jit['n_both']}): max |dT| = {jit['agree']:.2e} s; "
              f"found only by JIT {jit['only_jit']}, only by numpy {jit['only_np']}")
    else:
        print("JIT fast path: numba not installed (pip install numba)")
    print(f"exact check of every returned tm: min margin single {cert.min():.1e}, batched {cert_b.min():.1e} (>= 0)")
    print(f"agreement: single vs batched max |dT| = {agree:.2e} s; IPOPT vs batched max |dT| = {max(ip_err):.2e} s")


def jit_numbers(s0, s1, lim, args, idx, B) -> dict:
    """Compiled fast path: compile time (fresh cache, subprocess), warm single / batched times."""
    with tempfile.TemporaryDirectory() as d:
        code = ("import time, numpy as np; t = time.perf_counter(); from optitraj.methods.min_time.fastpath import jit, JointLimits;"
                "o = np.ones(1); n = np.full(1, np.nan); i = np.full(1, np.inf);"
                "jit.min_time_one(np.array([[0, 0, 0.]]), np.array([[1, 0, 0.]]), JointLimits(n, n, o, o, i), o);"
                "jit.min_time_batch(np.zeros((1, 1, 3)), np.ones((1, 1, 3)), JointLimits(n[None], n[None], o[None], o[None], i[None]));"
                "print(time.perf_counter() - t)")
        out = subprocess.run([sys.executable, "-c", code], env={**os.environ, "NUMBA_CACHE_DIR": d},
                             capture_output=True, text=True, check=True)
        compile_s = float(out.stdout.split()[-1])
    t = time.perf_counter()
    fp.min_time_one(*args[0], jit=True)
    fp.min_time_batch(s0[:2], s1[:2], sub_many(lim, slice(0, 2)), jit=True)
    first = time.perf_counter() - t
    best = np.inf
    for _ in range(5):  # Why best of 5: the machine is shared; the minimum is the least disturbed
        t = time.perf_counter()
        single = [fp.min_time_one(*a, jit=True)[0] for a in args]
        best = min(best, (time.perf_counter() - t) / len(args))
    # the compiled kernel alone (no Python wrapper: argument conversion, result unpacking)
    from optitraj.curves.polynomial import _normalized_inverse

    inv = _normalized_inverse(5)
    W = fp.jit._work(1, 6, 3)
    kargs = [(np.ascontiguousarray(a[0]), np.ascontiguousarray(a[1]), inv, 2, np.asarray(a[3], float),
              *(np.ascontiguousarray(getattr(a[2], k), float) for k in ("lo", "hi", "vmax", "amax", "jmax")),
              -1.0, 1e4, 64, 1e-13, W) for a in args]
    kern = np.inf
    for _ in range(5):
        t = time.perf_counter()
        for ka in kargs:
            fp.jit._one(*ka)
        kern = min(kern, (time.perf_counter() - t) / len(kargs))
    tb, tp = np.inf, np.inf
    for _ in range(3):  # one thread, then numba's threads (prange over chunks of groups)
        t = time.perf_counter()
        J = fp.min_time_batch(s0, s1, lim, jit=True, parallel=False)
        tb = min(tb, (time.perf_counter() - t) / s0.shape[0])
        t = time.perf_counter()
        Jp = fp.min_time_batch(s0, s1, lim, jit=True, parallel=True)
        tp = min(tp, (time.perf_counter() - t) / s0.shape[0])
    same = bool(np.array_equal(J.T, Jp.T, equal_nan=True))
    sgn = np.sign(s1[..., 0] - s0[..., 0])
    ok = np.nonzero(J.found)[0]
    cert_b = fp.group_margin(fp.state_tensor(s0[ok], s1[ok]), J.T[ok], sub_many(lim, ok), sgn[ok],
                             Yr=fp.reverse_tensor(s0[ok], s1[ok]))[0]
    cert_s = fp.group_margin(fp.state_tensor(s0[idx], s1[idx]), np.array(single), sub_many(lim, idx), sgn[idx],
                             Yr=fp.reverse_tensor(s0[idx], s1[idx]))[0]
    both = J.found & B.found
    return dict(compile=compile_s, first=first, single=best, kernel=kern, batch=tb, par=tp, same=same,
                threads=int(fp.jit._nb.get_num_threads()), cert_batch=cert_b.min(),
                cert_single=cert_s.min(), agree=float(np.max(np.abs(J.T[both] - B.T[both]))), n_both=int(both.sum()),
                only_jit=int((J.found & ~B.found).sum()), only_np=int((B.found & ~J.found).sum()))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer single/IPOPT/Ruckig samples")
    main(ap.parse_args().quick)
