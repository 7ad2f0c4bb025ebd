"""Paper 004 §3: minimum-bending Bezier replanning, against independent oracles.

Oracles: scipy quadrature of C''.C'' and scipy scalar minimization (for eq. 3), the
CVXPY/Clarabel QP (closed form vs QP to 1e-6), scipy's Rotation (quaternion conventions),
finite differences (angular velocity direction at the ends), exact verification of the spec.
"""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import minimize_scalar
from scipy.spatial.transform import Rotation

from optitraj.curves import quaternion as qt
from optitraj.curves.bezier import (
    CubicBezier,
    SphericalBezier,
    bending_energy_k,
    compose,
    deceleration_angle,
    inner_orientations,
    optimal_k,
    position_bezier,
)
from optitraj.methods.bezier import timing
from optitraj.methods.bezier.qp import solve_k_qp

vec = st.lists(st.floats(-1, 1, allow_nan=False), min_size=3, max_size=3).map(np.array)


def quad_energy(curve: CubicBezier) -> float:
    return quad(lambda m: float(np.sum(curve.evaluate(m, 2) ** 2)), 0, 1, epsabs=1e-13)[0]


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-2, 2, allow_nan=False), min_size=12, max_size=12))
def test_exact_bending_energy_matches_quadrature(xs):
    c = CubicBezier(np.reshape(xs, (4, 3)))
    assert c.bending_energy() == pytest.approx(quad_energy(c), rel=1e-9, abs=1e-10)


@settings(max_examples=30, deadline=None)
@given(vec, vec, vec, vec)
def test_closed_form_k_is_the_minimizer_of_J(p0, p1, v0, v1):
    if np.linalg.norm(v0) + np.linalg.norm(v1) < 1e-2:
        return
    kc = optimal_k(p0, p1, v0, v1, k_min=-1e9)  # no clamp: the pure eq. (3)
    J = lambda k: quad_energy(position_bezier(p0, p1, v0, v1, k))  # noqa: E731
    res = minimize_scalar(J, bracket=(kc.k - 1.0, kc.k + 1.0), tol=1e-12)
    assert kc.k == pytest.approx(res.x, abs=1e-5)
    assert bending_energy_k(p0, p1, v0, v1, kc.k) <= J(res.x) + 1e-9


@settings(max_examples=25, deadline=None)
@given(vec, vec, vec, vec, st.floats(0.01, 1.0))
@example(np.array([0.0, 1.0, -0.5]), np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.25, -0.25]),
         np.array([0.0, 0.25, 0.0]), 0.0625)  # Clarabel failed on it after earlier solves
def test_closed_form_and_qp_agree(p0, p1, v0, v1, k_min):
    if np.linalg.norm(v0) + np.linalg.norm(v1) < 1e-2:
        return
    kc = optimal_k(p0, p1, v0, v1, k_min)
    qp = solve_k_qp(p0, p1, v0, v1, k_min)
    assert qp.status == "optimal"
    assert qp.k[0] == pytest.approx(kc.k, abs=1e-6)
    assert qp.J == pytest.approx(bending_energy_k(p0, p1, v0, v1, kc.k), rel=1e-6, abs=1e-9)
    two = solve_k_qp(p0, p1, v0, v1, k_min, two=True)
    assert two.J <= qp.J + 1e-7  # two handles can only do better
    curve = position_bezier(p0, p1, v0, v1, *two.k)
    assert curve.bending_energy() == pytest.approx(two.J, rel=1e-6, abs=1e-9)


def test_two_k_upper_bound_is_respected():
    p0, p1 = np.zeros(3), np.array([1.0, 0.5, 0])
    v0, v1 = np.array([0.1, 0, 0]), np.array([0, 0.3, 0])
    free = solve_k_qp(p0, p1, v0, v1, 0.01, two=True)
    capped = solve_k_qp(p0, p1, v0, v1, 0.01, two=True, k_max=0.5 * free.k.max())
    assert np.all(capped.k <= 0.5 * free.k.max() + 1e-7)
    assert capped.J >= free.J - 1e-9


