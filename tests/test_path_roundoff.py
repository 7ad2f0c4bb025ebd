"""The jerk-limited law does not depend on round-off (issue 28, item 4).

The path's coefficients are multiplied by ``1 +- 1e-12`` (random signs, a perturbation far below
any modelling error): the certified duration must stay within 0.5 % of the unperturbed one,
certified, with no solver failure. Cases: the bundled jerk cases without torque (paper 000's
seven-joint path, paper 001's door B-spline, paper 004's Bezier with moving ends), two
10-waypoint bench paths and a 20-waypoint one. The torque cases (fatrop, 1-3 s each) are measured by
``benchmarks/bench_roundoff.py`` (docs/path_timing.md).
"""

from __future__ import annotations

import numpy as np
import pytest

import optitraj
from optitraj.bench.suite import gen_path
from optitraj.bench.suite import perturbed_path as perturbed
from optitraj.spec.loader import load_spec, parse_spec

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def _bundled(name):
    return next(c for c in load_spec(ROOT / "problems" / "path_min_time.yaml").cases if c.name == name)


def _bench(i, size=10):
    """The i-th draw of ``size`` waypoints of benchmarks/bench_roundoff.py's sequence (seed 17:
    two of 10 waypoints, then two of 20)."""
    rng = np.random.default_rng(17)
    raws = [gen_path(s, rng, 7, jerk=True) for s in (10, 10, 20, 20)]
    raw = raws[i + (2 if size == 20 else 0)]
    return parse_spec({"name": "b", "cases": [{**raw, "name": f"bench{size}_{i}"}]}).cases[0]


@pytest.mark.parametrize("make", [lambda: _bundled("seven_dof_jerk"), lambda: _bundled("door_bspline_jerk"),
                                  lambda: _bundled("bezier_BC_jerk"), lambda: _bench(0), lambda: _bench(1),
                                  lambda: _bench(1, 20)],
                         ids=["seven_dof_jerk", "door_bspline_jerk", "bezier_BC_jerk", "bench10_0", "bench10_1",
                              "bench20_1"])
def test_a_1e_12_perturbation_of_the_path_moves_the_law_by_less_than_half_a_percent(make):
    case = make()
    base = optitraj.solve(case)
    assert base.certified and base.status.value == "optimal"
    moved = perturbed(case, 0).path().cspl.c - case.path().cspl.c
    assert 0 < np.abs(moved).max() <= 2e-12 * np.abs(case.path().cspl.c).max()
    # (bench20_1: with the IPM stopped at 1e-3 before the LP steps, seed 2 or 3 moved it by 0.54 %)
    for seed in (1, 2, 3):
        r = optitraj.solve(perturbed(case, seed))
        assert r.certified and r.status.value == "optimal"
        assert r.duration_s == pytest.approx(base.duration_s, rel=5e-3)
