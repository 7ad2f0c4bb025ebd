"""path_min_time on paper 001's door path given as a B-spline (degree 5): exact composition.

Oracle: scipy's ``BSpline`` evaluated directly on the spec's knots and control points at the
planner's time law ``s(t)`` -- independent of the ``PPoly.from_spline`` conversion the planner
uses -- and the exact peaks of the certificate for the limits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import BSpline

import optitraj
from optitraj.errors import SpecError
from optitraj.spec.loader import load_spec, parse_spec

SPEC = Path(__file__).resolve().parents[1] / "problems" / "path_min_time.yaml"


@pytest.fixture(scope="module")
def door():
    cases = {c.name: c for c in load_spec(SPEC).cases if c.name.startswith("door_bspline")}
    return {name: (c, optitraj.solve(c)) for name, c in cases.items()}


@pytest.mark.parametrize("name", ["door_bspline_no_jerk", "door_bspline_jerk"])
def test_motion_is_the_bspline_at_the_time_law(door, name):
    case, r = door[name]
    assert r.certified and r.verification.method == "exact", r.message
    bs = BSpline(np.asarray(case.bspline.knots, float), np.asarray(case.bspline.control_points, float),
                 case.bspline.degree)
    t = np.linspace(0.0, r.duration_s, 4001)
    s = r.artifacts["time_law"].sample(t)[:, 0]
    assert s[0] == pytest.approx(0.0, abs=1e-12) and s[-1] == pytest.approx(1.0, abs=1e-9)
    assert np.max(np.abs(r.trajectory.sample(t) - bs(s))) <= 1e-9
    assert r.metrics["path_deviation"] == 0.0


def test_jerk_limit_holds_and_costs_time(door):
    _, free = door["door_bspline_no_jerk"]
    case, r = door["door_bspline_jerk"]
    jmax = np.asarray(case.limits.jerk)
    assert np.all(r.verification.peaks["jerk"] <= jmax * (1 + 1e-9))
    assert r.verification.ratios["jerk"].max() >= 0.99  # the jerk limit is active
    assert r.duration_s > free.duration_s


def test_toppra_on_the_same_bspline_path(door):
    _, r = door["door_bspline_no_jerk"]
    b = r.metrics["baselines"]["toppra_path_min_time"]
    assert b["status"] == "feasible"
    # measured 0.992: TOPP-RA's default grid is coarser and its output exceeds the limits
    # between grid points (ratio 1.016 here)
    assert 0.98 <= r.duration_s / b["duration_s"] <= 1.03


@pytest.mark.parametrize("patch, want", [
    ({"knots": [0, 0, 1, 1]}, "bspline.knots: 4 knots; 3 control points of degree 1 need 5"),
    ({"knots": [0, 0, 0.5, 1, 0.9]}, "bspline.knots: must be non-decreasing"),
    ({"knots": [0, 0.1, 0.5, 1, 1]}, "bspline.knots: must be clamped"),
])
def test_bad_bspline_names_the_field(patch, want):
    bsp = {"degree": 1, "knots": [0, 0, 0.5, 1, 1], "control_points": [[0.0], [1.0], [2.0]], **patch}
    raw = {"name": "c", "kind": "path_min_time", "bspline": bsp, "limits": {"velocity": 1, "acceleration": 1}}
    with pytest.raises(SpecError) as info:
        parse_spec({"name": "t", "cases": [raw]})
    assert any(want in str(i) for i in info.value.issues), [str(i) for i in info.value.issues]
