"""The TOPP-RA adapter (optitraj.adapters.toppra): grid policies, constraints, back-off.

Oracles: the grids written out by hand, toppra's own constraint classes on the same limits,
and back-off sequences computed by hand from the stated policy.
"""

from __future__ import annotations

import numpy as np
import pytest

from optitraj.adapters import toppra as adapter


def test_grid_policies():
    assert np.array_equal(adapter.uniform_grid(4), [0.0, 0.25, 0.5, 0.75, 1.0])
    g = adapter.segment_grid(np.array([0.0, 0.5, 1.0]), 3)
    assert np.array_equal(g, [0.0, 0.25, 0.5, 0.75, 1.0])  # the waypoints are grid points, once


def test_constraints_are_toppra_s_on_the_scaled_limits():
    import toppra.constraint as constraint

    v, a = np.array([1.0, 2.0]), np.array([3.0, 4.0])
    cons = adapter.constraints(v, a, scale=0.5)
    assert [type(c) for c in cons] == [constraint.JointVelocityConstraint,
                                       constraint.JointAccelerationConstraint]
    assert np.array_equal(cons[0].vlim, [[-0.5, 0.5], [-1.0, 1.0]])
    assert adapter.constraints(None, a)[0].get_dof() == 2 and len(adapter.constraints(None, a)) == 1


def test_a_time_optimal_law_on_a_straight_path():
    import toppra as ta

    # straight path q(s) = 2 s, |q'| <= 1, |q''| <= 1 at rest: bang-bang, T = 2 sqrt(2)
    path = ta.SplineInterpolator(np.linspace(0, 1, 5), 2 * np.linspace(0, 1, 5)[:, None])
    inst = adapter.instance(adapter.constraints(np.array([10.0]), np.array([1.0])), path,
                            adapter.uniform_grid(400))
    jt = inst.compute_trajectory(0.0, 0.0)
    assert jt.duration == pytest.approx(2 * np.sqrt(2), rel=1e-3)


def test_back_off_by_fixed_margins_stops_at_the_first_that_passes():
    seen = []

    def run(scale):
        seen.append(scale)
        return scale

    out = adapter.back_off(run, lambda s: s / 0.96, margins=(0.995, 0.98, 0.95, 0.9))
    assert seen == [0.995, 0.98, 0.95] and out.passed and out.scale == 0.95 and out.runs == 3
    assert out.first_ratio == pytest.approx(0.995 / 0.96)


def test_back_off_says_when_no_margin_passed():
    out = adapter.back_off(lambda s: s, lambda s: 2.0, margins=(0.995, 0.9))
    assert not out.passed and out.result == 0.9 and out.ratio == 2.0 and out.runs == 2


def test_adaptive_back_off_scales_by_the_measured_excess():
    # after every failed check: scale -> scale * 0.995 / ratio
    ratios = iter([1.2, 1.05, 0.99])
    seen = []
    out = adapter.back_off(lambda s: seen.append(s) or s, lambda s: next(ratios), tries=6)
    assert seen == pytest.approx([1.0, 0.995 / 1.2, 0.995 / 1.2 * 0.995 / 1.05])
    assert out.passed and out.first_ratio == 1.2
    stuck = adapter.back_off(lambda s: s, lambda s: 1.5, tries=3)
    assert stuck.runs == 3 and not stuck.passed


def test_infeasible_stops_at_once():
    out = adapter.back_off(lambda s: None, lambda s: 0.0, margins=(0.9, 0.8))
    assert out.result is None and not out.passed and out.runs == 1


def test_bezier_toppra_law_reports_its_check():
    from optitraj.curves.bezier import position_bezier
    from optitraj.methods.bezier import timing

    p0, p1 = np.zeros(3), np.array([0.3, 0.1, 0.0])
    v0 = v1 = np.array([0.1, 0.0, 0.0])
    k = 0.35
    curve = position_bezier(p0, p1, v0, v1, k)
    vmax, amax = np.full(3, 1.0), np.full(3, 2.0)
    res = timing.toppra_law(curve, 1 / (3 * k), 1 / (3 * k), vmax, amax)
    assert res.passed == timing.within_limits(timing.compose(curve, res.law), vmax, amax)
    assert res.passed and res.margin in timing.TOPPRA_MARGINS
