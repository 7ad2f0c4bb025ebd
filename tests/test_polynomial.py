"""Boundary polynomials and waypoint profiles against analytic values and definitions."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.interpolate import BPoly

from optitraj.curves import boundary_polynomial, rest_to_rest_peak_factors, waypoint_polynomial
from optitraj.curves.piecewise import continuity_orders
from optitraj.verify import exact_peaks

finite = st.floats(-5, 5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(deg=st.sampled_from([1, 3, 5, 7]), T=st.floats(0.2, 20),
       s0=st.lists(finite, min_size=5, max_size=5), s1=st.lists(finite, min_size=5, max_size=5))
def test_boundary_conditions_hold_to_1e9(deg, T, s0, s1):
    m = (deg - 1) // 2
    tr = boundary_polynomial(np.array([s0]), np.array([s1]), T, deg, t0=0.0)
    c = np.abs(tr.coeffs[0, 0])
    for k in range(m + 1):
        a = tr.sample(np.array([0.0]), k)[0, 0]
        b = tr.sample(np.array([T]), k)[0, 0]
        # Why this bound: evaluating at t = T sums terms c_i i!/(i-k)! T^(i-k) that can be far
        # larger than the result (degree 7, T = 20); round-off is relative to their sum
        terms = sum(c[i] * math.perm(i, k) * T ** (i - k) for i in range(k, c.size))
        assert abs(a - s0[k]) <= 1e-9 * max(1.0, abs(s0[k]))
        assert abs(b - s1[k]) <= 1e-9 * max(1.0, abs(s1[k])) + 1e-13 * terms


@pytest.mark.parametrize("deg", [9, 11])
def test_high_degree_boundary_conditions_relative_to_scale(deg):
    rng = np.random.default_rng(deg)
    m = (deg - 1) // 2
    for _ in range(20):
        T = rng.uniform(0.2, 5)
        s0, s1 = rng.normal(size=(1, m + 1)), rng.normal(size=(1, m + 1))
        tr = boundary_polynomial(s0, s1, T, deg)
        for k in range(m + 1):
            scale = np.max(np.abs(tr.sample(np.linspace(0, T, 201), k)))
            assert abs(tr.sample(np.array([T]), k)[0, 0] - s1[0, k]) <= 1e-10 * max(1, scale)


def test_paper_002_quintic_coefficients_eq15():
    # eq. (15) of paper 002 for general boundary data. a3 and a4 are printed correctly; the
    # printed a5 has sign typos (+6(vf+v0)tf and +(a0-af)tf^2): the correct form, which the
    # boundary conditions force (test above), is 12D - 6(vf+v0)tf - (a0-af)tf^2.
    th0, thf, v0, vf, a0, af, tf = 0.3, 1.2, 0.1, -0.2, 0.05, 0.4, 2.0
    tr = boundary_polynomial([[th0, v0, a0]], [[thf, vf, af]], tf, 5)
    c = tr.coeffs[0, 0]
    a3 = (20 * (thf - th0) - (8 * vf + 12 * v0) * tf - (3 * a0 - af) * tf**2) / (2 * tf**3)
    a4 = (30 * (th0 - thf) + (14 * vf + 16 * v0) * tf + (3 * a0 - 2 * af) * tf**2) / (2 * tf**4)
    a5 = (12 * (thf - th0) - (6 * vf + 6 * v0) * tf - (a0 - af) * tf**2) / (2 * tf**5)
    np.testing.assert_allclose(c, [th0, v0, a0 / 2, a3, a4, a5], rtol=1e-12, atol=1e-12)
    a5_printed = (12 * (thf - th0) + (6 * vf + 6 * v0) * tf + (a0 - af) * tf**2) / (2 * tf**5)
    assert abs(a5_printed - c[5]) > 1e-3


def test_rest_to_rest_peak_factors_are_analytic():
    v, a, j = rest_to_rest_peak_factors(3)
    assert (v, a, j) == pytest.approx((1.5, 6.0, 12.0), rel=1e-12)
    v, a, j = rest_to_rest_peak_factors(5)
    assert (v, a, j) == pytest.approx((15 / 8, 10 / math.sqrt(3), 60.0), rel=1e-12)
    v, a, _ = rest_to_rest_peak_factors(7)
    assert v == pytest.approx(35 / 16, rel=1e-12)
    # septic: a(u) = 420 u^2 (1-u)^2 (1-2u) (derivative of 140u^3(1-u)^3); max at u solving
    # 5u^2 - 5u + 1 = 0 -> u = (5 - sqrt 5)/10
    u = (5 - math.sqrt(5)) / 10
    assert a == pytest.approx(420 * u**2 * (1 - u) ** 2 * (1 - 2 * u), rel=1e-12)


def test_table3_peaks_are_the_closed_forms():
    # the peaks come from the 2-s middle segment (0.87 rad): factor * D / T^k
    t, q = [0, 4, 6, 10], [0, 0.87, 1.74, 2.27]
    for deg in (3, 5, 7):
        pk = exact_peaks(waypoint_polynomial(t, q, deg))
        fv, fa, _ = rest_to_rest_peak_factors(deg)
        assert pk["velocity"][0] == pytest.approx(fv * 0.87 / 2, rel=1e-12)
        assert pk["acceleration"][0] == pytest.approx(fa * 0.87 / 4, rel=1e-12)


def test_normalized_time_invariance():
    s0, s1 = [[1.0, 0.5, 0.52]], [[6.4, 2.3, 1.22]]
    a = boundary_polynomial(s0, s1, 5.0, 5, t0=0.0)
    b = boundary_polynomial(s0, s1, 5.0, 5, t0=1.5)
    u = np.linspace(0, 1, 101)
    for k in range(4):
        np.testing.assert_allclose(a.sample(0.0 + 5 * u, k), b.sample(1.5 + 5 * u, k), atol=1e-12)
    np.testing.assert_allclose(a.shifted(1.5).sample(1.5 + 5 * u), b.sample(1.5 + 5 * u), atol=1e-12)


def test_mixed_profiles_continuity_rule():
    t, q = [0, 4, 6, 10], [0, 0.87, 1.74, 2.27]
    v = [0, 0.3, 0.2, 0]
    a = [0, 0.1, -0.1, 0]
    for degs, order in (([5, 7, 5], 2), ([5, 3, 5], 1), ([3, 3, 3], 1), ([7, 7, 7], 3)):
        tr = waypoint_polynomial(t, q, degs, velocities=v, accelerations=a)
        assert continuity_orders(degs) == [order, order]
        for tb in (4.0, 6.0):
            for k in range(order + 1):
                left = tr.sample(np.array([tb - 1e-9]), k)[0, 0]
                right = tr.sample(np.array([tb]), k)[0, 0]
                assert abs(left - right) < 1e-6
        assert tr.sample(np.array([4.0]), 1)[0, 0] == pytest.approx(0.3, abs=1e-12)


def test_bad_arguments_raise_clear_errors():
    with pytest.raises(ValueError, match="odd"):
        boundary_polynomial([[0]], [[1]], 1.0, 4)
    with pytest.raises(ValueError, match="> 0"):
        boundary_polynomial([[0]], [[1]], -1.0, 5)
    with pytest.raises(ValueError, match="strictly increase"):
        waypoint_polynomial([0, 2, 1], [0, 1, 2], 5)


# Why 3e-11 for degree 9: the monomial evaluation loses digits with the degree; hypothesis found
# a draw (seed 300, T 0.4776) at 1.22e-11 against the 1e-11 first set here (kept as an example)
@settings(max_examples=30, deadline=None)
@given(st.sampled_from([(3, 1e-13), (5, 1e-12), (7, 1e-12), (9, 3e-11), (11, 1e-10)]),
       st.integers(0, 2**32 - 1), st.floats(0.3, 3.0))
@example((9, 3e-11), 300, 0.4776015359563913)
def test_boundary_polynomial_is_scipys_bpoly_from_derivatives(deg_tol, seed, T):
    """Oracle: scipy's Bernstein construction, evaluated in its own (well-conditioned) basis."""
    deg, tol = deg_tol
    m = (deg - 1) // 2
    rng = np.random.default_rng(seed)
    s0, s1 = rng.normal(size=(2, 2, m + 1))
    tr = boundary_polynomial(s0, s1, T, deg, t0=0.5)
    t = 0.5 + np.linspace(0.0, T, 41)
    for j in range(2):
        bp = BPoly.from_derivatives([0.5, 0.5 + T], [s0[j], s1[j]])
        for k in range(m + 1):
            ref = bp(t, k)
            err = np.max(np.abs(tr.sample(t, k)[:, j] - ref)) / np.max(np.abs(ref))
            assert err < tol, (deg, k, err)
