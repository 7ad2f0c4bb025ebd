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


def test_concatenate_pads_shifts_and_checks_joints():
    from optitraj.trajectory import concatenate

    a = Trajectory([0.0, 1.0], [[[0.0, 1.0], [1.0, 0.0]]], ("x", "y"))               # linear
    b = Trajectory([5.0, 6.0, 8.0], np.arange(2 * 2 * 4, dtype=float).reshape(2, 2, 4))  # cubic
    c = concatenate([a, b])
    assert c.joint_names == ("x", "y") and c.coeffs.shape == (3, 2, 4)
    np.testing.assert_array_equal(c.breaks, [0.0, 1.0, 2.0, 4.0])
    np.testing.assert_array_equal(c.coeffs[0], [[0.0, 1.0, 0, 0], [1.0, 0.0, 0, 0]])
    np.testing.assert_array_equal(c.coeffs[1:], b.coeffs)
    t = np.linspace(0.0, 0.99, 7)
    np.testing.assert_allclose(c.sample(t), a.sample(t))
    np.testing.assert_allclose(c.sample(t + 1.0 + 0.001), b.sample(t + 5.001))
    with pytest.raises(ValueError, match="same number of joints"):
        concatenate([a, Trajectory([0.0, 1.0], np.zeros((1, 1, 2)))])
    with pytest.raises(ValueError, match="nothing"):
        concatenate([])


