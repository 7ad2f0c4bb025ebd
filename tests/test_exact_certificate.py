"""The exact certificate at hard inputs: tangential touches, repeated and near-repeated interior
roots of the derivative, critical points exactly at a breakpoint (smooth and kinked).

Oracles: the extrema are known analytically by construction (each test builds the polynomial
around its extremum), and a dense evaluation that includes the analytic critical times.
"""

import numpy as np
import pytest
from numpy.polynomial import Polynomial as P

from optitraj.trajectory import Trajectory
from optitraj.verify import Limits, exact_peaks, real_roots_in_unit, verify

L = 1.3  # the velocity value every construction peaks at


def _traj(breaks, position_polys):
    """Trajectory from global-time position polynomials (one per segment, one joint each)."""
    K = max(len(p.coef) for ps in position_polys for p in ps)
    coeffs = np.zeros((len(breaks) - 1, len(position_polys[0]), K))
    for s, ps in enumerate(position_polys):
        for j, p in enumerate(ps):
            local = p(P([breaks[s], 1.0])).coef  # t = breaks[s] + tau
            coeffs[s, j, : local.size] = local
    return Trajectory(np.asarray(breaks, float), coeffs)


def _from_velocity(v: P, x0: float = 0.2) -> P:
    return v.integ(lbnd=0.0, k=x0)


def _dense_max(tr, order, extra=()):
    t = np.unique(np.r_[np.linspace(tr.t0, tr.tf, 200_001), tr.breaks, list(extra)])
    return np.max(np.abs(tr.sample(t, order)), axis=0)


def _check(tr, t_star, quantity="velocity", order=1, peak=L, t_tol=1e-9):
    v = verify(tr, Limits(**{quantity: peak}))
    j = 0
    assert v.peaks[quantity][j] == pytest.approx(peak, rel=1e-13, abs=0)
    assert v.extrema.peak_time[quantity][j] == pytest.approx(t_star, abs=t_tol)
    assert v.certified and v.ratios[quantity][j] == pytest.approx(1.0, abs=1e-13)
    dense = _dense_max(tr, order, [t_star])
    assert v.peaks[quantity][j] >= dense[j] * (1 - 1e-15)
    assert dense[j] == pytest.approx(peak, rel=1e-13)  # dense includes t_star itself
    # a limit a hair below the touch: found, where and by how much
    lower = peak / (1 + 1e-8)
    w = verify(tr, Limits(**{quantity: lower}))
    assert not w.certified and len(w.violations) == 1
    x = w.violations[0]
    assert x.quantity == quantity and x.ratio == pytest.approx(1 + 1e-8, rel=1e-13)
    assert x.time == pytest.approx(t_star, abs=t_tol)
    return v


def test_velocity_touching_its_limit_tangentially_inside_a_segment():
    # v = L - 3 (t - 1.37)^2 on the second of two segments: a simple root of the acceleration
    t_star = 1.37
    v2 = L - 3.0 * P([-t_star, 1.0]) ** 2
    p2 = _from_velocity(v2)
    v1 = P([v2(1.0), 0.0])  # constant velocity before, matching at t = 1 (position continuous)
    p1 = P([p2(1.0) - v2(1.0), v2(1.0)])
    assert v1(1.0) == pytest.approx(v2(1.0))
    tr = _traj([0.0, 1.0, 2.0], [[p1], [p2]])
    _check(tr, t_star, t_tol=1e-12)


def test_fourth_order_contact_is_a_triple_root_of_the_acceleration():
    # v = L - (t - 0.61)^4: the acceleration -4 (t - 0.61)^3 has a TRIPLE root there; companion
    # eigenvalues split it by ~eps^(1/3), and v is flat to 4th order, so the peak is exact
    t_star = 0.61
    tr = _traj([0.0, 1.5], [[_from_velocity(L - P([-t_star, 1.0]) ** 4)]])
    roots = real_roots_in_unit((tr.derivative(2).coeffs[0, 0] * 1.5 ** np.arange(6))[None, :])[0]
    assert roots.size >= 1 and np.min(np.abs(roots * 1.5 - t_star)) < 1e-4
    _check(tr, t_star, t_tol=1e-4)


