"""Trajectory representation: evaluation against scipy, derivatives, CSV/JSON round trips."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from optitraj.trajectory import SampledTrajectory, Trajectory
from optitraj.trajectory_io import read_csv


def _random_traj(rng, S=4, n=3, K=6):
    breaks = np.cumsum(np.r_[0.0, rng.uniform(0.2, 2.0, S)])
    return Trajectory(breaks, rng.normal(size=(S, n, K)))


def test_matches_scipy_ppoly_and_derivatives():
    rng = np.random.default_rng(0)
    tr = _random_traj(rng)
    pp = tr.to_ppoly()
    t = np.linspace(tr.t0, tr.tf, 777)
    for k in range(4):
        np.testing.assert_allclose(tr.sample(t, k), pp.derivative(k)(t) if k else pp(t), atol=1e-9)
    back = Trajectory.from_ppoly(pp)
    np.testing.assert_allclose(back.coeffs, tr.coeffs)


def test_from_cubic_spline_is_exact():
    x = np.linspace(0, 3, 7)
    cs = CubicSpline(x, np.sin(x)[:, None] * [1, 2])
    tr = Trajectory.from_ppoly(cs)
    t = np.linspace(0, 3, 301)
    np.testing.assert_allclose(tr.sample(t, 1), cs(t, 1), atol=1e-12)


def test_derivative_matches_finite_differences():
    rng = np.random.default_rng(1)
    tr = _random_traj(rng)
    t = np.linspace(tr.t0 + 0.01, tr.tf - 0.01, 50)
    t = t[np.min(np.abs(t[:, None] - tr.breaks[None, :]), axis=1) > 1e-3]
    h = 1e-6
    fd = (tr.sample(t + h) - tr.sample(t - h)) / (2 * h)
    np.testing.assert_allclose(tr.sample(t, 1), fd, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(tr.derivative(2).sample(t), tr.sample(t, 2), atol=1e-12)


def test_shifted_and_clip():
    rng = np.random.default_rng(2)
    tr = _random_traj(rng)
    sh = tr.shifted(10.0)
    assert sh.t0 == 10.0 and sh.duration == pytest.approx(tr.duration)
    np.testing.assert_allclose(sh.sample(10.0 + 0.3), tr.sample(tr.t0 + 0.3))
    end = tr.sample(tr.tf)
    np.testing.assert_allclose(tr.sample(tr.tf + 5.0), end)
    np.testing.assert_allclose(tr.sample(tr.tf + 5.0, 1), 0.0)


def test_csv_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    tr = _random_traj(rng, n=2)
    path = tmp_path / "t.csv"
    tr.to_csv(path, dt=0.01)
    s = read_csv(path)
    assert s.joint_names == tr.joint_names and not s.estimated
    np.testing.assert_allclose(s.acceleration, tr.sample(s.t, 2), atol=1e-12)
    j = Trajectory.from_dict(tr.to_dict())
    np.testing.assert_array_equal(j.coeffs, tr.coeffs)


def test_validation():
    with pytest.raises(ValueError, match="strictly increasing"):
        Trajectory([0, 0], np.zeros((1, 1, 2)))
    with pytest.raises(ValueError, match="shape"):
        Trajectory([0, 1, 2], np.zeros((1, 1, 2)))
    with pytest.raises(ValueError, match="finite"):
        Trajectory([0, 1], np.full((1, 1, 2), np.nan))
    with pytest.raises(ValueError, match="NaN"):
        SampledTrajectory([0, 1, 2], [0, np.nan, 1])


def test_sampled_estimates_derivatives():
    t = np.linspace(0, 1, 2001)
    s = SampledTrajectory(t, np.sin(t))
    assert s.estimated == ("velocity", "acceleration", "jerk")
    np.testing.assert_allclose(s.velocity[:, 0], np.cos(t), atol=1e-6)
    assert s.resolution == pytest.approx(1 / 2000)
