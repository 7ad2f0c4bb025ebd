"""Trajectory representation: evaluation against scipy, derivatives, CSV/JSON round trips."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from optitraj.trajectory import SampledTrajectory, Trajectory, read_csv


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


def _ppoly_of(tr):
    """scipy PPoly built here from the coefficient layout (independent of Trajectory.sample)."""
    from scipy.interpolate import PPoly

    return PPoly(np.transpose(tr.coeffs[..., ::-1], (2, 0, 1)).copy(), np.asarray(tr.breaks))


def _csv_columns(path):
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    return header, {h: data[:, i] for i, h in enumerate(header)}


def test_csv_every_column_is_the_trajectory_at_its_time(tmp_path):
    rng = np.random.default_rng(3)
    tr = Trajectory(np.cumsum(np.r_[0.0, rng.uniform(0.2, 2.0, 4)]),
                    rng.normal(size=(4, 3, 6)), ("a", "b", "c"))
    path = tmp_path / "t.csv"
    dt = 0.01
    tr.to_csv(path, dt=dt)
    header, col = _csv_columns(path)
    assert header == ["t"] + [f"{p}_{j}" for p in ("q", "qd", "qdd", "qddd") for j in "abc"]
    t = col["t"]
    # uniform grid of spacing <= dt over the whole duration, every breakpoint included
    assert t[0] == tr.breaks[0] and t[-1] == tr.breaks[-1] and np.all(np.diff(t) > 0)
    assert np.max(np.diff(t)) <= dt * (1 + 1e-9)
    assert np.all(np.min(np.abs(t[:, None] - tr.breaks[None, :]), axis=0) == 0.0)
    pp = _ppoly_of(tr)
    for k, p in enumerate(("q", "qd", "qdd", "qddd")):
        ref = pp.derivative(k)(t) if k else pp(t)  # (N, n)
        for j, name in enumerate("abc"):
            np.testing.assert_allclose(col[f"{p}_{name}"], ref[:, j], rtol=1e-12, atol=1e-9,
                                       err_msg=f"column {p}_{name}")
    # and read back: every order of every joint
    s = read_csv(path)
    assert s.joint_names == ("a", "b", "c") and not s.estimated
    np.testing.assert_array_equal(s.t, t)
    for name, p in zip(("position", "velocity", "acceleration", "jerk"), ("q", "qd", "qdd", "qddd")):
        np.testing.assert_array_equal(getattr(s, name), np.stack([col[f"{p}_{j}"] for j in "abc"], 1))
    j = Trajectory.from_dict(tr.to_dict())
    np.testing.assert_array_equal(j.coeffs, tr.coeffs)


def test_sampled_trajectory_csv_columns(tmp_path):
    t = np.linspace(0, 2, 41)
    pos = np.c_[np.sin(t), t**2]
    s = SampledTrajectory(t, pos, np.c_[np.cos(t), 2 * t], np.c_[-np.sin(t), 2 + 0 * t],
                          np.c_[-np.cos(t), 0 * t], ("x", "y"))
    s.to_csv(tmp_path / "s.csv")
    header, col = _csv_columns(tmp_path / "s.csv")
    np.testing.assert_array_equal(col["t"], t)
    exact = {"q": pos, "qd": np.c_[np.cos(t), 2 * t], "qdd": np.c_[-np.sin(t), 2 + 0 * t],
             "qddd": np.c_[-np.cos(t), 0 * t]}
    for p, a in exact.items():
        for j, name in enumerate("xy"):
            np.testing.assert_allclose(col[f"{p}_{name}"], a[:, j], rtol=0, atol=1e-15)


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
