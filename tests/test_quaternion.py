"""optitraj.curves.quaternion against independent oracles.

Oracles: rotation matrices composed by hand (Rodrigues' formula, elementary Rx/Ry/Rz), the
half-angle formula for axis-angle quaternions, scipy's ``Slerp`` and ``Rotation`` composition
(for the two functions that stay in numpy), and the geodesic property of slerp. Quaternions
are ``[w, x, y, z]`` throughout (the project's convention; scipy's is ``[x, y, z, w]``).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from optitraj.curves import quaternion as qt


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rodrigues(axis, angle):
    """Rotation matrix of ``angle`` about the unit ``axis``, by hand."""
    K = skew(axis)
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def half_angle(axis, angle):
    """``[cos(a/2), sin(a/2) axis]`` by hand."""
    return np.r_[np.cos(angle / 2), np.sin(angle / 2) * np.asarray(axis)]


def Rx(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def Ry(a):
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def Rz(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def xyzw(q):
    return np.asarray(q)[..., [1, 2, 3, 0]]


def random_axes(rng, n):
    a = rng.normal(size=(n, 3))
    return a / np.linalg.norm(a, axis=1, keepdims=True)


def test_rotvec_matrix_and_product_match_hand_composed_matrices():
    rng = np.random.default_rng(11)
    axes, angles = random_axes(rng, 40), rng.uniform(-2 * np.pi, 2 * np.pi, 40)
    q = qt.from_rotvec(axes * angles[:, None])
    # half-angle formula including the sign (w < 0 beyond |angle| = pi), as before scipy
    np.testing.assert_allclose(q, [half_angle(a, t) for a, t in zip(axes, angles)], atol=1e-15)
    R = np.array([rodrigues(a, t) for a, t in zip(axes, angles)])
    np.testing.assert_allclose(qt.to_matrix(q), R, atol=1e-14)
    p = q[::-1]
    np.testing.assert_allclose(qt.to_matrix(qt.mul(p, q)), R[::-1] @ R, atol=1e-14)
    np.testing.assert_allclose(qt.mul(p[0], q).shape, (40, 4))


def test_to_rotvec_short_way_and_round_trip():
    rng = np.random.default_rng(12)
    axes, angles = random_axes(rng, 40), rng.uniform(0.0, np.pi, 40)
    q = np.array([half_angle(a, t) for a, t in zip(axes, angles)])
    np.testing.assert_allclose(qt.to_rotvec(q), axes * angles[:, None], atol=1e-14)
    np.testing.assert_allclose(qt.to_rotvec(-q), axes * angles[:, None], atol=1e-14)  # same rotation
    np.testing.assert_allclose(qt.to_rotvec(np.array([1.0, 0, 0, 0])), np.zeros(3), atol=0)
    tiny = half_angle(axes[0], 1e-9)
    np.testing.assert_allclose(qt.to_rotvec(tiny), 1e-9 * axes[0], rtol=1e-12)


def test_rpy_is_rz_ry_rx_and_keeps_the_half_angle_signs():
    rng = np.random.default_rng(13)
    rpy = rng.uniform(-3.5, 3.5, (30, 3))
    q = qt.from_rpy(rpy)
    np.testing.assert_allclose(qt.to_matrix(q), [Rz(y) @ Ry(p) @ Rx(r) for r, p, y in rpy], atol=1e-14)
    ex, ey, ez = np.eye(3)
    hand = [qt.mul(half_angle(ez, y), qt.mul(half_angle(ey, p), half_angle(ex, r))) for r, p, y in rpy]
    np.testing.assert_allclose(q, hand, atol=1e-15)
    assert qt.from_rpy([0.1, 0.2, 0.3]).shape == (4,)


def test_numpy_product_equals_scipy_composition_with_signs():
    rng = np.random.default_rng(14)
    p = qt.normalize(rng.normal(size=(50, 4)))
    q = qt.normalize(rng.normal(size=(50, 4)))
    ref = (Rotation.from_quat(xyzw(p)) * Rotation.from_quat(xyzw(q))).as_quat()[:, [3, 0, 1, 2]]
    np.testing.assert_allclose(qt.mul(p, q), ref, atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_slerp_is_scipys_slerp_and_a_geodesic(seed, t):
    rng = np.random.default_rng(seed)
    p, q = qt.normalize(rng.normal(size=(2, 4)))
    s = qt.slerp(p, q, t)
    ref = Slerp([0.0, 1.0], Rotation.from_quat(xyzw(np.stack([p, q]))))([t]).as_quat()[0]
    assert min(np.abs(s - ref[[3, 0, 1, 2]]).max(), np.abs(s + ref[[3, 0, 1, 2]]).max()) < 1e-12
    assert s @ p >= 0  # in the hemisphere of p
    theta = qt.angle_between(p, q)
    assert qt.angle_between(p, s) == pytest.approx(t * theta, abs=1e-12)
    assert qt.angle_between(s, q) == pytest.approx((1 - t) * theta, abs=1e-12)


def test_angle_between_is_exact_for_equal_and_small_rotations():
    rng = np.random.default_rng(15)
    q = qt.normalize(rng.normal(size=(200, 4)))
    assert np.max(qt.angle_between(q, q)) < 1e-15  # 2 arccos(|p.q|) gave up to 4e-8 here
    assert np.max(qt.angle_between(q, -q)) < 1e-15
    turned = qt.mul(qt.from_rotvec(np.array([0.0, 0.0, 1e-10])), q)
    np.testing.assert_allclose(qt.angle_between(q, turned), 1e-10, atol=1e-15)  # arccos: ~1e-8
    axes, angles = random_axes(rng, 20), rng.uniform(0, np.pi, 20)
    np.testing.assert_allclose(qt.angle_between(np.array([1.0, 0, 0, 0]),
                                                qt.from_rotvec(axes * angles[:, None])), angles, atol=1e-14)
