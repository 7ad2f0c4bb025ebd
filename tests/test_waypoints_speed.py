"""Issue 29 (the waypoint solve's cost): the MUMPS options of the Bernstein program and the split
L1 form of the LP polish change the cost, not the answer. Oracles: IPOPT with MUMPS's own
defaults (scaling, workspace, residual check) on random bench-family problems, an independent
epigraph-form LP for the polish, and the exact certificate."""

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.sparse import hstack as _hstack
from scipy.sparse import random as sparse_random

import optitraj as ot
from optitraj.bench.suite import gen_waypoints
from optitraj.methods.waypoints import bernstein as wb
from optitraj.methods.waypoints.polish import _closest_states

# MUMPS and IPOPT as they were before issue 29 (their own defaults, AMD ordering kept)
MUMPS_DEFAULTS = {"mumps_permuting_scaling": 7, "mumps_scaling": 77, "mumps_mem_percent": 1000,
                  "fast_step_computation": "no", "min_refinement_steps": 1}


def _bench_case(seed: int, W: int, moving: bool, **extra):
    rng = np.random.default_rng(seed)
    raw = {**gen_waypoints(W, rng, 7), "name": f"w{W}_{seed}"}
    if moving:
        q, v = np.asarray(raw["positions"]), np.asarray(raw["limits"]["velocity"])
        a = np.asarray(raw["limits"]["acceleration"])
        raw["start_velocity"] = (0.3 * v * np.sign(q[1] - q[0])).round(4).tolist()
        raw["start_acceleration"] = (0.2 * a * rng.uniform(-1, 1, a.size)).round(4).tolist()
    if "limits" in extra:  # merged into the drawn limits; None removes one
        raw["limits"] = {**raw["limits"], **extra.pop("limits")}
        raw["limits"] = {k: v for k, v in raw["limits"].items() if v is not None}
    return ot.parse_spec({"name": "t", "cases": [{**raw, **extra}]}).cases[0]


@pytest.mark.parametrize("seed,W,moving", [(11, 8, False), (12, 8, True), (13, 12, False)])
def test_default_options_agree_with_mumps_defaults_within_half_a_percent(seed, W, moving):
    # (solver_options select IPOPT; mumps_pivot_order 0 is the kept value: IPOPT as by default)
    new = ot.solve(_bench_case(seed, W, moving, solver_options={"mumps_pivot_order": 0}))
    old = ot.solve(_bench_case(seed, W, moving, solver_options=MUMPS_DEFAULTS))
    assert new.certified and old.certified and new.verification.method == "exact"
    assert new.metrics["bounds"] == old.metrics["bounds"] == "bernstein S=1 fast"  # no fallback
    assert abs(new.duration_s / old.duration_s - 1) <= 5e-3, (new.duration_s, old.duration_s)
    tight = ot.solve(_bench_case(seed, W, moving, accuracy="tight"))  # the oracle solved to 1e-8
    assert tight.certified and tight.metrics["bounds"] == "bernstein S=1"
    assert abs(new.duration_s / tight.duration_s - 1) <= 5e-3, (new.duration_s, tight.duration_s)


def test_durations_no_states_can_follow_hand_over_to_the_next_solve():
    # the loose solve's durations shortened by 20 %: the LP finds no states at any of its scales,
    # the attempt reports it (no trajectory is certified from it) and the chain moves on
    case = _bench_case(14, 6, False)
    lim, q = case.numeric_limits(), case.q()
    b0 = b1 = np.zeros((2, q.shape[1]))
    sol = wb.run_program(case, lim, q, b0, b1, 1, True)
    assert sol["ok"] and sol["status"].ok
    short = wb.finish(case, lim, q, b0, b1, 1, {**sol, "T": sol["T"] * 0.8}, polish=True)
    assert short["status"] == ot.Status.SOLVER_FAILED
    assert "LP: no states" in short["stats"]["return_status"] and short["stats"]["polish"]["duration_scale"] is None
    assert short["ver"] is None or not short["ver"].certified
    good = wb.finish(case, lim, q, b0, b1, 1, sol, polish=True)
    assert good["status"].ok and good["ver"].certified
    r = ot.solve(case.model_copy(update={"solver_options": {"mumps_pivot_order": 0}}))  # IPOPT, not the ipm
    assert r.certified and r.duration_s == pytest.approx(good["traj"].tf, rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_split_l1_polish_matches_the_epigraph_lp(seed):
    # oracle: min w.e s.t. lo <= A x <= hi, xl <= x <= xu, -e <= x - x0 <= e (scipy linprog)
    rng = np.random.default_rng(seed)
    nr, nv = 40, 12
    A = sparse_random(nr, nv, density=0.3, random_state=rng, format="csr")
    x_feas = rng.uniform(-0.5, 0.5, nv)
    g = A @ x_feas
    lo, hi = g - rng.uniform(0, 0.2, nr), g + rng.uniform(0, 0.2, nr)
    xl, xu = -np.ones(nv), np.ones(nv)
    x0 = rng.uniform(-1.2, 1.2, nv)  # partly outside the box, rows violated
    w = rng.uniform(0.5, 2.0, nv)
    x = _closest_states(A, _hstack([A, -A], format="csr"), lo, hi, x0, xl, xu, w)
    assert x is not None
    Ad = A.toarray()
    assert np.all(Ad @ x >= lo - 1e-7) and np.all(Ad @ x <= hi + 1e-7)
    assert np.all(x >= xl - 1e-12) and np.all(x <= xu + 1e-12)
    eye = np.eye(nv)
    ref = linprog(np.concatenate([np.zeros(nv), w]),
                  A_ub=np.block([[Ad, np.zeros((nr, nv))], [-Ad, np.zeros((nr, nv))], [eye, -eye], [-eye, -eye]]),
                  b_ub=np.concatenate([hi, -lo, np.clip(x0, xl, xu), -np.clip(x0, xl, xu)]),
                  bounds=[(a, b) for a, b in zip(xl, xu)] + [(0, None)] * nv, method="highs")
    assert ref.status == 0
    assert w @ np.abs(x - np.clip(x0, xl, xu)) == pytest.approx(ref.fun, rel=1e-7, abs=1e-9)


def test_split_l1_polish_keeps_feasible_states_and_reports_infeasible_rows():
    A = sparse_random(10, 4, density=0.5, random_state=1, format="csr")
    x0 = np.full(4, 0.1)
    g = A @ x0
    box = (-np.ones(4), np.ones(4))
    same = _closest_states(A, _hstack([A, -A], format="csr"), g - 1, g + 1, x0, *box, np.ones(4))
    np.testing.assert_array_equal(same, x0)
    # rows that no x in the box reaches: infeasible, None
    big = np.abs(A).sum(axis=1).A1 + 1.0
    assert _closest_states(A, _hstack([A, -A], format="csr"), big, big + 1, x0, *box, np.ones(4)) is None