def test_position_peak_at_a_fivefold_root_of_the_velocity():
    # p = c - (t - t*)^6 (degree 6): the velocity has a 5-fold root at t*
    t_star, c = 0.8, 2.5
    p = c - P([-t_star, 1.0]) ** 6
    tr = _traj([0.0, 0.5, 2.0], [[p], [p]])
    v = verify(tr, Limits(position=[[-100.0, c]]))
    assert v.extrema.maximum["position"][0] == pytest.approx(c, rel=1e-15)
    assert v.extrema.maximum_time["position"][0] == pytest.approx(t_star, abs=5e-3)
    assert v.certified and v.ratios["position"][0] == pytest.approx(1.0, abs=1e-13)
    w = verify(tr, Limits(position=[[-100.0, c - 1e-7]]))
    assert not w.certified and w.violations[0].value == pytest.approx(c, rel=1e-15)


@pytest.mark.parametrize("gap", [1e-3, 1e-6, 1e-9])
def test_near_repeated_interior_roots(gap):
    # v = L - ((t - a)(t - b))^2 with b = a + gap: two maxima (both = L) a gap apart, and a
    # local minimum L - (gap/2)^4 between: three roots of the acceleration within the gap
    a = 0.9
    q = P([-a, 1.0]) * P([-(a + gap), 1.0])
    tr = _traj([0.0, 0.7, 1.8], [[_from_velocity(L - q**2)]] * 2)
    # Why the 1e-8: a maximum this flat (v'' = -2 gap^2 at each peak) has the same floating-
    # point value over ~sqrt(eps L / gap^2) around it; the value is asserted to 1e-13
    v = _check(tr, a + gap / 2, t_tol=gap / 2 + 1e-4 * (gap < 1e-5) + 1e-8)
    assert v.peaks["velocity"][0] <= L * (1 + 1e-15)


def test_critical_point_exactly_at_a_breakpoint_smooth():
    # v = L - 0.5 (t - 1)^2 split at t = 1: the acceleration's root is u = 1 of the first
    # segment and u = 0 of the second (as exact as floating point allows)
    p = _from_velocity(L - 0.5 * P([-1.0, 1.0]) ** 2)
    tr = _traj([0.0, 1.0, 2.0], [[p], [p]])
    _check(tr, 1.0, t_tol=0.0)


def test_critical_point_at_a_kink_of_the_velocity():
    # v rises with slope 0.8 to L at t = 1, then falls with slope 1.7: no root of the
    # acceleration anywhere, the maximum is the breakpoint itself
    v1 = L + 0.8 * P([-1.0, 1.0])
    v2 = L - 1.7 * P([-1.0, 1.0])
    p1 = _from_velocity(v1)
    p2 = _from_velocity(v2, x0=0.0)
    p2 = p2 + (p1(1.0) - p2(1.0))  # position continuous at the kink
    tr = _traj([0.0, 1.0, 2.0], [[p1], [p2]])
    _check(tr, 1.0, t_tol=0.0)
    # the acceleration jumps there: its peak is the larger slope, on the right side
    assert exact_peaks(tr)["acceleration"][0] == pytest.approx(1.7, rel=1e-14)


def test_many_joints_and_segments_each_with_its_own_hard_extremum():
    # the certificate is per joint: three joints, each peaking at a different kind of point
    brk = [0.0, 1.0, 2.0]
    j0 = _from_velocity(L - 0.5 * P([-1.37, 1.0]) ** 2)        # interior simple root
    j1 = _from_velocity(L - 0.5 * P([-1.0, 1.0]) ** 2)         # at the breakpoint
    j2 = _from_velocity(L - 0.1 * P([-0.4, 1.0]) ** 4)         # triple root
    tr = _traj(brk, [[j0, j1, j2], [j0, j1, j2]])
    v = verify(tr, Limits(velocity=[L, L, L]))
    np.testing.assert_allclose(v.peaks["velocity"], [L, L, L], rtol=1e-13)
    np.testing.assert_allclose(v.extrema.peak_time["velocity"], [1.37, 1.0, 0.4], atol=1e-4)
    assert v.certified
    w = verify(tr, Limits(velocity=[L, L / (1 + 1e-8), L]))
    assert [x.joint for x in w.violations] == ["q2"]