def test_sampled_trajectory_validation_grid_shift_and_dict():
    t = np.linspace(0.0, 2.0, 21)
    s = SampledTrajectory(t, np.c_[t, t**2], joint_names=("a", "b"))
    assert s.n_joints == 2 and s.t0 == 0.0 and s.tf == 2.0 and s.duration == 2.0
    with pytest.raises(ValueError, match="3 joint names for 2 joints"):
        SampledTrajectory(t, np.c_[t, t], joint_names=("a", "b", "c"))
    with pytest.raises(ValueError, match="^position has 5 rows for 21 times$"):
        SampledTrajectory(t, np.zeros((5, 2)))
    with pytest.raises(ValueError, match="shape"):
        SampledTrajectory(t, np.c_[t, t], np.zeros((21, 3)))
    with pytest.raises(ValueError, match="strictly increasing"):
        SampledTrajectory([0.0, 0.0, 1.0], [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(s.time_grid(), t)
    g = s.time_grid(dt=0.3)
    assert g.size == 8 and g[0] == 0.0 and g[-1] == 2.0  # ceil(2 / 0.3) + 1
    assert s.time_grid(n=5).tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]
    sh = s.shifted(3.0)
    np.testing.assert_allclose(sh.t, t + 3.0)
    np.testing.assert_array_equal(sh.position, s.position)
    np.testing.assert_array_equal(sh.velocity, s.velocity)
    assert sh.joint_names == ("a", "b")
    d = s.to_dict()
    assert d["type"] == "sampled" and d["joint_names"] == ["a", "b"]
    assert d["estimated"] == ["velocity", "acceleration", "jerk"]
    np.testing.assert_allclose(d["velocity"], np.c_[np.ones(21), 2 * t], atol=1e-12)
    # interpolation between samples, held outside (derivatives 0 there)
    np.testing.assert_allclose(s.sample(0.05), [0.05, 0.005])  # halfway between 0 and 0.01
    np.testing.assert_allclose(s.sample(np.array([-1.0, 3.0]), 1), 0.0)
    np.testing.assert_allclose(s(np.array([3.0])), [[2.0, 4.0]])
    with pytest.raises(ValueError, match="orders 0..3"):
        s.sample(0.5, 4)


def test_trajectory_properties_grid_and_segments():
    tr = Trajectory([1.0, 2.0, 4.0], [[[1.0, 2.0, 0.0, 0.0]], [[3.0, 0.0, 0.0, 5.0]]])
    assert (tr.n_joints, tr.n_segments, tr.t0, tr.tf, tr.duration) == (1, 2, 1.0, 4.0, 3.0)
    np.testing.assert_array_equal(tr.durations, [1.0, 2.0])
    np.testing.assert_array_equal(tr.segment_degrees, [1, 3])
    np.testing.assert_array_equal(tr.segment_index(np.array([0.0, 1.0, 1.99, 2.0, 4.0, 9.0])),
                                  [0, 0, 0, 1, 1, 1])
    g = tr.time_grid(dt=0.7)
    assert g[0] == 1.0 and g[-1] == 4.0 and 2.0 in g and np.max(np.diff(g)) <= 0.7
    assert tr.time_grid(n=4).tolist() == [1.0, 2.0, 3.0, 4.0]
    g0 = tr.time_grid()  # default: 1000 steps over the duration (+1 from rounding up)
    assert g0.size in (1001, 1002) and np.max(np.diff(g0)) <= 3e-3 * (1 + 1e-9) and 2.0 in g0
    st = tr.states(np.array([1.5, 3.0]))
    assert set(st) == {"position", "velocity", "acceleration", "jerk"}
    np.testing.assert_allclose(st["position"][:, 0], [2.0, 3.0 + 5.0])
    np.testing.assert_allclose(st["jerk"][:, 0], [0.0, 30.0])
    np.testing.assert_allclose(tr(np.array([1.5]), 1), [[2.0]])
    assert tr.sample(10.0, clip=False)[0] == pytest.approx(3.0 + 5.0 * 8.0**3)
    with pytest.raises(ValueError, match="order"):
        tr.sample(1.0, -1)
    with pytest.raises(ValueError, match="joint names"):
        Trajectory([0.0, 1.0], np.zeros((1, 2, 2)), ("a",))
    with pytest.raises(ValueError, match="at least 2"):
        Trajectory([0.0], np.zeros((0, 1, 2)))
    d = tr.to_dict()
    assert d["type"] == "piecewise_polynomial" and d["joint_names"] == ["q1"]
    # exactness is what decides exact certificates and the written coefficient file
    assert tr.exact is True and SampledTrajectory([0.0, 1.0], [0.0, 1.0]).exact is False
    assert Trajectory.from_dict(json_round_trip(tr)).coeffs.tolist() == tr.coeffs.tolist()


def json_round_trip(tr):
    import json

    return json.loads(tr.to_json())


def test_from_ppoly_drops_zero_length_intervals_and_checks_shape():
    from scipy.interpolate import PPoly

    from optitraj.trajectory import TrajectoryInputError

    c = np.array([[1.0, 9.0, 2.0], [0.0, 9.0, 1.0]])  # descending powers, 3 intervals
    pp = PPoly(c, [0.0, 1.0, 1.0, 3.0])               # the middle one has zero length
    tr = Trajectory.from_ppoly(pp)
    np.testing.assert_array_equal(tr.breaks, [0.0, 1.0, 3.0])
    np.testing.assert_array_equal(tr.coeffs[:, 0, :], [[0.0, 1.0], [1.0, 2.0]])
    t = np.linspace(0, 3, 31)
    np.testing.assert_allclose(tr.sample(t)[:, 0], pp(t))
    with pytest.raises(TrajectoryInputError, match="shape"):
        Trajectory.from_ppoly(type("P", (), {"c": np.zeros((2, 2, 2, 2)), "x": np.arange(3.0)})())


def test_sampled_trajectory_defaults_states_and_immutability():
    import dataclasses

    t = np.linspace(0.0, 1.0, 11)
    pos = np.c_[t, t**2]
    s = SampledTrajectory(t, pos)
    # unnamed joints get the same default names as an exact trajectory's (CSV columns q_q1 ..)
    assert s.joint_names == Trajectory([0.0, 1.0], np.zeros((1, 2, 2))).joint_names == ("q1", "q2")
    st = s.states(t[[0, 4]])
    assert list(st) == ["position", "velocity", "acceleration", "jerk"]
    np.testing.assert_array_equal(st["position"], pos[[0, 4]])
    np.testing.assert_array_equal(st["velocity"], s.sample(t[[0, 4]], 1))
    # a checked trajectory cannot change under its certificate: frozen, arrays copied, read-only
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.t = t * 2
    exact = Trajectory([0.0, 1.0], np.zeros((1, 2, 2)))
    with pytest.raises(dataclasses.FrozenInstanceError):
        exact.breaks = np.array([0.0, 2.0])
    pos[0, 0] = 99.0
    assert s.position[0, 0] == 0.0 and not s.position.flags.writeable


def test_sampled_derivative_estimates_are_second_order_also_at_the_ends():
    # q = t^2 on 3 (non-uniform) samples: a second-order estimate is exact, ends included
    t = np.array([0.0, 1.0, 3.0])
    s = SampledTrajectory(t, t**2)
    np.testing.assert_allclose(s.velocity[:, 0], 2 * t, atol=1e-12)
    two = SampledTrajectory([0.0, 2.0], [0.0, 4.0])  # two samples: the one slope there is
    np.testing.assert_allclose(two.velocity[:, 0], [2.0, 2.0])


def test_derivative_default_is_the_first():
    tr = _random_traj(np.random.default_rng(8))
    pp = _ppoly_of(tr)
    t = np.linspace(tr.t0, tr.tf, 101)
    np.testing.assert_allclose(tr.derivative().sample(t), pp.derivative(1)(t), atol=1e-9)


def test_concatenate_three_multi_segment_trajectories():
    from optitraj.trajectory import concatenate

    rng = np.random.default_rng(9)
    parts = [_random_traj(rng, S=S, n=2, K=K) for S, K in ((3, 4), (2, 6), (4, 3))]
    parts[1] = parts[1].shifted(7.5)  # each part is moved to start where the last ends
    joined = concatenate(parts)
    assert joined.n_segments == 9 and joined.coeffs.shape[2] == 6
    start = parts[0].t0
    for p in parts:
        t = np.linspace(p.t0, p.tf, 57)[1:-1]
        for k in range(3):
            np.testing.assert_allclose(joined.sample(t - p.t0 + start, k), p.sample(t, k), atol=1e-9)
        start += p.duration
    assert joined.tf == pytest.approx(start)