def test_clamp_and_zero_velocities_are_said():
    p0, p1 = np.zeros(3), np.array([0.0, 0.0, 0.2])
    z = optimal_k(p0, p1, np.zeros(3), np.zeros(3), 0.3)
    assert z.k == 0.3 and z.k_raw is None and "k_min" in z.note
    opp = optimal_k(p0, p1, np.array([0, 0.2, 0]), np.array([0, -0.2, 0]), 0.3)
    assert opp.clamped and opp.k_raw == pytest.approx(0.0) and opp.k == 0.3


def test_composition_is_exact_and_chain_rule_holds():
    curve = CubicBezier(np.array([[0, 0, 0], [0.1, 0.3, 0], [0.4, 0.2, 0.1], [0.5, 0.5, 0.2]]))
    law = timing.rate_profile(0.8, 0.3, 1.7)
    traj = compose(curve, law)
    t = np.linspace(0, law.tf, 37)
    mu = law.sample(t)[:, 0]
    md = law.sample(t, 1)[:, 0]
    np.testing.assert_allclose(traj.sample(t), curve.evaluate(mu), atol=1e-13)
    np.testing.assert_allclose(traj.sample(t, 1), curve.evaluate(mu, 1) * md[:, None], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(0, 5), st.floats(0, 5), st.floats(0.05, 20))
def test_rate_profile_boundary_values_and_monotone(s0, s1, T):
    law = timing.rate_profile(s0, s1, T)
    assert law.sample(np.array([0.0]))[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert law.sample(np.array([T]))[0, 0] == pytest.approx(1.0, abs=1e-9)
    assert law.sample(np.array([0.0]), 1)[0, 0] == pytest.approx(s0, abs=1e-9)
    assert law.sample(np.array([T]), 1)[0, 0] == pytest.approx(s1, abs=1e-9)
    assert np.all(law.sample(np.linspace(0, T, 201), 1) >= -1e-12)


def test_warp_exact_equals_warped_law_and_keeps_end_rates():
    law = timing.rate_profile(0.0, 1.2, 1.3)
    w = timing.WarpedLaw(law, 2.9)
    ex = timing.warp_exact(law, 2.9)
    t = np.linspace(0, 2.9, 53)
    np.testing.assert_allclose(ex.sample(t), w.sample(t), atol=1e-12)
    np.testing.assert_allclose(ex.sample(t, 1), w.sample(t, 1), atol=1e-10)
    assert ex.sample(np.array([2.9]), 1)[0, 0] == pytest.approx(1.2, rel=1e-9)


# ------------------------------------------------------------------ quaternions / orientation
def test_rpy_and_matrix_match_scipy():
    rng = np.random.default_rng(3)
    for rpy in rng.uniform(-3, 3, (20, 3)):
        R = Rotation.from_euler("ZYX", rpy[::-1]).as_matrix()
        np.testing.assert_allclose(qt.to_matrix(qt.from_rpy(rpy)), R, atol=1e-12)


def test_log_exp_slerp():
    rng = np.random.default_rng(4)
    q = qt.normalize(rng.normal(size=(50, 4)))
    p = qt.normalize(rng.normal(size=(50, 4)))
    np.testing.assert_allclose(np.abs(np.sum(qt.from_rotvec(qt.to_rotvec(q)) * q, axis=1)), 1, atol=1e-12)
    for t in (0.0, 0.3, 1.0):
        s = qt.slerp(p, q, np.full(50, t))
        np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1, atol=1e-12)
        np.testing.assert_allclose(qt.angle_between(p, s), t * qt.angle_between(p, q), atol=1e-7)  # arccos near 1


def test_checked_normalizes_and_flips():
    c = qt.checked([2.0, 0, 0, 0])
    assert np.allclose(c.q, [1, 0, 0, 0]) and "normalized" in c.notes("o")[0]
    f = qt.checked([-1.0, 0, 0, 0], reference=np.array([1.0, 0, 0, 0]))
    assert f.flipped and np.allclose(f.q, [1, 0, 0, 0]) and "short way" in f.notes("o")[0]
    with pytest.raises(ValueError):
        qt.normalize([np.nan, 0, 0, 1])


