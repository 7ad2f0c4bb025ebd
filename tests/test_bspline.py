"""B-spline interpolation of paper 001 (eq. 8-17) against scipy, and the door formulation."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline, make_interp_spline

from optitraj.curves.bspline import (
    chord_parameters,
    collocation_matrix,
    collocation_rows,
    interpolate,
    n_end_conditions,
)

PTS = np.array([[0, 0, 1.0], [0.1, 0.5, 0.2], [0.5, 0.7, -0.3], [0.9, 0.4, 0.1], [1, 0.0, 0.4]])
TIMES = np.array([0, 0.06, 0.125, 0.19, 0.25])


@pytest.mark.parametrize("k", [3, 5, 7])
def test_curve_and_control_points_match_scipy(k):
    curve, C = interpolate(PTS, TIMES, k)
    ne = n_end_conditions(k)
    z = np.zeros(PTS.shape[1])
    bc = ([(r, z) for r in range(1, ne + 1)], [(r, z) for r in range(1, ne + 1)])
    sp = make_interp_spline(TIMES, PTS, k=k, t=curve.knots * TIMES[-1], bc_type=bc)
    t = np.linspace(0, TIMES[-1], 301)
    assert np.allclose(sp.c, curve.control, atol=1e-12)
    for r in range(4):
        assert np.allclose(sp(t, r), curve(t, r), rtol=1e-10, atol=1e-8 * np.abs(sp(t, r)).max())
    # C_N rows: positions = scipy's design matrix, end rows = derivative of the basis
    assert C.shape == (5 + k - 1, 5 + k - 1)
    D = BSpline.design_matrix(TIMES / TIMES[-1], curve.knots, k).toarray()
    assert np.allclose(C[:5], D, atol=1e-14)
    m = C.shape[0]
    for r in range(1, ne + 1):
        for end, u in ((0, 0.0), (1, 1.0)):
            row = [BSpline(curve.knots, np.eye(m)[i], k).derivative(r)(u) for i in range(m)]
            assert np.allclose(C[5 + 2 * (r - 1) + end], row, rtol=1e-12, atol=1e-9)
    assert np.allclose(C @ curve.control[:, 0], np.r_[PTS[:, 0], np.zeros(k - 1)], atol=1e-12)


@pytest.mark.parametrize("k", [3, 5, 7])
def test_exact_trajectory_conversion_and_zero_end_derivatives(k):
    curve, _ = interpolate(PTS, TIMES, k)
    tr = curve.to_trajectory()
    assert tr.n_segments == 4
    t = np.linspace(0, TIMES[-1], 257)
    for r in range(4):
        ref = curve(t, r)
        assert np.allclose(tr.sample(t, r), ref, atol=1e-9 * max(1, np.abs(ref).max()))
    assert np.allclose(tr.sample(TIMES), PTS, atol=1e-12)
    for r in range(1, n_end_conditions(k) + 1):
        scale = np.abs(tr.sample(t, r)).max()
        assert np.abs(tr.sample(np.array([0.0, TIMES[-1]]), r)).max() < 1e-9 * scale


def test_symbolic_collocation_matches_numeric():
    h = ca.SX.sym("h", 4)
    cum = [0.0, h[0], h[0] + h[1], h[0] + h[1] + h[2]]
    T = ca.sum1(h)
    params = [0.0] + [cum[i] / T for i in (1, 2, 3)] + [1.0]
    for k in (5, 7):
        rows = collocation_rows(params, k)
        C = ca.Function("C", [h], [ca.vertcat(*[ca.horzcat(*r) for r in rows])])
        hv = np.array([0.05, 0.07, 0.08, 0.05])
        u = np.r_[0, np.cumsum(hv)] / hv.sum()
        assert np.allclose(np.array(C(hv)), collocation_matrix(u, k), atol=1e-12)


def test_chord_parameters():
    p = chord_parameters(np.array([[0, 0], [3, 4], [3, 5]]))
    assert np.allclose(p, [0, 5 / 6, 1])


def test_bad_times_raise():
    with pytest.raises(ValueError, match="times"):
        interpolate(PTS, TIMES[::-1], 5)


@settings(max_examples=25, deadline=None)
@given(k=st.sampled_from([3, 5, 7]),
       gaps=st.lists(st.floats(0.05, 1.0), min_size=3, max_size=6),
       seed=st.integers(0, 10_000))
def test_property_random_key_points_match_scipy(k, gaps, seed):
    times = np.r_[0.0, np.cumsum(gaps)]
    pts = np.random.default_rng(seed).normal(size=(times.size, 2))
    curve, C = interpolate(pts, times, k)
    ne = n_end_conditions(k)
    z = np.zeros(2)
    bc = ([(r, z) for r in range(1, ne + 1)], [(r, z) for r in range(1, ne + 1)])
    sp = make_interp_spline(times, pts, k=k, t=curve.knots * times[-1], bc_type=bc)
    assert np.allclose(sp.c, curve.control, atol=1e-8 * max(1.0, np.abs(sp.c).max()))
    assert np.allclose(curve.to_trajectory().sample(times), pts, atol=1e-9)
