"""Compile numba's kernels once per test run when the suite runs on several workers (xdist).

Why: on a fresh clone nothing is in numba's disk cache, and the kernels of a family (the
point-to-point search, the batched pass, the path planners) take 20-60 s each to compile. Two
workers that both reach a family compile it twice, at the same time, each on its own core.
Here each family is compiled under a file lock shared by the workers: the first worker to take
the lock compiles and writes the cache, the other waits for it and then loads the cache (a few
tenths of a second). The workers start on different families, so the two cores compile
different kernels side by side.

Nothing here is checked: a family is only exercised through the public API with ordinary
inputs, so that the tests find its kernels in the cache. A kernel a family does not reach is
compiled by the first test that needs it, as in a one-process run.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _p2p():
    import optitraj as ot

    cases = ot.parse_spec({"name": "warm", "cases": [
        {"name": "a", "kind": "min_time_p2p", "no_overshoot": False,
         "start": [[0.0, 0.1, 0.0]] * 7, "end": [[1.0, 0.0, 0.0]] * 7,
         "limits": {"velocity": 1.0, "acceleration": 2.0}},
        {"name": "b", "kind": "min_time_p2p", "start": [[0.0, 0.1, 0.0], [0.2, 0.0, 0.0]],
         "end": [[1.0, 0.0, 0.0], [0.5, 0.0, 0.0]],
         "limits": {"velocity": 1.0, "acceleration": 2.0}}]}).cases
    ot.solve(cases)


def _batch():
    import optitraj as ot

    start, end = np.zeros((300, 7, 3)), np.zeros((300, 7, 3))
    end[..., 0] = np.linspace(0.1, 1.0, 300)[:, None]
    for parallel in (False, True):
        ot.solve_arrays(start, end, velocity=1.0, acceleration=2.0, parallel=parallel)


def _many():
    import optitraj as ot

    case = ot.parse_spec({"name": "warm", "cases": [
        {"name": "a", "kind": "min_time_p2p", "no_overshoot": False,
         "start": [[0.0, 0.1, 0.0]] * 7, "end": [[1.0, 0.0, 0.0]] * 7,
         "limits": {"velocity": 1.0, "acceleration": 2.0}}]}).cases[0]
    for parallel in (False, True):
        ot.solve_many([case] * 300, parallel=parallel)
    from optitraj.methods.min_time import fastpath as fp

    s0, s1 = case.states()
    lim = fp.JointLimits.from_limits(case.numeric_limits().for_joints(7), (300, 7))
    P = np.ones(300)[:, None, None]
    for parallel in (False, True):  # (the group kernels, as tests/test_fastpath_exchange.py)
        fp.min_time_batch(s0 * P, s1 * P, lim, jit=True, parallel=parallel)


def _spec_cases(spec: str, *names: str):
    def run():
        import optitraj as ot

        s = ot.load_spec(ROOT / "problems" / spec)
        for n in names:
            ot.solve(s.case(n))
    return run


#: (name, what compiles it), in the order the first worker takes them
FAMILIES = [
    ("p2p", _p2p),
    ("batch", _batch),
    ("path", _spec_cases("path_min_time.yaml", "seven_dof_no_jerk", "seven_dof_jerk",
                         "puma560_torque")),
    ("many", _many),
    ("robots", _spec_cases("panda_path.yaml", "panda_torque")),
    ("bezier", _spec_cases("lightweight_arm_bezier.yaml", "replan_ABCD_jerk")),
]


@contextlib.contextmanager
def _locked(path: Path):
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def precompile(lock_dir: Path, worker: int, workers: int) -> None:
    """Run every family under its lock, worker ``worker`` of ``workers`` starting at its share."""
    start = (worker * len(FAMILIES)) // max(workers, 1)
    order = FAMILIES[start:] + FAMILIES[:start]
    for name, run in order:
        t0 = time.perf_counter()
        with _locked(lock_dir / f"numba-{name}.lock"), open(os.devnull, "w") as null, \
                contextlib.redirect_stdout(null), warnings.catch_warnings():
            t1 = time.perf_counter()
            warnings.simplefilter("ignore")
            try:
                run()
            except Exception:  # (a family that cannot run here: its tests say why)
                pass
        with open(lock_dir / "numba-precompile.log", "a") as log:  # (waited, ran) per family
            log.write(f"gw{worker} {name} {t1 - t0:.1f} {time.perf_counter() - t1:.1f}\n")