def spherical_case(seed=5):
    rng = np.random.default_rng(seed)
    o0 = qt.normalize(rng.normal(size=4))
    o1 = qt.mul(qt.from_rotvec([0.4, -0.7, 0.3]), o0)
    w0, w1 = np.array([0.3, 0.1, -0.2]), np.array([-0.1, 0.25, 0.05])
    oa, ob = inner_orientations(o0, o1, w0, w1, 0.3, 0.2)
    return SphericalBezier(np.stack([o0, oa, ob, o1])), o0, o1, w0, w1


def test_spherical_bezier_unit_exact_ends_and_end_rotation_axes():
    sb, o0, o1, w0, w1 = spherical_case()
    q = sb.evaluate(np.linspace(0, 1, 501))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1, atol=1e-12)
    assert qt.angle_between(q[0], o0) < 1e-9 and qt.angle_between(q[-1], o1) < 1e-9
    h = 1e-7  # independent forward/backward differences via scipy rotations
    r = Rotation.from_quat
    e0 = (r(sb.evaluate(h)[0][[1, 2, 3, 0]]) * r(o0[[1, 2, 3, 0]]).inv()).as_rotvec()
    e1 = (r(o1[[1, 2, 3, 0]]) * r(sb.evaluate(1 - h)[0][[1, 2, 3, 0]]).inv()).as_rotvec()
    for e, w in ((e0, w0), (e1, w1)):
        assert np.dot(e, w) / (np.linalg.norm(e) * np.linalg.norm(w)) == pytest.approx(1, abs=1e-6)
    # and the rate at the ends is 3 phi z (phi = 0.3, 0.2)
    np.testing.assert_allclose(sb.rate([0.0])[0], 0.9 * w0 / np.linalg.norm(w0), atol=1e-6)
    np.testing.assert_allclose(sb.rate([1.0])[0], 0.6 * w1 / np.linalg.norm(w1), atol=1e-6)


@pytest.mark.parametrize("w,dec,jerk", [(0.2, 2.0, 10.0), (0.05, 2.0, 10.0), (1.5, 1.0, 3.0)])
def test_deceleration_angle_matches_an_integrated_stop(w, dec, jerk):
    # jerk-limited stop: jerk -j until the peak deceleration, hold it, jerk +j back to 0
    ap = min(dec, np.sqrt(w * jerk))
    t1, t2 = ap / jerk, w / ap - ap / jerk
    t = np.linspace(0, 2 * t1 + t2, 200001)
    acc = -np.minimum.reduce([jerk * t, np.full_like(t, ap), jerk * (2 * t1 + t2 - t)])
    v = w + np.concatenate([[0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * np.diff(t))])
    assert v[-1] == pytest.approx(0.0, abs=1e-8)
    ang = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))
    assert deceleration_angle(w, dec, jerk) == pytest.approx(ang, rel=1e-6)


def test_qp_answers_where_clarabel_cannot_reach_its_tight_tolerance():
    # found by the property test above: Clarabel failed at 1e-12 on this input (a SolverError
    # escaped); the QP now retries with Clarabel's default tolerances and still agrees with the
    # closed form
    p0, p1 = np.array([-1.0, 0.0, 0.0]), np.array([-0.6875, 0.75, 0.0])
    v0, v1 = np.array([-0.6875, 0.75, 0.0]), np.array([0.41015625, 0.0, 0.0])
    kc = optimal_k(p0, p1, v0, v1, 0.96875)
    one = solve_k_qp(p0, p1, v0, v1, 0.96875)
    two = solve_k_qp(p0, p1, v0, v1, 0.96875, two=True)
    assert one.status == "optimal" and one.k[0] == pytest.approx(kc.k, abs=1e-6)
    assert two.status.startswith("optimal") and two.J <= one.J + 1e-7
    curve = position_bezier(p0, p1, v0, v1, *two.k)
    assert curve.bending_energy() == pytest.approx(two.J, rel=1e-6, abs=1e-9)
